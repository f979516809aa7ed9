//! A wing root on a lifting body's side edge, inclined against it (the junction legs
//! of `src/solver/influence.rs`). Reference, a second method of ours: the same wing
//! with its root exactly on the edge (incidence 0), where the edges coincide and the
//! twins of the common edge are silenced. As the inclination goes to zero the loads
//! must converge to those: without the junction core the body's edge leg passes a
//! distance proportional to the angle from a load point of the wing's root leg (the
//! mutual induction of the two legs ~ 1 / angle), and with the wings taken as two
//! surfaces (they touch at one point only) the encounter core between them removed
//! the body's carry-over lift: CL stayed 13 % low as the angle went to zero.

use std::path::Path;
use uvlm::flight::Inputs;
use uvlm::geometry::Aircraft;
use uvlm::lattice::Lattice;

const FILE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/root_on_body_edge.avl"
);

/// The aircraft of the AVL text `text` with its incidences turning the sections about
/// their leading edges: the inclined root these tests are about (the importer puts
/// them into the normals, as AVL does, which keeps a root on the edge; a turned
/// section turns about its quarter chord, so the apex moves to keep the root's
/// leading edge where AVL has it, on the body's edge).
fn inclined(text: &str) -> Aircraft {
    let c = uvlm::io::avl::convert(text, Path::new("."), Path::new("."), "t.avl").unwrap();
    let mut file: toml::Table = c.toml.parse().unwrap();
    for wing in file["wing"].as_array_mut().unwrap() {
        let w = wing.as_table_mut().unwrap();
        let chord = w["root_chord"].as_float().unwrap();
        let (st, ct) = w["incidence"].as_float().unwrap().to_radians().sin_cos();
        let shift = [-0.25 * chord * (1.0 - ct), 0.0, -0.25 * chord * st];
        for (a, d) in w["apex"].as_array_mut().unwrap().iter_mut().zip(shift) {
            *a = toml::Value::Float(a.as_float().unwrap() + d);
        }
        w.insert("incidence_in_normals".into(), toml::Value::Boolean(false));
    }
    Aircraft::from_str(&toml::to_string(&file).unwrap(), Path::new("."), "t.toml").unwrap()
}

/// CL, Cm and the largest panel force of the file with the wing's sections at
/// incidence `theta` [deg], at 4 deg angle of attack.
fn loads(theta: f64) -> (f64, f64, f64) {
    let text = std::fs::read_to_string(FILE).unwrap();
    let text = text
        .replace("1.0 1.0 0.0 1.5 0.0", &format!("1.0 1.0 0.0 1.5 {theta}"))
        .replace("1.3 5.0 0.0 0.9 0.0", &format!("1.3 5.0 0.0 0.9 {theta}"));
    let aircraft = inclined(&text);
    let lattice = Lattice::from_aircraft(&aircraft).unwrap();
    let mut inputs = Inputs::at_rest(lattice.controls.len());
    let alpha = 4f64.to_radians();
    inputs.velocity = [30.0 * alpha.cos(), 0.0, 30.0 * alpha.sin()];
    let s = uvlm::solver::steady::solve(&lattice, &inputs, 1.225).unwrap();
    let peak = s.delta_cp.iter().fold(0.0f64, |m, &x| m.max(x.abs()));
    (s.loads.cl, s.loads.cm, peak)
}

#[test]
fn inclined_root_converges_to_the_root_on_the_edge() {
    let (cl0, cm0, peak0) = loads(0.0);
    let thetas = [2.0, 1.0, 0.5, 0.25, 0.125];
    let runs: Vec<(f64, f64, f64)> = thetas.iter().map(|&t| loads(t)).collect();
    for (t, (cl, cm, peak)) in thetas.iter().zip(&runs) {
        println!(
            "incidence {t} deg: CL {cl:.6} ({:+.3e}), Cm {cm:.6} ({:+.3e}), peak delta_cp {peak:.3}",
            cl - cl0,
            cm - cm0
        );
    }
    println!("root on the edge: CL {cl0:.6}, Cm {cm0:.6}, peak delta_cp {peak0:.3}");
    // the differences fall with every halving of the angle, to within 2 % of CL and
    // 0.005 of Cm at 1/8 deg (more slowly than first order: 0.060, 0.028, 0.023,
    // 0.016, 0.0095 in CL from 2 to 1/8 deg; before the junction core and with the
    // two wings as separate surfaces CL stayed 13 % low as the angle went to zero)
    for k in 1..thetas.len() {
        let (d, before) = (runs[k].0 - cl0, runs[k - 1].0 - cl0);
        assert!(
            d.abs() < before.abs(),
            "CL difference {d:e} after {before:e} at {} deg",
            thetas[k]
        );
    }
    let (cl, cm, peak) = runs[thetas.len() - 1];
    assert!((cl - cl0).abs() < 0.02 * cl0, "CL {cl} against {cl0}");
    assert!((cm - cm0).abs() < 0.005, "Cm {cm} against {cm0}");
    // no load spike where the legs meet
    assert!(peak < 1.1 * peak0, "peak delta_cp {peak} against {peak0}");
}

