//! Issue 5: the fast evaluation (vectorised sums, structured wake segments,
//! treecode for the wake) gives the loads of the straightforward direct sum within
//! 1e-6 relative, and bit-identical results across thread counts and after a state
//! round trip.

use std::path::Path;
use uvlm::geometry::Aircraft;
use uvlm::simulation::{Evaluation, Inputs, Loads, Settings, Simulation};

fn transport() -> uvlm::lattice::Lattice {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("aircraft/transport.toml");
    Aircraft::from_file(&path).unwrap().lattice().unwrap()
}

fn inputs(k: usize, n_controls: usize) -> Inputs {
    let a = 3f64.to_radians();
    let mut i = Inputs::at_rest(n_controls);
    i.velocity = [40.0 * a.cos(), 1.0, 40.0 * a.sin()];
    i.rates = [0.1, 0.05, 0.0];
    i.attitude = [0.0, a, 0.0];
    for (c, d) in i.deflections.iter_mut().enumerate() {
        *d = 3f64.to_radians() * (0.3 * k as f64 + c as f64).sin();
    }
    i
}

fn run(evaluation: Evaluation, steps: usize) -> (Simulation, Vec<Loads>) {
    let l = transport();
    let n = l.controls.len();
    let settings = Settings {
        max_wake_rows: 12,
        ..Settings::default()
    };
    let mut sim = Simulation::new(l, settings).unwrap();
    sim.set_evaluation(evaluation);
    sim.set_inputs(&inputs(0, n)).unwrap();
    let mut out = vec![sim.initialize().unwrap()];
    for k in 1..=steps {
        sim.set_inputs(&inputs(k, n)).unwrap();
        out.push(sim.step(0.01).unwrap());
    }
    (sim, out)
}

fn relative(a: &Loads, b: &Loads) -> f64 {
    let rel = |x: &[f64; 3], y: &[f64; 3]| {
        let scale = x.iter().map(|v| v.abs()).fold(0.0, f64::max);
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs() / scale)
            .fold(0.0, f64::max)
    };
    rel(&a.force, &b.force).max(rel(&a.moment, &b.moment))
}

#[test]
fn fast_loads_equal_the_direct_sum() {
    // free wake, moving controls, rates and sideslip, past max_wake_rows
    let steps = 25;
    let (_, fast) = run(Evaluation::Fast, steps);
    let (_, direct) = run(Evaluation::Direct, steps);
    let worst = fast
        .iter()
        .zip(&direct)
        .map(|(a, b)| relative(a, b))
        .fold(0.0, f64::max);
    eprintln!("largest relative loads difference fast vs direct: {worst:.3e}");
    assert!(worst < 1e-6, "{worst:e}");
}

#[test]
fn fast_path_is_reproducible_across_threads_and_state_restore() {
    let (sim, _) = run(Evaluation::Fast, 14);
    let n = sim.lattice().controls.len();
    let json = serde_json::to_string(&sim).unwrap();
    let mut restored: Simulation = serde_json::from_str(&json).unwrap();
    let mut original = sim.clone();
    let mut single = sim.clone();
    for k in 15..20 {
        let i = inputs(k, n);
        original.set_inputs(&i).unwrap();
        restored.set_inputs(&i).unwrap();
        single.set_inputs(&i).unwrap();
        let a = original.step(0.01).unwrap();
        let b = restored.step(0.01).unwrap();
        let c = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| single.step(0.01).unwrap());
        assert_eq!(a, b, "state restore, step {k}");
        assert_eq!(a, c, "one thread, step {k}");
    }
}
