// The numerics fingerprint's walk over the core's sources, shared by `build.rs` and
// `tests/fingerprint.rs` through `include!` (so the test checks the function the build runs).

/// The `.rs` files below `dir`, in every subfolder, as (path relative to `dir` with `/`
/// separators, full path), sorted by the relative path. A folder that cannot be read adds
/// nothing.
fn rust_sources(dir: &std::path::Path) -> Vec<(String, std::path::PathBuf)> {
    fn walk(dir: &std::path::Path, prefix: &str, out: &mut Vec<(String, std::path::PathBuf)>) {
        let Ok(rd) = std::fs::read_dir(dir) else { return };
        for e in rd.filter_map(|e| e.ok()) {
            let p = e.path();
            let name = e.file_name().to_string_lossy().into_owned();
            let rel = if prefix.is_empty() { name } else { format!("{prefix}/{name}") };
            if p.is_dir() {
                walk(&p, &rel, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push((rel, p));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, "", &mut out);
    out.sort();
    out
}

/// `dir` and every folder below it, as (relative path, full path), sorted.
fn rust_folders(dir: &std::path::Path) -> Vec<(String, std::path::PathBuf)> {
    fn walk(dir: &std::path::Path, prefix: &str, out: &mut Vec<(String, std::path::PathBuf)>) {
        out.push((prefix.to_string(), dir.to_path_buf()));
        let Ok(rd) = std::fs::read_dir(dir) else { return };
        for e in rd.filter_map(|e| e.ok()) {
            let p = e.path();
            if p.is_dir() {
                let name = e.file_name().to_string_lossy().into_owned();
                walk(&p, &if prefix.is_empty() { name } else { format!("{prefix}/{name}") }, out);
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, "", &mut out);
    out.sort();
    out
}

/// FNV-1a 64 over `bytes`, continuing from `h`.
fn fnv(h: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *h ^= b as u64;
        *h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

/// Hashes every `.rs` file below `dir` (its relative path, then its contents) into `h`, in
/// sorted order; returns the files it read.
fn hash_tree(h: &mut u64, dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let files = rust_sources(dir);
    for (rel, path) in &files {
        fnv(h, rel.as_bytes());
        fnv(h, &std::fs::read(path).unwrap_or_default());
    }
    files.into_iter().map(|(_, p)| p).collect()
}

/// The numerics fingerprint of the workspace whose host crate is at `host`: the core's sources
/// (every `.rs` file below `host/../src`), the host's `src/case/setup.rs`, and the versions of the
/// numeric crates in `Cargo.lock`. Returns the hash and the files it read.
fn numerics_fingerprint(host: &std::path::Path) -> (u64, Vec<std::path::PathBuf>) {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut files = hash_tree(&mut h, &host.join("..").join("src"));
    let setup = host.join("src").join("case").join("setup.rs");
    fnv(&mut h, b"setup.rs");
    fnv(&mut h, &std::fs::read(&setup).unwrap_or_default());
    files.push(setup);
    let text = std::fs::read_to_string(host.join("..").join("Cargo.lock")).unwrap_or_default();
    let mut name = "";
    for line in text.lines() {
        if let Some(n) = line.strip_prefix("name = ") {
            name = n;
        } else if let Some(v) = line.strip_prefix("version = ") {
            if ["\"libm\"", "\"nalgebra\"", "\"simba\"", "\"num-traits\""].contains(&name) {
                fnv(&mut h, name.as_bytes());
                fnv(&mut h, v.as_bytes());
            }
        }
    }
    (h, files)
}
