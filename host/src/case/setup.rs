//! Validation of a loaded case into a [`Setup`] ready to run: every key checked, with the file,
//! line and key named in the error.

use crate::case::limits::{BAR_CAPACITY, BLOCK_CAPACITY, EXTENT_MAX, EXTENT_MIN, MAGNIFY_MAX, MAX_PROBES, MAX_SNAPSHOTS, MAX_STEPS, NAME_MAX, SPACING_RATIO_MAX, SPECIMEN_CAPACITY};
use crate::case::file::{clip, short, InputError, Loaded, MaterialSection, ProbeSection};
use std::path::Path;
use tsph::{
    Error as CoreError, Field, Gradient, Interpolation, Kernel, Material,
    Model, Perzyna, Problem, Real,
};

/// What a core error at setup most likely means in case-file terms.
pub fn setup_hint(e: &CoreError) -> &'static str {
    match e {
        CoreError::IllConditioned { .. } => {
            "; the lattice is too coarse or too uneven for the corrected kernels (geometry.nx, geometry.ny, kernel.h_over_dx)"
        }
        CoreError::Capacity { what: "neighbours of one particle", .. } => "; lower kernel.h_over_dx",
        _ => "",
    }
}

/// The body and its loading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geometry {
    /// 1D bar on `[0, length]`, pushed at `x = 0`, fixed at `x = length`.
    Bar {
        /// Length [m].
        length: f64,
        /// Real particles.
        particles: usize,
    },
    /// Plane-strain half specimen on `[0, width] x [0, height]` (section 4.2, as read in docs/method.md):
    /// `x = 0` symmetry axis, `x = width` free, `y = 0` fixed, `y = height` pressed down.
    Specimen {
        /// Width along x [m].
        width: f64,
        /// Height along y [m].
        height: f64,
        /// Real particles along x.
        nx: usize,
        /// Real particles along y.
        ny: usize,
    },
    /// 3D block on `[0, width] x [0, height] x [0, depth]`, loaded by its `[[boundary]]` entries.
    Block {
        /// Width along x [m].
        width: f64,
        /// Height along y [m].
        height: f64,
        /// Depth along z [m].
        depth: f64,
        /// Real particles along x.
        nx: usize,
        /// Real particles along y.
        ny: usize,
        /// Real particles along z.
        nz: usize,
    },
}

impl Geometry {
    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        match self {
            Geometry::Bar { .. } => 1,
            Geometry::Specimen { .. } => 2,
            Geometry::Block { .. } => 3,
        }
    }

    /// Case kind as written in case files.
    pub fn kind(&self) -> &'static str {
        match self {
            Geometry::Bar { .. } => "bar1d",
            Geometry::Specimen { .. } => "specimen2d",
            Geometry::Block { .. } => "block3d",
        }
    }

    /// Real particles (nodes) and virtual particles (Gauss points) of `method` on this geometry:
    /// Taylor-Galerkin has two triangles per cell in 2D.
    pub fn counts_for(&self, method: &Method) -> (usize, usize) {
        let (r, v) = self.counts();
        match (self, method) {
            (Geometry::Specimen { .. }, Method::Tg { .. }) => (r, 2 * v),
            _ => (r, v),
        }
    }

    /// Real and virtual particle counts of the lattice.
    pub fn counts(&self) -> (usize, usize) {
        match *self {
            Geometry::Bar { particles, .. } => (particles, particles - 1),
            Geometry::Specimen { nx, ny, .. } => (nx * ny, (nx - 1) * (ny - 1)),
            Geometry::Block { nx, ny, nz, .. } => (nx * ny * nz, (nx - 1) * (ny - 1) * (nz - 1)),
        }
    }

    /// Smallest particle spacing [m].
    pub fn min_spacing(&self) -> f64 {
        match *self {
            Geometry::Bar { length, particles } => length / (particles - 1) as f64,
            Geometry::Specimen {
                width,
                height,
                nx,
                ny,
            } => (width / (nx - 1) as f64).min(height / (ny - 1) as f64),
            Geometry::Block { width, height, depth, nx, ny, nz } => {
                (width / (nx - 1) as f64).min(height / (ny - 1) as f64).min(depth / (nz - 1) as f64)
            }
        }
    }
}

/// The numerical method of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Taylor-SPH.
    Tsph,
    /// Taylor-Galerkin FEM.
    Tg {
        /// Mass matrix.
        mass: tsph::Mass,
        /// Triangle diagonal (2D).
        diagonal: tsph::Diagonal,
    },
    /// Newmark average acceleration (bar only).
    Newmark,
}

impl Method {
    /// Name as written in case files.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Tsph => "tsph",
            Method::Tg { .. } => "tg",
            Method::Newmark => "newmark",
        }
    }

    /// Courant-number bound for stability, `c dt / dx`, if the method has one: 1 for TSPH and the
    /// lumped Taylor-Galerkin (the two-step Lax-Wendroff bound, von Neumann), `1/sqrt(3)` for the
    /// consistent-mass Taylor-Galerkin (the bound of Lax-Wendroff-Galerkin schemes with a
    /// consistent mass in 1D; measured on the 2D specimen too); none for Newmark's average
    /// acceleration (unconditionally stable).
    pub fn courant_limit(&self) -> Option<f64> {
        match self {
            Method::Tsph | Method::Tg { mass: tsph::Mass::Lumped, .. } => Some(1.0),
            Method::Tg { .. } => Some(1.0 / 3f64.sqrt()),
            Method::Newmark => None,
        }
    }
}

/// A probe as resolved from the case: name, field and reference position.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeSpec {
    /// Column name.
    pub name: String,
    /// Field.
    pub field: Field,
    /// Reference position [m] (unused components zero).
    pub x: [f64; 3],
    /// A reaction probe: the face, and `true` for the mean traction [Pa] instead of the total
    /// force [N per unit thickness in 2D; Pa in 1D] (normal component, tension positive).
    pub reaction: Option<(tsph::Face, bool)>,
    /// The expected curve given in the case file (`reference = { ... }`).
    pub reference: Option<crate::case::reference::ProbeReference>,
    /// A probe of the total strain: its component in the layout `xx, yy, zz, xy, yz, zx`
    /// (`field` is then unused).
    pub strain: Option<usize>,
}

/// A validated case.
#[derive(Debug, Clone)]
pub struct Setup {
    /// Case name.
    pub name: String,
    /// `f64` or `f32`.
    pub precision: String,
    /// Body and loading geometry.
    pub geometry: Geometry,
    /// Material in f64.
    pub material: Material<f64>,
    /// Imposed velocity [m/s] (bar: along +x at x = 0; specimen: downwards on the top face).
    pub v0: f64,
    /// Pulse duration [s].
    pub duration: f64,
    /// Time step [s].
    pub dt: f64,
    /// `time.courant`, when the step was taken from the stability limit (`dt = courant *
    /// limit`); `None` for a `time.dt` given.
    pub courant: Option<f64>,
    /// Steps to take.
    pub steps: u64,
    /// Kernel.
    pub kernel: Kernel<f64>,
    /// Probes.
    pub probes: Vec<ProbeSpec>,
    /// Mass-proportional damping rate \[1/s\] (`[damping] rate`; 0: none).
    pub damping: f64,
    /// Method.
    pub method: Method,
    /// Steps between VTU snapshots (specimen).
    pub vtu_every: u64,
    /// Displacement magnification of the deformed plot.
    pub magnify: f64,
    /// Write VTU snapshots as ASCII (`output.vtu = "ascii"`) instead of binary.
    pub vtu_ascii: bool,
    /// Write the VTU's float arrays as `Float64` (`output.vtu_precision = "f64"`) instead of
    /// `Float32`.
    pub vtu_f64: bool,
    /// `time.allow_unstable`.
    pub allow_unstable: bool,
    /// `scheme.limiter`.
    pub limiter: tsph::Limiter,
    /// `[[boundary]]` entries, replacing the kind's paper conditions (`[loading]`); `None`: the
    /// paper's conditions with `v0` and `duration`.
    pub boundary: Option<Vec<crate::case::faces::FaceSpec>>,
    /// `[initial]` state, if given (otherwise at rest and unstressed).
    pub initial: Option<crate::case::initial::Initial>,
    /// `output.plane_z` [m]: the plane of the block's `plane.svg` (0 for other kinds).
    pub plane_z: f64,
    /// `output.plane_field`: the field of the block's `plane.svg`.
    pub plane_field: String,
    /// `output.normals`: `body.svg` draws the surface particles' outward normals.
    pub normals: bool,
    /// `[body]`: the body's shape when it is not the whole lattice box.
    pub body: Option<Body>,
    /// `[[material]]` entries, in file order (material 0 is [`Setup::material`]); empty for
    /// one `[material]`.
    pub materials: Vec<crate::case::materials::MaterialEntry>,
    /// The material index of every particle, for a body of several materials.
    pub assignment: Option<crate::case::materials::Assignment>,
    /// `[body] traction = "extrapolated"`: the surface tractions carried from the surface to
    /// the surface nodes ([`tsph::Boundary::extrapolate_surface`]).
    pub extrapolate_surface: bool,
}

/// The shape of a body that is not the whole box, in the case's dimension.
#[derive(Debug, Clone)]
pub enum Body {
    /// A 2D case's (`specimen2d`).
    Two(Box<tsph::shape::Shape<2>>),
    /// A 3D case's (`block3d`).
    Three(Box<tsph::shape::Shape<3>>),
}

