//! The fast evaluation (vectorised sums, structured wake segments, treecodes for
//! the wake and for the wing at the wake, a rigid wake's block trees kept between
//! steps, the old wake coarsened and convected at a lower rate) against the
//! reference of the same solver, the
//! straightforward direct sum over every segment of the full-rate, uncoarsened
//! wake (`Evaluation::Direct`, a second method of ours). The budget of every
//! numerical shortcut together is 1e-4 of the loads (forces relative to the
//! largest force component, moments to the largest moment component), with a
//! free and with a rigid wake:
//! - one step from the same state (the transport at the FMU's defaults);
//! - 150 steps with 100 wake rows and moving controls, the fast run's wake
//!   coarsened and its merged rows convected at a lower rate, the direct one
//!   full and at the full rate, so both are measured too;
//! - the load change of a 1e-3 rad change of alpha within 1 % of the direct
//!   sum's (finite-difference derivatives and oscillations stay smooth).
//!
//! And bit-identical results across thread counts and after a state round trip.

use std::path::Path;
use uvlm::flight::{Inputs, Loads};
use uvlm::geometry::Aircraft;
use uvlm::lattice::Lattice;
use uvlm::unsteady::{Evaluation, Settings, Simulation};

/// The loads budget of the fast evaluation.
const BUDGET: f64 = 1e-4;

fn transport() -> Lattice {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("aircraft/transport.toml");
    Lattice::from_aircraft(&Aircraft::from_file(&path).unwrap()).unwrap()
}

/// A small tapered wing with a flap and an aileron, 2 m span, 4 x 16 panels:
/// at 40 m/s and 0.01 s steps its 100 wake rows reach 20 spans, as the
/// transport's do, while the direct sum over them stays affordable in a test.
fn small_wing() -> Lattice {
    let text = r#"
name = "small"
speed = 40

[[wing]]
name = "wing"
symmetric = true
apex = [0.0, 0.0, 0.0]
root_chord = 0.3
root_airfoil = "flat"
chordwise_panels = 3
chordwise_spacing = "linear"

  [[wing.partition]]
  span = 0.5
  taper = 0.8
  sweep = 10.0
  dihedral = 4.0
  spanwise_panels = 4

    [wing.partition.control]
    name = "flap"
    chord_fraction = 0.25
    chordwise_panels = 1
    antisymmetric = false

  [[wing.partition]]
  span = 0.5
  taper = 0.75
  sweep = 10.0
  dihedral = 4.0
  spanwise_panels = 4

    [wing.partition.control]
    name = "aileron"
    chord_fraction = 0.25
    chordwise_panels = 1
    antisymmetric = true
"#;
    let aircraft = Aircraft::from_str(text, Path::new("."), "small wing").unwrap();
    Lattice::from_aircraft(&aircraft).unwrap()
}

/// Inputs of step k: alpha (rad) with sideslip and rates, every control moving
/// by 3 deg with its own phase.
fn inputs(k: usize, n_controls: usize, alpha: f64) -> Inputs {
    let mut i = Inputs::at_rest(n_controls);
    i.velocity = [40.0 * alpha.cos(), 1.0, 40.0 * alpha.sin()];
    i.rates = [0.1, 0.05, 0.0];
    i.attitude = [0.0, alpha, 0.0];
    for (c, d) in i.deflections.iter_mut().enumerate() {
        *d = 3f64.to_radians() * (0.3 * k as f64 + c as f64).sin();
    }
    i
}

fn alpha() -> f64 {
    4f64.to_radians()
}

/// The loads of a steady start and `steps` steps of 0.01 s at the FMU's
/// defaults (100 wake rows) with the inputs of [`inputs`].
fn run(
    lattice: &Lattice,
    evaluation: Evaluation,
    free_wake: bool,
    steps: usize,
    alpha: f64,
) -> (Simulation, Vec<Loads>) {
    let n = lattice.controls.len();
    let settings = Settings {
        free_wake,
        ..Settings::default()
    };
    let mut sim = Simulation::new(lattice.clone(), settings).unwrap();
    sim.set_evaluation(evaluation);
    sim.set_inputs(&inputs(0, n, alpha)).unwrap();
    let mut out = vec![sim.initialize().unwrap()];
    for k in 1..=steps {
        sim.set_inputs(&inputs(k, n, alpha)).unwrap();
        out.push(sim.step(0.01).unwrap());
    }
    (sim, out)
}

