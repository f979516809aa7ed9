//! Loads that do not depend on how the simulation is stepped: the trailing-edge
//! ring along the local flow with each step's K v dt (Eq. 3.7), the closed wake
//! (3.3.5), the steady start independent of the first step, rows of at most
//! `max_row_length`. References: the steady solver (3.3.5, same lattice) for
//! constant inputs, the untruncated wake for truncated ones, the run with uniform
//! steps for runs whose first step differs.

use std::path::Path;
use uvlm::flight::{Inputs, Loads};
use uvlm::geometry::Aircraft;
use uvlm::lattice::Lattice;
use uvlm::solver::steady;
use uvlm::unsteady::{Evaluation, Settings, Simulation};

use crate::common::{level_flight, rectangle};

fn aircraft(name: &str) -> Lattice {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("aircraft")
        .join(name);
    Lattice::from_aircraft(&Aircraft::from_file(&path).unwrap()).unwrap()
}

fn rigid(max_wake_rows: usize) -> Settings {
    Settings {
        free_wake: false,
        max_wake_rows,
        rho: 1.225,
        compressibility: false,
        ..Settings::default()
    }
}

/// Relative difference of `a` from `b`.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Loads at t = 0 and after each of the steps `dts`, constant `inputs`.
fn history(
    lattice: &Lattice,
    settings: Settings,
    evaluation: Evaluation,
    inputs: &Inputs,
    dts: &[f64],
) -> Vec<Loads> {
    let mut sim = Simulation::new(lattice.clone(), settings).unwrap();
    sim.set_evaluation(evaluation);
    sim.set_inputs(inputs).unwrap();
    let mut out = vec![sim.initialize().unwrap()];
    for &dt in dts {
        out.push(sim.step(dt).unwrap());
    }
    out
}

/// Steps: `first`, then `n` of `dt`.
fn steps(first: f64, dt: f64, n: usize) -> Vec<f64> {
    std::iter::once(first)
        .chain(std::iter::repeat_n(dt, n))
        .collect()
}

/// A steady start with constant inputs stays on the steady solution at t = 0 and
/// after every step, whatever the first step (1e-6 s up) and `max_wake_rows`
/// (0 = unlimited): 1e-4 with the direct sum, rigid wake, flat wings of aspect
/// ratio 4 and 6 at 5 deg. The fast evaluation's budget (treecode and vectorised
/// sums, docs/performance.md: loads within 1e-6 of the direct sum) is added.
#[test]
fn steady_start_equals_steady_whatever_the_first_step_and_the_rows() {
    let inputs = level_flight(30.0, 5f64.to_radians(), 0);
    let mut worst: [f64; 2] = [0.0; 2];
    let evaluations = [Evaluation::Direct, Evaluation::Fast];
    for ar in [4.0, 6.0] {
        let lattice = rectangle(ar, 4, 6, "linear");
        let s = steady::solve(&lattice, &inputs, 1.225).unwrap().loads;
        for (e, evaluation) in evaluations.into_iter().enumerate() {
            for rows in [0, 1, 8, 60] {
                for first in [1e-6, 1e-5, 1e-3, 1.0 / 160.0, 0.05] {
                    let dts = steps(first, 1.0 / 160.0, 3);
                    let h = history(&lattice, rigid(rows), evaluation, &inputs, &dts);
                    for (k, l) in h.iter().enumerate() {
                        let d = rel(l.cl, s.cl).max(rel(l.cm, s.cm));
                        worst[e] = worst[e].max(d);
                        println!(
                            "AR {ar} {evaluation:?} rows {rows} first {first:e} step {k}: \
                             CL {} Cm {} ({d:.2e})",
                            l.cl, l.cm
                        );
                    }
                }
            }
        }
    }
    println!("worst: direct {:.2e}, fast {:.2e}", worst[0], worst[1]);
    assert!(worst[0] < 1e-4, "direct: {:e}", worst[0]);
    assert!(worst[1] < 1e-4 + 1e-6, "fast: {:e}", worst[1]);
}

/// Heave of `aircraft/rect_ar4.toml` (h = 0.1 c sin(w t), k = w c / 2V = 0.5),
/// rigid wake, steady start, steps of 1/160 s after a `first` step: the CL
/// amplitude over the fourth cycle, and the CL history.
fn heave(first: f64, max_wake_rows: usize, cycles: f64) -> (f64, Vec<(f64, f64)>) {
    let lattice = aircraft("rect_ar4.toml");
    let (v, c) = (30.0, lattice.reference.chord);
    let (h, w) = (0.1 * c, 0.5 * 2.0 * v / c);
    let mut sim = Simulation::new(lattice.clone(), rigid(max_wake_rows)).unwrap();
    let at = |t: f64| {
        // heave up h sin(w t): the air comes from above, w_body = -dh/dt (z down)
        let mut i = Inputs::at_rest(0);
        i.velocity = [v, 0.0, -h * w * (w * t).cos()];
        i
    };
    sim.set_inputs(&at(0.0)).unwrap();
    sim.initialize().unwrap();
    let period = 2.0 * std::f64::consts::PI / w;
    let mut t = 0.0;
    let mut dt = first;
    let mut out = Vec::new();
    while t < cycles * period {
        // the inputs of the middle of the step (zero-order hold of a sampled motion)
        sim.set_inputs(&at(t + 0.5 * dt)).unwrap();
        let l = sim.step(dt).unwrap();
        t += dt;
        dt = 1.0 / 160.0;
        out.push((t, l.cl));
    }
    let last: Vec<f64> = out
        .iter()
        .filter(|(t, _)| *t >= (cycles - 1.0) * period)
        .map(|p| p.1)
        .collect();
    let (lo, hi) = last
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    (0.5 * (hi - lo), out)
}

