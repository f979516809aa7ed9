//! The aircraft file (TOML, README "Your own aircraft"): serde model, validation and the
//! public [`Aircraft`] handle.
//!
//! Wings are made of partitions as in Tornado and the thesis (3.2.1-3.2.4). Every number
//! is checked after parsing (finite, in range, no partition folding back over itself),
//! and every error is one line naming the file, the key and the line.

use super::airfoil::{parse_spec, AirfoilSpec, Camber};
use super::source::{KeyPath, Source};
use crate::error::{Error, Result};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Nominal airspeed when the file has no `speed` key [m/s].
pub const DEFAULT_SPEED: f64 = 30.0;

/// Upper bound on the number of panels of an aircraft: the dense influence matrix of
/// 10 000 panels already takes 800 MB, so larger counts are almost surely typing errors
/// and are refused before any memory is allocated for them.
pub const MAX_PANELS: usize = 10_000;

/// Range of every length of the file (chords, spans, coordinates) [m]. Outside it a
/// value is a typing error or a unit mix-up, and in floating point it degenerates: a
/// span of 1e-300 m gives panels of zero area, a coordinate of 1e300 m swallows the
/// chord added to it. Refused with the key and its line rather than as a degenerate
/// panel later.
pub const LENGTH_RANGE: (f64, f64) = (1e-6, 1e6);

/// Smallest part of the chord a control or the fixed part ahead of it may take: below
/// it the panels of that part are slivers whose vortex rings the solver cannot resolve.
pub const MIN_CHORD_FRACTION: f64 = 1e-3;

/// Spacing of panel edges along the chord or the span.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    /// Equal panels.
    #[default]
    Linear,
    /// `(1 - cos(pi t)) / 2`: dense at both ends.
    Cosine,
    /// `sin(pi t / 2)`: dense at the outer end (the tip for spanwise spacing).
    Halfsine,
}

impl Spacing {
    /// Position of parameter `t` in [0, 1] under this law.
    pub fn at(self, t: f64) -> f64 {
        match self {
            Spacing::Linear => t,
            Spacing::Cosine => 0.5 * (1.0 - (std::f64::consts::PI * t).cos()),
            Spacing::Halfsine => (std::f64::consts::FRAC_PI_2 * t).sin(),
        }
    }

    /// `n + 1` edge positions from exactly 0 to exactly 1, at equal steps of the
    /// parameter.
    pub fn points(self, n: usize) -> Vec<f64> {
        self.points_in(n, WHOLE_LAW)
    }

    /// The law's value at parameter `u` of its part `[u0, u1]`, rescaled to run
    /// from 0 at `u0` to 1 at `u1`.
    fn at_in(self, u: f64, [u0, u1]: [f64; 2]) -> f64 {
        let (a, b) = (self.at(u0), self.at(u1));
        (self.at(u) - a) / (b - a)
    }

    /// `n + 1` edge positions from exactly 0 to exactly 1 at equal steps of the
    /// parameter over the part `range` of the law ([`PartitionFile::spanwise_range`]),
    /// rescaled to run from 0 to 1.
    pub fn points_in(self, n: usize, range: [f64; 2]) -> Vec<f64> {
        let [u0, u1] = range;
        (0..=n)
            .map(|i| match i {
                0 => 0.0,
                _ if i == n => 1.0,
                _ => self.at_in(u0 + (u1 - u0) * i as f64 / n as f64, range),
            })
            .collect()
    }

    /// Where the collocation points of panel `i` of `n` sit, as a fraction of its
    /// width: at the law's value of the middle parameter `(i + 1/2) / n`. For a
    /// smooth law this is the position that keeps the lattice second-order accurate
    /// on a stretched grid (the control-point rule of AVL's spacing routines); for
    /// equal panels it is the geometric middle.
    pub fn colloc_fraction(self, i: usize, n: usize) -> f64 {
        self.colloc_fraction_in(i, n, WHOLE_LAW)
    }

