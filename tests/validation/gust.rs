//! Gusts against independent references: Kussner's function for the sharp-edged
//! gust and Sears' function for the sinusoidal one (2-D thin-airfoil theory, on a
//! wing of very high aspect ratio), the tail's penetration delay on the transport
//! (the kinematics of a gust frozen in the air), and the turbulence inputs against
//! the body motion they mirror (a second method of ours: the rigid-body kinematics
//! of Eq. 3.10).

use crate::common::{level_flight, theodorsen};
use std::f64::consts::{FRAC_PI_2, PI, TAU};
use uvlm::analysis::motion::harmonic_fit;
use uvlm::flight::{Gust, GustShape, Inputs};
use uvlm::lattice::Lattice;
use uvlm::unsteady::{Evaluation, Settings, Simulation};

/// Kussner's function in the exponential approximation, s in semichords.
fn kussner(s: f64) -> f64 {
    1.0 - 0.5 * (-0.13 * s).exp() - 0.5 * (-s).exp()
}

/// Sears' function referenced to the gust at the mid-chord, S(k) = (J0 - i J1) C
/// + i J1 (e^{i w t} convention), as (Re, Im).
fn sears(k: f64) -> (f64, f64) {
    let [j0, j1, _, _] = crate::common::bessel(k);
    let (cr, ci) = theodorsen(k);
    // (j0 - i j1)(cr + i ci) + i j1
    (j0 * cr + j1 * ci, j0 * ci - j1 * cr + j1)
}

/// A flat rectangular wing of chord 1 and aspect ratio `ar`: `nx` equal chordwise
/// panels, `ny` spanwise per half, dense at the tips; moments about the quarter chord.
fn plate(ar: f64, nx: usize, ny: usize) -> Lattice {
    crate::common::rectangle(ar, nx, ny, "halfsine")
}

/// Rigid wake (linear theory's), kept whole, impulsive start (the flat plate at
/// zero incidence starts without circulation, so there is no starting transient).
fn linear(gust: Gust) -> Settings {
    Settings {
        free_wake: false,
        steady_start: false,
        max_wake_rows: 0,
        gust,
        ..Settings::default()
    }
}

/// CL of the plate at the angle atan(w0 / V) by the steady solver: the lift the gust
/// response settles on (a second method of ours; for the normalisation only).
fn steady_cl(l: &Lattice, v: f64, w0: f64) -> f64 {
    uvlm::solver::steady::solve(l, &level_flight(v, (w0 / v).atan(), 0), 1.225)
        .unwrap()
        .loads
        .cl
}

#[test]
fn sharp_edged_gust_follows_kussner() {
    // AR 1000: at AR 20 a finite wing's early lift is 2-D while its steady lift is
    // 1 + 2/AR lower, so CL(s)/CL_steady at s = 2 stands 0.05 above Kussner's (0.64
    // measured with 16 panels) whatever the discretisation. 32 chordwise panels: the
    // value at s = 2, just after the front has left the trailing edge, converges
    // slowly (0.604, 0.583, 0.570 with 8, 16, 32 panels; exact Kussner 0.551), and
    // s = 20 carries the approximation's own error: the exponential form gives
    // 0.963 where the exact function (from Sears' by Fourier inversion) is 0.931
    // and this run 0.934. One step per panel (U dt = c / 32), 4 spanwise panels per
    // half (the lift of a wing this long is that of its 2-D middle): 3 s.
    let (ar, nx) = (1000.0, 32);
    let l = plate(ar, nx, 4);
    let (v, w0): (f64, f64) = (1.0, 0.01);
    let steady = steady_cl(&l, v, w0);
    // the front at the leading edge at t = 0 (0.25 c ahead of the reference point)
    let gust = Gust {
        shape: GustShape::Step,
        amplitude: w0,
        start: 0.25,
        ..Gust::default()
    };
    let mut sim = Simulation::new(l, linear(gust)).unwrap();
    sim.set_inputs(&level_flight(v, 0.0, 0)).unwrap();
    sim.initialize().unwrap();
    let dt = 1.0 / nx as f64 / v;
    let mut worst: (f64, f64) = (0.0, 0.0);
    for k in 1..=10 * nx {
        let cl = sim.step(dt).unwrap().cl;
        let s = 2.0 * v * k as f64 * dt;
        let e = cl / steady - kussner(s);
        if s >= 2.0 - 1e-9 && e.abs() > worst.1.abs() {
            worst = (s, e);
        }
    }
    eprintln!(
        "Kussner, AR {ar}, {nx} chordwise: largest CL/CL_steady - psi(s) = {:+.4} at s = {:.2}",
        worst.1, worst.0
    );
    assert!(worst.1.abs() < 0.03, "{worst:?}");
}

