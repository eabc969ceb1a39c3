//! All integration tests of this crate in one binary (one link, one instantiation of the
//! generic solver): each file below is a module; `cargo test --test suite NAME` filters.

mod common;

#[path = "bodies.rs"]
mod bodies;
#[path = "damping.rs"]
mod damping;
#[path = "evp.rs"]
mod evp;
#[path = "exec.rs"]
mod exec;
#[path = "fem.rs"]
mod fem;
#[path = "kernel_shape.rs"]
mod kernel_shape;
#[path = "lanes.rs"]
mod lanes;
#[path = "limiter.rs"]
mod limiter;
#[path = "limiter_storage.rs"]
mod limiter_storage;
#[path = "materials.rs"]
mod materials;
#[path = "newmark.rs"]
mod newmark;
#[path = "operators.rs"]
mod operators;
#[path = "robustness.rs"]
mod robustness;
#[path = "smooth_limiter.rs"]
mod smooth_limiter;
#[path = "solver.rs"]
mod solver;
#[path = "specimen.rs"]
mod specimen;
#[path = "surfaces.rs"]
mod surfaces;
