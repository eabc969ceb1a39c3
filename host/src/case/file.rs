//! Case files: TOML, strongly typed, every key checked before anything runs.

use serde::Deserialize;
use std::fmt;
use std::path::Path;

/// A bad input: what is wrong and where. Exit code 2.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// Where: `file:line` or `file` or `--set`.
    pub location: String,
    /// What is wrong and what would be valid.
    pub message: String,
}

/// Longest line of a message as displayed: longer lines (a huge value echoed by the TOML parser,
/// say) are cut.
pub const LINE_MAX: usize = 300;

fn cut(s: &str) -> String {
    s.lines()
        .map(|l| {
            let n = l.chars().count();
            if n > LINE_MAX {
                format!("{}... ({n} characters)", l.chars().take(LINE_MAX).collect::<String>())
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let m = cut(&self.message);
        if self.location.is_empty() {
            write!(f, "{m}")
        } else {
            write!(f, "{}: {m}", cut(&self.location))
        }
    }
}

impl std::error::Error for InputError {}

/// `[case]`
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CaseSection {
    /// `bar1d` (later `specimen2d`).
    pub kind: String,
    /// `tsph` (later `tg`, `newmark`).
    #[serde(default = "default_method")]
    pub method: String,
    /// Name used in outputs; default: the file stem.
    pub name: Option<String>,
    /// `f64` (default) or `f32`.
    #[serde(default = "default_precision")]
    pub precision: String,
}

fn default_method() -> String {
    "tsph".into()
}
fn default_precision() -> String {
    "f64".into()
}

/// `[geometry]`
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Bar length [m] (bar1d).
    pub length: Option<f64>,
    /// Real particles of the bar (bar1d).
    pub particles: Option<i64>,
    /// Specimen width along x [m] (specimen2d).
    pub width: Option<f64>,
    /// Specimen height along y [m] (specimen2d).
    pub height: Option<f64>,
    /// Real particles along x (specimen2d).
    pub nx: Option<i64>,
    /// Real particles along y (specimen2d).
    pub ny: Option<i64>,
    /// Block depth along z [m] (block3d).
    pub depth: Option<f64>,
    /// Real particles along z (block3d).
    pub nz: Option<i64>,
}

/// `[output]`
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Time between VTU snapshots [s] (specimen2d; default: end / 10).
    pub interval: Option<f64>,
    /// Displacement magnification of the deformed-configuration plot (default 10).
    pub magnify: Option<f64>,
    /// VTU encoding: `"binary"` (zlib-compressed, appended; the default) or `"ascii"`.
    pub vtu: Option<String>,
    /// The plane `z = plane_z` [m] of the `plane.svg` map (block3d; default: depth / 2).
    pub plane_z: Option<f64>,
    /// The field of the `plane.svg` map (block3d; default `syy`).
    pub plane_field: Option<String>,
    /// Precision of the VTU's float arrays: `"f32"` (the default) or `"f64"` (bit for bit the
    /// values of `fields.csv`).
    pub vtu_precision: Option<String>,
    /// Draw the outward normals of the surface particles in `body.svg` (2D and 3D; default
    /// false).
    pub normals: Option<bool>,
}

/// `[material]`
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    /// kg/m^3
    pub density: f64,
    /// Pa
    pub young: f64,
    /// Poisson's ratio (2D only).
    #[serde(default)]
    pub poisson: Option<f64>,
    /// `elastic` or `perzyna`.
    pub model: String,
    /// Pa
    pub yield_stress: Option<f64>,
    /// Pa (negative: softening)
    pub hardening: Option<f64>,
    /// 1/s
    pub fluidity: Option<f64>,
    /// N
    pub exponent: Option<f64>,
    /// Pa, floor of the softened yield stress (0: softening to zero is an error).
    pub residual_yield: Option<f64>,
    /// `[[material]]` entries only: the material's name (unique).
    pub name: Option<String>,
    /// `[[material]]` entries only (2D, 3D): the `[[region]]` the material fills.
    pub region: Option<String>,
    /// `[[material]]` entries only (bar): the interval `[a, b]` of x the material fills \[m\].
    pub x: Option<Vec<f64>>,
    /// `[[material]]` entries only: where two materials' regions overlap, the higher priority
    /// wins (default 0; an overlap of equal priorities is refused).
    pub priority: Option<i64>,
}

