//! Unsteady solution against independent references (Wagner's function in Jones'
//! form, Theodorsen's heave, strip theory of a bending wing, Kelvin's theorem) and
//! against second methods of ours (the steady solver, a rigid wake, the same motion
//! prescribed another way); docs/validation.md labels each.

use crate::common::level_flight;
use std::f64::consts::{PI, TAU};
use uvlm::analysis::motion::{run, Harmonic, Motion};
use uvlm::lattice::Lattice;
use uvlm::unsteady::{Settings, Simulation};
fn rectangle(ar: f64, nx: usize, ny: usize, tip_dense: bool) -> Lattice {
    crate::common::rectangle(ar, nx, ny, if tip_dense { "halfsine" } else { "linear" })
}

fn impulsive(free_wake: bool) -> Settings {
    Settings {
        free_wake,
        steady_start: false,
        max_wake_rows: 0,
        ..Settings::default()
    }
}

/// Jones' approximation of Wagner's function, s in semichords.
fn wagner(s: f64) -> f64 {
    1.0 - 0.165 * (-0.0455 * s).exp() - 0.335 * (-0.3 * s).exp()
}

#[test]
fn sudden_start_settles_on_steady_and_beats_wagner() {
    // thesis 4.2: flat rectangular wings at 5 deg, 4 chordwise panels, U dt / c = 1/16;
    // rigid wake (for speed), run until the wake is several spans long.
    let dt = 1.0 / 16.0;
    for (ar, chords) in [(4.0, 14.0), (8.0, 24.0), (12.0, 30.0), (20.0, 40.0)] {
        let l = rectangle(ar, 4, 8, false);
        let inputs = level_flight(1.0, 5f64.to_radians(), 0);
        let steady = uvlm::solver::steady::solve(&l, &inputs, 1.225)
            .unwrap()
            .loads
            .cl;
        let mut sim = Simulation::new(l, impulsive(false)).unwrap();
        sim.set_inputs(&inputs).unwrap();
        sim.initialize().unwrap();
        let steps = (chords / dt) as usize;
        let mut slowest = f64::INFINITY;
        let mut cl = 0.0;
        for k in 1..=steps {
            cl = sim.step(dt).unwrap().cl;
            let s = 2.0 * k as f64 * dt; // semichords travelled
            if s >= 1.0 {
                slowest = slowest.min(cl / steady - wagner(s));
            }
        }
        eprintln!("sudden start AR {ar}: CL {cl:.5} steady {steady:.5} ({:+.3} %), min CL/CL_ss - phi(s) = {slowest:.4}", 100.0 * (cl / steady - 1.0));
        assert!((cl / steady - 1.0).abs() < 0.01);
        assert!(slowest > 0.0, "AR {ar} approaches slower than Wagner");
    }
}

/// Theodorsen's lift for heave h = h0 sin wt (h up) of a 2-D flat plate:
/// (|CL|, phase) with C(k) of [`crate::common::theodorsen`].
fn theodorsen_heave(k: f64, h_over_semichord: f64) -> (f64, f64) {
    let (cr, ci) = crate::common::theodorsen(k);
    // CL = -i pi k^2 h/b - 2 pi k C h/b, relative to h = Re(-i h0 e^{iwt})
    let (re, im) = (
        -2.0 * PI * k * cr * h_over_semichord,
        -PI * k * k * h_over_semichord - 2.0 * PI * k * ci * h_over_semichord,
    );
    (re.hypot(im), im.atan2(re) + PI / 2.0)
}

/// A flat rectangular wing of AR 50 (chord 1, 16 chordwise panels: the chordwise
/// discretisation converges on the 2-D plate, 4 panels overshoot |CL| by 5 %;
/// 12 spanwise per half, dense at the tips) in the harmonic motion `motion(h)` of
/// amplitude 0.1 c at k = w c / 2U = 0.5 (U = 1), impulsive start, rigid wake, 100
/// steps per period (U dt / c = 0.0628, close to 1/16): amplitude and phase of CL
/// over the second period, asserted within 2 % and 1 deg of `reference`.
fn ar50_at_k_half(name: &str, motion: impl Fn(Harmonic) -> Motion, reference: (f64, f64)) {
    let (omega, steps_per) = (1.0, 100);
    let dt = TAU / omega / steps_per as f64;
    let motion = motion(Harmonic {
        amplitude: 0.1,
        frequency: omega / TAU,
    });
    let mut sim = Simulation::new(rectangle(50.0, 16, 12, true), impulsive(false)).unwrap();
    let h = run(&mut sim, &motion, dt, 2 * steps_per).unwrap();
    let samples: Vec<(f64, f64)> = h[steps_per + 1..]
        .iter()
        .map(|s| (s.time, s.loads.cl))
        .collect();
    let (_, a, b) = uvlm::analysis::motion::harmonic_fit(&samples, omega).unwrap();
    let (amp, phase) = (a.hypot(b), b.atan2(a));
    eprintln!(
        "{name} k = 0.5, AR 50: |CL| {amp:.4} (reference {:.4}), phase {:.2} deg ({:.2})",
        reference.0,
        phase.to_degrees(),
        reference.1.to_degrees()
    );
    assert!((amp / reference.0 - 1.0).abs() < 0.02, "{name}: |CL| {amp}");
    assert!(
        (phase - reference.1).abs() < 1f64.to_radians(),
        "{name}: phase {phase}"
    );
}

