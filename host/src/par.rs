//! The executor of the core's loops over target particles: serial, or with the `parallel`
//! feature on rayon's thread pool, in chunks. Each output is computed by the same code in the
//! same order either way, so results are bit-identical; the error of the lowest failing chunk is
//! returned, as in the serial loop.

/// Target particles per parallel chunk.
pub const CHUNK: usize = 2048;

/// The executor of this build.
#[cfg(feature = "parallel")]
pub type HostExec = Rayon;
/// The executor of this build.
#[cfg(not(feature = "parallel"))]
pub type HostExec = tsph::Serial;

/// This build's executor.
pub fn host_exec() -> HostExec {
    #[cfg(feature = "parallel")]
    {
        Rayon { chunk: CHUNK }
    }
    #[cfg(not(feature = "parallel"))]
    {
        tsph::Serial
    }
}

/// Threads this build's executor uses.
pub fn threads() -> usize {
    #[cfg(feature = "parallel")]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(feature = "parallel"))]
    {
        1
    }
}

/// Chunks of target particles on rayon's pool.
#[cfg(feature = "parallel")]
#[derive(Debug, Clone, Copy)]
pub struct Rayon {
    /// Targets per chunk.
    pub chunk: usize,
}

#[cfg(feature = "parallel")]
impl tsph::Exec for Rayon {
    fn run<O: Send, F: Fn(usize, &mut [O]) -> tsph::Result<()> + Sync>(&self, out: &mut [O], f: F) -> tsph::Result<()> {
        use rayon::prelude::*;
        let c = self.chunk.max(1);
        let r: Vec<tsph::Result<()>> = out.par_chunks_mut(c).enumerate().map(|(k, ch)| f(k * c, ch)).collect();
        r.into_iter().find(|x| x.is_err()).unwrap_or(Ok(()))
    }
    fn run2<A: Send, B: Send, F: Fn(usize, &mut [A], &mut [B]) -> tsph::Result<()> + Sync>(
        &self,
        a: &mut [A],
        b: &mut [B],
        f: F,
    ) -> tsph::Result<()> {
        use rayon::prelude::*;
        let c = self.chunk.max(1);
        let r: Vec<tsph::Result<()>> = a
            .par_chunks_mut(c)
            .zip(b.par_chunks_mut(c))
            .enumerate()
            .map(|(k, (x, y))| f(k * c, x, y))
            .collect();
        r.into_iter().find(|x| x.is_err()).unwrap_or(Ok(()))
    }
}