/// `[material]` (one material, the whole body) or `[[material]]` entries (several, each with
/// its region): the first is material 0, and the fields of `[material]` read through `Deref`.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialList {
    /// The materials in the order written (never empty).
    pub entries: Vec<MaterialSection>,
    /// Written as `[[material]]` entries (an array of tables), not as one `[material]` table.
    pub array: bool,
}

impl std::ops::Deref for MaterialList {
    type Target = MaterialSection;
    fn deref(&self) -> &MaterialSection {
        // Never empty: deserialisation refuses an empty array.
        &self.entries[0]
    }
}

impl<'de> Deserialize<'de> for MaterialList {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = MaterialList;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a [material] table or [[material]] entries")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<MaterialList, A::Error> {
                let m = MaterialSection::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
                Ok(MaterialList { entries: vec![m], array: false })
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<MaterialList, A::Error> {
                let mut entries = Vec::new();
                while let Some(m) = seq.next_element::<MaterialSection>()? {
                    entries.push(m);
                }
                if entries.is_empty() {
                    return Err(serde::de::Error::custom("`material` needs at least one entry"));
                }
                Ok(MaterialList { entries, array: true })
            }
        }
        d.deserialize_any(V)
    }
}

/// `[loading]`
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Loading {
    /// m/s, imposed while t <= duration.
    pub velocity: f64,
    /// s
    pub duration: f64,
}

/// `[time]`
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// s; exactly one of `dt` and `courant`.
    pub dt: Option<f64>,
    /// The step as this fraction of the method's stability limit (`dt = courant * limit`, in
    /// (0, 1]); exactly one of `dt` and `courant`.
    pub courant: Option<f64>,
    /// s
    pub end: f64,
    /// Accept a time step above the stability limit.
    #[serde(default)]
    pub allow_unstable: bool,
}

impl Time {
    /// The time step [s]: `dt` (NaN when it is not given: validation resolves `courant` into
    /// `dt` before anything reads it, [`crate::case::setup::prepare`]).
    pub fn dt(&self) -> f64 {
        self.dt.unwrap_or(f64::NAN)
    }
}

/// `[kernel]`
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct KernelSection {
    /// h0/dx.
    #[serde(default = "default_h")]
    pub h_over_dx: f64,
    /// `linear` (default) or `shepard` (eq. 28 as printed).
    #[serde(default = "default_interp")]
    pub interpolation: String,
    /// `difference` (default) or `printed` (eq. 29 as printed).
    #[serde(default = "default_grad")]
    pub gradient: String,
    /// Supports of the real particles on symmetry faces: `auto` (default: `mirror` with a
    /// limiter, `grow` with `limiter = "none"`), `mirror` or `grow`.
    #[serde(default = "default_symmetry")]
    pub symmetry: String,
    /// The kernel's extension to several dimensions: `radial` (default, eq. 24) or `product`
    /// (separable: a 3D slab computes the 2D problem exactly).
    #[serde(default = "default_shape")]
    pub shape: String,
}

fn default_h() -> f64 {
    0.6
}
fn default_interp() -> String {
    "linear".into()
}
fn default_grad() -> String {
    "difference".into()
}
fn default_symmetry() -> String {
    "auto".into()
}
fn default_shape() -> String {
    "radial".into()
}

impl Default for KernelSection {
    fn default() -> Self {
        KernelSection {
            h_over_dx: default_h(),
            interpolation: default_interp(),
            gradient: default_grad(),
            symmetry: default_symmetry(),
            shape: default_shape(),
        }
    }
}

