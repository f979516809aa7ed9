//! ParaView output: the lattice (with Gamma and pressure jump per panel) and the wake
//! (with Gamma) as VTK XML PolyData (`.vtp`, ASCII), and a `.pvd` collection that
//! ParaView opens as one time series (`uvlm unsteady --vtk DIR`).
//!
//! Numbers are written with Rust's shortest round-trip formatting, so a file read
//! back gives the written values bit for bit.

use crate::error::{Error, Result};
use crate::flight::g_to_b;
use crate::maths::Vec3;
use crate::unsteady::Simulation;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Quadrilaterals with named per-cell scalars.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct QuadMesh {
    /// Vertices.
    pub points: Vec<Vec3>,
    /// Four indices into `points` per quad, in corner order.
    pub quads: Vec<[usize; 4]>,
    /// (name, one value per quad)
    pub cell_data: Vec<(String, Vec<f64>)>,
}

impl QuadMesh {
    /// Mesh of the given quads. Corners that are bitwise equal become one point, so
    /// the lattice (whose neighbouring panels share corners exactly) is one connected
    /// surface in ParaView and smooth shading works.
    pub fn from_quads<I: IntoIterator<Item = [Vec3; 4]>>(quads: I) -> QuadMesh {
        let mut index: HashMap<[u64; 3], usize> = HashMap::new();
        let mut mesh = QuadMesh::default();
        for quad in quads {
            let ids = quad.map(|p| {
                let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
                *index.entry(key).or_insert_with(|| {
                    mesh.points.push(p);
                    mesh.points.len() - 1
                })
            });
            mesh.quads.push(ids);
        }
        mesh
    }

    /// Attach a cell scalar; it needs one value per quad.
    pub fn with_cell_data(mut self, name: &str, values: Vec<f64>) -> Result<QuadMesh> {
        if values.len() != self.quads.len() {
            return Err(Error::Value(format!(
                "VTK cell data \"{name}\" has {} values for {} cells",
                values.len(),
                self.quads.len()
            )));
        }
        self.cell_data.push((name.to_string(), values));
        Ok(self)
    }

