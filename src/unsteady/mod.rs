//! The unsteady simulation (thesis 3.3): the API the FMU and the command line call.
//!
//! ```no_run
//! use uvlm::{Aircraft, Inputs, Lattice, Settings, Simulation};
//! let lattice = Lattice::from_aircraft(&Aircraft::from_file("aircraft/transport.toml".as_ref())?)?;
//! let n_controls = lattice.controls.len();
//! let mut sim = Simulation::new(lattice, Settings::default())?;
//! sim.set_inputs(&Inputs { velocity: [40.0, 0.0, 2.0], ..Inputs::at_rest(n_controls) })?;
//! let loads0 = sim.initialize()?; // valid outputs for the initial inputs
//! for _ in 0..10 {
//!     let loads = sim.step(0.01)?;
//! }
//! # Ok::<(), uvlm::Error>(())
//! ```

use crate::error::{Error, Result};
use crate::flight::{
    body_to_earth, uniform_wind, Air, FlightCondition, Gust, GustField, Placement,
};
use crate::flight::{check_finite, validate_positive, Inputs, Loads};
use crate::kernel::{Field, Segments};
use crate::lattice::validate_inputs;
use crate::lattice::{Lattice, TeVertices};
use crate::maths::Vec3;
use crate::solver::gmres;
use crate::solver::influence::{self, PointInfluence, Rings, Stretch};
use crate::solver::kinematics::{self, Deformation};
use crate::solver::loads::{self, PanelLoads};
use crate::solver::sources::{Sources, Surfaces, K_ENCOUNTER};
use crate::solver::wake::{Rates, Wake};
use crate::treecode::{Forest, Tree};
use nalgebra::{DMatrix, DVector, Dyn, Matrix3, LU};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

/// Solver settings (FMU parameters).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Free (force-free, Eq. 3.23) or rigid wake (convected with the wind only).
    pub free_wake: bool,
    /// Core factor k of wing segments (Eq. 3.25, core k eps with eps of Eq. 3.26),
    /// acts on wake motion only (wing points see wing segments without core, 3.3.6).
    pub k_wing: f64,
    /// Core factor k of wake segments (Eq. 3.25), acts on the surface that shed
    /// them and on the wake. The wake's attached row, which cancels the
    /// trailing-edge rings' back segments, follows the wing rule instead
    /// (src/solver/wake.rs module doc).
    pub k_wake: f64,
    /// Core factor k of wake segments where they act on a lifting surface other
    /// than the one that shed them (Eq. 3.25; a wing's wake crossing a tail), in
    /// the steady start and in the unsteady wake's inwash alike
    /// ([`crate::solver::sources::K_ENCOUNTER`]).
    #[serde(default = "default_k_encounter")]
    pub k_encounter: f64,
    /// Airspeed [m/s] below which the aircraft coasts instead of being solved
    /// ([`Simulation::coasting`]); flow from behind (u <= 0 relative to the air)
    /// coasts at any speed. 0: only below [`crate::flight::MIN_AIRSPEED`].
    #[serde(default)]
    pub min_airspeed: f64,
    /// K of Eq. 3.7: trailing-edge ring length = K V dt.
    pub te_factor: f64,
    /// Air density [kg/m^3]; 0: the standard atmosphere's at the altitude input.
    pub rho: f64,
    /// Prandtl-Glauert-Goethert correction at the flight's Mach number
    /// ([`Stretch`]), quasi-steady: the lattice is stretched for the Mach number
    /// of the moment and re-stretched when 1/beta has moved by more than
    /// [`STRETCH_TOLERANCE`].
    #[serde(default = "default_compressibility")]
    pub compressibility: bool,
    /// A fixed Mach number for the correction and the `mach` output (the command
    /// line's `--mach`); None: the airspeed over the speed of sound at the altitude.
    #[serde(default)]
    pub mach: Option<f64>,
    /// Oldest wake rows beyond this count are dropped; 0 = unlimited.
    pub max_wake_rows: usize,
    /// Start from the converged steady wake of the initial inputs (true) or
    /// impulsively with no wake (false, the thesis cases).
    pub steady_start: bool,
    /// Longest wake row [m] a step may shed: a step whose row (airspeed times dt)
    /// would be longer is divided into equal sub-steps that each shed one row
    /// (0 disables). Also the row length of the wake a steady start lays.
    #[serde(default = "default_max_row_length")]
    pub max_row_length: f64,
    /// The discrete gust frozen in the air mass ([`crate::flight::gust`]; none by
    /// default): every collocation and load point sees it where it is at each
    /// solve, and so do the free wake's vertices; a rigid wake convects with the
    /// uniform wind only (linear theory's frozen wake).
    #[serde(default)]
    pub gust: Gust,
}

/// Default of [`Settings::max_row_length`]: every example aircraft (at most 40 m/s)
/// sheds one row per 0.01 s step, the FMU's default communication step, with a
/// quarter to spare; longer rows are cut.
pub const DEFAULT_MAX_ROW_LENGTH: f64 = 0.5;

fn default_max_row_length() -> f64 {
    DEFAULT_MAX_ROW_LENGTH
}

/// The FMU's default communication step [s]: a steady start lays its wake in the
/// rows such steps shed ([`Simulation::initialize`]).
pub const NOMINAL_STEP: f64 = 0.01;

/// Most sub-steps one step may be divided into ([`Settings::max_row_length`]):
/// 10 s at 50 m/s in rows of 0.5 m. Each costs a step, so far beyond this a call
/// would take minutes (a master passing an airspeed of 1e6 m/s); it is refused
/// with a message instead.
pub const MAX_SUB_STEPS: usize = 1000;

/// A step sheds no row shorter than this many reference chords: the row merges
/// into the next one ([`Wake::shed`]). Event-locating masters take steps of
/// microseconds; a row of V dt = 1e-5 c beside rows of 0.1 c is a pair of nearly
/// coincident spanwise vortices that a free wake without core cannot resolve (a
/// steady start followed by such a step used to blow the free wake up).
pub const MIN_ROW_CHORDS: f64 = 0.01;

impl Default for Settings {
    fn default() -> Self {
        Settings {
            free_wake: true,
            k_wing: 0.1,
            k_wake: 0.0,
            k_encounter: K_ENCOUNTER,
            min_airspeed: 0.0,
            te_factor: 0.25,
            rho: 0.0,
            compressibility: true,
            mach: None,
            max_wake_rows: 100,
            steady_start: true,
            max_row_length: DEFAULT_MAX_ROW_LENGTH,
            gust: Gust::default(),
        }
    }
}

fn default_k_encounter() -> f64 {
    K_ENCOUNTER
}

fn default_compressibility() -> bool {
    true
}

/// Relative change of the compressibility stretch 1/beta after which the lattice is
/// re-stretched. The loads depend on the stretch at most like 1/beta (the
/// two-dimensional limit; a finite wing's lift slope less, by Helmbold's formula),
/// so a stretch this far from the Mach number of the moment costs at most this
/// fraction of the loads (1e-4 of 1/beta is a Mach change of 1.5e-4 at Mach 0.5).
pub const STRETCH_TOLERANCE: f64 = 1e-4;

/// Checks that a deformation gives one finite displacement and velocity per panel.
fn check_deformation(lattice: &Lattice, d: &Deformation) -> Result<()> {
    let n = lattice.panels.len();
    if d.displacement.len() != n || d.velocity.len() != n {
        return Err(Error::Value(format!(
            "the deformation gives {} displacements and {} velocities for {n} panels",
            d.displacement.len(),
            d.velocity.len()
        )));
    }
    if d.displacement
        .iter()
        .chain(&d.velocity)
        .flatten()
        .any(|v| !v.iter().all(|x| x.is_finite()))
    {
        return Err(Error::Value("the deformation is not finite".into()));
    }
    Ok(())
}

/// The whole state of one unsteady simulation: a plain value (Clone, serde), no
/// global state, so an FMU instance can save, restore and serialise it.
///
/// Time stepping (thesis 3.3, Katz & Plotkin ch. 13), `step(dt)`:
/// 1. convect the wake vertices with the velocity at t_n (free wake: wing-induced
///    with core k_wing eps, wake-induced with k_wake eps, plus the uniform wind and
///    the discrete gust where each vertex is; rigid wake: the uniform wind only;
///    Eq. 3.23; in the fast evaluation the induced part of the merged far rows is
///    evaluated every few steps, of the rows beyond a span every second step, and
///    held in between, [`CONVECTION_MAX_RATE`], [`CONVECTION_SLOW_SPANS`]);
///    the air mass, and the gust frozen in it, drifts with `wind_n/e/d`;
/// 2. move the aircraft, R0 += (A_V V - w) dt (Eq. 3.8, 3.9, w the uniform wind:
///    positions are held in the air-mass frame, below), attitude from the inputs;
/// 3. attach a new wake row at the trailing-edge rings' back corners; the new ring
///    row carries the trailing-edge strengths of t_n (Kelvin); drop rows beyond
///    `max_wake_rows`;
/// 4. solve at t_{n+1} with the wake inwash, rates, control-surface rotation,
///    deformation velocities, turbulence and the discrete gust at each collocation
///    point's position in the right-hand side (Eq. 3.10, 3.11, 3.14);
/// 5. loads with the dSigma/dt term (Eq. 3.17, 3.18).
///
/// Positions (the aircraft's placement, the wake) are held in the air-mass frame:
/// earth axes whose origin the uniform wind (`wind_n/e/d` and the turbulence
/// velocity) carries along from the earth frame's at `initialize`; the earth-frame
/// position is the held one plus [`Simulation::air_frame_origin`]. The physics does
/// not depend on the frame (Galilean invariance: the wind enters the kinematics as
/// the air's velocity relative to the aircraft); the frame is chosen so that a rigid
/// wake, which the uniform wind carries, stands still in it in any such wind,
/// turbulence included, and keeps its treecodes from step to step ([`Wake::blocks`]).
///
/// The trailing-edge ring of each step reaches K v dt behind the trailing edge
/// (Eq. 3.7), v the kinematic air velocity at each trailing-edge vertex (the air
/// relative to the vertex: free stream, rotation, control-surface and deformation
/// motion, local wind; no induced velocity, so the system stays linear), so the
/// newest shed vortex lies along the local flow (Katz & Plotkin ch. 13) and its
/// length follows the step. The trailing-edge rings are thus a function of the
/// step: the influence matrix, its LU factorisation and the wing's influence at
/// the load points are kept ([`Cache`]); when the trailing-edge rings or the
/// control surfaces move, only the matrix columns of the rings that moved (one per
/// strip for a new trailing-edge ring: a low-rank change) and the rows of the
/// points that moved are recomputed, and the system is solved by GMRES
/// preconditioned with the LU of the last factored geometry (refactored when the
/// iteration stalls); a deformation changes every panel and rebuilds everything.
/// With constant inputs and steps the rings stay bitwise the same and the LU is
/// used directly. The caches are not serialised: they are a function of the state
/// and rebuilt, bit-identically, on the next step.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Simulation {
    lattice: Lattice,
    settings: Settings,
    inputs: Inputs,
    deformation: Option<Deformation>,
    /// Set by `initialize`.
    started: bool,
    time: f64,
    placement: Placement,
    /// The compressibility stretch of the rings (set by `initialize`, moved with
    /// the Mach number, [`STRETCH_TOLERANCE`]).
    #[serde(default)]
    stretch: Stretch,
    /// The discrete gust placed by `initialize` ([`Gust::field`]), if any.
    #[serde(default)]
    gust_field: Option<GustField>,
    /// How far the air mass, and the gust frozen in it, has drifted with
    /// `wind_n/e/d` since `initialize` [m, earth axes].
    #[serde(default)]
    air_drift: Vec3,
    /// The earth-frame position of the air-mass frame's origin, in which positions
    /// are held (struct doc): how far the uniform wind, turbulence included, has
    /// carried the air since `initialize` [m]. (A state saved without it held its
    /// positions in the earth frame, which is the air-mass frame with its origin
    /// there at that moment.)
    #[serde(default)]
    air_frame_origin: Vec3,
    /// Trailing-edge ring extension (G) of each strip's corners `[a, b]`, K v dt
    /// of the last step (empty: closed at the trailing edge, before the first step).
    #[serde(default)]
    te_offsets: Vec<[Vec3; 2]>,
    /// Rings of the current geometry and what they were built with.
    rings: Option<Rings>,
    ring_deflections: Vec<f64>,
    /// Geometry of the LU factorisation in [`Cache`]: the undeformed rings for these
    /// deflections and `lu_te_offsets`, or, when None, the current rings.
    #[serde(default)]
    lu_deflections: Option<Vec<f64>>,
    #[serde(default)]
    lu_te_offsets: Vec<[Vec3; 2]>,
    #[serde(skip)]
    cache: Option<Cache>,
    /// The wake treecodes of the last step's inwash, built on the wake as it still
    /// is: the next step's convection evaluates them with its own opening angle
    /// (the moments do not depend on the angle) instead of building a second
    /// forest of the same segments. Dropped whenever the wake changes; not
    /// serialised.
    #[serde(skip)]
    wake_forest: Option<Arc<Forest>>,
    /// The trees of the wake's blocks of rows ([`Wake::blocks`]) by key, with the
    /// segments each was built from: a block whose segments are bitwise the same
    /// next time keeps its tree (a rigid wake, which stands still in the air-mass
    /// frame in any uniform wind), so every tree is a function of its segments
    /// alone and the results do not depend on this cache. Not serialised.
    #[serde(skip)]
    wake_blocks: Vec<(BlockKey, Arc<Field>, Arc<Tree>)>,
    /// What depends on the lattice alone ([`LatticeParts`]), made once; not
    /// serialised (a function of the lattice).
    #[serde(skip)]
    parts: OnceLock<Arc<LatticeParts>>,
    gamma: Vec<f64>,
    sigma: Vec<f64>,
    /// Deflections of the last solve (for d delta/dt).
    deflections: Vec<f64>,
    wake: Wake,
    loads: Loads,
    delta_cp: Vec<f64>,
    /// Set while the aircraft coasts ([`Simulation::coasting`]): the loads of the
    /// last solution the faded loads are scaled from (None if there was none).
    #[serde(default)]
    coast: Option<Option<Loads>>,
    #[serde(skip)]
    timings: StepTimings,
    #[serde(skip)]
    evaluation: Evaluation,
    /// Warnings of the solves since the last [`Simulation::take_warnings`]
    /// (altitude outside the standard atmosphere, high Mach number).
    #[serde(skip)]
    warnings: Vec<String>,
    /// Every warning given so far, without its numbers: a warning is given once,
    /// not at every step while the flight stays where it applies.
    #[serde(skip)]
    warned: Vec<String>,
    /// The influences of the first step's rings after a start, made at the start
    /// ([`FirstStep`]). Not serialised: a cache (without it the first step
    /// computes the same, bit for bit).
    #[serde(skip)]
    first_step: Option<Arc<FirstStep>>,
}

