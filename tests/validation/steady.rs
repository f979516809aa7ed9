//! Steady solution against published and analytic references.
//! Lattices come from aircraft-file text (tests/validation/common.rs) or the example aircraft.

use crate::common::{level_flight, part, wing};
use std::f64::consts::PI;
use uvlm::lattice::Lattice;
use uvlm::solver::steady::solve;
const RHO: f64 = 1.225;

fn cl_alpha(lattice: &Lattice) -> (f64, f64) {
    let da = 0.5f64.to_radians();
    let n = lattice.controls.len();
    let p = solve(lattice, &level_flight(30.0, da, n), RHO)
        .unwrap()
        .loads;
    let m = solve(lattice, &level_flight(30.0, -da, n), RHO)
        .unwrap()
        .loads;
    ((p.cl - m.cl) / (2.0 * da), (p.cm - m.cm) / (2.0 * da))
}

fn rectangle(ar: f64, nx: usize, ny: usize) -> Lattice {
    crate::common::rectangle(ar, nx, ny, "linear")
}

fn example(name: &str) -> Lattice {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("aircraft")
        .join(name);
    uvlm::lattice::Lattice::from_aircraft(&uvlm::geometry::Aircraft::from_file(&path).unwrap())
        .unwrap()
}

#[test]
fn bertin_smith_swept_wing() {
    // 45 deg sweep, untapered, AR 5, 1 chordwise x 4 spanwise per half: 3.443 /rad.
    let l = wing(
        1.0,
        1,
        &[part(2.5, 1.0, 45.0, 4, "linear")],
        (5.0, 1.0, 5.0, [0.0; 3]),
    );
    let (a, _) = cl_alpha(&l);
    eprintln!("Bertin-Smith CL_alpha = {a:.4} (ref 3.443)");
    assert!((a / 3.443 - 1.0).abs() < 0.01, "{a}");
}

#[test]
fn warren_12() {
    // root chord 1.5, tip 0.5, semispan sqrt 2, LE sweep 53.54 deg, S = 2.83, c_ref = 1,
    // moments about the root leading edge: CL_alpha 2.743, Cm_alpha -3.10.
    let s = 2f64.sqrt();
    // the file takes the quarter-chord sweep
    let qc = (53.54f64.to_radians().tan() - (1.5 - 0.5) / (4.0 * s))
        .atan()
        .to_degrees();
    let l = wing(
        1.5,
        16,
        &[part(s, 1.0 / 3.0, qc, 32, "linear")],
        (2.0 * s, 1.0, 2.0 * s, [0.0; 3]),
    );
    let (a, m) = cl_alpha(&l);
    eprintln!("Warren-12 CL_alpha = {a:.4} (2.743), Cm_alpha = {m:.4} (-3.10)");
    assert!((a / 2.743 - 1.0).abs() < 0.02, "{a}");
    assert!((m / -3.10 - 1.0).abs() < 0.02, "{m}");
}

#[test]
fn rectangular_plates_below_helmbold_and_converging() {
    // Uniform spanwise spacing converges like 1/n from above (the classical VLM tip
    // error, Hough 1973), so the check is: monotone convergence with halving
    // differences, and both the finest value and its Richardson extrapolation below
    // Helmbold's CL_alpha = 2 pi A / (2 + sqrt(A^2 + 4)).
    for ar in [1.0, 2.0, 4.0, 8.0] {
        let helmbold = 2.0 * PI * ar / (2.0 + (ar * ar + 4.0).sqrt());
        let v: Vec<f64> = [8, 16, 32]
            .iter()
            .map(|&ny| cl_alpha(&rectangle(ar, 4, ny)).0)
            .collect();
        let limit = 2.0 * v[2] - v[1];
        eprintln!("AR {ar}: CL_alpha {v:.4?} -> {limit:.4}, Helmbold {helmbold:.4}");
        assert!(v[0] > v[1] && v[1] > v[2], "AR {ar}: {v:?}");
        let ratio = (v[1] - v[2]) / (v[0] - v[1]);
        assert!(ratio > 0.3 && ratio < 0.7, "AR {ar} not converging: {v:?}");
        assert!(
            v[2] < helmbold && limit < helmbold,
            "AR {ar}: {v:?} above Helmbold {helmbold}"
        );
    }
}