/// `[[region]]` and `[body]`: the body's shape, checked: the region exists, is well formed and
/// holds particles of the lattice.
fn body(l: &Loaded, geometry: &Geometry) -> Result<Option<Body>, InputError> {
    use crate::case::regions::{shape, RegionError};
    let c = &l.case;
    let Some(b) = &c.body else {
        let named_by_material = c.material.entries.iter().any(|m| m.region.is_some());
        let named_by_initial = c.initial.as_ref().is_some_and(|i| i.entries.iter().any(|e| e.region.is_some()));
        if let Some(r) = c.region.first().filter(|_| !named_by_material && !named_by_initial) {
            return Err(l.error_in("region", 0, "name", format!("region `{}` is defined but no `[body] region = ...` uses it", r.name)));
        }
        return Ok(None);
    };
    let located = |e: RegionError| match e.index {
        Some(i) => l.error_in("region", i, e.key, e.message),
        None => l.error_at("body", e.key, e.message),
    };
    let at_body = |m: String| l.error_at("body", "region", m);
    match *geometry {
        Geometry::Bar { .. } => Err(at_body("is for 2D and 3D cases (`specimen2d`, `block3d`); a bar is its lattice".into())),
        Geometry::Specimen { width, height, nx, ny } => {
            let s = shape::<2>(&c.region, &b.region).map_err(located)?;
            let lat = tsph::Lattice::<f64, 2>::new([nx, ny], [width, height]).map_err(|e| at_body(e.to_string()))?;
            lat.with_body(s).map_err(|e| at_body(no_particle(&b.region, &[width, height], e)))?;
            Ok(Some(Body::Two(Box::new(s))))
        }
        Geometry::Block { width, height, depth, nx, ny, nz } => {
            let s = shape::<3>(&c.region, &b.region).map_err(located)?;
            let lat = tsph::Lattice::<f64, 3>::new([nx, ny, nz], [width, height, depth]).map_err(|e| at_body(e.to_string()))?;
            lat.with_body(s).map_err(|e| at_body(no_particle(&b.region, &[width, height, depth], e)))?;
            Ok(Some(Body::Three(Box::new(s))))
        }
    }
}


/// The message of a body whose region the lattice refuses (`e`): one that holds no material in
/// the lattice's box `[0, extent]` says so, with the box.
fn no_particle(region: &str, extent: &[f64], e: CoreError) -> String {
    match e {
        CoreError::Invalid { what } if what.contains("no particle") => {
            let b: Vec<String> = extent.iter().map(|x| format!("[0, {}]", short(*x))).collect();
            format!("`{}` holds no material inside the lattice's box {} m (it lies entirely outside it, or is empty): the body has no particle", clip(region), b.join(" x "))
        }
        e => format!("`{}`: {e}", clip(region)),
    }
}

/// A material in scalar type `T`.
fn convert_material<T: Real>(m: &Material<f64>) -> Material<T> {
    let model = match m.model {
        Model::Elastic => Model::Elastic,
        Model::Perzyna(p) => Model::Perzyna(Perzyna {
            yield_stress: T::of(p.yield_stress),
            hardening: T::of(p.hardening),
            fluidity: T::of(p.fluidity),
            exponent: T::of(p.exponent),
            residual_yield: T::of(p.residual_yield),
        }),
    };
    Material {
        density: T::of(m.density),
        young: T::of(m.young),
        poisson: T::of(m.poisson),
        model,
    }
}

/// Checks that every number of an `f32` case is representable in f32: zero or a normal f32
/// (`1.2e-38 <= |x| <= 3.4e38`), so that it is not rounded to infinity or flushed towards zero.
fn f32_range(l: &Loaded) -> Result<(), InputError> {
    let c = &l.case;
    let (g, m, ld, t, k, o) = (&c.geometry, &c.material, &c.loading, &c.time, &c.kernel, &c.output);
    let keys: [(&str, &str, Option<f64>); 19] = [
        ("geometry", "length", g.length),
        ("geometry", "width", g.width),
        ("geometry", "height", g.height),
        ("geometry", "depth", g.depth),
        ("material", "density", Some(m.density)),
        ("material", "young", Some(m.young)),
        ("material", "poisson", m.poisson),
        ("material", "yield_stress", m.yield_stress),
        ("material", "hardening", m.hardening),
        ("material", "fluidity", m.fluidity),
        ("material", "exponent", m.exponent),
        ("material", "residual_yield", m.residual_yield),
        ("loading", "velocity", ld.as_ref().map(|x| x.velocity)),
        ("loading", "duration", ld.as_ref().map(|x| x.duration)),
        ("time", "dt", t.dt),
        ("time", "end", Some(t.end)),
        ("kernel", "h_over_dx", Some(k.h_over_dx)),
        ("output", "interval", o.interval),
        ("output", "magnify", o.magnify),
    ];
    let fits = |v: f64| v == 0.0 || !v.is_finite() || (f32::MIN_POSITIVE as f64..=f32::MAX as f64).contains(&v.abs());
    let msg = |v: f64| {
        format!(
            "= {} is out of the f32 range (zero or 1.2e-38 <= |x| <= 3.4e38); use `case.precision = \"f64\"`",
            short(v)
        )
    };
    for (sec, key, v) in keys {
        if let Some(v) = v.filter(|&v| !fits(v)) {
            return Err(l.error_at(sec, key, msg(v)));
        }
    }
    for (i, p) in c.probe.iter().enumerate() {
        for (key, v) in [("x", p.x), ("y", p.y), ("z", p.z)] {
            if let Some(v) = v.filter(|&v| !fits(v)) {
                return Err(l.error_at_probe(i, key, msg(v)));
            }
        }
    }
    Ok(())
}

/// `v` with `decimals` decimals below a million, in exponent form above.
fn fixed(v: f64, decimals: usize) -> String {
    if v.abs() < 1e6 {
        format!("{v:.decimals$}")
    } else {
        format!("{v:.decimals$e}")
    }
}

/// The names of the total strain's components in dimension `d` (probe fields, VTU arrays,
/// `fields.csv` columns), each with its index in the layout `xx, yy, zz, xy, yz, zx`: `strain`
/// in 1D; `exx, eyy, ezz, exy` in 2D (tensor shear, `ezz = 0` in plane strain); all six in 3D.
pub fn strain_names(d: usize) -> &'static [(&'static str, usize)] {
    match d {
        1 => &[("strain", 0)],
        2 => &[("exx", 0), ("eyy", 1), ("ezz", 2), ("exy", 3)],
        _ => &[("exx", 0), ("eyy", 1), ("ezz", 2), ("exy", 3), ("eyz", 4), ("ezx", 5)],
    }
}

fn parse_field(name: &str, d: usize) -> Option<Field> {
    let f = match name {
        "sigma" | "sxx" | "stress" => Field::Stress(0),
        "syy" => Field::Stress(1),
        "szz" => Field::Stress(2),
        "sxy" => Field::Stress(3),
        "syz" => Field::Stress(4),
        "szx" => Field::Stress(5),
        "v" | "vx" | "velocity" => Field::Velocity(0),
        "vy" => Field::Velocity(1),
        "vz" => Field::Velocity(2),
        "evp" => Field::Evp,
        _ => return None,
    };
    let ok = match f {
        Field::Stress(c) => (c as usize) < tsph::state::stress_count(d),
        Field::Velocity(c) => (c as usize) < d,
        Field::Evp => true,
    };
    ok.then_some(f)
}

/// Maps a core parameter name to its case-file key.
fn key_of(name: &str) -> (&'static str, &'static str) {
    // The material's parameters have their core names in `[material]`.
    const MATERIAL: [&str; 8] = ["density", "young", "poisson", "yield_stress", "hardening", "fluidity", "exponent", "residual_yield"];
    match name {
        "dt" => ("time", "dt"),
        "h_over_dx" => ("kernel", "h_over_dx"),
        "loading.velocity" => ("loading", "velocity"),
        "loading.duration" => ("loading", "duration"),
        _ => MATERIAL.iter().find(|&&k| k == name).map_or(("", ""), |&k| ("material", k)),
    }
}

/// Turns a core validation error into an input error at the right key.
fn core_input_error(l: &Loaded, e: CoreError) -> InputError {
    match e {
        CoreError::OutOfRange { name, requirement } if !key_of(name).0.is_empty() => {
            let (s, k) = key_of(name);
            l.error_at(s, k, format!("must be {requirement}"))
        }
        CoreError::NonFinite { name } if !key_of(name).0.is_empty() => {
            let (s, k) = key_of(name);
            l.error_at(s, k, "must be a finite number".into())
        }
        other => InputError {
            location: l.file.clone(),
            message: other.to_string(),
        },
    }
}

fn count(l: &Loaded, key: &str, v: Option<i64>, min: i64, max: usize, kind: &str) -> Result<usize, InputError> {
    let v = v.ok_or_else(|| l.error_at("geometry", key, format!("is required for a {kind} case")))?;
    if v < min || v as u64 > max as u64 {
        return Err(l.error_at(
            "geometry",
            key,
            format!("must be between {min} and {max} (got {v})"),
        ));
    }
    Ok(v as usize)
}

fn extent(l: &Loaded, key: &str, v: Option<f64>, kind: &str) -> Result<f64, InputError> {
    let v = v.ok_or_else(|| l.error_at("geometry", key, format!("is required for a {kind} case")))?;
    if !(v.is_finite() && v > 0.0) {
        return Err(l.error_at("geometry", key, format!("must be positive (got {})", short(v))));
    }
    if !(EXTENT_MIN..=EXTENT_MAX).contains(&v) {
        return Err(l.error_at(
            "geometry",
            key,
            format!(
                "must be between {} m and {} m (got {} m): outside it spacings, kernel values and volumes leave the range the floating-point arithmetic handles",
                short(EXTENT_MIN),
                short(EXTENT_MAX),
                short(v)
            ),
        ));
    }
    Ok(v)
}

fn unused(l: &Loaded, section: &str, key: &str, present: bool, kind: &str) -> Result<(), InputError> {
    if present {
        Err(l.error_at(section, key, format!("is not used by a {kind} case; remove it")))
    } else {
        Ok(())
    }
}