/// The rings of the first step after a start (closed at the trailing edge) with
/// the trailing-edge offsets of a step of [`NOMINAL_STEP`] at the start's inputs,
/// and their influence matrix, its LU factorisation and the wing's influence at
/// the load points. The first step always factors its rings anew
/// ([`Simulation::solve_gamma`]: the start's rings differ from every later step's
/// by the trailing-edge rings) and builds the load points' influence for them;
/// made at the start, they are taken from here when the step's rings are these,
/// so the first step costs what the others do (docs/performance.md).
#[derive(Debug)]
struct FirstStep {
    rings: Rings,
    deflections: Vec<f64>,
    te_offsets: Vec<[Vec3; 2]>,
    matrix: DMatrix<f64>,
    lu: Arc<LU<f64, Dyn, Dyn>>,
    loads: Arc<PointInfluence>,
}

/// What the steps need that depends on the lattice alone, made once per
/// simulation instead of at every step or ring rebuild.
#[derive(Debug)]
struct LatticeParts {
    /// The lifting surfaces (encounter core, 3.3.6).
    surfaces: Surfaces,
    /// How the strips' wakes join ([`Lattice::te_vertices`]).
    te_vertices: TeVertices,
    /// The side legs the loads leave out or core ([`influence::SideLinks`]).
    side_links: Arc<influence::SideLinks>,
}

/// What the solver keeps between steps (not part of the state: a function of it,
/// rebuilt bit-identically after a deserialisation or a failed step). The parts
/// that are only ever replaced, not changed, are shared between clones of a
/// simulation (an FMU state copy costs the matrix, 2 MB on the transport, not the
/// 14 MB of the LU and the load-point influence).
#[derive(Debug, Clone)]
struct Cache {
    /// The rings the matrix is of (compared with the current rings to find what
    /// moved).
    rings: Rings,
    /// Influence matrix of `rings` (Eq. 3.12).
    matrix: DMatrix<f64>,
    /// LU factorisation of the influence matrix of the reference geometry, the one
    /// `Simulation::lu_deflections` names.
    lu: Arc<LU<f64, Dyn, Dyn>>,
    /// Wing-induced velocity per unit ring strength at the load points of the
    /// reference geometry: fast evaluation, undeformed reference; built on demand.
    loads: Option<Arc<PointInfluence>>,
}

/// Relative residual to which GMRES solves the influence system after a control
/// move (Eq. 3.13; the direct LU solve reaches about 1e-15).
const GMRES_TOLERANCE: f64 = 1e-13;

/// Iterations after which GMRES gives up and the matrix of the current geometry is
/// factored instead.
const GMRES_MAX_ITERATIONS: usize = 20;

/// A solve that took more GMRES iterations than this (each a matrix-vector product
/// and an LU solve) refactors the matrix of the current geometry for the next
/// steps: the preconditioner has become too far from the geometry. Measured on the
/// transport (starting from the last strengths): 2 iterations for a 1e-7 rad move
/// of every control, 4-5 while they oscillate by 2-4 deg about the factored
/// geometry, 8 after an aileron jump of 20 deg and 7-8 while it is held there.
const GMRES_REFACTOR_ITERATIONS: usize = 6;

/// Relative change of the trailing-edge rings' extension K v dt (Eq. 3.7) below
/// which a step keeps the rings it has ([`within_rounding`]). A master that forms
/// its step sizes as differences of its clock's times (libcosim: integer
/// nanoseconds) passes steps that differ from the nominal one in their last bits
/// (up to 1.5e-9 of a 0.01 s step at t = 1e5 s); new extensions would rebuild the
/// rings every step and send every trailing-edge ring through the moved-ring
/// updates of the matrix, GMRES and the loads (a fifth of the transport's doStep)
/// for a geometry change of rounding size. Kept, the extension is off by at most
/// 1e-8 of itself (4e-9 m on the transport), nothing against the 1e-4 of the
/// loads a numerical shortcut may cost; a change beyond it (a new airspeed, rate
/// or step size) rebuilds as before.
const TE_OFFSET_ROUNDING: f64 = 1e-8;

/// Whether the trailing-edge offsets `new` are those of `kept` but for
/// [`TE_OFFSET_ROUNDING`] (per vertex, relative to the kept offset).
fn within_rounding(new: &[[Vec3; 2]], kept: &[[Vec3; 2]]) -> bool {
    new.len() == kept.len()
        && new
            .iter()
            .flatten()
            .zip(kept.iter().flatten())
            .all(|(a, b)| (a - b).norm() <= TE_OFFSET_ROUNDING * b.norm())
}

/// How induced velocities are summed: `Fast` (the default) or `Direct`, the
/// straightforward sum over every segment kept as the reference the fast path is
/// checked against (tests, `make bench`). Not part of the state.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Evaluation {
    /// Vectorised sums and treecodes, within a stated budget of the direct sum.
    #[default]
    Fast,
    /// The straightforward sum over every segment.
    Direct,
}

/// Wall-clock time spent in the parts of [`Simulation::step`] since the simulation
/// was built or [`Simulation::reset_timings`] was called (the `make bench` cost
/// breakdown; not part of the state).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepTimings {
    /// Rings, influence matrix, the wing's influence at the load points (both built
    /// once, updated where control surfaces move) and the LU factorisation.
    pub influence: Duration,
    /// Right-hand side (without the wake inwash), the triangular solves or, after a
    /// control move, the GMRES iterations (with a refactorisation if they stall).
    pub solve: Duration,
    /// Velocity the wake induces at the collocation and load points.
    pub wake_inwash: Duration,
    /// Wake vertex velocities, convection and shedding.
    pub wake_convection: Duration,
    /// Wing-induced velocity at the load points (a matrix-vector product in the
    /// fast evaluation) and the load sums.
    pub loads: Duration,
    /// Number of steps timed.
    pub steps: usize,
}

/// A cached wake tree: the block's key ([`Wake::blocks`]), the surface whose part of
/// the wake it holds ([`Wake::of_strips`]; None: the whole wake) and whether it
/// carries the encounter core (1, [`Tree::with_encounter_core`], made as the
/// plain tree's [`Tree::encounter_twin`]) or none (0).
type BlockKey = (u64, Option<usize>, u8);

/// The wake's inwash sources: the whole wake with one core, or per shedding
/// surface the sources seen from its own points and those seen from the other
/// surfaces' with the encounter core (3.3.6, [`Surfaces::encounter_core`]; the
/// treecodes are built with it, [`Tree::with_encounter_core`]).
enum Inwash {
    Whole(Sources),
    BySurface(Vec<SurfaceInwash>),
}

/// The part of the wake one surface shed, as [`Inwash`] evaluates it: its free
/// segments seen from its own points (`own`) and from the others' (`cored`, with
/// the surface's core length [`Surfaces::eps`]), and its closing legs
/// ([`Wake::closure`]) likewise.
struct SurfaceInwash {
    surface: usize,
    own: Sources,
    cored: Sources,
    legs: Sources,
    legs_cored: Sources,
}

/// Induced velocity at a wake vertex above this multiple of the airspeed means the
/// free wake is blowing up.
const WAKE_BLOWUP: f64 = 50.0;

