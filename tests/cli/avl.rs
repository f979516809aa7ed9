//! `uvlm import-avl`: the converted aircraft reproduces the AVL geometry.
//!
//! Reference: the section leading edges, chords and incidences of
//! tests/data/plane.avl, worked out by hand from the file (SCALE, then TRANSLATE,
//! ANGLE added to Ainc, YDUPLICATE mirroring about y = 0); the chords along x and the
//! incidences in the normals, as AVL models them.

use crate::support::{temp_dir, uvlm};
use std::path::{Path, PathBuf};
use uvlm::geometry::Aircraft;
use uvlm::lattice::Lattice;
use uvlm::Vec3;

fn import(avl: &Path, toml: &Path) -> std::process::Output {
    uvlm(&[
        std::ffi::OsStr::new("import-avl"),
        avl.as_os_str(),
        std::ffi::OsStr::new("--output"),
        toml.as_os_str(),
    ])
}

/// (leading edge, trailing edge) at every spanwise station of a lattice wing.
fn stations(lattice: &Lattice, wing: usize) -> Vec<(Vec3, Vec3)> {
    let mut out = Vec::new();
    for strip in &lattice.strips[lattice.wings[wing].strips.clone()] {
        let first = &lattice.panels[strip.panels.start].corners;
        let last = &lattice.panels[strip.panels.end - 1].corners;
        out.push((first[0], last[3]));
        out.push((first[1], last[2]));
    }
    out
}

#[test]
fn plane_sections_match_point_by_point() {
    let dir = temp_dir("plane");
    let toml = dir.join("plane.toml");
    let out = import(Path::new("tests/data/plane.avl"), &toml);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&toml).unwrap();
    let aircraft = Aircraft::from_str(&text, &dir, "plane.toml").unwrap();
    let lattice = uvlm::lattice::Lattice::from_aircraft(&aircraft).unwrap();
    assert_eq!(lattice.reference.area, 0.50);
    assert_eq!(lattice.reference.chord, 0.26);
    assert_eq!(lattice.reference.span, 2.0);
    assert_eq!(lattice.reference.point, Vec3::new(0.07, 0.0, 0.0));

    // (wing index, leading edge, chord) per AVL section; mirrored
    // sections of the duplicated surfaces are listed too.
    let cases: Vec<(usize, [f64; 3], f64)> = vec![
        (0, [0.0, 0.0, 0.0], 0.30),
        (0, [0.05, 0.4, 0.02], 0.25),
        (0, [0.05, -0.4, 0.02], 0.25),
        (0, [0.15, 1.0, 0.08], 0.15),
        (0, [0.15, -1.0, 0.08], 0.15),
        // Stab: SCALE 0.5, TRANSLATE (0.9, 0, 0.05), ANGLE -1
        (1, [0.9, 0.0, 0.05], 0.16),
        (1, [0.95, 0.3, 0.05], 0.10),
        (1, [0.95, -0.3, 0.05], 0.10),
        // Fin: TRANSLATE (0.95, 0, 0.05)
        (2, [0.95, 0.0, 0.05], 0.20),
        (2, [1.05, 0.0, 0.30], 0.12),
    ];
    assert_eq!(lattice.wings.len(), 3);
    for (wing, le, chord) in cases {
        let le = Vec3::from(le);
        let (got_le, got_te) = stations(&lattice, wing)
            .into_iter()
            .min_by(|a, b| (a.0 - le).norm().total_cmp(&(b.0 - le).norm()))
            .unwrap();
        assert!(
            (got_le - le).norm() < 1e-9,
            "wing {wing}: leading edge {got_le:?}, AVL {le:?}"
        );
        let c = got_te - got_le;
        assert!(
            (c.norm() - chord).abs() < 1e-9,
            "wing {wing} at {le:?}: chord {}, AVL {chord}",
            c.norm()
        );
        // the chord along x, as AVL's: the incidence turns the normals
        assert!(
            c.y.abs() < 1e-12 && c.z.abs() < 1e-12,
            "wing {wing} at {le:?}: chord {c:?} not along x"
        );
    }
    // the sections' incidences (root incidence plus the twists before), in the
    // normals
    let file: toml::Value = text.parse().unwrap();
    let wings = file["wing"].as_array().unwrap();
    let expected: [&[f64]; 3] = [&[2.0, 1.5, 0.0], &[-1.0, -1.0], &[0.0, 0.0]];
    for (w, want) in wings.iter().zip(expected) {
        assert_eq!(w["incidence_in_normals"].as_bool(), Some(true));
        let mut inc = vec![w["incidence"].as_float().unwrap()];
        for p in w["partition"].as_array().unwrap() {
            inc.push(inc[inc.len() - 1] + p["twist"].as_float().unwrap());
        }
        assert_eq!(inc.len(), want.len());
        for (a, b) in inc.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{inc:?} against {want:?}");
        }
    }

    // Controls: each AVL control over its section interval, with its chordwise panels.
    let count = |name: &str, gain: f64| {
        let k = lattice
            .controls
            .iter()
            .position(|c| c.name == name)
            .unwrap();
        lattice
            .panels
            .iter()
            .filter(|p| {
                p.hinge
                    .as_ref()
                    .is_some_and(|h| h.drives.iter().any(|d| d.control == k && d.gain == gain))
            })
            .count()
    };
    // flap: 6 spanwise x 2 chordwise (0.25 of 8) per half, symmetric
    assert_eq!((count("flap", 1.0), count("flap", -1.0)), (24, 0));
    // aileron: 10 x 2 per half, antisymmetric (SgnDup -1)
    assert_eq!((count("aileron", 1.0), count("aileron", -1.0)), (20, 20));
    // elevator: 6 x 1 (0.3 of 4) per half
    assert_eq!((count("elevator", 1.0), count("elevator", -1.0)), (12, 0));
    // rudder: 5 x 1, AVL's gain -1 kept
    assert_eq!((count("rudder", 1.0), count("rudder", -1.0)), (0, 5));
    // every strip has NCHORDWISE panels
    for s in &lattice.strips {
        let expected = [8, 4, 4][s.wing];
        assert_eq!(s.panels.len(), expected);
    }
    // AVL's sign: the hinge vector 0 0 0 runs along the hinge in section order, here
    // up the fin (+z), and a positive angle turns the rudder about it by the right-hand
    // rule: the trailing edge (aft, +x) moves to +y.
    let rudder = lattice
        .controls
        .iter()
        .position(|c| c.name == "rudder")
        .unwrap();
    let h = lattice
        .panels
        .iter()
        .find_map(|p| p.hinge.as_ref().filter(|h| h.drives[0].control == rudder))
        .unwrap();
    assert!(h.axis.z > 0.9, "{:?}", h.axis);
    assert!(h.axis.cross(&Vec3::x()).y > 0.9);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A BODY is not modelled: the import succeeds with a warning naming the body and