/// Validates a loaded case and resolves it into a [`Setup`]. `time.courant` is resolved into
/// `time.dt` first ([`courant_step`]); everything after reads the step as if it were written.
pub fn prepare(l: &Loaded) -> Result<Setup, InputError> {
    let t = &l.case.time;
    match (t.dt, t.courant) {
        (Some(_), Some(_)) => Err(l.error_at("time", "courant", "cannot be given with `time.dt`: give exactly one of them (`courant` takes the step from the stability limit)".into())),
        (None, None) => Err(l.error_at("time", "dt", "is required, or `time.courant` (the step as a fraction of the stability limit, e.g. `courant = 0.9`): give exactly one of them".into())),
        (Some(_), None) => prepare_resolved(l),
        (None, Some(courant)) => {
            let dt = courant_step(l, courant)?;
            let mut resolved = l.clone();
            resolved.case.time.dt = Some(dt);
            prepare_resolved(&resolved)
        }
    }
}

/// The step of `time.courant = courant`: `courant` times the method's stability limit `cmax
/// min(dx) / c` (`c` the fastest P-wave speed of the case's materials, `cmax` of
/// [`Method::courant_limit`]), as `tsph check` reports it.
fn courant_step(l: &Loaded, courant: f64) -> Result<f64, InputError> {
    if !(courant.is_finite() && courant > 0.0 && courant <= 1.0) {
        return Err(l.error_at("time", "courant", format!("must be in (0, 1] (got {}): the step as a fraction of the stability limit", short(courant))));
    }
    let geometry = geometry(l)?;
    let method = method(l, &geometry)?;
    let d = geometry.dim();
    let material = material(l, d)?;
    let body = body(l, &geometry)?;
    let several = materials(l, &geometry, body.as_ref(), d)?;
    let c = several.as_ref().map_or(material.wave_speed(d), |(e, _)| e.iter().map(|m| m.material.wave_speed(d)).fold(material.wave_speed(d), f64::max));
    let Some(cmax) = method.courant_limit() else {
        return Err(l.error_at("time", "courant", format!("needs a method with a stability limit; `{}` is unconditionally stable: give `time.dt`", method.name())));
    };
    let dt = courant * cmax * geometry.min_spacing() / c;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(l.error_at("time", "courant", format!("gives a step of {} s, not a positive number", short(dt))));
    }
    if dt > l.case.time.end {
        return Err(l.error_at("time", "courant", format!("gives dt = {} s, longer than time.end = {} s: not one step fits", short(dt), short(l.case.time.end))));
    }
    Ok(dt)
}

/// [`prepare`] of a case whose step is `time.dt`.
fn prepare_resolved(l: &Loaded) -> Result<Setup, InputError> {
    let c = &l.case;
    let geometry = geometry(l)?;
    let method = method(l, &geometry)?;
    precision(l)?;
    let d = geometry.dim();
    let material = material(l, d)?;
    let (v0, duration) = loading(l, d, &material)?;
    let body = body(l, &geometry)?;
    let (boundary, initial) = boundary(l, &geometry, method, body.as_ref())?;
    loads_fit(l, d, &material, boundary.as_deref())?;
    let several = materials(l, &geometry, body.as_ref(), d)?;
    if several.is_some() && method != Method::Tsph {
        return Err(l.error_at("case", "method", "must be `tsph` for a body of several materials (`[[material]]` entries)".into()));
    }
    let fastest = several.as_ref().map_or(material, |(e, _)| {
        e.iter().map(|m| m.material).fold(material, |a, b| if b.wave_speed(d) > a.wave_speed(d) { b } else { a })
    });
    let steps = time(l, &geometry, &fastest, method)?;
    let kernel = kernel(l)?;
    let limiter = limiter(l, &c.scheme, method, d)?;
    let probes = probes(l, &geometry, method)?;
    let output = output(l, &geometry, steps)?;
    let name = name(l)?;
    let damping = damping(l)?;
    let extrapolate_surface = match c.body.as_ref().and_then(|b| b.traction.as_deref()) {
        None | Some("nodes") => false,
        Some("extrapolated") => true,
        Some(o) => return Err(l.error_at("body", "traction", format!("is `{}`; valid: `nodes` (the traction at each surface node, the default), `extrapolated` (carried from the surface to the node by the stress gradient of static equilibrium)", clip(o)))),
    };
    let (materials, assignment) = several.map_or((Vec::new(), None), |(e, a)| (e, Some(a)));
    if let (Some(a), Some(entries)) = (&assignment, &boundary) {
        absorbing_faces(l, &geometry, a, entries, &materials)?;
    }
    Ok(Setup {
        name,
        precision: c.case.precision.clone(),
        geometry,
        material,
        v0,
        duration,
        dt: c.time.dt(),
        courant: c.time.courant,
        steps,
        kernel,
        probes,
        method,
        vtu_every: output.vtu_every,
        magnify: output.magnify,
        vtu_ascii: output.vtu_ascii,
        vtu_f64: output.vtu_f64,
        allow_unstable: c.time.allow_unstable,
        limiter,
        boundary,
        initial,
        plane_z: output.plane_z,
        plane_field: output.plane_field,
        normals: output.normals,
        body,
        damping,
        materials,
        assignment,
        extrapolate_surface,
    })
}

/// `[damping] rate`: finite, zero or positive, and not so large that one step damps the
/// velocity by more than `1 - exp(-4)` (at `rate dt > 4` the body would be stopped every step:
/// a quasi-static answer needs many steps per relaxation time anyway).
fn damping(l: &Loaded) -> Result<f64, InputError> {
    let Some(d) = &l.case.damping else {
        return Ok(0.0);
    };
    let dt = l.case.time.dt();
    if !d.rate.is_finite() || d.rate < 0.0 {
        return Err(l.error_at("damping", "rate", format!("must be a finite rate, zero or positive [1/s], not {}", d.rate)));
    }
    if d.rate * dt > 4.0 {
        return Err(l.error_at(
            "damping",
            "rate",
            format!("{} 1/s damps the velocity by a factor exp(-{:.3}) per step (dt = {dt} s): at most 4 / dt = {:.4e} 1/s", d.rate, d.rate * dt, 4.0 / dt),
        ));
    }
    Ok(d.rate)
}

/// `[[material]]` entries and the material of every particle; `None` for one `[material]`.
#[allow(clippy::type_complexity)]
fn materials(
    l: &Loaded,
    geometry: &Geometry,
    body: Option<&Body>,
    d: usize,
) -> Result<Option<(Vec<crate::case::materials::MaterialEntry>, crate::case::materials::Assignment)>, InputError> {
    use crate::case::materials::{assign, entries};
    let Some(mut e) = entries(l, |k, m| material_entry(l, d, k, m))? else { return Ok(None) };
    let a = match *geometry {
        Geometry::Bar { length, particles } => {
            let lat = tsph::Lattice::<f64, 1>::new([particles], [length]).map_err(|er| l.error_at("geometry", "particles", er.to_string()))?;
            assign(l, &lat, true, &mut e)?
        }
        Geometry::Specimen { width, height, nx, ny } => {
            let mut lat = tsph::Lattice::<f64, 2>::new([nx, ny], [width, height]).map_err(|er| l.error_at("geometry", "nx", er.to_string()))?;
            if let Some(Body::Two(s)) = body {
                lat = lat.with_body(**s).map_err(|er| l.error_at("body", "region", er.to_string()))?;
            }
            assign(l, &lat, false, &mut e)?
        }
        Geometry::Block { width, height, depth, nx, ny, nz } => {
            let mut lat = tsph::Lattice::<f64, 3>::new([nx, ny, nz], [width, height, depth]).map_err(|er| l.error_at("geometry", "nx", er.to_string()))?;
            if let Some(Body::Three(s)) = body {
                lat = lat.with_body(**s).map_err(|er| l.error_at("body", "region", er.to_string()))?;
            }
            assign(l, &lat, false, &mut e)?
        }
    };
    Ok(Some((e, a)))
}

/// An absorbing face's impedance is its particles' own: refused where they are of more than one
/// material.
fn absorbing_faces(
    l: &Loaded,
    geometry: &Geometry,
    a: &crate::case::materials::Assignment,
    entries: &[crate::case::faces::FaceSpec],
    materials: &[crate::case::materials::MaterialEntry],
) -> Result<(), InputError> {
    for e in entries.iter().filter(|e| e.kind == crate::case::faces::Kind::Absorbing) {
        let mats = match &e.surface {
            None => face_materials(geometry, a, e.face),
            Some(sp) => match *geometry {
                Geometry::Specimen { width, height, nx, ny } => match (l.case.body.as_ref(), &l.case.region) {
                    (Some(b), regions) => crate::case::regions::shape::<2>(regions, &b.region)
                        .ok()
                        .and_then(|s| tsph::Lattice::<f64, 2>::new([nx, ny], [width, height]).and_then(|t| t.with_body(s)).ok())
                        .map(|lat| surface_materials(&lat, a, sp.part))
                        .unwrap_or_default(),
                    _ => Vec::new(),
                },
                Geometry::Block { width, height, depth, nx, ny, nz } => match (l.case.body.as_ref(), &l.case.region) {
                    (Some(b), regions) => crate::case::regions::shape::<3>(regions, &b.region)
                        .ok()
                        .and_then(|s| tsph::Lattice::<f64, 3>::new([nx, ny, nz], [width, height, depth]).and_then(|t| t.with_body(s)).ok())
                        .map(|lat| surface_materials(&lat, a, sp.part))
                        .unwrap_or_default(),
                    _ => Vec::new(),
                },
                Geometry::Bar { .. } => Vec::new(),
            },
        };
        if let [first, .., last] = mats.as_slice() {
            if first != last {
                let names: Vec<&str> = mats.iter().filter_map(|&k| materials.get(k as usize).map(|m| m.name.as_str())).collect();
                return Err(l.error_in("boundary", e.entry, "type", format!("`absorbing` on {} `{}`, whose particles are of several materials ({}); an absorbing face's impedance is that of one material", if e.surface.is_some() { "surface" } else { "face" }, e.name, names.join(", "))));
            }
        }
    }
    Ok(())
}