#[test]
fn elliptic_planform_span_efficiency() {
    // One partition per strip, straight quarter-chord line, stations at
    // y = s sin(pi k / 2n) (dense at the tip), chord c0 sqrt(1 - (y/s)^2); the file
    // needs a positive tip chord: 1e-3 c0.
    let (semi, c0, ny) = (4.0, 1.0, 32);
    let station = |k: usize| semi * (k as f64 / ny as f64 * std::f64::consts::FRAC_PI_2).sin();
    let chord =
        |k: usize| (c0 * (1.0 - (station(k) / semi).powi(2)).max(0.0).sqrt()).max(1e-3 * c0);
    let parts: Vec<crate::common::Part> = (0..ny)
        .map(|k| {
            part(
                station(k + 1) - station(k),
                chord(k + 1) / chord(k),
                0.0,
                1,
                "linear",
            )
        })
        .collect();
    let area = PI * semi * c0 / 2.0;
    let ar = (2.0 * semi).powi(2) / area;
    let l = wing(
        c0,
        4,
        &parts,
        (area, area / (2.0 * semi), 2.0 * semi, [0.0; 3]),
    );
    let s = solve(&l, &level_flight(30.0, 5f64.to_radians(), 0), RHO).unwrap();
    let e_t = s.loads.cl.powi(2) / (PI * ar * s.cd_trefftz);
    let e_n = s.loads.cl.powi(2) / (PI * ar * s.loads.cd);
    eprintln!(
        "elliptic AR {ar:.3}: CL {:.4} e(Trefftz) {e_t:.4} e(near field) {e_n:.4}",
        s.loads.cl
    );
    // The discrete e approaches 1 from above like 1/n (1.039, 1.019, 1.009 for 16,
    // 32, 64 strips per half): a quadrature effect of the strip-midpoint downwash.
    assert!(e_t > 0.98 && e_n > 0.98 && e_t < 1.03 && e_n < 1.03);
}

#[test]
fn near_field_drag_matches_trefftz() {
    let l = rectangle(6.0, 6, 24);
    for alpha in [2.0f64, 5.0] {
        let s = solve(&l, &level_flight(30.0, alpha.to_radians(), 0), RHO).unwrap();
        eprintln!(
            "AR 6 alpha {alpha}: CD near {:.6} Trefftz {:.6}",
            s.loads.cd, s.cd_trefftz
        );
        assert!((s.loads.cd / s.cd_trefftz - 1.0).abs() < 0.02);
    }
}

#[test]
fn symmetric_aircraft_without_sideslip_has_no_lateral_loads() {
    // the transport example: cambered wing with dihedral and ailerons, tail, fin on y = 0
    let l = example("transport.toml");
    let mut i = level_flight(40.0, 6f64.to_radians(), l.controls.len());
    i.rates = [0.0, 0.3, 0.0];
    let s = solve(&l, &i, RHO).unwrap().loads;
    eprintln!(
        "transport, beta = 0: CY {:e} Cl {:e} Cn {:e} (CL {:.4})",
        s.cy, s.cl_roll, s.cn, s.cl
    );
    assert!(s.cy.abs() < 1e-12 && s.cl_roll.abs() < 1e-12 && s.cn.abs() < 1e-12);
    assert!(s.cl > 0.3);
}

