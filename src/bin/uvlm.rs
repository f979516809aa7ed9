//! The `uvlm` command-line program: steady and unsteady solutions, stability
//! derivatives, a run driven by an input time history (the FMU's inputs and outputs),
//! ParaView output and the AVL import (issues 2 and 4).
//!
//! Every failure prints one line `uvlm: <cause>` on stderr and exits with status 1.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use uvlm::analysis::derivatives::{self, State};
use uvlm::analysis::motion::{Harmonic, Motion};
use uvlm::analysis::oscillation::{self, Mode, Setup};
use uvlm::error::{Error, Result};
use uvlm::flight::{isa, Air, Gust, GustShape};
use uvlm::geometry::Aircraft;
use uvlm::io::history::{self, History, Layout};
use uvlm::io::vtk;
use uvlm::lattice::Lattice;
use uvlm::unsteady::{Settings, Simulation};
#[derive(Parser)]
#[command(
    name = "uvlm",
    version,
    about = "Unsteady vortex-lattice aerodynamics (ABSOLUT method)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Steady (quasi-steady with rates) solution: CL CD CY Cl Cm Cn and body-axis loads.
    Steady {
        /// Aircraft file (TOML).
        file: PathBuf,
        #[command(flatten)]
        flight: Flight,
        /// Body rates p, q, r [rad/s].
        #[arg(long, default_value_t = 0.0)]
        p: f64,
        #[arg(long, default_value_t = 0.0)]
        q: f64,
        #[arg(long, default_value_t = 0.0)]
        r: f64,
        /// Control deflection NAME=DEG (repeatable), e.g. --delta elevator=-2.
        #[arg(long, value_name = "NAME=DEG", allow_negative_numbers = true)]
        delta: Vec<String>,
        #[command(flatten)]
        air: AirArgs,
        /// Core factor of wake segments acting on another surface than the one that
        /// shed them (Eq. 3.25; a wing's wake crossing a tail).
        #[arg(long, default_value_t = Settings::default().k_encounter)]
        k_encounter: f64,
        /// One JSON object with the keys CL CD CY Cl Cm Cn Fx Fy Fz Mx My Mz mach and
        /// the hinge moments H_<control> Ch_<control> (H_<control>_left, _right).
        #[arg(long)]
        json: bool,
    },
    /// Unsteady time history (impulsive start unless --steady-start) to a CSV file.
    Unsteady {
        file: PathBuf,
        /// Angle of attack [deg].
        #[arg(long, allow_negative_numbers = true)]
        alpha: f64,
        /// True airspeed [m/s] (default: the aircraft file's `speed`, or --mach
        /// times the speed of sound).
        #[arg(long)]
        speed: Option<f64>,
        #[command(flatten)]
        air: AirArgs,
        /// Time step [s].
        #[arg(long)]
        dt: f64,
        /// Number of time steps.
        #[arg(long)]
        steps: usize,
        /// Harmonic heave h = A sin(2 pi f t), h up [m].
        #[arg(long, requires = "heave_frequency")]
        heave_amplitude: Option<f64>,
        #[arg(long, requires = "heave_amplitude")]
        heave_frequency: Option<f64>,
        /// Harmonic pitch about the reference point, theta = alpha + A sin(2 pi f t) [deg].
        #[arg(long, requires = "pitch_frequency", allow_negative_numbers = true)]
        pitch_amplitude: Option<f64>,
        #[arg(long, requires = "pitch_amplitude")]
        pitch_frequency: Option<f64>,
        /// Start from the converged steady wake instead of impulsively.
        #[arg(long)]
        steady_start: bool,
        #[command(flatten)]
        solver: SolverArgs,
        /// Output CSV: step,time,CL,CD,CY,Cl,Cm,Cn,mach and the hinge moments
        /// H_<control>,Ch_<control>(,H_<control>_left,H_<control>_right).
        #[arg(long)]
        csv: PathBuf,
        /// Write ParaView files (lattice and wake per step, uvlm.pvd) into this folder.
        #[arg(long)]
        vtk: Option<PathBuf>,
    },
    /// Drive the simulation with an input time history named like the FMU inputs.
    Run {
        file: PathBuf,
        /// CSV with a `time` column and any of u v w p q r phi theta psi
        /// delta_<control> wind_n wind_e wind_d altitude gust_u gust_v gust_w gust_p
        /// gust_q gust_r (missing columns are 0, altitude is --altitude). The inputs of a row are held from its time to
        /// the next row's time.
        #[arg(long)]
        inputs: PathBuf,
        /// Output CSV with the FMU output names, full precision.
        #[arg(long)]
        csv: PathBuf,
        /// Start impulsively (no wake) instead of from the converged steady wake.
        #[arg(long)]
        no_steady_start: bool,
        #[command(flatten)]
        air: AirArgs,
        #[command(flatten)]
        solver: SolverArgs,
    },
    /// Steady stability and control derivatives by central differences.
    Derivatives {
        file: PathBuf,
        #[command(flatten)]
        flight: Flight,
        #[command(flatten)]
        air: AirArgs,
        /// Core factor of wake segments acting on another surface than the one that
        /// shed them (Eq. 3.25; a wing's wake crossing a tail).
        #[arg(long, default_value_t = Settings::default().k_encounter)]
        k_encounter: f64,
        /// One JSON object keyed by the derivative names.
        #[arg(long)]
        json: bool,
    },
    /// Unsteady derivatives from a harmonic pitch, roll or yaw oscillation.
    Oscillation {
        file: PathBuf,
        #[arg(long, value_enum)]
        mode: ModeArg,
        /// Trim angle of attack [deg].
        #[arg(long, allow_negative_numbers = true)]
        alpha: f64,
        /// Amplitude [deg].
        #[arg(long)]
        amplitude: f64,
        /// Frequency [Hz].
        #[arg(long)]
        frequency: f64,
        /// True airspeed [m/s] (default: the aircraft file's `speed`, or --mach
        /// times the speed of sound).
        #[arg(long)]
        speed: Option<f64>,
        #[command(flatten)]
        air: AirArgs,
        /// Cycles analysed after the discarded first cycle.
        #[arg(long, default_value_t = 2)]
        cycles: usize,
        /// Time steps per cycle (default: V dt = c_ref / 4, 32 to 400).
        #[arg(long)]
        steps_per_cycle: Option<usize>,
        /// Wake rows kept (default: a wake of 5 spans plus 10 chords).
        #[arg(long)]
        max_wake_rows: Option<usize>,
        /// Free (force-free) wake instead of the rigid wake of the linear theory.
        #[arg(long)]
        free_wake: bool,
        /// Core factor of wing segments (Eq. 3.25; the thesis uses 1 for the canard).
        #[arg(long, default_value_t = Settings::default().k_wing)]
        k_wing: f64,
        /// Core factor of wake segments (Eq. 3.25; the thesis uses 0.5 for the canard).
        #[arg(long, default_value_t = Settings::default().k_wake)]
        k_wake: f64,
        /// Core factor of wake segments acting on another surface than the one that
        /// shed them (Eq. 3.25; a wing's wake crossing a tail).
        #[arg(long, default_value_t = Settings::default().k_encounter)]
        k_encounter: f64,
        #[arg(long)]
        json: bool,
    },
    /// Convert an AVL geometry file into the aircraft TOML format.
    ImportAvl {
        /// The .avl file.
        file: PathBuf,
        /// The aircraft file to write.
        #[arg(long)]
        output: PathBuf,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum ModeArg {
    Pitch,
    Roll,
    Yaw,
}

/// A steady flight condition.
#[derive(Args)]
struct Flight {
    /// Angle of attack [deg].
    #[arg(long, allow_negative_numbers = true)]
    alpha: f64,
    /// Sideslip [deg].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    beta: f64,
    /// True airspeed [m/s] (default: the aircraft file's `speed`, or --mach times
    /// the speed of sound).
    #[arg(long)]
    speed: Option<f64>,
}

/// The air: altitude, Mach number, density and the compressibility correction
/// (as the FMU's altitude input and its rho and compressibility parameters).
#[derive(Args, Clone, Copy)]
struct AirArgs {
    /// Geopotential altitude [m]: the standard atmosphere's (1976) density and
    /// speed of sound.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    altitude: f64,
    /// Mach number of the compressibility correction and the `mach` output
    /// (default: the true airspeed over the speed of sound at the altitude); with
    /// no --speed the airspeed is this times the speed of sound.
    #[arg(long)]
    mach: Option<f64>,
    /// Air density [kg/m^3] (default: the standard atmosphere's at the altitude).
    #[arg(long)]
    rho: Option<f64>,
    /// No Prandtl-Glauert-Goethert compressibility correction.
    #[arg(long)]
    no_compressibility: bool,
}

impl AirArgs {
    /// Checks the values (finite, density positive, Mach number >= 0).
    fn check(&self) -> Result<()> {
        if !self.altitude.is_finite() {
            return Err(Error::Value(format!(
                "--altitude must be finite, got {}",
                self.altitude
            )));
        }
        if let Some(m) = self.mach.filter(|m| !(m.is_finite() && *m >= 0.0)) {
            return Err(Error::Value(format!(
                "--mach must be finite and >= 0, got {m}"
            )));
        }
        if let Some(r) = self.rho.filter(|r| !(r.is_finite() && *r > 0.0)) {
            return Err(Error::Value(format!("--rho must be positive, got {r}")));
        }
        Ok(())
    }

    /// The true airspeed: `speed` if given, else --mach times the speed of sound,
    /// else the aircraft file's.
    fn speed(&self, speed: Option<f64>, aircraft: &Aircraft) -> Result<f64> {
        self.check()?;
        let speed = speed
            .or_else(|| self.mach.map(|m| m * isa(self.altitude).0.speed_of_sound))
            .unwrap_or(aircraft.speed());
        if !(speed.is_finite() && speed > 0.0) {
            return Err(Error::Value(format!(
                "--speed must be positive, got {speed}"
            )));
        }
        Ok(speed)
    }

    /// The air of a flight at `speed` (warnings printed on stderr).
    fn air(&self, speed: f64) -> Air {
        let (air, warnings) = Air::of_flight(
            self.rho.unwrap_or(0.0),
            !self.no_compressibility,
            self.altitude,
            speed,
            self.mach,
        );
        for w in warnings {
            eprintln!("uvlm: warning: {w}");
        }
        air
    }

    /// The settings' air parameters.
    fn apply(&self, settings: Settings) -> Settings {
        Settings {
            rho: self.rho.unwrap_or(0.0),
            compressibility: !self.no_compressibility,
            mach: self.mach,
            ..settings
        }
    }
}

/// Unsteady solver settings (the FMU parameters).
#[derive(Args)]
struct SolverArgs {
    /// Rigid wake (convected with the free stream) instead of the free wake.
    #[arg(long)]
    rigid_wake: bool,
    /// Keep at most this many wake rows (0 = all; default: all for `unsteady`, the
    /// FMU's default for `run`).
    #[arg(long)]
    max_wake_rows: Option<usize>,
    /// Core factor of wing segments (Eq. 3.25).
    #[arg(long)]
    k_wing: Option<f64>,
    /// Core factor of wake segments (Eq. 3.25).
    #[arg(long)]
    k_wake: Option<f64>,
    /// Core factor of wake segments acting on another surface than the one that
    /// shed them (Eq. 3.25).
    #[arg(long)]
    k_encounter: Option<f64>,
    /// Below this airspeed [m/s] (and for air from behind) the aircraft coasts:
    /// no solve, loads faded with the dynamic pressure, wake laid anew after.
    #[arg(long)]
    min_airspeed: Option<f64>,
    /// K of Eq. 3.7: trailing-edge ring length K V dt.
    #[arg(long)]
    te_factor: Option<f64>,
    /// Longest wake row [m]: a longer step is divided into sub-steps that each
    /// shed one row (0 disables; default: the FMU's).
    #[arg(long)]
    max_row_length: Option<f64>,
    #[command(flatten)]
    gust: GustArgs,
}

/// The discrete gust frozen in the air mass: the FMU's `gust_*` parameters, with
/// the same defaults (no gust).
#[derive(Args)]
struct GustArgs {
    /// none, step, one-minus-cosine or sine (the profile along the distance a
    /// point has penetrated past the gust front).
    #[arg(long, default_value_t = GustShape::None, value_parser = parse_shape)]
    gust_shape: GustShape,
    /// Peak gust speed U_ds [m/s].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    gust_amplitude: f64,
    /// Whole 1-cos length (2 H), the sine's wavelength [m].
    #[arg(long, default_value_t = 0.0)]
    gust_length: f64,
    /// Distance of the gust front ahead of the reference point at t = 0 [m].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    gust_start: f64,
    /// Direction in the plane normal to the initial flight path [rad]: 0 upward,
    /// positive towards the right wing.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    gust_direction: f64,
}

fn parse_shape(s: &str) -> std::result::Result<GustShape, String> {
    s.parse().map_err(|e: Error| e.to_string())
}

impl GustArgs {
    fn gust(&self) -> Gust {
        Gust {
            shape: self.gust_shape,
            amplitude: self.gust_amplitude,
            length: self.gust_length,
            start: self.gust_start,
            direction: self.gust_direction,
        }
    }
}

impl SolverArgs {
    fn settings(&self, air: &AirArgs, steady_start: bool, default_rows: usize) -> Settings {
        let d = Settings::default();
        air.apply(Settings {
            free_wake: !self.rigid_wake,
            k_wing: self.k_wing.unwrap_or(d.k_wing),
            k_wake: self.k_wake.unwrap_or(d.k_wake),
            k_encounter: self.k_encounter.unwrap_or(d.k_encounter),
            min_airspeed: self.min_airspeed.unwrap_or(d.min_airspeed),
            te_factor: self.te_factor.unwrap_or(d.te_factor),
            max_wake_rows: self.max_wake_rows.unwrap_or(default_rows),
            steady_start,
            max_row_length: self.max_row_length.unwrap_or(d.max_row_length),
            gust: self.gust.gust(),
            ..d
        })
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // --help and --version print as usual; a bad command line is one line too.
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            // clap's first paragraph (the message and the arguments it names).
            let text = e.to_string();
            let first: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            eprintln!(
                "uvlm: {} (see uvlm --help)",
                first.join(" ").trim_start_matches("error: ")
            );
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("uvlm: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Steady {
            file,
            flight,
            p,
            q,
            r,
            delta,
            air,
            k_encounter,
            json,
        } => steady(&file, &flight, [p, q, r], &delta, (&air, k_encounter), json),
        Command::Unsteady {
            file,
            alpha,
            speed,
            air,
            dt,
            steps,
            heave_amplitude,
            heave_frequency,
            pitch_amplitude,
            pitch_frequency,
            steady_start,
            solver,
            csv,
            vtk,
        } => {
            let (aircraft, lattice) = load(&file)?;
            let speed = air.speed(speed, &aircraft)?;
            let harmonic = |amplitude: Option<f64>, frequency: Option<f64>| {
                amplitude
                    .zip(frequency)
                    .map(|(amplitude, frequency)| Harmonic {
                        amplitude,
                        frequency,
                    })
            };
            let motion = Motion {
                speed,
                alpha: alpha.to_radians(),
                heave: harmonic(heave_amplitude, heave_frequency),
                pitch: harmonic(pitch_amplitude.map(f64::to_radians), pitch_frequency),
                altitude: air.altitude,
                ..Motion::default()
            };
            let settings = solver.settings(&air, steady_start, 0);
            unsteady(lattice, settings, &motion, dt, steps, &csv, vtk.as_deref())
        }
        Command::Run {
            file,
            inputs,
            csv,
            no_steady_start,
            air,
            solver,
        } => {
            let (_, lattice) = load(&file)?;
            air.check()?;
            let settings =
                solver.settings(&air, !no_steady_start, Settings::default().max_wake_rows);
            run_history(lattice, settings, &inputs, air.altitude, &csv)
        }
        Command::Derivatives {
            file,
            flight,
            air,
            k_encounter,
            json,
        } => {
            let (aircraft, lattice) = load(&file)?;
            let state = state(&aircraft, &lattice, &flight, &air, [0.0; 3])?;
            let d = derivatives::steady_with(&lattice, &state, air.air(state.speed), k_encounter)?;
            warn_unresolved(&lattice, &state, (air.air(state.speed), k_encounter))?;
            print_values(&d.values, json)
        }
        Command::Oscillation {
            file,
            mode,
            alpha,
            amplitude,
            frequency,
            speed,
            air,
            cycles,
            steps_per_cycle,
            max_wake_rows,
            free_wake,
            k_wing,
            k_wake,
            k_encounter,
            json,
        } => {
            let (aircraft, lattice) = load(&file)?;
            let speed = air.speed(speed, &aircraft)?;
            let setup = Setup {
                mode: match mode {
                    ModeArg::Pitch => Mode::Pitch,
                    ModeArg::Roll => Mode::Roll,
                    ModeArg::Yaw => Mode::Yaw,
                },
                alpha: alpha.to_radians(),
                amplitude: amplitude.to_radians(),
                frequency,
                speed,
                cycles,
                steps_per_cycle: steps_per_cycle.unwrap_or_else(|| {
                    Setup::default_steps_per_cycle(frequency, speed, lattice.reference.chord)
                }),
                altitude: air.altitude,
            };
            air.air(speed); // warnings
            let settings = air.apply(Settings {
                free_wake,
                k_wing,
                k_wake,
                k_encounter,
                max_wake_rows: max_wake_rows
                    .unwrap_or_else(|| Setup::default_wake_rows(&lattice, speed, setup.dt())),
                steady_start: true,
                ..Settings::default()
            });
            let bar = progress((1 + cycles) * setup.steps_per_cycle);
            let result = oscillation::run(&lattice, &settings, &setup, &mut |k, _| {
                if let Some(b) = &bar {
                    b.set_position(k as u64);
                }
            })?;
            if let Some(b) = bar {
                b.finish_and_clear();
            }
            print_oscillation(&result, json)
        }
        Command::ImportAvl { file, output } => import_avl(&file, &output),
    }
}

fn load(file: &Path) -> Result<(Aircraft, Lattice)> {
    let aircraft = Aircraft::from_file(file)?;
    let lattice = uvlm::lattice::Lattice::from_aircraft(&aircraft)?;
    Ok((aircraft, lattice))
}

fn state(
    aircraft: &Aircraft,
    lattice: &Lattice,
    f: &Flight,
    air: &AirArgs,
    rates: [f64; 3],
) -> Result<State> {
    let speed = air.speed(f.speed, aircraft)?;
    let mut s = State::new(lattice, f.alpha.to_radians(), f.beta.to_radians(), speed);
    s.rates = rates;
    Ok(s)
}

fn steady(
    file: &Path,
    flight: &Flight,
    rates: [f64; 3],
    deltas: &[String],
    (air, k_encounter): (&AirArgs, f64),
    json: bool,
) -> Result<()> {
    let (aircraft, lattice) = load(file)?;
    let mut s = state(&aircraft, &lattice, flight, air, rates)?;
    for d in deltas {
        let bad = || {
            let names: Vec<&str> = lattice.controls.iter().map(|c| c.name.as_str()).collect();
            Error::Value(format!(
                "--delta {d}: expected NAME=DEG with NAME one of [{}]",
                names.join(", ")
            ))
        };
        let (name, value) = d.split_once('=').ok_or_else(bad)?;
        let k = lattice
            .controls
            .iter()
            .position(|c| c.name == name.trim())
            .ok_or_else(bad)?;
        let deg: f64 = value.trim().parse().map_err(|_| bad())?;
        s.deflections[k] = deg.to_radians();
    }
    let sol =
        uvlm::solver::steady::solve_with(&lattice, &s.inputs(), air.air(s.speed), k_encounter)?;
    warn_unresolved(&lattice, &s, (air.air(s.speed), k_encounter))?;
    let l = &sol.loads;
    let values: Vec<(String, f64)> = l
        .values()
        .into_iter()
        .map(|(n, v)| (n.to_string(), v))
        .chain(history::hinge_values(&lattice, l))
        .collect();
    print_values(&values, json)
}

/// Warns on stderr of what the lattice does not resolve about `state`
/// ([`derivatives::unresolved`]).
fn warn_unresolved(lattice: &Lattice, state: &State, (air, k_encounter): (Air, f64)) -> Result<()> {
    for w in derivatives::unresolved(lattice, state, air, k_encounter)? {
        eprintln!("uvlm: warning: {w}");
    }
    Ok(())
}

/// `name value` lines, or one JSON object (full precision either way).
fn print_values(values: &[(String, f64)], json: bool) -> Result<()> {
    let text = if json {
        let map: serde_json::Map<String, serde_json::Value> = values
            .iter()
            .map(|(n, v)| (n.clone(), serde_json::json!(v)))
            .collect();
        serde_json::Value::Object(map).to_string()
    } else {
        values
            .iter()
            .map(|(n, v)| format!("{n:<18} {v:>24e}"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    println!("{text}");
    Ok(())
}

fn print_oscillation(r: &oscillation::UnsteadyDerivatives, json: bool) -> Result<()> {
    let length = if r.mode == Mode::Pitch { "c" } else { "b" };
    if json {
        let mut map = serde_json::Map::new();
        map.insert("mode".into(), r.mode.name().into());
        map.insert("k".into(), serde_json::json!(r.k));
        map.insert("k_per_V".into(), serde_json::json!(2.0 * r.k));
        for (n, v) in r.in_phase.iter().chain(&r.rate) {
            map.insert(n.clone(), serde_json::json!(v));
        }
        let per_v: serde_json::Map<String, serde_json::Value> = r
            .rate_per_v()
            .into_iter()
            .map(|(n, v)| (n, serde_json::json!(v)))
            .collect();
        map.insert("per_V".into(), per_v.into());
        println!("{}", serde_json::Value::Object(map));
    } else {
        println!(
            "{} oscillation, k = w {length}/2V = {:.6} (k = w {length}/V = {:.6})",
            r.mode.name(),
            r.k,
            2.0 * r.k
        );
        for (n, v) in &r.in_phase {
            println!("{n:<24} {v:>14.6}");
        }
        println!("rate derivatives per (rate {length}/2V), thesis / NASA convention:");
        for (n, v) in &r.rate {
            println!("{n:<24} {v:>14.6}");
        }
        println!("rate derivatives per (rate {length}/V), DLR-F12 convention (appendix B):");
        for (n, v) in r.rate_per_v() {
            println!("{n:<24} {v:>14.6}");
        }
    }
    Ok(())
}

/// A progress bar on a terminal (stderr), nothing otherwise.
fn progress(steps: usize) -> Option<indicatif::ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(steps as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} steps, eta {eta}",
        ) {
            bar.set_style(style);
        }
        bar
    })
}

