//! The numerics fingerprint (build.rs, `fingerprint.rs`) covers every core source, subfolders
//! included: a change to a file in a subfolder, or a file moved between folders, changes it; and
//! the fingerprint compiled into this build is the one the shared function computes now.

use std::fs;
use std::path::{Path, PathBuf};

include!("../fingerprint.rs");

/// A fresh, empty scratch folder for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tsph-fingerprint-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn tree_hash(dir: &Path) -> (u64, Vec<PathBuf>) {
    let mut h = 0xcbf2_9ce4_8422_2325;
    let files = hash_tree(&mut h, dir);
    (h, files)
}

#[test]
fn a_change_in_a_subfolder_changes_the_fingerprint() {
    let d = scratch("sub");
    fs::create_dir_all(d.join("solver/taylor")).unwrap();
    fs::write(d.join("lib.rs"), "mod solver;").unwrap();
    fs::write(d.join("solver/taylor/step1.rs"), "fn a() {}").unwrap();
    fs::write(d.join("solver/notes.txt"), "not a source").unwrap();
    let (before, files) = tree_hash(&d);
    assert_eq!(files.len(), 2, "{files:?}");
    assert_eq!(tree_hash(&d).0, before, "the walk is deterministic");
    fs::write(d.join("solver/notes.txt"), "still not a source").unwrap();
    assert_eq!(tree_hash(&d).0, before, "only .rs files count");
    fs::write(d.join("solver/taylor/step1.rs"), "fn b() {}").unwrap();
    let changed = tree_hash(&d).0;
    assert_ne!(changed, before, "a file two folders down changed");
    // The same file moved to another folder: same contents, other path.
    fs::create_dir_all(d.join("solver/other")).unwrap();
    fs::rename(d.join("solver/taylor/step1.rs"), d.join("solver/other/step1.rs")).unwrap();
    assert_ne!(tree_hash(&d).0, changed, "a file moved between folders");
    let _ = fs::remove_dir_all(&d);
}

#[test]
fn the_built_fingerprint_is_the_one_of_the_sources_now() {
    let host = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (h, files) = numerics_fingerprint(host);
    assert!(files.iter().any(|f| f.ends_with("lib.rs")), "{files:?}");
    assert_eq!(format!("{h:016x}"), env!("TSPH_NUMERICS"));
    // The walk reaches the core's subfolders, two levels down too.
    let folders: Vec<String> = rust_folders(&host.join("..").join("src")).into_iter().map(|(rel, _)| rel).collect();
    assert!(folders.iter().any(|f| f == "solver/taylor"), "{folders:?}");
}
