//! The case-file reference in `docs/guide.md` cannot drift from the parser: every key the parser
//! accepts has a row there (or, for keys documented elsewhere, a mention in
//! `docs/case-files.md`), and every row names a key the parser accepts.
//!
//! The expected keys come from the parser itself, not from a list kept here: a case file with an
//! unknown key in a section is refused with serde's "unknown field `x`, expected one of `a`, `b`"
//! message, which lists every field the section's type accepts.

use std::collections::BTreeSet;
use std::path::Path;

use tsph_host::case::file::parse;

/// The fields serde lists as expected in the error for an unknown key placed as `text`.
fn expected_fields(text: &str) -> Vec<String> {
    let err = match parse("probe.toml".into(), text.into(), &[]) {
        Ok(_) => panic!("`{text}` was accepted: the unknown key should have been refused"),
        Err(e) => e.message,
    };
    let tail = err
        .split_once("expected")
        .unwrap_or_else(|| panic!("no list of expected fields in `{err}`"))
        .1;
    // "one of `a`, `b`, `c`" or "`a`" (one field).
    let names: Vec<String> = tail
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect();
    assert!(!names.is_empty(), "no field names in `{err}`");
    names
}

/// Every `section.key` the parser accepts; `[[probe]]` keys as `probe.key`.
fn accepted_keys() -> BTreeSet<String> {
    let sections = expected_fields("zz_not_a_key = 1\n");
    for s in ["case", "geometry", "material", "loading", "time", "kernel", "output", "fem", "probe"] {
        assert!(sections.contains(&s.to_string()), "section `{s}` not in {sections:?}");
    }
    let mut keys = BTreeSet::new();
    for s in &sections {
        let header = if s == "probe" || s == "boundary" || s == "region" { format!("[[{s}]]") } else { format!("[{s}]") };
        for k in expected_fields(&format!("{header}\nzz_not_a_key = 1\n")) {
            keys.insert(format!("{s}.{k}"));
        }
    }
    keys
}

fn docs(name: &str) -> Option<String> {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs").join(name)).ok()
}

/// The text of the guide's `## Case-file reference` section, up to the next `## ` heading.
fn reference_section(guide: &str) -> &str {
    let start = guide
        .find("## Case-file reference")
        .expect("docs/guide.md has a `## Case-file reference` section");
    let section = &guide[start..];
    let end = section[3..].find("\n## ").map_or(section.len(), |e| e + 3);
    &section[..end]
}

/// The keys of the reference table in the guide: the first cell of rows that start with
/// "| `section.key` |".
fn documented_rows(guide: &str) -> BTreeSet<String> {
    reference_section(guide)
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split_once("` |"))
        .map(|(k, _)| k.to_string())
        .filter(|k| k.contains('.'))
        .collect()
}

#[test]
fn parser_lists_the_known_sections_and_keys() {
    // The probe of the parser itself: a few keys that certainly exist must be found, so that a
    // change of serde's message format fails here rather than passing an empty comparison.
    let keys = accepted_keys();
    for k in ["case.kind", "time.dt", "material.young", "probe.name", "fem.mass"] {
        assert!(keys.contains(k), "`{k}` not among the parsed keys {keys:?}");
    }
    assert!(keys.len() >= 30, "only {} keys found: {keys:?}", keys.len());
}

#[test]
fn every_accepted_key_is_in_the_reference() {
    let guide = docs("guide.md").expect("docs/guide.md exists");
    let rows = documented_rows(&guide);
    // Other documents may describe keys of their own (face conditions, ...): a key counts as
    // documented there when `section.key` appears in backticks.
    let extra = docs("case-files.md").unwrap_or_default();
    let missing: Vec<String> = accepted_keys()
        .into_iter()
        .filter(|k| !rows.contains(k) && !extra.contains(&format!("`{k}`")))
        .collect();
    assert!(
        missing.is_empty(),
        "keys the parser accepts but docs/guide.md's case-file reference (or docs/case-files.md) \
         does not describe: {missing:?}"
    );
}

#[test]
fn every_reference_row_is_a_key_the_parser_accepts() {
    let guide = docs("guide.md").expect("docs/guide.md exists");
    let keys = accepted_keys();
    let stale: Vec<String> = documented_rows(&guide)
        .into_iter()
        .filter(|k| !keys.contains(k))
        .collect();
    assert!(stale.is_empty(), "docs/guide.md documents keys the parser refuses: {stale:?}");
}

#[test]
fn every_reference_row_has_type_default_requirement_and_example() {
    let guide = docs("guide.md").expect("docs/guide.md exists");
    for line in reference_section(&guide).lines().filter(|l| l.starts_with("| `") && l.contains('.')) {
        let cells: Vec<&str> = line.trim_matches('|').split(" | ").map(str::trim).collect();
        assert_eq!(cells.len(), 6, "row needs key, type, default, required, meaning, example: {line}");
        assert!(cells.iter().all(|c| !c.is_empty()), "empty cell in {line}");
        let key = cells[0].trim_matches('`');
        let short = key.rsplit('.').next().unwrap_or(key);
        assert!(
            cells[5].contains(&format!("{short} =")),
            "the example of `{key}` does not set it: {line}"
        );
    }
}