    /// [`Spacing::colloc_fraction`] on the part `range` of the law (the middle
    /// parameter of panel `i` within that part).
    pub fn colloc_fraction_in(self, i: usize, n: usize, range: [f64; 2]) -> f64 {
        let e = self.points_in(n, range);
        let (a, b) = (e[i], e[i + 1]);
        let [u0, u1] = range;
        let mid = u0 + (u1 - u0) * (i as f64 + 0.5) / n as f64;
        (self.at_in(mid, range) - a) / (b - a)
    }
}

/// The whole spacing law's parameter range (a partition's own law).
pub const WHOLE_LAW: [f64; 2] = [0.0, 1.0];

fn default_taper() -> f64 {
    1.0
}
fn default_airfoil() -> String {
    "flat".to_string()
}

/// The whole file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct AircraftFile {
    pub name: String,
    /// Nominal airspeed [m/s].
    pub speed: Option<f64>,
    pub reference: Option<ReferenceFile>,
    #[serde(default)]
    pub wing: Vec<WingFile>,
}

/// `[reference]`: S_ref, c_ref, b_ref and the moment reference point.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ReferenceFile {
    pub area: f64,
    pub chord: f64,
    pub span: f64,
    pub point: [f64; 3],
}

/// `[[wing]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WingFile {
    pub name: String,
    /// Mirrored about y = 0 (default false: a wing is built as written, like a fin).
    #[serde(default)]
    pub symmetric: bool,
    /// Leading edge of the root chord (before the incidence rotation) [m].
    #[serde(default)]
    pub apex: [f64; 3],
    pub root_chord: f64,
    /// Root incidence [deg], leading edge up, about the root quarter chord.
    #[serde(default)]
    pub incidence: f64,
    /// The incidence and the partitions' twist turn the collocation normals
    /// instead of the sections (default false): the surface stays in the plane of
    /// the untwisted chords, as AVL models `Ainc`, so that a root section placed
    /// on a body's side edge stays on it ([`crate::lattice::Panel::camber_tilt`]).
    /// Set by `uvlm import-avl`.
    #[serde(default)]
    pub incidence_in_normals: bool,
    /// The wing sees the free stream along x at the airspeed whatever the flight
    /// angles and rates (default false): a wind tunnel's walls or a ground board
    /// fixed to the model, as AVL's NOALBE.
    #[serde(default)]
    pub free_stream_fixed: bool,
    /// The wing's forces count in the totals (default true; false for a tunnel's
    /// walls, as AVL's NOLOAD). Its induction counts either way.
    #[serde(default = "yes")]
    pub in_totals: bool,
    #[serde(default = "default_airfoil")]
    pub root_airfoil: String,
    /// Lift-slope factor of the root section (AVL's CLAF): the section's lift slope is
    /// this times the thin-airfoil 2 pi, by the collocation points' chordwise place
    /// (see [`crate::lattice::Strip::colloc_chord`]).
    #[serde(default = "one")]
    pub root_lift_slope_factor: f64,
    pub chordwise_panels: usize,
    #[serde(default)]
    pub chordwise_spacing: Spacing,
    #[serde(default)]
    pub partition: Vec<PartitionFile>,
}