/// Largest difference of the components of `a` and `b`, forces relative to the
/// largest force component of `b`, moments to its largest moment component.
fn relative(a: &Loads, b: &Loads) -> f64 {
    let rel = |x: &[f64; 3], y: &[f64; 3]| {
        let s = y.iter().map(|v| v.abs()).fold(0.0, f64::max);
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs() / s)
            .fold(0.0, f64::max)
    };
    rel(&a.force, &b.force).max(rel(&a.moment, &b.moment))
}

/// The largest [`relative`] difference over two runs, step by step.
fn worst(a: &[Loads], b: &[Loads]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| relative(a, b))
        .fold(0.0, f64::max)
}

fn difference(a: &Loads, b: &Loads) -> Loads {
    let d = |x: &[f64; 3], y: &[f64; 3]| [x[0] - y[0], x[1] - y[1], x[2] - y[2]];
    Loads {
        force: d(&a.force, &b.force),
        moment: d(&a.moment, &b.moment),
        ..a.clone()
    }
}

#[test]
fn one_step_from_the_same_state_is_within_the_budget() {
    // the transport at the FMU's defaults, its wake coarsened by the fast steps
    let l = transport();
    for free_wake in [true, false] {
        let (sim, _) = run(&l, Evaluation::Fast, free_wake, 12, alpha());
        let mut direct = sim.clone();
        direct.set_evaluation(Evaluation::Direct);
        let mut fast = sim;
        let n = l.controls.len();
        fast.set_inputs(&inputs(13, n, alpha())).unwrap();
        direct.set_inputs(&inputs(13, n, alpha())).unwrap();
        let (a, b) = (fast.step(0.01).unwrap(), direct.step(0.01).unwrap());
        let d = relative(&a, &b);
        eprintln!("one step, free wake {free_wake}: loads differ by {d:.2e} relative");
        assert!(d < BUDGET, "free wake {free_wake}: {d:e}");
    }
}

#[test]
fn coarsened_fast_run_follows_the_full_direct_run() {
    // 150 steps with 100 rows of 0.4 m (20 spans) and moving controls: the
    // fast run merges its old rows, the direct run keeps every one
    let l = small_wing();
    let steps = 150;
    for free_wake in [true, false] {
        let (sim, fast) = run(&l, Evaluation::Fast, free_wake, steps, alpha());
        let (full, direct) = run(&l, Evaluation::Direct, free_wake, steps, alpha());
        assert!(
            sim.wake_panels() * 2 < full.wake_panels(),
            "the fast run's wake is coarsened: {} rings against {}",
            sim.wake_panels(),
            full.wake_panels()
        );
        let worst = worst(&fast, &direct);
        eprintln!(
            "{steps} steps, free wake {free_wake}: loads differ by at most {worst:.2e} \
             relative ({} wake rings against {})",
            sim.wake_panels(),
            full.wake_panels()
        );
        assert!(worst < BUDGET, "free wake {free_wake}: {worst:e}");
    }
}

#[test]
fn a_small_alpha_change_changes_the_loads_as_in_the_direct_sum() {
    let l = small_wing();
    let steps = 30;
    for free_wake in [true, false] {
        let change = |evaluation| {
            let (_, base) = run(&l, evaluation, free_wake, steps, alpha());
            let (_, moved) = run(&l, evaluation, free_wake, steps, alpha() + 1e-3);
            moved
                .iter()
                .zip(&base)
                .map(|(m, b)| difference(m, b))
                .collect::<Vec<_>>()
        };
        let (fast, direct) = (change(Evaluation::Fast), change(Evaluation::Direct));
        let worst = worst(&fast, &direct);
        eprintln!(
            "alpha + 1e-3 rad, free wake {free_wake}: the load change differs from the \
             direct sum's by at most {worst:.2e} of it"
        );
        assert!(worst < 0.01, "free wake {free_wake}: {worst:e}");
    }
}

#[test]
fn fast_path_is_reproducible_across_threads_and_state_restore() {
    // the restored state and the clone built in another pool start without the
    // rigid wake's kept block trees, the original goes on with them; the wake of
    // 100 rows is coarsened
    for free_wake in [true, false] {
        reproducible(free_wake);
    }
}

fn reproducible(free_wake: bool) {
    let l = transport();
    let (sim, _) = run(&l, Evaluation::Fast, free_wake, 14, alpha());
    let n = sim.lattice().controls.len();
    let json = serde_json::to_string(&sim).unwrap();
    let mut restored: Simulation = serde_json::from_str(&json).unwrap();
    let mut original = sim.clone();
    let mut single = sim.clone();
    for k in 15..20 {
        let what = format!("step {k}, free wake {free_wake}");
        let i = inputs(k, n, alpha());
        step_alike([&mut original, &mut restored, &mut single], &i, &what);
    }
}