/// The distinct material indices of the real particles whose nearest surface is the part
/// `part` of `lat`'s body's surface, in increasing order.
pub(crate) fn surface_materials<T: Real, const D: usize>(lat: &tsph::Lattice<T, D>, a: &crate::case::materials::Assignment, part: u16) -> Vec<u8> {
    let c = tsph::Condition::on_surface(part, tsph::Component::SurfaceVelocity(0), tsph::TimeFunction::Constant(T::ZERO));
    let mut v: Vec<u8> = (0..lat.len(tsph::Set::Real)).filter(|&i| c.reaches(lat, i)).map(|i| a.of(tsph::Set::Real, i)).collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// The distinct material indices of the real particles on `face`, in increasing order.
pub(crate) fn face_materials(geometry: &Geometry, a: &crate::case::materials::Assignment, face: tsph::Face) -> Vec<u8> {
    fn of<const D: usize>(lat: Option<tsph::Lattice<f64, D>>, a: &crate::case::materials::Assignment, face: tsph::Face) -> Vec<u8> {
        let Some(lat) = lat else { return Vec::new() };
        let mut v: Vec<u8> = (0..lat.face_len(face)).filter_map(|k| lat.face_particle(face, k)).map(|i| a.of(tsph::Set::Real, i)).collect();
        v.sort_unstable();
        v.dedup();
        v
    }
    match *geometry {
        Geometry::Bar { length, particles } => of(tsph::Lattice::<f64, 1>::new([particles], [length]).ok(), a, face),
        Geometry::Specimen { width, height, nx, ny } => of(tsph::Lattice::<f64, 2>::new([nx, ny], [width, height]).ok(), a, face),
        Geometry::Block { width, height, depth, nx, ny, nz } => of(tsph::Lattice::<f64, 3>::new([nx, ny, nz], [width, height, depth]).ok(), a, face),
    }
}

/// `[geometry]` (with `case.kind`): the lattice of the case's kind.
fn geometry(l: &Loaded) -> Result<Geometry, InputError> {
    match l.case.case.kind.as_str() {
        "bar1d" => bar_geometry(l),
        "specimen2d" => specimen_geometry(l),
        "block3d" => block_geometry(l),
        other => Err(l.error_at(
            "case",
            "kind",
            format!("is `{}`; valid kinds: `bar1d`, `specimen2d`, `block3d`", clip(other)),
        )),
    }
}

/// `[geometry]` of a `bar1d` case.
fn bar_geometry(l: &Loaded) -> Result<Geometry, InputError> {
    let g = &l.case.geometry;
    let kind = "bar1d";
    for (k, p) in [
        ("width", g.width.is_some()),
        ("height", g.height.is_some()),
        ("depth", g.depth.is_some()),
        ("nx", g.nx.is_some()),
        ("ny", g.ny.is_some()),
        ("nz", g.nz.is_some()),
    ] {
        unused(l, "geometry", k, p, kind)?;
    }
    Ok(Geometry::Bar {
        length: extent(l, "length", g.length, kind)?,
        particles: count(l, "particles", g.particles, 2, BAR_CAPACITY, kind)?,
    })
}

/// `[geometry]` of a `specimen2d` case (the spacings checked against `case.method`).
fn specimen_geometry(l: &Loaded) -> Result<Geometry, InputError> {
    let c = &l.case;
    let g = &c.geometry;
    let kind = "specimen2d";
    for (k, p) in [("length", g.length.is_some()), ("particles", g.particles.is_some()), ("depth", g.depth.is_some()), ("nz", g.nz.is_some())] {
        unused(l, "geometry", k, p, kind)?;
    }
    let width = extent(l, "width", g.width, kind)?;
    let height = extent(l, "height", g.height, kind)?;
    // At least 3 per axis: a 2 x 2 lattice has one virtual particle, which cannot carry
    // a gradient.
    let nx = count(l, "nx", g.nx, 3, SPECIMEN_CAPACITY, kind)?;
    let ny = count(l, "ny", g.ny, 3, SPECIMEN_CAPACITY, kind)?;
    if nx * ny > SPECIMEN_CAPACITY {
        return Err(l.error_at(
            "geometry",
            "ny",
            format!("nx * ny = {} real particles; at most {SPECIMEN_CAPACITY} fit", nx * ny),
        ));
    }
    let triangles = 2 * (nx - 1) * (ny - 1);
    if c.case.method == "tg" && triangles > SPECIMEN_CAPACITY {
        return Err(l.error_at(
            "geometry",
            "ny",
            format!("{triangles} triangles for Taylor-Galerkin; at most {SPECIMEN_CAPACITY} fit"),
        ));
    }
    let (dx, dy) = (width / (nx - 1) as f64, height / (ny - 1) as f64);
    let ratio = dx.max(dy) / dx.min(dy);
    if c.case.method != "tg" && ratio > SPACING_RATIO_MAX {
        // The corrected kernels of a virtual particle need real neighbours along both
        // axes within the largest support (4 h0, h0 from the smaller spacing).
        let (key, along, n, ext, other) = if dx > dy { ("nx", "x", nx, width, dy) } else { ("ny", "y", ny, height, dx) };
        let even = (ext / other).round() as u64 + 1;
        return Err(l.error_at(
            "geometry",
            key,
            format!(
                "= {n} gives spacings dx = {} m and dy = {} m, a ratio of {} > {SPACING_RATIO_MAX}: \
                 the corrected kernels (TSPH) need spacings within a factor {SPACING_RATIO_MAX} \
                 of each other; use more particles along {along} ({key} = {even} gives equal spacings)",
                short(dx),
                short(dy),
                fixed(ratio, 2)
            ),
        ));
    }
    Ok(Geometry::Specimen { width, height, nx, ny })
}

/// `[geometry]` of a `block3d` case (which runs `tsph` only).
fn block_geometry(l: &Loaded) -> Result<Geometry, InputError> {
    let c = &l.case;
    let g = &c.geometry;
    let kind = "block3d";
    for (k, p) in [("length", g.length.is_some()), ("particles", g.particles.is_some())] {
        unused(l, "geometry", k, p, kind)?;
    }
    if c.case.method != "tsph" {
        return Err(l.error_at(
            "case",
            "method",
            format!("is `{}`; a block3d case runs `tsph` only (Taylor-Galerkin and Newmark exist in 1D and 2D)", clip(&c.case.method)),
        ));
    }
    let ext = [extent(l, "width", g.width, kind)?, extent(l, "height", g.height, kind)?, extent(l, "depth", g.depth, kind)?];
    // At least 3 per axis, as for the specimen.
    let n = [
        count(l, "nx", g.nx, 3, BLOCK_CAPACITY, kind)?,
        count(l, "ny", g.ny, 3, BLOCK_CAPACITY, kind)?,
        count(l, "nz", g.nz, 3, BLOCK_CAPACITY, kind)?,
    ];
    let total = n[0].saturating_mul(n[1]).saturating_mul(n[2]);
    if total > BLOCK_CAPACITY {
        return Err(l.error_at(
            "geometry",
            "nz",
            format!("nx * ny * nz = {total} real particles; at most {BLOCK_CAPACITY} fit"),
        ));
    }
    let h: Vec<f64> = (0..3).map(|k| ext[k] / (n[k] - 1) as f64).collect();
    let (hmin, hmax) = (h.iter().cloned().fold(f64::INFINITY, f64::min), h.iter().cloned().fold(0.0, f64::max));
    if hmax / hmin > SPACING_RATIO_MAX {
        let k = (0..3).max_by(|&a, &b| h[a].total_cmp(&h[b])).unwrap_or(0);
        let key = ["nx", "ny", "nz"][k];
        return Err(l.error_at(
            "geometry",
            key,
            format!(
                "= {} gives spacings dx = {} m, dy = {} m, dz = {} m, a ratio of {} > {SPACING_RATIO_MAX}: \
                 the corrected kernels need spacings within a factor {SPACING_RATIO_MAX} of each other; use more particles along {}",
                n[k],
                short(h[0]),
                short(h[1]),
                short(h[2]),
                fixed(hmax / hmin, 2),
                ["x", "y", "z"][k]
            ),
        ));
    }
    Ok(Geometry::Block { width: ext[0], height: ext[1], depth: ext[2], nx: n[0], ny: n[1], nz: n[2] })
}

/// `case.method` and `[fem]`.
fn method(l: &Loaded, geometry: &Geometry) -> Result<Method, InputError> {
    let c = &l.case;
    let kind = c.case.kind.as_str();
    let method = match c.case.method.as_str() {
        "tsph" => Method::Tsph,
        "tg" => {
            let f = c.fem.clone().unwrap_or_default();
            let mass = match f.mass.as_str() {
                "lumped" => tsph::Mass::Lumped,
                "consistent" => {
                    if !(f.jacobi_tolerance.is_finite() && f.jacobi_tolerance > 0.0 && f.jacobi_tolerance < 1.0) {
                        return Err(l.error_at("fem", "jacobi_tolerance", format!("must be in (0, 1) (got {})", short(f.jacobi_tolerance))));
                    }
                    if !(1..=100_000).contains(&f.jacobi_max_iterations) {
                        return Err(l.error_at("fem", "jacobi_max_iterations", format!("must be between 1 and 100000 (got {})", f.jacobi_max_iterations)));
                    }
                    tsph::Mass::Consistent {
                        tolerance: f.jacobi_tolerance,
                        max_iterations: f.jacobi_max_iterations as u32,
                    }
                }
                other => return Err(l.error_at("fem", "mass", format!("is `{}`; valid: `consistent`, `lumped`", clip(other)))),
            };
            let diagonal = match f.diagonal.as_str() {
                "up" => tsph::Diagonal::Up,
                "down" => tsph::Diagonal::Down,
                other => return Err(l.error_at("fem", "diagonal", format!("is `{}`; valid: `up` (\"/\"), `down` (\"\\\")", clip(other)))),
            };
            Method::Tg { mass, diagonal }
        }
        "newmark" => {
            if geometry.dim() != 1 {
                return Err(l.error_at(
                    "case",
                    "method",
                    format!("`newmark` exists for `bar1d` only, not for `{kind}`; valid here: `tsph`, `tg`"),
                ));
            }
            if geometry.counts().0 < 3 {
                return Err(l.error_at("geometry", "particles", "must be at least 3 for `newmark`".into()));
            }
            Method::Newmark
        }
        other => {
            return Err(l.error_at(
                "case",
                "method",
                format!("is `{}`; valid methods: `tsph`, `tg`, `newmark`", clip(other)),
            ))
        }
    };
    if c.fem.is_some() && !matches!(method, Method::Tg { .. }) {
        return Err(l.error_at("fem", "mass", format!("[fem] is used only by `case.method = \"tg\"`, not by `{}`; remove it", method.name())));
    }
    Ok(method)
}

/// `case.precision` (and, for `f32`, the case's numbers inside its range).
fn precision(l: &Loaded) -> Result<(), InputError> {
    let c = &l.case;
    if !matches!(c.case.precision.as_str(), "f64" | "f32") {
        return Err(l.error_at("case", "precision", "must be `f64` or `f32`".into()));
    }
    if c.case.precision == "f32" {
        f32_range(l)?;
    }
    Ok(())
}

/// `[material]` in `d` dimensions.
fn material(l: &Loaded, d: usize) -> Result<Material<f64>, InputError> {
    let m: &MaterialSection = &l.case.material;
    let index = l.case.material.array.then_some(0);
    material_entry(l, d, index, m)
}

/// One material, `[material]` (`index` `None`) or the `[[material]]` entry `index`, in `d`
/// dimensions.
fn material_entry(l: &Loaded, d: usize, index: Option<usize>, m: &MaterialSection) -> Result<Material<f64>, InputError> {
    let c = &l.case;
    let kind = c.case.kind.as_str();
    let err = |key: &str, msg: String| match index {
        Some(k) => l.error_in("material", k, key, msg),
        None => l.error_at("material", key, msg),
    };
    let pos = |key: &str, v: f64| -> Result<f64, InputError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(err(key, format!("must be positive (got {})", short(v))))
        }
    };
    let density = pos("density", m.density)?;
    let young = pos("young", m.young)?;
    let poisson = if d == 1 {
        if m.poisson.is_some() {
            return Err(err("poisson", format!("is not used by a {kind} case; remove it")));
        }
        0.0
    } else {
        let nu = m
            .poisson
            .ok_or_else(|| err("poisson", format!("is required for a {kind} case")))?;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(err("poisson", format!("must be in (-1, 0.5) (got {})", short(nu))));
        }
        nu
    };
    let model = match m.model.as_str() {
        "elastic" => Model::Elastic,
        "perzyna" => {
            let need = |key: &str, v: Option<f64>| {
                v.ok_or_else(|| {
                    err(key, "is required when model = \"perzyna\"".into())
                })
            };
            Model::Perzyna(Perzyna {
                yield_stress: need("yield_stress", m.yield_stress)?,
                hardening: need("hardening", m.hardening)?,
                fluidity: need("fluidity", m.fluidity)?,
                exponent: need("exponent", m.exponent)?,
                residual_yield: m.residual_yield.unwrap_or(0.0),
            })
        }
        other => {
            return Err(err("model", format!("is `{}`; valid models: `elastic`, `perzyna`", clip(other))))
        }
    };
    let material = Material {
        density,
        young,
        poisson,
        model,
    };
    material.validate().map_err(|e| match (index, e) {
        (Some(k), CoreError::OutOfRange { name, requirement }) => l.error_in("material", k, name, format!("must be {requirement}")),
        (Some(k), CoreError::NonFinite { name }) => l.error_in("material", k, name, "must be a finite number".into()),
        (_, e) => core_input_error(l, e),
    })?;
    // The acoustic impedance rho c: a load of 1 m/s makes stresses of rho c times it, bounded by
    // the guard at SPEED_FACTOR times that; their squares must be inside the scalar type's range
    // (so that a material no load of 1 m/s can drive is blamed, not the load).
    let (tmax, tname) = range_of(l);
    let zp = material.density * material.wave_speed(d);
    let sb = zp * crate::case::limits::SPEED_FACTOR;
    if 6.0 * sb * sb > tmax {
        let key = if material.density.abs().log10().abs() >= material.young.abs().log10().abs() { "density" } else { "young" };
        let message = format!(
                "gives an acoustic impedance rho c = {zp:.3e} kg/(m^2 s) too large for {tname}: a load of 1 m/s would make stresses whose squares leave the {tname} range"
            );
        return Err(match index {
            Some(k) => l.error_in("material", k, key, message),
            None => l.error_at("material", key, message),
        });
    }
    Ok(material)
}

