//! A wing root on a lifting body's side edge, inclined against it (the junction legs
//! of `src/solver/influence.rs`). As the inclination goes to zero the loads must
//! converge: without the junction core the body's edge leg passes a distance
//! proportional to the angle from a load point of the wing's root leg (the mutual
//! induction of the two legs ~ 1 / angle). The root exactly on the edge is the peak
//! load's reference.

use std::path::Path;
use uvlm::flight::Inputs;
use uvlm::geometry::Aircraft;
use uvlm::lattice::Lattice;

const FILE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/root_on_body_edge.avl"
);

/// The aircraft of the AVL text `text` with its incidences turning the sections (the
/// importer puts them into the normals, as AVL does, which keeps a root on the edge):
/// the inclined root these tests are about.
fn inclined(text: &str) -> Aircraft {
    let c = uvlm::io::avl::convert(text, Path::new("."), Path::new("."), "t.avl").unwrap();
    let toml = c.toml.replace(
        "incidence_in_normals = true",
        "incidence_in_normals = false",
    );
    Aircraft::from_str(&toml, Path::new("."), "t.toml").unwrap()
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
fn inclined_root_converges_as_the_angle_goes_to_zero() {
    let (cl0, cm0, peak0) = loads(0.0);
    let thetas = [2.0, 1.0, 0.5, 0.25, 0.125];
    let runs: Vec<(f64, f64, f64)> = thetas.iter().map(|&t| loads(t)).collect();
    for (t, (cl, cm, peak)) in thetas.iter().zip(&runs) {
        println!("incidence {t} deg: CL {cl:.6}, Cm {cm:.6}, peak delta_cp {peak:.3}");
    }
    println!("root on the edge: CL {cl0:.6}, Cm {cm0:.6}, peak delta_cp {peak0:.3}");
    // the change of CL and Cm falls with every halving of the angle (the loads
    // converge; without the junction core the body's edge leg and the root's leg
    // induced ~ 1 / angle on each other). The limit is that of a root off the edge
    // by a vanishing gap, whose wake leaves along the free stream; a root on the
    // edge follows it ([`uvlm::lattice::Lattice::te_sources`]), as AVL's legs do, and
    // lifts more: the two are not the same lattice (docs/validation.md)
    for k in 2..thetas.len() {
        for (q, name) in [(0, "CL"), (1, "Cm")] {
            let get = |r: &(f64, f64, f64)| if q == 0 { r.0 } else { r.1 };
            let (d, before) = (
                get(&runs[k]) - get(&runs[k - 1]),
                get(&runs[k - 1]) - get(&runs[k - 2]),
            );
            assert!(
                d.abs() < before.abs(),
                "{name} change {d:e} after {before:e} at {} deg",
                thetas[k]
            );
        }
    }
    // no load spike where the legs meet
    let (_, _, peak) = runs[thetas.len() - 1];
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