/// `[[wing.partition]]`, root to tip.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PartitionFile {
    /// Length in the partition's own plane, perpendicular to x [m].
    pub span: f64,
    #[serde(default = "default_taper")]
    pub taper: f64,
    /// Quarter-chord sweep [deg].
    #[serde(default)]
    pub sweep: f64,
    /// Dihedral [deg] (absolute, not relative to the previous partition).
    #[serde(default)]
    pub dihedral: f64,
    /// Tip incidence relative to the partition root [deg], leading edge up.
    #[serde(default)]
    pub twist: f64,
    /// Defaults to the partition's root airfoil.
    pub tip_airfoil: Option<String>,
    /// Lift-slope factor of the tip section (default: the partition root's).
    pub tip_lift_slope_factor: Option<f64>,
    pub spanwise_panels: usize,
    #[serde(default)]
    pub spanwise_spacing: Spacing,
    /// The part `[u0, u1]` of the spacing law's parameter (0 to 1) that this
    /// partition's panels take (default: all of it): its edges are the law's values at
    /// `u0 + (u1 - u0) m / n`, rescaled to run from the partition's root to its tip, its
    /// collocation points at the middle parameters. Consecutive ranges continue one
    /// law over several partitions, as AVL's surface-wide `Nspanwise Sspace` does.
    pub spanwise_spacing_range: Option<[f64; 2]>,
    /// `[[wing.partition.control]]`: the controls of this partition (one table, or an
    /// array of tables for several controls).
    #[serde(default, deserialize_with = "one_or_many")]
    pub control: Vec<ControlFile>,
}

/// A single table or an array of tables (read through `toml::Value`, so that an error
/// inside one names the field, as for any other table).
fn one_or_many<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Vec<ControlFile>, D::Error> {
    use serde::de::Error as _;
    let one = |v: toml::Value| ControlFile::deserialize(v).map_err(D::Error::custom);
    match toml::Value::deserialize(d)? {
        toml::Value::Array(items) => items.into_iter().map(one).collect(),
        table => Ok(vec![one(table)?]),
    }
}

fn yes() -> bool {
    true
}

fn one() -> f64 {
    1.0
}

/// A control surface over the whole partition: a trailing-edge flap (the part aft of
/// the hinge rotates), a leading-edge device (`leading_edge`: the part ahead of it
/// rotates) or, with `chord_fraction = 1`, an all-moving surface (the whole section
/// rotates about the hinge at its leading edge). Controls of one partition on the same
/// hinge add their deflections, as AVL does.
///
/// Sign: without `hinge_vector`, positive `delta_<name>` puts the trailing edge down on
/// a horizontal surface (the right-hand one on an `antisymmetric` pair) and to -y
/// (left) on a vertical one. With `hinge_vector` it is AVL's rule: positive is a
/// right-hand rotation about that vector by `gain * delta`; the mirror half of a
/// symmetric wing turns the mirrored way (-1 times that with `antisymmetric`, AVL's
/// SgnDup = -1).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ControlFile {
    pub name: String,
    /// Part of the chord that moves, at the partition root (from the trailing edge, or
    /// from the leading edge with `leading_edge`).
    pub chord_fraction: f64,
    /// The same at the partition tip (default: `chord_fraction`); the hinge is the
    /// straight line between the two.
    pub tip_chord_fraction: Option<f64>,
    pub chordwise_panels: usize,
    #[serde(default)]
    pub antisymmetric: bool,
    #[serde(default)]
    pub leading_edge: bool,
    /// Deflection per unit `delta_<name>` (AVL's control gain).
    #[serde(default = "one")]
    pub gain: f64,
    /// Direction of the hinge axis for the sign of the rotation, aircraft axes.
    pub hinge_vector: Option<[f64; 3]>,
}

impl WingFile {
    /// Lift-slope factors of the wing's sections: root first, then each partition's
    /// tip (a missing tip value repeats the partition root's).
    pub fn lift_slope_factors(&self) -> Vec<f64> {
        let mut out = vec![self.root_lift_slope_factor];
        for p in &self.partition {
            let last = out[out.len() - 1];
            out.push(p.tip_lift_slope_factor.unwrap_or(last));
        }
        out
    }
}

impl PartitionFile {
    /// The part of the spacing law this partition's panels take
    /// ([`PartitionFile::spanwise_spacing_range`], default the whole law).
    pub fn spanwise_range(&self) -> [f64; 2] {
        self.spanwise_spacing_range.unwrap_or(WHOLE_LAW)
    }
}

