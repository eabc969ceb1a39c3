//! Case keys as `Case.set` and `Case.get` take them: dotted names with entries of arrays of
//! tables, `material.young`, `boundary[0].normal`, `boundary[1].time.duration`, `probe[2]`.

/// One step of a key.
#[derive(Debug, Clone, PartialEq)]
pub enum Part {
    /// A table's key.
    Name(String),
    /// An array's entry (0-based).
    Index(usize),
}

/// The parts of `key`, or what is wrong with it.
pub fn parse(key: &str) -> Result<Vec<Part>, String> {
    let bad = |why: &str| format!("key `{key}` {why} (keys look like `material.young` or `boundary[0].normal`)");
    let mut parts = Vec::new();
    for seg in key.split('.') {
        let (name, mut rest) = match seg.find('[') {
            Some(i) => (&seg[..i], &seg[i..]),
            None => (seg, ""),
        };
        let name = name.trim();
        if name.is_empty() {
            return Err(bad("has an empty name"));
        }
        if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(bad(&format!("has `{name}`: names are of A-Z, a-z, 0-9, `_`, `-`")));
        }
        parts.push(Part::Name(name.to_string()));
        while !rest.is_empty() {
            let inner = rest.strip_prefix('[').and_then(|r| r.split_once(']')).ok_or_else(|| bad("has an unclosed `[`"))?;
            let i: usize = inner.0.trim().parse().map_err(|_| bad(&format!("has `[{}]`: an entry is a number from 0", inner.0)))?;
            parts.push(Part::Index(i));
            rest = inner.1;
        }
    }
    Ok(parts)
}

/// `true` for `section.key`, the keys `tsph run --set` takes.
pub fn plain(key: &str) -> bool {
    matches!(parse(key).as_deref(), Ok([Part::Name(_), Part::Name(_)]))
}

fn show(parts: &[Part]) -> String {
    let mut s = String::new();
    for p in parts {
        match p {
            Part::Name(n) if s.is_empty() => s.push_str(n),
            Part::Name(n) => {
                s.push('.');
                s.push_str(n);
            }
            Part::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Sets `key` in `doc` to `value`: tables on the way are made if missing; an array's entry must
/// exist, or be one past the last (appended).
pub fn set(doc: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts = parse(key)?;
    let mut here = toml::Value::Table(std::mem::take(doc));
    let r = set_in(&mut here, &parts, 0, value);
    if let toml::Value::Table(t) = here {
        *doc = t;
    }
    r
}

fn set_in(here: &mut toml::Value, parts: &[Part], at: usize, value: toml::Value) -> Result<(), String> {
    let last = at + 1 == parts.len();
    let what = show(&parts[..at]);
    match (&parts[at], here) {
        (Part::Name(n), toml::Value::Table(t)) => {
            if last {
                t.insert(n.clone(), value);
                return Ok(());
            }
            let next = t.entry(n.clone()).or_insert_with(|| match parts[at + 1] {
                Part::Name(_) => toml::Value::Table(toml::Table::new()),
                Part::Index(_) => toml::Value::Array(Vec::new()),
            });
            set_in(next, parts, at + 1, value)
        }
        (Part::Index(i), toml::Value::Array(a)) => {
            let i = *i;
            if i > a.len() || (i == a.len() && !last) {
                let header = show(&parts[..at]);
                return Err(format!(
                    "`{}[{i}]`: the case has {} entr{} of `{header}` (0 to {}{})",
                    header,
                    a.len(),
                    if a.len() == 1 { "y" } else { "ies" },
                    a.len().saturating_sub(1),
                    if last { format!("; {} appends one", a.len()) } else { String::new() }
                ));
            }
            if i == a.len() {
                a.push(value);
                return Ok(());
            }
            if last {
                a[i] = value;
                return Ok(());
            }
            set_in(&mut a[i], parts, at + 1, value)
        }
        (Part::Name(_), v) => Err(format!("`{what}` is a {}, not a table", v.type_str())),
        (Part::Index(_), v) => Err(format!("`{what}` is a {}, not an array", v.type_str())),
    }
}

/// The value at `key` in `doc`.
pub fn get<'a>(doc: &'a toml::Table, key: &str) -> Result<&'a toml::Value, String> {
    let parts = parse(key)?;
    let missing = || format!("the case has no `{key}` (defaults are not filled in)");
    let Some(Part::Name(first)) = parts.first() else { return Err(missing()) };
    let mut v = doc.get(first).ok_or_else(missing)?;
    for p in &parts[1..] {
        v = match (p, v) {
            (Part::Name(n), toml::Value::Table(t)) => t.get(n),
            (Part::Index(i), toml::Value::Array(a)) => a.get(*i),
            _ => None,
        }
        .ok_or_else(missing)?;
    }
    Ok(v)
}