#[test]
fn sine_gust_follows_sears() {
    // The plate of the Kussner test, 16 chordwise panels, 32 at k = 1 (where the
    // lattice's |S| converges from above: +5.9 %, +4.1 %, +3.2 % with 16, 24, 32).
    // Steps: 100 per period, or one per 4 panel lengths of travel if that is more
    // (k = 0.1: 126; at k = 0.1 one step per panel length gives the same |S| to
    // 0.3 % in 13 times the time). Amplitude and phase of CL over the whole
    // period after s = 20 semichords (the start's transient has decayed: at k = 1
    // the fit after s = 40 gives |S| 0.4018 instead of 0.4020), relative to the gust at
    // the mid-chord, against Sears' function normalised by the steady lift of the
    // same wing at the gust's angle: 11 s in all.
    let (v, w0): (f64, f64) = (1.0, 0.01);
    for (k, nx) in [(0.1, 16), (0.25, 16), (0.5, 16), (1.0, 32)] {
        let l = plate(1000.0, nx, 4);
        let lift_per_gust = steady_cl(&l, v, w0);
        let wavelength = PI / k; // k = w c / 2V, w = 2 pi V / wavelength
        let gust = Gust {
            shape: GustShape::Sine,
            amplitude: w0,
            length: wavelength,
            start: 0.25,
            ..Gust::default()
        };
        let mut sim = Simulation::new(l, linear(gust)).unwrap();
        sim.set_inputs(&level_flight(v, 0.0, 0)).unwrap();
        sim.initialize().unwrap();
        let period = wavelength / v;
        let per = (100.0f64).max(period * v * nx as f64 / 4.0).ceil() as usize;
        let dt = period / per as f64;
        let settled = (10.0 / period).ceil() * period; // s = 2 V t / c >= 20
        let steps = ((settled + period) / dt).round() as usize;
        let mut samples = Vec::new();
        for n in 1..=steps {
            let cl = sim.step(dt).unwrap().cl;
            let t = n as f64 * dt;
            if t > settled + 1e-9 {
                // time from the gust front's arrival at the mid-chord (0.5 c aft)
                samples.push((t - 0.5 / v, cl));
            }
        }
        let (_, a, b) = harmonic_fit(&samples, TAU / period).unwrap();
        // CL = |S| sin(w t' + phase) = Re(S) sin(w t') + Im(S) cos(w t'), per w0/V
        let (sr, si) = sears(k);
        let (amp, phase) = (a.hypot(b) / lift_per_gust, b.atan2(a));
        let (amp_ref, phase_ref) = (sr.hypot(si), si.atan2(sr));
        eprintln!(
            "Sears k = {k}, {nx} chordwise: |S| {amp:.4} (reference {amp_ref:.4}), phase {:.2} \
             deg ({:.2})",
            phase.to_degrees(),
            phase_ref.to_degrees()
        );
        assert!((amp / amp_ref - 1.0).abs() < 0.05, "k = {k}: |S| {amp}");
        assert!(
            (phase - phase_ref).abs() < 5f64.to_radians(),
            "k = {k}: phase {phase}"
        );
    }
}

/// The lift of the panels of wing `name` per unit dynamic pressure [m^2]: their
/// pressure jumps over their areas.
fn surface_lift(sim: &Simulation, name: &str) -> f64 {
    let l = sim.lattice();
    let w = l.wings.iter().find(|w| w.name == name).unwrap();
    l.panels
        .iter()
        .zip(sim.delta_cp())
        .filter(|(p, _)| w.strips.contains(&p.strip))
        .map(|(p, cp)| cp * p.area_vector().z)
        .sum()
}

