//! A wing's wake crossing a tail (thesis 3.3.6): with the encounter core on the wake
//! segments that act on another surface than their own, the derivatives of
//! `uvlm derivatives` and the FMU's loads are continuous in the angle of attack
//! while the wake sweeps through the tail. Reference: continuity itself (the
//! physical loads of attached flow are smooth in alpha): over a sweep in 1 deg
//! steps no value departs from the mean of its neighbours by more than 10 % of the
//! sweep's median magnitude. Without the core (k_encounter = 0) the same sweep has
//! singular values, so the check can fail.

use std::path::Path;
use uvlm::analysis::derivatives::{self, State};
use uvlm::geometry::Aircraft;
use uvlm::lattice::Lattice;
use uvlm::solver::steady::K_ENCOUNTER;
use uvlm::unsteady::{Settings, Simulation};

fn aircraft() -> Lattice {
    let file = Aircraft::from_file(Path::new("tests/data/tail_crossing.toml")).unwrap();
    Lattice::from_aircraft(&file).unwrap()
}

/// The largest departure of a value from the mean of its neighbours, in units of
/// the sweep's median magnitude, over the named series whose median is not a
/// rounding-level zero (the derivatives symmetry makes zero).
fn worst_departure(series: &[(String, Vec<f64>)]) -> (f64, String) {
    let mut worst = (0.0, String::new());
    for (name, v) in series {
        let mut m: Vec<f64> = v.iter().map(|x| x.abs()).collect();
        m.sort_by(f64::total_cmp);
        let median = m[m.len() / 2];
        if median < 1e-6 {
            continue;
        }
        for i in 1..v.len() - 1 {
            let d = (v[i] - 0.5 * (v[i - 1] + v[i + 1])).abs() / median;
            if d > worst.0 {
                worst = (d, format!("{name} at alpha {i} deg: {v:?}"));
            }
        }
    }
    worst
}

fn derivative_sweep(lattice: &Lattice, k_encounter: f64) -> Vec<(String, Vec<f64>)> {
    let runs: Vec<_> = (0..=6)
        .map(|a| {
            let state = State::new(lattice, f64::from(a).to_radians(), 0.0, 30.0);
            derivatives::steady_with(lattice, &state, 1.225, k_encounter).unwrap()
        })
        .collect();
    // the six coefficients' derivatives; the hinge moments' are left out: the
    // rudder's Ch_delta_aileron, on the fin the sheet crosses, is set by the core
    // itself (docs/validation.md, wake-surface encounters)
    runs[0]
        .values
        .iter()
        .filter(|(name, _)| !name.starts_with("Ch_"))
        .map(|(name, _)| {
            let v = runs.iter().map(|d| d.get(name).unwrap()).collect();
            (name.clone(), v)
        })
        .collect()
}

#[test]
fn derivatives_are_continuous_while_the_wake_crosses_the_tail() {
    let lattice = aircraft();
    let (plain, at) = worst_departure(&derivative_sweep(&lattice, 0.0));
    eprintln!("k_encounter 0: worst departure {plain:.3} of the median ({at})");
    assert!(
        plain > 1.0,
        "the plain law should show the wake crossing: {plain}"
    );
    let (cored, at) = worst_departure(&derivative_sweep(&lattice, K_ENCOUNTER));
    eprintln!("k_encounter {K_ENCOUNTER}: worst departure {cored:.3} of the median ({at})");
    assert!(cored < 0.1, "{cored:.3} of the median: {at}");
}

/// Settled loads of the FMU's simulation (steady start, rigid wake, fast
/// evaluation) at angle of attack `alpha` [deg], 3 deg sideslip and 2 deg aileron,
/// so that the lateral loads are not zero.
fn unsteady_loads(lattice: &Lattice, alpha: f64, k_encounter: f64) -> [f64; 6] {
    let settings = Settings {
        free_wake: false,
        max_wake_rows: 40,
        k_encounter,
        ..Settings::default()
    };
    let mut state = State::new(lattice, alpha.to_radians(), 3f64.to_radians(), 30.0);
    state.deflections[0] = 2f64.to_radians();
    let mut sim = Simulation::new(lattice.clone(), settings).unwrap();
    sim.set_inputs(&state.inputs()).unwrap();
    sim.initialize().unwrap();
    let mut l = sim.loads().clone();
    for _ in 0..20 {
        l = sim.step(0.01).unwrap();
    }
    [l.cl, l.cy, l.cl_roll, l.cm, l.cn, l.cd]
}