#[test]
fn transport_stability_and_control_signs() {
    // Static stability and control effectiveness of a conventional aircraft (the
    // signs of any flight-dynamics text): sideslip beta > 0 (wind from the right):
    // CY < 0, weathercock Cn > 0, dihedral effect Cl < 0; pitch stability
    // Cm_alpha < 0; elevator TE down: CL up, Cm down; right aileron TE down: Cl < 0;
    // rudder TE left: CY > 0, Cn < 0.
    let l = example("transport.toml");
    let names: Vec<&str> = l.controls.iter().map(|c| c.name.as_str()).collect();
    let nc = names.len();
    let solve_with = |alpha: f64, beta: f64, control: Option<(&str, f64)>| {
        let v = 40.0;
        let mut i = uvlm::flight::Inputs::at_rest(nc);
        i.velocity = [
            v * alpha.cos() * beta.cos(),
            v * beta.sin(),
            v * alpha.sin() * beta.cos(),
        ];
        if let Some((name, d)) = control {
            i.deflections[names.iter().position(|n| *n == name).unwrap()] = d;
        }
        solve(&l, &i, RHO).unwrap().loads
    };
    let a = 3f64.to_radians();
    let base = solve_with(a, 0.0, None);
    let side = solve_with(a, 3f64.to_radians(), None);
    let up = solve_with(a + 0.01, 0.0, None);
    let d = 5f64.to_radians();
    let elevator = solve_with(a, 0.0, Some(("elevator", d)));
    let aileron = solve_with(a, 0.0, Some(("aileron", d)));
    let rudder = solve_with(a, 0.0, Some(("rudder", d)));
    eprintln!(
        "transport: beta 3 deg: CY {:.4} Cn {:.5} Cl {:.5}; Cm_alpha {:.3}; elevator dCL {:.4} dCm {:.4}; \
         aileron Cl {:.5}; rudder CY {:.4} Cn {:.5}",
        side.cy,
        side.cn,
        side.cl_roll,
        (up.cm - base.cm) / 0.01,
        elevator.cl - base.cl,
        elevator.cm - base.cm,
        aileron.cl_roll,
        rudder.cy,
        rudder.cn
    );
    assert!(side.cy < 0.0 && side.cn > 0.0 && side.cl_roll < 0.0);
    assert!(up.cm < base.cm && up.cl > base.cl);
    assert!(elevator.cl > base.cl && elevator.cm < base.cm);
    assert!(aileron.cl_roll < 0.0);
    assert!(rudder.cy > 0.0 && rudder.cn < 0.0);
}

/// Thesis 4.1: tapered flat plate, quarter-chord sweep 35 deg, AR 4, symmetric flaps
/// at 5.73 deg, 10 chordwise x 16 spanwise panels per half: the geometry's example
/// (its file states what the thesis leaves open: taper 0.5, a 30 % chord flap from
/// the root to 50 % semispan).
fn flapped_wing() -> Lattice {
    example("swept_flap.toml")
}

#[test]
fn flapped_swept_wing_pressure_peaks_at_the_hinge() {
    let l = flapped_wing();
    let mut inputs = level_flight(10.0, 0.0, 1);
    inputs.deflections[0] = 5.73f64.to_radians();
    let sol = solve(&l, &inputs, RHO).unwrap();
    // the strip at mid-flap on the right half (y = 25 % semispan)
    let mid_y = |st: &uvlm::lattice::Strip| {
        let c = &l.panels[st.panels.start].corners;
        0.5 * (c[0].y + c[1].y)
    };
    let st = l
        .strips
        .iter()
        .min_by(|a, b| {
            (mid_y(a) - 0.375)
                .abs()
                .total_cmp(&(mid_y(b) - 0.375).abs())
        })
        .unwrap();
    assert_eq!(st.panels.len(), 10);
    assert!(
        l.panels[st.panels.end - 1].hinge.is_some()
            && l.panels[st.panels.start + 6].hinge.is_none()
    );
    let cp: Vec<f64> = st.panels.clone().map(|i| sol.delta_cp[i]).collect();
    eprintln!(
        "flap 5.73 deg: CL {:.4}, delta_cp at mid-flap (y = {:.3}) {cp:.3?}",
        sol.loads.cl,
        mid_y(st)
    );
    let hinge = 7; // first flap row
    let peak = (2..10).max_by(|&a, &b| cp[a].total_cmp(&cp[b])).unwrap();
    assert!(peak == hinge || peak == hinge - 1, "peak at row {peak}");
    assert!(
        cp[hinge - 2] < cp[hinge - 1] && cp[hinge] > cp[hinge + 1] && cp[hinge + 1] > cp[hinge + 2]
    );
    assert!(
        cp[9] < 0.35 * cp[peak],
        "no decay toward the trailing edge: {cp:?}"
    );
    assert!(sol.loads.cl > 0.0);
    // symmetric flaps: no lateral loads
    assert!(
        sol.loads.cy.abs() < 1e-12 && sol.loads.cl_roll.abs() < 1e-12 && sol.loads.cn.abs() < 1e-12
    );
}