/// The heave amplitude does not depend on the first step: 10 times shorter or
/// 4 times longer than the others changes it by less than 0.5 % (reference: the
/// same run with uniform steps).
#[test]
fn heave_amplitude_does_not_depend_on_the_first_step() {
    let dt = 1.0 / 160.0;
    let (uniform, _) = heave(dt, 100, 4.0);
    for first in [dt / 10.0, 4.0 * dt] {
        let (a, _) = heave(first, 100, 4.0);
        let r = a / uniform - 1.0;
        println!("first step {first:e} s: CL amplitude {a:.5} against {uniform:.5} ({r:+.2e})");
        assert!(r.abs() < 5e-3, "{first:e}: {r:e}");
    }
}

/// Closing the kept wake: a heave oscillation (k = 0.5: the wake's wavelength is
/// 6.3 chords) with the wake cut at 16, 32 and 64 rows (3, 6 and 12 chords), and
/// a sharp-edged gust with the same rows, against the untruncated wake (reference),
/// steady start, rigid wake, `aircraft/rect_ar4.toml`.
#[test]
fn closed_truncated_wake_follows_the_untruncated_one() {
    let dt = 1.0 / 160.0;
    let (full, _) = heave(dt, 0, 4.0);
    for (rows, limit) in [(16, 0.03), (32, 0.01), (64, 0.005)] {
        let (cut, _) = heave(dt, rows, 4.0);
        let r = cut / full - 1.0;
        println!("heave CL amplitude: {rows} rows {cut:.5}, untruncated {full:.5} ({r:+.2e})");
        assert!(r.abs() < limit, "heave, {rows} rows: {r:e}");
    }
    // an upward gust of 1 m/s (1.9 deg at 30 m/s) from t = 0+ on the wing at 5 deg
    let lattice = aircraft("rect_ar4.toml");
    let gust = |rows: usize| {
        let mut sim = Simulation::new(lattice.clone(), rigid(rows)).unwrap();
        let mut i = level_flight(30.0, 5f64.to_radians(), 0);
        sim.set_inputs(&i).unwrap();
        let c0 = sim.initialize().unwrap().cl;
        i.wind_ned = [0.0, 0.0, -1.0];
        sim.set_inputs(&i).unwrap();
        (0..160)
            .map(|_| sim.step(dt).unwrap().cl - c0)
            .collect::<Vec<f64>>()
    };
    let full = gust(0);
    let jump = full.last().unwrap().abs();
    for (rows, limit) in [(16, 0.03), (32, 0.015), (64, 0.01)] {
        let cut = gust(rows);
        let worst = full
            .iter()
            .zip(&cut)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!(
            "gust: CL rise {jump:.5}, largest difference {rows} rows - untruncated {worst:.2e} ({:.2e} of the rise)",
            worst / jump
        );
        assert!(
            worst < limit * jump,
            "gust, {rows} rows: {worst:e} of {jump:e}"
        );
    }
}

/// Every example aircraft at its nominal speed sheds exactly one row per step of
/// 0.01 s (the FMU's default step) with the default `max_row_length`; a step of
/// 0.1 s at 40 m/s sheds 8 rows of 0.5 m.
#[test]
fn one_row_per_default_step_and_sub_steps_for_long_steps() {
    for (file, speed) in [
        ("transport.toml", 40.0),
        ("canard.toml", 40.0),
        ("rect_ar4.toml", 30.0),
        ("swept_flap.toml", 10.0),
    ] {
        let lattice = aircraft(file);
        let n_controls = lattice.controls.len();
        let mut sim = Simulation::new(lattice, rigid(0)).unwrap();
        sim.set_inputs(&level_flight(speed, 0.05, n_controls))
            .unwrap();
        sim.initialize().unwrap();
        let rows = |s: &Simulation| s.wake().shed_rows();
        let mut before = rows(&sim);
        for _ in 0..3 {
            sim.step(0.01).unwrap();
            assert_eq!(rows(&sim), before + 1, "{file}");
            before = rows(&sim);
        }
        if speed == 40.0 {
            sim.step(0.1).unwrap();
            assert_eq!(rows(&sim), before + 8, "{file}");
        }
    }
}