/// One 0.01 s step of `original`, `restored` and `single` (the last in a
/// one-thread pool) at inputs `i`: the same loads, bit for bit.
fn step_alike(sims: [&mut Simulation; 3], i: &Inputs, what: &str) {
    let [original, restored, single] = sims;
    original.set_inputs(i).unwrap();
    restored.set_inputs(i).unwrap();
    single.set_inputs(i).unwrap();
    let a = original.step(0.01).unwrap();
    let b = restored.step(0.01).unwrap();
    let c = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| single.step(0.01).unwrap());
    assert_eq!(a, b, "state restore, {what}");
    assert_eq!(a, c, "one thread, {what}");
}

#[test]
fn the_first_step_after_a_start_is_reproducible_across_threads_and_state_restore() {
    // The start prepares the first step's influences (the trailing-edge rings of
    // a 0.01 s step at the start's inputs); a state restored right after the start
    // has none and builds them in its first step, a clone in a one-thread pool
    // goes on with them: the same loads, bit for bit, at fixed inputs (which the
    // prepared influences are of) and with the controls moved in the first step
    // (where they are not used).
    let l = transport();
    let n = l.controls.len();
    for free_wake in [true, false] {
        for moved in [false, true] {
            let settings = Settings {
                free_wake,
                ..Settings::default()
            };
            let mut original = Simulation::new(l.clone(), settings).unwrap();
            original.set_inputs(&inputs(0, n, alpha())).unwrap();
            original.initialize().unwrap();
            let json = serde_json::to_string(&original).unwrap();
            let mut restored: Simulation = serde_json::from_str(&json).unwrap();
            let mut single = original.clone();
            for k in 1..4 {
                let i = inputs(if moved { k } else { 0 }, n, alpha());
                let what = format!("step {k}, free wake {free_wake}, controls moved {moved}");
                step_alike([&mut original, &mut restored, &mut single], &i, &what);
            }
        }
    }
}

/// Benchmark case 3: when the control surfaces move, the fast path keeps the
/// influence matrix and updates only the columns of the rings that moved and the
/// rows of the collocation points that moved, solves by GMRES preconditioned with
/// the LU of an earlier geometry, and takes the wing-induced velocity at the load
/// points from a precomputed influence plus a direct sum over the moved part. The
/// reference is the plain path: rings, matrix and LU rebuilt from scratch at every
/// control move and direct sums everywhere. With a cored wake (k_wake > 0, no
/// wake treecode: the wake sums of both paths differ by rounding only; what is
/// left is the wing's treecode at the wake vertices, about 6e-8 here at its
/// opening angle for the 1e-4 budget, while the control-move updates alone agree
/// to 1e-12; a wrong update moves the loads by far more) the loads must agree
/// within 1e-6
/// relative: for tiny deflection changes (1e-7 rad a step), for a
/// jump of the aileron from 0 to 20 deg (which refactors the matrix), and for every
/// control moving every step, with sideslip, rates and a free wake. A state
/// restored right after the jump continues bit-identically (its caches are rebuilt
/// for the factored geometry the state names).
#[test]
fn control_moves_give_the_loads_of_a_full_rebuild() {
    let l = transport();
    let n = l.controls.len();
    let aileron = l
        .controls
        .iter()
        .position(|c| c.name == "aileron")
        .expect("transport has an aileron");
    // a wake of 4 rows of 0.4 m, within a span of the transport (2.04 m), where
    // the fast convection evaluates every row at every step: what is compared is
    // the control moves' updates, not the multi-rate convection's hold
    let settings = Settings {
        max_wake_rows: 4,
        k_wake: 0.05,
        ..Settings::default()
    };
    let schedule = |k: usize| {
        let mut i = inputs(0, n, 3f64.to_radians());
        i.rates = [0.2, -0.05, 0.1];
        i.deflections = vec![0.0; n];
        match k {
            // tiny moves of every control
            0..=4 => i.deflections.iter_mut().for_each(|d| *d = 1e-7 * k as f64),
            // aileron 0 -> 20 deg at once, then held
            5..=7 => i.deflections[aileron] = 20f64.to_radians(),
            // everything moving every step, 2-4 deg
            _ => {
                for (c, d) in i.deflections.iter_mut().enumerate() {
                    *d = (2.0 + c as f64).to_radians() * (0.7 * k as f64 + c as f64).sin();
                }
            }
        }
        i
    };
    let steps = 14;
    let mut sims: Vec<Simulation> = [Evaluation::Fast, Evaluation::Direct]
        .iter()
        .map(|&e| {
            let mut s = Simulation::new(l.clone(), settings.clone()).unwrap();
            s.set_evaluation(e);
            s.set_inputs(&schedule(0)).unwrap();
            s.initialize().unwrap();
            s
        })
        .collect();
    let mut worst: f64 = 0.0;
    let mut restored: Option<Simulation> = None;
    for k in 1..=steps {
        let loads: Vec<Loads> = sims
            .iter_mut()
            .map(|s| {
                s.set_inputs(&schedule(k)).unwrap();
                s.step(0.01).unwrap()
            })
            .collect();
        let d = relative(&loads[1], &loads[0]);
        eprintln!("step {k}: loads differ by {d:.2e} relative");
        worst = worst.max(d);
        if let Some(r) = &mut restored {
            r.set_inputs(&schedule(k)).unwrap();
            assert_eq!(r.step(0.01).unwrap(), loads[0], "restored state, step {k}");
        }
        if k == 5 {
            let json = serde_json::to_string(&sims[0]).unwrap();
            restored = Some(serde_json::from_str(&json).unwrap());
        }
    }
    // The loads leave out the induction of the legs a control has parted from its
    // neighbour's (O(1/delta), src/solver/influence.rs side_twins) by subtracting it
    // from the sum, whose rounding of that term (1e-16 of it) stays and differs
    // between the two evaluations (1.0e-8 measured with it); the wing treecode at
    // the wake vertices at its angle for the 1e-4 budget adds about 6e-8.
    assert!(worst < 1e-6, "{worst:e}");
}