/// Prints the simulation's new warnings on stderr.
fn warn(sim: &mut Simulation) {
    for w in sim.take_warnings() {
        eprintln!("uvlm: warning: {w}");
    }
}

fn unsteady(
    lattice: Lattice,
    settings: Settings,
    motion: &Motion,
    dt: f64,
    steps: usize,
    csv: &Path,
    vtk_dir: Option<&Path>,
) -> Result<()> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::Value(format!("--dt must be positive, got {dt}")));
    }
    let nc = lattice.controls.len();
    let mut sim = Simulation::new(lattice, settings)?;
    let mut out = History::create(csv, Layout::Unsteady, sim.lattice())?;
    sim.set_inputs(&motion.inputs(0.0, nc)?)?;
    let loads = sim.initialize()?;
    warn(&mut sim);
    out.write(0, 0.0, &sim, &loads)?;
    let mut series = vtk_dir.map(|d| vtk::Series::new(d, "uvlm")).transpose()?;
    if let Some(s) = &mut series {
        s.write_simulation(0, &sim)?;
    }
    let bar = progress(steps);
    for step in 1..=steps {
        let t = step as f64 * dt;
        // The motion's state at the end of the step, where it is solved (as
        // `motion::run` does; this loop also writes the CSV and ParaView files).
        sim.set_inputs(&motion.inputs(t, nc)?)?;
        let loads = sim.step(dt)?;
        warn(&mut sim);
        out.write(step, t, &sim, &loads)?;
        if let Some(s) = &mut series {
            s.write_simulation(step, &sim)?;
        }
        if let Some(b) = &bar {
            b.inc(1);
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    out.finish()
}

fn run_history(
    lattice: Lattice,
    settings: Settings,
    inputs: &Path,
    altitude: f64,
    csv: &Path,
) -> Result<()> {
    let rows = history::read_inputs(inputs, &lattice, altitude)?;
    let mut sim = Simulation::new(lattice, settings)?;
    let mut out = History::create(csv, Layout::Run, sim.lattice())?;
    sim.set_inputs(&rows[0].1)?;
    let loads = sim.initialize()?;
    warn(&mut sim);
    out.write(0, rows[0].0, &sim, &loads)?;
    let bar = progress(rows.len() - 1);
    for (step, w) in rows.windows(2).enumerate() {
        // Zero-order hold: a row's inputs act until the next row's time (as a
        // co-simulation master sets inputs before each doStep).
        sim.set_inputs(&w[0].1)?;
        let loads = sim.step(w[1].0 - w[0].0)?;
        warn(&mut sim);
        out.write(step + 1, w[1].0, &sim, &loads)?;
        if let Some(b) = &bar {
            b.inc(1);
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    out.finish()
}

fn import_avl(file: &Path, output: &Path) -> Result<()> {
    let out_dir = output.parent().unwrap_or(Path::new(""));
    let conversion = uvlm::io::avl::convert_file(file, out_dir)?;
    for w in &conversion.warnings {
        eprintln!("uvlm: warning: {w}");
    }
    std::fs::write(output, &conversion.toml)
        .map_err(|e| Error::io(format!("cannot write {}", output.display()), e))
}
