//! Geometry tests against independent references: closed-form planform formulas,
//! conservation of area, the sign conventions of issue 2 and the error contract.

use std::path::Path;
use uvlm::geometry::Aircraft;
use uvlm::lattice::Lattice;
use uvlm::Vec3;

fn build(text: &str) -> Lattice {
    Aircraft::from_str(text, Path::new("."), "test.toml")
        .unwrap()
        .lattice()
        .unwrap()
}

fn err(text: &str) -> String {
    match Aircraft::from_str(text, Path::new("tests/data"), "bad.toml") {
        Ok(a) => match a.lattice() {
            Ok(_) => panic!("accepted: {text}"),
            Err(e) => e.to_string(),
        },
        Err(e) => e.to_string(),
    }
}

/// A one-partition symmetric wing without [reference].
fn trapezoid(root: f64, taper: f64, semispan: f64, sweep_qc: f64, n: usize) -> String {
    format!(
        r#"
name = "trap"
[[wing]]
name = "w"
symmetric = true
apex = [0.0, 0.0, 0.0]
root_chord = {root}
chordwise_panels = 3
[[wing.partition]]
span = {semispan}
taper = {taper}
sweep = {sweep_qc}
spanwise_panels = {n}
"#
    )
}

/// Closed-form trapezoidal wing: S = b (cr + ct) / 2, MAC = 2/3 cr (1 + l + l^2)/(1 + l),
/// spanwise MAC station y = b/6 (1 + 2 l)/(1 + l), leading edge there at
/// y tan(Lambda_LE) with tan(Lambda_LE) = tan(Lambda_c/4) + (cr - ct) / (4 (b/2)).
#[test]
fn trapezoid_reference_matches_closed_form() {
    let (cr, l, half, sweep) = (2.0, 0.4, 3.0, 30.0_f64);
    let lat = build(&trapezoid(cr, l, half, sweep, 8));
    let r = &lat.reference;
    let b = 2.0 * half;
    let ct = l * cr;
    assert!((r.area - b * (cr + ct) / 2.0).abs() < 1e-12);
    assert!((r.span - b).abs() < 1e-12);
    let mac = 2.0 / 3.0 * cr * (1.0 + l + l * l) / (1.0 + l);
    assert!((r.chord - mac).abs() < 1e-12, "{} vs {mac}", r.chord);
    let ymac = b / 6.0 * (1.0 + 2.0 * l) / (1.0 + l);
    let tan_le = sweep.to_radians().tan() + (cr - ct) / (4.0 * half);
    let x = ymac * tan_le + mac / 4.0;
    assert!((r.point.x - x).abs() < 1e-12, "{} vs {x}", r.point.x);
    assert_eq!(r.point.y, 0.0);
    // panel areas add up to the planform area of a flat wing
    let sum: f64 = lat.panels.iter().map(|p| p.area()).sum();
    assert!((sum - r.area).abs() < 1e-12 * r.area);
}

#[test]
fn flat_wing_normals_up_and_corners_shared() {
    let lat = build(&std::fs::read_to_string("aircraft/rect_ar4.toml").unwrap());
    assert_eq!(lat.panels.len(), 2 * 4 * 12);
    assert_eq!(lat.strips.len(), 24);
    for p in &lat.panels {
        assert!((p.normal() - Vec3::z()).norm() < 1e-14);
    }
    // strips run left tip -> right tip, LE first
    for (j, s) in lat.strips.iter().enumerate() {
        let ps = &lat.panels[s.panels.clone()];
        assert_eq!(ps.len(), 4);
        for (i, p) in ps.iter().enumerate() {
            assert_eq!((p.strip, p.row), (j, i));
            assert!(p.corners[1].y > p.corners[0].y);
            if i > 0 {
                let q = &ps[i - 1];
                assert_eq!(p.corners[0], q.corners[3]);
                assert_eq!(p.corners[1], q.corners[2]);
            }
        }
        if j > 0 {
            let prev = &lat.strips[j - 1];
            for (a, b) in lat.panels[prev.panels.clone()].iter().zip(ps) {
                assert_eq!(bits(&a.corners[1]), bits(&b.corners[0]));
                assert_eq!(bits(&a.corners[2]), bits(&b.corners[3]));
            }
        }
    }
    // the root column is on the symmetry plane, +0.0 on both sides
    let root = &lat.panels[lat.strips[12].panels.start];
    assert_eq!(root.corners[0].y.to_bits(), 0.0f64.to_bits());
}

fn bits(v: &Vec3) -> [u64; 3] {
    [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
}

#[test]
fn unknown_key_names_key_and_line() {
    let text = trapezoid(1.0, 1.0, 2.0, 0.0, 4).replace("taper = 1", "tapper = 1");
    let e = err(&text);
    let line = text.lines().position(|l| l.starts_with("tapper")).unwrap() + 1;
    assert!(e.contains("tapper"), "{e}");
    assert!(e.contains(&format!("bad.toml:{line}")), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}
