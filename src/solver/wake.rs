//! The unsteady wake (thesis 3.3.5, Katz & Plotkin ch. 13): rows of vertices in the
//! air-mass frame (earth axes carried by the uniform wind, [`crate::unsteady`]),
//! row 0 attached to the back corners of the wing's trailing-edge rings, one row of
//! rings per time step; ring (k, s) spans rows k and k+1 behind strip s and keeps
//! the strength the trailing-edge ring had when it was shed (Kelvin, Eq. 2.29). Adjacent strips share their wake vertices where their
//! trailing-edge corners coincide (and move alike), so the sheet has no gaps.
//!
//! The attached row (the spanwise edges on vertex row 0) is not free wake: it lies
//! on the back segments of the wing's trailing-edge rings, and only the sum of the
//! two, G_TE(t_n) - G_TE(t_n+1), is physical (the vorticity shed in the step). So
//! it is kept out of the wake's segments ([`Wake::field`], [`Wake::segments`]) and
//! given apart ([`Wake::attached`]) to be evaluated by the rule of the wing segments
//! it cancels (3.3.6: no core at wing points, k_wing at wake points). With the wake
//! core k_wake on it instead, the cancellation breaks at the trailing edge whenever
//! k_wake > 0: the coincident wing segment acts on the collocation points with its
//! full strength, the wake one with a fraction (h / (h + k eps))^2, and a spurious
//! bound vortex of about G_TE sits just behind the trailing edge (measured on a
//! rectangular wing of aspect ratio 4: CL 58 % of the steady one at k_wake = 0.1,
//! 39 % at 0.5, before this split; tests/validation/unsteady.rs).
//!
//! The far end. A wake that stands for an infinite one (laid by a steady start, or
//! whose oldest rows were dropped at `max_wake_rows`) is *closed*: its oldest ring
//! row continues as straight trailing legs along the free stream
//! ([`Wake::closure`]), carrying that row's strengths, instead of ending in a free
//! spanwise vortex (the vortex sling of Tornado's steady wake). Only the wake of an
//! impulsive start that has dropped nothing ends in its spanwise segments: the
//! starting vortex, which is physical. A closed wake of uniform strength along the
//! free stream is, with the trailing-edge rings, the steady solver's horseshoe
//! system whatever its rows (3.3.5), so a steady start stays on the steady solution
//! whatever the steps and `max_wake_rows`.
//!
//! Coarsening ([`Wake::coarsen`], the fast evaluation only). The old wake is resolved
//! more coarsely the farther it is: two neighbouring ring rows that stand for the
//! same number w of shed rows and lie beyond `reach` w from the aircraft are merged
//! into one ring row of weight 2w (the vertex row between them dropped), whose
//! strength is the mean of theirs. That keeps the circulation: the dropped spanwise
//! vortex, of strength G(k+1) - G(k), goes half to the front and half to the back
//! edge of the merged ring, so the total vorticity and, for rows of equal length,
//! its first moment are those of the full wake, and a streamwise edge carries the
//! mean strength over twice the length (the same integral of G dl). A merged ring
//! is then at most `row / reach` of its distance long at every weight, so its
//! error relative to the full sheet's velocity stays the same as the wake grows
//! (the cost against the loads is measured in docs/performance.md).
//! `max_wake_rows` still counts shed rows (the wake keeps its length in time):
//! the oldest ring row is shortened by one shed row's share of its length per
//! step until it stands for one, then dropped ([`Wake::shed_rows`]); the number
//! of rings held ([`Wake::rings`], the FMU's `wake_panels`) is smaller.
//!
//! Multi-rate convection (the fast evaluation only). A vertex row between merged
//! ring rows lies beyond `reach` from the aircraft, where the induced velocity
//! changes slowly along its path; its induced velocity (Eq. 3.23 without the wind)
//! is evaluated every m steps, m the weight of its lighter neighbouring ring row,
//! and held in between ([`Wake::due_rows`], [`Wake::hold`]); the uniform wind
//! and the gust are added at every step. An unmerged vertex row farther than a
//! given distance from the aircraft is evaluated at least every second step
//! ([`Wake::rates`]; the distance and what it costs: `src/unsteady`). The rows of
//! one weight are staggered, one in m of them evaluated per step, so the cost per
//! step stays flat. What is held
//! is part of the state (serialised), so a restored state goes on bit-identically.

use crate::kernel::{Field, SegmentSet, Segments};
use crate::maths::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wake {
    /// Vertex indices (a, b) of each strip's trailing-edge corners.
    strip_vertices: Vec<[usize; 2]>,
    n_vertices: usize,
    /// eps (Eq. 3.26) of each strip's trailing-edge panel: core of its wake rings.
    eps: Vec<f64>,
    /// Vertex rows, air-mass frame, newest (attached) first.
    rows: VecDeque<Vec<Vec3>>,
    /// Ring strengths per ring row (between rows k and k+1) and strip.
    gamma: VecDeque<Vec<f64>>,
    /// Ring rows shed (or laid) so far: ring row k is number `shed - 1 - k`,
    /// which keys the blocks of [`Wake::blocks`] (0 in states saved before it).
    #[serde(default)]
    shed: u64,
    /// The oldest ring row continues as trailing legs ([`Wake::closure`]) instead
    /// of ending in its spanwise segments (module doc).
    #[serde(default)]
    closed: bool,
    /// Shed rows each ring row stands for (1 unless merged by [`Wake::coarsen`];
    /// empty in states saved before coarsening, where every weight is 1).
    #[serde(default)]
    weight: VecDeque<u32>,
    /// Per vertex row, the induced velocity the multi-rate convection holds
    /// between its evaluations ([`Wake::due_rows`]; None: evaluated every step).
    /// Empty in states saved before it, where nothing is held.
    #[serde(default)]
    held: VecDeque<Option<Held>>,
    /// Convection steps so far ([`Wake::hold`]): the phase of the rows' evaluations.
    #[serde(default)]
    clock: u64,
}