/// `[scheme]`: the time-stepping scheme's options.
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct SchemeSection {
    /// Shock capturing of the half step: `none` (the paper's scheme), `smooth` (= `default`: the
    /// superbee / MC limiter only at detected jumps, elsewhere second order; monotone fronts, keeps
    /// smooth peaks and never gains energy in the measured tests), `monotone` (superbee / MC
    /// everywhere: the sharpest fronts, gains energy in freely ringing bodies), or a named limiter
    /// `minmod`, `van_leer`, `mc`, `superbee`. Default: `smooth` for `tsph`, `none` for `tg` and
    /// `newmark`.
    pub limiter: Option<String>,
}

/// `[fem]`: Taylor-Galerkin options (`case.method = "tg"`).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FemSection {
    /// `consistent` (default, the paper's) or `lumped`.
    #[serde(default = "default_mass")]
    pub mass: String,
    /// Jacobi stopping tolerance (relative change of the increment).
    #[serde(default = "default_tol")]
    pub jacobi_tolerance: f64,
    /// Most Jacobi iterations per step.
    #[serde(default = "default_iters")]
    pub jacobi_max_iterations: i64,
    /// `up` (default: cells split along "/") or `down` ("\\").
    #[serde(default = "default_diag")]
    pub diagonal: String,
}

fn default_mass() -> String {
    "consistent".into()
}
fn default_tol() -> f64 {
    1e-10
}
fn default_iters() -> i64 {
    200
}
fn default_diag() -> String {
    "up".into()
}

impl Default for FemSection {
    fn default() -> Self {
        FemSection {
            mass: default_mass(),
            jacobi_tolerance: default_tol(),
            jacobi_max_iterations: default_iters(),
            diagonal: default_diag(),
        }
    }
}

/// `[[probe]]`
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProbeSection {
    /// Column name in `history.csv`. `sigma_L` and `v_mid` are predefined for the bar.
    pub name: String,
    /// `sxx`/`sigma`, `vx`/`v`, `evp`, ...; needed unless the name is predefined.
    pub field: Option<String>,
    /// Reference position [m]; needed unless the name is predefined.
    pub x: Option<f64>,
    /// Reference position along y [m] (specimen2d).
    pub y: Option<f64>,
    /// Reference position along z [m] (block3d).
    pub z: Option<f64>,
    /// Face of a reaction probe (`field = "force"` or `"traction"`), instead of a position.
    pub face: Option<String>,
    /// An expected curve for the probe, `reference = { value = ..., time = { ... } }`.
    pub reference: Option<ReferenceSection>,
}

/// `reference = { value = ..., shift = ..., end = ..., time = { ... } }` of a probe: the curve
/// `value f(t - shift)` (zero before `shift`) the probe is compared with up to `end`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSection {
    /// The curve's value, in the probe's unit, times the time function.
    pub value: f64,
    /// s: the time function is shifted by `shift` (default 0).
    pub shift: Option<f64>,
    /// s: the comparison window ends here (default: the end of the run).
    pub end: Option<f64>,
    /// The time function (default `constant`).
    pub time: Option<TimeSection>,
}

/// `[[boundary]]`: one condition on one face, or on part of it (docs/case-files.md).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoundarySection {
    /// `x-`, `x+` (all kinds), `y-`, `y+` (2D kinds); empty when the entry names a `surface`.
    #[serde(default)]
    pub face: String,
    /// Instead of `face`: the `[[region]]` whose part of the body's surface the condition acts
    /// on (2D and 3D bodies, `[body]`).
    pub surface: Option<String>,
    /// `free`, `fixed`, `symmetry`, `velocity`, `traction` or `absorbing`.
    #[serde(rename = "type")]
    pub kind: String,
    /// Normal component: velocity along the outward normal [m/s] or normal traction, tension
    /// positive [Pa]; times the time function.
    pub normal: Option<f64>,
    /// Tangential component along the positive other axis: velocity [m/s] or traction [Pa];
    /// in 3D two numbers, along the face's first and second other axis.
    pub shear: Option<Numbers>,
    /// Time function (default: constant).
    pub time: Option<TimeSection>,
    /// Part of the face: `[lo, hi]` along the other axis [m] (2D kinds); in 3D
    /// `[[lo, hi], [lo, hi]]` along the face's first and second other axis.
    pub range: Option<Ranges>,
}