/// `[loading]` (the paper's conditions): the velocity and the pulse duration, `(0, 0)` for a
/// case with `[[boundary]]` entries.
fn loading(l: &Loaded, d: usize, material: &Material<f64>) -> Result<(f64, f64), InputError> {
    let c = &l.case;
    let kind = c.case.kind.as_str();
    let density = material.density;
    match (&c.loading, c.boundary.is_empty()) {
        (Some(_), true) if d == 3 => Err(l.error_at(
            "loading",
            "velocity",
            "is not used by a block3d case (it has no paper conditions); describe its faces with [[boundary]] entries".into(),
        )),
        (Some(ld), true) => {
            if !ld.velocity.is_finite() {
                return Err(l.error_at("loading", "velocity", "must be a finite number".into()));
            }
            // The blow-up guard's bound (crate::run::guard) and the stress it allows must have squares
            // inside the scalar type's range, so that the guard stops a run before it overflows.
            let (tmax, tname) = if c.case.precision == "f32" { (f32::MAX as f64, "f32") } else { (f64::MAX, "f64") };
            let vb = crate::case::limits::SPEED_FACTOR * ld.velocity.abs();
            let sb = density * material.wave_speed(d) * vb;
            if !(3.0 * vb * vb <= tmax && 6.0 * sb * sb <= tmax) {
                return Err(l.error_at(
                    "loading",
                    "velocity",
                    format!(
                        "= {} m/s is too large for {tname}: {} times it, and the stress rho c v it can create, \
                         must have squares inside the {tname} range (at most {:.2e} m/s for this material)",
                        short(ld.velocity),
                        crate::case::limits::SPEED_FACTOR,
                        ((tmax / 6.0).sqrt() / (density * material.wave_speed(d))).min((tmax / 3.0).sqrt()) / crate::case::limits::SPEED_FACTOR
                    ),
                ));
            }
            if !(ld.duration.is_finite() && ld.duration >= 0.0) {
                return Err(l.error_at(
                    "loading",
                    "duration",
                    format!("must be zero or positive (got {})", short(ld.duration)),
                ));
            }
            Ok((ld.velocity, ld.duration))
        }
        (Some(_), false) => Err(l.error_at(
            "loading",
            "velocity",
            "cannot be combined with [[boundary]] entries ([loading] is shorthand for the kind's paper conditions, \
             see docs/case-files.md); write the loaded face as a [[boundary]] entry instead"
                .into(),
        )),
        (None, true) => Err(InputError {
            location: l.file.clone(),
            message: format!(
                "a {kind} case needs either a [loading] section (the paper's conditions) or [[boundary]] entries"
            ),
        }),
        (None, false) => Ok((0.0, 0.0)),
    }
}

/// The largest value of the precision's scalar, and its name.
fn range_of(l: &Loaded) -> (f64, &'static str) {
    if l.case.case.precision == "f32" {
        (f32::MAX as f64, "f32")
    } else {
        (f64::MAX, "f64")
    }
}

/// Refuses `[[boundary]]` loads whose blow-up bound (crate::run::guard: `SPEED_FACTOR` times the
/// speed the loads can deliver) or the stress `rho c` times it would have a square outside the
/// scalar type's range, as `loading.velocity` is refused: the guard must stop a run before its
/// arithmetic overflows. The error names the entry's time function when its own peak is above 1
/// (a table's values), else the value.
fn loads_fit(l: &Loaded, d: usize, m: &Material<f64>, faces: Option<&[crate::case::faces::FaceSpec]>) -> Result<(), InputError> {
    use crate::case::faces::{peak, Kind};
    let Some(faces) = faces else { return Ok(()) };
    let (tmax, tname) = range_of(l);
    let cs = if d == 1 { m.wave_speed(1) } else { (m.shear_modulus() / m.density).sqrt() };
    let z = m.density * cs;
    let zp = m.density * m.wave_speed(d);
    let mut total = 0.0;
    let mut worst: Option<(f64, &crate::case::faces::FaceSpec)> = None;
    for f in faces {
        let mut v = 0.0;
        for tf in std::iter::once(&f.normal).chain(f.shear.iter()) {
            v += match f.kind {
                Kind::Velocity => peak(tf),
                Kind::Traction => peak(tf) / z,
                _ => 0.0,
            };
        }
        total += v;
        if worst.is_none_or(|(w, _)| v > w) {
            worst = Some((v, f));
        }
    }
    let vb = crate::case::limits::SPEED_FACTOR * total;
    let sb = zp * vb;
    if 3.0 * vb * vb <= tmax && 6.0 * sb * sb <= tmax {
        return Ok(());
    }
    let Some((_, f)) = worst else { return Ok(()) };
    let b = &l.case.boundary[f.entry];
    let table_peak = b.time.as_ref().and_then(|t| t.value.as_ref()).map_or(1.0, |v| v.iter().fold(0.0_f64, |a, x| a.max(x.abs())));
    let key = if table_peak > 1.0 { "time" } else { "normal" };
    Err(l.error_in(
        "boundary",
        f.entry,
        key,
        format!(
            "makes a load too large for {tname}: the loads can deliver {} m/s; {} times it, and the stress rho c v it can create, must have squares inside the {tname} range (at most {:.2e} m/s for this material)",
            short(total),
            crate::case::limits::SPEED_FACTOR,
            ((tmax / 6.0).sqrt() / zp).min((tmax / 3.0).sqrt()) / crate::case::limits::SPEED_FACTOR
        ),
    ))
}

