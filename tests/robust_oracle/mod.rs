//! Oracles shared by the fuzz targets (`fuzz/fuzz_targets/*.rs`, which include this file
//! with `#[path]`) and by the normal tests that replay the fuzz corpora and run a short
//! deterministic random search (`tests/robust_parser.rs`).
//!
//! An oracle takes any input and panics only when the library breaks one of the promises
//! of issue 6: an aircraft or airfoil file either gives a usable result (finite,
//! non-degenerate, internally consistent) or a one-line error that names the file. The
//! library itself must never panic; a panic inside it shows up as a crash of the fuzz
//! target or a failing test, which is the point.

#![allow(dead_code)] // each includer uses a subset

use std::path::Path;
use uvlm::geometry::airfoil::camber_from_dat;
use uvlm::geometry::{Aircraft, Camber};
use uvlm::lattice::Lattice;

/// Label under which fuzzed aircraft text is parsed (every error must name it).
pub const LABEL: &str = "fuzz.toml";

/// Aircraft text -> aircraft -> lattice: a consistent lattice or a one-line error.
pub fn aircraft(text: &str, base_dir: &Path) {
    let ac = match Aircraft::from_str(text, base_dir, LABEL) {
        Ok(ac) => ac,
        Err(e) => return one_line_naming_file(&e.to_string()),
    };
    assert!(!ac.name().trim().is_empty());
    assert!(
        ac.speed().is_finite() && ac.speed() > 0.0,
        "speed {}",
        ac.speed()
    );
    match ac.lattice() {
        Ok(lat) => {
            lattice(&lat);
            assert_eq!(ac.control_names().len(), lat.controls.len());
            for (name, c) in ac.control_names().iter().zip(&lat.controls) {
                assert_eq!(name, &c.name);
            }
        }
        Err(e) => one_line_naming_file(&e.to_string()),
    }
}

/// The invariants the solver relies on (src/lattice.rs contract).
pub fn lattice(lat: &Lattice) {
    assert!(!lat.panels.is_empty(), "a lattice without panels");
    let r = &lat.reference;
    for v in [r.area, r.chord, r.span] {
        assert!(v.is_finite() && v > 0.0, "reference {r:?}");
    }
    assert!(r.point.iter().all(|v| v.is_finite()), "reference {r:?}");
    for (i, p) in lat.panels.iter().enumerate() {
        assert!(
            p.corners.iter().all(|c| c.iter().all(|v| v.is_finite())),
            "panel {i}: {:?}",
            p.corners
        );
        let a = p.area();
        assert!(a.is_finite() && a > 0.0, "panel {i} area {a}");
        assert!(p.normal().iter().all(|v| v.is_finite()), "panel {i} normal");
        assert!(p.strip < lat.strips.len());
        if let Some(h) = &p.hinge {
            assert!(h.control < lat.controls.len());
            assert!(
                (h.axis.norm() - 1.0).abs() < 1e-9,
                "hinge axis {:?}",
                h.axis
            );
            assert!(h.origin.iter().all(|v| v.is_finite()));
            assert!(h.gain == 1.0 || h.gain == -1.0);
        }
    }
    // strips tile the panels in order, LE first; wings tile the strips
    let mut next = 0;
    for (j, s) in lat.strips.iter().enumerate() {
        assert_eq!(s.panels.start, next, "strip {j}");
        assert!(s.panels.end > s.panels.start, "empty strip {j}");
        for (row, k) in s.panels.clone().enumerate() {
            assert_eq!(lat.panels[k].strip, j);
            assert_eq!(lat.panels[k].row, row);
        }
        assert!(s.wing < lat.wings.len());
        next = s.panels.end;
    }
    assert_eq!(next, lat.panels.len());
    let mut next = 0;
    for w in &lat.wings {
        assert_eq!(w.strips.start, next, "wing {}", w.name);
        next = w.strips.end;
    }
    assert_eq!(next, lat.strips.len());
}

/// Airfoil coordinate text -> camber line: finite, zero at both ends, a proper table.
pub fn dat(text: &str) {
    match camber_from_dat(text) {
        Ok(c) => {
            if let Camber::Table { x, z } = &c {
                assert_eq!(x.len(), z.len());
                assert_eq!(x.first(), Some(&0.0));
                assert_eq!(x.last(), Some(&1.0));
                assert!(x.windows(2).all(|w| w[1] > w[0]), "x not increasing: {x:?}");
                assert!(z.iter().all(|v| v.is_finite()), "{z:?}");
            }
            for i in 0..=64 {
                let xi = i as f64 / 64.0;
                assert!(c.z(xi).is_finite(), "z({xi}) of {c:?}");
            }
            assert_eq!(c.z(0.0), 0.0);
            assert!(c.z(1.0).abs() < 1e-12, "z(1) = {}", c.z(1.0));
        }
        Err(e) => {
            assert!(!e.trim().is_empty());
            assert_eq!(e.lines().count(), 1, "{e}");
        }
    }
}