/// One number, or a list of numbers (`shear = 0.0` or, in 3D, `shear = [t1, t2]`).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Numbers {
    /// One number.
    One(f64),
    /// A list.
    Many(Vec<f64>),
}

impl Numbers {
    /// The numbers as a list.
    pub fn list(&self) -> Vec<f64> {
        match self {
            Numbers::One(x) => vec![*x],
            Numbers::Many(v) => v.clone(),
        }
    }
}

/// `range = [lo, hi]` (2D) or `range = [[lo, hi], [lo, hi]]` (3D).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Ranges {
    /// One interval.
    One(Vec<f64>),
    /// One interval per other axis (3D).
    Many(Vec<Vec<f64>>),
}

/// A time function, `time = { shape = ..., ... }`: a dimensionless factor of the values.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeSection {
    /// `constant`, `pulse`, `ramp`, `table`, `ricker` or `sine`.
    pub shape: String,
    /// s (pulse)
    pub duration: Option<f64>,
    /// s (ramp)
    pub rise: Option<f64>,
    /// s (table)
    pub t: Option<Vec<f64>>,
    /// factors at `t` (table)
    pub value: Option<Vec<f64>>,
    /// Hz (ricker, sine)
    pub frequency: Option<f64>,
    /// s (ricker)
    pub delay: Option<f64>,
    /// periods (sine, default 1)
    pub cycles: Option<f64>,
}

/// `[initial]`: a uniform initial state; or one `[[initial]]` entry, the state of a region.
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    /// m/s, one component per axis.
    pub velocity: Option<Vec<f64>>,
    /// Pa, tension positive.
    pub stress: Option<StressSection>,
    /// `[[initial]]` entries only (2D, 3D): the `[[region]]` that starts in this state.
    pub region: Option<String>,
    /// `[[initial]]` entries only (bar): the interval `[a, b]` of x that starts in this state
    /// \[m\].
    pub x: Option<Vec<f64>>,
}

/// `[initial]` (a uniform state) or `[[initial]]` entries (the states of regions).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InitialList {
    /// The entries in the order written (one for `[initial]`).
    pub entries: Vec<InitialSection>,
    /// Written as `[[initial]]` entries (an array of tables).
    pub array: bool,
}

impl<'de> Deserialize<'de> for InitialList {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = InitialList;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an [initial] table or [[initial]] entries")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<InitialList, A::Error> {
                let m = InitialSection::deserialize(serde::de::value::MapAccessDeserializer::new(map))?;
                Ok(InitialList { entries: vec![m], array: false })
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<InitialList, A::Error> {
                let mut entries = Vec::new();
                while let Some(m) = seq.next_element::<InitialSection>()? {
                    entries.push(m);
                }
                if entries.is_empty() {
                    return Err(serde::de::Error::custom("`initial` needs at least one entry"));
                }
                Ok(InitialList { entries, array: true })
            }
        }
        d.deserialize_any(V)
    }
}

/// `stress = { xx = ..., yy = ..., zz = ..., xy = ... }` [Pa], tension positive; missing: 0.
#[derive(Debug, Clone, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct StressSection {
    /// Pa
    pub xx: Option<f64>,
    /// Pa (2D)
    pub yy: Option<f64>,
    /// Pa (2D, plane strain out-of-plane stress)
    pub zz: Option<f64>,
    /// Pa (2D)
    pub xy: Option<f64>,
    /// Pa (3D)
    pub yz: Option<f64>,
    /// Pa (3D)
    pub zx: Option<f64>,
}