/// The number of real particles of `lat` (with its body) that a condition of component
/// `component` on the part `part` of the body's surface reaches.
fn reached<const D: usize>(lat: &tsph::Lattice<f64, D>, part: u16, component: tsph::Component) -> usize {
    let c = tsph::Condition::on_surface(part, component, tsph::TimeFunction::Constant(0.0));
    (0..lat.len(tsph::Set::Real)).filter(|&i| c.reaches(lat, i)).count()
}

/// `[[boundary]]` and `[initial]`.
#[allow(clippy::type_complexity)]
fn boundary(l: &Loaded, geometry: &Geometry, method: Method, body: Option<&Body>) -> Result<(Option<Vec<crate::case::faces::FaceSpec>>, Option<crate::case::initial::Initial>), InputError> {
    let c = &l.case;
    let d = geometry.dim();
    let (extent, lattice_counts): (Vec<f64>, Vec<usize>) = match *geometry {
        Geometry::Bar { length, particles } => (vec![length], vec![particles]),
        Geometry::Specimen { width, height, nx, ny } => (vec![width, height], vec![nx, ny]),
        Geometry::Block { width, height, depth, nx, ny, nz } => (vec![width, height, depth], vec![nx, ny, nz]),
    };
    let body_name = c.body.as_ref().map(|b| b.region.as_str());
    let boundary = if c.boundary.is_empty() {
        None
    } else if let (Some(name), Some(b), true) = (body_name, body, c.boundary.iter().any(|e| e.surface.is_some())) {
        // Entries on parts of the body's surface: the regions the body is built from, and
        // the particles a condition on each reaches.
        use crate::case::regions::shape_with_parts;
        let load = |on: bool| if on { tsph::Component::Surface } else { tsph::Component::SurfaceVelocity(0) };
        let (parts, lat2, lat3) = match (*geometry, b) {
            (Geometry::Specimen { width, height, nx, ny }, Body::Two(s)) => {
                let parts = shape_with_parts::<2>(&c.region, name).map(|(_, p)| p).unwrap_or_default();
                let lat = tsph::Lattice::<f64, 2>::new([nx, ny], [width, height]).and_then(|t| t.with_body(**s)).ok();
                (parts, lat, None)
            }
            (Geometry::Block { width, height, depth, nx, ny, nz }, Body::Three(s)) => {
                let parts = shape_with_parts::<3>(&c.region, name).map(|(_, p)| p).unwrap_or_default();
                let lat = tsph::Lattice::<f64, 3>::new([nx, ny, nz], [width, height, depth]).and_then(|t| t.with_body(**s)).ok();
                (parts, None, lat)
            }
            _ => (Vec::new(), None, None),
        };
        let count = |part: u16, on: bool| match (&lat2, &lat3) {
            (Some(lat), _) => reached(lat, part, load(on)),
            (_, Some(lat)) => reached(lat, part, load(on)),
            _ => 0,
        };
        let surfaces = crate::case::faces::Surfaces { body: name, parts: &parts, reached: &count };
        Some(crate::case::faces::entries(l, d, &extent, &lattice_counts, Some(&surfaces))?)
    } else {
        Some(crate::case::faces::entries(l, d, &extent, &lattice_counts, None)?)
    };
    let (counts, lengths): (Vec<usize>, Vec<f64>) = match *geometry {
        Geometry::Bar { length, particles } => (vec![particles], vec![length]),
        Geometry::Specimen { width, height, nx, ny } => (vec![nx, ny], vec![width, height]),
        Geometry::Block { width, height, depth, nx, ny, nz } => (vec![nx, ny, nz], vec![width, height, depth]),
    };
    let grid = crate::case::initial::Grid { counts: &counts, lengths: &lengths };
    let initial = crate::case::initial::initial(l, &grid, body.and(body_name))?;
    if method == Method::Newmark && (boundary.is_some() || initial.is_some()) {
        return Err(l.error_at(
            "case",
            "method",
            "`newmark` runs the paper's bar only ([loading], at rest); [[boundary]] and [initial] need `tsph` or `tg`".into(),
        ));
    }
    Ok((boundary, initial))
}

/// `[time]`: the number of steps (`dt` checked against the method's stability limit).
fn time(l: &Loaded, geometry: &Geometry, material: &Material<f64>, method: Method) -> Result<u64, InputError> {
    let c = &l.case;
    let d = geometry.dim();
    let t = &c.time;
    let dt = t.dt();
    if !(dt.is_finite() && dt > 0.0) {
        return Err(l.error_at("time", "dt", format!("must be positive (got {})", short(dt))));
    }
    if !(t.end.is_finite() && t.end > 0.0) {
        return Err(l.error_at("time", "end", format!("must be positive (got {})", short(t.end))));
    }
    let ratio = t.end / dt;
    if ratio > MAX_STEPS {
        return Err(l.error_at(
            "time",
            "end",
            format!("needs {ratio:.3e} steps of dt; at most {MAX_STEPS:.0e} are allowed"),
        ));
    }
    let steps = tsph::cases::steps_for(t.end, dt).map_err(|e| core_input_error(l, e))?;
    if steps == 0 {
        return Err(l.error_at(
            "time",
            "dt",
            format!("= {} s is longer than time.end = {} s: not one step fits", short(dt), short(t.end)),
        ));
    }
    // Von Neumann analysis of the two-step scheme with nearest-neighbour support, in 1D and on
    // the 2D staggered lattice alike: stable for c dt <= min(dx, dy), c the fastest wave speed;
    // see Method::courant_limit for the other methods.
    let dx = geometry.min_spacing();
    let c_wave = material.wave_speed(d);
    if let Some(cmax) = method.courant_limit() {
        let limit = cmax * dx / c_wave;
        if dt > limit * (1.0 + 1e-12) && !t.allow_unstable {
            return Err(l.error_at(
                "time",
                "dt",
                format!(
                    "= {} s is above the stability limit of `{}`, {cmax:.4} min(dx)/c = {limit:.6e} s \
                     (Courant number {} > {cmax:.4}, c = {} m/s); lower it or set \
                     time.allow_unstable = true",
                    short(dt),
                    method.name(),
                    fixed(dt * c_wave / dx, 4),
                    fixed(c_wave, 2)
                ),
            ));
        }
    }
    Ok(steps)
}

/// The value of `section.key` among the `options` (name, value), or the error naming the valid
/// names: "is `x`; valid: `a`, `b`".
fn choice<T: Copy>(l: &Loaded, section: &str, key: &str, given: &str, options: &[(&str, T)]) -> Result<T, InputError> {
    options.iter().find(|o| o.0 == given).map(|o| o.1).ok_or_else(|| {
        let valid: Vec<String> = options.iter().map(|o| format!("`{}`", o.0)).collect();
        l.error_at(section, key, format!("is `{}`; valid: {}", clip(given), valid.join(", ")))
    })
}

/// `[kernel]`.
fn kernel(l: &Loaded) -> Result<Kernel<f64>, InputError> {
    let c = &l.case;
    let k = &c.kernel;
    let interpolation = choice(l, "kernel", "interpolation", &k.interpolation, &[("linear", Interpolation::Linear), ("shepard", Interpolation::Shepard)])?;
    let gradient = choice(l, "kernel", "gradient", &k.gradient, &[("difference", Gradient::Difference), ("printed", Gradient::Printed)])?;
    use tsph::SymmetryPlanes as Sym;
    let symmetry = choice(l, "kernel", "symmetry", &k.symmetry, &[("auto", Sym::Auto), ("mirror", Sym::Mirror), ("grow", Sym::Grow)])?;
    use tsph::KernelShape as Shape;
    let shape = choice(l, "kernel", "shape", &k.shape, &[("radial", Shape::Radial), ("product", Shape::Product)])?;
    if !(k.h_over_dx.is_finite() && (0.5..=4.0).contains(&k.h_over_dx)) {
        return Err(l.error_at(
            "kernel",
            "h_over_dx",
            format!("must be between 0.5 and 4 (got {})", short(k.h_over_dx)),
        ));
    }
    Ok(Kernel {
        h_over_dx: k.h_over_dx,
        interpolation,
        gradient,
        symmetry,
        shape,
    })
}

/// The `[[probe]]` entries.
fn probes(l: &Loaded, geometry: &Geometry, method: Method) -> Result<Vec<ProbeSpec>, InputError> {
    let c = &l.case;
    if c.probe.len() > MAX_PROBES {
        return Err(l.error_at_probe(
            MAX_PROBES,
            "name",
            format!("{} probes; at most {MAX_PROBES} (each writes a column and a plot)", c.probe.len()),
        ));
    }
    let probes = probe_entries(l, geometry)?;
    if method == Method::Newmark && probes.iter().any(|p| p.reaction.is_some()) {
        return Err(l.error_at("case", "method", "`newmark` has no reaction probes (`face`); use `tsph` or `tg`".into()));
    }
    Ok(probes)
}