#[test]
fn heave_matches_theodorsen_at_high_aspect_ratio() {
    // h = 0.1 c sin wt: 0.2 semichords
    let reference = theodorsen_heave(0.5, 0.2);
    assert!((reference.0 - 0.381).abs() < 1e-3 && (reference.1.to_degrees() + 80.6).abs() < 0.1);
    let heave = |h| Motion {
        speed: 1.0,
        heave: Some(h),
        ..Motion::default()
    };
    ar50_at_k_half("heave", heave, reference);
}

/// Velocity induced at `p` (earth frame) by every wing and wake ring of `sim`, plain
/// Biot-Savart (no core): the flow the circulation integrals below are taken in.
fn induced_by_all_rings(sim: &Simulation, p: &uvlm::Vec3) -> uvlm::Vec3 {
    let mut q = uvlm::Vec3::zeros();
    for (c, g) in sim.rings().corners.iter().zip(sim.gamma()) {
        let c = c.map(|x| sim.placement().to_earth(&x));
        q += uvlm::kernel::ring(p, &c, *g, 0.0);
    }
    let w = sim.wake();
    for k in 0..w.ring_rows() {
        for (s, g) in w.strengths(k).iter().enumerate() {
            q += uvlm::kernel::ring(p, &w.ring(k, s), *g, 0.0);
        }
    }
    q
}

