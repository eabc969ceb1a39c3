//! Capacities and limits of the host, and the lists of valid values of the case file's keys
//! that are not parsed into an enum: every number a case is checked against, in one place.

// Capacities of the workspaces.

/// Largest real-particle count of a 1D bar this host can hold.
pub const BAR_CAPACITY: usize = 1 << 20;
/// Largest particle count (real particles, virtual particles or Taylor-Galerkin Gauss points) of
/// a 2D specimen this host can hold: 401 x 801 = 321 201 real particles and their 640 000
/// triangles fit.
pub const SPECIMEN_CAPACITY: usize = 1 << 20;
/// Largest real-particle count of a 3D block this host can hold (a 101 x 101 x 101 block fits).
pub const BLOCK_CAPACITY: usize = 1 << 20;
/// Most steps one run may take.
pub const MAX_STEPS: f64 = 1e8;

// Limits of the case file's keys.

/// Largest case file [bytes]: 16 MiB (the shipped cases are a few kB; a thousand probes are 60 kB).
pub const CASE_FILE_MAX: u64 = 16 << 20;

/// Largest ratio of the two spacings `width / (nx - 1)` and `height / (ny - 1)` of a TSPH
/// specimen: measured, every lattice from 3 x 3 up with ratio 6 builds its operators with
/// `h_over_dx = 0.5` (the smallest; larger supports only help), in both orientations, every
/// kernel form and both precisions; at ratio 6.5 and `h_over_dx = 0.5` the corner virtual
/// particle has too few neighbours.
pub const SPACING_RATIO_MAX: f64 = 6.0;

/// Particle capacity of the small workspaces.
pub const SMALL: usize = 1 << 14;
/// Operator-entry capacity of the small workspaces.
pub const SMALL_ENTRIES: usize = 1 << 19;

/// Operator entries (neighbour pairs) per operator for the bar.
pub const BAR_ENTRIES: usize = 4 * BAR_CAPACITY;
/// Operator entries per operator for the specimen (interior particles have 4 neighbours, edge
/// particles with grown supports up to about 20).
pub const SPECIMEN_ENTRIES: usize = 8 * SPECIMEN_CAPACITY;
/// Operator entries per operator for the 3D block (interior particles have 8 neighbours; edge
/// and corner particles with grown supports more).
pub const BLOCK_ENTRIES: usize = 16 * BLOCK_CAPACITY;

/// Most VTU snapshots of one run (`steps / output.interval`).
pub const MAX_SNAPSHOTS: u64 = 10_000;
/// Most `[[probe]]` tables.
pub const MAX_PROBES: usize = 1000;

/// Smallest extent (`geometry.length`, `width`, `height`) [m].
pub const EXTENT_MIN: f64 = 1e-6;
/// Largest extent [m].
pub const EXTENT_MAX: f64 = 1e6;

/// Largest `output.magnify`: displacements magnified further leave any plot.
pub const MAGNIFY_MAX: f64 = 1e6;

/// Longest case or probe name.
pub const NAME_MAX: usize = 64;

/// Largest speed of a run, in units of the largest prescribed speed (see [`crate::run::guard`]).
pub const SPEED_FACTOR: f64 = 10.0;

/// Fields a plane map can show (`output.plane_field`).
pub const PLANE_FIELDS: [&str; 10] = ["sxx", "syy", "szz", "sxy", "syz", "szx", "vx", "vy", "vz", "evp"];
