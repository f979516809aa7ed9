//! CSV time histories: the input history that `uvlm run` flies (columns named like
//! the FMU's inputs) and the load histories that `uvlm run` and `uvlm unsteady`
//! write (columns named like the FMU's outputs, full precision).

use crate::error::{Error, Result};
use crate::flight::{HingeOutput, Inputs, Loads};
use crate::lattice::Lattice;
use crate::unsteady::Simulation;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The input columns of an input history besides `time` and `delta_<control>`,
/// named like the FMU inputs.
pub const INPUT_COLUMNS: [&str; 19] = [
    "u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "wind_n", "wind_e", "wind_d", "altitude",
    "gust_u", "gust_v", "gust_w", "gust_p", "gust_q", "gust_r",
];

/// Rows of (time, inputs) of the input history in `path`: a header naming `time`
/// and any of [`INPUT_COLUMNS`] and `delta_<control>`, then rows of finite
/// numbers at increasing times; a column the file lacks is 0 (`altitude` where
/// the file has no such column).
pub fn read_inputs(path: &Path, lattice: &Lattice, altitude: f64) -> Result<Vec<(f64, Inputs)>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::Input(format!("cannot read {}: {e}", path.display())))?;
    let label = path.display();
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines
        .next()
        .ok_or_else(|| Error::Input(format!("{label}: empty input file")))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    // Where each column goes: the INPUT_COLUMNS by index, then control k, None = time.
    let mut slots = Vec::new();
    let mut time_col = None;
    for (i, name) in names.iter().enumerate() {
        if names[..i].contains(name) {
            return Err(Error::Input(format!(
                "{label}: column \"{name}\" appears twice"
            )));
        }
        if *name == "time" {
            time_col = Some(i);
            slots.push(None);
        } else if let Some(k) = INPUT_COLUMNS.iter().position(|c| c == name) {
            slots.push(Some(k));
        } else if let Some(k) = name
            .strip_prefix("delta_")
            .and_then(|c| lattice.controls.iter().position(|x| x.name == c))
        {
            slots.push(Some(INPUT_COLUMNS.len() + k));
        } else {
            let controls: Vec<String> = lattice
                .controls
                .iter()
                .map(|c| format!("delta_{}", c.name))
                .collect();
            return Err(Error::Input(format!(
                "{label}: unknown column \"{name}\" (inputs are time, {}{}{})",
                INPUT_COLUMNS.join(", "),
                if controls.is_empty() { "" } else { ", " },
                controls.join(", ")
            )));
        }
    }
    if time_col.is_none() {
        return Err(Error::Input(format!("{label}: no \"time\" column")));
    }
    let nc = lattice.controls.len();
    let mut rows: Vec<(f64, Inputs)> = Vec::new();
    for (n, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(Error::Input(format!(
                "{label}, line {}: {} fields for {} columns",
                n + 1,
                fields.len(),
                names.len()
            )));
        }
        let mut values = vec![0.0; INPUT_COLUMNS.len() + nc];
        values[12] = altitude;
        let mut time = 0.0;
        for (i, f) in fields.iter().enumerate() {
            let v: f64 = f
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| {
                    Error::Input(format!(
                        "{label}, line {}: \"{f}\" in column \"{}\" is not a finite number",
                        n + 1,
                        names[i]
                    ))
                })?;
            match slots[i] {
                None => time = v,
                Some(k) => values[k] = v,
            }
        }
        if let Some((last, _)) = rows.last() {
            if time <= *last {
                return Err(Error::Input(format!(
                    "{label}, line {}: time {time} does not increase (previous {last})",
                    n + 1
                )));
            }
        }
        rows.push((
            time,
            Inputs {
                velocity: [values[0], values[1], values[2]],
                rates: [values[3], values[4], values[5]],
                attitude: [values[6], values[7], values[8]],
                wind_ned: [values[9], values[10], values[11]],
                altitude: values[12],
                gust_velocity: [values[13], values[14], values[15]],
                gust_rates: [values[16], values[17], values[18]],
                deflections: values[INPUT_COLUMNS.len()..].to_vec(),
            },
        ));
    }
    if rows.is_empty() {
        return Err(Error::Input(format!("{label}: no data rows")));
    }
    Ok(rows)
}