/// Circulation of the induced flow around the rectangle x_back <= x <= x_front,
/// z_lo <= z <= z_hi of the earth plane y = y0 (counter-clockwise in x, z; the free
/// stream, uniform, adds nothing), by 8-point Gauss-Legendre on pieces of 1 cm (the
/// nearest vortex line is 5 cm from the contour: converged to round-off).
fn circulation(sim: &Simulation, y0: f64, x: (f64, f64), z: (f64, f64)) -> f64 {
    const NODES: [(f64, f64); 4] = [
        (0.183_434_642_495_649_8, 0.362_683_783_378_362),
        (0.525_532_409_916_329, 0.313_706_645_877_887_3),
        (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
        (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
    ];
    let point = |x: f64, z: f64| uvlm::Vec3::new(x, y0, z);
    let corners = [
        point(x.0, z.0),
        point(x.1, z.0),
        point(x.1, z.1),
        point(x.0, z.1),
    ];
    let mut total = 0.0;
    for e in 0..4 {
        let (a, b) = (corners[e], corners[(e + 1) % 4]);
        let pieces = ((b - a).norm() / 0.01).ceil() as usize;
        let step = (b - a) / pieces as f64;
        for i in 0..pieces {
            let mid = a + step * (i as f64 + 0.5);
            for (xi, w) in NODES {
                for sign in [-1.0, 1.0] {
                    let q = induced_by_all_rings(sim, &(mid + step * (0.5 * sign * xi)));
                    total += 0.5 * w * q.dot(&step);
                }
            }
        }
    }
    total
}

#[test]
fn kelvin_circulation_of_a_material_contour_is_conserved() {
    // Kelvin's theorem, measured in the flow: the circulation around a material
    // contour does not change. Take the contour in a chordwise plane y = y0 (mid-strip,
    // mid-semispan) around the wing section and the wake up to a cut between two
    // wake vertex rows (material points, they convect with the flow); the cut left the
    // trailing edge k + 1 steps ago, when the contour around the wing alone (its back
    // edge between the trailing-edge ring's bound and shed vortex lines) held the
    // bound circulation Gamma_b of that time. So the circulation around wing + wake
    // up to the cut now equals Gamma_b then, for every cut. Both sides are line
    // integrals of the induced velocity (plain Biot-Savart of every ring), so a wrong
    // shedding rule (the wake taking the new instead of the previous trailing-edge
    // strength), strengths that change while convecting, or a wake not attached to
    // the trailing edge break it. Heave with a free wake keeps Gamma_b changing.
    let l = rectangle(4.0, 4, 6, false);
    let motion = Motion {
        speed: 10.0,
        alpha: 0.05,
        heave: Some(Harmonic {
            amplitude: 0.1,
            frequency: 1.0,
        }),
        ..Motion::default()
    };
    let mut sim = Simulation::new(l, impulsive(true)).unwrap();
    let n = sim.lattice().controls.len();
    // the strip whose middle is nearest to half the semispan (right half)
    let mid_y = |s: usize| {
        let c = sim.rings().corners[sim.rings().te_panel[s]];
        0.5 * (c[0].y + c[1].y)
    };
    let strip = (0..sim.rings().te_panel.len())
        .min_by(|&a, &b| (mid_y(a) - 1.0).abs().total_cmp(&(mid_y(b) - 1.0).abs()))
        .unwrap();
    let y0 = mid_y(strip);
    let dt = 0.01;
    let steps = 14;
    // the wing's most forward point (earth x is forward), 0.5 c ahead
    let front = |sim: &Simulation| {
        sim.rings()
            .corners
            .iter()
            .flatten()
            .map(|p| sim.placement().to_earth(p).x)
            .fold(f64::NEG_INFINITY, f64::max)
            + 0.5
    };
    let heights = |sim: &Simulation| {
        let z = sim.placement().r0.z;
        (z - 1.0, z + 1.0)
    };
    let mut bound = Vec::new();
    for k in 0..=steps {
        sim.set_inputs(&motion.inputs(k as f64 * dt, n).unwrap())
            .unwrap();
        if k == 0 {
            sim.initialize().unwrap();
        } else {
            sim.step(dt).unwrap();
        }
        // between the bound (front) and the shed (back) line of the trailing-edge ring
        let c =
            sim.rings().corners[sim.rings().te_panel[strip]].map(|p| sim.placement().to_earth(&p));
        let cut = 0.25 * (c[0].x + c[1].x + c[2].x + c[3].x);
        bound.push(circulation(&sim, y0, (cut, front(&sim)), heights(&sim)));
    }
    let scale = bound.iter().fold(0.0f64, |m, g| m.max(g.abs()));
    let change = bound
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(f64::INFINITY, f64::min);
    eprintln!("Kelvin: bound circulation at y = {y0:.3}: {bound:.5?}");
    // a one-step lag would show: every step changes Gamma_b by 100 times the
    // tolerance below or more
    assert!(change > 1e-4 * scale, "{bound:?}");
    let mut worst = 0.0f64;
    for k in 0..steps {
        let r = sim.wake().ring(k, strip);
        let cut = 0.25 * (r[0].x + r[1].x + r[2].x + r[3].x);
        let around = circulation(&sim, y0, (cut, front(&sim)), heights(&sim));
        let then = bound[steps - k - 1];
        worst = worst.max((around - then).abs() / scale);
        assert!(
            (around - then).abs() < 1e-6 * scale,
            "cut behind wake vertex row {k}: {around} now, Gamma_b {then} when it was shed"
        );
    }
    eprintln!("Kelvin: worst |Gamma(C) - Gamma_b(shed)| / max Gamma_b = {worst:.1e}");
}

#[test]
fn free_wake_agrees_with_rigid_at_first_and_rolls_up_at_the_tips() {
    let l = rectangle(4.0, 4, 8, false);
    let inputs = level_flight(1.0, 8f64.to_radians(), 0);
    let dt = 1.0 / 16.0;
    let mut sims: Vec<Simulation> = [false, true]
        .iter()
        .map(|&free| {
            let mut s = Simulation::new(l.clone(), impulsive(free)).unwrap();
            s.set_inputs(&inputs).unwrap();
            s.initialize().unwrap();
            s
        })
        .collect();
    for k in 1..=64 {
        let rigid = sims[0].step(dt).unwrap().cl;
        let free = sims[1].step(dt).unwrap().cl;
        if k <= 8 || k % 8 == 0 {
            eprintln!(
                "step {k}: rigid {rigid:.5} free {free:.5} ({:+.3} %)",
                100.0 * (free / rigid - 1.0)
            );
        }
        if k <= 8 {
            assert!(
                (free / rigid - 1.0).abs() < 1e-2,
                "step {k}: rigid {rigid} free {free}"
            );
        }
    }
    // tip vertex of the right tip (last vertex of a row) relative to its inboard
    // neighbour, 3 chords behind the trailing edge
    let row = 48;
    let rel = |s: &Simulation| {
        let r = s.wake().row(row);
        let n = r.len();
        (r[n - 1].y - r[n - 2].y, r[n - 1].z - r[n - 2].z, r[n - 1].y)
    };
    let (rigid, free) = (rel(&sims[0]), rel(&sims[1]));
    eprintln!("tip vertex vs inboard neighbour: rigid {rigid:?}, free {free:?}");
    assert!(free.2 < rigid.2 - 0.01, "free tip vertex not inboard");
    assert!(
        free.1 < rigid.1 - 0.01,
        "free tip vertex not above the sheet"
    );
}

#[test]
fn steady_start_has_no_spike() {
    let l = rectangle(6.0, 4, 8, false);
    let inputs = level_flight(30.0, 4f64.to_radians(), 0);
    // the simulation's default air: standard sea level, compressibility at Mach 30/a
    let (air, _) = uvlm::flight::Air::of_flight(0.0, true, 0.0, 30.0, None);
    let steady = uvlm::solver::steady::solve(&l, &inputs, air)
        .unwrap()
        .loads
        .cl;
    for free_wake in [false, true] {
        let mut sim = Simulation::new(
            l.clone(),
            Settings {
                free_wake,
                max_wake_rows: 60,
                ..Settings::default()
            },
        )
        .unwrap();
        sim.set_inputs(&inputs).unwrap();
        let c0 = sim.initialize().unwrap().cl;
        // the steady solver's wake is 60 spans long, the laid one closed by
        // semi-infinite legs (src/solver/wake.rs): 5e-6 apart here
        assert!((c0 / steady - 1.0).abs() < 2e-5, "{c0} vs {steady}");
        for _ in 0..20 {
            let cl = sim.step(0.005).unwrap().cl;
            assert!(
                (cl / steady - 1.0).abs() < 0.01,
                "free {free_wake}: {cl} vs {steady}"
            );
        }
        // max_wake_rows holds the shed rows (the fast evaluation merges those
        // beyond 2 spans, so fewer rings)
        assert_eq!(sim.wake().shed_rows(), 60);
        assert!(sim.wake_panels() < 60 * 16);
    }
}

#[test]
fn saved_state_continues_bit_identically() {
    let l = rectangle(4.0, 3, 4, false);
    let motion = Motion {
        speed: 20.0,
        alpha: 0.05,
        pitch: Some(Harmonic {
            amplitude: 0.05,
            frequency: 2.0,
        }),
        ..Motion::default()
    };
    let mut sim = Simulation::new(
        l,
        Settings {
            max_wake_rows: 8,
            ..Settings::default()
        },
    )
    .unwrap();
    run(&mut sim, &motion, 0.01, 10).unwrap();
    let json = serde_json::to_string(&sim).unwrap();
    sim.check_restored().unwrap();
    // a tampered state is refused by check_restored (not by serde alone)
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["gamma"].as_array_mut().unwrap().pop();
    let tampered: Simulation = serde_json::from_value(value).unwrap();
    assert!(matches!(
        tampered.check_restored(),
        Err(uvlm::error::Error::Value(_))
    ));
    let mut copies = [
        sim.clone(),
        serde_json::from_str::<Simulation>(&json).unwrap(),
    ];
    for k in 11..=20 {
        let i = motion.inputs(k as f64 * 0.01, 0).unwrap();
        sim.set_inputs(&i).unwrap();
        let a = sim.step(0.01).unwrap();
        for (n, c) in copies.iter_mut().enumerate() {
            c.set_inputs(&i).unwrap();
            assert_eq!(c.step(0.01).unwrap(), a, "copy {n} (0 clone, 1 JSON)");
        }
    }
    assert_eq!(sim.wake_panels(), 8 * 8);
}

#[test]
fn bad_steps_and_inputs_are_clear_errors() {
    let mut sim = Simulation::new(rectangle(4.0, 2, 2, false), Settings::default()).unwrap();
    sim.set_inputs(&level_flight(10.0, 0.1, 0)).unwrap();
    // out of order and a time step no caller should pass: misuse, not a solver failure
    assert!(matches!(sim.step(0.01), Err(uvlm::error::Error::Misuse(_))));
    sim.initialize().unwrap();
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(sim.step(dt), Err(uvlm::error::Error::Misuse(_))));
    }
    let mut bad = level_flight(10.0, 0.1, 0);
    bad.velocity[1] = f64::NAN;
    assert!(matches!(
        sim.set_inputs(&bad),
        Err(uvlm::error::Error::Value(_))
    ));
    // no airspeed: the aircraft coasts, its loads faded to zero with the dynamic
    // pressure (finite, never an error), and flies again when the speed is back
    sim.set_inputs(&level_flight(0.0, 0.0, 0)).unwrap();
    let coasting = sim.step(0.01).unwrap();
    assert!(sim.coasting().is_some());
    assert_eq!(
        (coasting.force, coasting.cl, coasting.alpha),
        ([0.0; 3], 0.0, 0.0)
    );
    sim.set_inputs(&level_flight(10.0, 0.1, 0)).unwrap();
    assert!(sim.step(0.01).unwrap().cl > 0.0);
    assert!(sim.coasting().is_none());
    let s = Settings {
        rho: -1.0,
        ..Settings::default()
    };
    assert!(Simulation::new(rectangle(4.0, 2, 2, false), s).is_err());
}

