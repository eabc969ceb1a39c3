//! Small command-line behaviours of issue 26: `time.courant`, `tsph resume` of a complete run, a
//! probe outside the body along y.

use crate::common;
use common::{case, fresh, run_command, tsph};

/// `time.courant = 0.9` instead of `time.dt`: the step is 0.9 times the stability limit that
/// `tsph check` reports on the same case (`dt <= 1.0000 min(dx)/c = L s`), and `check` prints the
/// step chosen. Expected value: the check's own limit times 0.9 (the definition of the key).
#[test]
fn courant_takes_the_step_from_the_stability_limit() {
    let dir = fresh("courant");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(case("specimen_2d.toml")).unwrap();
    let line = text.lines().find(|l| l.trim_start().starts_with("dt ")).unwrap();
    let file = dir.join("c.toml");
    std::fs::write(&file, text.replace(line, "courant = 0.9")).unwrap();
    let o = tsph(&["check", file.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", String::from_utf8_lossy(&o.stderr));
    let num = |after: &str, before: &str| -> f64 {
        let l = out.lines().find(|l| l.contains(after)).unwrap_or_else(|| panic!("{after}: {out}"));
        l.split(after).nth(1).unwrap().split(before).next().unwrap().trim().parse().unwrap()
    };
    let limit = num("min(dx)/c = ", " s");
    let dt = num("steps of dt = ", " s");
    assert!((dt / (0.9 * limit) - 1.0).abs() < 1e-6, "dt {dt} vs 0.9 x {limit}");
    assert!(out.contains("chosen by time.courant = 0.9"), "{out}");
    // Both keys, neither, or a Courant number outside (0, 1]: refused, naming the key.
    let err = |set: &[&str], f: &std::path::Path| {
        let mut c = common::bin();
        c.arg("check").arg(f);
        for s in set {
            c.arg("--set").arg(s);
        }
        let o = c.output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{set:?}");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    assert!(err(&["time.dt=1e-5"], &file).contains("`time.courant` cannot be given with `time.dt`"));
    assert!(err(&["time.courant=1.5"], &file).contains("`time.courant` must be in (0, 1]"));
    std::fs::write(&file, text.replace(line, "")).unwrap();
    assert!(err(&[], &file).contains("`time.dt` is required, or `time.courant`"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `tsph resume` of a folder whose run is complete (the run removed its checkpoint) says so and
/// exits 0, instead of failing to read the checkpoint.
#[test]
fn resume_of_a_complete_run_says_it_is_complete() {
    let out = fresh("complete");
    let o = run_command(&case("bar_elastic.toml"), &out, &["time.end=1e-3"]).output().unwrap();
    assert!(o.status.success());
    let r = tsph(&["resume", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&r.stdout);
    assert!(r.status.success() && text.contains("the run is complete"), "{text}{}", String::from_utf8_lossy(&r.stderr));
    let _ = std::fs::remove_dir_all(&out);
}

/// A probe whose y lies outside the specimen names `probe.y`, not `probe.x`.
#[test]
fn probe_outside_in_y_names_y() {
    let dir = fresh("probe");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("p.toml");
    let text = std::fs::read_to_string(case("specimen_2d.toml")).unwrap() + "\n[[probe]]\nname = \"p\"\nfield = \"syy\"\nx = 0.1\ny = 5.0\n";
    std::fs::write(&file, text).unwrap();
    let o = tsph(&["check", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("`probe.y` position (0.1, 5) of probe `p` is outside the body"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The specimen's outputs report per case only what means something. Expected (from the models'
/// definitions, not the code): an elastic body has no viscoplastic strain, so a user's elastic
/// version of the paper specimen (`model = "elastic"`, the paper's `[loading]`) writes no
/// `evp.svg` and no `band` block, and colours `deformed.svg` by the von Mises stress, which the
/// pressed body carries (more than one colour); the Perzyna specimen stopped at 2 ms has not
/// yielded (the incident wave, `rho c v` = 464 kPa, is below the 500 kPa yield stress; the box
/// first yields after the reflection, past 4.3 ms), so it writes `evp.svg` but no `band` block;
/// the paper's run to 10 ms keeps both (as before).
#[test]
fn specimen_outputs_only_what_means_something() {
    let dir = fresh("meaning");
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(case("specimen_2d.toml")).unwrap();
    let perzyna = ["yield_stress", "hardening", "fluidity", "exponent", "residual_yield"];
    let elastic: String = text
        .lines()
        .filter(|l| !perzyna.iter().any(|k| l.trim_start().starts_with(k)))
        .map(|l| if l.trim_start().starts_with("model") { "model = \"elastic\"" } else { l })
        .collect::<Vec<_>>()
        .join("\n");
    let file = dir.join("elastic.toml");
    std::fs::write(&file, elastic).unwrap();
    let out = dir.join("elastic");
    let s = common::run(&file, &out, &[]);
    assert_eq!(s["complete"], true, "{s}");
    assert!(s.get("band").is_none(), "an elastic body has no band: {s}");
    assert_eq!(s["missing"].as_array().unwrap().len(), 0, "{s}");
    assert!(!out.join("evp.svg").exists());
    let svg = std::fs::read_to_string(out.join("deformed.svg")).unwrap();
    assert!(svg.contains("von Mises"), "{}", &svg[..400]);
    let fills: std::collections::BTreeSet<&str> = svg.split("<circle").skip(1).filter_map(|c| c.split("fill=\"").nth(1)?.split('"').next()).collect();
    assert!(fills.len() > 1, "one colour: the stress field drawn is zero");
    let files: Vec<&str> = s["files"].as_array().unwrap().iter().filter_map(|f| f.as_str()).collect();
    assert!(files.contains(&"deformed.svg") && !files.contains(&"evp.svg"), "{files:?}");
    // The Perzyna specimen before it yields: the evp map, no band.
    let out = dir.join("early");
    let s = common::run(&case("specimen_2d.toml"), &out, &["time.end=2e-3"]);
    assert!(s["first_yield_time"].is_null(), "{s}");
    assert!(s.get("band").is_none(), "{s}");
    assert!(out.join("evp.svg").exists() && out.join("deformed.svg").exists());
    // The paper's run: the band block and both maps.
    let out = dir.join("paper");
    let s = common::run(&case("specimen_2d.toml"), &out, &[]);
    assert!(s["band"]["angle_deg"].as_f64().is_some(), "{s}");
    assert!(out.join("evp.svg").exists() && out.join("deformed.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `tsph check` prints a run-time estimate and lists every file the run writes. Expected list:
/// the folder a real run of the same case leaves (its top-level entries, `vtu/` as a folder),
/// read back from disk, not from the estimate; every file the check names must be there too. The
/// estimate's number is only checked to be there and positive (it is a measurement of this
/// machine, compared with real runs by `tools/estimate_ratio.py`, docs/guide.md).
#[test]
fn check_lists_every_output_and_estimates_the_run_time() {
    let dir = fresh("estimate");
    for (file, set) in [("bar_elastic.toml", "time.end=1e-3"), ("specimen_2d.toml", "time.end=1e-3")] {
        let o = common::bin().arg("check").arg(case(file)).arg("--set").arg(set).output().unwrap();
        let out = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(o.status.success(), "{out}{}", String::from_utf8_lossy(&o.stderr));
        let time = out.lines().find_map(|l| l.trim_start().strip_prefix("run time       about ")).unwrap_or_else(|| panic!("{out}"));
        let mut w = time.split_whitespace();
        let (value, unit) = (w.next().unwrap().parse::<f64>().unwrap(), w.next().unwrap());
        assert!(value > 0.0 && ["us", "ms", "s", "min", "h"].contains(&unit), "{time}");
        // The output block: its heading and the lines indented under it.
        let block: Vec<&str> = out
            .lines()
            .skip_while(|l| !l.trim_start().starts_with("output "))
            .skip(1)
            .take_while(|l| l.starts_with("                   "))
            .collect();
        let listed = block.join("\n");
        let run = dir.join(file.trim_end_matches(".toml"));
        let s = common::run(&case(file), &run, &[set]);
        assert_eq!(s["complete"], true, "{s}");
        // Every entry but `tsph.lock`, the folder's lock (docs/outputs.md: not an output).
        let mut written: Vec<String> = std::fs::read_dir(&run)
            .unwrap()
            .filter(|e| e.as_ref().is_ok_and(|e| e.file_name() != "tsph.lock"))
            .map(|e| {
                let e = e.unwrap();
                let name = e.file_name().to_string_lossy().into_owned();
                if e.file_type().unwrap().is_dir() { format!("{name}/") } else { name }
            })
            .collect();
        written.sort();
        assert!(written.len() >= 5, "{written:?}");
        for f in &written {
            assert!(listed.contains(f.as_str()), "{file}: `{f}` is written but not listed:\n{listed}");
        }
        // And the other way: every file name the check lists is written.
        let names = listed.split(|c: char| c.is_whitespace() || c == ',' || c == '(' || c == ')').map(|w| w.trim_end_matches(':'));
        for f in names.filter(|w| [".csv", ".svg", ".json", ".pvd"].iter().any(|x| w.ends_with(x))) {
            assert!(written.iter().any(|w| w == f), "{file}: `{f}` listed but not written: {written:?}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
