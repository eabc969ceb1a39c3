//! Hostile input (issue 16): names that would escape the output folder or break its files, probe
//! names that collide, unclear or unlocated messages, blow-ups that called themselves complete,
//! huge allocations. Each test names the item of the issue it covers.

use crate::common;

use common::{cases, tmp, tsph};
use std::path::{Path, PathBuf};
use std::process::Command;
use tsph_host::case::{self, InputError};
use tsph_host::case::setup;

fn text(case: &str) -> String {
    std::fs::read_to_string(cases().join(case)).unwrap()
}

/// Validates `text` (as file `case.toml`) with `set`; the error, if any.
fn prepare(text: &str, set: &[&str]) -> Result<setup::Setup, InputError> {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let l = case::parse("case.toml".into(), text.into(), &set)?;
    setup::prepare(&l)
}

/// The message of the error `text` with `set` must give; checks it names every `expect`.
fn refused(text: &str, set: &[&str], expect: &[&str]) -> String {
    let e = match prepare(text, set) {
        Ok(_) => panic!("accepted: {set:?}"),
        Err(e) => e.to_string(),
    };
    for x in expect {
        assert!(e.contains(x), "message lacks {x:?}: {e}");
    }
    e
}

/// Every file below `dir`, relative paths.
fn files_below(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out
}

