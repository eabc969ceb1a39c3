//! Fuzz target: arbitrary bytes as a checkpoint file, through the reader. Any panic (an overflow
//! in a debug build included) is a bug: a forged or corrupted checkpoint must give an error.
//! The first bytes may also be re-sealed (a valid header and payload hash around the input), so
//! that the fuzzer reaches the payload's fields and not only the checksum test.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tsph_host::run::checkpoint::Checkpoint;

fn fnv(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fuzz_target!(|data: &[u8]| {
    let _ = Checkpoint::decode(data);
    let mut sealed = b"TSPHCKPT".to_vec();
    sealed.extend_from_slice(&tsph_host::run::checkpoint::VERSION.to_le_bytes());
    sealed.extend_from_slice(&(data.len() as u64).to_le_bytes());
    sealed.extend_from_slice(data);
    sealed.extend_from_slice(&fnv(data).to_le_bytes());
    if let Ok(k) = Checkpoint::decode(&sealed) {
        // A checkpoint that reads must write back to the same bytes.
        assert_eq!(Checkpoint::decode(&k.encode()).ok(), Some(k));
    }
});