/// Constant inputs on the transport (u 40, w 1.4 m/s): the loads after 0.1 s are
/// those of the steady solver within 0.5 % for communication steps from 1 ms to
/// 0.1 s, rigid wake; the free wake's roll-up moves them by a documented amount.
#[test]
fn communication_step_does_not_change_the_settled_loads() {
    let lattice = aircraft("transport.toml");
    let mut inputs = Inputs::at_rest(lattice.controls.len());
    inputs.velocity = [40.0, 0.0, 1.4];
    let s = steady::solve(&lattice, &inputs, 1.225).unwrap().loads;
    for free_wake in [false, true] {
        let mut spread: Vec<(f64, f64, f64)> = Vec::new();
        for dt in [1e-3f64, 1e-2, 0.1] {
            let settings = Settings {
                free_wake,
                rho: 1.225,
                compressibility: false,
                ..Settings::default()
            };
            let mut sim = Simulation::new(lattice.clone(), settings).unwrap();
            sim.set_inputs(&inputs).unwrap();
            sim.initialize().unwrap();
            let n = (0.1 / dt).round() as usize;
            let mut l = Loads::default();
            for _ in 0..n {
                l = sim.step(dt).unwrap();
            }
            let (dcl, dcm) = (l.cl / s.cl - 1.0, l.cm - s.cm);
            println!(
                "free wake {free_wake}, dt {dt}: CL {:.6} ({dcl:+.2e}), Cm {:.6} (steady {:.6}, {:+.2e} of CL)",
                l.cl, l.cm, s.cm, dcm / s.cl
            );
            spread.push((dt, dcl, dcm / s.cl));
        }
        let limit = if free_wake { 0.02 } else { 5e-3 };
        for (dt, dcl, dcm) in spread {
            assert!(
                dcl.abs() < limit && dcm.abs() < limit,
                "free wake {free_wake}, dt {dt}: CL {dcl:e}, Cm {dcm:e}"
            );
        }
    }
}

/// A master that forms its step sizes as differences of integer-nanosecond times
/// (libcosim does) passes steps of 0.01 s off in their last bits (here from
/// t = 1000 s, up to 1e-11 of the step): the trailing-edge rings (Eq. 3.7) of the
/// first step are kept, bitwise those of the same run in exact 0.01 s steps after
/// the same first one, and the loads follow that run to rounding; both wake
/// models, the transport with its elevator deflected.
#[test]
fn steps_off_in_their_last_bits_keep_the_rings() {
    let lattice = aircraft("transport.toml");
    let mut inputs = level_flight(40.0, 4f64.to_radians(), lattice.controls.len());
    inputs.deflections[1] = (-1f64).to_radians();
    let clock = |k: u64| (100_000 + k) as f64 * 1e7 / 1e9;
    let ragged: Vec<f64> = (0..30).map(|k| clock(k + 1) - clock(k)).collect();
    assert!(ragged[1..].iter().filter(|&&h| h != 0.01).count() > 10);
    for free_wake in [false, true] {
        let settings = Settings {
            free_wake,
            ..Settings::default()
        };
        let run = |dts: &[f64]| {
            let mut sim = Simulation::new(lattice.clone(), settings.clone()).unwrap();
            sim.set_inputs(&inputs).unwrap();
            sim.initialize().unwrap();
            let loads: Vec<Loads> = dts.iter().map(|&dt| sim.step(dt).unwrap()).collect();
            (sim.rings().clone(), loads)
        };
        let uniform: Vec<f64> = std::iter::once(ragged[0]).chain([0.01; 29]).collect();
        let (rings, exact) = run(&uniform);
        let (ragged_rings, off) = run(&ragged);
        assert!(
            ragged_rings == rings,
            "free wake {free_wake}: the rings were rebuilt"
        );
        let worst = exact
            .iter()
            .zip(&off)
            .map(|(a, b)| rel(b.cl, a.cl).max((b.cm - a.cm).abs() / a.cl.abs()))
            .fold(0.0, f64::max);
        println!("free wake {free_wake}: loads differ by at most {worst:.1e} of CL");
        assert!(worst < 1e-10, "free wake {free_wake}: {worst:e}");
    }
}

/// A steady start followed by a step of 1e-5 s and steps of 1/160 s: the free
/// wake of an AR 6 wing with 60 rows does not blow up (the short step merges into
/// the next row), and roll-up moves the lift by less than 1 % from the steady one.
#[test]
fn free_wake_survives_a_tiny_first_step() {
    let lattice = rectangle(6.0, 4, 8, "linear");
    let inputs = level_flight(30.0, 5f64.to_radians(), 0);
    let s = steady::solve(&lattice, &inputs, 1.225).unwrap().loads;
    let settings = Settings {
        max_wake_rows: 60,
        rho: 1.225,
        compressibility: false,
        ..Settings::default()
    };
    let h = history(
        &lattice,
        settings,
        Evaluation::Fast,
        &inputs,
        &steps(1e-5, 1.0 / 160.0, 40),
    );
    let worst = h.iter().map(|l| rel(l.cl, s.cl)).fold(0.0, f64::max);
    println!("free wake, AR 6, 60 rows: CL within {worst:.2e} of steady over 41 steps");
    assert!(worst < 0.01, "{worst:e}");
}