#[test]
fn prescribed_deformation_equals_the_same_motion_as_heave() {
    // A uniform deformation dz = h (Eq. 3.11 velocity term dh/dt) puts every point
    // where the heave motion puts it, with the same surface velocity, so both give the
    // same forces to round-off (here the lattice is rebuilt and refactored each step).
    // alpha = 0: body z is then the earth vertical, the direction of both motions;
    // te_factor = 0: the K V dt extension would differ (V includes dh/dt in heave).
    let (u, dt) = (10.0, 0.005);
    let heave = Harmonic {
        amplitude: 0.05,
        frequency: 2.0,
    };
    let motion = Motion {
        speed: u,
        heave: Some(heave),
        ..Motion::default()
    };
    let still = Motion {
        heave: None,
        ..motion.clone()
    };
    let l = rectangle(4.0, 4, 6, false);
    // incompressible: the heave's vertical speed raises the airspeed, and so the
    // Mach number, of one run and not of the other
    let settings = Settings {
        te_factor: 0.0,
        compressibility: false,
        ..impulsive(true)
    };
    let mut a = Simulation::new(l.clone(), settings.clone()).unwrap();
    let mut b = Simulation::new(l.clone(), settings).unwrap();
    let uniform = |h: f64, rate: f64| {
        let z = |s: f64| {
            l.panels
                .iter()
                .map(|_| [uvlm::Vec3::new(0.0, 0.0, s); 4])
                .collect::<Vec<_>>()
        };
        uvlm::solver::kinematics::Deformation {
            displacement: z(h),
            velocity: z(rate),
        }
    };
    let t_g = |v: [f64; 3]| uvlm::Vec3::new(-v[0], v[1], -v[2]);
    for k in 0..=60 {
        let t = k as f64 * dt;
        a.set_inputs(&motion.inputs(t, 0).unwrap()).unwrap();
        b.set_inputs(&still.inputs(t, 0).unwrap()).unwrap();
        let la = if k == 0 { a.initialize() } else { a.step(dt) }.unwrap();
        // the height the heave run reached (earth z is down)
        let h = -a.placement().r0.z;
        b.set_deformation(Some(uniform(h, heave.rate(t)))).unwrap();
        let lb = if k == 0 { b.initialize() } else { b.step(dt) }.unwrap();
        // body axes (the heave velocity tilts the relative wind, so wind axes differ);
        // about the fixed reference point the deformed lattice has moved by h:
        // M_deformed = M_heave + (h z) x F
        let f_g = t_g(la.force);
        let m_expected = t_g(la.moment) + uvlm::Vec3::new(0.0, 0.0, h).cross(&f_g);
        let tol = 1e-9 * f_g.norm();
        assert!(
            (t_g(lb.force) - f_g).norm() < tol,
            "step {k}: {lb:?} vs {la:?}"
        );
        assert!(
            (t_g(lb.moment) - m_expected).norm() < tol,
            "step {k}: {lb:?} vs {la:?}"
        );
    }
}