/// A whole case file.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// `[case]`
    pub case: CaseSection,
    /// `[geometry]`
    pub geometry: Geometry,
    /// `[material]`, or `[[material]]` entries for a body of several materials.
    pub material: MaterialList,
    /// `[loading]`: shorthand for the kind's paper conditions (needed unless `[[boundary]]`).
    pub loading: Option<Loading>,
    /// `[[boundary]]`
    #[serde(default)]
    pub boundary: Vec<BoundarySection>,
    /// `[initial]`, or `[[initial]]` entries for the states of regions.
    pub initial: Option<InitialList>,
    /// `[time]`
    pub time: Time,
    /// `[kernel]`
    #[serde(default)]
    pub kernel: KernelSection,
    /// `[output]`
    #[serde(default)]
    pub output: OutputSection,
    /// `[fem]`
    pub fem: Option<FemSection>,
    /// `[scheme]`
    #[serde(default)]
    pub scheme: SchemeSection,
    /// `[[probe]]`
    #[serde(default)]
    pub probe: Vec<ProbeSection>,
    /// `[[region]]`: named shapes ([`crate::case::regions`]).
    #[serde(default)]
    pub region: Vec<crate::case::regions::RegionSection>,
    /// `[body]`: the region the body fills (default: the whole lattice box).
    pub body: Option<crate::case::regions::BodySection>,
    /// `[damping]`: mass-proportional damping (dynamic relaxation), off by default.
    pub damping: Option<DampingSection>,
}

/// `[damping]`
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DampingSection {
    /// The rate `alpha` of the body force `-rho alpha v` \[1/s\]; a mode of angular frequency
    /// `omega` is critically damped at `alpha = 2 omega`.
    pub rate: f64,
}

/// Applies one `--set KEY=VALUE` to a parsed document. `KEY` is `section.key`, or
/// `section[i].key` for the `i`-th (from 0) table of an array of tables (`boundary[0].normal`,
/// `probe[1].x`); further dotted parts reach into inline tables (`boundary[0].time.frequency`).
/// `VALUE` is one TOML value on one line (a bare word that is not valid TOML is taken as a
/// string); anything after it, a second line or a table header, is refused.
pub fn apply_override(doc: &mut toml::Table, spec: &str) -> Result<(), InputError> {
    let err = |m: String| InputError {
        location: format!("--set {}", clip(spec)),
        message: m,
    };
    let (key, raw) = spec
        .split_once('=')
        .ok_or_else(|| err("expected section.key=value".into()))?;
    let key = key.trim();
    let raw = raw.trim();
    if raw.contains(['\n', '\r']) {
        return Err(err("a --set value must be one TOML value on one line; give each key its own --set".into()));
    }
    let (first, index, rest) = split_set_key(key).ok_or_else(|| {
        err(format!(
            "key `{}` must be `section.key` or `section[i].key` (for example `time.dt` or `boundary[0].normal`)",
            clip(key)
        ))
    })?;
    let value: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => {
            let v = t.remove("v").unwrap_or(toml::Value::String(raw.into()));
            if !t.is_empty() {
                return Err(err("a --set value must be one TOML value, nothing after it".into()));
            }
            v
        }
        Err(_) if raw.chars().any(char::is_control) => {
            return Err(err("a --set value must not hold control characters".into()));
        }
        Err(_) => toml::Value::String(raw.into()),
    };
    let section = match index {
        None => doc.entry(first.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new())),
        Some(i) => {
            let Some(array) = doc.get_mut(first).and_then(|v| v.as_array_mut()) else {
                return Err(err(format!("`{first}` is not an array of tables ([[{first}]]) in this case file")));
            };
            let n = array.len();
            array.get_mut(i).ok_or_else(|| {
                err(format!(
                    "`{first}[{i}]`: the case file has {n} [[{first}]] table{} (indices 0 to {}); --set changes a table, it does not add one",
                    if n == 1 { "" } else { "s" },
                    n.saturating_sub(1)
                ))
            })?
        }
    };
    let mut table = section;
    let mut at = match index {
        Some(i) => format!("{first}[{i}]"),
        None => first.to_string(),
    };
    for (k, part) in rest.iter().enumerate() {
        let Some(t) = table.as_table_mut() else {
            return Err(err(if index.is_none() && k == 0 {
                format!("`{at}` is not a table in this case file (an array of tables such as [[probe]] is set as `{at}[i].key`)")
            } else {
                format!("`{at}` is not a table in this case file")
            }));
        };
        if k + 1 == rest.len() {
            t.insert(part.to_string(), value);
            return Ok(());
        }
        at = format!("{at}.{part}");
        table = t.entry(part.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
    }
    Ok(())
}