impl ControlFile {
    /// Chord fraction of the hinge (from the leading edge) at span fraction `eta`.
    pub fn hinge_at(&self, eta: f64) -> f64 {
        let root = self.chord_fraction;
        let f = root + eta * (self.tip_chord_fraction.unwrap_or(root) - root);
        if self.leading_edge {
            f
        } else {
            1.0 - f
        }
    }

    /// An all-moving surface: the whole chord rotates.
    pub fn all_moving(&self) -> bool {
        self.chord_fraction == 1.0 && self.tip_chord_fraction.is_none_or(|t| t == 1.0)
    }
}

/// A validated aircraft: the file model plus the camber lines of its airfoils.
#[derive(Debug, Clone)]
pub struct Aircraft {
    pub(crate) file: AircraftFile,
    /// Camber lines per wing: root first, then each partition's tip.
    pub(crate) cambers: Vec<Vec<Camber>>,
    resources: Vec<PathBuf>,
    label: String,
}

impl Aircraft {
    /// Reads and validates an aircraft file; airfoil files are relative to its folder.
    pub fn from_file(path: &Path) -> Result<Aircraft> {
        let text = super::source::read_text(path)
            .map_err(|e| Error::Input(format!("{}: cannot read: {e}", path.display())))?;
        let base = path.parent().unwrap_or(Path::new("."));
        Aircraft::from_str(&text, base, &path.display().to_string())
    }

    /// Parses and validates aircraft text; `base_dir` resolves airfoil files and `label`
    /// names the source in error messages.
    #[allow(clippy::should_implement_trait)]
    pub fn from_str(text: &str, base_dir: &Path, label: &str) -> Result<Aircraft> {
        let src = Source::parse(text, label).map_err(Error::Input)?;
        let file: AircraftFile = toml::from_str(text)
            .map_err(|e| Error::Input(src.message_at(e.span(), None, e.message())))?;
        validate(&file, &src).map_err(Error::Geometry)?;
        let mut cambers = Vec::with_capacity(file.wing.len());
        let mut resources: Vec<PathBuf> = Vec::new();
        for (wi, w) in file.wing.iter().enumerate() {
            let wp = KeyPath::default().key("wing").index(wi);
            let mut list = Vec::with_capacity(w.partition.len() + 1);
            let mut current = (w.root_airfoil.clone(), wp.key("root_airfoil"));
            let mut keys = vec![current.clone()];
            for (pi, p) in w.partition.iter().enumerate() {
                if let Some(t) = &p.tip_airfoil {
                    current = (t.clone(), wp.key("partition").index(pi).key("tip_airfoil"));
                }
                keys.push(current.clone());
            }
            for (name, path) in keys {
                let spec =
                    parse_spec(&name).map_err(|e| Error::Input(src.message_for(&path, &e)))?;
                let camber = spec
                    .camber(base_dir)
                    .map_err(|e| Error::Input(src.message_for(&path, &e)))?;
                if let AirfoilSpec::File(f) = spec {
                    let f = PathBuf::from(f);
                    if !resources.contains(&f) {
                        resources.push(f);
                    }
                }
                list.push(camber);
            }
            cambers.push(list);
        }
        Ok(Aircraft {
            file,
            cambers,
            resources,
            label: label.to_string(),
        })
    }

    /// The file's label (its path, or the label given to [`Aircraft::from_str`]), which
    /// messages about the aircraft start with.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// The aircraft's `name`.
    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// Nominal airspeed [m/s]: the top-level `speed`, default [`DEFAULT_SPEED`].
    pub fn speed(&self) -> f64 {
        self.file.speed.unwrap_or(DEFAULT_SPEED)
    }

    /// Airfoil files the aircraft reads, as written in the file (relative to its folder).
    pub fn resource_files(&self) -> Vec<PathBuf> {
        self.resources.clone()
    }