/// The induced velocity of a vertex row at its last evaluation, held by the
/// multi-rate convection ([`Wake::due_rows`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Held {
    /// Induced velocity of each vertex of the row.
    velocity: Vec<Vec3>,
    /// Steps it has been used for (1 after the step that evaluated it).
    age: u32,
}

/// Length of the closing trailing legs in multiples of the distance they start
/// from; they stand for semi-infinite ones: the part left out beyond a length L
/// changes the velocity a leg induces at distance h by the factor
/// 1 - h^2 / (2 L^2), at most 5e-9 for points within [`CLOSURE_LENGTH`]^-1 L.
pub const CLOSURE_LENGTH: f64 = 1e4;

/// Distance from `origin` of the nearest vertex of `row`.
fn nearest(row: &[Vec3], origin: &Vec3) -> f64 {
    row.iter()
        .map(|p| (p - origin).norm())
        .fold(f64::INFINITY, f64::min)
}

/// How often the multi-rate convection evaluates each vertex row this step
/// ([`Wake::rates`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Rates {
    /// No row slower than every `max`-th step (1: every row at every step).
    max: u32,
    /// Per vertex row, the rate its distance from the aircraft allows at least.
    floor: Vec<u32>,
}

impl Wake {
    /// An empty wake for strips whose trailing-edge corners `(a, b)` are given
    /// (aircraft axes, undeflected lattice, after [`crate::lattice::follow`]):
    /// strips share a wake vertex where these
    /// corners are bitwise equal ([`crate::lattice::shared_vertices`]; a shared
    /// vertex lies where [`Wake::vertex_row`] puts it, and the strips'
    /// trailing-edge rings reach it, [`crate::solver::influence::Rings::te_anchors`]).
    pub fn new(te: &[(Vec3, Vec3)], eps: Vec<f64>) -> Wake {
        let (strip_vertices, n_vertices) = crate::lattice::shared_vertices(te);
        Wake {
            strip_vertices,
            n_vertices,
            eps,
            rows: VecDeque::new(),
            gamma: VecDeque::new(),
            shed: 0,
            closed: false,
            weight: VecDeque::new(),
            held: VecDeque::new(),
            clock: 0,
        }
    }

    /// Checks a deserialised wake against `fresh`, the empty wake [`Wake::new`] gives
    /// for the same trailing edge: the same vertex sharing and cores, every vertex
    /// row and strength row of the right length and finite, one strength row between
    /// each two vertex rows, at most `max_rows` ring rows (0 = unlimited).
    pub fn check_like(&self, fresh: &Wake, max_rows: usize) -> Result<(), String> {
        if self.strip_vertices != fresh.strip_vertices
            || self.n_vertices != fresh.n_vertices
            || self.eps != fresh.eps
        {
            return Err("its layout is not that of this aircraft's trailing edge".into());
        }
        if self.rows.len() != self.gamma.len() + 1
            && !(self.rows.is_empty() && self.gamma.is_empty())
        {
            return Err(format!(
                "{} vertex rows for {} ring rows",
                self.rows.len(),
                self.gamma.len()
            ));
        }
        if !(self.weight.is_empty() || self.weight.len() == self.gamma.len())
            || self.weight.iter().any(|&w| w == 0)
        {
            return Err(format!(
                "{} row weights for {} ring rows",
                self.weight.len(),
                self.gamma.len()
            ));
        }
        self.check_held()?;
        if max_rows > 0 && self.shed_rows() > max_rows {
            return Err(format!(
                "{} shed rows, max_wake_rows is {max_rows}",
                self.shed_rows()
            ));
        }
        let n_strips = self.strip_vertices.len();
        if self.rows.iter().any(|r| {
            r.len() != self.n_vertices || !r.iter().all(|v| v.iter().all(|x| x.is_finite()))
        }) || self
            .gamma
            .iter()
            .any(|g| g.len() != n_strips || !g.iter().all(|x| x.is_finite()))
        {
            return Err("a row of the wrong length or with non-finite numbers".into());
        }
        Ok(())
    }

    /// Checks the held velocities ([`Wake::hold`]): none or one entry per vertex
    /// row, each a finite velocity per vertex.
    fn check_held(&self) -> Result<(), String> {
        let rows_ok = self.held.is_empty() || self.held.len() == self.rows.len();
        let each_ok = self.held.iter().flatten().all(|h| {
            h.velocity.len() == self.n_vertices
                && h.velocity.iter().all(|v| v.iter().all(|x| x.is_finite()))
        });
        if rows_ok && each_ok {
            Ok(())
        } else {
            Err(format!(
                "{} held convection velocity rows for {} vertex rows, or one of the wrong \
                 length or not finite",
                self.held.len(),
                self.rows.len()
            ))
        }
    }

    /// Number of wake rings.
    pub fn rings(&self) -> usize {
        self.gamma.len() * self.strip_vertices.len()
    }

    /// Number of ring rows.
    pub fn ring_rows(&self) -> usize {
        self.gamma.len()
    }

    /// Number of shed rows the ring rows stand for (more than [`Wake::ring_rows`]
    /// once old rows are merged, [`Wake::coarsen`]); what `max_wake_rows` limits.
    pub fn shed_rows(&self) -> usize {
        (0..self.gamma.len()).map(|k| self.weight(k) as usize).sum()
    }

    /// Shed rows ring row `k` stands for.
    pub fn weight(&self, k: usize) -> u32 {
        self.weight.get(k).copied().unwrap_or(1)
    }