/// Max |CL difference| for t >= 0.05 s and max |CL| of a plate pitching about its
/// leading edge by theta(t) = A (1 - cos wt) and the same plate with a full-chord
/// flap hinged at the leading edge deflected by delta(t) = theta(t).
fn pitch_vs_flap(dt: f64) -> (f64, f64) {
    let (u, amp, omega) = (10.0, 3f64.to_radians(), 6.0 * PI);
    // AR 4 plate, moments about the leading edge; every panel hinged on the
    // leading-edge line (a file's control cannot take the whole chord)
    let mut l = crate::common::wing(
        1.0,
        4,
        &[crate::common::part(2.0, 1.0, 0.0, 6, "linear")],
        (4.0, 1.0, 4.0, [0.0; 3]),
    );
    l.controls = vec![uvlm::lattice::Control { name: "all".into() }];
    for p in l.panels.iter_mut() {
        p.hinge = Some(uvlm::lattice::Hinge {
            drives: vec![uvlm::lattice::Drive {
                control: 0,
                gain: 1.0,
            }],
            origin: uvlm::Vec3::zeros(),
            axis: uvlm::Vec3::new(0.0, 1.0, 0.0),
        });
    }
    let mut a = Simulation::new(l.clone(), impulsive(false)).unwrap();
    let mut b = Simulation::new(l, impulsive(false)).unwrap();
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for k in 0..=(0.3 / dt).round() as usize {
        let t = k as f64 * dt;
        let (theta, rate) = (
            amp * (1.0 - (omega * t).cos()),
            amp * omega * (omega * t).sin(),
        );
        let mut pitch = uvlm::flight::Inputs::at_rest(1);
        pitch.velocity = [u * theta.cos(), 0.0, u * theta.sin()];
        pitch.attitude = [0.0, theta, 0.0];
        pitch.rates = [0.0, rate, 0.0];
        let mut flapping = uvlm::flight::Inputs::at_rest(1);
        flapping.velocity = [u, 0.0, 0.0];
        flapping.deflections = vec![theta];
        a.set_inputs(&pitch).unwrap();
        b.set_inputs(&flapping).unwrap();
        let (la, lb) = if k == 0 {
            (a.initialize().unwrap(), b.initialize().unwrap())
        } else {
            (a.step(dt).unwrap(), b.step(dt).unwrap())
        };
        if t >= 0.05 {
            worst = worst.max((la.cl - lb.cl).abs());
        }
        scale = scale.max(la.cl.abs());
    }
    (worst, scale)
}

#[test]
fn full_chord_flap_oscillation_equals_pitching_about_the_hinge() {
    // A "flap" of 100 % chord hinged at the leading edge, deflected by delta(t), is
    // the plate pitching about its leading edge by theta(t) = delta(t): the hinge-rate
    // term of the right-hand side must reproduce the pitch rate q (Eq. 3.10).
    // theta(t) = A (1 - cos wt) starts at rest, so both runs start from the same state.
    // Differences: d delta/dt is the backward difference over the step (first order
    // in dt) and the K V dt trailing-edge ring extension points along body x in pitch,
    // along undeflected x with the flap.
    // After the first steps (the start differs by O(1): delta' lags over step 1),
    // the difference is first order in dt (measured 1.01e-2, 5.08e-3, 2.54e-3 for
    // dt = 4, 2, 1 ms).
    let (coarse, _) = pitch_vs_flap(0.004);
    let (fine, scale) = pitch_vs_flap(0.002);
    eprintln!("pitch vs full-chord flap: max |dCL| = {coarse:.2e} (dt 4 ms), {fine:.2e} (2 ms) of max |CL| {scale:.4}");
    assert!(fine < 0.6 * coarse && fine < 0.01 * scale);
}