/// Opening angles of the wake treecode (see `treecode` for the error bound), chosen
/// by measurement against the loads budget of the fast evaluation, 1e-4 of the
/// direct sum (docs/performance.md): the wake inwash on the wing enters the
/// loads directly and gets the tightest one; the wake's self-induced motion
/// enters them only through the wake geometry, one step's error times dt.
/// Measured on the transport at the FMU's defaults (100 rows, alpha 4 deg,
/// controls moving, 150 steps), inwash 0.25, convection 0.4 and the coarsening
/// below together: loads within 2.6e-5 (free wake) and 8.5e-6 (rigid) of the
/// full-rate, uncoarsened wake; with the earlier angles (0.12, 0.3 up to 0.6, 0.2
/// up to 0.3), chosen for a 1e-6 budget, 1e-7. With the encounter core's cored
/// inwash trees (one core each, their first-order clause), inwash 0.25 gave
/// 6.6e-5 in one step from the same state (tests/validation/fast_vs_direct.rs),
/// too close to the budget; 0.2 gave 1.5e-6. With the encounter core in one
/// tree (its own clause, [`Tree::with_encounter_core`]) 0.25 gave 3.3e-5 in one
/// step but 4.9e-5 over 150 rigid steps (0.2: 1.2e-5) and saved no measurable
/// time, so the inwash keeps 0.2. The convection keeps 0.3: at 0.4 a coreless free wake laid in rows of
/// 0.01 chord (an AR 4 wing at 1 m/s, steady start, 1/16 s steps) blew up within
/// 24 steps (75 m/s at a vertex), where the direct sum and 0.3 did not.
const THETA_INWASH: f64 = 0.2;
const THETA_CONVECTION: f64 = 0.3;
/// Beyond one span from the aircraft the convection's opening angle grows as
/// THETA_CONVECTION (r / b)^(2/5), up to this. A wake vertex at distance r moved
/// by a small error d changes the velocity on the wing by about G d / r^2, and
/// the truncation bound grows like theta^5 ~ r^2, so the far wake's errors reach
/// the loads no more than the near wake's.
const THETA_CONVECTION_MAX: f64 = 0.6;
/// Opening angle of the wing's treecode at the wake vertices (with its core,
/// [`Tree::with_core`]). The wing's field dominates the near wake's motion, so
/// it gets a tighter angle than the wake's own (0.3 with 0.5 beyond one span
/// gave 7e-5 of the loads with the other angles at 0.3 / 0.5).
const THETA_WING_AT_WAKE: f64 = 0.25;
/// ... growing beyond one span like the convection's (THETA_CONVECTION_MAX),
/// up to this.
const THETA_WING_AT_WAKE_MAX: f64 = 0.4;
/// Coarsening of the old wake in the fast evaluation ([`Wake::coarsen`]): ring
/// rows of weight w beyond COARSEN_SPANS w reference spans from the aircraft are
/// merged in pairs, up to COARSEN_MAX_WEIGHT shed rows per ring row. On the
/// transport (100 rows of 0.4 m, 20 spans) it holds 28 ring rows instead of 100.
/// Its cost, measured with the other approximations against the full direct run
/// (tests/validation/fast_vs_direct.rs, 150 steps, moving controls; free / rigid
/// wake; at 3 spans -> 2): the small wing 1.53e-5 -> 1.27e-5 / 1.06e-5 ->
/// 1.41e-5 of the loads, its bang-bang controls 2.79e-5 -> 3.51e-5, the transport
/// at the FMU's defaults (a probe, not kept: the direct run takes minutes)
/// 3.25e-5 -> 2.82e-5 / 2.85e-5 -> 3.14e-5; at 1.5 spans the small wing's rigid
/// wake 5.32e-5. A steady start's laid wake is straight and of uniform strength,
/// so merging it changes nothing but rounding.
const COARSEN_SPANS: f64 = 2.0;
const COARSEN_MAX_WEIGHT: u32 = 16;
/// Multi-rate convection of the free wake in the fast evaluation
/// ([`Wake::due_rows`]): a vertex row between merged ring rows of weight w has
/// its induced velocity evaluated every min(w, CONVECTION_MAX_RATE) steps and
/// held in between. Measured with every control moving, against the same fast
/// run at the full rate: 5.7e-6 of the loads on the transport (100 rows), 3.7e-6
/// on a small wing (150 steps), the same for caps of 2 to 32 (the treecode's
/// change of target groups, not the lag); 2 w gave 8.9e-6 and 4 w 1e-5. It saves
/// a sixth of the convection (the far rows are the cheap ones;
/// docs/performance.md).
const CONVECTION_MAX_RATE: u32 = 16;
/// ... and every vertex row farther than this many reference spans from the
/// aircraft, merged or not, at least every second step. Measured against the same
/// fast run with every row at every step (`uvlm unsteady` on
/// `aircraft/rect_ar4.toml`, impulsive start at 5 deg, U dt / c = 1/16, 152
/// steps, the free wake 2.4 spans long at the end; the largest difference over the
/// run relative to the largest force and moment coefficient): 3.4e-6 of the
/// forces and 5.2e-6 of the moments at constant alpha, 1.1e-5 and 1.2e-5 with a
/// pitch oscillation of 4 deg at 3 Hz (reduced frequency 0.94); from half a
/// span 2.8e-5 and 5.7e-5, from one span at every fourth step 4.8e-5. The
/// budget of tests/validation/fast_vs_direct.rs is unchanged within 1e-5 (150
/// steps 1.5e-5 against 1.8e-5 before). It saves about a sixth of case 1's
/// convection (docs/performance.md).
const CONVECTION_SLOW_SPANS: f64 = 1.0;
/// Ring rows per block of a rigid wake's treecodes ([`Wake::blocks`]): per step
/// the newest and the oldest block are rebuilt, the others kept.
const WAKE_BLOCK_ROWS: usize = 8;

/// Length of the initial discrete wake of a steady start with unlimited rows, in
/// reference spans (the closing legs go on from its end, [`Wake::closure`]).
const STEADY_START_SPANS: f64 = 20.0;

/// Most wake rows a simulation may be asked to hold at once (`max_wake_rows`, or the
/// rows of a steady start's initial wake). The memory of the wake and the cost of a
/// free-wake step grow with the rows (the latter with their square); far beyond this
/// a step takes hours or the allocation fails and aborts the process (a master
/// passing h = 1e-12 s to a steady start with unlimited rows asked for 10^12 rows),
/// so such a request is refused with a message instead.
pub const MAX_WAKE_ROWS: usize = 10_000;