/// CL of the file with the body run on to twice its chord (behind the wing's
/// trailing edge) and the wing's sections at 2 deg incidence against it, at angle
/// of attack `alpha` [deg]: the wing's root trailing leg leaves its trailing edge
/// 0.05 below the body's edge and, along the free stream, crosses it at a shallow
/// angle.
fn cl_body_behind(alpha: f64) -> f64 {
    let text = std::fs::read_to_string(FILE).unwrap();
    let text = text
        .replace("0.0 0.0 0.0 2.5 0.0 3 1.0", "0.0 0.0 0.0 5.0 0.0 3 1.0")
        .replace("0.0 1.0 0.0 2.5 0.0 3 1.0", "0.0 1.0 0.0 5.0 0.0 3 1.0")
        .replace("1.0 1.0 0.0 1.5 0.0", "1.0 1.0 0.0 1.5 2.0")
        .replace("1.3 5.0 0.0 0.9 0.0", "1.3 5.0 0.0 0.9 2.0");
    let aircraft = inclined(&text);
    let lattice = Lattice::from_aircraft(&aircraft).unwrap();
    let mut inputs = Inputs::at_rest(lattice.controls.len());
    let a = alpha.to_radians();
    inputs.velocity = [30.0 * a.cos(), 0.0, 30.0 * a.sin()];
    let s = uvlm::solver::steady::solve(&lattice, &inputs, 1.225).unwrap();
    assert!(uvlm::solver::steady::unresolved_wakes(
        &lattice,
        &inputs,
        uvlm::solver::steady::K_ENCOUNTER,
        &s.gamma
    )
    .unwrap()
    .is_empty());
    s.loads.cl
}

/// Reference: the linearity of the steady lattice in the angle of attack (the
/// only nonlinearity is the wake's direction, smooth and O(alpha^2)). A wing's
/// steady wake crossing a body's side edge behind the wing (the root inclined
/// against the edge, the body running on) passes the body's side load points at a
/// distance ~ (x - x_cross) sin alpha; by the plain law CL went 0.263, 0.174, 0.014,
/// -0.340, -1.655, 7.81 from 3.8 to 4.3 deg. With the junction core carried on to
/// the wake's legs ([`uvlm::solver::steady`]) CL rises by 0.0105-0.0113 per 0.1
/// deg from 3 to 5 deg; the core's law is continuous but not smooth at its radius,
/// so where a leg enters a core the second difference reaches 12 % of the first (at
/// 4.8 deg; 3 % at 3.5), against 100 times the first before.
#[test]
fn wake_crossing_a_body_edge_leaves_cl_linear_in_alpha() {
    let alphas: Vec<f64> = (0..=20).map(|k| 3.0 + 0.1 * k as f64).collect();
    let cl: Vec<f64> = alphas.iter().map(|&a| cl_body_behind(a)).collect();
    for (a, c) in alphas.iter().zip(&cl) {
        println!("alpha {a:.1} deg: CL {c:.6}");
    }
    for k in 1..cl.len() - 1 {
        let first = 0.5 * (cl[k + 1] - cl[k - 1]);
        let second = cl[k + 1] - 2.0 * cl[k] + cl[k - 1];
        assert!(first > 0.0, "CL falls at {} deg", alphas[k]);
        assert!(
            second.abs() < 0.2 * first,
            "CL not linear at {} deg: second difference {second:e}, first {first:e}",
            alphas[k]
        );
    }
}