/// its line, and keeps every lifting surface.
#[test]
fn body_is_a_warning_and_the_surfaces_are_kept() {
    let dir = temp_dir("body");
    let avl = dir.join("body.avl");
    let text = std::fs::read_to_string("tests/data/plane.avl").unwrap()
        + "BODY\nFuselage\n12 1.0\nBFILE\nfuse.dat\n";
    std::fs::write(&avl, text).unwrap();
    let toml = dir.join("body.toml");
    let out = import(&avl, &toml);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr
            .lines()
            .any(|l| l.contains("BODY \"Fuselage\"") && l.contains("line 83")),
        "{stderr}"
    );
    let aircraft = Aircraft::from_file(&toml).unwrap();
    assert_eq!(Lattice::from_aircraft(&aircraft).unwrap().wings.len(), 3);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// AFILE names are relative to the AVL file; the converted file, written to another
/// folder, still finds the airfoil, and the lattice carries its camber (parabolic
/// arc of 4 %: z = 0.16 x (1 - x), 0.04 c at mid-chord).
#[test]
fn afile_airfoil_is_found_from_another_folder() {
    let dir = temp_dir("afile");
    let src = dir.join("avl");
    let out = dir.join("toml");
    std::fs::create_dir_all(&src).unwrap();
    std::fs::create_dir_all(&out).unwrap();
    std::fs::copy("tests/data/parabolic4.dat", src.join("parabolic4.dat")).unwrap();
    let avl = src.join("wing.avl");
    std::fs::write(
        &avl,
        "cambered wing\n0\n0 0 0\n4 1 4\n0.25 0 0\nSURFACE\nWing\n4 0.0 4 0.0\n\
         YDUPLICATE\n0\nSECTION\n0 0 0 1 0\nAFILE\nparabolic4.dat\n\
         SECTION\n0 2 0 1 0\nAFILE\nparabolic4.dat\n",
    )
    .unwrap();
    let toml = out.join("wing.toml");
    let o = import(&avl, &toml);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let aircraft = Aircraft::from_file(&toml).unwrap();
    assert_eq!(
        aircraft.resource_files(),
        vec![PathBuf::from("../avl/parabolic4.dat")]
    );
    let lattice = uvlm::lattice::Lattice::from_aircraft(&aircraft).unwrap();
    // mid-chord: the front corners of the third of four linear panels
    for strip in &lattice.strips {
        let mid = lattice.panels[strip.panels.start + 2].corners[0];
        assert!((mid.z - 0.04).abs() < 2e-3, "camber at mid-chord {}", mid.z);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