impl Simulation {
    /// Build a simulation of `lattice` with `settings` (checked: finite, positive
    /// density, non-negative core factors, ...). Inputs start at rest.
    pub fn new(lattice: Lattice, settings: Settings) -> Result<Self> {
        if let Some(m) = settings.mach {
            if !(m.is_finite() && m >= 0.0) {
                return Err(Error::Value(format!(
                    "the Mach number {m} must be finite and >= 0"
                )));
            }
        }
        if !(settings.rho.is_finite() && settings.rho >= 0.0) {
            return Err(Error::Value(format!(
                "air density rho = {} must be finite and > 0 (or 0: the standard \
                 atmosphere's at the altitude)",
                settings.rho
            )));
        }
        for (name, k) in [
            ("k_wing", settings.k_wing),
            ("k_wake", settings.k_wake),
            ("k_encounter", settings.k_encounter),
            ("min_airspeed", settings.min_airspeed),
            ("te_factor", settings.te_factor),
            ("max_row_length", settings.max_row_length),
        ] {
            if !(k.is_finite() && k >= 0.0) {
                return Err(Error::Value(format!(
                    "{name} = {k} must be finite and >= 0"
                )));
            }
        }
        settings.gust.check()?;
        if settings.max_wake_rows > MAX_WAKE_ROWS {
            return Err(Error::Value(format!(
                "max_wake_rows = {} exceeds the limit of {MAX_WAKE_ROWS} rows (0 = unlimited)",
                settings.max_wake_rows
            )));
        }
        if lattice.panels.is_empty() || lattice.strips.is_empty() {
            return Err(Error::Geometry(format!(
                "aircraft '{}' has no panels",
                lattice.name
            )));
        }
        let r = &lattice.reference;
        for (name, x) in [("area", r.area), ("chord", r.chord), ("span", r.span)] {
            validate_positive(&format!("reference {name}"), x)?;
        }
        // the wake's vertices shared as the trailing-edge rings' anchors are
        let te = crate::lattice::follow(&lattice.te_sources(), &lattice.te_corners());
        let probe = Rings::new(
            &lattice,
            lattice.panels.iter().map(|p| p.corners).collect(),
            &[],
        )?;
        let eps = probe.te_panel.iter().map(|&j| probe.eps[j]).collect();
        let wake = Wake::new(&te, eps);
        let n = lattice.controls.len();
        let r_ref = lattice.reference.point;
        Ok(Simulation {
            settings,
            inputs: Inputs::at_rest(n),
            deformation: None,
            started: false,
            time: 0.0,
            placement: Placement {
                r0: Vec3::zeros(),
                a_v: Matrix3::identity(),
                r_ref,
            },
            te_offsets: Vec::new(),
            stretch: Stretch::NONE,
            gust_field: None,
            air_drift: Vec3::zeros(),
            air_frame_origin: Vec3::zeros(),
            rings: Some(probe),
            ring_deflections: vec![0.0; n],
            lu_deflections: None,
            lu_te_offsets: Vec::new(),
            cache: None,
            wake_forest: None,
            wake_blocks: Vec::new(),
            parts: OnceLock::new(),
            first_step: None,
            gamma: Vec::new(),
            sigma: Vec::new(),
            deflections: vec![0.0; n],
            wake,
            loads: Loads::default(),
            delta_cp: Vec::new(),
            coast: None,
            timings: StepTimings::default(),
            evaluation: Evaluation::default(),
            warnings: Vec::new(),
            warned: Vec::new(),
            lattice,
        })
    }
    /// The lattice simulated.
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }
    /// The solver settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }
    /// Set the inputs held over the next step. Rejects non-finite values and a wrong
    /// number of deflections with `Error::Value` naming the input.
    pub fn set_inputs(&mut self, inputs: &Inputs) -> Result<()> {
        validate_inputs(&self.lattice, inputs)?;
        self.inputs = inputs.clone();
        Ok(())
    }
    /// The inputs of the next step.
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }
    /// Set (or clear) a prescribed deformation of the lattice (Eq. 3.11), held over
    /// the next step like the inputs.
    pub fn set_deformation(&mut self, deformation: Option<Deformation>) -> Result<()> {
        if let Some(d) = &deformation {
            check_deformation(&self.lattice, d)?;
        }
        let cleared = self.deformation.is_some() && deformation.is_none();
        self.deformation = deformation;
        if cleared && self.rings.is_some() {
            // the rings still carry the displacements: back to the rigid geometry
            self.build_rings(true)?;
        }
        Ok(())
    }
    /// Solve at the current time for the current inputs (steady start or impulsive
    /// start per the settings) and return the loads; call once before `step`.
    ///
    /// Steady start: a closed wake of uniform strength along the free stream
    /// ([`Self::lay_steady_wake`], the steady solver's horseshoe system), solved
    /// with the trailing-edge rings closed at the trailing edge; nothing of it
    /// depends on the first step. Impulsive start (also used when a deformation
    /// is set, which the steady solution does not model): no wake, the rings close
    /// at the trailing edge (the starting vortex); the loads are the circulatory
    /// ones at t = 0+ (the added-mass impulse of a truly impulsive start is a delta
    /// function; the first step's dSigma/dt carries the jump from this state).
    pub fn initialize(&mut self) -> Result<Loads> {
        self.time = 0.0;
        self.placement.r0 = Vec3::zeros();
        self.placement.a_v = body_to_earth(&self.inputs.attitude);
        self.air_frame_origin = Vec3::zeros();
        self.place_gust();
        self.te_offsets = Vec::new();
        self.wake.clear();
        self.wake_forest = None;
        self.deflections = self.inputs.deflections.clone();
        self.coast = None;
        if self.coast_reason().is_some() {
            self.build_rings(true)?;
            let n = self.lattice.panels.len();
            self.gamma = vec![0.0; n];
            self.sigma = vec![0.0; n];
            self.delta_cp = vec![0.0; n];
            self.coast = Some(None);
            self.loads = self.coasting_loads();
            self.started = true;
            return Ok(self.loads.clone());
        }
        let flight = FlightCondition::of(&self.inputs)?;
        let air = self.air(&flight);
        self.stretch = Stretch::of(&self.lattice, air.beta());
        self.build_rings(true)?;
        self.start(&flight, &air)?;
        self.first_step = self.prepare_first_step()?.map(Arc::new);
        self.started = true;
        Ok(self.loads.clone())
    }

    /// [`FirstStep`] for the state after a start, in the fast evaluation of an
    /// undeformed lattice (None where the first step's rings are the start's).
    /// The geometry as [`Self::advance`] makes it for a step of [`NOMINAL_STEP`]
    /// at the current inputs.
    fn prepare_first_step(&self) -> Result<Option<FirstStep>> {
        if self.evaluation != Evaluation::Fast || self.deformation.is_some() {
            return Ok(None);
        }
        let dt = NOMINAL_STEP;
        let mut next = self.clone();
        next.cache = None;
        next.fly(dt);
        let delta_dot: Vec<f64> = (next.inputs.deflections.iter().zip(&next.deflections))
            .map(|(a, b)| (a - b) / dt)
            .collect();
        next.deflections = next.inputs.deflections.clone();
        let corners = next.panel_corners();
        let te_offsets = next.te_offsets_for(&corners, dt, &delta_dot);
        if te_offsets == self.te_offsets {
            return Ok(None);
        }
        next.lu_te_offsets = te_offsets.clone();
        let rings = next.lu_rings(&next.deflections)?;
        let matrix = influence::matrix(&rings);
        let lu = influence::factor(matrix.clone())?;
        let on = rings.load_point_surfaces();
        let loads = PointInfluence::new(&rings, &loads::load_points(&rings), &on);
        Ok(Some(FirstStep {
            rings,
            deflections: next.deflections,
            te_offsets,
            matrix,
            lu: Arc::new(lu),
            loads: Arc::new(loads),
        }))
    }

    /// [`FirstStep`] if it is of the current rings.
    fn first_step_of_current(&self) -> Option<&FirstStep> {
        let f = self.first_step.as_deref()?;
        let current = f.deflections == self.ring_deflections
            && f.te_offsets == self.te_offsets
            && self.rings.as_ref() == Some(&f.rings);
        current.then_some(f)
    }

    /// The solution at the start of a flight, at t = 0 ([`Self::initialize`]) or
    /// when the aircraft flies again after coasting ([`Self::coasting`]), with the
    /// rings closed at the trailing edge and no wake: a steady start or an
    /// impulsive one (see [`Self::initialize`]).
    fn start(&mut self, flight: &FlightCondition, air: &Air) -> Result<()> {
        if self.settings.steady_start && self.deformation.is_none() {
            self.lay_steady_wake(flight)?;
            // the strengths again in the evaluation every step uses (the wake's
            // inwash in the right-hand side), so that the first step's dSigma/dt
            // sees no change of evaluation, however short the step
            self.refresh_wake_forest();
            let wake = self.inwash_sources();
            let points = loads::load_points(self.rings());
            let (vw_colloc, vw) = self.wake_inwash(&points, &wake);
            let rhs = self.rhs(&vw_colloc, None);
            self.gamma = self.solve_gamma(&rhs)?;
            self.ensure_load_influence()?;
            let p = self.panel_loads_with(flight, air, &points, &vw, None, None)?;
            self.loads = p.loads;
            self.delta_cp = p.delta_cp;
        } else {
            // Impulsive start: no wake yet; the rings close at the trailing edge
            // (the starting vortex); the circulatory loads at t = 0+ (see above).
            let zeros = vec![Vec3::zeros(); self.rings().len()];
            let rhs = self.rhs(&zeros, None);
            self.gamma = self.solve_gamma(&rhs)?;
            let points = loads::load_points(self.rings());
            let zeros = vec![Vec3::zeros(); points.len()];
            self.ensure_load_influence()?;
            let p = self.panel_loads_with(flight, air, &points, &zeros, None, None)?;
            self.loads = p.loads;
            self.delta_cp = p.delta_cp;
        }
        self.sigma = loads::sigma(self.rings(), &self.gamma);
        Ok(())
    }
    /// Advance by `dt` > 0 holding the inputs: move, shed one wake row, solve, loads
    /// at t + dt. A step whose row (airspeed times dt) would be longer than
    /// [`Settings::max_row_length`] is divided into the fewest equal sub-steps
    /// whose rows are not, each shedding one row, with the control deflections
    /// ramped linearly from the last solve's to the inputs' over them (so d delta/dt
    /// is that of the whole step). Non-finite results are an `Error::Solver`,
    /// never returned as loads; a step before [`Simulation::initialize`] or a `dt`
    /// that is not positive and finite is an `Error::Misuse`. On an error the state
    /// is left as it was before
    /// the call.
    pub fn step(&mut self, dt: f64) -> Result<Loads> {
        if !self.started {
            return Err(Error::Misuse("step called before initialize".into()));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::Misuse(format!(
                "the time step dt = {dt} must be finite and > 0"
            )));
        }
        if self.coast_reason().is_some() {
            self.coast_step(dt)?;
            return Ok(self.loads.clone());
        }
        let n = self.sub_steps(dt)?;
        // the caches move to the new state; after an error they are rebuilt
        let cache = self.cache.take();
        let mut next = self.clone();
        next.cache = cache;
        let (from, to) = (self.deflections.clone(), self.inputs.deflections.clone());
        for k in 1..=n {
            if k < n {
                let f = k as f64 / n as f64;
                next.inputs.deflections =
                    from.iter().zip(&to).map(|(a, b)| a + (b - a) * f).collect();
            } else {
                next.inputs.deflections.clone_from(&to);
            }
            next.advance(dt / n as f64)?;
        }
        *self = next;
        Ok(self.loads.clone())
    }

    /// Number of sub-steps of a step `dt` ([`Self::step`]).
    fn sub_steps(&self, dt: f64) -> Result<usize> {
        let limit = self.settings.max_row_length;
        if limit == 0.0 {
            return Ok(1);
        }
        let airspeed = FlightCondition::of(&self.inputs)?.airspeed;
        let n = (airspeed * dt / limit).ceil().max(1.0);
        if n > MAX_SUB_STEPS as f64 {
            return Err(Error::Value(format!(
                "a step of dt = {dt:e} s at {airspeed:.3} m/s sheds {n:e} rows of at most \
                 max_row_length = {limit} m, more than {MAX_SUB_STEPS}; take shorter steps \
                 or raise max_row_length"
            )));
        }
        Ok(n as usize)
    }
    /// Loads of the last solve.
    pub fn loads(&self) -> &Loads {
        &self.loads
    }
    /// Pressure jump coefficient of every panel in the last solve.
    pub fn delta_cp(&self) -> &[f64] {
        &self.delta_cp
    }
    /// Ring strengths of the last solve.
    pub fn gamma(&self) -> &[f64] {
        &self.gamma
    }
    /// The wing's vortex rings (aircraft axes) of the last solve.
    pub fn rings(&self) -> &Rings {
        self.rings
            .as_ref()
            .expect("rings are built by new/initialize")
    }
    /// The wake, its vertices in the air-mass frame (struct doc: earth-frame
    /// positions are these plus [`Simulation::air_frame_origin`]).
    pub fn wake(&self) -> &Wake {
        &self.wake
    }
    /// Position (in the air-mass frame, like the wake's) and attitude of the
    /// aircraft.
    pub fn placement(&self) -> &Placement {
        &self.placement
    }
    /// The earth-frame position of the origin of the air-mass frame, in which the
    /// placement and the wake are held (struct doc): zero at `initialize`, then
    /// carried by the uniform wind [m].
    pub fn air_frame_origin(&self) -> Vec3 {
        self.air_frame_origin
    }
    /// Simulated time [s] since `initialize`.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Time spent per part of `step` (see [`StepTimings`]).
    pub fn timings(&self) -> &StepTimings {
        &self.timings
    }
    /// Selects the summation of induced velocities (results agree within the
    /// fast path's error bound, see docs/performance.md).
    pub fn set_evaluation(&mut self, evaluation: Evaluation) {
        self.evaluation = evaluation;
    }
    /// Restarts the accumulation of [`Simulation::timings`].
    pub fn reset_timings(&mut self) {
        self.timings = StepTimings::default();
    }
    /// The warnings of the solves since the last call, each kind once per
    /// simulation: the altitude
    /// outside the standard atmosphere, a Mach number above
    /// [`crate::flight::MACH_WARNING`] with the compressibility correction on.
    pub fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }

    /// The air of the current inputs at `flight`'s airspeed; its warnings are
    /// queued for [`Simulation::take_warnings`].
    fn air(&mut self, flight: &FlightCondition) -> Air {
        let s = &self.settings;
        let (air, warnings) = Air::of_flight(
            s.rho,
            s.compressibility,
            self.inputs.altitude,
            flight.airspeed,
            s.mach,
        );
        for w in warnings {
            let kind: String = w.chars().filter(|c| !c.is_ascii_digit()).collect();
            if !self.warned.contains(&kind) {
                self.warned.push(kind);
                self.warnings.push(w);
            }
        }
        air
    }

    /// Number of wake vortex rings currently held (fewer than `max_wake_rows`
    /// times the strips once old rows are merged, [`Wake::coarsen`]).
    pub fn wake_panels(&self) -> usize {
        self.wake.rings()
    }

    /// Checks a simulation that comes from outside (a deserialised FMU state) before
    /// anything indexes into it: settings and inputs as [`Simulation::new`] and
    /// [`Simulation::set_inputs`] check them, every per-panel, per-strip and
    /// per-control list of the right length and finite, the rings exactly those the
    /// lattice, deflections and trailing-edge offset give (with a deformation, their
    /// layout), and the wake laid out as [`Wake::new`] lays it for this lattice. A
    /// state this library serialised passes; a forged or damaged one is an
    /// `Error::Value` naming what does not fit, never a panic or NaN later.
    pub fn check_restored(&self) -> Result<()> {
        let bad = |what: String| {
            Err(Error::Value(format!(
                "inconsistent simulation state: {what}"
            )))
        };
        let fresh = Simulation::new(self.lattice.clone(), self.settings.clone())?;
        validate_inputs(&self.lattice, &self.inputs)?;
        if let Some(d) = &self.deformation {
            check_deformation(&self.lattice, d)?;
        }
        let (n, n_controls) = (self.lattice.panels.len(), self.lattice.controls.len());
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let factored = self
            .lu_deflections
            .iter()
            .map(|d| ("factored deflections", d));
        for (name, v) in [
            ("deflections", &self.deflections),
            ("ring deflections", &self.ring_deflections),
        ]
        .into_iter()
        .chain(factored)
        {
            if v.len() != n_controls || !finite(v) {
                return bad(format!("{name} {v:?} for {n_controls} controls"));
            }
        }
        for (name, v) in [
            ("ring strengths", &self.gamma),
            ("sigma", &self.sigma),
            ("delta_cp", &self.delta_cp),
        ] {
            if !(v.is_empty() || v.len() == n) || !finite(v) {
                return bad(format!("{} {name} for {n} panels", v.len()));
            }
        }
        if self.started && (self.gamma.len() != n || self.sigma.len() != n) {
            return bad("a started simulation without ring strengths".into());
        }
        let p = &self.placement;
        let n_strips = self.lattice.strips.len();
        let offsets_ok = |o: &[[Vec3; 2]]| {
            (o.is_empty() || o.len() == n_strips)
                && o.iter().flatten().flatten().all(|x| x.is_finite())
        };
        if !(self.time.is_finite()
            && p.r0.iter().chain(p.a_v.iter()).all(|x| x.is_finite())
            && p.r_ref == self.lattice.reference.point
            && offsets_ok(&self.te_offsets)
            && offsets_ok(&self.lu_te_offsets))
        {
            return bad("time, position, attitude or trailing-edge offsets".into());
        }
        if !(self.air_drift.iter().all(|x| x.is_finite())
            && self.air_frame_origin.iter().all(|x| x.is_finite())
            && self
                .gust_field
                .as_ref()
                .is_none_or(|g| g.is_valid() && g.gust == self.settings.gust))
        {
            return bad("the gust's position".into());
        }
        let Some(rings) = &self.rings else {
            return bad("no vortex rings".into());
        };
        let corners = (0..n)
            .map(|i| self.lattice.deflected_corners(i, &self.ring_deflections))
            .collect();
        let stretch = self.stretch;
        if !(stretch.factor.is_finite()
            && stretch.factor >= 1.0
            && stretch.origin.is_finite()
            && rings.stretch == stretch)
        {
            return bad(format!("compressibility stretch {stretch:?}"));
        }
        let parts = self.parts();
        let expected = Rings::stretched_linked(
            &self.lattice,
            corners,
            &self.te_offsets,
            stretch,
            &parts.te_vertices,
            parts.side_links.clone(),
        )?
        .with_encounter(self.near_wake_encounter());
        // The layout must be this lattice's and every number finite; without a
        // deformation the geometry must also be what the lattice, the deflections and
        // the trailing-edge offsets give, to 1e-9 of the aircraft's size: not bitwise,
        // since a state may be restored on a machine whose libm rounds the sines of
        // the deflections in the last bit differently (the restored run goes on with
        // the state's own rings, so it stays bit-identical to the original).
        let layout = rings.upstream == expected.upstream
            && rings.te_panel == expected.te_panel
            && rings.side_links == expected.side_links
            && rings.encounter == expected.encounter
            && rings.te_offsets == self.te_offsets
            && rings.te_anchors.len() == rings.te_panel.len()
            && rings
                .te_anchors
                .iter()
                .flatten()
                .all(|v| v.iter().all(|x| x.is_finite()))
            && [rings.corners.len(), rings.colloc.len(), rings.normal.len()]
                .iter()
                .chain(&[rings.area.len(), rings.eps.len(), rings.panel_corners.len()])
                .all(|&l| l == n)
            && rings
                .corners
                .iter()
                .chain(&rings.panel_corners)
                .flatten()
                .chain(&rings.colloc)
                .chain(&rings.normal)
                .all(|v| v.iter().all(|x| x.is_finite()))
            && finite(&rings.area)
            && finite(&rings.eps);
        let same = layout
            && (self.deformation.is_some() || {
                let size = expected
                    .panel_corners
                    .iter()
                    .flatten()
                    .fold(self.lattice.reference.span, |m, p| m.max(p.amax()));
                let tol = 1e-9 * size;
                let near = |a: &[Vec3], b: &[Vec3], t: f64| {
                    a.iter().zip(b).all(|(p, q)| (p - q).amax() <= t)
                };
                let flat = |c: &[[Vec3; 4]]| c.iter().flatten().copied().collect::<Vec<_>>();
                near(&flat(&rings.corners), &flat(&expected.corners), tol)
                    && near(
                        &flat(&rings.panel_corners),
                        &flat(&expected.panel_corners),
                        tol,
                    )
                    && near(&rings.colloc, &expected.colloc, tol)
                    && near(
                        &rings.te_anchors.concat(),
                        &expected.te_anchors.concat(),
                        tol,
                    )
                    && near(&rings.normal, &expected.normal, 1e-9)
                    && rings
                        .area
                        .iter()
                        .zip(&expected.area)
                        .chain(rings.eps.iter().zip(&expected.eps))
                        .all(|(x, y)| (x - y).abs() <= 1e-9 * y.abs())
            });
        if !same {
            return bad("the vortex rings are not those of this aircraft".into());
        }
        self.wake
            .check_like(&fresh.wake, self.settings.max_wake_rows)
            .or_else(|e| bad(format!("wake: {e}")))?;
        if self.started {
            check_finite(&self.loads)?;
        }
        Ok(())
    }

    /// Whether the aircraft coasts: the air-relative speed is below
    /// `min_airspeed` (or [`crate::flight::MIN_AIRSPEED`]) or the air comes from
    /// behind (u <= 0 relative to the air), where the lattice has no trailing
    /// edge to shed its wake from. Then [`Simulation::step`] does not solve: the
    /// aircraft moves on with its inputs, the wake is dropped (it would be shed
    /// from the wrong edge) and laid anew, as at a steady start, by the first
    /// step whose inputs fly again; the loads fade ([`Simulation::coasting`]).
    fn coast_reason(&self) -> Option<String> {
        let va = crate::flight::air_relative_velocity(&self.inputs);
        let v = va.norm();
        let min = self.settings.min_airspeed.max(crate::flight::MIN_AIRSPEED);
        if v < min {
            Some(format!(
                "the airspeed {v:.4} m/s is below min_airspeed = {min} m/s"
            ))
        } else if va.x <= 0.0 {
            Some(format!(
                "the air comes from behind (u = {:.4} m/s relative to the air)",
                va.x
            ))
        } else {
            None
        }
    }

    /// Why the aircraft coasts, if it does (see [`Simulation::coast_reason`]):
    /// set by the last `initialize` or `step`. While it coasts the loads are
    /// those of the last solution scaled by (u_a / V_ref)^2, u_a = max(u, 0) the
    /// forward air-relative speed and V_ref the airspeed of that solution (the
    /// dynamic pressure's law, zero for air from behind; zero without an earlier
    /// solution); the coefficients are these loads over the current q S (0 below
    /// [`crate::flight::MIN_AIRSPEED`]), the hinge moments alike, the Mach number
    /// the last one's times the airspeed ratio; alpha and beta those of the
    /// air-relative velocity (0 below it).
    pub fn coasting(&self) -> Option<String> {
        self.coast.as_ref().and_then(|_| self.coast_reason())
    }

    /// A step while coasting ([`Simulation::coast_reason`]).
    fn coast_step(&mut self, dt: f64) -> Result<()> {
        let first = self.coast.is_none();
        if first {
            self.coast = Some(Some(self.loads.clone()));
        }
        let loads = self.coasting_loads();
        if let Err(e) = check_finite(&loads) {
            // an airspeed beyond the floating-point range: the state stays as it was
            if first {
                self.coast = None;
            }
            return Err(e);
        }
        self.fly(dt);
        self.deflections = self.inputs.deflections.clone();
        self.wake.clear();
        self.wake_forest = None;
        self.loads = loads;
        Ok(())
    }

    /// The faded loads of [`Simulation::coasting`].
    fn coasting_loads(&self) -> Loads {
        let va = crate::flight::air_relative_velocity(&self.inputs);
        let v = va.norm();
        let defined = v >= crate::flight::MIN_AIRSPEED;
        let mut loads = Loads {
            airspeed: v,
            alpha: if defined { va.z.atan2(va.x) } else { 0.0 },
            beta: if defined {
                (va.y / v).clamp(-1.0, 1.0).asin()
            } else {
                0.0
            },
            ..Loads::default()
        };
        let Some(Some(last)) = &self.coast else {
            loads.hinges = vec![Default::default(); self.lattice.controls.len()];
            return loads;
        };
        let scale = (va.x.max(0.0) / last.airspeed).powi(2);
        let q_ratio = if defined {
            (last.airspeed / v).powi(2) * scale
        } else {
            0.0
        };
        loads.force = last.force.map(|f| f * scale);
        loads.moment = last.moment.map(|m| m * scale);
        loads.cl = last.cl * q_ratio;
        loads.cd = last.cd * q_ratio;
        loads.cy = last.cy * q_ratio;
        loads.cl_roll = last.cl_roll * q_ratio;
        loads.cm = last.cm * q_ratio;
        loads.cn = last.cn * q_ratio;
        loads.mach = last.mach * v / last.airspeed;
        loads.hinges = last
            .hinges
            .iter()
            .map(|h| crate::flight::HingeMoment {
                moment: h.moment * scale,
                coefficient: h.coefficient * q_ratio,
                left: h.left * scale,
                right: h.right * scale,
            })
            .collect();
        loads
    }

    /// Moves time, the aircraft (R0 += (A_V V - w) dt in the air-mass frame, w
    /// the uniform wind; attitude from the inputs), the air mass (`wind_n/e/d`)
    /// and the air-mass frame (w) over a step `dt` at the current inputs.
    fn fly(&mut self, dt: f64) {
        let a_v = body_to_earth(&self.inputs.attitude);
        let wind = uniform_wind(&self.inputs);
        self.placement.r0 += (a_v * Vec3::from(self.inputs.velocity) - wind) * dt;
        self.placement.a_v = a_v;
        self.air_drift += Vec3::from(self.inputs.wind_ned) * dt;
        self.air_frame_origin += wind * dt;
        self.time += dt;
    }

    fn advance(&mut self, dt: f64) -> Result<()> {
        let flight = FlightCondition::of(&self.inputs)?;
        let air = self.air(&flight);
        let clock = Instant::now();
        let stretch = Stretch::of(&self.lattice, air.beta());
        if (stretch.factor / self.stretch.factor - 1.0).abs() > STRETCH_TOLERANCE {
            self.stretch = stretch;
            self.build_rings(true)?;
        }
        self.ensure_influence()?;
        if self.coast.take().is_some() {
            // back from coasting: the wake is laid anew, as at the start
            self.te_offsets = Vec::new();
            self.build_rings(true)?;
            self.start(&flight, &air)?;
        }
        if self.wake.is_empty() {
            // impulsive start: the starting vortex of t0 lies at the trailing edge
            self.wake_forest = None;
            let row = self.te_row();
            self.wake.shed(row, Vec::new(), 0, 0.0);
        }
        self.timings.influence += clock.elapsed();
        // 1. convect the free wake with the velocities at t_n (a rigid wake stands
        // still in the air-mass frame)
        let clock = Instant::now();
        if self.settings.free_wake {
            self.refresh_wake_forest();
            let v = self.wake_velocities(&flight)?;
            self.wake.convect(&v, dt);
        }
        // the last inwash's trees are of the wake before this step's shedding
        self.wake_forest = None;
        self.timings.wake_convection += clock.elapsed();
        let clock = Instant::now();
        // 2. move the aircraft, the air mass and the air-mass frame
        self.fly(dt);
        // geometry at t_{n+1}: deflections, deformation and this step's
        // trailing-edge rings (Eq. 3.7)
        let delta_dot: Vec<f64> = self
            .inputs
            .deflections
            .iter()
            .zip(&self.deflections)
            .map(|(a, b)| (a - b) / dt)
            .collect();
        self.deflections = self.inputs.deflections.clone();
        let corners = self.panel_corners();
        let offsets = self.te_offsets_for(&corners, dt, &delta_dot);
        if self.deformation.is_some()
            || self.ring_deflections != self.deflections
            || !within_rounding(&offsets, &self.te_offsets)
        {
            self.te_offsets = offsets;
            self.build_rings_from(corners, false)?;
        }
        self.ensure_load_influence()?;
        self.timings.influence += clock.elapsed();
        // 3. shed
        let clock = Instant::now();
        let g_te: Vec<f64> = self
            .rings()
            .te_panel
            .iter()
            .map(|&j| self.gamma[j])
            .collect();
        let row0 = self.te_row();
        let min_row = MIN_ROW_CHORDS * self.lattice.reference.chord;
        self.wake
            .shed(row0, g_te, self.settings.max_wake_rows, min_row);
        self.coarsen_wake();
        self.timings.wake_convection += clock.elapsed();
        // 4. solve
        let clock = Instant::now();
        self.refresh_wake_forest();
        let wake_segments = self.inwash_sources();
        let points = loads::load_points(self.rings());
        let (vw_colloc, vw_loads) = self.wake_inwash(&points, &wake_segments);
        self.timings.wake_inwash += clock.elapsed();
        let clock = Instant::now();
        let rhs = self.rhs(&vw_colloc, Some(&delta_dot));
        self.gamma = self.solve_gamma(&rhs)?;
        // made for the first step only, used or not
        self.first_step = None;
        self.timings.solve += clock.elapsed();
        // 5. loads
        let clock = Instant::now();
        let sigma = loads::sigma(self.rings(), &self.gamma);
        let dsigma: Vec<f64> = sigma
            .iter()
            .zip(&self.sigma)
            .map(|(a, b)| (a - b) / dt)
            .collect();
        self.sigma = sigma;
        let p = self.panel_loads_with(
            &flight,
            &air,
            &points,
            &vw_loads,
            Some(&dsigma),
            Some(&delta_dot),
        )?;
        self.loads = p.loads;
        self.delta_cp = p.delta_cp;
        self.timings.loads += clock.elapsed();
        self.timings.steps += 1;
        Ok(())
    }

    /// The trailing-edge rings' extension of a step `dt` (Eq. 3.7): K v dt at each
    /// wake vertex of the trailing edge, v the kinematic velocity of the air
    /// relative to that vertex ([`Self::surface_air_velocity`] at the panel's
    /// trailing-edge corner, `corners` the current panel corners), per strip
    /// corner `[a, b]`. A vertex shared by neighbouring strips gets one offset
    /// ([`TeVertices::values`]: the mean of theirs where they differ, that of the
    /// followed corner where a wake begins at another wing's), so the sheet
    /// stays closed.
    fn te_offsets_for(&self, corners: &[[Vec3; 4]], dt: f64, delta_dot: &[f64]) -> Vec<[Vec3; 2]> {
        let k = self.settings.te_factor * dt;
        if k == 0.0 {
            // K = 0: the trailing-edge rings close at the trailing edge
            return Vec::new();
        }
        let per_strip: Vec<(Vec3, Vec3)> = self
            .lattice
            .strips
            .iter()
            .map(|strip| {
                let j = strip.panels.end - 1;
                let c = &corners[j];
                let v = |p: &Vec3, st| self.surface_air_velocity(j, p, st, Some(delta_dot)) * k;
                (v(&c[3], (1.0, 0.0)), v(&c[2], (1.0, 1.0)))
            })
            .collect();
        let at_vertex = self.parts().te_vertices.values(&per_strip);
        self.wake
            .strip_vertices()
            .iter()
            .map(|&[a, b]| [at_vertex[a], at_vertex[b]])
            .collect()
    }

    /// Unit direction (earth axes) in which the free stream carries the air past
    /// the aircraft: the uniform wind minus the aircraft's velocity.
    fn free_stream_earth(&self) -> Vec3 {
        let v = uniform_wind(&self.inputs) - self.placement.a_v * Vec3::from(self.inputs.velocity);
        v / v.norm()
    }

    /// Places the discrete gust of the settings for a flight that starts now
    /// (reference point at the origin, the air mass not drifted yet): its front
    /// normal to the path through the air mass, the aircraft's velocity minus
    /// `wind_n/e/d` ([`Gust::field`]).
    fn place_gust(&mut self) {
        let path = self.placement.a_v * Vec3::from(self.inputs.velocity)
            - Vec3::from(self.inputs.wind_ned);
        self.air_drift = Vec3::zeros();
        let r0 = self.placement.r0 + self.air_frame_origin;
        self.gust_field = self.settings.gust.field(&r0, &self.inputs.attitude, &path);
    }

    /// The discrete gust's wind [m/s, earth axes] at the point `p` (air-mass
    /// frame) now.
    fn gust_at(&self, p: &Vec3) -> Vec3 {
        self.gust_field.as_ref().map_or_else(Vec3::zeros, |g| {
            g.velocity(&(p + self.air_frame_origin), &self.air_drift)
        })
    }

    /// Steady start: a closed wake of uniform strength (rows of
    /// [`Self::laid_row_length`] along the free stream from the trailing edge, then
    /// the closing legs, [`Wake::closure`]), whose strengths equal the
    /// trailing-edge strengths of a steady solution that includes it (its strip
    /// influence folded into the matrix columns of the trailing-edge panels), so
    /// the run starts trimmed. With the trailing-edge rings closed at the trailing
    /// edge this is the horseshoe system of the steady solver (its wake is 60 spans
    /// long instead of semi-infinite: [`crate::solver::steady::WAKE_SPANS`]).
    fn lay_steady_wake(&mut self, flight: &FlightCondition) -> Result<()> {
        let length = self.laid_row_length(flight);
        let n_rows = if self.settings.max_wake_rows > 0 {
            self.settings.max_wake_rows
        } else {
            let rows = (STEADY_START_SPANS * self.lattice.reference.span / length).ceil();
            if rows.is_nan() || rows > MAX_WAKE_ROWS as f64 {
                return Err(Error::Value(format!(
                    "a steady start with max_wake_rows = 0 (unlimited) lays a wake of \
                     {STEADY_START_SPANS} spans in rows of {length:e} m: {rows:e} rows, more \
                     than {MAX_WAKE_ROWS}; set max_wake_rows or a longer max_row_length"
                )));
            }
            rows as usize
        };
        let d = self.free_stream_earth();
        let shift = d * length;
        let row0 = self.te_row();
        let rows: Vec<Vec<Vec3>> = (0..=n_rows)
            .map(|k| row0.iter().map(|p| p + shift * k as f64).collect())
            .collect();
        let n_strips = self.lattice.strips.len();
        self.wake.lay(rows, &vec![1.0; n_strips]);
        let origin = self.placement.r0;
        let (free, attached): (Vec<Segments>, Vec<Segments>) = (0..n_strips)
            .map(|s| {
                let (free, attached) = self.wake.strip_unit_segments(s, &d, &origin);
                let to_aircraft = |p: &Vec3| self.placement.to_aircraft(p);
                (free.map(to_aircraft), attached.map(to_aircraft))
            })
            .unzip();
        let rings = self.rings();
        let mut m = self.cache().matrix.clone();
        let encounter = self.encounter().map(|s| (s, self.settings.k_encounter));
        influence::add_wake_columns(&mut m, rings, &free, self.settings.k_wake, encounter);
        // the attached edges cancel the trailing-edge rings' back segments, which
        // the matrix holds without core (wake module doc)
        influence::add_wake_columns(&mut m, rings, &attached, 0.0, None);
        let lu = influence::factor(m)?;
        let rhs = self.rhs(&vec![Vec3::zeros(); self.rings().len()], None);
        self.gamma = influence::solve(&lu, &rhs)?;
        let g_te: Vec<f64> = self
            .rings()
            .te_panel
            .iter()
            .map(|&j| self.gamma[j])
            .collect();
        let rows: Vec<Vec<Vec3>> = (0..=n_rows).map(|k| self.wake.row(k).to_vec()).collect();
        self.wake.lay(rows, &g_te);
        self.coarsen_wake();
        Ok(())
    }

    /// Coarsens the old wake in the fast evaluation ([`COARSEN_SPANS`]); the
    /// direct evaluation, the reference, keeps every shed row.
    fn coarsen_wake(&mut self) {
        if self.evaluation == Evaluation::Fast {
            let reach = COARSEN_SPANS * self.lattice.reference.span;
            let max = COARSEN_MAX_WEIGHT;
            self.wake.coarsen(&self.placement.r0, reach, max);
        }
    }

    /// Row length [m] of the wake a steady start lays: the row of a step of
    /// [`NOMINAL_STEP`] at the initial airspeed, at most `max_row_length`; not the
    /// first step's V dt, so the start does not depend on how the master steps.
    fn laid_row_length(&self, flight: &FlightCondition) -> f64 {
        let row = flight.airspeed * NOMINAL_STEP;
        match self.settings.max_row_length {
            l if l > 0.0 => row.min(l),
            _ => row,
        }
    }

    /// The panel corners of the current deflections and deformation.
    fn panel_corners(&self) -> Vec<[Vec3; 4]> {
        (0..self.lattice.panels.len())
            .map(|i| {
                let mut c = self.lattice.deflected_corners(i, &self.deflections);
                if let Some(d) = &self.deformation {
                    for (p, u) in c.iter_mut().zip(&d.displacement[i]) {
                        *p += u;
                    }
                }
                c
            })
            .collect()
    }

    /// Rebuilds the rings for the current deflections, deformation and trailing-edge
    /// offsets ([`Self::build_rings_from`]).
    fn build_rings(&mut self, refactor: bool) -> Result<()> {
        let corners = self.panel_corners();
        self.build_rings_from(corners, refactor)
    }

    /// Builds the rings of the panel `corners` (of the current deflections and
    /// deformation) with the current trailing-edge offsets and brings the
    /// influences to them ([`Self::ensure_influence`]). The LU factorisation is
    /// redone with `refactor` (a new start), with a deformation (every panel
    /// moves), in the direct evaluation (the reference: full rebuild) and when the
    /// factored geometry was a deformed one; otherwise it is kept as the
    /// preconditioner of [`Self::solve_gamma`].
    fn build_rings_from(&mut self, corners: Vec<[Vec3; 4]>, refactor: bool) -> Result<()> {
        let parts = self.parts();
        let rings = Rings::stretched_linked(
            &self.lattice,
            corners,
            &self.te_offsets,
            self.stretch,
            &parts.te_vertices,
            parts.side_links.clone(),
        )?;
        self.rings = Some(rings.with_encounter(self.near_wake_encounter()));
        self.ring_deflections = self.deflections.clone();
        let deformed = self.deformation.is_some();
        if refactor
            || deformed
            || self.evaluation == Evaluation::Direct
            || self.lu_deflections.is_none()
        {
            self.lu_deflections = (!deformed).then(|| self.ring_deflections.clone());
            self.lu_te_offsets = self.te_offsets.clone();
            self.cache = None;
        }
        self.ensure_influence()
    }

    /// Whether the LU factorisation is of the current rings.
    fn lu_is_current(&self) -> bool {
        self.lu_deflections
            .as_ref()
            .is_none_or(|d| *d == self.ring_deflections && self.lu_te_offsets == self.te_offsets)
    }

    /// The undeformed rings of the LU factorisation's geometry (`lu_deflections`,
    /// `lu_te_offsets`), as [`Self::build_rings`] builds them.
    fn lu_rings(&self, deflections: &[f64]) -> Result<Rings> {
        let corners = (0..self.lattice.panels.len())
            .map(|i| self.lattice.deflected_corners(i, deflections))
            .collect();
        let parts = self.parts();
        Ok(Rings::stretched_linked(
            &self.lattice,
            corners,
            &self.lu_te_offsets,
            self.stretch,
            &parts.te_vertices,
            parts.side_links.clone(),
        )?
        .with_encounter(self.near_wake_encounter()))
    }

    /// Brings the [`Cache`] to the current rings: built from scratch when there is
    /// none (a new geometry after [`Self::build_rings`], a deserialised state, a
    /// failed step), else the matrix is updated where the rings moved
    /// ([`influence::update_matrix`], bit-identical to a rebuild).
    fn ensure_influence(&mut self) -> Result<()> {
        let rings = self
            .rings
            .as_ref()
            .expect("rings are built by new/initialize");
        let first = self.first_step_of_current().map(|f| f.matrix.clone());
        if let Some(c) = &mut self.cache {
            if c.rings != *rings {
                match first {
                    // (bit-identical to the update, as the update is to a rebuild)
                    Some(m) => c.matrix = m,
                    None => influence::update_matrix(&mut c.matrix, &c.rings, rings),
                }
                c.rings = rings.clone();
            }
            return Ok(());
        }
        let matrix = influence::matrix(rings);
        let lu = match &self.lu_deflections {
            Some(d) if !self.lu_is_current() => {
                influence::factor(influence::matrix(&self.lu_rings(d)?))?
            }
            _ => influence::factor(matrix.clone())?,
        };
        self.cache = Some(Cache {
            rings: rings.clone(),
            matrix,
            lu: Arc::new(lu),
            loads: None,
        });
        Ok(())
    }

    /// Builds the wing's influence at the load points of the reference geometry if
    /// the fast evaluation can use it (undeformed reference) and it is not there
    /// (after [`Self::ensure_influence`]).
    fn ensure_load_influence(&mut self) -> Result<()> {
        let Some(d) = &self.lu_deflections else {
            return Ok(());
        };
        if self.evaluation != Evaluation::Fast || self.cache().loads.is_some() {
            return Ok(());
        }
        let reference = if self.lu_is_current() {
            self.rings().clone()
        } else {
            self.lu_rings(d)?
        };
        let on = reference.load_point_surfaces();
        let w = PointInfluence::new(&reference, &loads::load_points(&reference), &on);
        self.cache.as_mut().expect("built before").loads = Some(Arc::new(w));
        Ok(())
    }

    fn cache(&self) -> &Cache {
        self.cache
            .as_ref()
            .expect("the influences are built by initialize and step")
    }

    /// Ring strengths for the right-hand side `rhs` (Eq. 3.13): a direct solve when
    /// the LU is of the current geometry, else GMRES preconditioned by it; if that
    /// does not converge within [`GMRES_MAX_ITERATIONS`] (or in the direct
    /// evaluation, the reference), the current matrix is factored and solved
    /// directly. The new factorisation is kept for the next steps, as it is after
    /// more than [`GMRES_REFACTOR_ITERATIONS`].
    fn solve_gamma(&mut self, rhs: &[f64]) -> Result<Vec<f64>> {
        let c = self.cache();
        if self.lu_is_current() {
            return influence::solve(&c.lu, rhs);
        }
        if self.is_first_step() {
            // factored anew: no later step's rings are the start's
            let (lu, w) = match self.first_step_of_current() {
                Some(f) => (f.lu.clone(), f.loads.clone()),
                None => {
                    let lu = influence::factor(c.matrix.clone())?;
                    let r = &c.rings;
                    let w =
                        PointInfluence::new(r, &loads::load_points(r), &r.load_point_surfaces());
                    (Arc::new(lu), Arc::new(w))
                }
            };
            self.first_step = None;
            self.lu_deflections = Some(self.ring_deflections.clone());
            self.lu_te_offsets = self.te_offsets.clone();
            let c = self.cache.as_mut().expect("built above");
            c.lu = lu;
            c.loads = Some(w);
            return influence::solve(&c.lu, rhs);
        }
        let solved = (self.evaluation == Evaluation::Fast).then(|| {
            gmres::solve(
                |x| {
                    (&c.matrix * DVector::from_column_slice(x))
                        .as_slice()
                        .to_vec()
                },
                |r| {
                    c.lu.solve(&DVector::from_column_slice(r))
                        .map(|v| v.as_slice().to_vec())
                },
                rhs,
                // the last strengths: the geometry moved by one step's change
                (self.gamma.len() == rhs.len()).then_some(&self.gamma[..]),
                GMRES_TOLERANCE,
                GMRES_MAX_ITERATIONS,
                GMRES_MAX_ITERATIONS,
            )
        });
        let lu = match solved {
            Some(Some((gamma, iterations))) if iterations <= GMRES_REFACTOR_ITERATIONS => {
                return Ok(gamma);
            }
            _ => influence::factor(c.matrix.clone())?,
        };
        let gamma = match solved {
            Some(Some((gamma, _))) => gamma,
            _ => influence::solve(&lu, rhs)?,
        };
        self.lu_deflections = Some(self.ring_deflections.clone());
        self.lu_te_offsets = self.te_offsets.clone();
        let c = self.cache.as_mut().expect("built above");
        c.lu = Arc::new(lu);
        // of the old reference geometry; rebuilt for the new one at the next step
        c.loads = None;
        Ok(gamma)
    }

    /// Whether this is the first step after a start in the fast evaluation: the
    /// LU is of the start's rings, closed at the trailing edge, and the current
    /// rings have trailing-edge rings (same deflections, no deformation).
    fn is_first_step(&self) -> bool {
        self.evaluation == Evaluation::Fast
            && self.deformation.is_none()
            && self.lu_te_offsets.is_empty()
            && !self.te_offsets.is_empty()
            && self.lu_deflections.as_ref() == Some(&self.ring_deflections)
    }

    /// Back corners of the trailing-edge rings' near wakes, as a wake vertex row
    /// (air-mass frame).
    fn te_row(&self) -> Vec<Vec3> {
        let rings = self.rings();
        let te: Vec<(Vec3, Vec3)> = (0..rings.te_panel.len())
            .map(|s| {
                let (a, b) = rings.back_corners(s);
                (self.placement.to_earth(&a), self.placement.to_earth(&b))
            })
            .collect();
        self.wake.vertex_row(&te)
    }

    /// Velocity (G) of the air relative to the surface at point `p` (of the
    /// rings, stretched for compressibility) of panel `i` (s, t: its parametric
    /// position for the deformation velocity): the kinematics of the physical point.
    fn surface_air_velocity(
        &self,
        i: usize,
        p: &Vec3,
        st: (f64, f64),
        delta_dot: Option<&[f64]>,
    ) -> Vec3 {
        let p = &self.rings().stretch.physical(p);
        let r_ref = &self.lattice.reference.point;
        if self.lattice.wing_of(i).free_stream_fixed {
            // a wing fixed to the free stream (a tunnel's walls): along x at the
            // airspeed, whatever the angles, rates and gusts
            let airspeed = crate::flight::air_velocity(&self.inputs, r_ref, r_ref).norm();
            return Vec3::new(airspeed, 0.0, 0.0);
        }
        let mut v = crate::flight::air_velocity(&self.inputs, r_ref, p);
        if self.gust_field.is_some() {
            v += self
                .placement
                .vec_to_g(&self.gust_at(&self.placement.to_earth(p)));
        }
        if let (Some(h), Some(dd)) = (&self.lattice.panels[i].hinge, delta_dot) {
            v -= kinematics::hinge_velocity(h, dd, p);
        }
        if let Some(d) = &self.deformation {
            v -= crate::maths::bilinear(&d.velocity[i], st.0, st.1);
        }
        v
    }

    /// The wake's free segments (air-mass frame) in the selected evaluation: a treecode
    /// with opening angle `theta` for the coreless wake (k_wake = 0), else the
    /// vectorised sum (the attached row is added where they are evaluated:
    /// [`Self::wake_induced`], [`Self::wake_velocities`]).
    fn wake_sources(&self, theta: f64) -> Sources {
        match self.evaluation {
            Evaluation::Direct => Sources::Direct(self.wake.segments()),
            Evaluation::Fast if self.settings.k_wake == 0.0 => {
                let forest = self.wake_forest.clone().unwrap_or_else(|| {
                    let trees = self.wake_trees(&[]).into_iter();
                    Arc::new(Forest::new(
                        trees
                            .filter(|(k, _, _)| k.2 == 0)
                            .map(|(_, _, t)| t)
                            .collect(),
                    ))
                });
                Sources::Forest(forest, theta)
            }
            Evaluation::Fast => Sources::Fast(Box::new(self.wake.field())),
        }
    }

    /// The lattice's [`LatticeParts`], made on first use.
    fn parts(&self) -> &LatticeParts {
        self.parts.get_or_init(|| {
            Arc::new(LatticeParts {
                surfaces: Surfaces::of(&self.lattice),
                te_vertices: self.lattice.te_vertices(),
                side_links: Arc::new(influence::SideLinks::of(&self.lattice)),
            })
        })
    }

    /// The surfaces, when wake segments act on the surfaces other than their own
    /// with another core than on their own (k_encounter != k_wake, more than one
    /// surface): the inwash is then summed per shedding surface.
    fn encounter(&self) -> Option<&Surfaces> {
        if self.lattice.wings.len() < 2 || self.settings.k_encounter == self.settings.k_wake {
            return None;
        }
        Some(&self.parts().surfaces).filter(|s| s.any_apart())
    }

    /// The encounter core of the trailing-edge rings' near wakes on the surfaces
    /// other than their own ([`influence::NearWakeEncounter`]): k_encounter,
    /// whatever k_wake (the near wakes are plain on their own surface).
    fn near_wake_encounter(&self) -> Option<influence::NearWakeEncounter> {
        if self.lattice.wings.len() < 2 {
            return None;
        }
        influence::NearWakeEncounter::of(&self.parts().surfaces, self.settings.k_encounter)
    }

    /// The wake's sources of the inwash on the wing ([`Self::wake_induced`]): the
    /// whole wake ([`Self::wake_sources`]), or with an encounter core per shedding
    /// surface its part ([`Wake::of_strips`]) for its own points and, for the
    /// others, the same segments with the surface's core length
    /// ([`Surfaces::eps`]) to be evaluated with the encounter core (in the fast
    /// evaluation of a coreless wake, treecodes built with it,
    /// [`Tree::with_encounter_core`]). Call after [`Self::refresh_wake_forest`].
    fn inwash_sources(&self) -> Inwash {
        let Some(surfaces) = self.encounter() else {
            return Inwash::Whole(self.wake_sources(THETA_INWASH));
        };
        let parts = (0..surfaces.count)
            .map(|t| {
                let keep = |s: usize| surfaces.of_strip[s] == t;
                let part = |eps| self.wake.of_strips(keep, eps);
                let cored = || part(Some(surfaces.eps[t]));
                let (own, cored_free) = match self.evaluation {
                    Evaluation::Direct => (
                        Sources::Direct(part(None).segments()),
                        Sources::Direct(cored().segments()),
                    ),
                    Evaluation::Fast if self.settings.k_wake == 0.0 => {
                        let forest = |level: u8| {
                            let trees = self
                                .wake_blocks
                                .iter()
                                .filter(|(k, _, _)| k.1 == Some(t) && k.2 == level);
                            let trees = trees.map(|(_, _, tree)| tree.clone()).collect();
                            Sources::Forest(Arc::new(Forest::new(trees)), THETA_INWASH)
                        };
                        (forest(0), forest(1))
                    }
                    Evaluation::Fast => (
                        Sources::Fast(Box::new(part(None).field())),
                        Sources::Fast(Box::new(cored().field())),
                    ),
                };
                SurfaceInwash {
                    surface: t,
                    own,
                    cored: cored_free,
                    legs: self.legs_sources(keep, None),
                    legs_cored: self.legs_sources(keep, Some(surfaces.eps[t])),
                }
            })
            .collect();
        Inwash::BySurface(parts)
    }

    /// Makes `wake_forest` the treecodes of the wake as it is (fast evaluation,
    /// wake without core), keeping the trees of unchanged blocks; with an
    /// encounter core ([`Self::encounter`]) they are per shedding surface, with
    /// the encounter-core trees of the inwash on the other surfaces beside them.
    fn refresh_wake_forest(&mut self) {
        if self.evaluation != Evaluation::Fast
            || self.settings.k_wake != 0.0
            || self.wake_forest.is_some()
        {
            return;
        }
        let blocks = self.wake_trees(&self.wake_blocks);
        let trees = blocks
            .iter()
            .filter(|(k, _, _)| k.2 == 0)
            .map(|(_, _, t)| t.clone())
            .collect();
        self.wake_forest = Some(Arc::new(Forest::new(trees)));
        self.wake_blocks = blocks;
    }

    /// The trees of [`Self::refresh_wake_forest`], reusing those of `cached`.
    fn wake_trees(
        &self,
        cached: &[(BlockKey, Arc<Field>, Arc<Tree>)],
    ) -> Vec<(BlockKey, Arc<Field>, Arc<Tree>)> {
        let Some(surfaces) = self.encounter() else {
            return self.wake_block_trees(&self.wake, None, cached);
        };
        let k = self.settings.k_encounter;
        let mut out = Vec::new();
        for t in 0..surfaces.count {
            let part = self.wake.of_strips(|s| surfaces.of_strip[s] == t, None);
            let plain = self.wake_block_trees(&part, Some(t), cached);
            // the part with the surface's core length has the same segments
            // (Wake::of_strips): its trees are the plain ones' encounter twins,
            // kept with them (a kept plain tree comes with its cached segments)
            let cored: Vec<_> = if k > 0.0 {
                plain
                    .par_iter()
                    .map(|(key, field, tree)| {
                        let key = (key.0, key.1, 1);
                        let old = cached
                            .iter()
                            .find(|(c, f, _)| *c == key && Arc::ptr_eq(f, field));
                        let tree = match old {
                            Some((_, _, tree)) => tree.clone(),
                            None => Arc::new(tree.encounter_twin(surfaces.eps[t], k)),
                        };
                        (key, field.clone(), tree)
                    })
                    .collect()
            } else {
                Vec::new()
            };
            out.extend(plain);
            out.extend(cored);
        }
        out
    }

    /// The blocks of `wake` (the whole wake or the part of `surface`) with their
    /// trees (level 0: without core), reusing those of `cached` whose key and
    /// segments are the same. A free wake moves as a whole every step and is one block; a
    /// rigid one is cut into [`WAKE_BLOCK_ROWS`] rows.
    fn wake_block_trees(
        &self,
        wake: &Wake,
        surface: Option<usize>,
        cached: &[(BlockKey, Arc<Field>, Arc<Tree>)],
    ) -> Vec<(BlockKey, Arc<Field>, Arc<Tree>)> {
        let rows = if self.settings.free_wake {
            0
        } else {
            WAKE_BLOCK_ROWS
        };
        wake.blocks(rows)
            .into_par_iter()
            .map(|(block, field)| {
                let key = (block, surface, 0);
                let old = cached
                    .iter()
                    .find(|(c, f, _)| *c == key && f.same_bits(&field));
                match old {
                    Some((_, field, tree)) => (key, field.clone(), tree.clone()),
                    None => {
                        let tree = Arc::new(Tree::new(field.clone(), THETA_INWASH));
                        (key, Arc::new(field), tree)
                    }
                }
            })
            .collect()
    }

    /// The closing legs of a closed wake ([`Wake::closure`], air-mass frame) in the
    /// selected evaluation: a few long segments, outside the treecodes.
    fn closure_sources(&self) -> Sources {
        self.legs_sources(|_| true, None)
    }

    /// [`Self::closure_sources`] of the part of the wake [`Wake::of_strips`] makes
    /// with `keep` and `eps` ([`Wake::closure_of_strips`]).
    fn legs_sources(&self, keep: impl Fn(usize) -> bool, eps: Option<f64>) -> Sources {
        let (d, origin) = (self.free_stream_earth(), self.placement.r0);
        let legs = self.wake.closure_of_strips(keep, eps, &d, &origin);
        match self.evaluation {
            Evaluation::Direct => Sources::Direct(legs),
            Evaluation::Fast => Sources::Fast(Box::new(Field::from_segments(&legs, |p| *p))),
        }
    }

    /// The wake's attached row (air-mass frame) in the selected evaluation; it has a
    /// segment per strip edge only, so no tree.
    fn attached_sources(&self) -> Sources {
        let attached = self.wake.attached();
        match self.evaluation {
            Evaluation::Direct => Sources::Direct(attached),
            Evaluation::Fast => Sources::Fast(Box::new(Field::from_segments(&attached, |p| *p))),
        }
    }

    /// The wing's segments with the current strengths, vertices mapped by `f`.
    fn wing_sources(&self, f: impl Fn(&Vec3) -> Vec3) -> Sources {
        let segments = self.rings().segments(&self.gamma);
        match self.evaluation {
            Evaluation::Direct => Sources::Direct(segments.map(f)),
            Evaluation::Fast => Sources::Fast(Box::new(Field::from_segments(&segments, f))),
        }
    }

    /// Velocity (G) induced by the wake (air-mass frame) at aircraft points `points`
    /// (on the surfaces `on`): its free segments and its closing legs
    /// ([`Wake::closure`]) with the wake core k_wake eps, or with the encounter
    /// core of k_encounter ([`Surfaces::encounter_core`]) on a surface other than
    /// the one that shed them; its attached row without core, like the wing
    /// segments it cancels (wing points, 3.3.6; wake module doc).
    fn wake_induced(&self, points: &[Vec3], on: &[usize], wake: &Inwash) -> Vec<Vec3> {
        if self.wake.ring_rows() == 0 {
            return vec![Vec3::zeros(); points.len()];
        }
        let pe: Vec<Vec3> = points.iter().map(|p| self.placement.to_earth(p)).collect();
        let mut v = self.attached_sources().induced(&pe, 0.0);
        let (k_own, k_other) = (self.settings.k_wake, self.settings.k_encounter);
        let free = |w: &Sources, p: &[Vec3], k: f64| {
            if w.is_empty() {
                vec![Vec3::zeros(); p.len()]
            } else {
                w.induced(p, k)
            }
        };
        let add = |v: &mut [Vec3], a: Vec<Vec3>, b: Vec<Vec3>| {
            for (v, (a, b)) in v.iter_mut().zip(a.iter().zip(&b)) {
                *v += a + b;
            }
        };
        match wake {
            Inwash::Whole(w) => {
                let legs = self.closure_sources().induced(&pe, k_own);
                add(&mut v, free(w, &pe, k_own), legs);
            }
            Inwash::BySurface(parts) => {
                let surfaces = &self.parts().surfaces;
                for part in parts {
                    let w = surfaces.split_induced(&pe, on, part.surface, |p, is_own| {
                        let mut out = vec![Vec3::zeros(); p.len()];
                        if is_own {
                            add(
                                &mut out,
                                free(&part.own, p, k_own),
                                part.legs.induced(p, k_own),
                            );
                            return out;
                        }
                        let legs = |k| part.legs_cored.induced(p, k);
                        if let Sources::Forest(..) = part.cored {
                            // (the treecodes are built with the encounter core)
                            let legs = Surfaces::encounter_core(k_other, legs);
                            add(&mut out, free(&part.cored, p, k_other), legs);
                            return out;
                        }
                        Surfaces::encounter_core(k_other, |k| {
                            let mut out = vec![Vec3::zeros(); p.len()];
                            add(&mut out, free(&part.cored, p, k), legs(k));
                            out
                        })
                    });
                    for (v, w) in v.iter_mut().zip(w) {
                        *v += w;
                    }
                }
            }
        }
        v.iter().map(|v| self.placement.vec_to_g(v)).collect()
    }

    /// [`Self::wake_induced`] at the collocation points and at the load `points`,
    /// each distinct point once (neighbouring panels share their side midpoints).
    fn wake_inwash(&self, points: &[Vec3], wake: &Inwash) -> (Vec<Vec3>, Vec<Vec3>) {
        let colloc = &self.rings().colloc;
        let all: Vec<Vec3> = colloc.iter().chain(points).copied().collect();
        let surfaces = &self.parts().surfaces;
        let on_all: Vec<usize> = surfaces
            .of_panel
            .iter()
            .copied()
            .chain(surfaces.of_load_points())
            .collect();
        let (unique, slot) = influence::distinct(&all);
        let mut on = vec![0; unique.len()];
        for (k, &i) in slot.iter().enumerate().rev() {
            on[i] = on_all[k];
        }
        let v = self.wake_induced(&unique, &on, wake);
        let (a, b) = slot.split_at(colloc.len());
        (
            a.iter().map(|&i| v[i]).collect(),
            b.iter().map(|&i| v[i]).collect(),
        )
    }

    /// Right-hand side (Eq. 3.14): -(v_air + v_wake) . n at every collocation point,
    /// `vw` the wake-induced velocity there.
    fn rhs(&self, vw: &[Vec3], delta_dot: Option<&[f64]>) -> Vec<f64> {
        let rings = self.rings();
        (0..rings.len())
            .map(|i| {
                let strip = &self.lattice.strips[self.lattice.panels[i].strip];
                let st = (strip.colloc_chord, strip.colloc_span);
                let v = self.surface_air_velocity(i, &rings.colloc[i], st, delta_dot) + vw[i];
                -v.dot(&rings.normal[i])
            })
            .collect()
    }

    /// Loads (Eq. 3.15-3.20) with the local velocity at the load `points`, `vw` the
    /// wake-induced velocity there.
    fn panel_loads_with(
        &self,
        flight: &FlightCondition,
        air: &Air,
        points: &[Vec3],
        vw: &[Vec3],
        dsigma: Option<&[f64]>,
        delta_dot: Option<&[f64]>,
    ) -> Result<PanelLoads> {
        let rings = self.rings();
        let wing = match (&self.evaluation, &self.cache().loads) {
            (Evaluation::Fast, Some(w)) => w.velocities(rings, points, &self.gamma),
            _ => {
                let mut v = self.wing_sources(|p| *p).induced(points, 0.0);
                let on = rings.load_point_surfaces();
                let e = rings.near_wake_encounter_sum(0..rings.len(), &self.gamma, points, &on);
                v.iter_mut().zip(&e).for_each(|(v, e)| *v += e);
                v
            }
        };
        const ST: [(f64, f64); 3] = [(0.25, 0.5), (0.75, 1.0), (0.75, 0.0)];
        let velocity: Vec<Vec3> = points
            .iter()
            .enumerate()
            .map(|(k, p)| {
                self.surface_air_velocity(k / 3, p, ST[k % 3], delta_dot) + wing[k] + vw[k]
            })
            .collect();
        let p = loads::compute(
            rings,
            &self.gamma,
            &velocity,
            dsigma,
            air,
            &self.lattice,
            flight,
        );
        check_finite(&p.loads)?;
        Ok(p)
    }

    /// Velocity (earth axes) induced at the wake's `points` by the wing and the
    /// wake's attached row, both with the wing core k_wing (the attached row by the
    /// rule of the wing segments it cancels). The fast evaluation puts them in one
    /// treecode with that core ([`Tree::with_core`]), its opening angle growing
    /// with the distance from the aircraft like the wake's own.
    fn wing_at_wake(&self, points: &[Vec3]) -> Vec<Vec3> {
        let k = self.settings.k_wing;
        let wing = self.wing_sources(|p| self.placement.to_earth(p));
        match (&self.evaluation, wing) {
            (Evaluation::Fast, Sources::Fast(wing)) => {
                let attached = Field::from_segments(&self.wake.attached(), |p| *p);
                let tree = Tree::with_core(wing.chain(&attached), THETA_WING_AT_WAKE, k);
                Forest::new(vec![Arc::new(tree)]).induced_growing(
                    points,
                    THETA_WING_AT_WAKE,
                    &self.placement.r0,
                    self.lattice.reference.span,
                    THETA_WING_AT_WAKE_MAX,
                )
            }
            (_, wing) => {
                let attached = self.attached_sources().induced(points, k);
                let v = wing.induced(points, k);
                v.iter().zip(&attached).map(|(a, b)| a + b).collect()
            }
        }
    }

    /// How often the free wake's convection evaluates each vertex row now
    /// ([`Wake::rates`]): in the fast evaluation the merged rows at their weights
    /// up to [`CONVECTION_MAX_RATE`] and every row beyond
    /// [`CONVECTION_SLOW_SPANS`] at least every second step; in the direct one
    /// every row at every step.
    pub fn convection_rates(&self) -> Rates {
        let origin = &self.placement.r0;
        match self.evaluation {
            Evaluation::Fast => {
                let far = CONVECTION_SLOW_SPANS * self.lattice.reference.span;
                self.wake.rates(CONVECTION_MAX_RATE, origin, far)
            }
            Evaluation::Direct => self.wake.rates(1, origin, f64::INFINITY),
        }
    }

    /// Velocities of the free wake's vertices in the air-mass frame (struct doc:
    /// the uniform wind carries the frame, so it is not among them) at the
    /// current time: the induced part evaluated at the rows due
    /// ([`Wake::due_rows`], every row in the direct evaluation), held for the
    /// others ([`Wake::hold`]), plus the discrete gust at every vertex.
    fn wake_velocities(&mut self, flight: &FlightCondition) -> Result<Vec<Vec3>> {
        let rates = self.convection_rates();
        let due = self.wake.due_rows(&rates);
        let fresh = self.induced_at_wake(&self.wake.vertices_of(&due), flight)?;
        let mut out = self.wake.hold(&due, &fresh, &rates);
        // free-wake vertices see the discrete gust where they are
        if self.gust_field.is_some() {
            let all = self.wake.vertices();
            for (v, p) in out.iter_mut().zip(&all) {
                *v += self.gust_at(p);
            }
        }
        Ok(out)
    }

    /// Velocity (earth axes) the wing and the wake induce at the wake's
    /// `points`, checked against a blow-up of the free wake.
    fn induced_at_wake(&self, points: &[Vec3], flight: &FlightCondition) -> Result<Vec<Vec3>> {
        let wake = self.wake_sources(THETA_CONVECTION);
        let vwing = self.wing_at_wake(points);
        let vwake = match &wake {
            Sources::Forest(forest, theta) => forest.induced_growing(
                points,
                *theta,
                &self.placement.r0,
                self.lattice.reference.span,
                THETA_CONVECTION_MAX,
            ),
            _ => wake.induced(points, self.settings.k_wake),
        };
        let legs = self.closure_sources().induced(points, self.settings.k_wake);
        let limit = WAKE_BLOWUP * flight.airspeed;
        let mut out = Vec::with_capacity(points.len());
        for ((a, b), c) in vwing.iter().zip(&vwake).zip(&legs) {
            let v = a + b + c;
            let speed = v.norm();
            if speed.is_nan() || speed >= limit {
                return Err(Error::Solver(format!(
                    "the free wake is blowing up (induced velocity {:.3e} m/s at a wake vertex, \
                     airspeed {:.3} m/s); use larger core factors k_wing/k_wake (thesis 3.3.6), \
                     a rigid wake or a different time step",
                    v.norm(),
                    flight.airspeed
                )));
            }
            out.push(v);
        }
        Ok(out)
    }
}
