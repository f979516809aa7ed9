//! Import of AVL geometry files (`.avl`, Drela & Youngren) into the aircraft TOML format.
//!
//! AVL describes a lifting surface by a list of sections (leading-edge point, chord,
//! incidence, airfoil); the aircraft format describes a wing by its root section and
//! partitions (span, dihedral, quarter-chord sweep, taper, twist) as Tornado does
//! (thesis 3.2.1-3.2.4). Both use the same axes (x aft, y right, z up), so the
//! conversion turns each pair of consecutive sections into one partition.
//!
//! Geometry is matched on the section leading edges and chords: the converted wing has
//! its section leading edges exactly at AVL's `Xle Yle Zle` and its chords equal to
//! AVL's `Chord` (after `SCALE` and `TRANSLATE`), their chords along x as AVL's: AVL's
//! `Ainc` turns the normals, not the sections, and the converted wings say so
//! (`incidence_in_normals`), so that a wing's root placed on a body's side edge stays
//! on it and the wing's wake begins where the edge ends
//! ([`crate::lattice::Lattice::te_sources`]).
//!
//! Every geometry keyword of AVL is read (docs/avl.md has the table): SURFACE,
//! COMPONENT/INDEX (ignored), YDUPLICATE 0, SCALE (zero Y or Z factors flatten), TRANSLATE,
//! ANGLE/AINC, SECTION with or without counts, NACA (4 digits), AFILE (its chord-line
//! angle added to the incidence), CLAF (the lift-slope factor), CONTROL (gain, Xhinge of
//! a flap, an all-moving surface or a leading-edge device, hinge vector, SgnDup; controls
//! on one hinge share it), iYsym = 1 (every surface mirrored). Read with a warning: BODY
//! (not modelled), iZsym (free air), NOWAKE, CDp, CDCL, DESIGN. NOALBE and NOLOAD (a
//! wind tunnel's walls) become `free_stream_fixed` and `in_totals = false`. Refused,
//! naming the line: inline AIRFOIL coordinates, other NACA series, YDUPLICATE about
//! another plane, iYsym = -1. Nested trailing-edge (or leading-edge) controls on
//! one interval share the first one's hinge, with a warning.

use crate::error::{Error, Result};
use crate::geometry::{Spacing, WHOLE_LAW};
use crate::maths::Vec3;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Result of a conversion: the aircraft file text and what was dropped on the way.
#[derive(Debug, Clone)]
pub struct Conversion {
    /// The aircraft file (TOML).
    pub toml: String,
    /// What was not converted, one line each.
    pub warnings: Vec<String>,
}

/// Convert the AVL file `path`; AFILE paths are rewritten relative to `output_dir`
/// (the folder of the TOML file to be written).
pub fn convert_file(path: &Path, output_dir: &Path) -> Result<Conversion> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::Input(format!("cannot read {}: {e}", path.display())))?;
    let avl_dir = path.parent().unwrap_or(Path::new("."));
    convert(&text, avl_dir, output_dir, &path.display().to_string())
}

/// Convert AVL text. `avl_dir` is the folder AFILE names are relative to,
/// `output_dir` the folder of the TOML file (airfoil paths are written relative to
/// it, or absolute when no relative path exists), `label` names the input in error
/// messages.
pub fn convert(text: &str, avl_dir: &Path, output_dir: &Path, label: &str) -> Result<Conversion> {
    let mut parser = Parser::new(text, label);
    let file = parser.parse()?;
    let mut warnings = parser.warnings;
    let mut surfaces = file.surfaces;
    for s in &mut surfaces {
        s.intervals = spanwise_intervals(s)
            .map_err(|(line, m)| Error::Input(format!("{label}, line {line}: {m}")))?;
    }
    let mut wings = Vec::new();
    for surface in surfaces.iter().flat_map(outward_runs) {
        wings.push(surface_to_wing(
            &surface,
            avl_dir,
            output_dir,
            label,
            &mut warnings,
        )?);
    }
    let aircraft = AircraftOut {
        name: file.title.clone(),
        reference: ReferenceOut {
            area: file.sref,
            chord: file.cref,
            span: file.bref,
            point: file.xyz_ref,
        },
        wing: wings,
    };
    let body = toml::to_string(&aircraft)
        .map_err(|e| Error::Other(format!("cannot write the aircraft TOML: {e}")))?;
    let none = if aircraft.wing.is_empty() {
        "# No lifting surface: the AVL file has no SURFACE (BODYs only, not modelled), so\n\
         # there is nothing for the vortex lattice to solve.\n"
    } else {
        ""
    };
    let toml = format!(
        "# Converted from the AVL file {label} by `uvlm import-avl`.\n\
         # Section leading edges and chords are AVL's; sweep is of the quarter chord.\n{none}{body}"
    );
    Ok(Conversion { toml, warnings })
}

// ---------------------------------------------------------------------------------
// Output format (the aircraft TOML of `Aircraft`)

#[derive(Serialize)]
struct AircraftOut {
    name: String,
    reference: ReferenceOut,
    wing: Vec<WingOut>,
}

#[derive(Serialize)]
struct ReferenceOut {
    area: f64,
    chord: f64,
    span: f64,
    point: [f64; 3],
}

#[derive(Serialize)]
struct WingOut {
    name: String,
    symmetric: bool,
    apex: [f64; 3],
    root_chord: f64,
    incidence: f64,
    incidence_in_normals: bool,
    #[serde(skip_serializing_if = "is_false")]
    free_stream_fixed: bool,
    #[serde(skip_serializing_if = "is_true")]
    in_totals: bool,
    root_airfoil: String,
    #[serde(skip_serializing_if = "is_one")]
    root_lift_slope_factor: f64,
    chordwise_panels: usize,
    chordwise_spacing: String,
    partition: Vec<PartitionOut>,
}

#[derive(Serialize)]
struct PartitionOut {
    span: f64,
    taper: f64,
    sweep: f64,
    dihedral: f64,
    twist: f64,
    tip_airfoil: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    tip_lift_slope_factor: Option<f64>,
    spanwise_panels: usize,
    spanwise_spacing: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    spanwise_spacing_range: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    control: Vec<ControlOut>,
}

fn is_one(v: &f64) -> bool {
    *v == 1.0
}

fn is_false(v: &bool) -> bool {
    !*v
}

fn is_true(v: &bool) -> bool {
    *v
}

#[derive(Serialize)]
struct ControlOut {
    name: String,
    chord_fraction: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    tip_chord_fraction: Option<f64>,
    chordwise_panels: usize,
    antisymmetric: bool,
    leading_edge: bool,
    gain: f64,
    hinge_vector: [f64; 3],
}

// ---------------------------------------------------------------------------------
// AVL model as read

#[derive(Debug)]
struct AvlFile {
    title: String,
    sref: f64,
    cref: f64,
    bref: f64,
    xyz_ref: [f64; 3],
    surfaces: Vec<Surface>,
}

#[derive(Debug, Default, Clone)]
struct Surface {
    name: String,
    n_chord: usize,
    c_space: f64,
    /// Surface-wide spanwise panels and spacing (overrides the sections' values).
    n_span: Option<(usize, f64)>,
    y_duplicate: Option<f64>,
    scale: [f64; 3],
    translate: [f64; 3],
    angle: f64,
    sections: Vec<Section>,
    /// The spanwise panels of each section interval in file order
    /// ([`spanwise_intervals`]).
    intervals: Vec<Interval>,
    /// NOALBE: not turned by the flight angles and rates (a tunnel wall).
    free_stream_fixed: bool,
    /// NOLOAD: its forces left out of the totals.
    no_load: bool,
}

