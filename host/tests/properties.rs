//! Property tests over random parameters: validation plus a few steps of the core give either an
//! error or a finite result, never a panic (and never a non-finite state that the core did not
//! report). The fuzz target in fuzz/ does the same from arbitrary bytes.

use proptest::prelude::*;
use tsph_host::{case::file as case, case::setup, run};

#[allow(clippy::too_many_arguments)]
fn bar_text(
    particles: i64,
    density: f64,
    young: f64,
    model: &str,
    yield_stress: f64,
    hardening: f64,
    fluidity: f64,
    exponent: f64,
    velocity: f64,
    duration: f64,
    courant: f64,
    h: f64,
    method: &str,
) -> String {
    let dx = 1.0 / (particles.max(2) - 1) as f64;
    let dt = courant * dx / (young.abs() / density.abs().max(1e-300)).sqrt().max(1e-300);
    format!(
        "[case]\nkind = \"bar1d\"\nmethod = \"{method}\"\n[geometry]\nlength = 1.0\nparticles = {particles}\n\
         [material]\ndensity = {density:e}\nyoung = {young:e}\nmodel = \"{model}\"\nyield_stress = {yield_stress:e}\n\
         hardening = {hardening:e}\nfluidity = {fluidity:e}\nexponent = {exponent:e}\n\
         [loading]\nvelocity = {velocity:e}\nduration = {duration:e}\n[time]\ndt = {dt:e}\nend = {:e}\nallow_unstable = true\n\
         [kernel]\nh_over_dx = {h}\n",
        40.0 * dt
    )
}

fn check(text: &str) {
    let Ok(l) = case::parse("prop.toml".into(), text.into(), &[]) else { return };
    let Ok(s) = setup::prepare(&l) else { return };
    match run::smoke(&s, 40) {
        Ok(v) => assert!(v.is_finite()),
        Err(run::RunError::Numerical(m)) => assert!(!m.contains("not caught"), "{m}"),
        Err(_) => {}
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn random_bars_give_an_error_or_a_finite_result(
        particles in -5i64..400,
        density in prop_oneof![Just(-1.0), Just(0.0), 1e-3f64..1e5],
        young in prop_oneof![Just(0.0), 1.0f64..1e12],
        model in prop_oneof![Just("elastic"), Just("perzyna"), Just("plastic")],
        yield_stress in prop_oneof![Just(0.0), 1.0f64..1e8],
        hardening in -1e9f64..1e9,
        fluidity in -1.0f64..1e4,
        exponent in -1.0f64..6.0,
        velocity in -100.0f64..100.0,
        duration in -1e-3f64..1.0,
        courant in 0.01f64..3.0,
        h in 0.3f64..5.0,
        method in prop_oneof![Just("tsph"), Just("tg"), Just("newmark")],
    ) {
        check(&bar_text(particles, density, young, model, yield_stress, hardening, fluidity, exponent, velocity, duration, courant, h, method));
    }

    #[test]
    fn random_specimens_give_an_error_or_a_finite_result(
        nx in 1i64..30,
        ny in 1i64..30,
        poisson in -1.2f64..0.7,
        yield_stress in 1e3f64..1e7,
        hardening in -1e9f64..1e8,
        fluidity in 0.0f64..1e3,
        exponent in 0.0f64..4.0,
        residual in 0.0f64..1.0,
        courant in 0.05f64..1.5,
        method in prop_oneof![Just("tsph"), Just("tg")],
    ) {
        let c_p = (8e7 * (1.0 - poisson) / ((1.0 + poisson) * (1.0 - 2.0 * poisson)).abs().max(1e-9) / 2000.0).sqrt();
        let dx = (0.5 / (nx.max(2) - 1) as f64).min(1.0 / (ny.max(2) - 1) as f64);
        let dt = courant * dx / c_p.max(1.0);
        let text = format!(
            "[case]\nkind = \"specimen2d\"\nmethod = \"{method}\"\n[geometry]\nwidth = 0.5\nheight = 1.0\nnx = {nx}\nny = {ny}\n\
             [material]\ndensity = 2000.0\nyoung = 8e7\npoisson = {poisson}\nmodel = \"perzyna\"\nyield_stress = {yield_stress:e}\n\
             hardening = {hardening:e}\nfluidity = {fluidity:e}\nexponent = {exponent}\nresidual_yield = {:e}\n\
             [loading]\nvelocity = 5.0\nduration = 1.0\n[time]\ndt = {dt:e}\nend = {:e}\nallow_unstable = true\n",
            residual * yield_stress,
            30.0 * dt
        );
        check(&text);
    }
}