/// What `[output]` resolves to.
struct Output {
    vtu_every: u64,
    magnify: f64,
    vtu_ascii: bool,
    vtu_f64: bool,
    plane_z: f64,
    plane_field: String,
    normals: bool,
}

/// `[output]`, for a run of `steps` steps.
fn output(l: &Loaded, geometry: &Geometry, steps: u64) -> Result<Output, InputError> {
    let c = &l.case;
    let kind = c.case.kind.as_str();
    let d = geometry.dim();
    let t = &c.time;
    let o = &c.output;
    let vtu_every = match (d, o.interval) {
        (_, Some(iv)) if !(iv.is_finite() && iv > 0.0) => {
            return Err(l.error_at("output", "interval", format!("must be positive (got {})", short(iv))))
        }
        (_, Some(iv)) => ((iv / t.dt()).round() as u64).max(1),
        _ => (steps / 10).max(1),
    };
    if d >= 2 && steps / vtu_every > MAX_SNAPSHOTS {
        return Err(l.error_at(
            "output",
            "interval",
            format!(
                "gives {} VTU snapshots; at most {MAX_SNAPSHOTS} are written (raise the interval)",
                steps / vtu_every
            ),
        ));
    }
    let magnify = match o.magnify {
        Some(mg) if !(mg.is_finite() && mg > 0.0 && mg <= MAGNIFY_MAX) => {
            return Err(l.error_at(
                "output",
                "magnify",
                format!("must be positive and at most {} (got {})", short(MAGNIFY_MAX), short(mg)),
            ))
        }
        Some(mg) => mg,
        None => 10.0,
    };
    let vtu_ascii = match o.vtu.as_deref() {
        None | Some("binary") => false,
        Some("ascii") => true,
        Some(v) => return Err(l.error_at("output", "vtu", format!("must be \"binary\" or \"ascii\" (got {v:?})"))),
    };
    let (plane_z, plane_field) = match *geometry {
        Geometry::Block { depth, .. } => {
            let z = match o.plane_z {
                Some(z) if !(z.is_finite() && (0.0..=depth).contains(&z)) => {
                    return Err(l.error_at("output", "plane_z", format!("must be between 0 and the depth {} m (got {})", short(depth), short(z))))
                }
                Some(z) => z,
                None => 0.5 * depth,
            };
            let f = o.plane_field.clone().unwrap_or_else(|| "syy".into());
            if !crate::case::limits::PLANE_FIELDS.contains(&f.as_str()) {
                return Err(l.error_at("output", "plane_field", format!("is `{}`; valid: {}", clip(&f), crate::case::limits::PLANE_FIELDS.join(", "))));
            }
            (z, f)
        }
        _ => {
            unused(l, "output", "plane_z", o.plane_z.is_some(), kind)?;
            unused(l, "output", "plane_field", o.plane_field.is_some(), kind)?;
            (0.0, String::new())
        }
    };
    let vtu_f64 = match o.vtu_precision.as_deref() {
        None | Some("f32") => false,
        Some("f64") => true,
        Some(v) => return Err(l.error_at("output", "vtu_precision", format!("must be \"f32\" or \"f64\" (got {v:?})"))),
    };
    if d == 1 {
        unused(l, "output", "normals", o.normals.is_some(), kind)?;
    }
    Ok(Output { vtu_every, magnify, vtu_ascii, vtu_f64, plane_z, plane_field, normals: o.normals.unwrap_or(false) })
}

/// `case.name` (by default the file name's stem).
fn name(l: &Loaded) -> Result<String, InputError> {
    let c = &l.case;
    match &c.case.name {
        Some(n) => {
            check_name("the case name", n).map_err(|m| l.error_at("case", "name", m))?;
            Ok(n.clone())
        }
        None => {
            let stem = Path::new(&l.file)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "case".into());
            check_name("the case name (the file name's stem by default)", &stem)
                .map_err(|m| l.error_at("case", "name", format!("{m}; set `case.name`")))?;
            Ok(stem)
        }
    }
}

/// `scheme.limiter`: the names, and where each may be used.
fn limiter(l: &Loaded, s: &crate::case::file::SchemeSection, method: Method, d: usize) -> Result<tsph::Limiter, InputError> {
    use tsph::Limiter as L;
    let Some(name) = s.limiter.as_deref() else {
        // Default: the recommended scheme for TSPH; the baselines as the paper has them.
        return Ok(if method == Method::Tsph { L::DEFAULT } else { L::None });
    };
    let named = [("none", L::None), ("monotone", L::MONOTONE), ("minmod", L::Minmod), ("van_leer", L::VanLeer), ("mc", L::Mc), ("superbee", L::Superbee), ("smooth", L::Smooth), ("default", L::DEFAULT)];
    let lim = choice(l, "scheme", "limiter", name, &named)?;
    if lim != L::None {
        match method {
            Method::Newmark => {
                return Err(l.error_at("scheme", "limiter", "must be `none` for the Newmark method (it has no half step to limit)".into()))
            }
            Method::Tg { .. } if d != 1 => {
                return Err(l.error_at(
                    "scheme",
                    "limiter",
                    "must be `none` for the Taylor-Galerkin method in 2D (the limiter is implemented for tsph, and for tg in 1D with a lumped mass)".into(),
                ))
            }
            Method::Tg { mass: tsph::Mass::Consistent { .. }, .. } => {
                return Err(l.error_at(
                    "scheme",
                    "limiter",
                    "must be `none` for the consistent-mass Taylor-Galerkin method (its mass solve undoes the limiting); use `fem.mass = \"lumped\"`".into(),
                ))
            }
            _ => {}
        }
    }
    Ok(lim)
}

/// Checks a name that becomes part of a file name (`<case>.pvd`, `<probe>.svg`) or a CSV column:
/// 1 to [`NAME_MAX`] characters from `A-Z a-z 0-9 _ . -`, not starting with a dot. `what` names
/// it in the message.
pub fn check_name(what: &str, name: &str) -> Result<(), String> {
    let valid = "1 to 64 characters from A-Z, a-z, 0-9, `_`, `.`, `-`, not starting with `.`";
    if name.is_empty() {
        return Err(format!("{what} is empty; valid: {valid}"));
    }
    if name.chars().count() > NAME_MAX {
        return Err(format!(
            "{what} `{}` has {} characters; valid: {valid}",
            clip(name),
            name.chars().count()
        ));
    }
    if let Some(c) = name.chars().find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-'))) {
        return Err(format!(
            "{what} `{}` contains {:?}; valid: {valid}",
            clip(name),
            c
        ));
    }
    if name.starts_with('.') {
        return Err(format!("{what} `{}` starts with `.`; valid: {valid}", clip(name)));
    }
    Ok(())
}

/// Probe names that would collide with another column or output file (compared ignoring case,
/// for case-insensitive file systems): the time column `t`; for the specimen, the maps
/// `evp.svg` and `deformed.svg`.
pub fn reserved_probe_names(geometry: &Geometry) -> &'static [&'static str] {
    match geometry {
        Geometry::Bar { .. } => &["t"],
        Geometry::Specimen { .. } => &["t", "evp", "deformed"],
        Geometry::Block { .. } => &["t", "plane"],
    }
}