/// The spanwise panels of one section interval: their number, AVL's spacing
/// parameter and the part of that law they take (the whole law when the section
/// gives the counts, a piece of the surface-wide law otherwise), in file order.
#[derive(Debug, Clone)]
struct Interval {
    panels: usize,
    sspace: f64,
    range: [f64; 2],
}

#[derive(Debug, Clone)]
enum Airfoil {
    Flat,
    Naca(String),
    File(String),
}

#[derive(Debug, Clone)]
struct Section {
    line: usize,
    le: [f64; 3],
    chord: f64,
    ainc: f64,
    n_span: Option<(usize, f64)>,
    airfoil: Airfoil,
    /// CLAF: lift-slope factor of the section (1 = thin airfoil).
    claf: f64,
    controls: Vec<AvlControl>,
}

#[derive(Debug, Clone)]
struct AvlControl {
    line: usize,
    name: String,
    gain: f64,
    x_hinge: f64,
    hinge_vector: [f64; 3],
    sgn_dup: f64,
}

// ---------------------------------------------------------------------------------
// Parser

struct Parser<'a> {
    /// Non-blank, comment-free lines with their 1-based line numbers.
    lines: Vec<(usize, &'a str)>,
    pos: usize,
    label: &'a str,
    warnings: Vec<String>,
}

/// AVL keywords are recognised by their first four letters, case-insensitive.
fn keyword(line: &str) -> Option<String> {
    let word = line.split_whitespace().next()?;
    if !word.chars().next()?.is_ascii_alphabetic() {
        return None;
    }
    let key: String = word
        .chars()
        .take(4)
        .collect::<String>()
        .to_ascii_uppercase();
    const KEYS: [&str; 20] = [
        "SURF", "COMP", "INDE", "YDUP", "SCAL", "TRAN", "ANGL", "SECT", "NACA", "AIRF", "AFIL",
        "CONT", "DESI", "CLAF", "CDCL", "BODY", "NOWA", "NOAL", "NOLO", "BFIL",
    ];
    KEYS.contains(&key.as_str()).then_some(key)
}

impl<'a> Parser<'a> {
    fn new(text: &'a str, label: &'a str) -> Self {
        let lines = text
            .lines()
            .enumerate()
            .filter_map(|(i, raw)| {
                // AVL ignores everything after '!' or '#'.
                let cut = raw.find(['!', '#']).map_or(raw, |k| &raw[..k]);
                let t = cut.trim();
                (!t.is_empty()).then_some((i + 1, t))
            })
            .collect();
        Parser {
            lines,
            pos: 0,
            label,
            warnings: Vec::new(),
        }
    }

    fn err(&self, line: usize, msg: impl std::fmt::Display) -> Error {
        Error::Input(format!("{}, line {line}: {msg}", self.label))
    }

    fn next_line(&mut self, what: &str) -> Result<(usize, &'a str)> {
        let last = self.lines.last().map_or(0, |l| l.0);
        let l = *self.lines.get(self.pos).ok_or_else(|| {
            Error::Input(format!(
                "{}: file ends (line {last}) where {what} was expected",
                self.label
            ))
        })?;
        self.pos += 1;
        Ok(l)
    }

    fn peek_keyword(&self) -> Option<String> {
        self.lines.get(self.pos).and_then(|l| keyword(l.1))
    }

    /// At least `min` numbers from the next line (more are returned when present).
    fn numbers(&mut self, min: usize, what: &str) -> Result<(usize, Vec<f64>)> {
        let (n, line) = self.next_line(what)?;
        let mut out = Vec::new();
        // Fortran list-directed input: blanks or commas separate numbers.
        for tok in line.split([' ', '\t', ',']).filter(|t| !t.is_empty()) {
            match tok.parse::<f64>() {
                Ok(v) if v.is_finite() => out.push(v),
                _ => break,
            }
        }
        if out.len() < min {
            return Err(self.err(
                n,
                format!("expected {what} ({min} numbers), found \"{line}\""),
            ));
        }
        Ok((n, out))
    }

    fn count(&self, line: usize, v: f64, what: &str) -> Result<usize> {
        if v >= 1.0 && v.fract() == 0.0 && v < 1e6 {
            Ok(v as usize)
        } else {
            Err(self.err(line, format!("{what} must be a positive integer, got {v}")))
        }
    }

    fn parse(&mut self) -> Result<AvlFile> {
        let (_, title) = self.next_line("the title")?;
        let title = title.to_string();
        self.numbers(1, "Mach")?;
        let (n, sym) = self.numbers(3, "iYsym iZsym Zsym")?;
        let mirror_all = match sym[0] {
            0.0 => false,
            1.0 => {
                self.warnings.push(format!(
                    "line {n}: iYsym = 1 (image plane y = 0): every surface is mirrored \
                     about y = 0 (YDUPLICATE 0). The mirror equals AVL's image plane in \
                     symmetric flow only; in sideslip, roll or yaw the mirrored half \
                     flies its own flow, which AVL's image does not model"
                ));
                true
            }
            v => {
                return Err(self.err(
                    n,
                    format!(
                        "iYsym = {v}: only 0 (none) and 1 (image plane y = 0) can be \
                         converted; an antisymmetric image is a flow condition, not a \
                         geometry"
                    ),
                ))
            }
        };
        if sym[1] != 0.0 {
            self.warnings.push(format!(
                "line {n}: iZsym = {} (image plane z = {}: ground or wall) dropped: the \
                 aircraft flies in free air here (an image plane fixed to the aircraft \
                 would not follow its altitude and attitude in a manoeuvring FMU)",
                sym[1], sym[2]
            ));
        }
        let (n, r) = self.numbers(3, "Sref Cref Bref")?;
        if r.iter().any(|v| *v <= 0.0) {
            return Err(self.err(n, "Sref, Cref and Bref must be positive"));
        }
        let (_, p) = self.numbers(3, "Xref Yref Zref")?;
        // Optional CDp line: a number where a keyword would be.
        if self.pos < self.lines.len() && self.peek_keyword().is_none() {
            self.numbers(1, "CDp")?;
            self.warnings
                .push("CDp (profile drag) dropped: the VLM gives induced drag only".into());
        }
        let mut surfaces = Vec::new();
        while self.pos < self.lines.len() {
            let (n, line) = self.next_line("a keyword")?;
            match keyword(line).as_deref() {
                Some("SURF") => surfaces.push(self.surface(n)?),
                Some("BODY") => self.body(n)?,
                _ if line.eq_ignore_ascii_case("END") => break,
                _ => return Err(self.err(n, format!("expected SURFACE, found \"{line}\""))),
            }
        }
        if surfaces.is_empty() {
            self.warnings.push(format!(
                "{}: no SURFACE: the aircraft has no lifting surface (its BODYs are not \
                 modelled), so `uvlm steady`, `derivatives` and an FMU have nothing to solve",
                self.label
            ));
        }
        Ok(AvlFile {
            title,
            sref: r[0],
            cref: r[1],
            bref: r[2],
            xyz_ref: [p[0], p[1], p[2]],
            surfaces: surfaces
                .into_iter()
                .map(|mut s| {
                    if mirror_all {
                        s.y_duplicate.get_or_insert(0.0);
                    }
                    s
                })
                .collect(),
        })
    }

