//! Steady solution against published and analytic references (issue 2, Validation).

mod common;
use common::{level_flight, reference, trapezoid, wing};
use uvlm::steady::solve;

const RHO: f64 = 1.225;

fn cl_alpha(lattice: &uvlm::lattice::Lattice) -> (f64, f64) {
    let da = 0.5f64.to_radians();
    let p = solve(lattice, &level_flight(30.0, da, 0), RHO)
        .unwrap()
        .loads;
    let m = solve(lattice, &level_flight(30.0, -da, 0), RHO)
        .unwrap()
        .loads;
    ((p.cl - m.cl) / (2.0 * da), (p.cm - m.cm) / (2.0 * da))
}

fn rectangle(ar: f64, nx: usize, ny: usize) -> uvlm::lattice::Lattice {
    wing(
        &trapezoid(ar / 2.0, 1.0, 1.0, 0.0, ny, false),
        nx,
        None,
        reference(ar, 1.0, ar, [0.25, 0.0, 0.0]),
    )
}

#[test]
fn bertin_smith_swept_wing() {
    // 45 deg sweep, untapered, AR 5, 1 chordwise x 4 spanwise per half: 3.443 /rad.
    let l = wing(
        &trapezoid(2.5, 1.0, 1.0, 1.0, 4, false),
        1,
        None,
        reference(5.0, 1.0, 5.0, [0.0; 3]),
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
    let l = wing(
        &trapezoid(s, 1.5, 0.5, 53.54f64.to_radians().tan(), 32, false),
        16,
        None,
        reference(2.0 * s, 1.0, 2.0 * s, [0.0; 3]),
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
        let helmbold = 2.0 * std::f64::consts::PI * ar / (2.0 + (ar * ar + 4.0).sqrt());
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
    let (semi, c0, ny) = (4.0, 1.0, 32);
    let half: Vec<(f64, f64, f64)> = (0..=ny)
        .map(|k| {
            let y = semi * (k as f64 / ny as f64 * std::f64::consts::FRAC_PI_2).sin();
            let c = c0 * (1.0 - (y / semi).powi(2)).max(0.0).sqrt();
            (y, -0.25 * c, c)
        })
        .collect();
    let area = std::f64::consts::PI * semi * c0 / 2.0;
    let ar = (2.0 * semi).powi(2) / area;
    let l = wing(
        &half,
        4,
        None,
        reference(area, area / (2.0 * semi), 2.0 * semi, [0.0; 3]),
    );
    let s = solve(&l, &level_flight(30.0, 5f64.to_radians(), 0), RHO).unwrap();
    let e_t = s.loads.cl.powi(2) / (std::f64::consts::PI * ar * s.cd_trefftz);
    let e_n = s.loads.cl.powi(2) / (std::f64::consts::PI * ar * s.loads.cd);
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
fn symmetric_wing_without_sideslip_has_no_lateral_loads() {
    let l = wing(
        &trapezoid(3.0, 1.5, 0.6, 0.5, 10, true),
        5,
        None,
        reference(6.3, 1.05, 6.0, [0.5, 0.0, 0.0]),
    );
    let mut i = level_flight(40.0, 6f64.to_radians(), 0);
    i.rates = [0.0, 0.3, 0.0];
    let s = solve(&l, &i, RHO).unwrap().loads;
    eprintln!(
        "symmetric: CY {:e} Cl {:e} Cn {:e} (CL {})",
        s.cy, s.cl_roll, s.cn, s.cl
    );
    assert!(s.cy.abs() < 1e-12 && s.cl_roll.abs() < 1e-12 && s.cn.abs() < 1e-12);
    assert!(s.cl > 0.3);
}

/// Thesis 4.1: tapered flat plate, quarter-chord sweep 35 deg, AR 4, symmetric flaps
/// at 5.73 deg, 10 chordwise x 16 spanwise panels (per half). The thesis does not
/// give the taper or the flap layout; here taper 0.5, a 30 % chord flap from 25 % to
/// 75 % semispan.
fn flapped_wing() -> uvlm::lattice::Lattice {
    let (cr, taper, s) = (1.0, 0.5, 1.5); // b = 3, S = 2.25: AR 4
    let tan_le = 35f64.to_radians().tan() + (cr - taper * cr) / (4.0 * s);
    let flap = common::Flap {
        chord_fraction: 0.3,
        panels: 3,
        y_in: 0.25 * s,
        y_out: 0.75 * s,
    };
    wing(
        &trapezoid(s, cr, taper * cr, tan_le, 16, false),
        10,
        Some(flap),
        reference(2.25, 0.75, 3.0, [0.0; 3]),
    )
}

#[test]
fn flapped_swept_wing_pressure_peaks_at_the_hinge() {
    let l = flapped_wing();
    let mut inputs = level_flight(10.0, 0.0, 1);
    inputs.deflections[0] = 5.73f64.to_radians();
    let sol = solve(&l, &inputs, RHO).unwrap();
    // strip at mid-flap on the right half: y in (0.5 s, 0.5625 s)
    let strip = l.strips.iter().position(|st| {
        let c = &l.panels[st.panels.start].corners;
        c[0].y >= 0.75 - 1e-9 && c[0].y < 0.8
    });
    let st = &l.strips[strip.unwrap()];
    let cp: Vec<f64> = st.panels.clone().map(|i| sol.delta_cp[i]).collect();
    eprintln!(
        "flap 5.73 deg: CL {:.4}, delta_cp at mid-flap {cp:.3?}",
        sol.loads.cl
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
    use uvlm::simulation::{Settings, Simulation};
    let l = flapped_wing();
    let mut inputs = level_flight(10.0, 2f64.to_radians(), 1);
    inputs.deflections[0] = 5.73f64.to_radians();
    let steady = solve(&l, &inputs, RHO).unwrap().loads.cl;
    let mut sim = Simulation::new(
        l,
        Settings {
            max_wake_rows: 200,
            ..Settings::default()
        },
    )
    .unwrap();
    sim.set_inputs(&inputs).unwrap();
    sim.initialize().unwrap();
    // 200 rows of U dt = 0.1 m: a wake of 6.7 spans
    for _ in 0..5 {
        let cl = sim.step(0.01).unwrap().cl;
        eprintln!("flapped wing, steady start: CL {cl:.5} (steady {steady:.5})");
        assert!((cl / steady - 1.0).abs() < 0.01, "{cl} vs {steady}");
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
            &uvlm::simulation::Inputs {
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
        -2.0 * std::f64::consts::PI / 6.0,
        (q.cl - s0.cl) / p_hat,
        (q.cm - s0.cm) / p_hat
    );
    assert!(cl_p < 0.0 && cl_p > -2.0 * std::f64::consts::PI / 6.0);
    assert!(cl_r > 0.0);
    assert!(q.cl > s0.cl && q.cm < s0.cm);
}