#[test]
fn flying_through_still_air_equals_standing_in_the_wind() {
    // Galilean invariance: an aircraft moving at V through still air and one held in
    // place (any attitude) in a uniform wind of -A_V V see the same relative flow and
    // the same wake relative to them, so the loads agree to round-off; this checks
    // the frames (Eq. 3.8, 3.9), the wind in the right-hand side and the wake
    // convection (Eq. 3.23).
    let l = rectangle(4.0, 3, 5, false);
    let attitude = [0.05, 0.1, 0.7];
    let velocity = [20.0, 1.0, 2.0];
    let a_v = uvlm::flight::body_to_earth(&attitude);
    let wind = -(a_v * uvlm::Vec3::from(velocity));
    let mut moving = uvlm::flight::Inputs::at_rest(0);
    moving.velocity = velocity;
    moving.attitude = attitude;
    moving.rates = [0.1, -0.2, 0.05];
    let windy = uvlm::flight::Inputs {
        velocity: [0.0; 3],
        wind_ned: wind.into(),
        ..moving.clone()
    };
    for free_wake in [false, true] {
        let settings = Settings {
            free_wake,
            max_wake_rows: 10,
            ..Settings::default()
        };
        let mut a = Simulation::new(l.clone(), settings.clone()).unwrap();
        let mut b = Simulation::new(l.clone(), settings).unwrap();
        a.set_inputs(&moving).unwrap();
        b.set_inputs(&windy).unwrap();
        let (la, lb) = (a.initialize().unwrap(), b.initialize().unwrap());
        assert!((la.cl - lb.cl).abs() < 1e-10);
        for _ in 0..15 {
            let (la, lb) = (a.step(0.01).unwrap(), b.step(0.01).unwrap());
            for i in 0..3 {
                // to rounding: the positions held in the frame the wind carries
                // are the same in both runs, so the treecodes' clusters are too
                assert!(
                    (la.force[i] - lb.force[i]).abs() < 1e-11 * la.force[2].abs(),
                    "{la:?} vs {lb:?}"
                );
                assert!((la.moment[i] - lb.moment[i]).abs() < 1e-11 * la.force[2].abs());
            }
            assert!((la.alpha - lb.alpha).abs() < 1e-12 && (la.beta - lb.beta).abs() < 1e-12);
        }
    }
}

#[test]
fn the_uniform_wind_carries_a_rigid_wake() {
    // A rigid wake is frozen in the air (Eq. 3.23 without induced velocity): over
    // a step each of its vertices moves with the uniform wind, wind_n/e/d plus the
    // turbulence velocity turned to the earth frame, whatever the wind does from
    // step to step. The simulation holds it in the frame the wind carries, where
    // it stands still (bit for bit, so its treecodes are kept); in the earth
    // frame (held position plus the frame's origin) it moves by w dt.
    let l = rectangle(4.0, 3, 5, false);
    let mut sim = Simulation::new(
        l,
        Settings {
            free_wake: false,
            max_wake_rows: 12,
            ..Settings::default()
        },
    )
    .unwrap();
    let mut inputs = level_flight(30.0, 4f64.to_radians(), 0);
    sim.set_inputs(&inputs).unwrap();
    sim.initialize().unwrap();
    let dt = 0.01;
    for k in 0..20 {
        let t = k as f64 * dt;
        inputs.wind_ned = [3.0 * (5.0 * t).sin(), 2.0, -1.0 + 0.5 * (3.0 * t).cos()];
        inputs.gust_velocity = [0.4 * (7.0 * t).sin(), -0.3, 0.2 * (11.0 * t).cos()];
        sim.set_inputs(&inputs).unwrap();
        let rows = sim.wake().ring_rows();
        let held: Vec<Vec<uvlm::Vec3>> = (0..=rows).map(|r| sim.wake().row(r).to_vec()).collect();
        let origin = sim.air_frame_origin();
        sim.step(dt).unwrap();
        // the uniform wind: wind_n/e/d plus the turbulence velocity (body axes)
        // turned to the earth frame by A_V (Eq. 3.9)
        let a_v = uvlm::flight::body_to_earth(&inputs.attitude);
        let w = uvlm::Vec3::from(inputs.wind_ned) + a_v * uvlm::Vec3::from(inputs.gust_velocity);
        let moved = sim.air_frame_origin() - origin;
        assert!(
            (moved - w * dt).norm() < 1e-15 * w.norm(),
            "{moved} against {}",
            w * dt
        );
        // the vertex rows shed before this step are the next step's rows 1.. (the
        // trailing-edge row 0 is new), but for the oldest, dropped
        let kept = held.len().min(sim.wake().ring_rows());
        assert!(kept >= 12, "{kept} rows kept");
        for (r, row) in held.iter().enumerate().take(kept) {
            assert_eq!(
                sim.wake().row(r + 1),
                &row[..],
                "row {r} moved in the air at step {k}"
            );
        }
    }
}