#[test]
fn fmu_loads_are_continuous_while_the_wake_crosses_the_tail() {
    let lattice = aircraft();
    let sweep = |k: f64| {
        let runs: Vec<[f64; 6]> = (0..=6)
            .map(|a| unsteady_loads(&lattice, f64::from(a), k))
            .collect();
        ["CL", "CY", "Cl", "Cm", "Cn", "CD"]
            .iter()
            .enumerate()
            .map(|(c, n)| (n.to_string(), runs.iter().map(|r| r[c]).collect()))
            .collect::<Vec<_>>()
    };
    let (plain, at) = worst_departure(&sweep(0.0));
    eprintln!("unsteady, k_encounter 0: worst departure {plain:.3} of the median ({at})");
    assert!(
        plain > 0.1,
        "the plain law should show the wake crossing: {plain}"
    );
    let (cored, at) = worst_departure(&sweep(K_ENCOUNTER));
    eprintln!(
        "unsteady, k_encounter {K_ENCOUNTER}: worst departure {cored:.3} of the median ({at})"
    );
    assert!(cored < 0.1, "{cored:.3} of the median: {at}");
}

/// The aircraft of [`aircraft`] with a keel: a vertical flat plate under the wing's
/// and the tailplane's root chords from the wing's quarter chord (where its root
/// chord, at 2 deg incidence about the quarter chord, crosses z = 0) to the
/// tailplane's trailing edge, touching the wing (its upper leading corner on the
/// wing's root) and the
/// tailplane (its upper trailing corner on the tailplane's root), as a lifting
/// fuselage joins wing and tail.
fn aircraft_with_keel() -> Lattice {
    let text = std::fs::read_to_string("tests/data/tail_crossing.toml").unwrap();
    let keel = r#"
[[wing]]
name = "keel"
symmetric = false
apex = [0.25, 0.0, -0.3]
root_chord = 4.45
incidence = 0.0
root_airfoil = "flat"
chordwise_panels = 16
chordwise_spacing = "linear"

  [[wing.partition]]
  span = 0.3
  taper = 1.0
  sweep = 0.0
  dihedral = 90.0
  twist = 0.0
  tip_airfoil = "flat"
  spanwise_panels = 2
  spanwise_spacing = "linear"
"#;
    let file = Aircraft::from_str(&(text + keel), Path::new("tests/data"), "keel.toml").unwrap();
    Lattice::from_aircraft(&file).unwrap()
}

/// Touching is a relation between two surfaces, not a grouping: with a keel that
/// touches both wing and tailplane, the wing's wake still meets the tailplane with
/// the encounter core (grouped transitively the three were one surface and the
/// wing's wake acted on the tail by the plain law). Reference as above, continuity
/// of the derivatives while the wake sweeps through the tail, with a wider bound:
/// 0.5 of the median, where the plain law between all surfaces (k_encounter 0)
/// departs by 18. The worst departure with the core, 0.19 (Cn_delta_aileron between
/// 0 and 1 deg), is not the tail's: there the wing's root wake leg, which the
/// antisymmetric aileron leaves uncancelled, runs through the keel it touches
/// (docs/validation.md, `b737.avl`: the wake legs leaving a junction).
#[test]
fn a_body_touching_wing_and_tail_leaves_the_encounter_between_them() {
    let lattice = aircraft_with_keel();
    let surfaces = uvlm::solver::sources::Surfaces::of(&lattice);
    let wing = |name: &str| {
        let w = lattice.wings.iter().position(|w| w.name == name).unwrap();
        surfaces.of_wing[w]
    };
    let (w, t, k, f) = (wing("wing"), wing("tailplane"), wing("keel"), wing("fin"));
    // the fin touches tailplane and keel as the tailplane does: one surface with it
    assert_eq!(t, f);
    assert_eq!(surfaces.count, 3);
    assert!(surfaces.plain(w, k) && surfaces.plain(k, t) && surfaces.plain(k, w));
    assert!(!surfaces.plain(w, t) && !surfaces.plain(t, w));
    let (cored, at) = worst_departure(&derivative_sweep(&lattice, K_ENCOUNTER));
    eprintln!(
        "with the keel, k_encounter {K_ENCOUNTER}: worst departure {cored:.3} of the median ({at})"
    );
    assert!(cored < 0.5, "{cored:.3} of the median: {at}");
}