#[test]
fn the_tail_meets_the_gust_after_the_wing() {
    // The transport at 40 m/s in a sharp-edged upward gust whose front is 0.5 m
    // ahead of the wing's apex at t = 0. Each surface's response begins when the
    // front reaches its leading edge; its lift then jumps as the front passes its
    // collocation points, far above what the other surface induces. Onset: the
    // first step whose lift increment exceeds a quarter of that surface's largest
    // increment. Rigid wake (linear theory), dt = 2.5 ms (0.1 m of flight, a
    // quarter of the wing's root chord, 10 steps between wing and tail).
    let aircraft = uvlm::geometry::Aircraft::from_file(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("aircraft/transport.toml"),
    )
    .unwrap();
    let l = Lattice::from_aircraft(&aircraft).unwrap();
    // the most forward point of a surface: its root leading edge (aircraft x aft)
    let apex = |name: &str| {
        let w = l.wings.iter().find(|w| w.name == name).unwrap();
        l.panels
            .iter()
            .filter(|p| w.strips.contains(&p.strip))
            .flat_map(|p| p.corners)
            .fold(f64::INFINITY, |m, c| m.min(c.x))
    };
    let (x_wing, x_tail, x_ref) = (apex("wing"), apex("htail"), l.reference.point.x);
    let (v, dt, ahead) = (40.0, 0.0025, 0.5);
    let gust = Gust {
        shape: GustShape::Step,
        amplitude: 1.0,
        start: x_ref - x_wing + ahead,
        ..Gust::default()
    };
    let settings = Settings {
        free_wake: false,
        max_wake_rows: 40,
        gust,
        ..Settings::default()
    };
    let n = l.controls.len();
    let mut sim = Simulation::new(l, settings).unwrap();
    sim.set_inputs(&level_flight(v, 2f64.to_radians(), n))
        .unwrap();
    sim.initialize().unwrap();
    let lifts = |sim: &Simulation| (surface_lift(sim, "wing"), surface_lift(sim, "htail"));
    let mut history = vec![lifts(&sim)];
    let steps = ((ahead + x_tail - x_wing + 0.5) / v / dt) as usize;
    for _ in 0..steps {
        sim.step(dt).unwrap();
        history.push(lifts(&sim));
    }
    let onset = |f: fn(&(f64, f64)) -> f64| {
        let inc: Vec<f64> = history.windows(2).map(|w| f(&w[1]) - f(&w[0])).collect();
        let peak = inc.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        1 + inc.iter().position(|x| x.abs() > 0.25 * peak).unwrap()
    };
    let (wing, tail) = (onset(|h| h.0), onset(|h| h.1));
    let measured = (tail - wing) as f64 * dt;
    let expected = (x_tail - x_wing) / v;
    eprintln!(
        "penetration: wing from step {wing}, tail from step {tail}: {measured:.4} s after \
         (x_tail - x_wing) / V = {expected:.4} s, step {dt} s"
    );
    assert!((measured - expected).abs() <= dt + 1e-12);
}

/// Loads of `inputs` after a steady start and five steps (free wake).
fn five_steps(l: &Lattice, inputs: &Inputs) -> Vec<Vec<f64>> {
    let mut sim = Simulation::new(
        l.clone(),
        Settings {
            max_wake_rows: 10,
            ..Settings::default()
        },
    )
    .unwrap();
    sim.set_inputs(inputs).unwrap();
    let mut out = vec![sim.initialize().unwrap()];
    for _ in 0..5 {
        out.push(sim.step(0.01).unwrap());
    }
    out.iter().map(|l| [l.force, l.moment].concat()).collect()
}

#[test]
fn turbulence_acts_like_the_body_motion_it_mirrors() {
    // A wing alone (rectangle, AR 6, moments about the quarter chord). The gust
    // rates are angular velocities of the air: gust_p, gust_q, gust_r must give the
    // loads of the body rates -gust_p, -gust_q, -gust_r (the wake, which sees no
    // gust rate, sees no body rate either: it convects with the air). The
    // turbulence velocity adds to the wind: gust_w must give the loads of flying
    // with w - gust_w through still air (the wake convects with it either way).
    let l = crate::common::rectangle(6.0, 4, 8, "halfsine");
    let base = level_flight(30.0, 3f64.to_radians(), 0);
    let rates = [0.3, -0.4, 0.2];
    let by_rates = five_steps(
        &l,
        &Inputs {
            rates,
            ..base.clone()
        },
    );
    let by_gust = five_steps(
        &l,
        &Inputs {
            gust_rates: rates.map(|x| -x),
            ..base.clone()
        },
    );
    let plain = five_steps(&l, &base);
    let scale = plain.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let differ = |a: &[Vec<f64>], b: &[Vec<f64>]| {
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / scale
    };
    assert!(
        differ(&by_rates, &plain) > 1e-2,
        "the rates change the loads"
    );
    assert!(differ(&by_rates, &by_gust) < 1e-12);
    let w = 1.5;
    let mut climbing = base.clone();
    climbing.velocity[2] -= w;
    let by_gust_w = five_steps(
        &l,
        &Inputs {
            gust_velocity: [0.0, 0.0, w],
            ..base.clone()
        },
    );
    assert!(differ(&by_gust_w, &plain) > 1e-2);
    assert!(differ(&by_gust_w, &five_steps(&l, &climbing)) < 1e-12);
}

