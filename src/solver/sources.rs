//! The choice of sources of induced velocity: the indexed direct sum (the
//! reference), the vectorised field of the kernel, or the wake's treecodes.

use crate::kernel::{induced, Field, Segments};
use crate::maths::Vec3;
use crate::treecode::Forest;
use std::sync::Arc;

/// Induced-velocity sources in one of the two evaluations: the indexed direct sum
/// ([`induced`], the reference) or the vectorised [`Field`].
#[derive(Debug, Clone)]
pub enum Sources {
    Direct(Segments),
    Fast(Box<Field>),
    /// Segments without core in treecodes (the wake's blocks), evaluated with the
    /// opening angle given (shared: one forest serves two evaluations).
    Forest(Arc<Forest>, f64),
}

impl Sources {
    pub fn is_empty(&self) -> bool {
        match self {
            Sources::Direct(s) => s.is_empty(),
            Sources::Fast(f) => f.is_empty(),
            Sources::Forest(t, _) => t.is_empty(),
        }
    }

    /// Velocities induced at `points`, cores `k * eps` (a forest ignores `k`: it
    /// holds segments without core only).
    pub fn induced(&self, points: &[Vec3], k: f64) -> Vec<Vec3> {
        match self {
            Sources::Direct(s) => induced(points, s, k),
            Sources::Fast(f) => f.induced(points, k),
            Sources::Forest(t, theta) => t.induced_at_angle(points, *theta),
        }
    }
}

/// eps of Eq. 3.26 of the panel with corners `c`: max(panel span, panel chord).
pub fn eps_of(c: &[Vec3; 4]) -> f64 {
    let span = 0.5 * ((c[1] - c[0]).norm() + (c[2] - c[3]).norm());
    let chord = 0.5 * ((c[3] - c[0]).norm() + (c[2] - c[1]).norm());
    span.max(chord)
}

/// Default core factor of wake segments where they act on a lifting surface other
/// than the one that shed them ([`Surfaces`], [`Surfaces::encounter_core`] with
/// the core length k eps, eps the shedding surface's mean strip width,
/// [`Surfaces::eps`]). A vortex lattice's wake sheet passing
/// through another surface's collocation point is a singularity of the plain law
/// (Eq. 3.24): the loads jump as the sheet sweeps past. The thesis cores wake
/// segments for exactly this (3.3.6, the canard's wake on the wing, 5.2.2); AVL
/// cores the legs acting between surfaces with a length of the order of the strip
/// width. Chosen by measurement (docs/validation.md, wake-tail encounter).
pub const K_ENCOUNTER: f64 = 2.0;

/// The lifting surfaces as the rule of 3.3.6 for wake segments sees them: a wake
/// segment acts on the surface that shed it, and on the surfaces touching that
/// one, by the plain law and on the others with the encounter core. A surface is a
/// lattice wing (both halves of a symmetric wing being one), or the wings that
/// touch the same wings (a fin on a tailplane, touching each other and nothing
/// else, act alike and are one surface). Two wings touch when
/// a panel corner of one lies within 1e-6 reference spans of one of the other (a
/// fin on a tailplane, a winglet) or a strip's leading- or trailing-edge corner
/// lies that close to a strip side edge of the other (a wing root inclined against
/// a body's side edge, touching it at one point): their trailing legs meet at the
/// junction, where only their sum is physical (the loading runs on across it), so
/// a core on one of them alone would leave a spurious free vortex of the
/// junction's strength next to the other's panels (measured on AVL's sample
/// aircraft with a fin on its tailplane: CY_beta changed sign at 10 deg, far from
/// any wake crossing). Touching is a relation between two surfaces, not a
/// grouping: a wing on a fuselage that carries a tailplane touches the fuselage,
/// and its wake still meets the tailplane with the encounter core (grouped
/// transitively, the whole of AVL's `b737.avl` was one surface and its wing's wake
/// reached the tailplane by the plain law).
#[derive(Debug, Clone, PartialEq)]
pub struct Surfaces {
    /// Surface of each panel.
    pub of_panel: Vec<usize>,
    /// Surface of each strip.
    pub of_strip: Vec<usize>,
    /// Surface of each lattice wing.
    pub of_wing: Vec<usize>,
    /// Number of surfaces.
    pub count: usize,
    /// Whether surfaces t and u touch (`touch[t][u]`, symmetric, true on the
    /// diagonal): a wake segment shed by t acts on u by the plain law.
    pub touch: Vec<Vec<bool>>,
    /// The core length of each surface's wake where it acts on the others: the
    /// mean eps (Eq. 3.26) of its trailing-edge panels, which is its mean strip
    /// width unless these panels are longer than wide. One length for the whole
    /// sheet, as its strips' widths vary (a cosine spacing makes them 20 times
    /// narrower at the root and tip than in between): with the strips' own eps
    /// the narrow root strips passing a fin needed a factor k 2.5 times larger
    /// for the same continuity, and the wide ones then moved the tailplane's
    /// downwash far from the crossing (docs/validation.md).
    pub eps: Vec<f64>,
}