/// The parts of a `--set` key: the section, the index of an array-of-tables entry if given
/// (`boundary[0]`), and the keys below (at least one); `None` if it is not of that form.
fn split_set_key(key: &str) -> Option<(&str, Option<usize>, Vec<&str>)> {
    let parts: Vec<&str> = key.split('.').collect();
    let valid = |p: &str| !p.is_empty() && p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if parts.len() < 2 || !parts[1..].iter().all(|p| valid(p)) {
        return None;
    }
    let (first, index) = match parts[0].split_once('[') {
        None => (parts[0], None),
        Some((name, i)) => {
            let i = i.strip_suffix(']')?;
            if i.is_empty() || !i.chars().all(|c| c.is_ascii_digit()) {
                return None;
            }
            (name, Some(i.parse().ok()?))
        }
    };
    valid(first).then_some((first, index, parts[1..].to_vec()))
}

/// `true` if one of `overrides` sets `key` (`section.key` or `section[i].key`).
fn sets(overrides: &[String], key: &str) -> bool {
    overrides.iter().any(|o| o.split('=').next().map(str::trim) == Some(key))
}

/// A number in short form for messages: plain below a million and down to 1e-4, else the
/// shortest exponent form that reads back to the same value (`1e308`, not 309 digits).
pub fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Most characters of a value echoed in a message.
pub const ECHO_MAX: usize = 64;

/// A value echoed in a message: at most [`ECHO_MAX`] characters, control characters escaped.
pub fn clip(s: &str) -> String {
    let n = s.chars().count();
    let mut o: String = s.chars().take(ECHO_MAX).flat_map(char::escape_debug).collect();
    if n > ECHO_MAX {
        o.push_str(&format!("... ({} characters in all)", n));
    }
    o
}

/// Splits a TOML key (`a.b`, `"a".b`, `'a' . "b"`) into its parts, unquoted.
fn key_parts(s: &str) -> Vec<String> {
    let mut parts = Vec::new();
    let mut cur = String::new();
    let mut quote: Option<char> = None;
    let mut chars = s.chars();
    while let Some(ch) = chars.next() {
        match (quote, ch) {
            (None, '"') | (None, '\'') => quote = Some(ch),
            (Some('"'), '\\') => {
                if let Some(n) = chars.next() {
                    cur.push(n);
                }
            }
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => cur.push(c),
            (None, '.') => parts.push(std::mem::take(&mut cur).trim().to_string()),
            (None, c) => cur.push(c),
        }
    }
    parts.push(cur.trim().to_string());
    parts
}

/// The part of `line` before the first `c` outside quotes, and whether `c` was found.
fn before_unquoted(line: &str, c: char) -> (&str, bool) {
    let mut quote: Option<char> = None;
    let mut escaped = false;
    for (i, ch) in line.char_indices() {
        match quote {
            Some(q) => {
                if escaped {
                    escaped = false;
                } else if ch == '\\' && q == '"' {
                    escaped = true;
                } else if ch == q {
                    quote = None;
                }
            }
            None if ch == c => return (&line[..i], true),
            None if ch == '"' || ch == '\'' => quote = Some(ch),
            None => {}
        }
    }
    (line, false)
}

/// 1-based line of `key` inside `[section]` of `text`, if it can be found.
pub fn locate(text: &str, section: &str, key: &str) -> Option<usize> {
    locate_in(text, section, None, key)
}

