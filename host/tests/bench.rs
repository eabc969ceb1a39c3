//! `tsph bench`: the benchmark's output format, and its checksums are reproducible (the same
//! workload gives the same bits, so a faster build that computes something else is caught).

use std::path::Path;
use std::process::Command;

#[test]
fn bench_json_has_every_workload_and_reproducible_checksums() {
    let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases");
    let run = || {
        let o = Command::new(env!("CARGO_BIN_EXE_tsph"))
            .args(["bench", "--json", "--quick", "--cases"])
            .arg(&cases)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let a = run();
    assert!(a["machine"].as_str().is_some());
    let w = a["workloads"].as_array().unwrap();
    for name in ["bar_1d", "specimen_2d", "specimen_81x161", "specimen_201x401", "specimen_401x801", "block_41x81x41", "block_61x121x61"] {
        assert!(w.iter().any(|x| x["name"] == name && x["method"] == "tsph"), "{name} missing");
    }
    for x in w {
        for k in ["particles", "steps", "ns_per_particle_step", "ns_per_particle_step_mean", "particle_steps_per_second", "bytes_per_particle"] {
            assert!(x[k].as_f64().is_some_and(|v| v > 0.0), "{k} in {x}");
        }
        // The fastest batch is at most the mean over all batches (a weighted mean of them).
        let (best, mean) = (x["ns_per_particle_step"].as_f64().unwrap(), x["ns_per_particle_step_mean"].as_f64().unwrap());
        assert!(best <= mean * (1.0 + 1e-12), "{x}");
        // Throughput and time per particle-step describe the same batch.
        let rate = x["particle_steps_per_second"].as_f64().unwrap();
        assert!((rate * best * 1e-9 - 1.0).abs() < 1e-9, "{x}");
        assert_eq!(x["checksum"].as_str().unwrap().len(), 16);
    }
    let s2 = w.iter().find(|x| x["name"] == "specimen_2d" && x["method"] == "tsph").unwrap();
    assert_eq!(s2["particles"], 861);
    let b = run();
    let sums = |v: &serde_json::Value| -> Vec<String> {
        v["workloads"].as_array().unwrap().iter().map(|x| x["checksum"].as_str().unwrap().to_string()).collect()
    };
    assert_eq!(sums(&a), sums(&b));
}

/// The human table of `tsph bench` is aligned whatever the lengths of the workload names and
/// methods (issue 26: `tsph-monotone` pushed its row out of the columns). Expected (the
/// definition of an aligned table, not the code's widths): the header and every row split into
/// the same cells at runs of two or more spaces; the text columns (workload, method, checksum)
/// start where their header does, the number columns end where theirs does.
#[test]
fn bench_table_is_aligned_for_every_method() {
    let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("cases");
    // `bar_1d` runs the three bar methods, names of 2 to 13 characters (a few milliseconds).
    let o = Command::new(env!("CARGO_BIN_EXE_tsph")).args(["bench", "--quick", "--only", "bar_1d", "--cases"]).arg(&cases).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let lines: Vec<&str> = out.lines().skip_while(|l| !l.starts_with("workload")).collect();
    let cells = |l: &str| -> Vec<(usize, usize)> {
        let b = l.as_bytes();
        let mut v = Vec::new();
        let mut i = 0;
        while i < b.len() {
            let start = i;
            while i < b.len() && !(b[i] == b' ' && b.get(i + 1) == Some(&b' ')) {
                i += 1;
            }
            v.push((start, i));
            while i < b.len() && b[i] == b' ' {
                i += 1;
            }
        }
        v
    };
    let head = cells(lines[0]);
    assert_eq!(head.len(), 11, "{}", lines[0]);
    let methods: Vec<&str> = lines[1..].iter().map(|l| l.split_whitespace().nth(1).unwrap()).collect();
    assert_eq!(methods, ["tsph", "tsph-monotone", "tg"], "{out}");
    for l in &lines[1..] {
        let row = cells(l);
        assert_eq!(row.len(), head.len(), "{l}\n{out}");
        for (k, (r, h)) in row.iter().zip(&head).enumerate() {
            if [0, 1, 10].contains(&k) {
                assert_eq!(r.0, h.0, "column {k} of `{l}` starts off its header:\n{out}");
            } else {
                assert_eq!(r.1, h.1, "column {k} of `{l}` ends off its header:\n{out}");
            }
        }
    }
    // The progress lines on stderr: the particle counts in one column.
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    let at: Vec<usize> = err.lines().filter_map(|l| l.find(" particles")).collect();
    assert_eq!(at.len(), 3, "{err}");
    assert!(at.iter().all(|&a| a == at[0]), "{err}");
}