/// The hinge moment outputs named as in the FMU: per control `H_<name>`,
/// `Ch_<name>` and, on a mirrored wing, `H_<name>_left` and `H_<name>_right` (zero
/// where `loads` has none, as in a header).
pub fn hinge_values(lattice: &Lattice, loads: &Loads) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for (k, c) in lattice.controls.iter().enumerate() {
        let h = loads.hinges.get(k).copied().unwrap_or_default();
        let mirrored = lattice.control_planform(k).mirrored;
        out.extend(
            HingeOutput::of(mirrored)
                .iter()
                .map(|o| (o.name(&c.name), o.value(&h))),
        );
    }
    out
}

/// The columns of a load history before the hinge moments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// `uvlm run`: `time`, every output of [`Loads::values`] (Fx ... mach) and
    /// `wake_panels`, as the FMU's outputs.
    Run,
    /// `uvlm unsteady`: `step`, `time`, the six coefficients and `mach`.
    Unsteady,
}

impl Layout {
    fn columns(self) -> Vec<&'static str> {
        match self {
            Layout::Run => std::iter::once("time")
                .chain(Loads::default().values().map(|(n, _)| n))
                .chain(["wake_panels"])
                .collect(),
            Layout::Unsteady => vec!["step", "time", "CL", "CD", "CY", "Cl", "Cm", "Cn", "mach"],
        }
    }
}

/// A load history being written: one row per solve, each number in Rust's
/// shortest representation that reads back to the same f64 (`{:e}`).
pub struct History {
    out: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
    columns: Vec<&'static str>,
}

impl History {
    /// Creates `path` and writes the header of `layout` and the lattice's hinge
    /// moment columns.
    pub fn create(path: &Path, layout: Layout, lattice: &Lattice) -> Result<Self> {
        let file = std::fs::File::create(path).map_err(|e| Self::error(path, e))?;
        let mut history = History {
            out: std::io::BufWriter::new(file),
            path: path.to_path_buf(),
            columns: layout.columns(),
        };
        let mut header = history.columns.join(",");
        for (n, _) in hinge_values(lattice, &Loads::default()) {
            header.push(',');
            header.push_str(&n);
        }
        history.line(&header)?;
        Ok(history)
    }

    /// Writes the row of `loads`, the solve of step `step` at `time` of `sim`.
    pub fn write(&mut self, step: usize, time: f64, sim: &Simulation, loads: &Loads) -> Result<()> {
        let values = loads.values();
        let mut s = String::new();
        for (i, c) in self.columns.iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            match *c {
                "step" => s.push_str(&step.to_string()),
                "time" => s.push_str(&format!("{time:e}")),
                "wake_panels" => s.push_str(&sim.wake_panels().to_string()),
                name => {
                    let v = values.iter().find(|(n, _)| *n == name).map(|&(_, v)| v);
                    s.push_str(&format!("{:e}", v.unwrap_or_default()))
                }
            }
        }
        for (_, v) in hinge_values(sim.lattice(), loads) {
            s.push_str(&format!(",{v:e}"));
        }
        self.line(&s)
    }

    /// Flushes the file (errors of the last rows show here).
    pub fn finish(mut self) -> Result<()> {
        self.out.flush().map_err(|e| Self::error(&self.path, e))
    }

    fn line(&mut self, text: &str) -> Result<()> {
        writeln!(self.out, "{text}").map_err(|e| Self::error(&self.path, e))
    }

    fn error(path: &Path, e: std::io::Error) -> Error {
        Error::io(format!("cannot write {}", path.display()), e)
    }
}