/// 1-based line of `key` in `[section]` of `text` (in the `index`-th `[[section]]` for an array
/// of tables), else the line of that section's header. Headers may carry comments; keys may be
/// quoted or dotted (`time.dt = ...` at the top level, `"dt" = ...` in `[time]`).
pub fn locate_in(text: &str, section: &str, index: Option<usize>, key: &str) -> Option<usize> {
    let mut current: Vec<String> = Vec::new();
    let mut seen = 0usize; // [[section]] headers seen so far
    let mut in_wanted = index.is_none();
    let mut header = None;
    let mut multiline = false;
    for (n, line) in text.lines().enumerate() {
        let l = line.trim();
        // Skip the body of multi-line strings (a `[` or `=` there is not TOML structure).
        let quotes = l.matches("\"\"\"").count() + l.matches("\'\'\'").count();
        if multiline {
            multiline = quotes % 2 == 0;
            continue;
        }
        if quotes % 2 == 1 {
            multiline = true;
        }
        if l.starts_with('#') || l.is_empty() {
            continue;
        }
        if let Some(rest) = l.strip_prefix("[[") {
            let (name, _) = before_unquoted(rest, ']');
            current = key_parts(name);
            if current.len() == 1 && current[0] == section {
                in_wanted = index.is_none_or(|k| k == seen);
                if in_wanted && header.is_none() {
                    header = Some(n + 1);
                }
                seen += 1;
            }
            continue;
        }
        if let Some(rest) = l.strip_prefix('[') {
            let (name, _) = before_unquoted(rest, ']');
            current = key_parts(name);
            if index.is_none() && current.len() == 1 && current[0] == section {
                header = header.or(Some(n + 1));
            }
            continue;
        }
        let (k, has_eq) = before_unquoted(l, '=');
        if !has_eq {
            continue;
        }
        let mut full = current.clone();
        full.extend(key_parts(k));
        if full.len() == 2 && full[0] == section && full[1] == key && (in_wanted || current.is_empty()) {
            return Some(n + 1);
        }
    }
    header
}

/// 1-based line of `key` inside the `index`-th (0-based) `[[section]]` of `text`, or of that
/// header when the key is not written there.
pub fn locate_entry(text: &str, section: &str, index: usize, key: &str) -> Option<usize> {
    let mut seen = 0usize;
    let mut header = None;
    for (n, line) in text.lines().enumerate() {
        let l = line.trim();
        if l.starts_with('[') {
            if header.is_some() {
                break;
            }
            let name = l.trim_start_matches('[').trim_end_matches(']').trim();
            if l.starts_with("[[") && name == section {
                if seen == index {
                    header = Some(n + 1);
                }
                seen += 1;
            }
            continue;
        }
        if header.is_some() {
            if let Some((k, _)) = l.split_once('=') {
                if k.trim() == key {
                    return Some(n + 1);
                }
            }
        }
    }
    header
}

/// A case read from a file, with the text kept for error locations.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The case.
    pub case: Case,
    /// File name, for messages.
    pub file: String,
    /// File text.
    pub text: String,
    /// Overrides applied.
    pub overrides: Vec<String>,
}

impl Loaded {
    /// An error at `section.key`, located in the file when the key is written there.
    pub fn error_at(&self, section: &str, key: &str, message: String) -> InputError {
        self.error_located(section, None, key, message)
    }

    /// An error at `key` of the `index`-th (0-based) `[[probe]]` table, located at that table.
    pub fn error_at_probe(&self, index: usize, key: &str, message: String) -> InputError {
        let located = self.case.probe.len() > index;
        let mut e = self.error_located("probe", located.then_some(index), key, message);
        if !located {
            e.location = self.file.clone();
        }
        e
    }

    fn error_located(&self, section: &str, index: Option<usize>, key: &str, message: String) -> InputError {
        let set_key = match index {
            Some(i) => format!("{section}[{i}].{key}"),
            None => format!("{section}.{key}"),
        };
        let location = if sets(&self.overrides, &set_key) {
            format!("--set {set_key}")
        } else {
            match locate_in(&self.text, section, index, key) {
                Some(line) => format!("{}:{line}", self.file),
                None => self.file.clone(),
            }
        };
        InputError {
            location,
            message: format!("`{section}.{key}` {message}"),
        }
    }
}