    /// Control names in the order of [`Lattice::controls`] (first appearance in the file).
    pub fn control_names(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for w in &self.file.wing {
            for p in &w.partition {
                for c in &p.control {
                    if !names.contains(&c.name) {
                        names.push(c.name.clone());
                    }
                }
            }
        }
        names
    }
}

/// Checks every value of the file; the error names the key and its line.
fn validate(f: &AircraftFile, src: &Source<'_>) -> std::result::Result<(), String> {
    let root = KeyPath::default();
    let err = |path: &KeyPath, msg: String| Err(src.message_for(path, &msg));
    let positive = |path: &KeyPath, v: f64, what: &str| -> std::result::Result<(), String> {
        if !v.is_finite() || v <= 0.0 {
            return err(
                path,
                format!("{what} must be a positive finite number (got {v})"),
            );
        }
        Ok(())
    };
    let finite = |path: &KeyPath, v: f64| -> std::result::Result<(), String> {
        if !v.is_finite() {
            return err(path, format!("must be a finite number (got {v})"));
        }
        Ok(())
    };
    let (lo, hi) = LENGTH_RANGE;
    let length = |path: &KeyPath, v: f64, what: &str| -> std::result::Result<(), String> {
        positive(path, v, what)?;
        if !(lo..=hi).contains(&v) {
            return err(
                path,
                format!("{what} must lie between {lo:e} m and {hi:e} m (got {v} m)"),
            );
        }
        Ok(())
    };
    let coordinate = |path: &KeyPath, v: f64| -> std::result::Result<(), String> {
        finite(path, v)?;
        if v.abs() > hi {
            return err(
                path,
                format!("coordinates must lie within +-{hi:e} m (got {v} m)"),
            );
        }
        Ok(())
    };
    if f.name.trim().is_empty() {
        return err(&root.key("name"), "the aircraft name is empty".into());
    }
    if let Some(s) = f.speed {
        positive(&root.key("speed"), s, "the nominal airspeed")?;
    }
    if let Some(r) = &f.reference {
        let rp = root.key("reference");
        positive(&rp.key("area"), r.area, "the reference area")?;
        if !(lo * lo..=hi * hi).contains(&r.area) {
            return err(
                &rp.key("area"),
                format!(
                    "the reference area must lie between {:e} m^2 and {:e} m^2 (got {} m^2)",
                    lo * lo,
                    hi * hi,
                    r.area
                ),
            );
        }
        length(&rp.key("chord"), r.chord, "the reference chord")?;
        length(&rp.key("span"), r.span, "the reference span")?;
        for (i, v) in r.point.iter().enumerate() {
            coordinate(&rp.key("point").index(i), *v)?;
        }
    }
    if f.wing.is_empty() {
        return err(
            &root,
            "the aircraft has no lifting surface (no [[wing]]): nothing for the vortex \
             lattice to solve"
                .into(),
        );
    }
    let mut panels: usize = 0;
    for (wi, w) in f.wing.iter().enumerate() {
        let wp = root.key("wing").index(wi);
        if w.name.trim().is_empty() {
            return err(&wp.key("name"), "the wing name is empty".into());
        }
        for (i, v) in w.apex.iter().enumerate() {
            coordinate(&wp.key("apex").index(i), *v)?;
        }
        length(&wp.key("root_chord"), w.root_chord, "the root chord")?;
        finite(&wp.key("incidence"), w.incidence)?;
        if w.chordwise_panels == 0 {
            return err(&wp.key("chordwise_panels"), "must be at least 1".into());
        }
        if w.partition.is_empty() {
            return err(&wp, format!("wing '{}' has no [[wing.partition]]", w.name));
        }
        let mut incidence = w.incidence;
        let mut chord = w.root_chord;
        check_incidence(incidence).or_else(|m| err(&wp.key("incidence"), m))?;
        check_lift_slope(w.root_lift_slope_factor)
            .or_else(|m| err(&wp.key("root_lift_slope_factor"), m))?;
        for (pi, p) in w.partition.iter().enumerate() {
            let pp = wp.key("partition").index(pi);
            length(&pp.key("span"), p.span, "the partition span")?;
            positive(&pp.key("taper"), p.taper, "the taper ratio")?;
            chord *= p.taper;
            length(
                &pp.key("taper"),
                chord,
                "the tip chord (root chord times the tapers)",
            )?;
            finite(&pp.key("sweep"), p.sweep)?;
            finite(&pp.key("dihedral"), p.dihedral)?;
            finite(&pp.key("twist"), p.twist)?;
            if p.sweep.abs() >= 85.0 {
                return err(
                    &pp.key("sweep"),
                    format!("|sweep| must be below 85 deg (got {}): the partition would fold along the flow", p.sweep),
                );
            }
            if p.dihedral.abs() > 90.0 {
                return err(
                    &pp.key("dihedral"),
                    format!("|dihedral| must not exceed 90 deg (got {}): the partition would fold back over itself", p.dihedral),
                );
            }
            if let Some(prev) = pi.checked_sub(1).map(|i| &w.partition[i]) {
                if (p.dihedral - prev.dihedral).abs() > 179.0 {
                    return err(
                        &pp.key("dihedral"),
                        format!(
                            "dihedral {} deg after {} deg turns the wing back by more than 179 deg: the partition would fold over the previous one",
                            p.dihedral, prev.dihedral
                        ),
                    );
                }
            }
            incidence += p.twist;
            check_incidence(incidence).or_else(|m| err(&pp.key("twist"), m))?;
            if p.spanwise_panels == 0 {
                return err(&pp.key("spanwise_panels"), "must be at least 1".into());
            }
            if let Some([u0, u1]) = p.spanwise_spacing_range {
                if !(0.0 <= u0 && u0 < u1 && u1 <= 1.0) {
                    return err(
                        &pp.key("spanwise_spacing_range"),
                        format!("[{u0}, {u1}] must satisfy 0 <= u0 < u1 <= 1"),
                    );
                }
            }
            if let Some(f) = p.tip_lift_slope_factor {
                check_lift_slope(f).or_else(|m| err(&pp.key("tip_lift_slope_factor"), m))?;
            }
            let mut rows = w.chordwise_panels;
            for (ci, c) in p.control.iter().enumerate() {
                let cp = pp.key("control").index(ci);
                rows = rows.saturating_add(check_control(p, ci, c, &cp, src)?);
            }
            let count = rows
                .saturating_mul(p.spanwise_panels)
                .saturating_mul(if w.symmetric { 2 } else { 1 });
            panels = panels.saturating_add(count);
            if panels > MAX_PANELS {
                return err(
                    &pp.key("spanwise_panels"),
                    format!("the aircraft would have more than {MAX_PANELS} panels"),
                );
            }
        }
        if w.symmetric {
            check_symmetric_halves(w).or_else(|m| err(&wp, m))?;
        }
    }
    Ok(())
}