/// Item 1: `case.name` that would write outside `--out` (`../`), or that a file name or XML cannot
/// hold (`/`, NUL, `"&<`, 250 characters, a leading dot), is refused before anything is written,
/// with exit 2 and the key named. Expected: the documented character set `[A-Za-z0-9_.-]`, at most
/// 64 characters, no leading dot (docs/robustness.md).
#[test]
fn item_1_case_names_are_validated_before_anything_runs() {
    let spec = text("specimen_2d.toml");
    let long = "a".repeat(250);
    for bad in ["../../ESCAPED", "a/b", "a\0b", "x\"&<", &long, ".hidden", "", "a b", "é"] {
        let set = format!("case.name={}", toml_string(bad));
        let e = refused(&spec, &[&set], &["case.name"]);
        assert!(e.len() < 400, "message too long: {e}");
    }
    for good in ["specimen_2d", "a.b-c_D9", &"x".repeat(64)] {
        let set = format!("case.name={}", toml_string(good));
        assert!(prepare(&spec, &[&set]).is_ok(), "{good}");
    }
    // A file stem that is not a valid name is refused too, asking for `case.name`.
    let e = case::parse("my case.toml".into(), spec.clone(), &[]).and_then(|l| setup::prepare(&l));
    assert!(e.unwrap_err().to_string().contains("case.name"));

    // End to end: nothing is written outside --out, and not even --out is created.
    let root = tmp("escape");
    let out = root.join("a").join("b");
    let spec_path = cases().join("specimen_2d.toml");
    let o = tsph(&[
        "run",
        spec_path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "case.name=../../ESCAPED",
        "--set",
        "time.end=1e-3",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(files_below(&root).is_empty(), "{:?}", files_below(&root));
}

/// A TOML basic string holding `s`.
fn toml_string(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            c if (c as u32) < 0x20 => o.push_str(&format!("\\u{:04x}", c as u32)),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// Item 1: the XML writers escape what they are given. Expected: the XML 1.0 rules (`&` `<` `>`
/// `"` `'` as entities; control characters other than tab, CR, LF have no representation).
#[test]
fn item_1_xml_text_is_escaped() {
    let e = tsph_host::outputs::svg::esc("a&b<c>d\"e'f\u{1}g");
    assert_eq!(e, "a&amp;b&lt;c&gt;d&quot;e&apos;f\u{fffd}g");
}

/// Item 8: probe names. `\r`, NUL, commas, 300 characters, the time column `t`, and for the
/// specimen the map names `evp` and `deformed` (ignoring case), and duplicates (ignoring case) are
/// refused before the run, at the line of the offending `[[probe]]`.
#[test]
fn item_8_probe_names_are_validated_and_reserved_names_refused() {
    let bar = text("bar_elastic.toml");
    let spec = text("specimen_2d.toml");
    let long = "p".repeat(300);
    let probe = |name: &str| format!("\n[[probe]]\nname = {}\nfield = \"v\"\nx = 0.5\n", toml_string(name));
    for bad in ["a\rb", "a\0b", "a,b", &long, "t", "T", "x/y", ".p"] {
        refused(&(bar.clone() + &probe(bad)), &[], &["probe.name"]);
    }
    let sprobe = |name: &str| format!("\n[[probe]]\nname = {}\nfield = \"vy\"\nx = 0.1\ny = 0.5\n", toml_string(name));
    for bad in ["evp", "deformed", "EVP", "t"] {
        refused(&(spec.clone() + &sprobe(bad)), &[], &["probe.name", "reserved"]);
    }
    // On the bar, `evp` is a free name (no map of that name is written).
    assert!(prepare(&(bar.clone() + &probe("evp")), &[]).is_ok());
    // Duplicates, ignoring case, at the line of the second one.
    let t = bar.clone() + &probe("p1") + &probe("P1");
    let e = refused(&t, &[], &["used twice"]);
    let line = t.lines().position(|l| l.contains("name = \"P1\"")).unwrap() + 1;
    assert!(e.starts_with(&format!("case.toml:{line}:")), "{e}");
}

/// Item 8 end to end: a CSV writer refuses a column it cannot represent even if handed one.
#[test]
fn item_8_history_writer_refuses_unrepresentable_columns() {
    let d = tmp("csvcol");
    std::fs::create_dir_all(&d).unwrap();
    for bad in ["a\rb", "a,b", "", "q\""] {
        let r = tsph_host::outputs::write::HistoryWriter::create(&d.join("history.csv"), &["ok", bad]);
        assert!(r.is_err(), "{bad:?}");
    }
}

/// Item 13: errors in the 2nd and 3rd `[[probe]]` point at that probe's line; headers with
/// trailing comments, quoted and dotted keys keep the line. Expected lines: counted in the text.
#[test]
fn item_13_errors_point_at_the_right_line() {
    let bar = text("bar_elastic.toml");
    let line_of = |t: &str, needle: &str| t.lines().position(|l| l.contains(needle)).unwrap() + 1;
    let probes = "\n[[probe]]\nname = \"a\"\nfield = \"v\"\nx = 0.5\n[[probe]]\nname = \"b\"\nfield = \"v\"\nx = 0.25\n\
                  [[probe]]\nname = \"c\"\nfield = \"v\"\nx = 7.0\n";
    let t = bar.clone() + probes;
    let e = refused(&t, &[], &["probe.x", "outside"]);
    assert!(e.starts_with(&format!("case.toml:{}:", line_of(&t, "x = 7.0"))), "{e}");
    let t2 = bar.clone() + &probes.replace("field = \"v\"\nx = 0.25", "field = \"vz\"\nx = 0.25").replace("x = 7.0", "x = 0.1");
    let e = refused(&t2, &[], &["probe.field"]);
    assert!(e.starts_with(&format!("case.toml:{}:", line_of(&t2, "\"vz\""))), "{e}");

    // A header with a trailing comment, a quoted key, a dotted key at the top level.
    let t = bar.replace("[time]", "[time]   # time stepping").replace("end = 12.0e-3", "\"end\" = -1.0");
    let e = refused(&t, &[], &["time.end"]);
    assert!(e.starts_with(&format!("case.toml:{}:", line_of(&t, "\"end\" = "))), "{e}");
    let (head, tail) = bar.split_at(bar.find("[case]").unwrap());
    let dotted = format!("{head}kernel.h_over_dx = 9.0\n{}", tail.replace("[kernel]", "").replace("h_over_dx = 0.6", ""));
    let e = refused(&dotted, &[], &["kernel.h_over_dx"]);
    assert!(e.starts_with(&format!("case.toml:{}:", line_of(&dotted, "kernel.h_over_dx = 9.0"))), "{e}");
}

/// Item 13: numbers in messages in short form, long values cut.
#[test]
fn item_13_numbers_short_and_values_cut() {
    let bar = text("bar_elastic.toml");
    let e = refused(&bar, &["time.dt=1e308"], &["1e308"]);
    assert!(e.len() < 300, "{e}");
    let e = refused(&bar, &["geometry.length=-1e300"], &["-1e300"]);
    assert!(e.len() < 200, "{e}");
    let big = format!("case.kind=\"{}\"", "k".repeat(1 << 20));
    let e = refused(&bar, &[&big], &["case.kind"]);
    assert!(e.len() < 1000, "{} characters", e.len());
    // The TOML parser echoes the offending line: cut too.
    let huge = bar.replace("[case]", &format!("[case]\nx = {}", "9".repeat(1 << 20)));
    let e = case::parse("case.toml".into(), huge, &[]).unwrap_err().to_string();
    assert!(e.len() < 2000, "{} characters", e.len());
}

/// Item 13: `--set` can supply a key the file lacks.
#[test]
fn item_13_set_supplies_a_missing_key() {
    let bar = text("bar_elastic.toml").replace("dt = 5.0e-5", "");
    refused(&bar, &[], &["dt"]);
    let s = prepare(&bar, &["time.dt=5e-5"]).unwrap();
    assert_eq!(s.dt, 5e-5);
}

/// Item 13: `output.magnify = 1e308` is refused with the key named (no `inf` in the SVG).
#[test]
fn item_13_magnify_range() {
    let spec = text("specimen_2d.toml");
    refused(&spec, &["output.magnify=1e308"], &["output.magnify", "1e6"]);
    assert!(prepare(&spec, &["output.magnify=1e6"]).is_ok());
}

/// Runs `tsph run <case> --out <dir> --set ...`; the exit code, stderr and the summary.
fn run(case: &str, dir: &Path, set: &[&str]) -> (Option<i32>, String, Option<serde_json::Value>) {
    let c = cases().join(case);
    let mut a = vec!["run", c.to_str().unwrap(), "--out", dir.to_str().unwrap()];
    for s in set {
        a.push("--set");
        a.push(s);
    }
    let o = tsph(&a);
    let summary = std::fs::read_to_string(dir.join("summary.json")).ok().map(|t| serde_json::from_str(&t).unwrap());
    let msg = format!("{}{}", String::from_utf8_lossy(&o.stderr), String::from_utf8_lossy(&o.stdout));
    (o.status.code(), msg, summary)
}

/// Every number in a JSON document is finite (serde_json writes `inf` and `NaN` as `null`, so a
/// number field that went non-finite shows up as `null` where a number belongs).
fn no_null_numbers(v: &serde_json::Value, key: &str) {
    match v {
        serde_json::Value::Object(m) => m.iter().for_each(|(k, x)| no_null_numbers(x, k)),
        serde_json::Value::Array(a) => a.iter().for_each(|x| no_null_numbers(x, key)),
        serde_json::Value::Null => {
            assert!(["first_yield_time", "failure", "band"].contains(&key), "`{key}` is null")
        }
        serde_json::Value::Number(n) => assert!(n.as_f64().unwrap().is_finite()),
        _ => {}
    }
}

/// Item 6: a run that blows up (Courant number 2, allowed on purpose) stops with exit 1 and
/// `complete: false`, every value in the summary finite and no `inf`/`NaN` in the history. The
/// bound: speed at most 10 times the prescribed velocity (docs/robustness.md); the exact elastic
/// solution never exceeds 1 times it on the bar (d'Alembert), so any run past 10 is unstable.
#[test]
fn item_6_blow_up_is_a_failure() {
    for (case, set) in [
        ("bar_elastic.toml", vec!["time.dt=1e-4", "time.allow_unstable=true"]),
        ("bar_elastic.toml", vec!["time.dt=1e-4", "time.allow_unstable=true", "case.precision=f32"]),
        ("bar_elastic.toml", vec!["time.dt=5.5e-5", "time.allow_unstable=true", "time.end=1.0"]),
        ("bar_perzyna_n2.toml", vec!["time.dt=1e-4", "time.allow_unstable=true", "case.method=tg", "fem.mass=lumped"]),
        ("specimen_2d.toml", vec!["time.dt=2e-4", "time.allow_unstable=true"]),
        // A user-defined problem: the bound is what its [[boundary]] loads can deliver (1 m/s).
        ("plane_wave_2d.toml", vec!["time.dt=2e-4", "time.allow_unstable=true"]),
        ("bar_impact.toml", vec!["time.dt=2e-4", "time.allow_unstable=true"]),
    ] {
        let dir = tmp("blowup");
        let (code, err, summary) = run(case, &dir, &set);
        assert_eq!(code, Some(1), "{set:?}: {err}");
        assert!(err.contains("blow-up"), "{err}");
        let s = summary.expect("a summary of the failed run");
        assert_eq!(s["complete"], false);
        let v = s["max_speed"].as_f64().expect("max_speed finite");
        assert!(v <= 1e3, "stopped early: {v}");
        no_null_numbers(&s, "");
        let h = std::fs::read_to_string(dir.join("history.csv")).unwrap();
        assert!(!h.contains("NaN") && !h.contains("inf"));
    }
    // The shipped cases stay well inside the bound (their max_speed is at most 1.5 v0).
    // The user-defined examples too: their loads deliver 1 m/s, a free end doubles it (d'Alembert).
    for case in ["plane_wave_2d.toml", "bar_impact.toml", "bar_free_end.toml", "bar_absorbing.toml"] {
        let dir = tmp("stable-user");
        let (code, err, s) = run(case, &dir, &[]);
        assert_eq!(code, Some(0), "{case}: {err}");
        let v = s.unwrap()["max_speed"].as_f64().unwrap();
        assert!(v <= 2.5, "{case}: {v}");
    }
    for case in ["bar_elastic.toml", "bar_perzyna_n0.toml", "specimen_2d.toml"] {
        let dir = tmp("stable");
        let (code, err, s) = run(case, &dir, &[]);
        assert_eq!(code, Some(0), "{err}");
        let s = s.unwrap();
        assert!(s["max_speed"].as_f64().unwrap() < 1.5);
        no_null_numbers(&s, "");
    }
}

/// Item 6: loads whose bounded speed (or the stress it makes) would overflow when squared are
/// refused before the run: `loading.velocity = 1e160` (f64), `1e20` (f32). These used to finish
/// "complete" with `max_speed: null`.
#[test]
fn item_6_loads_that_overflow_are_refused() {
    let bar = text("bar_elastic.toml");
    refused(&bar, &["loading.velocity=1e160"], &["loading.velocity", "f64"]);
    refused(&bar, &["loading.velocity=1e20", "case.precision=f32"], &["loading.velocity", "f32"]);
    assert!(prepare(&bar, &["loading.velocity=1e3", "case.precision=f32"]).is_ok());
}

/// Item 13: f32 range problems say so (1e39 is finite but not an f32), at the key.
#[test]
fn item_13_f32_range_is_named() {
    let bar = text("bar_elastic.toml");
    for set in ["material.young=1e39", "material.density=1e-40", "time.end=1e40"] {
        refused(&bar, &[set, "case.precision=f32"], &["out of the f32 range", set.split('=').next().unwrap()]);
    }
    let t = bar + "\n[[probe]]\nname = \"a\"\nfield = \"v\"\nx = 0.5\n[[probe]]\nname = \"b\"\nfield = \"v\"\nx = 1e-45\n";
    let e = refused(&t, &["case.precision=f32"], &["probe.x", "f32"]);
    let line = t.lines().position(|l| l.contains("x = 1e-45")).unwrap() + 1;
    assert!(e.starts_with(&format!("case.toml:{line}:")), "{e}");
}

/// Item 13 and 9: geometry minimums and extents are validated with the key named: the documented
/// minimum (3 per axis) works when the spacings are within a factor 6 (docs/robustness.md), and
/// uneven lattices (`nx = 3` with the default width, `ny` 3 to 5) or extents of 1e308 or 1e-323
/// (which used to hang the operator build) are refused at the key instead of failing at particle 0.
#[test]
fn item_13_geometry_minimums_and_extents() {
    let spec = text("specimen_2d.toml");
    refused(&spec, &["geometry.nx=3"], &["geometry.nx", "ratio"]);
    for ny in ["3", "4", "5"] {
        refused(&spec, &[&format!("geometry.ny={ny}")], &["geometry.ny", "ratio"]);
    }
    refused(&spec, &["geometry.width=1e308"], &["geometry.width", "1e6"]);
    let bar = text("bar_elastic.toml");
    refused(&bar, &["geometry.length=1e-323", "geometry.particles=3", "time.allow_unstable=true"], &["geometry.length"]);
    // The minimum works: 3 x 3 with equal spacings, and the largest allowed ratio, run to the end.
    for set in [
        vec!["geometry.nx=3", "geometry.ny=3", "geometry.width=1.0"],
        vec!["geometry.nx=3", "geometry.ny=13", "geometry.width=1.0", "kernel.h_over_dx=0.5"],
        vec!["geometry.nx=13", "geometry.ny=3", "geometry.height=1.0", "geometry.width=1.0", "kernel.h_over_dx=0.5"],
    ] {
        let mut set = set.clone();
        set.extend(["time.end=1e-3", "output.interval=1e-3", "time.dt=1e-5"]);
        let dir = tmp("minimum");
        let (code, err, _) = run("specimen_2d.toml", &dir, &set);
        assert_eq!(code, Some(0), "{set:?}: {err}");
    }
}

/// Item 13: `bench --only nonexistent` exits 2 naming the valid workloads.
#[test]
fn item_13_bench_only_unknown_workload() {
    let o = tsph(&["bench", "--quick", "--only", "nonexistent", "--cases", cases().to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("nonexistent") && err.contains("bar_1d"), "{err}");
}

/// `tsph args...` under `ulimit -v kb` (a shell sets the limit, then runs the binary).
fn limited(kb: u64, args: &[&str]) -> std::process::Child {
    let script = format!("ulimit -v {kb} && exec \"$0\" \"$@\"");
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_tsph"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Item 11: the host allocates what the case needs. Under a 600 MB address-space limit the
/// paper's specimen runs (it used to abort reserving the full 0.9 GB capacity) with the same
/// checksum as without the limit; a case that needs the full capacity fails with a clear error
/// and exit 1 (not the allocator's abort); a valid 1e8-step run does not reserve its 3.2 GB of
/// history up front (it is still running after a second, then killed).
#[test]
fn item_11_allocation_fits_the_case_and_failure_is_an_error() {
    let spec = cases().join("specimen_2d.toml");
    let spec = spec.to_str().unwrap();
    let a = tmp("ulimit_a");
    let o = limited(600_000, &["run", spec, "--out", a.to_str().unwrap()]).wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let b = tmp("ulimit_b");
    let o2 = tsph(&["run", spec, "--out", b.to_str().unwrap()]);
    assert!(o2.status.success());
    let sum = |d: &Path| {
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
        v["checksum"].as_str().unwrap().to_string()
    };
    assert_eq!(sum(&a), sum(&b));

    let c = tmp("ulimit_c");
    let o = limited(
        600_000,
        &["run", spec, "--out", c.to_str().unwrap(), "--set", "geometry.nx=201", "--set", "geometry.ny=401", "--set", "time.dt=4e-6", "--set", "time.end=8e-6"],
    )
    .wait_with_output()
    .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("out of memory") && err.contains("MB"), "{err}");

    let bar = cases().join("bar_elastic.toml");
    let d = tmp("ulimit_d");
    let mut child = limited(600_000, &["run", bar.to_str().unwrap(), "--out", d.to_str().unwrap(), "--set", "time.end=5000.0"]);
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let still = child.try_wait().unwrap();
    let _ = child.kill();
    let o = child.wait_with_output().unwrap();
    let _ = std::fs::remove_dir_all(&d);
    assert!(still.is_none(), "the 1e8-step run stopped early: {}", String::from_utf8_lossy(&o.stderr));
}

/// Item 13 (same kind, unseen): resource limits named at their key: a snapshot interval that asks
/// for a file per step of a long run, more than 1000 probes.
#[test]
fn item_13_resource_limits() {
    let spec = text("specimen_2d.toml");
    refused(&spec, &["output.interval=1e-300", "time.end=1.0"], &["output.interval", "snapshots"]);
    let bar = text("bar_elastic.toml");
    let mut many = bar.clone();
    for k in 0..1001 {
        many.push_str(&format!("\n[[probe]]\nname = \"p{k}\"\nfield = \"v\"\nx = 0.5\n"));
    }
    refused(&many, &[], &["probe.name", "at most 1000"]);
}

/// Items 6 and 13 (same kinds, unseen): `time.dt` longer than `time.end` is refused at the key
/// (it ran 0 steps and wrote an infinite Courant number); a very stiff bar (`young = 1e300`, wave
/// speed 2e148 m/s, 1e144 reflections per millisecond) neither hangs the exact solution's image
/// sum (skipped beyond 1e9 image evaluations) nor finishes: it blows up at step 1.
#[test]
fn unseen_dt_beyond_end_and_a_stiff_bar() {
    let bar = text("bar_elastic.toml");
    refused(&bar, &["time.dt=1e308", "time.allow_unstable=true"], &["time.dt", "longer than time.end"]);
    let dir = tmp("stiff");
    let t0 = std::time::Instant::now();
    let (code, err, s) = run("bar_elastic.toml", &dir, &["material.young=1e300", "time.allow_unstable=true"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("blow-up"), "{err}");
    assert!(t0.elapsed().as_secs() < 30, "took {:?}", t0.elapsed());
    assert_eq!(s.unwrap()["complete"], false);
}