    /// Skips a BODY block (name, Nbody Bspace and its YDUPLICATE, SCALE, TRANSLATE,
    /// BFILE items) with a warning naming the body.
    fn body(&mut self, line: usize) -> Result<()> {
        let (_, name) = self.next_line("the body name")?;
        self.numbers(2, "Nbody Bspace")?;
        while let Some(key) = self.peek_keyword() {
            match key.as_str() {
                "YDUP" | "SCAL" | "TRAN" | "BFIL" => self.next_line("a keyword")?,
                _ => break,
            };
            match key.as_str() {
                "YDUP" => drop(self.numbers(1, "Ydupl")?),
                "BFIL" => drop(self.next_line("the body file name")?),
                _ => drop(self.numbers(3, "three numbers")?),
            }
        }
        self.warnings.push(format!(
            "line {line}: BODY \"{name}\" not modelled (the vortex lattice models \
             lifting surfaces only); the lifting surfaces are kept"
        ));
        Ok(())
    }

    fn surface(&mut self, line: usize) -> Result<Surface> {
        let (_, name) = self.next_line("the surface name")?;
        let (n, v) = self.numbers(2, "Nchordwise Cspace [Nspanwise Sspace]")?;
        let mut s = Surface {
            name: name.to_string(),
            n_chord: self.count(n, v[0], "Nchordwise")?,
            c_space: v[1],
            scale: [1.0; 3],
            ..Surface::default()
        };
        if v.len() >= 4 {
            s.n_span = Some((self.count(n, v[2], "Nspanwise")?, v[3]));
        }
        while let Some(key) = self.peek_keyword() {
            if key == "SURF" || key == "BODY" {
                break;
            }
            let (n, line) = self.next_line("a keyword")?;
            match key.as_str() {
                "COMP" | "INDE" => {
                    self.numbers(1, "the component index")?;
                }
                "YDUP" => {
                    let (m, v) = self.numbers(1, "Ydupl")?;
                    if v[0] != 0.0 {
                        return Err(self.err(
                            m,
                            "YDUPLICATE about a plane other than y = 0 cannot be converted",
                        ));
                    }
                    s.y_duplicate = Some(v[0]);
                }
                "SCAL" => {
                    let (m, v) = self.numbers(3, "Xscale Yscale Zscale")?;
                    if v[0] == 0.0 {
                        return Err(self.err(m, "Xscale 0 would give every section a zero chord"));
                    }
                    s.scale = [v[0], v[1], v[2]];
                }
                "TRAN" => {
                    let (_, v) = self.numbers(3, "dX dY dZ")?;
                    s.translate = [v[0], v[1], v[2]];
                }
                "ANGL" => {
                    let (_, v) = self.numbers(1, "dAinc")?;
                    s.angle = v[0];
                }
                "SECT" => {
                    let sec = self.section(n)?;
                    s.sections.push(sec);
                }
                "NACA" | "AIRF" | "AFIL" | "CONT" | "CLAF" | "CDCL" | "DESI" => {
                    let Some(sec) = s.sections.last_mut() else {
                        if key == "CDCL" {
                            self.numbers(6, "CL1 CD1 CL2 CD2 CL3 CD3")?;
                            self.warnings
                                .push(format!("line {n}: CDCL (profile drag polar) dropped"));
                            continue;
                        }
                        return Err(self.err(n, format!("{line} before any SECTION")));
                    };
                    self.section_item(&key, n, line, sec)?;
                }
                "NOWA" => {
                    self.warnings.push(format!(
                        "line {n}: NOWAKE dropped: surface \"{}\" sheds a wake here like \
                         every surface (AVL sheds none from it)",
                        s.name
                    ));
                }
                "NOAL" => s.free_stream_fixed = true,
                "NOLO" => s.no_load = true,
                _ => return Err(self.err(n, format!("unexpected \"{line}\" in SURFACE"))),
            }
        }
        if s.sections.len() < 2 {
            return Err(self.err(
                line,
                format!("surface \"{}\" needs at least two SECTIONs", s.name),
            ));
        }
        Ok(s)
    }

    fn section(&mut self, line: usize) -> Result<Section> {
        let (n, v) = self.numbers(5, "Xle Yle Zle Chord Ainc [Nspan Sspace]")?;
        if v[3] <= 0.0 {
            return Err(self.err(n, format!("section chord must be positive, got {}", v[3])));
        }
        // "Nspan Sspace = 0 0" (or none) leaves the count to the surface line.
        let n_span = match v.get(5..7) {
            Some([c, sp]) if *c != 0.0 => Some((self.count(n, *c, "Nspanwise")?, *sp)),
            _ => None,
        };
        Ok(Section {
            line,
            le: [v[0], v[1], v[2]],
            chord: v[3],
            ainc: v[4],
            n_span,
            airfoil: Airfoil::Flat,
            claf: 1.0,
            controls: Vec::new(),
        })
    }