    /// The VTK XML PolyData text.
    pub fn to_vtp(&self) -> String {
        let mut s = String::new();
        let join = |s: &mut String, values: &mut dyn Iterator<Item = String>| {
            for (i, v) in values.enumerate() {
                s.push_str(if i % 6 == 0 { "\n          " } else { " " });
                s.push_str(&v);
            }
            s.push_str("\n        ");
        };
        s.push_str("<?xml version=\"1.0\"?>\n");
        s.push_str(
            "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\">\n  <PolyData>\n",
        );
        let _ = writeln!(
            s,
            "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" \
             NumberOfStrips=\"0\" NumberOfPolys=\"{}\">",
            self.points.len(),
            self.quads.len()
        );
        s.push_str("      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">");
        join(
            &mut s,
            &mut self
                .points
                .iter()
                .map(|p| format!("{} {} {}", p.x, p.y, p.z)),
        );
        s.push_str("</DataArray>\n      </Points>\n      <Polys>\n");
        s.push_str("        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">");
        join(
            &mut s,
            &mut self
                .quads
                .iter()
                .map(|q| format!("{} {} {} {}", q[0], q[1], q[2], q[3])),
        );
        s.push_str("</DataArray>\n");
        s.push_str("        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">");
        join(
            &mut s,
            &mut (1..=self.quads.len()).map(|i| (4 * i).to_string()),
        );
        s.push_str("</DataArray>\n      </Polys>\n");
        if let Some((first, _)) = self.cell_data.first() {
            let _ = writeln!(s, "      <CellData Scalars=\"{first}\">");
            for (name, values) in &self.cell_data {
                let _ = write!(
                    s,
                    "        <DataArray type=\"Float64\" Name=\"{name}\" format=\"ascii\">"
                );
                join(&mut s, &mut values.iter().map(|v| v.to_string()));
                s.push_str("</DataArray>\n");
            }
            s.push_str("      </CellData>\n");
        }
        s.push_str("    </Piece>\n  </PolyData>\n</VTKFile>\n");
        s
    }
}

/// The lattice as drawn: one quad per panel (`corners`, in `Lattice::panels` order,
/// e.g. deflected and moved by the simulation) with cell data `Gamma` [m^2/s] and
/// `delta_cp` (pressure jump coefficient, Eq. 3.16-3.18).
pub fn lattice_mesh(corners: &[[Vec3; 4]], gamma: &[f64], delta_cp: &[f64]) -> Result<QuadMesh> {
    QuadMesh::from_quads(corners.iter().copied())
        .with_cell_data("Gamma", gamma.to_vec())?
        .with_cell_data("delta_cp", delta_cp.to_vec())
}

/// The lattice (deflected panels, with Gamma and delta_cp) and the wake (with Gamma)
/// of a simulation after its last solve, in earth-fixed axes oriented like the
/// aircraft axes of a level aircraft flying north: x south (aft), y east (right),
/// z up, i.e. T (north, east, down) with T = diag(-1, 1, -1), so that ParaView shows
/// the aircraft upright and the wake trailing behind it along +x (the simulation's
/// air-mass frame moved back to the earth frame, so a wind carries the wake).
pub fn snapshot(sim: &Simulation) -> Result<(QuadMesh, QuadMesh)> {
    let placement = sim.placement();
    let origin = sim.air_frame_origin();
    let earth = |p: &Vec3| g_to_b(&(p + origin));
    let view = |p: &Vec3| earth(&placement.to_earth(p));
    let panels: Vec<[Vec3; 4]> = sim
        .rings()
        .panel_corners
        .iter()
        .map(|c| c.map(|p| view(&p)))
        .collect();
    let lattice = lattice_mesh(&panels, sim.gamma(), sim.delta_cp())?;
    let wake = sim.wake();
    let mut rings = Vec::with_capacity(wake.rings());
    let mut gamma = Vec::with_capacity(wake.rings());
    for k in 0..wake.ring_rows() {
        for (s, g) in wake.strengths(k).iter().enumerate() {
            rings.push(wake.ring(k, s).map(|p| earth(&p)));
            gamma.push(*g);
        }
    }
    Ok((lattice, wake_mesh(&rings, &gamma)?))
}

/// The wake: one quad per vortex ring with cell data `Gamma`.
pub fn wake_mesh(rings: &[[Vec3; 4]], gamma: &[f64]) -> Result<QuadMesh> {
    QuadMesh::from_quads(rings.iter().copied()).with_cell_data("Gamma", gamma.to_vec())
}

/// A time series of meshes in a folder: `<part>_<step>.vtp` files and one
/// `<stem>.pvd` collection listing them (rewritten after every step, so it is valid
/// even when a run stops early).
#[derive(Debug, Clone)]
pub struct Series {
    dir: PathBuf,
    stem: String,
    /// (time, part index, file name)
    entries: Vec<(f64, usize, String)>,
    parts: Vec<String>,
}

impl Series {
    /// Create `dir` (and parents) if needed.
    pub fn new(dir: &Path, stem: &str) -> Result<Series> {
        std::fs::create_dir_all(dir)
            .map_err(|e| Error::io(format!("cannot create the VTK folder {}", dir.display()), e))?;
        Ok(Series {
            dir: dir.to_path_buf(),
            stem: stem.to_string(),
            entries: Vec::new(),
            parts: Vec::new(),
        })
    }

    /// Path of the `.pvd` collection.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.stem))
    }

    /// Write the meshes of one time step, named by `(part, mesh)`, e.g. `lattice`
    /// and `wake`, then rewrite the collection.
    pub fn write_step(
        &mut self,
        step: usize,
        time: f64,
        parts: &[(&str, &QuadMesh)],
    ) -> Result<()> {
        for (name, mesh) in parts {
            let part = match self.parts.iter().position(|p| p == name) {
                Some(k) => k,
                None => {
                    self.parts.push(name.to_string());
                    self.parts.len() - 1
                }
            };
            let file = format!("{name}_{step:06}.vtp");
            write(&self.dir.join(&file), &mesh.to_vtp())?;
            self.entries.push((time, part, file));
        }
        write(&self.pvd_path(), &self.to_pvd())
    }

    /// Write the lattice and wake of `sim` (see [`snapshot`]) as step `step`.
    pub fn write_simulation(&mut self, step: usize, sim: &Simulation) -> Result<()> {
        let (lattice, wake) = snapshot(sim)?;
        self.write_step(step, sim.time(), &[("lattice", &lattice), ("wake", &wake)])
    }

    /// The `.pvd` text.
    pub fn to_pvd(&self) -> String {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" \
             byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (time, part, file) in &self.entries {
            let _ = writeln!(
                s,
                "    <DataSet timestep=\"{time}\" group=\"\" part=\"{part}\" file=\"{file}\"/>"
            );
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        s
    }
}

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::io(format!("cannot write {}", path.display()), e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use quick_xml::events::Event;
    use quick_xml::Reader;

    /// Parsed content of a .vtp: piece attributes and every DataArray by name.
    #[derive(Default)]
    struct Parsed {
        n_points: usize,
        n_polys: usize,
        arrays: HashMap<String, Vec<f64>>,
    }

    fn parse(text: &str) -> Parsed {
        let mut reader = Reader::from_str(text);
        let mut out = Parsed::default();
        let mut current: Option<String> = None;
        let mut in_points = false;
        loop {
            match reader.read_event().expect("well-formed XML") {
                Event::Start(e) => {
                    let attr = |k: &str| {
                        e.attributes()
                            .map(|a| a.unwrap())
                            .find(|a| a.key.as_ref() == k)
                            .map(|a| a.value.to_string())
                    };
                    match e.name().as_ref() {
                        "Piece" => {
                            out.n_points = attr("NumberOfPoints").unwrap().parse().unwrap();
                            out.n_polys = attr("NumberOfPolys").unwrap().parse().unwrap();
                        }
                        "Points" => in_points = true,
                        "DataArray" => {
                            current = Some(if in_points {
                                "Points".into()
                            } else {
                                attr("Name").unwrap()
                            })
                        }
                        _ => {}
                    }
                }
                Event::End(e) if e.name().as_ref() == "Points" => in_points = false,
                Event::Text(t) => {
                    if let Some(name) = current.take() {
                        let values = t
                            .into_inner()
                            .split_whitespace()
                            .map(|v| v.parse::<f64>().unwrap())
                            .collect();
                        out.arrays.insert(name, values);
                    }
                }
                Event::Eof => break,
                _ => {}
            }
        }
        out
    }

    fn two_panels() -> Vec<[Vec3; 4]> {
        let p = |x: f64, y: f64| Vec3::new(x, y, 0.1 * y);
        vec![
            [p(0.0, 0.0), p(0.0, 1.0), p(1.0, 1.0), p(1.0, 0.0)],
            [p(0.0, 1.0), p(0.0, 2.0), p(1.0, 2.0), p(1.0, 1.0)],
        ]
    }

    #[test]
    fn lattice_round_trip() {
        let gamma = vec![0.5, -1.0 / 3.0];
        let dcp = vec![1e-300, 2.5];
        let mesh = lattice_mesh(&two_panels(), &gamma, &dcp).unwrap();
        let parsed = parse(&mesh.to_vtp());
        // Two quads sharing an edge: 6 distinct points.
        assert_eq!(parsed.n_points, 6);
        assert_eq!(parsed.n_polys, 2);
        assert_eq!(parsed.arrays["offsets"], vec![4.0, 8.0]);
        let pts = &parsed.arrays["Points"];
        assert_eq!(pts.len(), 18);
        // Every connectivity entry points at the corner it stands for, exactly.
        let conn = &parsed.arrays["connectivity"];
        for (k, quad) in two_panels().iter().enumerate() {
            for (j, corner) in quad.iter().enumerate() {
                let id = conn[4 * k + j] as usize;
                assert_eq!(
                    Vec3::new(pts[3 * id], pts[3 * id + 1], pts[3 * id + 2]),
                    *corner
                );
            }
        }
        assert_eq!(parsed.arrays["Gamma"], gamma);
        assert_eq!(parsed.arrays["delta_cp"], dcp);
    }

    #[test]
    fn wrong_cell_data_length_is_an_error() {
        assert!(wake_mesh(&two_panels(), &[1.0]).is_err());
    }

    #[test]
    fn empty_wake_is_valid() {
        let parsed = parse(&wake_mesh(&[], &[]).unwrap().to_vtp());
        assert_eq!((parsed.n_points, parsed.n_polys), (0, 0));
    }

    #[test]
    fn series_writes_files_and_collection() {
        let dir = std::env::temp_dir().join(format!("uvlm_vtk_test_{}", std::process::id()));
        let mesh = wake_mesh(&two_panels(), &[1.0, 2.0]).unwrap();
        let mut series = Series::new(&dir, "run").unwrap();
        series
            .write_step(0, 0.0, &[("lattice", &mesh), ("wake", &mesh)])
            .unwrap();
        series
            .write_step(1, 0.25, &[("lattice", &mesh), ("wake", &mesh)])
            .unwrap();
        let pvd = std::fs::read_to_string(series.pvd_path()).unwrap();
        let mut reader = Reader::from_str(&pvd);
        let mut sets = Vec::new();
        loop {
            match reader.read_event().unwrap() {
                Event::Empty(e) if e.name().as_ref() == "DataSet" => {
                    let get = |k: &str| {
                        let a = e
                            .attributes()
                            .map(|a| a.unwrap())
                            .find(|a| a.key.as_ref() == k);
                        a.unwrap().value.to_string()
                    };
                    sets.push((get("timestep"), get("part"), get("file")));
                }
                Event::Eof => break,
                _ => {}
            }
        }
        assert_eq!(sets.len(), 4);
        assert_eq!(
            sets[3],
            ("0.25".into(), "1".into(), "wake_000001.vtp".into())
        );
        for (_, _, file) in &sets {
            let parsed = parse(&std::fs::read_to_string(dir.join(file)).unwrap());
            assert_eq!(parsed.n_polys, 2);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