impl Surfaces {
    pub fn of(lattice: &crate::lattice::Lattice) -> Surfaces {
        let n = lattice.wings.len();
        let mut touch = vec![vec![false; n]; n];
        for (t, row) in touch.iter_mut().enumerate() {
            row[t] = true;
        }
        let mut join = |a: usize, b: usize| {
            touch[a][b] = true;
            touch[b][a] = true;
        };
        let tol = 1e-6 * lattice.reference.span;
        let mut seen: std::collections::HashMap<[i64; 3], Vec<usize>> = Default::default();
        for p in &lattice.panels {
            let wing = lattice.strips[p.strip].wing;
            for c in &p.corners {
                let cell = c.map(|x| (x / tol).round() as i64);
                let wings = seen.entry([cell.x, cell.y, cell.z]).or_default();
                if !wings.contains(&wing) {
                    wings.push(wing);
                }
            }
        }
        for wings in seen.values() {
            for (k, &a) in wings.iter().enumerate() {
                for &b in &wings[k + 1..] {
                    join(a, b);
                }
            }
        }
        // a strip's leading- or trailing-edge corner on another wing's strip side
        // edge (a wing root whose chord is inclined against a flat body's side edge
        // and meets it at one point only): the two wings' trailing legs meet there
        // per strip its wing and the corners of its first and last panel
        let ends: Vec<(usize, &[Vec3; 4], &[Vec3; 4])> = lattice
            .strips
            .iter()
            .map(|strip| {
                let first = &lattice.panels[strip.panels.start].corners;
                let last = &lattice.panels[strip.panels.end - 1].corners;
                (strip.wing, first, last)
            })
            .collect();
        let side_edges: Vec<(usize, Vec3, Vec3)> = ends
            .iter()
            .flat_map(|&(wing, f, l)| [(wing, f[0], l[3]), (wing, f[1], l[2])])
            .collect();
        for &(wing, f, l) in &ends {
            for c in [f[0], f[1], l[2], l[3]] {
                for (w, a, b) in side_edges.iter().filter(|e| e.0 != wing) {
                    if segment_distance(&c, a, b) <= tol {
                        join(wing, *w);
                    }
                }
            }
        }
        // wings that touch the same wings (each other among them) act alike: one
        // surface, numbered 0.. in order of their first wing (a fin on a tailplane
        // with nothing else: one surface, so one part of the wake to evaluate)
        let wings = touch;
        let mut first: Vec<usize> = Vec::new();
        let surface: Vec<usize> = (0..wings.len())
            .map(|w| match first.iter().position(|&f| wings[f] == wings[w]) {
                Some(t) => t,
                None => {
                    first.push(w);
                    first.len() - 1
                }
            })
            .collect();
        let count = first.len();
        let touch: Vec<Vec<bool>> = first
            .iter()
            .map(|&a| first.iter().map(|&b| wings[a][b]).collect())
            .collect();
        let of_strip: Vec<usize> = lattice.strips.iter().map(|s| surface[s.wing]).collect();
        let mut sum = vec![(0.0, 0usize); count];
        for (s, strip) in lattice.strips.iter().enumerate() {
            let c = &lattice.panels[strip.panels.end - 1].corners;
            let e = &mut sum[of_strip[s]];
            *e = (e.0 + eps_of(c), e.1 + 1);
        }
        Surfaces {
            of_panel: lattice.panels.iter().map(|p| of_strip[p.strip]).collect(),
            of_strip,
            of_wing: surface,
            count,
            touch,
            eps: sum.iter().map(|(e, n)| e / *n.max(&1) as f64).collect(),
        }
    }

    /// Surface of each load point ([`crate::solver::loads::load_points`]: three per
    /// panel).
    pub fn of_load_points(&self) -> Vec<usize> {
        self.of_panel.iter().flat_map(|&s| [s; 3]).collect()
    }

    /// The encounter core of 3.3.6 built from the law of Eq. 3.25: with
    /// `f(k)` the velocities of segments with cores k eps, 2 f(k) - f(2 k). The
    /// plain core scales a segment's velocity at distance h from its line by
    /// (h / (h + k eps))^2, so it changes the far field by 2 k eps / h (a wing's
    /// downwash on a tail a few strip widths away by tens of %); the combination
    /// cancels that first-order term: its factor is 1 - 6 (k eps / h)^2 + ... far
    /// away, and near the line it is 7/4 (h / k eps)^2, finite and zero on it,
    /// like a core of radius about k eps.
    pub fn encounter_core(k: f64, f: impl Fn(f64) -> Vec<Vec3>) -> Vec<Vec3> {
        let (a, b) = (f(k), f(2.0 * k));
        a.iter().zip(&b).map(|(a, b)| a * 2.0 - b).collect()
    }

    /// Whether a wake segment shed by surface `from` acts on surface `on` by the
    /// plain law (the same surface or one touching it, [`Surfaces::touch`]).
    pub fn plain(&self, from: usize, on: usize) -> bool {
        self.touch[from][on]
    }

    /// Whether some two surfaces do not touch: otherwise every wake segment acts
    /// everywhere by the plain law and the encounter core changes nothing.
    pub fn any_apart(&self) -> bool {
        self.touch.iter().any(|row| row.iter().any(|&t| !t))
    }

    /// Velocities at `points` (on the surfaces `on`) induced by segments shed by
    /// `surface`: `f(points, own)` evaluates them at the points of that surface
    /// and of those touching it (`own`: its own core rule) and at all others (its
    /// encounter core), each group in the order of `points`.
    pub fn split_induced(
        &self,
        points: &[Vec3],
        on: &[usize],
        surface: usize,
        f: impl Fn(&[Vec3], bool) -> Vec<Vec3>,
    ) -> Vec<Vec3> {
        let (own, other): (Vec<usize>, Vec<usize>) =
            (0..points.len()).partition(|&i| self.plain(surface, on[i]));
        let mut out = vec![Vec3::zeros(); points.len()];
        for (which, is_own) in [(own, true), (other, false)] {
            if which.is_empty() {
                continue;
            }
            let p: Vec<Vec3> = which.iter().map(|&i| points[i]).collect();
            for (i, v) in which.into_iter().zip(f(&p, is_own)) {
                out[i] = v;
            }
        }
        out
    }
}

/// Distance from `p` to the segment `a -> b`.
pub(crate) fn segment_distance(p: &Vec3, a: &Vec3, b: &Vec3) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}
