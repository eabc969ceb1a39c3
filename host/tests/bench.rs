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
