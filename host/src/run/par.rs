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
    fn run<P: tsph::Parts, V: Send, F: Fn(usize, P) -> tsph::Result<V> + Sync>(
        &self,
        parts: P,
        f: F,
        join: fn(V, V) -> V,
    ) -> tsph::Result<V> {
        split(self.chunk.max(1), 0, parts, &f, join)
    }
}

/// Halves `parts` at a chunk boundary until a piece is one chunk, runs the halves with
/// `rayon::join` and combines their values left to right (the left error wins). The split points
/// depend only on the length and the chunk size.
#[cfg(feature = "parallel")]
fn split<P: tsph::Parts, V: Send, F: Fn(usize, P) -> tsph::Result<V> + Sync>(
    chunk: usize,
    off: usize,
    parts: P,
    f: &F,
    join: fn(V, V) -> V,
) -> tsph::Result<V> {
    let n = parts.len();
    if n <= chunk {
        return f(off, parts);
    }
    let chunks = n.div_ceil(chunk);
    let mid = chunks / 2 * chunk;
    let (a, b) = parts.split_at(mid);
    let (ra, rb) = rayon::join(|| split(chunk, off, a, f, join), || split(chunk, off + mid, b, f, join));
    tsph::exec::join_results(ra, rb, join)
}