impl Loaded {
    /// An error at `key` of the `index`-th (0-based) `[[section]]` entry, located in the file.
    pub fn error_in(&self, section: &str, index: usize, key: &str, message: String) -> InputError {
        let set_key = format!("{section}[{index}].{key}");
        let location = match locate_entry(&self.text, section, index, key) {
            _ if sets(&self.overrides, &set_key) => format!("--set {set_key}"),
            Some(line) => format!("{}:{line}", self.file),
            None => self.file.clone(),
        };
        InputError {
            location,
            message: format!("`{section}.{key}` (entry {} of [[{section}]]) {message}", index + 1),
        }
    }
}

/// Reads the regular file `path` (a link to one is followed), at most `max` bytes: a FIFO, a
/// device (`/dev/zero`), a socket or a directory is refused before it is opened, so that reading
/// never blocks on a FIFO nobody writes or runs on without end; a longer file is refused too.
pub fn read_regular(path: &Path, max: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let kind = |m: &std::fs::Metadata| -> std::io::Result<()> {
        use std::os::unix::fs::FileTypeExt;
        let t = m.file_type();
        let what = if t.is_dir() {
            "a directory"
        } else if t.is_fifo() {
            "a FIFO"
        } else if t.is_char_device() || t.is_block_device() {
            "a device"
        } else if t.is_socket() {
            "a socket"
        } else if !t.is_file() {
            "not a regular file"
        } else if m.len() > max {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("it is {} bytes, more than the {max} bytes allowed", m.len()),
            ));
        } else {
            return Ok(());
        };
        Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, format!("it is {what}, not a regular file")))
    };
    kind(&std::fs::metadata(path)?)?;
    let f = std::fs::File::open(path)?;
    // The file opened is checked again (it may have been swapped since), and read to `max` only.
    kind(&f.metadata()?)?;
    let mut b = Vec::new();
    f.take(max + 1).read_to_end(&mut b)?;
    if b.len() as u64 > max {
        return Err(std::io::Error::new(std::io::ErrorKind::InvalidData, format!("it is more than the {max} bytes allowed")));
    }
    Ok(b)
}

/// Reads and parses a case file, applying `--set` overrides. The file must be a regular file of
/// at most [`crate::case::limits::CASE_FILE_MAX`] bytes of UTF-8.
pub fn load(path: &Path, overrides: &[String]) -> Result<Loaded, InputError> {
    let file = path.display().to_string();
    let err = |m: String| InputError {
        location: file.clone(),
        message: format!("cannot read the case file: {m}"),
    };
    let bytes = read_regular(path, crate::case::limits::CASE_FILE_MAX).map_err(|e| err(e.to_string()))?;
    let text = String::from_utf8(bytes).map_err(|_| err("it is not UTF-8 text".into()))?;
    parse(file, text, overrides)
}

/// Parses case text (as read from `file`), applying `--set` overrides.
pub fn parse(file: String, text: String, overrides: &[String]) -> Result<Loaded, InputError> {
    let syntax = |e: toml::de::Error| InputError {
        location: file.clone(),
        message: e.to_string().trim_end().to_string(),
    };
    // Parse the file as written first, so that errors carry its line numbers.
    let mut doc: toml::Table = toml::from_str(&text).map_err(syntax)?;
    let case: Case = if overrides.is_empty() {
        toml::from_str(&text).map_err(syntax)?
    } else {
        // The overrides may supply keys the file lacks: the file alone need not be complete.
        for o in overrides {
            apply_override(&mut doc, o)?;
        }
        Case::deserialize(doc).map_err(|e| match toml::from_str::<Case>(&text) {
            // The file alone has the same problem: report it at the file's line.
            Err(fe) if fe.message() == e.message() => syntax(fe),
            _ => InputError {
                location: format!("--set {}", overrides.join(" --set ")),
                message: e.to_string().trim_end().to_string(),
            },
        })?
    };
    Ok(Loaded {
        case,
        file,
        text,
        overrides: overrides.to_vec(),
    })
}