/// Checks control `ci` of partition `p`; returns the chordwise panels it adds.
fn check_control(
    p: &PartitionFile,
    ci: usize,
    c: &ControlFile,
    cp: &KeyPath,
    src: &Source<'_>,
) -> std::result::Result<usize, String> {
    let err = |path: &KeyPath, msg: String| Err(src.message_for(path, &msg));
    if c.name.trim().is_empty()
        || !c
            .name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
    {
        return err(
            &cp.key("name"),
            format!("control name '{}' must be non-empty letters, digits or '_' (it becomes the FMU input delta_<name>)", c.name),
        );
    }
    let f = MIN_CHORD_FRACTION;
    for (key, v) in [
        ("chord_fraction", Some(c.chord_fraction)),
        ("tip_chord_fraction", c.tip_chord_fraction),
    ] {
        let Some(v) = v else { continue };
        // 1 exactly is an all-moving surface; else a fixed part must remain.
        if !((v >= f && v <= 1.0 - f) || (v == 1.0 && !c.leading_edge)) {
            return err(
                &cp.key(key),
                format!(
                    "must lie between {f} and {} to leave panels that can be solved, or be 1 (all-moving) on a trailing-edge control (got {v})",
                    1.0 - f
                ),
            );
        }
    }
    if c.all_moving() != (c.chord_fraction == 1.0) {
        return err(
            &cp.key("tip_chord_fraction"),
            "an all-moving control (chord_fraction = 1) must be all-moving at the tip too".into(),
        );
    }
    if !c.gain.is_finite() {
        return err(&cp.key("gain"), format!("must be finite (got {})", c.gain));
    }
    if let Some(h) = c.hinge_vector {
        let n = h.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !(n.is_finite() && n > 0.0) {
            return err(
                &cp.key("hinge_vector"),
                format!("must be a finite nonzero vector (got {h:?})"),
            );
        }
    }
    if c.chordwise_panels == 0 {
        return err(&cp.key("chordwise_panels"), "must be at least 1".into());
    }
    // Controls of one partition either share a hinge (one side, same fractions) or
    // sit on opposite edges; the chordwise layout has one hinge at each edge.
    for (other, d) in p.control.iter().enumerate().take(ci) {
        if d.leading_edge != c.leading_edge {
            continue;
        }
        if d.name == c.name {
            return err(
                &cp.key("name"),
                format!("control '{}' is given twice on this partition", c.name),
            );
        }
        let same = d.chord_fraction == c.chord_fraction
            && d.tip_chord_fraction == c.tip_chord_fraction
            && d.chordwise_panels == c.chordwise_panels;
        if !same {
            return err(
                &cp.key("chord_fraction"),
                format!("controls '{}' and '{}' (control {other}) are on the same edge of the partition with different hinges or panels: controls on one edge share their hinge", d.name, c.name),
            );
        }
        return Ok(0);
    }
    if c.all_moving() && p.control.iter().any(|d| d.leading_edge) {
        return err(
            &cp.key("chord_fraction"),
            "an all-moving control leaves no room for a leading-edge device".into(),
        );
    }
    Ok(c.chordwise_panels)
}