#[test]
fn a_gust_frozen_in_the_air_drifts_with_the_wind() {
    // Flying at 30 m/s through still air into a gust 3 m ahead is flying at 20 m/s
    // over the ground against a 10 m/s headwind into the same gust: both meet the
    // front after 0.1 s of flight through the air, and the loads agree, in the
    // direct sum and in the treecode alike (the simulation holds its positions in
    // the frame the wind carries, so the treecode's clusters are the same in both
    // runs; were they built on the earth-frame positions, which differ, its
    // approximations, within 1e-4 of the loads, would differ by more than the
    // rounding this test resolves).
    let l = crate::common::rectangle(6.0, 4, 8, "halfsine");
    let gust = Gust {
        shape: GustShape::OneMinusCosine,
        amplitude: 2.0,
        length: 6.0,
        start: 3.0,
        ..Gust::default()
    };
    let run = |inputs: Inputs, evaluation: Evaluation| {
        let mut sim = Simulation::new(
            l.clone(),
            Settings {
                free_wake: false,
                max_wake_rows: 30,
                gust,
                ..Settings::default()
            },
        )
        .unwrap();
        sim.set_evaluation(evaluation);
        sim.set_inputs(&inputs).unwrap();
        sim.initialize().unwrap();
        (0..40)
            .map(|_| sim.step(0.01).unwrap().cl)
            .collect::<Vec<f64>>()
    };
    for evaluation in [Evaluation::Direct, Evaluation::Fast] {
        let still = run(level_flight(30.0, 0.0, 0), evaluation);
        let windy = run(
            Inputs {
                wind_ned: [-10.0, 0.0, 0.0],
                ..level_flight(20.0, 0.0, 0)
            },
            evaluation,
        );
        let peak = still.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(peak > 0.1, "the gust lifts: {peak}");
        let before = still[..8].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(before < 1e-9, "no lift before the front: {before}");
        let e = still
            .iter()
            .zip(&windy)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(e < 1e-9 * peak, "{evaluation:?}: {e}");
    }
}

#[test]
fn free_wake_vertices_see_the_gust_where_they_are() {
    // A sharp-edged lateral gust whose front the aircraft passed long ago covers the
    // wing and every wake vertex: it is a uniform wind, and the run must be the run
    // in that wind (forces and moments in body axes; impulsive start, so that both
    // wakes start at the trailing edge). If the free wake's vertices did not see
    // the gust they would lag 2 m/s behind the wind's and the loads would differ.
    let l = crate::common::rectangle(6.0, 4, 8, "halfsine");
    let gust = Gust {
        shape: GustShape::Step,
        amplitude: 2.0,
        start: -1e4,
        direction: FRAC_PI_2,
        ..Gust::default()
    };
    let run = |gust: Gust, inputs: Inputs| {
        let settings = Settings {
            steady_start: false,
            compressibility: false,
            max_wake_rows: 30,
            gust,
            ..Settings::default()
        };
        let mut sim = Simulation::new(l.clone(), settings).unwrap();
        sim.set_inputs(&inputs).unwrap();
        sim.initialize().unwrap();
        let loads: Vec<Vec<f64>> = (0..30)
            .map(|_| {
                let l = sim.step(0.01).unwrap();
                [l.force, l.moment].concat()
            })
            .collect();
        // earth-frame positions: the air-mass frame's origin moves with the wind
        let origin = sim.air_frame_origin();
        let wake: Vec<uvlm::Vec3> = sim.wake().vertices().iter().map(|p| p + origin).collect();
        (loads, wake)
    };
    let base = level_flight(30.0, 4f64.to_radians(), 0);
    // flying north, the right wing is east: the gust blows towards the east
    let (gusty, gusty_wake) = run(gust, base.clone());
    let (windy, windy_wake) = run(
        Gust::default(),
        Inputs {
            wind_ned: [0.0, 2.0, 0.0],
            ..base.clone()
        },
    );
    let (plain, _) = run(Gust::default(), base);
    let flat = |v: &[Vec<f64>]| v.concat();
    let scale = flat(&plain).iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let differ = |a: &[Vec<f64>], b: &[Vec<f64>]| {
        flat(a)
            .iter()
            .zip(flat(b))
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / scale
    };
    assert!(differ(&gusty, &plain) > 1e-3, "the gust changes the loads");
    assert!(differ(&gusty, &windy) < 1e-9, "{}", differ(&gusty, &windy));
    let moved = gusty_wake
        .iter()
        .zip(&windy_wake)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).norm()));
    assert!(moved < 1e-9, "the wakes part by {moved} m");
}