    /// Gives every ring row its weight (a state saved before coarsening has none).
    fn fill_weights(&mut self) {
        if self.weight.len() != self.gamma.len() {
            self.weight = self.gamma.iter().map(|_| 1).collect();
        }
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// All vertices, row by row (air-mass frame).
    pub fn vertices(&self) -> Vec<Vec3> {
        self.rows.iter().flatten().copied().collect()
    }

    /// Vertex row `k` (air-mass frame).
    pub fn row(&self, k: usize) -> &[Vec3] {
        &self.rows[k]
    }

    /// Ring strengths of ring row `k`, per strip.
    pub fn strengths(&self, k: usize) -> &[f64] {
        &self.gamma[k]
    }

    /// Vertex indices `[a, b]` of each strip's trailing-edge corners (a vertex
    /// shared by neighbouring strips lies where [`Wake::vertex_row`] puts it).
    pub fn strip_vertices(&self) -> &[[usize; 2]] {
        &self.strip_vertices
    }

    /// Whether the oldest ring row continues as trailing legs (module doc).
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// One vertex row from the strips' trailing-edge corners `(a, b)` (or their
    /// velocities): [`crate::lattice::vertex_values`].
    pub fn vertex_row(&self, te: &[(Vec3, Vec3)]) -> Vec<Vec3> {
        crate::lattice::vertex_values(&self.strip_vertices, self.n_vertices, te)
    }

    /// Moves every vertex by `velocity * dt` (Eq. 3.23); `velocity` in
    /// [`Wake::vertices`] order.
    pub fn convect(&mut self, velocity: &[Vec3], dt: f64) {
        for (p, v) in self.rows.iter_mut().flatten().zip(velocity) {
            *p += v * dt;
        }
    }

    /// The evaluation rates of the multi-rate convection for this step: no row
    /// slower than every `max`-th step, and a row whose nearest vertex lies `far`
    /// or more from `origin` (air-mass frame, as the rows) at least every second
    /// step, merged or not (module doc).
    pub fn rates(&self, max: u32, origin: &Vec3, far: f64) -> Rates {
        let floor = self
            .rows
            .iter()
            .map(|row| if nearest(row, origin) >= far { 2 } else { 1 })
            .collect();
        Rates { max, floor }
    }

    /// Evaluation rate of vertex row `j`: every `m`-th step, `m` the weight of its
    /// lighter neighbouring ring row (1 for the attached row and every row next to
    /// an unmerged one), at least the row's floor of `rates` (2 far from the
    /// aircraft), up to their `max` (module doc: multi-rate convection).
    fn rate(&self, j: usize, rates: &Rates) -> u32 {
        if j == 0 {
            return 1;
        }
        let behind = if j < self.gamma.len() {
            self.weight(j)
        } else {
            u32::MAX
        };
        let floor = rates.floor.get(j).copied().unwrap_or(1);
        self.weight(j - 1)
            .min(behind)
            .max(floor)
            .min(rates.max)
            .max(1)
    }

    /// Which vertex rows get their induced velocity evaluated this step (the
    /// others are given the one held from their last evaluation by
    /// [`Wake::hold`]); `rates` of [`Wake::rates`] with `max` 1 evaluates every
    /// row. A row of rate m is due
    /// every m-th step, or when nothing is held for it or what is held is m steps
    /// old (its rate changed). Its phase is its shed number divided by m: the
    /// rows of one weight are spaced by it, so one in m of them is due each
    /// step and the cost per step stays flat.
    pub fn due_rows(&self, rates: &Rates) -> Vec<bool> {
        let mut older = 0u64;
        (0..self.rows.len())
            .map(|j| {
                if j > 0 {
                    older += u64::from(self.weight(j - 1));
                }
                let m = self.rate(j, rates);
                let held = self.held.get(j).and_then(Option::as_ref);
                let number = self.shed.saturating_sub(older);
                m == 1
                    || held.is_none_or(|h| h.age >= m)
                    || (self.clock + number / u64::from(m)).is_multiple_of(u64::from(m))
            })
            .collect()
    }

    /// The vertices of the rows `due` selects ([`Wake::due_rows`]), row by row.
    pub fn vertices_of(&self, due: &[bool]) -> Vec<Vec3> {
        self.rows
            .iter()
            .zip(due)
            .filter(|(_, d)| **d)
            .flat_map(|(r, _)| r.iter().copied())
            .collect()
    }

    /// The induced velocity of every vertex ([`Wake::vertices`] order) from
    /// `fresh`, those of the rows `due` selects ([`Wake::vertices_of`] order),
    /// and the velocities held for the others; keeps the fresh ones of the rows
    /// of rate above 1 for their next steps and ages the held ones; `rates` as
    /// given to [`Wake::due_rows`].
    pub fn hold(&mut self, due: &[bool], fresh: &[Vec3], rates: &Rates) -> Vec<Vec3> {
        let n = self.n_vertices;
        self.held.resize(self.rows.len(), None);
        let mut fresh = fresh.chunks(n);
        let mut out = Vec::with_capacity(self.rows.len() * n);
        for (j, &due) in due.iter().enumerate() {
            let m = self.rate(j, rates);
            if due {
                let v = fresh.next().expect("one fresh row per due row");
                out.extend_from_slice(v);
                self.held[j] = (m > 1).then(|| Held {
                    velocity: v.to_vec(),
                    age: 1,
                });
            } else {
                let h = self.held[j].as_mut().expect("a row not due holds one");
                out.extend_from_slice(&h.velocity);
                h.age += 1;
            }
        }
        self.clock += 1;
        out
    }

    /// Attaches a new vertex row 0; when a previous row exists, the new ring row
    /// between them gets `gamma_te` (the trailing-edge strengths of the last
    /// solution). A new ring row whose streamwise edges are all shorter than
    /// `min_length` is not shed: the newest ring row is stretched to the new row 0
    /// instead (it keeps its strengths; the vorticity shed meanwhile stays on the
    /// attached row until the next row is shed, so Kelvin's theorem holds all the
    /// same), so a tiny step does not leave a sliver of a row. Keeps at most
    /// `max_rows` shed rows (0 = unlimited): beyond them the oldest ring row is
    /// dropped, or, when it stands for several ([`Wake::coarsen`]), shortened by
    /// one shed row's share; either closes the wake. Returns whether a row was
    /// shed.
    pub fn shed(
        &mut self,
        row0: Vec<Vec3>,
        gamma_te: Vec<f64>,
        max_rows: usize,
        min_length: f64,
    ) -> bool {
        if let (Some(old), false) = (self.rows.front_mut(), self.gamma.is_empty()) {
            let longest = old
                .iter()
                .zip(&row0)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            if longest < min_length {
                *old = row0;
                return false;
            }
        }
        self.fill_weights();
        self.held.resize(self.rows.len(), None);
        if !self.rows.is_empty() {
            self.gamma.push_front(gamma_te);
            self.weight.push_front(1);
            self.shed += 1;
        }
        self.rows.push_front(row0);
        self.held.push_front(None);
        if max_rows > 0 {
            while self.shed_rows() > max_rows {
                let last = self.gamma.len() - 1;
                let w = self.weight[last];
                if w > 1 {
                    // the back vertex row moves forward by one shed row's share
                    let f = 1.0 / w as f64;
                    let (front, back) = (self.rows[last].clone(), &mut self.rows[last + 1]);
                    for (b, a) in back.iter_mut().zip(&front) {
                        *b -= (*b - a) * f;
                    }
                    self.weight[last] = w - 1;
                } else {
                    self.gamma.pop_back();
                    self.weight.pop_back();
                    self.rows.pop_back();
                    self.held.pop_back();
                }
                self.closed = true;
            }
        }
        true
    }

    /// Merges neighbouring ring rows of equal weight w (at most `max_weight` / 2)
    /// whose front vertex rows are all beyond `reach` w from `origin` into one of
    /// weight 2w with their mean strengths (module doc: the circulation is kept).
    /// The attached ring row 0 is never merged. Rows arrive one at a time, so at
    /// most one row per weight waits unmerged at its distance. Returns the number
    /// of merges.
    pub fn coarsen(&mut self, origin: &Vec3, reach: f64, max_weight: u32) -> usize {
        self.fill_weights();
        self.held.resize(self.rows.len(), None);
        let mut merges = 0;
        // passes until nothing merges (a laid wake coarsens at once)
        loop {
            let before = merges;
            let mut k = 1;
            while k + 1 < self.gamma.len() {
                let w = self.weight[k];
                if w == self.weight[k + 1]
                    && 2 * w <= max_weight
                    && nearest(&self.rows[k], origin) >= reach * w as f64
                {
                    let older = self.gamma.remove(k + 1).expect("k + 1 < len");
                    for (g, o) in self.gamma[k].iter_mut().zip(&older) {
                        *g = 0.5 * (*g + o);
                    }
                    self.weight.remove(k + 1);
                    self.weight[k] = 2 * w;
                    self.rows.remove(k + 1);
                    self.held.remove(k + 1);
                    merges += 1;
                }
                k += 1;
            }
            if merges == before {
                return merges;
            }
        }
    }

    /// Checks the internal consistency of a wake (e.g. one read from a saved
    /// state) for `n_strips` strips: index ranges, row sizes, finite numbers.
    pub fn check(&self, n_strips: usize) -> Result<(), String> {
        if self.strip_vertices.len() != n_strips || self.eps.len() != n_strips {
            return Err(format!(
                "the wake is laid out for {} strips, the lattice has {n_strips}",
                self.strip_vertices.len()
            ));
        }
        if self
            .strip_vertices
            .iter()
            .flatten()
            .any(|&v| v >= self.n_vertices)
        {
            return Err("a wake vertex index is out of range".into());
        }
        let rings_ok = if self.rows.is_empty() {
            self.gamma.is_empty()
        } else {
            self.gamma.len() + 1 == self.rows.len()
        };
        if !rings_ok {
            return Err(format!(
                "{} wake vertex rows for {} ring rows",
                self.rows.len(),
                self.gamma.len()
            ));
        }
        if self.rows.iter().any(|r| r.len() != self.n_vertices)
            || self.gamma.iter().any(|g| g.len() != n_strips)
            || !(self.weight.is_empty() || self.weight.len() == self.gamma.len())
        {
            return Err("a wake row has the wrong length".into());
        }
        self.check_held()?;
        let finite = self
            .rows
            .iter()
            .flatten()
            .all(|p| p.iter().all(|x| x.is_finite()))
            && self
                .gamma
                .iter()
                .flatten()
                .chain(&self.eps)
                .all(|x| x.is_finite());
        if !finite {
            return Err("the wake holds non-finite numbers".into());
        }
        Ok(())
    }

    /// Replaces the wake by `rows` with uniform strengths `gamma_te` per strip,
    /// closed (a steady wake: it stands for an infinite one).
    pub fn lay(&mut self, rows: Vec<Vec<Vec3>>, gamma_te: &[f64]) {
        self.gamma = (1..rows.len()).map(|_| gamma_te.to_vec()).collect();
        self.weight = self.gamma.iter().map(|_| 1).collect();
        self.rows = rows.into();
        self.held.clear();
        self.shed = self.gamma.len() as u64;
        self.closed = true;
    }

    /// Removes every row (an impulsive start begins without wake).
    pub fn clear(&mut self) {
        self.gamma.clear();
        self.weight.clear();
        self.rows.clear();
        self.held.clear();
        self.shed = 0;
        self.closed = false;
    }

    /// Corners `[a_k, b_k, b_k+1, a_k+1]` (air-mass frame) of the ring of ring row `k`
    /// behind strip `s` (also used to draw the wake, `vtk`).
    pub fn ring(&self, k: usize, s: usize) -> [Vec3; 4] {
        let [a, b] = self.strip_vertices[s];
        [
            self.rows[k][a],
            self.rows[k][b],
            self.rows[k + 1][b],
            self.rows[k + 1][a],
        ]
    }

    /// Adds ring `(k, s)` of strength `gamma` to `set`, without its front edge when
    /// it is on the attached row (k = 0, see the module doc) and without its back
    /// edge when it is the oldest row of a closed wake (it continues as the legs of
    /// [`Wake::closure`]).
    fn add_free_ring(&self, set: &mut SegmentSet, k: usize, s: usize, gamma: f64) {
        let c = self.ring(k, s);
        let open_back = self.closed && k + 1 == self.gamma.len();
        for e in (usize::from(k == 0)..4).filter(|&e| !(open_back && e == 2)) {
            set.add(c[e], c[(e + 1) % 4], gamma, self.eps[s]);
        }
    }

    /// The closing legs of strip `s`'s oldest ring with strength `gamma` and
    /// core length `eps`: from its back corners over `length` along the unit
    /// direction `d` (module doc).
    fn add_legs(
        &self,
        set: &mut SegmentSet,
        s: usize,
        gamma: f64,
        eps: f64,
        d: &Vec3,
        length: f64,
    ) {
        let c = self.ring(self.gamma.len() - 1, s);
        set.add(c[2], c[2] + d * length, gamma, eps);
        set.add(c[3] + d * length, c[3], gamma, eps);
    }

    /// Length of the closing legs seen from `origin` (e.g. the aircraft):
    /// [`CLOSURE_LENGTH`] times the distance of the wake's oldest row (at least the
    /// largest core length of the legs: the strips' own, or `eps` for all, as in
    /// [`Wake::of_strips`]), so that the part left out of a semi-infinite leg is
    /// negligible at every point nearer.
    fn legs_length(&self, origin: &Vec3, eps: Option<f64>) -> f64 {
        let far = self.rows.back().map_or(0.0, |r| {
            r.iter().map(|p| (p - origin).norm()).fold(0.0, f64::max)
        });
        let largest = self
            .eps
            .iter()
            .map(|&e| eps.unwrap_or(e))
            .fold(0.0, f64::max);
        CLOSURE_LENGTH * far.max(largest)
    }

    /// The closing trailing legs of a closed wake (empty otherwise): from each
    /// vertex of the oldest row along the unit free-stream direction `d` (earth
    /// frame), carrying the net strength of the oldest ring row there, as if that
    /// row went on to infinity (module doc). Their length is [`CLOSURE_LENGTH`]
    /// times the distance of that row from `origin`.
    pub fn closure(&self, d: &Vec3, origin: &Vec3) -> Segments {
        self.closure_of_strips(|_| true, None, d, origin)
    }

    /// [`Wake::closure`] of the part [`Wake::of_strips`] makes with the same
    /// `keep` and `eps`, without copying the wake: the same segments.
    pub fn closure_of_strips(
        &self,
        keep: impl Fn(usize) -> bool,
        eps: Option<f64>,
        d: &Vec3,
        origin: &Vec3,
    ) -> Segments {
        let mut set = SegmentSet::new();
        if self.closed && !self.gamma.is_empty() {
            let length = self.legs_length(origin, eps);
            let last = self.gamma.len() - 1;
            for s in 0..self.strip_vertices.len() {
                let gamma = if keep(s) { self.gamma[last][s] } else { 0.0 };
                let eps = eps.unwrap_or(self.eps[s]);
                self.add_legs(&mut set, s, gamma, eps, d, length);
            }
        }
        set.finish()
    }

    /// The rings of strip `s` with unit strength (for folding a uniform-strength
    /// wake into the influence matrix): its free segments with the closing legs
    /// of a closed wake (along `d`, as [`Wake::closure`] from `origin`), and its
    /// attached edge (evaluated by the wing's rule, see the module doc).
    pub fn strip_unit_segments(&self, s: usize, d: &Vec3, origin: &Vec3) -> (Segments, Segments) {
        let mut set = SegmentSet::new();
        for k in 0..self.gamma.len() {
            self.add_free_ring(&mut set, k, s, 1.0);
        }
        if self.closed && !self.gamma.is_empty() {
            let length = self.legs_length(origin, None);
            self.add_legs(&mut set, s, 1.0, self.eps[s], d, length);
        }
        let mut attached = SegmentSet::new();
        if !self.gamma.is_empty() {
            let c = self.ring(0, s);
            attached.add(c[0], c[1], 1.0, self.eps[s]);
        }
        (set.finish(), attached.finish())
    }

    /// All free wake segments with their strengths, shared edges merged (the
    /// attached row left out: [`Wake::attached`]).
    pub fn segments(&self) -> Segments {
        let mut set = SegmentSet::new();
        for (k, g) in self.gamma.iter().enumerate() {
            for (s, gs) in g.iter().enumerate() {
                self.add_free_ring(&mut set, k, s, *gs);
            }
        }
        set.finish()
    }

    /// The attached row: the spanwise edges of vertex row 0, a -> b, with the
    /// strengths of ring row 0 (the trailing-edge strengths of the last shed step).
    pub fn attached(&self) -> Segments {
        let mut set = SegmentSet::new();
        if let (Some(row), Some(g)) = (self.rows.front(), self.gamma.front()) {
            for (s, [a, b]) in self.strip_vertices.iter().enumerate() {
                set.add(row[*a], row[*b], g[s], self.eps[s]);
            }
        }
        set.finish()
    }

    /// The same segments as [`Wake::segments`] (net strengths of shared edges,
    /// larger core), built straight from the sheet's row/strip structure: on vertex
    /// row k >= 1 the spanwise edge of strip s carries G(k, s) - G(k-1, s) (row 0 is
    /// the attached row, left out); between rows k and k+1 the streamwise edge at a
    /// vertex carries the strengths of the strips whose side b it is minus those
    /// whose side a it is.
    pub fn field(&self) -> Field {
        self.field_of(0..self.gamma.len())
    }

    /// The segments of [`Wake::field`] that belong to the ring rows `rings`: their
    /// streamwise edges and the spanwise edges on their back vertex rows (the net
    /// edge between ring rows k - 1 and k belongs to k - 1, the newer one; a closed
    /// wake has none behind its oldest row), in the order of [`Wake::field`].
    fn field_of(&self, rings: std::ops::Range<usize>) -> Field {
        let n_rows = self.gamma.len();
        let mut out = Field::with_capacity((rings.len() + 1) * (self.eps.len() + self.n_vertices));
        if self.rows.is_empty() {
            return out;
        }
        let mut net = vec![0.0; self.n_vertices];
        let mut eps = vec![0.0f64; self.n_vertices];
        for k in rings.start..=rings.end {
            let row = &self.rows[k];
            if k > rings.start && !(self.closed && k == n_rows) {
                for (s, [a, b]) in self.strip_vertices.iter().enumerate() {
                    let here = if k < n_rows { self.gamma[k][s] } else { 0.0 };
                    let ahead = self.gamma[k - 1][s];
                    out.push(&row[*a], &row[*b], here - ahead, self.eps[s]);
                }
            }
            if k < rings.end {
                net.iter_mut().for_each(|g| *g = 0.0);
                eps.iter_mut().for_each(|e| *e = 0.0);
                for (s, [a, b]) in self.strip_vertices.iter().enumerate() {
                    let g = self.gamma[k][s];
                    net[*b] += g;
                    net[*a] -= g;
                    eps[*a] = eps[*a].max(self.eps[s]);
                    eps[*b] = eps[*b].max(self.eps[s]);
                }
                let next = &self.rows[k + 1];
                for v in 0..self.n_vertices {
                    out.push(&row[v], &next[v], net[v], eps[v]);
                }
            }
        }
        out
    }

    /// The part of the wake shed by the strips `keep` selects: the same sheet
    /// with the other strips' strengths zero, so that its segments
    /// ([`Wake::segments`], [`Wake::field`], [`Wake::blocks`], which drop
    /// zero-strength segments) are those of the selected strips; the parts of all
    /// surfaces together induce what the whole wake does (a streamwise edge shared
    /// by two surfaces is split between them), with the core length `eps` on
    /// every segment if given. For the encounter core of wake segments acting on
    /// another surface than their own (3.3.6).
    pub fn of_strips(&self, keep: impl Fn(usize) -> bool, eps: Option<f64>) -> Wake {
        let mut part = self.clone();
        if let Some(eps) = eps {
            part.eps.iter_mut().for_each(|e| *e = eps);
        }
        for g in part.gamma.iter_mut() {
            for (s, g) in g.iter_mut().enumerate() {
                if !keep(s) {
                    *g = 0.0;
                }
            }
        }
        part
    }

    /// [`Wake::field`] in blocks of `rows_per_block` ring rows (0: one block),
    /// keyed by the number of the block's rows since the first was shed (of a
    /// merged row, that of its oldest shed row), so a
    /// block keeps its key, and its segments while the wake does not move (a
    /// rigid wake, which stands still in the air-mass frame), as the wake ages:
    /// only the newest block (which takes the new row) and the oldest (whose last row is dropped at
    /// max_wake_rows) change from one step to the next. Together the blocks hold
    /// the segments of [`Wake::field`].
    pub fn blocks(&self, rows_per_block: usize) -> Vec<(u64, Field)> {
        let n = self.gamma.len();
        if rows_per_block == 0 || n == 0 {
            return vec![(0, self.field())];
        }
        let mut older = 0u64;
        let keys: Vec<u64> = (0..n)
            .map(|k| {
                older += u64::from(self.weight(k));
                self.shed.saturating_sub(older) / rows_per_block as u64
            })
            .collect();
        let key = |k: usize| keys[k];
        let mut out = Vec::new();
        let mut start = 0;
        while start < n {
            let end = (start..n).find(|&k| key(k) != key(start)).unwrap_or(n);
            out.push((key(start), self.field_of(start..end)));
            start = end;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wake of three strips (four vertices) behind a straight trailing edge,
    /// `rows` ring rows shed with strengths varying by row and strip, at most 12.
    fn wake(rows: usize) -> Wake {
        let te: Vec<(Vec3, Vec3)> = (0..3)
            .map(|s| {
                let y = |s: usize| 0.5 * s as f64;
                (Vec3::new(0.0, y(s), 0.0), Vec3::new(0.0, y(s + 1), 0.0))
            })
            .collect();
        let mut w = Wake::new(&te, vec![0.1; 3]);
        for n in 0..=rows {
            let row = te
                .iter()
                .map(|(a, _)| *a)
                .chain(std::iter::once(te[2].1))
                .collect();
            let g = (0..3).map(|s| 1.0 + 0.1 * (n + s) as f64).collect();
            w.shed(row, if n == 0 { Vec::new() } else { g }, 12, 0.0);
            // the wake moves back: rows keep their places, new rows arrive
            for (k, r) in w.rows.iter_mut().enumerate() {
                for p in r.iter_mut() {
                    p.x = k as f64 * 0.3;
                }
            }
        }
        w
    }

    #[test]
    fn blocks_hold_the_segments_of_the_field_in_its_order() {
        for rows in [0, 1, 7, 12, 20] {
            let w = wake(rows);
            let whole = w.field();
            for per_block in [0, 1, 5, 8] {
                let joined = w
                    .blocks(per_block)
                    .into_iter()
                    .fold(Field::default(), |f, (_, b)| f.chain(&b));
                assert!(
                    joined.same_bits(&whole),
                    "{rows} rows, blocks of {per_block}"
                );
            }
        }
    }

    #[test]
    fn only_the_newest_and_the_oldest_block_change_as_a_still_wake_ages() {
        let mut w = wake(20);
        let before = w.blocks(5);
        let row0 = w.rows[0].clone();
        w.shed(row0, vec![2.0, 2.5, 3.0], 12, 0.0);
        let after = w.blocks(5);
        let same = |(k, f): &(u64, Field)| before.iter().any(|(k2, f2)| k == k2 && f.same_bits(f2));
        let changed: Vec<usize> = (0..after.len()).filter(|&i| !same(&after[i])).collect();
        assert!(after.len() >= 3, "{}", after.len());
        assert_eq!(changed, vec![0, after.len() - 1]);
    }

    /// The closing legs of a part of the wake, made without copying it, are
    /// those of the copy (bitwise), with its strips' strengths and cores.
    #[test]
    fn closing_legs_of_strips_are_those_of_the_part() {
        let w = wake(20);
        assert!(w.is_closed());
        let (d, origin) = (Vec3::new(1.0, 0.0, 0.1).normalize(), Vec3::zeros());
        for eps in [None, Some(0.3)] {
            for keep in [|s: usize| s == 1, |s: usize| s != 1, |_| true] {
                let part = w.of_strips(keep, eps).closure(&d, &origin);
                assert_eq!(w.closure_of_strips(keep, eps, &d, &origin), part);
                assert!(!part.is_empty());
            }
        }
    }

    /// A closed wake of uniform strength laid along the free stream induces what
    /// the same sheet continued to 40 times its length does (reference: the
    /// longer sheet, whose own legs then matter 1600 times less): the legs stand
    /// for the rest of the sheet; dropping rows closes a wake too.
    #[test]
    fn closing_legs_continue_the_sheet() {
        let te: Vec<(Vec3, Vec3)> = (0..3)
            .map(|s| {
                let y = |s: usize| 0.5 * s as f64 - 0.75;
                (Vec3::new(0.0, y(s), 0.0), Vec3::new(0.0, y(s + 1), 0.0))
            })
            .collect();
        let d = Vec3::new(1.0, 0.0, 0.1).normalize();
        let laid = |n: usize| {
            let mut w = Wake::new(&te, vec![0.1; 3]);
            let row0: Vec<Vec3> = w.vertex_row(&te);
            let rows = (0..=n)
                .map(|k| row0.iter().map(|p| p + d * (0.2 * k as f64)).collect())
                .collect();
            w.lay(rows, &[1.0, 1.5, 1.2]);
            w
        };
        let velocity = |w: &Wake, p: &Vec3| {
            let at = [*p];
            crate::kernel::induced(&at, &w.segments(), 0.0)[0]
                + crate::kernel::induced(&at, &w.closure(&d, &Vec3::zeros()), 0.0)[0]
        };
        let (short, long) = (laid(10), laid(400));
        for p in [Vec3::new(-0.3, 0.1, 0.05), Vec3::new(0.5, 0.9, -0.2)] {
            let (a, b) = (velocity(&short, &p), velocity(&long, &p));
            assert!((a - b).norm() < 1e-9 * b.norm(), "{a:?} vs {b:?}");
        }
        assert!(!wake(10).is_closed() && wake(20).is_closed());
    }

    /// Coarsening keeps the circulation: the total strength of the spanwise
    /// vortices on the vertex rows (reference: the sum over the full wake's ring
    /// rows of G weighted by the shed rows each stands for is the same integral of
    /// G over the wake's age) and the shed rows counted by `max_wake_rows`; rows
    /// near the aircraft and the attached row stay as shed. Beyond the limit the
    /// oldest merged row is shortened by one shed row's share, not dropped whole.
    #[test]
    fn coarsening_keeps_the_circulation_and_the_shed_rows() {
        let mut w = wake(12);
        let integral = |w: &Wake| {
            (0..w.ring_rows())
                .map(|k| w.weight(k) as f64 * w.strengths(k).iter().sum::<f64>())
                .sum::<f64>()
        };
        let (before, rows0, length) = (integral(&w), w.ring_rows(), w.rows.back().unwrap()[0].x);
        // rows at x >= 1.0 w from the origin merge: k >= 4 at weight 1
        let merges = w.coarsen(&Vec3::new(0.0, 0.5, 0.0), 1.0, 4);
        assert!(merges >= 3, "{merges}");
        assert_eq!(w.shed_rows(), 12);
        assert_eq!(w.ring_rows(), rows0 - merges);
        assert!((integral(&w) - before).abs() < 1e-12 * before);
        assert_eq!((w.weight(0), w.weight(1), w.weight(2)), (1, 1, 1));
        assert!((0..w.ring_rows()).all(|k| w.weight(k) <= 4));
        assert_eq!(
            w.rows.back().unwrap()[0].x,
            length,
            "the wake keeps its length"
        );
        // the next row pushes the oldest out by one shed row
        let last = w.ring_rows() - 1;
        let (wl, front, back) = (w.weight(last), w.rows[last][0].x, length);
        assert!(wl > 1);
        let row0 = w.rows[0].clone();
        w.shed(row0, vec![2.0; 3], 12, 0.0);
        assert_eq!(w.shed_rows(), 12);
        assert_eq!(w.weight(w.ring_rows() - 1), wl - 1);
        let expected = back - (back - front) / wl as f64;
        assert!((w.rows.back().unwrap()[0].x - expected).abs() < 1e-12);
        // the structured field still holds the merged wake's segments
        let set = w.segments();
        let direct = crate::kernel::induced(&[Vec3::new(0.4, 0.3, 0.2)], &set, 0.0)[0];
        let field = w.field().induced(&[Vec3::new(0.4, 0.3, 0.2)], 0.0)[0];
        assert!((direct - field).norm() < 1e-12 * direct.norm());
    }

    /// Multi-rate convection: near rows are evaluated every step, a row between
    /// ring rows of weight w every w steps, an unmerged row beyond the distance
    /// of [`Wake::rates`] every 2 (what it is given never that many steps old;
    /// once more at the start, when nothing is held) and one in w of those at
    /// each step (reference: the rule of [`Wake::due_rows`]
    /// counted over 64 steps of a still wake); what is held is what was
    /// evaluated, and shedding and merging keep it with its row.
    #[test]
    fn far_rows_are_evaluated_at_their_rate_staggered() {
        // rows 0.3 apart along x: beyond 1.0 the rows from the fourth on
        let mut far = wake(12);
        let r = far.rates(16, &Vec3::zeros(), 1.0);
        let rates = evaluate_64_steps(&mut far, &r);
        assert!(rates[..4].iter().all(|&m| m == 1) && rates[4..].iter().all(|&m| m == 2));
        let mut w = wake(12);
        w.coarsen(&Vec3::new(0.0, 0.5, 0.0), 0.5, 8);
        let r = w.rates(16, &Vec3::zeros(), f64::INFINITY);
        let rates = evaluate_64_steps(&mut w, &r);
        assert!(rates[0] == 1 && rates.iter().any(|&m| m >= 4), "{rates:?}");
        // a new row and a merge keep the held velocities with their rows
        let held: Vec<_> = w.held.iter().cloned().collect();
        let row0 = w.rows[0].clone();
        w.shed(row0, vec![2.0; 3], 0, 0.0);
        assert_eq!(w.held.len(), w.rows.len());
        assert!(w.held[0].is_none() && w.held.iter().skip(1).eq(held.iter()));
        w.coarsen(&Vec3::new(0.0, 0.5, 0.0), 0.5, 8);
        assert_eq!(w.held.len(), w.rows.len());
        assert!(w.check(3).is_ok());
    }

    /// 64 steps of the still wake `w` at `rates`, checked: each row evaluated
    /// at its rate, the velocity given that of its last evaluation, rows of rate
    /// 2 staggered. Returns the rates.
    fn evaluate_64_steps(w: &mut Wake, r: &Rates) -> Vec<u32> {
        let rows = w.rows.len();
        let rates: Vec<u32> = (0..rows).map(|j| w.rate(j, r)).collect();
        let mut counts = vec![0u32; rows];
        let mut last = vec![0u32; rows];
        for step in 1..=64u32 {
            let due = w.due_rows(r);
            let fresh: Vec<Vec3> = due
                .iter()
                .enumerate()
                .filter(|(_, d)| **d)
                .flat_map(|(j, _)| vec![Vec3::new(j as f64, step as f64, 0.0); w.n_vertices])
                .collect();
            let v = w.hold(&due, &fresh, r);
            for j in 0..rows {
                if due[j] {
                    counts[j] += 1;
                    last[j] = step;
                }
                // the velocity given is that of the row's last evaluation
                assert_eq!(
                    v[j * w.n_vertices],
                    Vec3::new(j as f64, last[j] as f64, 0.0)
                );
                assert!(step - last[j] < rates[j], "row {j} held too long");
            }
            let weight2: usize = (1..rows).filter(|&j| rates[j] == 2 && due[j]).count();
            let of_weight2 = (1..rows).filter(|&j| rates[j] == 2).count();
            // after the first evaluation of each, which finds nothing held
            if step > 1 {
                assert!(
                    weight2 * 2 <= of_weight2 + 1,
                    "step {step}: {weight2} of {of_weight2}"
                );
            }
        }
        for j in 0..rows {
            let expected = 64 / rates[j];
            assert!(
                (expected..=expected + 1).contains(&counts[j]),
                "row {j} of rate {}: {} evaluations",
                rates[j],
                counts[j]
            );
        }
        rates
    }

    /// A row shorter than the minimum is not shed: the newest ring row is
    /// stretched to the new attached row and keeps its strengths.
    #[test]
    fn a_sliver_row_merges_into_the_newest() {
        let mut w = wake(5);
        let rows = w.ring_rows();
        let g0 = w.strengths(0).to_vec();
        let mut row0 = w.row(0).to_vec();
        row0.iter_mut().for_each(|p| p.x -= 1e-6);
        assert!(!w.shed(row0.clone(), vec![9.0; 3], 12, 1e-3));
        assert_eq!(
            (w.ring_rows(), w.row(0), w.strengths(0)),
            (rows, &row0[..], &g0[..])
        );
        row0.iter_mut().for_each(|p| p.x -= 0.1);
        assert!(w.shed(row0, vec![9.0; 3], 12, 1e-3));
        assert_eq!(w.ring_rows(), rows + 1);
    }
}