/// A lift-slope factor keeps the collocation points inside their panels: 0.25 + 0.5 f
/// strictly between the vortex at 1/4 and the panel's end.
fn check_lift_slope(f: f64) -> std::result::Result<(), String> {
    if !(f > 0.0 && f < 1.5) {
        return Err(format!(
            "the lift-slope factor must lie strictly between 0 and 1.5 (got {f}): the collocation points would leave their panels"
        ));
    }
    Ok(())
}

/// The chord must not flip: local incidence (root incidence plus accumulated twist)
/// strictly between -90 and 90 deg.
fn check_incidence(deg: f64) -> std::result::Result<(), String> {
    if deg.abs() >= 90.0 {
        return Err(format!(
            "the local incidence reaches {deg} deg: the chord would flip (|incidence| must stay below 90 deg)"
        ));
    }
    Ok(())
}

/// A symmetric wing's right half must stay on its side of the symmetry plane (else the
/// mirrored halves overlap): every section outboard of the root has y > 0.
fn check_symmetric_halves(w: &WingFile) -> std::result::Result<(), String> {
    if w.apex[1] < 0.0 {
        return Err(format!(
            "symmetric wing '{}' has its apex at y = {} < 0: the halves would overlap",
            w.name, w.apex[1]
        ));
    }
    let mut y = w.apex[1];
    for (i, p) in w.partition.iter().enumerate() {
        y += p.span * p.dihedral.to_radians().cos();
        if y <= 1e-9 * p.span {
            return Err(format!(
                "symmetric wing '{}': partition {i} ends on the symmetry plane (dihedral {} deg): the mirrored halves would overlap",
                w.name, p.dihedral
            ));
        }
    }
    Ok(())
}