#[test]
fn flapped_wing_steady_start_stays_trimmed() {
    // A part-span flap parts the trailing edge at its side edges by the deflection
    // gap; the steady and the unsteady solutions join their wakes at the same
    // shared vertices there, so the steady start is the steady solution and a
    // rigid wake keeps it (the same 1e-4 as a flat wing, tests/validation/
    // stepping.rs), symmetric for a symmetric deflection. The free wake rolls up
    // at the flap's side edges: the first step after the start moves CL by about
    // -0.5 % whatever its length, the next ones settle within 0.1 %. The rolling
    // moment stays within 2e-7 of CL: the fast evaluation's clusters are not
    // mirror images, so its approximations (within 1e-4 of the loads) leave a
    // trace of asymmetry (the free wake's up to 1.5e-7 of CL with the old rows
    // merged from 2 spans, 8e-8 from 3); a wrong side would leave 1e-3.
    use uvlm::unsteady::{Settings, Simulation};
    let l = flapped_wing();
    let mut inputs = level_flight(10.0, 2f64.to_radians(), 1);
    inputs.deflections[0] = 5.73f64.to_radians();
    let steady = solve(&l, &inputs, RHO).unwrap().loads;
    assert!(
        steady.cl_roll.abs() < 1e-12 * steady.cl,
        "{}",
        steady.cl_roll
    );
    for (rigid, first, later) in [(true, 1e-4, 1e-4), (false, 0.01, 0.002)] {
        let mut sim = Simulation::new(
            l.clone(),
            Settings {
                max_wake_rows: 200,
                rho: RHO,
                compressibility: false,
                free_wake: !rigid,
                steady_start: true,
                ..Settings::default()
            },
        )
        .unwrap();
        sim.set_inputs(&inputs).unwrap();
        let start = sim.initialize().unwrap();
        assert!(
            (start.cl / steady.cl - 1.0).abs() < 1e-4,
            "{} vs {}",
            start.cl,
            steady.cl
        );
        // 200 rows of U dt = 0.1 m: a wake of 6.7 spans
        for step in 0..5 {
            let l = sim.step(0.01).unwrap();
            eprintln!(
                "flapped wing, steady start, rigid {rigid}: CL {:.6} Cl {:.1e} (steady {:.6})",
                l.cl, l.cl_roll, steady.cl
            );
            let bound = if step == 0 { first } else { later };
            assert!(
                (l.cl / steady.cl - 1.0).abs() < bound,
                "{} vs {}",
                l.cl,
                steady.cl
            );
            assert!(
                (l.cm - steady.cm).abs() < bound * steady.cl,
                "Cm {} vs {}",
                l.cm,
                steady.cm
            );
            assert!(l.cl_roll.abs() < 2e-7 * steady.cl, "Cl {}", l.cl_roll);
        }
    }
}