#[test]
fn bending_mode_moves_the_lattice_and_returns() {
    // Eq. 4.1 mode: zero at the root, ~1 at the tip (the polynomial sums to 0.99997).
    assert_eq!(uvlm::analysis::motion::bending_mode(0.0), 0.0);
    assert!((uvlm::analysis::motion::bending_mode(1.0) - 1.0).abs() < 1e-4);
    assert_eq!(
        uvlm::analysis::motion::bending_mode(-0.5),
        uvlm::analysis::motion::bending_mode(0.5)
    );
    // thesis 4.5: AR 3, 8 x 8 per half, k = 0.47, V = 82.7 m/s (c = 1 m); the tip
    // reaches the amplitude a quarter period in and is back at zero after a period
    let (u, c, k, amplitude) = (82.7, 1.0, 0.47, 0.05);
    let omega = 2.0 * k * u / c;
    let l = rectangle(3.0, 8, 8, false);
    let motion = Motion {
        speed: u,
        bending: Some(Harmonic {
            amplitude,
            frequency: omega / TAU,
        }),
        ..Motion::default()
    };
    let mut sim = Simulation::new(
        l,
        Settings {
            max_wake_rows: 40,
            ..Settings::default()
        },
    )
    .unwrap();
    let steps = 40;
    let dt = TAU / omega / steps as f64;
    let tip_z = |sim: &Simulation| {
        sim.rings()
            .panel_corners
            .iter()
            .flatten()
            .map(|p| p.z)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    run(&mut sim, &motion, dt, steps / 4).unwrap();
    let quarter = tip_z(&sim);
    let expected = amplitude * uvlm::analysis::motion::bending_mode(1.0);
    assert!((quarter - expected).abs() < 1e-9, "{quarter} vs {expected}");
    run(&mut sim, &motion, dt, steps).unwrap();
    assert!(
        tip_z(&sim).abs() < 1e-6,
        "after a full period the mode is back at zero: {}",
        tip_z(&sim)
    );
}

#[test]
fn bending_matches_theodorsen_strip_theory_at_high_aspect_ratio() {
    // Each strip of a wing bending in the mode of Eq. 4.1, dz = A phi(2y/b) sin wt,
    // heaves with the local amplitude A phi. Strip theory with Theodorsen's 2-D lift
    // (linear in the amplitude, the same phase everywhere) gives the wing's CL as
    // Theodorsen's for the span-averaged amplitude A * mean(phi); it holds where the
    // wing is long against its chord. Tip amplitude 0.1 c = 0.2 semichords.
    // mean of the mode over the semispan, from the polynomial of Eq. 4.1
    let mean_phi = 0.18043 / 2.0 + 1.70255 / 3.0 - 1.13688 / 4.0 + 0.25387 / 5.0;
    let bending = |h| Motion {
        speed: 1.0,
        bending: Some(h),
        ..Motion::default()
    };
    ar50_at_k_half("bending", bending, theodorsen_heave(0.5, 0.2 * mean_phi));
}

/// Largest induced speed at a free wake vertex (rows 1.., the attached row 0 left
/// out), from one more step: vertex (k, v) moves to (k + 1, v) in still air.
fn max_wake_speed(sim: &mut Simulation, dt: f64) -> f64 {
    let before: Vec<Vec<uvlm::Vec3>> = (0..=sim.wake().ring_rows())
        .map(|k| sim.wake().row(k).to_vec())
        .collect();
    sim.step(dt).unwrap();
    let rows = before.len().min(sim.wake().ring_rows());
    (1..rows)
        .flat_map(|k| {
            let after = sim.wake().row(k + 1).to_vec();
            before[k]
                .iter()
                .zip(after)
                .map(|(a, b)| (b - a).norm() / dt)
                .collect::<Vec<_>>()
        })
        .fold(0.0, f64::max)
}

#[test]
fn wake_core_smooths_the_wake_but_keeps_the_steady_lift() {
    // Thesis 3.3.6 / 5.2.2: the core of Eq. 3.25 on wake segments (k_wake) acts on
    // the wing and the wake, that on wing segments (k_wing) on the wake only; the
    // canard values k_wake = 0.5, k_wing = 1 still give the steady CL_alpha (Table
    // 5.6). Reference, a second method of ours: the steady solver (no core). Before
    // the attached wake row was evaluated by the wing's rule (src/solver/wake.rs),
    // the broken cancellation at the trailing edge gave 58 % of it at k_wake = 0.1
    // and 39 % at 0.5. (k_wing acts on the wake's motion only, so a rigid wake does
    // not evaluate it at all: nothing to check there.)
    let l = rectangle(4.0, 4, 8, false);
    let inputs = level_flight(1.0, 5f64.to_radians(), 0);
    let steady = uvlm::solver::steady::solve(&l, &inputs, 1.225)
        .unwrap()
        .loads
        .cl;
    let dt = 1.0 / 16.0;
    let run = |k_wake: f64, k_wing: f64, free_wake: bool, steady_start: bool| {
        let mut sim = Simulation::new(
            l.clone(),
            Settings {
                k_wake,
                k_wing,
                free_wake,
                steady_start,
                max_wake_rows: 96,
                rho: 1.225,
                compressibility: false,
                ..Settings::default()
            },
        )
        .unwrap();
        sim.set_inputs(&inputs).unwrap();
        sim.initialize().unwrap();
        let steps = if steady_start { 24 } else { 160 };
        // the mean of the last 8 steps: without wake core the free wake of this
        // coarse lattice makes the lift oscillate by about 1 % from step to step
        // from the eighth step of a steady start on (the direct sum as the fast
        // evaluation, their phases apart), and the lift it keeps is the mean
        let cl: Vec<f64> = (0..steps).map(|_| sim.step(dt).unwrap().cl).collect();
        let cl = cl[steps - 8..].iter().sum::<f64>() / 8.0;
        (cl, sim)
    };
    // (k_wake, tolerance): Eq. 3.25 replaces the distance h of a point from a wake
    // vortex line by h + k eps along the whole line, so the trailing vortices seen
    // from the wing weaken by about 2 k eps / h: a lift a few % higher at k_wake = 0.5
    // with this coarse lattice (eps = c/4, 8 strips per half span).
    for (k_wake, k_wing, tol) in [(0.0, 0.1, 0.01), (0.1, 0.1, 0.015), (0.5, 1.0, 0.06)] {
        for steady_start in [true, false] {
            let (cl, _) = run(k_wake, k_wing, true, steady_start);
            eprintln!(
                "k_wake {k_wake} k_wing {k_wing} steady start {steady_start}: CL {cl:.5}, steady {steady:.5} ({:+.2} %)",
                100.0 * (cl / steady - 1.0)
            );
            assert!(
                (cl / steady - 1.0).abs() < tol,
                "k_wake {k_wake}: CL {cl} vs {steady}"
            );
        }
    }
    // k_wake still smooths the wake-on-wake interaction: lower peak induced speed
    // at the free wake's vertices (the rolled-up tip vortex).
    let (_, mut plain) = run(0.0, 1.0, true, false);
    let (_, mut cored) = run(0.5, 1.0, true, false);
    let (v0, v5) = (
        max_wake_speed(&mut plain, dt),
        max_wake_speed(&mut cored, dt),
    );
    eprintln!("peak wake vertex speed: k_wake 0: {v0:.4}, k_wake 0.5: {v5:.4} (V = 1)");
    assert!(v5 < 0.8 * v0, "k_wake 0.5 peak {v5} vs k_wake 0 peak {v0}");
}

/// Velocity induced at `p` (earth frame) by `sim` by the rule of thesis 3.3.6, summed
/// segment by segment: wing segments with the core k_wing eps (their panel's eps),
/// wake segments with k_wake eps (their strip's), except the attached edge of the
/// newest wake row, which cancels the trailing-edge rings' back segments and so
/// takes the wing's rule.
fn eq_3_25_velocity(sim: &Simulation, p: &uvlm::Vec3, k_wing: f64, k_wake: f64) -> uvlm::Vec3 {
    let rings = sim.rings();
    let mut q = uvlm::Vec3::zeros();
    for ((c, g), eps) in rings.corners.iter().zip(sim.gamma()).zip(&rings.eps) {
        let c = c.map(|x| sim.placement().to_earth(&x));
        q += uvlm::kernel::ring(p, &c, *g, k_wing * eps);
    }
    // the trailing-edge rings' bridges and near wakes (Eq. 3.7), part of the
    // wing's rings
    for (s, &j) in rings.te_panel.iter().enumerate() {
        for c in rings.bridge(s).into_iter().chain(rings.near_wake(s)) {
            let c = c.map(|x| sim.placement().to_earth(&x));
            q += uvlm::kernel::ring(p, &c, sim.gamma()[j], k_wing * rings.eps[j]);
        }
    }
    let w = sim.wake();
    for k in 0..w.ring_rows() {
        for (s, g) in w.strengths(k).iter().enumerate() {
            let c = w.ring(k, s);
            let eps = rings.eps[rings.te_panel[s]];
            for e in 0..4 {
                let core = if k == 0 && e == 0 { k_wing } else { k_wake } * eps;
                q += uvlm::kernel::segment(p, &c[e], &c[(e + 1) % 4], *g, core);
            }
        }
    }
    q
}

#[test]
fn free_wake_moves_with_the_cored_biot_savart_velocity() {
    // Eq. 3.23 with the velocities of Eq. 3.24-3.25: in still air every wake vertex
    // moves by dt times the velocity the wing and the wake induce at it, the wing's
    // segments with the core k_wing eps, the wake's with k_wake eps. Reference, a
    // second method of ours: that velocity summed here segment by segment from the
    // state before the step (the solver merges shared edges into one segment of net
    // strength with the larger core; on this lattice every panel has the same eps =
    // 0.25, so both are the same sum). The direct evaluation (no treecode), so the
    // two agree to round-off; the same sum with k_wing = 0 differs by far more, so the
    // check sees whether k_wing acts at the wake.
    let (k_wing, k_wake) = (1.0, 0.5);
    let l = rectangle(4.0, 4, 8, false);
    let mut sim = Simulation::new(
        l,
        Settings {
            k_wing,
            k_wake,
            ..impulsive(true)
        },
    )
    .unwrap();
    sim.set_evaluation(uvlm::unsteady::Evaluation::Direct);
    assert!(sim.rings().eps.iter().all(|e| (e - 0.25).abs() < 1e-12));
    sim.set_inputs(&level_flight(1.0, 5f64.to_radians(), 0))
        .unwrap();
    sim.initialize().unwrap();
    let dt = 1.0 / 16.0;
    for _ in 0..12 {
        sim.step(dt).unwrap();
    }
    let before = sim.clone();
    sim.step(dt).unwrap();
    let (mut worst, mut without_core, mut scale) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..=before.wake().ring_rows() {
        for (v, p) in before.wake().row(k).iter().enumerate() {
            let moved = (sim.wake().row(k + 1)[v] - p) / dt;
            let expected = eq_3_25_velocity(&before, p, k_wing, k_wake);
            let plain_wing = eq_3_25_velocity(&before, p, 0.0, k_wake);
            worst = worst.max((moved - expected).norm());
            without_core = without_core.max((moved - plain_wing).norm());
            scale = scale.max(expected.norm());
        }
    }
    eprintln!(
        "free wake vertex speeds (max {scale:.4} V): Eq. 3.25 sum within {worst:.1e}, \
         the same with k_wing = 0 off by {without_core:.1e}"
    );
    assert!(worst < 1e-9 * scale, "{worst} of {scale}");
    assert!(
        without_core > 1e-3 * scale,
        "k_wing changes nothing: {without_core}"
    );
}
