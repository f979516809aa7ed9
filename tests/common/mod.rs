//! Test-only planar wing builder, used until the geometry (Aircraft::from_str) is
//! merged: a wing mirrored about y = 0 from (y, x_le, chord) stations, root first,
//! with linear chordwise panels and an optional symmetric trailing-edge flap.
#![allow(dead_code)]

use uvlm::lattice::{Control, Hinge, Lattice, Panel, Reference, Strip, Wing};
use uvlm::Vec3;

pub struct Flap {
    pub chord_fraction: f64,
    pub panels: usize,
    /// Spanwise extent |y| (must coincide with stations).
    pub y_in: f64,
    pub y_out: f64,
}

pub fn wing(
    half: &[(f64, f64, f64)],
    nx: usize,
    flap: Option<Flap>,
    reference: Reference,
) -> Lattice {
    // chordwise fractions
    let fractions: Vec<f64> = match &flap {
        None => (0..=nx).map(|r| r as f64 / nx as f64).collect(),
        Some(f) => {
            let main = nx - f.panels;
            let h = 1.0 - f.chord_fraction;
            let mut v: Vec<f64> = (0..=main)
                .map(|r| h * r as f64 / main.max(1) as f64)
                .collect();
            v.extend((1..=f.panels).map(|r| h + f.chord_fraction * r as f64 / f.panels as f64));
            v
        }
    };
    // full-span stations, left tip to right tip
    let mut st: Vec<(f64, f64, f64)> = half.iter().rev().map(|&(y, x, c)| (-y, x, c)).collect();
    st.extend(half.iter().skip(1).copied());
    let point = |k: usize, f: f64| {
        let (y, x, c) = st[k];
        Vec3::new(x + f * c, y, 0.0)
    };
    let hinge_pt = |y: f64| {
        let f = flap.as_ref().unwrap();
        let k = st
            .iter()
            .position(|s| s.0 == y)
            .expect("flap edge at a station");
        point(k, 1.0 - f.chord_fraction)
    };
    let mut panels = Vec::new();
    let mut strips = Vec::new();
    for k in 0..st.len() - 1 {
        let start = panels.len();
        let ymid = 0.5 * (st[k].0 + st[k + 1].0);
        for r in 0..nx {
            let corners = [
                point(k, fractions[r]),
                point(k + 1, fractions[r]),
                point(k + 1, fractions[r + 1]),
                point(k, fractions[r + 1]),
            ];
            let hinge = flap.as_ref().and_then(|f| {
                let in_flap = ymid.abs() > f.y_in && ymid.abs() < f.y_out && r >= nx - f.panels;
                in_flap.then(|| {
                    let (o, e) = if ymid > 0.0 {
                        (hinge_pt(f.y_in), hinge_pt(f.y_out))
                    } else {
                        (hinge_pt(-f.y_out), hinge_pt(-f.y_in))
                    };
                    Hinge {
                        control: 0,
                        origin: o,
                        axis: (e - o).normalize(),
                        gain: 1.0,
                    }
                })
            });
            panels.push(Panel {
                corners,
                strip: k,
                row: r,
                hinge,
            });
        }
        strips.push(Strip {
            panels: start..panels.len(),
            wing: 0,
        });
    }
    let n_strips = strips.len();
    Lattice {
        name: "test".into(),
        reference,
        panels,
        strips,
        wings: vec![Wing {
            name: "wing".into(),
            strips: 0..n_strips,
        }],
        controls: if flap.is_some() {
            vec![Control {
                name: "flap".into(),
            }]
        } else {
            vec![]
        },
    }
}

/// Stations y_k = s * f(k/n) of a straight tapered swept wing (LE sweep tangent
/// `tan_le`), root chord cr, tip chord ct.
pub fn trapezoid(
    semispan: f64,
    cr: f64,
    ct: f64,
    tan_le: f64,
    ny: usize,
    cosine: bool,
) -> Vec<(f64, f64, f64)> {
    (0..=ny)
        .map(|k| {
            let t = k as f64 / ny as f64;
            let eta = if cosine {
                (t * std::f64::consts::FRAC_PI_2).sin()
            } else {
                t
            };
            let y = semispan * eta;
            (y, y * tan_le, cr + (ct - cr) * eta)
        })
        .collect()
}

pub fn reference(area: f64, chord: f64, span: f64, point: [f64; 3]) -> Reference {
    Reference {
        area,
        chord,
        span,
        point: Vec3::from(point),
    }
}

pub fn level_flight(speed: f64, alpha: f64, n_controls: usize) -> uvlm::simulation::Inputs {
    let mut i = uvlm::simulation::Inputs::at_rest(n_controls);
    i.velocity = [speed * alpha.cos(), 0.0, speed * alpha.sin()];
    i
}