#[test]
fn body_rates_give_damping_of_the_right_sign_and_size() {
    // Roll rate p > 0 (right wing down): the right wing's angle of attack grows, so
    // Cl_p < 0, bounded by strip theory without induced velocities,
    // Cl_p = -a0 / 6 per p b / (2 U) for a rectangular wing (a0 = 2 pi). Yaw rate
    // r > 0: the left wing advances and lifts more, Cl_r > 0. Pitch rate q > 0 about
    // the quarter chord: the tail-down rotation adds lift, CL_q > 0, Cm_q < 0.
    let (ar, u) = (6.0, 30.0);
    let l = rectangle(ar, 4, 16);
    let base = level_flight(u, 4f64.to_radians(), 0);
    let with = |rates: [f64; 3]| {
        solve(
            &l,
            &uvlm::flight::Inputs {
                rates,
                ..base.clone()
            },
            RHO,
        )
        .unwrap()
        .loads
    };
    let p_hat = 0.01;
    let p = with([p_hat * 2.0 * u / ar, 0.0, 0.0]);
    let r = with([0.0, 0.0, p_hat * 2.0 * u / ar]);
    let q = with([0.0, p_hat * 2.0 * u / 1.0, 0.0]);
    let s0 = with([0.0; 3]);
    let cl_p = p.cl_roll / p_hat;
    let cl_r = r.cl_roll / p_hat;
    eprintln!(
        "AR 6: Cl_p {cl_p:.4} (strip theory {:.4}), Cl_r {cl_r:.4}, CL_q {:.4}, Cm_q {:.4}",
        -2.0 * PI / 6.0,
        (q.cl - s0.cl) / p_hat,
        (q.cm - s0.cm) / p_hat
    );
    assert!(cl_p < 0.0 && cl_p > -2.0 * PI / 6.0);
    assert!(cl_r > 0.0);
    assert!(q.cl > s0.cl && q.cm < s0.cm);
}

/// A tunnel's walls (AVL's NOALBE and NOLOAD): a wing that is not `in_totals` adds
/// nothing to the totals, and one with `free_stream_fixed` sees the free stream
/// along x at any angle of attack. References: superposition (a second, uncounted
/// copy of the wing 10 000 spans away leaves CL as the wing alone gives it within
/// its induction there, ~1e-8), and a flat plate along the free stream (no normal
/// flow, no circulation, no force).
#[test]
fn tunnel_walls_are_uncounted_and_fixed_to_the_free_stream() {
    let body = |extra: &str| {
        format!(
            "name = \"walls\"\n[reference]\narea = 8.0\nchord = 1.0\nspan = 8.0\npoint = [0.25, 0.0, 0.0]\n\
             [[wing]]\nname = \"wing\"\nsymmetric = true\nroot_chord = 1.0\nchordwise_panels = 4\n\
             [[wing.partition]]\nspan = 4.0\nspanwise_panels = 8\n{extra}"
        )
    };
    let copy = "[[wing]]\nname = \"wall\"\nsymmetric = true\napex = [0.0, 0.0, 80000.0]\n\
                root_chord = 1.0\nchordwise_panels = 4\nin_totals = false\n\
                [[wing.partition]]\nspan = 4.0\nspanwise_panels = 8\n";
    let alone = crate::common::lattice(&body(""));
    let with_copy = crate::common::lattice(&body(copy));
    let alpha = 5f64.to_radians();
    let a = solve(&alone, &level_flight(30.0, alpha, 0), RHO).unwrap();
    let b = solve(&with_copy, &level_flight(30.0, alpha, 0), RHO).unwrap();
    assert!(
        (a.loads.cl - b.loads.cl).abs() < 1e-6 * a.loads.cl,
        "CL {} with an uncounted copy against {} alone",
        b.loads.cl,
        a.loads.cl
    );
    // the copy itself carries its loads (the wing's, at this distance)
    let n = alone.panels.len();
    assert!((b.delta_cp[n] - a.delta_cp[0]).abs() < 1e-6 * a.delta_cp[0].abs());
    // fixed to the free stream: no load on a flat plate at any angle of attack
    let fixed = crate::common::lattice(&body("").replace(
        "chordwise_panels = 4\n",
        "chordwise_panels = 4\nfree_stream_fixed = true\n",
    ));
    let f = solve(&fixed, &level_flight(30.0, alpha, 0), RHO).unwrap();
    assert!(
        f.loads.cl.abs() < 1e-12,
        "CL {} fixed to the free stream",
        f.loads.cl
    );
    assert!(f.gamma.iter().all(|g| g.abs() < 1e-12));
}