/// Largest difference of the components of `a` and `b` over a whole run, forces
/// relative to the largest force component of `b` in the run, moments to its
/// largest moment component.
fn worst_of_run(a: &[Loads], b: &[Loads]) -> f64 {
    let largest = |f: fn(&Loads) -> [f64; 3]| {
        b.iter()
            .flat_map(|x| f(x).map(f64::abs))
            .fold(0.0, f64::max)
    };
    let (fmax, mmax) = (largest(|x| x.force), largest(|x| x.moment));
    a.iter()
        .zip(b)
        .map(|(a, b)| {
            let d = difference(a, b);
            let f = d.force.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let m = d.moment.iter().map(|v| v.abs()).fold(0.0, f64::max);
            (f / fmax).max(m / mmax)
        })
        .fold(0.0, f64::max)
}

/// Bang-bang controls: the flap and the aileron jump by 20 deg for three steps in
/// seven, on top of the 2-4 deg moving at 0.7 rad per step, 150 steps with the
/// default 100 rows (the wing's bound circulation, and with it the velocity at
/// the far rows that the multi-rate convection holds, changes by its own order
/// from step to step). Against the full-rate, uncoarsened direct run within the
/// budget, relative to the run's largest force and moment components: in such a
/// run every moment component passes near zero at some step, where a step's own
/// largest component would measure the rounding of the direct sum (3.4e-4 of it
/// there with the far rows at every step, 4.6e-5 of the run's largest).
#[test]
fn bang_bang_controls_stay_within_the_budget() {
    let l = small_wing();
    let n = l.controls.len();
    let schedule = |k: usize| {
        let mut i = inputs(k, n, alpha());
        let jump = if k % 7 < 3 { 20f64.to_radians() } else { 0.0 };
        for (c, d) in i.deflections.iter_mut().enumerate() {
            let sign = if c == 0 { 1.0 } else { -1.0 };
            *d = sign * jump + (2.0 + c as f64).to_radians() * (0.7 * k as f64 + c as f64).sin();
        }
        i
    };
    let run = |evaluation| {
        let mut sim = Simulation::new(l.clone(), Settings::default()).unwrap();
        sim.set_evaluation(evaluation);
        sim.set_inputs(&schedule(0)).unwrap();
        let mut out = vec![sim.initialize().unwrap()];
        for k in 1..=150 {
            sim.set_inputs(&schedule(k)).unwrap();
            out.push(sim.step(0.01).unwrap());
        }
        out
    };
    let (fast, direct) = (run(Evaluation::Fast), run(Evaluation::Direct));
    let worst = worst_of_run(&fast, &direct);
    eprintln!(
        "bang-bang controls, 150 steps: loads differ by at most {worst:.2e} of the run's largest"
    );
    assert!(worst < BUDGET, "{worst:e}");
}