fn probe_entries(l: &Loaded, geometry: &Geometry) -> Result<Vec<ProbeSpec>, InputError> {
    let d = geometry.dim();
    let defaults: &[&str] = match geometry {
        Geometry::Bar { .. } => &["sigma_L", "v_mid"],
        Geometry::Specimen { .. } => &["vy_top", "syy_bottom", "evp_A"],
        Geometry::Block { .. } => &["vy_top", "syy_bottom"],
    };
    let sections: Vec<ProbeSection> = if l.case.probe.is_empty() {
        defaults
            .iter()
            .map(|n| ProbeSection {
                name: n.to_string(),
                field: None,
                x: None,
                y: None,
                z: None,
                face: None,
                reference: None,
            })
            .collect()
    } else {
        l.case.probe.clone()
    };
    let mut out: Vec<ProbeSpec> = Vec::new();
    for (k, p) in sections.iter().enumerate() {
        let err = |key: &str, m: String| l.error_at_probe(k, key, m);
        check_name("the probe name", &p.name).map_err(|m| err("name", m))?;
        if let Some(r) = reserved_probe_names(geometry).iter().find(|r| r.eq_ignore_ascii_case(&p.name)) {
            return Err(err(
                "name",
                format!(
                    "`{}` is reserved (it would collide with `{r}`); reserved for a {}: {}",
                    p.name,
                    geometry.kind(),
                    reserved_probe_names(geometry).join(", ")
                ),
            ));
        }
        if out.iter().any(|q| q.name.eq_ignore_ascii_case(&p.name)) {
            return Err(err("name", format!("`{}` is used twice (names are compared ignoring case)", p.name)));
        }
        let predefined = match (geometry, p.name.as_str()) {
            (Geometry::Bar { length, .. }, "sigma_L") => Some((Field::Stress(0), [*length, 0.0, 0.0])),
            (Geometry::Bar { length, .. }, "v_mid") => Some((Field::Velocity(0), [0.5 * length, 0.0, 0.0])),
            (Geometry::Specimen { height, .. }, "vy_top") => Some((Field::Velocity(1), [0.0, *height, 0.0])),
            (Geometry::Specimen { .. }, "syy_bottom") => Some((Field::Stress(1), [0.0, 0.0, 0.0])),
            (Geometry::Specimen { width, .. }, "evp_A") => Some((Field::Evp, [*width, 0.0, 0.0])),
            (Geometry::Block { width, height, depth, .. }, "vy_top") => Some((Field::Velocity(1), [0.5 * width, *height, 0.5 * depth])),
            (Geometry::Block { width, depth, .. }, "syy_bottom") => Some((Field::Stress(1), [0.5 * width, 0.0, 0.5 * depth])),
            _ => None,
        };
        let reaction = match &p.face {
            Some(f) => Some(crate::case::faces::reaction_probe(l, p, f, d)?),
            None => None,
        };
        let (field, x) = match (&p.field, p.x, predefined) {
            _ if reaction.is_some() => (Field::Stress(0), [0.0; 3]),
            (Some(f), Some(x), _) => {
                let strain = strain_names(d).iter().any(|(n, _)| n == f);
                let field = if strain { Some(Field::Evp) } else { parse_field(f, d) };
                let field = field.ok_or_else(|| {
                    let valid = match d {
                        1 => "sigma, v, evp, strain",
                        2 => "sxx, syy, szz, sxy, vx, vy, evp, exx, eyy, ezz, exy",
                        _ => "sxx, syy, szz, sxy, syz, szx, vx, vy, vz, evp, exx, eyy, ezz, exy, eyz, ezx",
                    };
                    err("field", format!("`{}` is not a {d}D field; valid: {valid}", clip(f)))
                })?;
                let y = match (d, p.y) {
                    (1, Some(_)) => return Err(err("y", "is not used by a bar1d case".into())),
                    (2 | 3, None) => return Err(err("y", format!("is required for probe `{}` of a {} case", p.name, geometry.kind()))),
                    (_, y) => y.unwrap_or(0.0),
                };
                let z = match (d, p.z) {
                    (1 | 2, Some(_)) => return Err(err("z", format!("is not used by a {} case", geometry.kind()))),
                    (3, None) => return Err(err("z", format!("is required for probe `{}` of a block3d case", p.name))),
                    (_, z) => z.unwrap_or(0.0),
                };
                (field, [x, y, z])
            }
            (None, None, Some(pre)) if p.y.is_none() && p.z.is_none() => pre,
            _ => {
                let pre: Vec<&str> = defaults.to_vec();
                return Err(err(
                    "name",
                    format!(
                        "`{}` needs `field` and the position (`x`{}); predefined names: {}",
                        p.name,
                        match d {
                            1 => "",
                            2 => ", `y`",
                            _ => ", `y`, `z`",
                        },
                        pre.join(", ")
                    ),
                ));
            }
        };
        let inside = match *geometry {
            Geometry::Bar { length, .. } => (0.0..=length).contains(&x[0]),
            Geometry::Specimen { width, height, .. } => {
                (0.0..=width).contains(&x[0]) && (0.0..=height).contains(&x[1])
            }
            Geometry::Block { width, height, depth, .. } => {
                (0.0..=width).contains(&x[0]) && (0.0..=height).contains(&x[1]) && (0.0..=depth).contains(&x[2])
            }
        };
        if !(x.iter().all(|v| v.is_finite()) && inside) {
            let at: Vec<String> = x[..d].iter().map(|&v| short(v)).collect();
            // The key of the first coordinate outside the box's extent along its axis.
            let extents: Vec<f64> = match *geometry {
                Geometry::Bar { length, .. } => vec![length],
                Geometry::Specimen { width, height, .. } => vec![width, height],
                Geometry::Block { width, height, depth, .. } => vec![width, height, depth],
            };
            let axis = (0..d).find(|&k| !(x[k].is_finite() && (0.0..=extents[k]).contains(&x[k]))).unwrap_or(0);
            return Err(err(["x", "y", "z"][axis], format!("position ({}) of probe `{}` is outside the body", at.join(", "), p.name)));
        }
        let reference = crate::case::reference::parse(l, k, p.reference.as_ref())?;
        let strain = match (&p.field, &reaction) {
            (Some(f), None) => strain_names(d).iter().find(|(n, _)| n == f).map(|&(_, c)| c),
            _ => None,
        };
        if strain.is_some() && l.case.case.method == "newmark" {
            return Err(err("field", format!("`{}`: strain probes need `case.method = \"tsph\"` or `\"tg\"` (Newmark has elements, not particles)", p.field.as_deref().unwrap_or(""))));
        }
        out.push(ProbeSpec {
            name: p.name.clone(),
            field,
            x,
            reaction,
            reference,
            strain,
        });
    }
    Ok(out)
}

/// `Problem<T, A>` as `Problem<T, B>` when `A == B`.
fn convert<T: Real, const A: usize, const B: usize>(p: Problem<T, A>) -> Option<Problem<T, B>> {
    let any: &dyn std::any::Any = &p as &dyn std::any::Any;
    any.downcast_ref::<Problem<T, B>>().cloned()
}

impl Setup {
    /// `true` if some material of the case is viscoplastic (Perzyna): only then can the
    /// viscoplastic strain be non-zero, and only then do the outputs that report it (`evp.svg`,
    /// the specimen's band figures) mean something.
    pub fn plastic(&self) -> bool {
        let perzyna = |m: &Material<f64>| matches!(m.model, Model::Perzyna(_));
        perzyna(&self.material) || self.materials.iter().any(|e| perzyna(&e.material))
    }

    /// The body's shape in dimension `D`, if the body is not the whole box and `D` is its
    /// dimension.
    pub fn shape<const D: usize>(&self) -> Option<tsph::shape::Shape<D>> {
        let any: &dyn std::any::Any = match self.body.as_ref()? {
            Body::Two(s) => s.as_ref(),
            Body::Three(s) => s.as_ref(),
        };
        any.downcast_ref::<tsph::shape::Shape<D>>().copied()
    }

    /// `tsph check`'s report of the body ([`crate::case::regions::report`]); `None` for the
    /// whole box.
    pub fn body_report(&self) -> Option<crate::case::regions::BodyReport> {
        match self.geometry {
            Geometry::Specimen { width, height, nx, ny } => {
                let lat = tsph::Lattice::<f64, 2>::new([nx, ny], [width, height]).ok()?.with_body(self.shape::<2>()?).ok()?;
                crate::case::regions::report(&lat)
            }
            Geometry::Block { width, height, depth, nx, ny, nz } => {
                let lat = tsph::Lattice::<f64, 3>::new([nx, ny, nz], [width, height, depth]).ok()?.with_body(self.shape::<3>()?).ok()?;
                crate::case::regions::report(&lat)
            }
            Geometry::Bar { .. } => None,
        }
    }

    /// The core problem in scalar type `T` and dimension `D` (which must match the geometry).
    pub fn problem<T: Real, const D: usize>(&self) -> Result<Problem<T, D>, CoreError> {
        let material = convert_material::<T>(&self.material);
        let kernel = Kernel {
            h_over_dx: T::of(self.kernel.h_over_dx),
            interpolation: self.kernel.interpolation,
            gradient: self.kernel.gradient,
            symmetry: self.kernel.symmetry,
            shape: self.kernel.shape,
        };
        let (v0, tf, dt) = (T::of(self.v0), T::of(self.duration), T::of(self.dt));
        // The kind fixes the dimension; the generic D must agree (a 1D problem converts to
        // `Problem<T, 1>` only when D == 1).
        let p: Option<Problem<T, D>> = match self.geometry {
            Geometry::Bar { length, particles } => {
                let b = tsph::cases::bar(T::of(length), particles, material, v0, tf, dt, kernel)?;
                convert(b)
            }
            Geometry::Specimen { width, height, nx, ny } => {
                let b = tsph::cases::specimen(T::of(width), T::of(height), nx, ny, material, v0, tf, dt, kernel)?;
                convert(b)
            }
            Geometry::Block { width, height, depth, nx, ny, nz } => {
                // No paper conditions: the faces come from the [[boundary]] entries below.
                let b = Problem::<T, 3> {
                    lattice: tsph::Lattice::new([nx, ny, nz], [T::of(width), T::of(height), T::of(depth)])?,
                    material,
                    materials: tsph::Materials::new(),
                    boundary: tsph::Boundary::new(),
                    dt,
                    kernel,
                    method: tsph::Method::Tsph,
                    allow_unstable: false,
                    limiter: tsph::Limiter::None,
                };
                convert(b)
            }
        };
        let mut p = p.ok_or(CoreError::Invalid {
            what: "dimension does not match the case kind",
        })?;
        for m in self.materials.iter().skip(1) {
            p.materials.push(convert_material(&m.material))?;
        }
        if let Some(entries) = &self.boundary {
            let face_material = |face: tsph::Face| -> Material<T> {
                let k = self.assignment.as_ref().and_then(|a| face_materials(&self.geometry, a, face).first().copied()).unwrap_or(0);
                p.material_at(k as usize).copied().unwrap_or(p.material)
            };
            p.boundary = crate::case::faces::boundary(entries, D, &face_material)?;
        }
        if let Some(shape) = self.shape::<D>() {
            // The body's surface is free (its particles' traction zero in their local frame),
            // but where `[[boundary]] surface = ...` entries say otherwise.
            p.lattice = p.lattice.with_body(shape)?;
            let entries = self.boundary.as_deref().unwrap_or(&[]);
            let part_material = |e: &crate::case::faces::FaceSpec| -> Material<T> {
                let k = match (&self.assignment, &e.surface) {
                    (Some(a), Some(sp)) => surface_materials(&p.lattice, a, sp.part).first().copied().unwrap_or(0),
                    _ => 0,
                };
                p.material_at(k as usize).copied().unwrap_or(p.material)
            };
            let conditions = crate::case::faces::surface_conditions(entries, D, &part_material);
            p.boundary.extrapolate_surface(self.extrapolate_surface);
            for c in conditions {
                p.boundary.push(c)?;
            }
        }
        if self.damping > 0.0 {
            p.boundary.damping(T::of(self.damping))?;
        }
        if let Method::Tg { mass, diagonal } = self.method {
            p.method = tsph::Method::TaylorGalerkin { mass, diagonal };
        }
        // Newmark is unconditionally stable; the TSPH/TG limit does not apply to it.
        p.allow_unstable = self.allow_unstable || self.method == Method::Newmark;
        p.limiter = self.limiter;
        Ok(p)
    }
}