    fn section_item(&mut self, key: &str, n: usize, line: &str, sec: &mut Section) -> Result<()> {
        match key {
            "NACA" => {
                if line.split_whitespace().count() > 1 {
                    self.warnings.push(format!(
                        "line {n}: NACA x/c range ignored (the whole camber line is used)"
                    ));
                }
                let (m, digits) = self.next_line("the NACA digits")?;
                let d = digits.split_whitespace().next().unwrap_or("");
                if d.len() != 4 || !d.chars().all(|c| c.is_ascii_digit()) {
                    return Err(self.err(
                        m,
                        format!("only 4-digit NACA airfoils can be converted, got \"{d}\""),
                    ));
                }
                sec.airfoil = Airfoil::Naca(d.to_string());
            }
            "AFIL" => {
                if line.split_whitespace().count() > 1 {
                    self.warnings.push(format!(
                        "line {n}: AFILE x/c range ignored (the whole camber line is used)"
                    ));
                }
                let (_, file) = self.next_line("the airfoil file name")?;
                let file = file.split_whitespace().next().unwrap_or(file);
                sec.airfoil = Airfoil::File(file.trim_matches(['"', '\'']).to_string());
            }
            "AIRF" => {
                return Err(self.err(
                    n,
                    "inline AIRFOIL coordinates cannot be converted; \
                     save them to a .dat file and use AFILE",
                ))
            }
            "CONT" => {
                let (m, rest) = self.next_line("name gain Xhinge XYZhvec SgnDup")?;
                let mut toks = rest.split_whitespace();
                let name = toks.next().unwrap_or("").to_string();
                let v: Vec<f64> = toks.map_while(|t| t.parse::<f64>().ok()).collect();
                if name.is_empty() || v.len() < 5 {
                    return Err(self.err(
                        m,
                        format!("expected \"name gain Xhinge XYZhvec SgnDup\", found \"{rest}\""),
                    ));
                }
                let valid_name = name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
                if !valid_name {
                    return Err(self.err(
                        m,
                        format!(
                            "control name \"{name}\" must be letters, digits and '_' \
                             (it becomes the FMU input delta_{name})"
                        ),
                    ));
                }
                if v[1] <= -1.0 || v[1] >= 1.0 {
                    return Err(self.err(
                        m,
                        format!(
                            "control \"{name}\": Xhinge {} leaves no control surface \
                             (-1 < Xhinge < 1)",
                            v[1]
                        ),
                    ));
                }
                sec.controls.push(AvlControl {
                    line: m,
                    name,
                    gain: v[0],
                    x_hinge: v[1],
                    hinge_vector: [v[2], v[3], v[4]],
                    sgn_dup: v.get(5).copied().unwrap_or(1.0),
                });
            }
            "CLAF" => {
                let (m, v) = self.numbers(1, "dCL/da scaling")?;
                if !(v[0] > 0.0 && v[0] < 1.5) {
                    return Err(self.err(
                        m,
                        format!("CLAF {} must lie strictly between 0 and 1.5", v[0]),
                    ));
                }
                sec.claf = v[0];
            }
            "CDCL" => {
                self.numbers(6, "CL1 CD1 CL2 CD2 CL3 CD3")?;
                self.warnings
                    .push(format!("line {n}: CDCL (profile drag polar) dropped"));
            }
            "DESI" => {
                self.next_line("design name and weight")?;
                self.warnings
                    .push(format!("line {n}: DESIGN variable dropped"));
            }
            _ => unreachable!("section_item called with {key}"),
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------
// Geometry conversion

/// AVL's spacing law of parameter `value` (its SPACER: 0 and 3 equal, 1 cosine, 2
/// sine, dense at the start, negative values mirrored), blends rounded to the
/// nearest pure law: the position of parameter `u` in [0, 1].
fn avl_law(value: f64, u: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    match value.round() as i64 {
        1 | -1 => 0.5 * (1.0 - (PI * u).cos()),
        2 => 1.0 - (FRAC_PI_2 * u).cos(),
        -2 => (FRAC_PI_2 * u).sin(),
        _ => u,
    }
}

/// The chordwise law of AVL spacing parameter `value`: cosine (1, and +-2, which
/// have no equivalent chordwise, with a warning) or equal (0, 3). Blends are rounded
/// to the nearest pure law, with a warning.
fn chordwise_law(value: f64, what: &str, warnings: &mut Vec<String>) -> Spacing {
    law(value, false, what, warnings)
}

/// The spanwise law of AVL spacing parameter `value` along a partition (from our
/// root to our tip; `reversed` when the file gives the sections the other way):
/// cosine, equal, and the sine dense at our tip as `halfsine`; the sine dense at our
/// root has no equivalent (cosine, with a warning).
fn spanwise_law(value: f64, reversed: bool, what: &str, warnings: &mut Vec<String>) -> Spacing {
    law(value, !reversed, what, warnings)
}

fn law(value: f64, forward: bool, what: &str, warnings: &mut Vec<String>) -> Spacing {
    let rounded = value.round();
    if (value - rounded).abs() > 1e-9 {
        warnings.push(format!(
            "{what}: AVL spacing {value} (a blend) rounded to {rounded}"
        ));
    }
    match rounded as i64 {
        1 | -1 => Spacing::Cosine,
        // -sine bunches at the end of the interval in file order
        -2 if forward => Spacing::Halfsine,
        2 | -2 => {
            warnings.push(format!(
                "{what}: AVL {}sine spacing has no equivalent here; cosine used",
                if rounded < 0.0 { "-" } else { "" }
            ));
            Spacing::Cosine
        }
        _ => Spacing::Linear,
    }
}

/// The aircraft format's name of a spacing law.
fn spacing_name(s: Spacing) -> &'static str {
    match s {
        Spacing::Linear => "linear",
        Spacing::Cosine => "cosine",
        Spacing::Halfsine => "halfsine",
    }
}

/// The spanwise panels of each section interval of `s`, in file order, as AVL
/// distributes them. Without a surface-wide `Nspanwise Sspace` each interval has the
/// counts and law of its first section. With them, AVL spaces the whole surface with
/// one law: `Nspanwise` strips over the arc length of the section leading edges in
/// the y-z plane (of the file's coordinates, before SCALE), each interior section
/// taking the strip edge nearest to it, and the edges between two sections
/// stretched linearly to end on them; so an interval takes the part of the law
/// between its sections' edges ([`PartitionFile`'s `spanwise_spacing_range`]), and
/// its collocation points the middle parameters of that part, as AVL's. Two
/// sections nearest the same edge leave an interval without strips: refused, as AVL
/// stops there.
fn spanwise_intervals(s: &Surface) -> std::result::Result<Vec<Interval>, (usize, String)> {
    let secs = &s.sections;
    let Some((total, sspace)) = s.n_span else {
        return secs[..secs.len() - 1]
            .iter()
            .map(|sec| match sec.n_span {
                Some((panels, sspace)) => Ok(Interval {
                    panels,
                    sspace,
                    range: WHOLE_LAW,
                }),
                None => Err((
                    sec.line,
                    format!(
                        "surface \"{}\" gives no Nspanwise, so this SECTION needs Nspan Sspace",
                        s.name
                    ),
                )),
            })
            .collect();
    };
    let mut arc = vec![0.0];
    for w in secs.windows(2) {
        let (dy, dz) = (w[1].le[1] - w[0].le[1], w[1].le[2] - w[0].le[2]);
        arc.push(arc[arc.len() - 1] + dy.hypot(dz));
    }
    let length = arc[arc.len() - 1];
    let edge = |k: usize| length * avl_law(sspace, k as f64 / total as f64);
    let mut node = vec![0];
    for &a in &arc[1..arc.len() - 1] {
        // the first of equally near edges, as AVL's search
        let nearest = (0..=total)
            .min_by(|&i, &j| (edge(i) - a).abs().total_cmp(&(edge(j) - a).abs()))
            .unwrap_or(0);
        node.push(nearest);
    }
    node.push(total);
    let mut out = Vec::with_capacity(secs.len() - 1);
    for (i, w) in node.windows(2).enumerate() {
        if w[1] <= w[0] {
            return Err((
                secs[i + 1].line,
                format!(
                    "surface \"{}\": its {total} spanwise strips leave none between the \
                     sections at lines {} and {} (the nearest strip edge of both is the \
                     same; AVL stops here too): give more Nspanwise",
                    s.name,
                    secs[i].line,
                    secs[i + 1].line
                ),
            ));
        }
        out.push(Interval {
            panels: w[1] - w[0],
            sspace,
            range: [w[0] as f64 / total as f64, w[1] as f64 / total as f64],
        });
    }
    Ok(out)
}

fn airfoil_name(a: &Airfoil, avl_dir: &Path, output_dir: &Path) -> String {
    match a {
        Airfoil::Flat => "flat".into(),
        Airfoil::Naca(d) => format!("NACA{d}"),
        Airfoil::File(f) => {
            let p = Path::new(f);
            if p.is_absolute() {
                return f.clone();
            }
            // Relative to the TOML file's folder when both folders are known as
            // absolute paths, else absolute.
            let full = avl_dir.join(p);
            let absolute = |q: &Path| std::path::absolute(q).ok();
            let rel = absolute(&full)
                .zip(absolute(output_dir))
                .and_then(|(f, o)| relative_to(&f, &o));
            rel.or_else(|| absolute(&full))
                .unwrap_or(full)
                .to_string_lossy()
                .into_owned()
        }
    }
}

/// `path` expressed relative to `base` by lexical comparison of their components
/// (both as given, `.` removed); `None` when one is absolute and the other not.
fn relative_to(path: &Path, base: &Path) -> Option<PathBuf> {
    use std::path::Component;
    fn clean(p: &Path) -> Vec<Component<'_>> {
        p.components()
            .filter(|c| !matches!(c, Component::CurDir))
            .collect()
    }
    let (p, b) = (clean(path), clean(base));
    if path.is_absolute() != base.is_absolute() {
        return None;
    }
    let common = p.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if b[common..]
        .iter()
        .any(|c| matches!(c, Component::ParentDir))
    {
        return None;
    }
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &p[common..] {
        out.push(c.as_os_str());
    }
    Some(out)
}

/// A surface split where its sections turn back in y (a nacelle ring, a duct, a
/// winglet folding inboard): the aircraft format builds each wing outwards from its
/// root, so every run of sections monotonic in y becomes a wing of its own ("name",
/// "name_2", ...), the section at the turn shared by both. Controls at a turn stay
/// with the run whose interval they act on, and each interval its panels
/// ([`spanwise_intervals`]: of the surface-wide law, which spans all runs).
fn outward_runs(s: &Surface) -> Vec<Surface> {
    let y: Vec<f64> = s.sections.iter().map(|c| c.le[1] * s.scale[1]).collect();
    let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
    let (mut start, mut dir) = (0, 0.0_f64);
    for i in 1..y.len() {
        let d = y[i] - y[i - 1];
        if d.abs() <= 1e-12 * (1.0 + y[i].abs()) {
            continue;
        }
        if dir != 0.0 && d.signum() != dir {
            runs.push(start..i - 1);
            start = i - 1;
        }
        dir = d.signum();
    }
    runs.push(start..y.len() - 1);
    if runs.len() == 1 {
        return vec![s.clone()];
    }
    runs.iter()
        .enumerate()
        .map(|(k, r)| {
            let mut sections = s.sections[r.start..=r.end].to_vec();
            let keep = |sec: &mut Section, other: &Section| {
                sec.controls
                    .retain(|c| other.controls.iter().any(|o| o.name == c.name))
            };
            let n = sections.len();
            if k > 0 {
                let second = sections[1].clone();
                keep(&mut sections[0], &second);
            }
            if k + 1 < runs.len() {
                let before = sections[n - 2].clone();
                keep(&mut sections[n - 1], &before);
            }
            Surface {
                name: if k == 0 {
                    s.name.clone()
                } else {
                    format!("{}_{}", s.name, k + 1)
                },
                intervals: s.intervals[r.start..r.end].to_vec(),
                sections,
                ..s.clone()
            }
        })
        .collect()
}

fn surface_to_wing(
    s: &Surface,
    avl_dir: &Path,
    output_dir: &Path,
    label: &str,
    warnings: &mut Vec<String>,
) -> Result<WingOut> {
    let err = |line: usize, msg: String| Error::Input(format!("{label}, line {line}: {msg}"));
    let mut sections = s.sections.clone();
    // SCALE first, then TRANSLATE, as AVL does; the chord scales with Xscale.
    for sec in &mut sections {
        for k in 0..3 {
            sec.le[k] = sec.le[k] * s.scale[k] + s.translate[k];
        }
        sec.chord *= s.scale[0];
        sec.ainc += s.angle;
        // AVL takes the camber of an AFILE in the file's own axes: its chord line's
        // angle to them is part of the section's incidence.
        if let Airfoil::File(f) = &sec.airfoil {
            let path = avl_dir.join(f);
            let angle = std::fs::read_to_string(&path)
                .map_err(|e| e.to_string())
                .and_then(|t| crate::geometry::airfoil::chord_angle_from_dat(&t))
                .map_err(|e| err(sec.line, format!("AFILE {}: {e}", path.display())))?;
            sec.ainc += angle.to_degrees();
        }
    }
    // Our wings run from the root outwards to +y; a surface given from right to left
    // (a left half) is read in reverse order.
    let first = sections[0].le;
    let last = sections[sections.len() - 1].le;
    let reversed = last[1] < first[1] - 1e-12;
    if reversed {
        sections.reverse();
    }
    let symmetric = s.y_duplicate.is_some();
    let name = &s.name;

    // Quarter-chord points: the chords run along x, as AVL's do (the incidence turns
    // the normals, `incidence_in_normals`).
    let n = sections.len();
    let qc: Vec<Vec3> = sections
        .iter()
        .map(|sec| Vec3::from(sec.le) + Vec3::x() * (0.25 * sec.chord))
        .collect();

    let total_span: f64 = (0..n - 1).map(|i| (qc[i + 1] - qc[i]).yz().norm()).sum();
    let chord_spacing = spacing_name(chordwise_law(
        s.c_space,
        &format!("surface \"{name}\" chordwise"),
        warnings,
    ))
    .to_string();

    // Controls per section interval: declared on both of its end sections.
    let mut partitions = Vec::new();
    for i in 0..n - 1 {
        let (a, b) = (&sections[i], &sections[i + 1]);
        let d = qc[i + 1] - qc[i];
        let span = d.yz().norm();
        if span < 1e-12 * (1.0 + total_span) {
            return Err(err(
                b.line,
                format!(
                    "sections at lines {} and {} of surface \"{name}\" coincide in y and z \
                     (a partition needs a spanwise extent)",
                    a.line, b.line
                ),
            ));
        }
        // the intervals run in file order, the partitions from our root
        let interval = &s.intervals[if reversed { n - 2 - i } else { i }];
        let range = if reversed {
            [1.0 - interval.range[1], 1.0 - interval.range[0]]
        } else {
            interval.range
        };
        let spanwise_spacing = spanwise_law(
            interval.sspace,
            reversed,
            &format!("surface \"{name}\", section at line {}", a.line),
            warnings,
        );
        let control = interval_controls(
            a,
            b,
            &qc[i..i + 2],
            reversed,
            symmetric,
            s.n_chord,
            warnings,
        )
        .map_err(|(line, m)| err(line, format!("surface \"{name}\": {m}")))?;
        partitions.push(PartitionOut {
            span,
            taper: b.chord / a.chord,
            sweep: d.x.atan2(span).to_degrees(),
            dihedral: d.z.atan2(d.y).to_degrees(),
            twist: b.ainc - a.ainc,
            tip_airfoil: airfoil_name(&b.airfoil, avl_dir, output_dir),
            tip_lift_slope_factor: (b.claf != a.claf).then_some(b.claf),
            spanwise_panels: interval.panels,
            spanwise_spacing: spacing_name(spanwise_spacing).into(),
            spanwise_spacing_range: (range != WHOLE_LAW).then_some(range),
            control,
        });
    }
    single_section_controls(&sections, &partitions)
        .map_err(|(line, m)| err(line, format!("surface \"{name}\": {m}")))?;

    // The main chordwise panels: a flap's panels are counted in NCHORDWISE.
    let flap_max = partitions
        .iter()
        .flat_map(|p| &p.control)
        .filter(|c| !c.leading_edge && c.chord_fraction < 1.0)
        .map(|c| c.chordwise_panels)
        .max()
        .unwrap_or(0);
    let chordwise_panels = (s.n_chord - flap_max).max(1);

    let root = &sections[0];
    // Our apex is the root leading edge (the chords along x).
    let apex = qc[0] - Vec3::x() * (0.25 * root.chord);
    Ok(WingOut {
        name: name.clone(),
        symmetric,
        apex: [apex.x, apex.y, apex.z],
        root_chord: root.chord,
        incidence: root.ainc,
        incidence_in_normals: true,
        free_stream_fixed: s.free_stream_fixed,
        in_totals: !s.no_load,
        root_airfoil: airfoil_name(&root.airfoil, avl_dir, output_dir),
        root_lift_slope_factor: root.claf,
        chordwise_panels,
        chordwise_spacing: chord_spacing,
        partition: partitions,
    })
}

/// A control declared on one section only acts on no interval: refused, naming it.
fn single_section_controls(
    sections: &[Section],
    partitions: &[PartitionOut],
) -> std::result::Result<(), (usize, String)> {
    let on = |p: Option<&PartitionOut>, name: &str| {
        p.is_some_and(|p| p.control.iter().any(|c| c.name == name))
    };
    for (i, sec) in sections.iter().enumerate() {
        for c in &sec.controls {
            let before = i.checked_sub(1).and_then(|k| partitions.get(k));
            if !on(before, &c.name) && !on(partitions.get(i), &c.name) {
                return Err((
                    c.line,
                    format!(
                        "control \"{}\" is declared on one section only; it must span whole \
                         section intervals (declare it on both end sections)",
                        c.name
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Where an AVL control sits on its section: (edge, moving chord fraction, hinge chord
/// fraction from the leading edge). Xhinge > 0: a trailing-edge flap aft of it;
/// Xhinge = 0: the whole chord (all-moving, hinge at the leading edge); Xhinge < 0: a
/// leading-edge device ahead of -Xhinge.
fn control_extent(x_hinge: f64) -> (bool, f64, f64) {
    if x_hinge < 0.0 {
        (true, -x_hinge, -x_hinge)
    } else {
        (false, 1.0 - x_hinge, x_hinge)
    }
}

/// The controls of the interval between sections `a` and `b` (root to tip, `qc` their
/// quarter-chord points): those declared on both. The hinge vector is AVL's, or, when
/// the file gives 0 0 0, AVL's default: along the hinge line in the file's section
/// order. `delta_<name>` then means AVL's control variable.
fn interval_controls(
    a: &Section,
    b: &Section,
    qc: &[Vec3],
    reversed: bool,
    symmetric: bool,
    n_chord: usize,
    warnings: &mut Vec<String>,
) -> std::result::Result<Vec<ControlOut>, (usize, String)> {
    let mut out: Vec<ControlOut> = Vec::new();
    for ca in &a.controls {
        let Some(cb) = b.controls.iter().find(|c| c.name == ca.name) else {
            continue;
        };
        let ((lead_a, fa, ha), (lead_b, fb, hb)) =
            (control_extent(ca.x_hinge), control_extent(cb.x_hinge));
        let all_moving = ca.x_hinge == 0.0;
        if lead_a != lead_b || all_moving != (cb.x_hinge == 0.0) {
            return Err((
                cb.line,
                format!(
                    "control \"{}\": Xhinge {} at line {} and {} here are different kinds \
                     of control (leading-edge < 0, all-moving 0, trailing-edge > 0)",
                    ca.name, ca.x_hinge, ca.line, cb.x_hinge
                ),
            ));
        }
        if ca.sgn_dup != cb.sgn_dup || ca.gain != cb.gain {
            return Err((
                cb.line,
                format!(
                    "control \"{}\": gain or SgnDup differs from line {} (one gain and \
                     symmetry per control and interval)",
                    ca.name, ca.line
                ),
            ));
        }
        if symmetric && ca.sgn_dup.abs() != 1.0 {
            warnings.push(format!(
                "line {}: control \"{}\": SgnDup {} (AVL scales the duplicate's deflection \
                 by it) read as {}: the mirrored half deflects as the mirror image{}",
                ca.line,
                ca.name,
                ca.sgn_dup,
                if ca.sgn_dup < 0.0 { -1 } else { 1 },
                if ca.sgn_dup < 0.0 { ", opposite" } else { "" }
            ));
        }
        let hinge_point = |sec: &Section, q: &Vec3, h: f64| {
            let le = Vec3::from(sec.le);
            le + (q - le) * (h / 0.25)
        };
        let line = hinge_point(b, &qc[1], hb) - hinge_point(a, &qc[0], ha);
        let v = Vec3::from(ca.hinge_vector);
        let hinge = if v == Vec3::zeros() {
            if reversed {
                -line
            } else {
                line
            }
        } else {
            v
        };
        let panels = if all_moving {
            n_chord
        } else {
            ((n_chord as f64 * fa).round() as usize).clamp(1, n_chord.saturating_sub(1).max(1))
        };
        let c = ControlOut {
            name: ca.name.clone(),
            chord_fraction: fa,
            tip_chord_fraction: ((fb - fa).abs() > 1e-12).then_some(fb),
            chordwise_panels: panels,
            antisymmetric: symmetric && ca.sgn_dup < 0.0,
            leading_edge: lead_a,
            gain: ca.gain,
            hinge_vector: [hinge.x, hinge.y, hinge.z],
        };
        // Controls on one edge share the hinge of the first. Nested ones (a flap
        // carrying an aileron aft of its own hinge, as AVL adds their deflections on
        // the panels aft of both) have no second hinge here: the later one moves onto
        // the first one's hinge, with a warning that says by how much.
        let mut c = c;
        if let Some(first) = out.iter().find(|o| o.leading_edge == c.leading_edge) {
            if (first.chord_fraction, first.tip_chord_fraction)
                != (c.chord_fraction, c.tip_chord_fraction)
            {
                let tip = |o: &ControlOut| o.tip_chord_fraction.unwrap_or(o.chord_fraction);
                warnings.push(format!(
                    "line {}: control \"{}\" ({:.0} to {:.0} % of the chord) shares the \
                     interval to line {} with \"{}\" on another hinge ({:.0} to {:.0} %): \
                     the lattice turns one hinge per edge, so \"{}\" turns on that of \
                     \"{}\" (nested controls are approximated)",
                    ca.line,
                    c.name,
                    100.0 * c.chord_fraction,
                    100.0 * tip(&c),
                    b.line,
                    first.name,
                    100.0 * first.chord_fraction,
                    100.0 * tip(first),
                    c.name,
                    first.name,
                ));
                c.chord_fraction = first.chord_fraction;
                c.tip_chord_fraction = first.tip_chord_fraction;
                c.chordwise_panels = first.chordwise_panels;
            }
        }
        out.push(c);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = "\
test plane
0.0
0 0 0
4.0 1.0 4.0
0.25 0 0
SURFACE
Wing
4 1.0 8 1.0
YDUPLICATE
0.0
SECTION
0 0 0 1 0
SECTION
0 2 0 1 0
";

    #[test]
    fn minimal_rectangle() {
        let c = convert(MINIMAL, Path::new("."), Path::new("."), "t.avl").unwrap();
        let v: toml::Value = toml::from_str(&c.toml).unwrap();
        let w = &v["wing"][0];
        assert_eq!(w["symmetric"].as_bool(), Some(true));
        let p = &w["partition"][0];
        assert!((p["span"].as_float().unwrap() - 2.0).abs() < 1e-15);
        assert_eq!(p["spanwise_panels"].as_integer(), Some(8));
        assert_eq!(v["reference"]["area"].as_float(), Some(4.0));
    }

    #[test]
    fn commas_and_trailing_text_are_accepted() {
        let text = MINIMAL.replace(
            "0.25 0 0\n",
            "0.25, 0.0, 0.1   | Xref Yref Zref\n0.02  | CDp\n",
        );
        let c = convert(&text, Path::new("."), Path::new("."), "t.avl").unwrap();
        let v: toml::Value = toml::from_str(&c.toml).unwrap();
        let p = v["reference"]["point"].as_array().unwrap();
        assert_eq!(p[2].as_float(), Some(0.1));
        assert!(c.warnings.iter().any(|w| w.contains("CDp")));
    }

    /// A left half given from the root to the left tip is read tip first; the
    /// panels of each interval stay with it.
    #[test]
    fn surface_given_right_to_left() {
        let text = MINIMAL
            .replace("4 1.0 8 1.0\nYDUPLICATE\n0.0\n", "4 1.0\n")
            .replace("SECTION\n0 0 0 1 0\n", "SECTION\n0 0 0 1 0 5 0\n")
            .replace("0 2 0 1 0", "0.5 -1 0 0.5 0 3 0\nSECTION\n1 -2 0 0.25 0");
        let c = convert(&text, Path::new("."), Path::new("."), "t.avl").unwrap();
        let v: toml::Value = toml::from_str(&c.toml).unwrap();
        let w = &v["wing"][0];
        assert_eq!(w["apex"][1].as_float(), Some(-2.0));
        assert_eq!(w["root_chord"].as_float(), Some(0.25));
        let panels: Vec<i64> = (0..2)
            .map(|i| w["partition"][i]["spanwise_panels"].as_integer().unwrap())
            .collect();
        assert_eq!(panels, vec![3, 5]);
    }

    fn convert_ok(text: &str) -> (toml::Value, Vec<String>) {
        let c = convert(text, Path::new("."), Path::new("."), "t.avl").unwrap();
        (toml::from_str(&c.toml).unwrap(), c.warnings)
    }

    /// BODY is skipped with a warning naming it and its line; the surfaces stay.
    #[test]
    fn body_is_a_warning_naming_the_line() {
        let text = format!("{MINIMAL}BODY\nFuse\n12 1.0\nTRANSLATE\n1 0 0\nBFILE\nfuse.dat\n");
        let (v, warnings) = convert_ok(&text);
        assert_eq!(v["wing"].as_array().unwrap().len(), 1);
        assert!(
            warnings
                .iter()
                .any(|w| w.contains("line 15") && w.contains("\"Fuse\"")),
            "{warnings:?}"
        );
    }

    /// A hinge at 0.7 chord on one section and 0.8 on the next is one straight hinge:
    /// 0.3 of the chord at the root, 0.2 at the tip.
    #[test]
    fn varying_hinge_is_a_tip_chord_fraction() {
        let text = with_sections(
            "CONTROL\nflap 1 0.7 0 0 0 1\n",
            "CONTROL\nflap 1 0.8 0 0 0 1\n",
        );
        let (v, _) = convert_ok(&text);
        let c = &v["wing"][0]["partition"][0]["control"][0];
        assert!((c["chord_fraction"].as_float().unwrap() - 0.3).abs() < 1e-12);
        assert!((c["tip_chord_fraction"].as_float().unwrap() - 0.2).abs() < 1e-12);
    }

    fn error_of(text: &str) -> String {
        convert(text, Path::new("."), Path::new("."), "t.avl")
            .unwrap_err()
            .to_string()
    }

    /// `MINIMAL` with `extra` after the first and `extra2` after the second SECTION.
    fn with_sections(extra: &str, extra2: &str) -> String {
        MINIMAL.replace(
            "SECTION\n0 0 0 1 0\n",
            &format!("SECTION\n0 0 0 1 0\n{extra}"),
        ) + extra2
    }

    #[test]
    fn what_cannot_be_converted_is_an_error() {
        let cases = [
            (MINIMAL.replace("0 0 0\n4.0", "-1 0 0\n4.0"), "iYsym"),
            (
                MINIMAL.replace("YDUPLICATE\n0.0", "YDUPLICATE\n1.0"),
                "YDUPLICATE",
            ),
            (with_sections("NACA\n23012\n", ""), "4-digit"),
            (with_sections("AIRFOIL\n1 0\n0 0\n", ""), "AIRFOIL"),
            (
                with_sections("CONTROL\nflap 1 0.7 0 0 0 1\n", ""),
                "one section only",
            ),
            (
                with_sections(
                    "CONTROL\nflap 1 0.7 0 0 0 1\n",
                    "CONTROL\nflap 1 -0.2 0 0 0 1\n",
                ),
                "different kinds",
            ),
            (MINIMAL.replace("4 1.0 8 1.0", "4 1.0"), "Nspan"),
            (MINIMAL.replace("0 2 0 1 0", "0 0 0 1 0"), "coincide"),
            (
                MINIMAL.replace("YDUPLICATE\n0.0\n", "YDUPLICATE\n0.0\nSCALE\n0 1 1\n"),
                "Xscale",
            ),
        ];
        for (text, needle) in cases {
            let e = error_of(&text);
            assert!(e.contains(needle), "expected \"{needle}\" in: {e}");
            assert!(e.contains("t.avl"), "{e}");
        }
    }

    /// A file of BODYs only imports (each BODY a warning) into an aircraft file that
    /// says it has no lifting surface; loading it then stops with that message.
    #[test]
    fn body_only_imports_without_lifting_surface() {
        let body_only = "b\n0\n0 0 0\n1 1 1\n0 0 0\nBODY\nFuse\n12 1.0\n";
        let c = convert(body_only, Path::new("."), Path::new("."), "t.avl").unwrap();
        assert!(
            c.warnings.iter().any(|w| w.contains("BODY \"Fuse\"")),
            "{:?}",
            c.warnings
        );
        assert!(c.warnings.iter().any(|w| w.contains("no lifting surface")));
        assert!(c.toml.contains("# No lifting surface"), "{}", c.toml);
        let e = crate::geometry::Aircraft::from_str(&c.toml, Path::new("."), "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no lifting surface"), "{e}");
    }

    /// Keywords AVL reads that have no geometry here are warnings naming the line:
    /// iZsym, NOWAKE; iYsym = 1 mirrors every surface; "0 0" section counts defer to
    /// the surface's; a zero Zscale flattens the surface.
    #[test]
    fn warnings_and_defaults() {
        let text = MINIMAL
            .replace("0 0 0\n4.0", "1 1 -0.5\n4.0")
            .replace("YDUPLICATE\n0.0\n", "NOWAKE\nSCALE\n1 1 0\n")
            .replace("0 2 0 1 0", "0 2 0.3 1 0 0 0");
        let (v, warnings) = convert_ok(&text);
        let w = &v["wing"][0];
        assert_eq!(w["symmetric"].as_bool(), Some(true));
        assert_eq!(w["partition"][0]["spanwise_panels"].as_integer(), Some(8));
        assert_eq!(w["partition"][0]["dihedral"].as_float(), Some(0.0));
        for (line, needle) in [(3, "iYsym"), (3, "iZsym"), (9, "NOWAKE")] {
            assert!(
                warnings
                    .iter()
                    .any(|w| w.contains(&format!("line {line}:")) && w.contains(needle)),
                "{needle}: {warnings:?}"
            );
        }
    }

    /// AVL's control line: gain, Xhinge (> 0 flap, 0 all-moving, < 0 leading edge),
    /// hinge vector (0 0 0: along the hinge in section order) and SgnDup; controls on
    /// one interval are all kept.
    #[test]
    fn controls_as_avl_defines_them() {
        let text = with_sections(
            "CONTROL\nflap 1 0.75 0 0 0 1\nCONTROL\nail -2 0.75 0 0 0 -1\nCONTROL\nslat 1 -0.1 0 1 0 1\n",
            "CONTROL\nflap 1 0.75 0 0 0 1\nCONTROL\nail -2 0.75 0 0 0 -1\nCONTROL\nslat 1 -0.1 0 1 0 1\n",
        );
        let (v, _) = convert_ok(&text);
        let c = v["wing"][0]["partition"][0]["control"]
            .as_array()
            .unwrap()
            .clone();
        let names: Vec<&str> = c.iter().map(|c| c["name"].as_str().unwrap()).collect();
        assert_eq!(names, ["flap", "ail", "slat"]);
        assert_eq!(c[1]["gain"].as_float(), Some(-2.0));
        assert_eq!(c[1]["antisymmetric"].as_bool(), Some(true));
        assert_eq!(c[0]["antisymmetric"].as_bool(), Some(false));
        // default hinge vector: from the first section's hinge point to the second's
        let h: Vec<f64> = c[0]["hinge_vector"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_float().unwrap())
            .collect();
        assert_eq!(h, [0.0, 2.0, 0.0]);
        assert_eq!(c[2]["leading_edge"].as_bool(), Some(true));
        assert!((c[2]["chord_fraction"].as_float().unwrap() - 0.1).abs() < 1e-15);
        let all_moving =
            with_sections("CONTROL\nelev 1 0 0 1 0 1\n", "CONTROL\nelev 1 0 0 1 0 1\n");
        let (v, _) = convert_ok(&all_moving);
        let c = &v["wing"][0]["partition"][0]["control"][0];
        assert_eq!(c["chord_fraction"].as_float(), Some(1.0));
        assert_eq!(c["chordwise_panels"].as_integer(), Some(4));
    }

    /// A flap carrying an aileron aft of its own hinge: the aileron turns on the
    /// flap's hinge, with a warning naming its line and both hinges.
    #[test]
    fn nested_controls_share_the_first_hinge() {
        let controls = "CONTROL\nflap 1 0.7 0 0 0 1\nCONTROL\nail 1 0.8 0 0 0 -1\n";
        let (v, warnings) = convert_ok(&with_sections(controls, controls));
        let c = v["wing"][0]["partition"][0]["control"].as_array().unwrap();
        assert_eq!(c[1]["name"].as_str(), Some("ail"));
        assert!((c[1]["chord_fraction"].as_float().unwrap() - 0.3).abs() < 1e-12);
        assert!(
            warnings.iter().any(|w| w.starts_with("line 16:")
                && w.contains("20 to 20 %")
                && w.contains("30 to 30 %")),
            "{warnings:?}"
        );
    }

    /// A surface that turns back in y (a ring) becomes one wing per outward run.
    #[test]
    fn surface_turning_back_is_split() {
        let text = MINIMAL.replace("YDUPLICATE\n0.0\n", "").replace(
            "SECTION\n0 2 0 1 0\n",
            "SECTION\n0 2 0 1 0\nSECTION\n0 1 -1 1 0\n",
        );
        let (v, _) = convert_ok(&text);
        let wings = v["wing"].as_array().unwrap();
        assert_eq!(wings.len(), 2);
        assert_eq!(wings[1]["name"].as_str(), Some("Wing_2"));
        // 8 cosine strips over the arc 2 + sqrt 2: the edge nearest the turn (arc 2)
        // is the 4th (arc 1.707; the 5th is at 2.360); the second run, read from its
        // end at the surface's end, takes the law's second half mirrored
        for (w, range) in wings.iter().zip([[0.0, 0.5], [0.0, 0.5]]) {
            let p = &w["partition"][0];
            assert_eq!(p["spanwise_panels"].as_integer(), Some(4));
            let r: Vec<f64> = p["spanwise_spacing_range"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_float().unwrap())
                .collect();
            assert_eq!(r, range);
        }
    }

    /// AVL's surface-wide law: 10 cosine strips over sections at y = 0, 3, 4 give the
    /// middle section the 7th edge (at 3.176; the 6th is at 2.618), and the edges and
    /// collocation points of each interval are the law's, stretched linearly to end
    /// on the sections (AVL's MAKESURF, computed here from its rule).
    #[test]
    fn surface_wide_spacing_as_avl() {
        let text = MINIMAL
            .replace("4 1.0 8 1.0\nYDUPLICATE\n0.0\n", "4 1.0 10 1.0\n")
            .replace(
                "SECTION\n0 2 0 1 0\n",
                "SECTION\n0 3 0 1 0\nSECTION\n0 4 0 1 0\n",
            );
        let c = convert(&text, Path::new("."), Path::new("."), "t.avl").unwrap();
        let ac = crate::geometry::Aircraft::from_str(&c.toml, Path::new("."), "t").unwrap();
        let l = crate::lattice::Lattice::from_aircraft(&ac).unwrap();
        let law = |k: f64| 4.0 * 0.5 * (1.0 - (std::f64::consts::PI * k / 10.0).cos());
        // AVL's edge k and collocation point (k + 1/2) in the interval [a, b] of the
        // arc between the edges k0 and k1
        let stretched = |k: f64, (a, b, k0, k1): (f64, f64, f64, f64)| {
            a + (b - a) * (law(k) - law(k0)) / (law(k1) - law(k0))
        };
        assert_eq!(l.strips.len(), 10);
        for (j, strip) in l.strips.iter().enumerate() {
            let interval = if j < 7 {
                (0.0, 3.0, 0.0, 7.0)
            } else {
                (3.0, 4.0, 7.0, 10.0)
            };
            let c = &l.panels[strip.panels.start].corners;
            let (y0, y1) = (c[0].y, c[1].y);
            let colloc = y0 + strip.colloc_span * (y1 - y0);
            let k = j as f64;
            for (got, want) in [
                (y0, stretched(k, interval)),
                (y1, stretched(k + 1.0, interval)),
                (colloc, stretched(k + 0.5, interval)),
            ] {
                assert!(
                    (got - want).abs() < 1e-12,
                    "strip {j}: {got} against {want}"
                );
            }
        }
    }

    #[test]
    fn scale_translate_angle_and_controls() {
        let text = MINIMAL.replace(
            "YDUPLICATE\n0.0\n",
            "YDUPLICATE\n0.0\nSCALE\n2 2 2\nTRANSLATE\n1 0 0.5\nANGLE\n3\n",
        );
        let text = text.replace(
            "SECTION\n0 0 0 1 0\n",
            "SECTION\n0 0 0 1 0\nCONTROL\nail 1 0.75 0 0 0 -1\n",
        ) + "CONTROL\nail 1 0.75 0 0 0 -1\n";
        let (v, _) = convert_ok(&text);
        let w = &v["wing"][0];
        assert_eq!(w["root_chord"].as_float(), Some(2.0));
        assert_eq!(w["incidence"].as_float(), Some(3.0));
        let p = &w["partition"][0];
        assert!((p["span"].as_float().unwrap() - 4.0).abs() < 1e-12);
        let ctrl = &p["control"][0];
        assert_eq!(ctrl["antisymmetric"].as_bool(), Some(true));
        assert!((ctrl["chord_fraction"].as_float().unwrap() - 0.25).abs() < 1e-15);
        // 4 chordwise in AVL: 1 on the flap, 3 ahead of it
        assert_eq!(ctrl["chordwise_panels"].as_integer(), Some(1));
        assert_eq!(w["chordwise_panels"].as_integer(), Some(3));
    }

    #[test]
    fn relative_airfoil_paths() {
        assert_eq!(
            relative_to(Path::new("a/b/foil.dat"), Path::new("a/c")),
            Some(PathBuf::from("../b/foil.dat"))
        );
        assert_eq!(
            relative_to(Path::new("./foil.dat"), Path::new(".")),
            Some(PathBuf::from("foil.dat"))
        );
    }
}