fn one_line_naming_file(m: &str) {
    assert_eq!(m.lines().count(), 1, "not one line: {m}");
    assert!(m.contains(LABEL), "does not name the file: {m}");
}

/// A little reader of fuzz bytes: numbers for a structured input, zero once exhausted.
pub struct Bytes<'a>(pub &'a [u8]);

impl Bytes<'_> {
    pub fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((b, rest)) => {
                self.0 = rest;
                *b
            }
            None => 0,
        }
    }
    pub fn below(&mut self, n: usize) -> usize {
        let v = u16::from_le_bytes([self.u8(), self.u8()]) as usize;
        v % n.max(1)
    }
    pub fn f64_raw(&mut self) -> f64 {
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.u8();
        }
        f64::from_le_bytes(b)
    }
    /// A number biased to the edges of the valid ranges: special values, boundaries of
    /// the checks (0, 1, 85, 90 deg), tiny and huge magnitudes, plain values, or any bits.
    pub fn number(&mut self, typical: f64) -> f64 {
        const EDGES: [f64; 24] = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            1e-300,
            5e-324,
            1e-9,
            1e9,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            84.999_999,
            85.0,
            89.999_999,
            90.0,
            -90.0,
            180.0,
            0.999_999_999,
            1e-6,
            -89.9,
        ];
        // mostly plausible values (so that whole files get through to the builder),
        // sometimes an edge value or any bit pattern
        match self.u8() % 32 {
            0 => EDGES[self.below(EDGES.len())],
            1 => self.f64_raw(),
            2 => -typical * (0.25 + self.u8() as f64 / 64.0),
            _ => typical * (0.25 + self.u8() as f64 / 128.0),
        }
    }
    pub fn count(&mut self, typical: usize) -> usize {
        match self.u8() % 32 {
            0 => 0,
            1 => usize::MAX,
            2 => 10_001,
            3 => 1 << (self.u8() % 64),
            _ => 1 + self.below(2 * typical),
        }
    }
}

/// A TOML number: Rust's `{:?}` gives a form TOML reads back (`nan`, `inf`, `1e300`).
fn num(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{v:?}")
    }
}

/// A syntactically valid aircraft file whose values come from the fuzz bytes: the
/// structured counterpart of mutating text, to reach the checks and the lattice builder
/// with numbers at the edges of their ranges rather than with syntax errors.
pub fn structured_aircraft(b: &mut Bytes<'_>) -> String {
    const AIRFOILS: [&str; 7] = [
        "flat",
        "NACA0012",
        "NACA2412",
        "NACA9999",
        "sym0012.dat",
        "parabolic4.dat",
        "NACA9012",
    ];
    const SPACINGS: [&str; 3] = ["linear", "cosine", "halfsine"];
    let mut t = String::from("name = \"fz\"\n");
    if b.u8() & 1 == 0 {
        t += &format!("speed = {}\n", num(b.number(30.0)));
    }
    if b.u8() & 1 == 0 {
        t += &format!(
            "[reference]\narea = {}\nchord = {}\nspan = {}\npoint = [{}, {}, {}]\n",
            num(b.number(1.0)),
            num(b.number(1.0)),
            num(b.number(4.0)),
            num(b.number(1.0)),
            num(b.number(1.0)),
            num(b.number(1.0))
        );
    }
    for wi in 0..1 + b.below(3) {
        t += &format!(
            "[[wing]]\nname = \"w{wi}\"\nsymmetric = {}\napex = [{}, {}, {}]\nroot_chord = {}\nincidence = {}\nroot_airfoil = \"{}\"\nchordwise_panels = {}\nchordwise_spacing = \"{}\"\n",
            b.u8() & 1 == 0,
            num(b.number(2.0)),
            num(b.number(0.5)),
            num(b.number(0.5)),
            num(b.number(1.0)),
            num(b.number(10.0)),
            AIRFOILS[b.below(AIRFOILS.len())],
            b.count(4),
            SPACINGS[b.below(3)],
        );
        for _ in 0..1 + b.below(4) {
            t += &format!(
                "[[wing.partition]]\nspan = {}\ntaper = {}\nsweep = {}\ndihedral = {}\ntwist = {}\ntip_airfoil = \"{}\"\nspanwise_panels = {}\nspanwise_spacing = \"{}\"\n",
                num(b.number(2.0)),
                num(b.number(1.0)),
                num(b.number(30.0)),
                num(b.number(30.0)),
                num(b.number(20.0)),
                AIRFOILS[b.below(AIRFOILS.len())],
                b.count(6),
                SPACINGS[b.below(3)],
            );
            if b.u8().is_multiple_of(3) {
                t += &format!(
                    "[wing.partition.control]\nname = \"c{}\"\nchord_fraction = {}\nchordwise_panels = {}\nantisymmetric = {}\n",
                    b.below(3),
                    num(b.number(0.5)),
                    b.count(2),
                    b.u8() & 1 == 0,
                );
            }
        }
    }
    t
}
