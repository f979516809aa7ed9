//! `make bench`: per-step time and cost breakdown of `Simulation::step` (the
//! function the FMU's doStep calls) for the four benchmark cases of docs/performance.md. Figures, not
//! timed tests: see docs/performance.md for the recorded results.

use clap::Parser;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use uvlm::flight::{Inputs, Loads};
use uvlm::geometry::Aircraft;
use uvlm::lattice::Lattice;
use uvlm::unsteady::{Evaluation, Settings, Simulation, StepTimings};
#[derive(Parser)]
#[command(about = "UVLM step benchmarks (the four cases of docs/performance.md)")]
struct Args {
    /// Cases to run (1 = AR 4 wing, 2 = transport, 3 = transport with moving
    /// controls, 4 = wake-size sweep, 5 = transport at the FMU's defaults,
    /// 6 = the kernel's rate against an ideal loop of its arithmetic).
    #[arg(long, value_delimiter = ',', default_values_t = [1, 2, 3, 4, 5, 6])]
    cases: Vec<u32>,
    /// Scales every step count (0.1 for a quick look).
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
    /// Steps of the direct-sum reference run on the transport (the baseline); 0
    /// also skips the one-step comparisons from the final states (for profiling).
    #[arg(long, default_value_t = 5)]
    reference_steps: usize,
    /// Aircraft folder.
    #[arg(long, default_value = "aircraft")]
    aircraft: PathBuf,
    /// Writes every step of case 5 (fixed controls) to this CSV: wall, process CPU
    /// (all threads) and calling thread's CPU time, the cost breakdown, the ring
    /// rows held, the vertex rows evaluated, and prints the slowest steps.
    #[arg(long)]
    per_step: Option<PathBuf>,
    /// Wake models of case 5 (free, rigid).
    #[arg(long, value_delimiter = ',', default_values_t = [String::from("free"), String::from("rigid")])]
    wakes: Vec<String>,
}

fn lattice(dir: &Path, name: &str) -> Lattice {
    let path = dir.join(format!("{name}.toml"));
    Aircraft::from_file(&path)
        .and_then(|a| uvlm::lattice::Lattice::from_aircraft(&a))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn flight(speed: f64, alpha_deg: f64, n_controls: usize) -> Inputs {
    let a = alpha_deg.to_radians();
    let mut i = Inputs::at_rest(n_controls);
    i.velocity = [speed * a.cos(), 0.0, speed * a.sin()];
    i.attitude = [0.0, a, 0.0];
    i
}

/// CPU time of this process (all threads, user + system).
fn cpu_time() -> Duration {
    // SAFETY: getrusage only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let t = |v: libc::timeval| Duration::new(v.tv_sec as u64, v.tv_usec as u32 * 1000);
    t(u.ru_utime) + t(u.ru_stime)
}

/// CPU time of the calling thread.
fn thread_cpu_time() -> Duration {
    // SAFETY: clock_gettime only writes the struct it is given.
    let mut t: libc::timespec = unsafe { std::mem::zeroed() };
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    Duration::new(t.tv_sec as u64, t.tv_nsec as u32)
}

/// One step of a traced run ([`Args::per_step`]).
struct Traced {
    wall: Duration,
    cpu: Duration,
    thread: Duration,
    /// Influence, solve, wake inwash, wake convection, loads.
    parts: [Duration; 5],
    ring_rows: usize,
    due_rows: usize,
    /// Segments of the wake's field (zero-strength ones are dropped).
    segments: usize,
}

fn parts(t: &StepTimings) -> [Duration; 5] {
    [
        t.influence,
        t.solve,
        t.wake_inwash,
        t.wake_convection,
        t.loads,
    ]
}

/// Runs `steps` steps of `dt` at fixed `inputs`, recording each ([`Traced`]).
fn traced(
    lattice: Lattice,
    settings: Settings,
    steps: usize,
    dt: f64,
    inputs: &Inputs,
) -> Vec<Traced> {
    let free = settings.free_wake;
    let mut sim = Simulation::new(lattice, settings).expect("settings");
    sim.set_inputs(inputs).expect("inputs");
    sim.initialize().expect("initialize");
    sim.reset_timings();
    let out = (0..steps)
        .map(|_| {
            // the rows the multi-rate convection evaluates
            let due_rows = if free {
                sim.wake()
                    .due_rows(&sim.convection_rates())
                    .iter()
                    .filter(|d| **d)
                    .count()
            } else {
                0
            };
            let before = parts(sim.timings());
            let (w, c, th) = (Instant::now(), cpu_time(), thread_cpu_time());
            sim.step(dt).expect("step");
            let (wall, cpu, thread) = (w.elapsed(), cpu_time() - c, thread_cpu_time() - th);
            let after = parts(sim.timings());
            Traced {
                wall,
                cpu,
                thread,
                parts: std::array::from_fn(|i| after[i] - before[i]),
                ring_rows: sim.wake().ring_rows(),
                due_rows,
                segments: sim.wake().field().len(),
            }
        })
        .collect::<Vec<_>>();
    spanwise_strengths(&sim);
    out
}

/// Prints the smallest, median and largest strength difference between
/// neighbouring ring rows (the spanwise segments), relative to the largest strength.
fn spanwise_strengths(sim: &Simulation) {
    let w = sim.wake();
    let max = (0..w.ring_rows())
        .flat_map(|k| w.strengths(k).iter().map(|g| g.abs()))
        .fold(0.0, f64::max);
    let mut d: Vec<f64> = (1..w.ring_rows())
        .flat_map(|k| {
            w.strengths(k)
                .iter()
                .zip(w.strengths(k - 1))
                .map(|(a, b)| (a - b).abs() / max)
                .collect::<Vec<_>>()
        })
        .collect();
    d.sort_by(f64::total_cmp);
    if let (Some(first), Some(last)) = (d.first(), d.last()) {
        println!(
            "    spanwise strengths relative to the largest: min {first:.1e}, median {:.1e}, max {last:.1e}",
            d[d.len() / 2]
        );
    }
}

/// Writes a traced run and prints its percentiles and slowest steps.
fn write_traced(out: &mut String, label: &str, t: &[Traced]) {
    let q = |f: &dyn Fn(&Traced) -> Duration, p: f64| {
        let v: Vec<Duration> = t.iter().map(f).collect();
        quantile_ms(&v, p)
    };
    let line = |name: &str, f: &dyn Fn(&Traced) -> Duration| {
        let (m, p) = (q(f, 0.5), q(f, 0.99));
        println!(
            "    {name}: median {m:.3}, p99 {p:.3}, p99/median {:.2}",
            p / m
        );
    };
    println!("case 5 traced ({label} wake, {} steps):", t.len());
    line("wall", &|s| s.wall);
    line("CPU all threads", &|s| s.cpu);
    line("CPU calling thread", &|s| s.thread);
    let mut order: Vec<usize> = (0..t.len()).collect();
    order.sort_by(|a, b| t[*b].wall.cmp(&t[*a].wall));
    println!("    slowest: step wall cpu thread | influence solve inwash convection loads | ring_rows due_rows");
    for &k in order.iter().take(6) {
        let s = &t[k];
        let p: Vec<String> = s.parts.iter().map(|d| format!("{:.2}", ms(*d))).collect();
        println!(
            "      {k:4} {:.2} {:.2} {:.2} | {} | {} {}",
            ms(s.wall),
            ms(s.cpu),
            ms(s.thread),
            p.join(" "),
            s.ring_rows,
            s.due_rows
        );
    }
    for (k, s) in t.iter().enumerate() {
        let p: Vec<String> = s.parts.iter().map(|d| format!("{:.4}", ms(*d))).collect();
        out.push_str(&format!(
            "{label},{k},{:.4},{:.4},{:.4},{},{},{},{}\n",
            ms(s.wall),
            ms(s.cpu),
            ms(s.thread),
            p.join(","),
            s.ring_rows,
            s.due_rows,
            s.segments
        ));
    }
}

/// Resident set size [MiB] of this process.
fn rss_mib() -> f64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    let pages: f64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.0);
    pages * 4096.0 / (1024.0 * 1024.0)
}

/// `inputs` with every control moving at step `k` of `dt`: 2 deg amplitude,
/// periods 0.5 .. 1 s.
fn moving_controls(mut inputs: Inputs, k: usize, dt: f64) -> Inputs {
    let n = inputs.deflections.len();
    for (c, d) in inputs.deflections.iter_mut().enumerate() {
        let period = 0.5 + 0.5 * c as f64 / n.max(1) as f64;
        *d = 2f64.to_radians() * (std::f64::consts::TAU * k as f64 * dt / period).sin();
    }
    inputs
}

/// `inputs` (flown in calm air) flown through the air in the steady wind
/// `wind_ned` [m/s]: the body-axes ground velocity is the air-relative one plus
/// the wind.
fn in_steady_wind(mut inputs: Inputs, wind_ned: [f64; 3]) -> Inputs {
    let a_v = uvlm::flight::body_to_earth(&inputs.attitude);
    let v = uvlm::Vec3::from(inputs.velocity) + a_v.transpose() * uvlm::Vec3::from(wind_ned);
    inputs.velocity = v.into();
    inputs.wind_ned = wind_ned;
    inputs
}

struct Run {
    per_step: Vec<Duration>,
    /// CPU time (all threads) over all steps.
    cpu: Duration,
    timings: StepTimings,
    loads: Vec<Loads>,
    wake_panels: usize,
    rss: (f64, f64),
    sim: Simulation,
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn mean_ms(d: &[Duration]) -> f64 {
    d.iter().map(|x| ms(*x)).sum::<f64>() / d.len().max(1) as f64
}

/// The `q`-quantile (0..1) of the step times [ms].
fn quantile_ms(d: &[Duration], q: f64) -> f64 {
    let mut v: Vec<f64> = d.iter().map(|x| ms(*x)).collect();
    v.sort_by(f64::total_cmp);
    v[((q * v.len() as f64) as usize).min(v.len() - 1)]
}

/// Runs `steps` steps of `dt`; `inputs(k)` gives the inputs of step k.
fn run(
    lattice: Lattice,
    settings: Settings,
    evaluation: Evaluation,
    steps: usize,
    dt: f64,
    inputs: impl Fn(usize) -> Inputs,
) -> Run {
    let mut sim = Simulation::new(lattice, settings).expect("settings");
    sim.set_evaluation(evaluation);
    sim.set_inputs(&inputs(0)).expect("inputs");
    sim.initialize().expect("initialize");
    sim.reset_timings();
    let mut per_step = Vec::with_capacity(steps);
    let mut loads = Vec::with_capacity(steps);
    let mut rss = (0.0, 0.0);
    let cpu0 = cpu_time();
    for k in 1..=steps {
        sim.set_inputs(&inputs(k)).expect("inputs");
        let t = Instant::now();
        loads.push(sim.step(dt).expect("step"));
        per_step.push(t.elapsed());
        if k == steps / 2 {
            rss.0 = rss_mib();
        }
    }
    rss.1 = rss_mib();
    Run {
        cpu: cpu_time() - cpu0,
        per_step,
        timings: *sim.timings(),
        loads,
        wake_panels: sim.wake_panels(),
        rss,
        sim,
    }
}

fn breakdown(t: &StepTimings) -> String {
    let n = t.steps.max(1) as f64;
    let f = |d: Duration| ms(d) / n;
    format!(
        "influence {:.3} | solve {:.3} | wake inwash {:.3} | wake convection {:.3} | loads {:.3} ms/step",
        f(t.influence),
        f(t.solve),
        f(t.wake_inwash),
        f(t.wake_convection),
        f(t.loads)
    )
}

fn report(label: &str, r: &Run) {
    let n = r.per_step.len();
    let tenth = (n / 10).max(1);
    let early = mean_ms(&r.per_step[..tenth]);
    let late = mean_ms(&r.per_step[n - tenth..]);
    println!(
        "{label}: {n} steps, {:.3} ms/step wall, {:.3} ms/step CPU (first tenth {early:.3}, last tenth {late:.3}, ratio {:.3}), \
         {} wake panels, RSS {:.1} -> {:.1} MiB",
        mean_ms(&r.per_step),
        ms(r.cpu) / n as f64,
        late / early,
        r.wake_panels,
        r.rss.0,
        r.rss.1
    );
    println!("    {}", breakdown(&r.timings));
}

/// Largest relative difference of the force and moment components, relative to
/// the largest force resp. moment magnitude.
fn loads_difference(a: &Loads, b: &Loads) -> f64 {
    let rel = |x: &[f64; 3], y: &[f64; 3]| {
        let scale = x.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1e-300);
        x.iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs() / scale)
            .fold(0.0, f64::max)
    };
    rel(&a.force, &b.force).max(rel(&a.moment, &b.moment))
}

/// Runs one more step from the state at the end of `r` with the fast and with the
/// direct evaluation and prints the relative loads difference.
fn check_against_direct(label: &str, r: &Run, dt: f64, reference_steps: usize) {
    if reference_steps == 0 {
        return;
    }
    let mut fast = r.sim.clone();
    let mut direct = r.sim.clone();
    direct.set_evaluation(Evaluation::Direct);
    let t = Instant::now();
    let a = fast.step(dt).expect("step");
    let t_fast = t.elapsed();
    let t = Instant::now();
    let b = direct.step(dt).expect("step");
    let t_direct = t.elapsed();
    println!(
        "    {label}: one step from the final state, fast {:.3} ms vs direct sum {:.3} ms \
         (x{:.1}); loads differ by {:.2e} relative",
        ms(t_fast),
        ms(t_direct),
        t_direct.as_secs_f64() / t_fast.as_secs_f64(),
        loads_difference(&a, &b)
    );
}

/// Case 6: Biot-Savart evaluations (segment-target pairs) per nanosecond on one
/// core, of the production kernel (`Field::induced`, the per-segment path of
/// the wing and of the closing legs; a treecode leaf shares the end points'
/// work) on a wake-like sheet, and of an ideal loop doing the same arithmetic per
/// pair on data that stays in registers and L1 (no memory traffic, no
/// bookkeeping): the physical limit of that arithmetic on this machine.
fn kernel_rate() {
    use uvlm::kernel::Field;
    use uvlm::maths::Vec3;
    let (rows, strips) = (50, 80);
    let mut field = Field::with_capacity(2 * rows * strips);
    let at = |k: usize, s: usize| {
        let (x, y) = (0.4 * k as f64, 0.025 * s as f64);
        Vec3::new(x, y, 0.02 * (0.3 * x).sin() + 0.01 * (7.0 * y).cos())
    };
    for k in 0..rows {
        for s in 0..strips {
            let g = 1.0 + 0.01 * (k + s) as f64;
            field.push(&at(k, s), &at(k, s + 1), g, 0.0);
            field.push(&at(k, s), &at(k + 1, s), -g, 0.0);
        }
    }
    let points: Vec<Vec3> = (0..1024)
        .map(|i| Vec3::new(-0.5 + 0.001 * i as f64, 0.3 + 0.0013 * i as f64, 0.1))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let pairs = (points.len() * field.len()) as f64;
    let ns = |f: &dyn Fn()| {
        let t = Instant::now();
        f();
        t.elapsed().as_secs_f64() * 1e9
    };
    // interleaved repetitions, the best of each (the machine is shared)
    let (mut production, mut ideal, mut ideal_path) = (0.0f64, 0.0f64, "");
    for _ in 0..15 {
        let t = ns(&|| {
            std::hint::black_box(pool.install(|| field.induced(&points, 0.0)));
        });
        production = production.max(pairs / t);
        // the ideal loop of the path the production kernel takes ([`Isa::detect`])
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx512f") {
            let n = 1 << 20;
            // SAFETY: the processor has AVX-512F (checked above).
            let t = ns(&|| {
                std::hint::black_box(unsafe { ideal_avx512(n) });
            });
            ideal = ideal.max((n * 8) as f64 / t);
            ideal_path = "AVX-512";
        } else if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            let n = 1 << 20;
            // SAFETY: the processor has AVX2 and FMA (checked above).
            let t = ns(&|| {
                std::hint::black_box(unsafe { ideal_avx2(n) });
            });
            ideal = ideal.max((n * 4) as f64 / t);
            ideal_path = "AVX2 and FMA, exact roots and division";
        }
    }
    println!(
        "case 6 (kernel, one core): production {production:.3} evaluations/ns ({} segments x {} points)",
        field.len(),
        points.len()
    );
    if ideal > 0.0 {
        println!(
            "    ideal loop of the same arithmetic ({ideal_path}, registers and L1): {ideal:.3} \
             evaluations/ns; the production kernel runs at {:.0} % of it",
            100.0 * production / ideal
        );
    }
}

/// `n` groups of 8 segment-target pairs with the arithmetic of the AVX-512
/// kernel per pair (both end points seen from the targets, 1/|r| and 1/d by
/// 14-bit estimates and two Newton steps, the cut-off masks, the sums), the
/// segments cycling through 8 held in L1.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn ideal_avx512(n: usize) -> f64 {
    use std::arch::x86_64::*;
    let seg: Vec<[f64; 7]> = (0..8)
        .map(|j| {
            let j = j as f64;
            [j, 0.1 * j, 0.0, j + 0.4, 0.1 * j + 0.02, 0.01, 0.07]
        })
        .collect();
    let px = _mm512_setr_pd(-1.0, -0.9, -0.8, -0.7, -0.6, -0.5, -0.4, -0.3);
    let py = _mm512_set1_pd(0.3);
    let pz = _mm512_set1_pd(0.1);
    let one = _mm512_set1_pd(1.0);
    let half = _mm512_set1_pd(0.5);
    let cut2 = _mm512_set1_pd(1e-20);
    let rsqrt = |x: __m512d| {
        let mut y = _mm512_rsqrt14_pd(x);
        for _ in 0..2 {
            let e = _mm512_fnmadd_pd(_mm512_mul_pd(x, y), y, one);
            y = _mm512_fmadd_pd(_mm512_mul_pd(y, half), e, y);
        }
        y
    };
    let mut u = [_mm512_setzero_pd(); 3];
    for i in 0..n {
        let s = &seg[i & 7];
        let x1 = _mm512_sub_pd(px, _mm512_set1_pd(s[0]));
        let y1 = _mm512_sub_pd(py, _mm512_set1_pd(s[1]));
        let z1 = _mm512_sub_pd(pz, _mm512_set1_pd(s[2]));
        let x2 = _mm512_sub_pd(px, _mm512_set1_pd(s[3]));
        let y2 = _mm512_sub_pd(py, _mm512_set1_pd(s[4]));
        let z2 = _mm512_sub_pd(pz, _mm512_set1_pd(s[5]));
        let q1 = _mm512_fmadd_pd(z1, z1, _mm512_fmadd_pd(y1, y1, _mm512_mul_pd(x1, x1)));
        let q2 = _mm512_fmadd_pd(z2, z2, _mm512_fmadd_pd(y2, y2, _mm512_mul_pd(x2, x2)));
        let cx = _mm512_sub_pd(_mm512_mul_pd(y1, z2), _mm512_mul_pd(z1, y2));
        let cy = _mm512_sub_pd(_mm512_mul_pd(z1, x2), _mm512_mul_pd(x1, z2));
        let cz = _mm512_sub_pd(_mm512_mul_pd(x1, y2), _mm512_mul_pd(y1, x2));
        let c2 = _mm512_fmadd_pd(cz, cz, _mm512_fmadd_pd(cy, cy, _mm512_mul_pd(cx, cx)));
        let valid = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(q1, cut2)
            & _mm512_cmp_pd_mask::<_CMP_GE_OQ>(q2, cut2)
            & _mm512_cmp_pd_mask::<_CMP_GE_OQ>(c2, cut2);
        let (rx, ry, rz) = (
            _mm512_set1_pd(s[3] - s[0]),
            _mm512_set1_pd(s[4] - s[1]),
            _mm512_set1_pd(s[5] - s[2]),
        );
        let t1 = _mm512_fmadd_pd(rz, z1, _mm512_fmadd_pd(ry, y1, _mm512_mul_pd(rx, x1)));
        let t2 = _mm512_fmadd_pd(rz, z2, _mm512_fmadd_pd(ry, y2, _mm512_mul_pd(rx, x2)));
        let t = _mm512_sub_pd(_mm512_mul_pd(t1, rsqrt(q1)), _mm512_mul_pd(t2, rsqrt(q2)));
        let mut r = _mm512_rcp14_pd(c2);
        for _ in 0..2 {
            let e = _mm512_fnmadd_pd(c2, r, one);
            r = _mm512_fmadd_pd(r, e, r);
        }
        let g = _mm512_maskz_mov_pd(
            valid,
            _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(s[6]), t), r),
        );
        u[0] = _mm512_fmadd_pd(cx, g, u[0]);
        u[1] = _mm512_fmadd_pd(cy, g, u[1]);
        u[2] = _mm512_fmadd_pd(cz, g, u[2]);
    }
    let mut out = [0.0; 8];
    _mm512_storeu_pd(
        out.as_mut_ptr(),
        _mm512_add_pd(u[0], _mm512_add_pd(u[1], u[2])),
    );
    out.iter().sum()
}

/// `n` groups of 4 segment-target pairs with the arithmetic per pair of the
/// kernel's AVX2 path (`Field::lanes_generic` compiled for AVX2 and FMA: both
/// end points seen from the targets, exact square roots and division, the sums
/// of products fused, the cut-off masks, the sums), the segments cycling through
/// 8 held in L1.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn ideal_avx2(n: usize) -> f64 {
    use std::arch::x86_64::*;
    let seg: Vec<[f64; 7]> = (0..8)
        .map(|j| {
            let j = j as f64;
            [j, 0.1 * j, 0.0, j + 0.4, 0.1 * j + 0.02, 0.01, 0.07]
        })
        .collect();
    let px = _mm256_setr_pd(-1.0, -0.9, -0.8, -0.7);
    let py = _mm256_set1_pd(0.3);
    let pz = _mm256_set1_pd(0.1);
    let cut2 = _mm256_set1_pd(1e-20);
    let mut u = [_mm256_setzero_pd(); 3];
    for i in 0..n {
        let s = &seg[i & 7];
        let x1 = _mm256_sub_pd(px, _mm256_set1_pd(s[0]));
        let y1 = _mm256_sub_pd(py, _mm256_set1_pd(s[1]));
        let z1 = _mm256_sub_pd(pz, _mm256_set1_pd(s[2]));
        let x2 = _mm256_sub_pd(px, _mm256_set1_pd(s[3]));
        let y2 = _mm256_sub_pd(py, _mm256_set1_pd(s[4]));
        let z2 = _mm256_sub_pd(pz, _mm256_set1_pd(s[5]));
        let cx = _mm256_sub_pd(_mm256_mul_pd(y1, z2), _mm256_mul_pd(z1, y2));
        let cy = _mm256_sub_pd(_mm256_mul_pd(z1, x2), _mm256_mul_pd(x1, z2));
        let cz = _mm256_sub_pd(_mm256_mul_pd(x1, y2), _mm256_mul_pd(y1, x2));
        let c2 = _mm256_fmadd_pd(cz, cz, _mm256_fmadd_pd(cy, cy, _mm256_mul_pd(cx, cx)));
        let q1 = _mm256_fmadd_pd(z1, z1, _mm256_fmadd_pd(y1, y1, _mm256_mul_pd(x1, x1)));
        let q2 = _mm256_fmadd_pd(z2, z2, _mm256_fmadd_pd(y2, y2, _mm256_mul_pd(x2, x2)));
        let (n1, n2) = (_mm256_sqrt_pd(q1), _mm256_sqrt_pd(q2));
        let (rx, ry, rz) = (
            _mm256_set1_pd(s[3] - s[0]),
            _mm256_set1_pd(s[4] - s[1]),
            _mm256_set1_pd(s[5] - s[2]),
        );
        let t1 = _mm256_fmadd_pd(rz, z1, _mm256_fmadd_pd(ry, y1, _mm256_mul_pd(rx, x1)));
        let t2 = _mm256_fmadd_pd(rz, z2, _mm256_fmadd_pd(ry, y2, _mm256_mul_pd(rx, x2)));
        let t = _mm256_sub_pd(_mm256_mul_pd(t1, n2), _mm256_mul_pd(t2, n1));
        let den = _mm256_mul_pd(_mm256_mul_pd(n1, n2), c2);
        let g = _mm256_div_pd(_mm256_mul_pd(_mm256_set1_pd(s[6]), t), den);
        let cut_cross = _mm256_set1_pd(1e-20 * 0.16);
        let valid = _mm256_and_pd(
            _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_GE_OQ>(q1, cut2),
                _mm256_cmp_pd::<_CMP_GE_OQ>(q2, cut2),
            ),
            _mm256_cmp_pd::<_CMP_GE_OQ>(c2, cut_cross),
        );
        let g = _mm256_and_pd(valid, g);
        u[0] = _mm256_fmadd_pd(cx, g, u[0]);
        u[1] = _mm256_fmadd_pd(cy, g, u[1]);
        u[2] = _mm256_fmadd_pd(cz, g, u[2]);
    }
    let mut out = [0.0; 4];
    _mm256_storeu_pd(
        out.as_mut_ptr(),
        _mm256_add_pd(u[0], _mm256_add_pd(u[1], u[2])),
    );
    out.iter().sum()
}

fn scaled(steps: usize, scale: f64) -> usize {
    ((steps as f64 * scale).round() as usize).max(2)
}

fn main() {
    let args = Args::parse();
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "uvlm bench: {} threads, load average {}, {}",
        rayon::current_num_threads(),
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" "),
        std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(
                |c| c.lines().find(|l| l.starts_with("model name")).map(|l| l
                    .split(':')
                    .nth(1)
                    .unwrap_or("")
                    .trim()
                    .to_string())
            )
            .unwrap_or_default()
    );
    if args.cases.contains(&1) {
        // Case 1: flat rectangular AR 4 wing, 4 x 24 panels, alpha 5 deg,
        // U dt / c = 1/16, 152 steps, impulsive start, unlimited wake.
        let l = lattice(&args.aircraft, "rect_ar4");
        let speed = 10.0;
        let dt = l.reference.chord / (16.0 * speed);
        let steps = scaled(152, args.scale);
        for free_wake in [false, true] {
            let settings = Settings {
                free_wake,
                steady_start: false,
                max_wake_rows: 0,
                ..Settings::default()
            };
            let r = run(l.clone(), settings, Evaluation::Fast, steps, dt, |_| {
                flight(speed, 5.0, 0)
            });
            let label = if free_wake { "free" } else { "rigid" };
            report(&format!("case 1 (AR 4, 4 x 24, {label} wake)"), &r);
            println!(
                "    case1_{label}_ms_per_step = {:.4}",
                mean_ms(&r.per_step)
            );
        }
    }
    let transport = || lattice(&args.aircraft, "transport");
    // 100 Hz; rows so that the wake reaches about ten spans at the nominal speed.
    let dt = 0.01;
    let speed = 40.0;
    let rows_10_spans = |l: &Lattice| (10.0 * l.reference.span / (speed * dt)).ceil() as usize;
    if args.cases.contains(&2) || args.cases.contains(&3) {
        let l = transport();
        let rows = rows_10_spans(&l);
        let n_controls = l.controls.len();
        let steps = scaled(2000, args.scale);
        let mut case2_free = None;
        for free_wake in [true, false] {
            let settings = Settings {
                free_wake,
                max_wake_rows: rows,
                ..Settings::default()
            };
            let label = if free_wake { "free" } else { "rigid" };
            if args.cases.contains(&2) {
                let r = run(
                    l.clone(),
                    settings.clone(),
                    Evaluation::Fast,
                    steps,
                    dt,
                    |_| flight(speed, 2.0, n_controls),
                );
                report(
                    &format!(
                        "case 2 (transport, {} panels, {label} wake, max_wake_rows {rows})",
                        l.panels.len()
                    ),
                    &r,
                );
                let m = mean_ms(&r.per_step);
                println!(
                    "    case2_{label}_ms_per_step = {m:.4} (real-time factor at 100 Hz {:.1})",
                    10.0 / m
                );
                check_against_direct(&format!("case 2 {label}"), &r, dt, args.reference_steps);
                if free_wake {
                    case2_free = Some(m);
                }
                if free_wake && args.reference_steps > 0 {
                    let reference = run(
                        l.clone(),
                        settings.clone(),
                        Evaluation::Direct,
                        args.reference_steps,
                        dt,
                        |_| flight(speed, 2.0, n_controls),
                    );
                    let base = mean_ms(&reference.per_step);
                    let worst = reference
                        .loads
                        .iter()
                        .zip(&r.loads)
                        .map(|(a, b)| loads_difference(a, b))
                        .fold(0.0, f64::max);
                    println!(
                        "    baseline (direct sum, first {} steps): {base:.3} ms/step ({}), \
                         speed-up x{:.1}; loads over these steps differ by at most {worst:.2e} relative",
                        args.reference_steps,
                        breakdown(&reference.timings),
                        base / m
                    );
                }
            }
            if args.cases.contains(&3) && free_wake {
                // Every control moves every step: 2 deg amplitude, periods 0.5 .. 1 s.
                let r = run(
                    l.clone(),
                    settings.clone(),
                    Evaluation::Fast,
                    steps,
                    dt,
                    |k| moving_controls(flight(speed, 2.0, n_controls), k, dt),
                );
                report(
                    &format!("case 3 (transport, controls moving every step, {label} wake)"),
                    &r,
                );
                let m = mean_ms(&r.per_step);
                print!("    case3_ms_per_step = {m:.4}");
                if let Some(c2) = case2_free {
                    print!(" (x{:.2} case 2)", m / c2);
                }
                println!();
                check_against_direct("case 3", &r, dt, args.reference_steps);
            }
        }
    }
    if args.cases.contains(&6) {
        kernel_rate();
    }
    if let (Some(path), true) = (&args.per_step, args.cases.contains(&5)) {
        let l = transport();
        let n_controls = l.controls.len();
        let steps = scaled(300, args.scale);
        let mut out = String::from(
            "wake,step,wall_ms,cpu_ms,thread_ms,influence_ms,solve_ms,inwash_ms,convection_ms,loads_ms,ring_rows,due_rows,segments\n",
        );
        for free_wake in [true, false] {
            if !args.wakes.iter().any(|w| (w == "free") == free_wake) {
                continue;
            }
            let settings = Settings {
                free_wake,
                ..Settings::default()
            };
            let t = traced(
                l.clone(),
                settings,
                steps,
                dt,
                &flight(speed, 4.0, n_controls),
            );
            write_traced(&mut out, if free_wake { "free" } else { "rigid" }, &t);
        }
        std::fs::write(path, out).expect("per-step CSV");
    }
    if args.cases.contains(&5) && args.per_step.is_none() {
        // Case 5: the transport as the FMU runs it by default (steady start, 100
        // wake rows, 0.01 s steps), at alpha 4 deg so that the wing lifts.
        let l = transport();
        let n_controls = l.controls.len();
        let steps = scaled(300, args.scale);
        for free_wake in [true, false] {
            if !args.wakes.iter().any(|w| (w == "free") == free_wake) {
                continue;
            }
            let settings = Settings {
                free_wake,
                ..Settings::default()
            };
            let r = run(l.clone(), settings, Evaluation::Fast, steps, dt, |_| {
                flight(speed, 4.0, n_controls)
            });
            let label = if free_wake { "free" } else { "rigid" };
            report(
                &format!("case 5 (transport, FMU defaults, {label} wake)"),
                &r,
            );
            let median = quantile_ms(&r.per_step, 0.5);
            let p99 = quantile_ms(&r.per_step, 0.99);
            println!(
                "    case5_{label}_ms_per_step = {:.4} (median {median:.3}, p99 {p99:.3}, p99/median {:.2})",
                mean_ms(&r.per_step),
                p99 / median
            );
            check_against_direct(&format!("case 5 {label}"), &r, dt, args.reference_steps);
            // the same with every control moving every step (case 3's schedule)
            let moving = run(
                l.clone(),
                r.sim.settings().clone(),
                Evaluation::Fast,
                steps,
                dt,
                |k| moving_controls(flight(speed, 4.0, n_controls), k, dt),
            );
            report(
                &format!("case 5 (transport, FMU defaults, controls moving, {label} wake)"),
                &moving,
            );
            let per_step = |r: &Run| ms(r.cpu) / r.per_step.len() as f64;
            println!(
                "    case5_{label}_moving_ms_per_step = {:.4} (x{:.2} of fixed controls; CPU x{:.2})",
                mean_ms(&moving.per_step),
                mean_ms(&moving.per_step) / mean_ms(&r.per_step),
                per_step(&moving) / per_step(&r)
            );
            // the same flight through the air in a steady wind of (3, 2, 0.5) m/s
            // north, east, down: the ground velocity is the air-relative one plus
            // the wind, so the aerodynamics are those of the calm run (Galilean
            // invariance) and the loads must agree
            let windy = run(
                l.clone(),
                r.sim.settings().clone(),
                Evaluation::Fast,
                steps,
                dt,
                |_| in_steady_wind(flight(speed, 4.0, n_controls), [3.0, 2.0, 0.5]),
            );
            report(
                &format!("case 5 (transport, FMU defaults, steady wind, {label} wake)"),
                &windy,
            );
            let loads = (r.loads.iter().zip(&windy.loads))
                .map(|(a, b)| loads_difference(a, b))
                .fold(0.0, f64::max);
            println!(
                "    case5_{label}_wind_ms_per_step = {:.4} (x{:.2} of calm air; CPU x{:.2}; \
                 loads differ from calm air's by {loads:.1e} relative)",
                mean_ms(&windy.per_step),
                mean_ms(&windy.per_step) / mean_ms(&r.per_step),
                per_step(&windy) / per_step(&r)
            );
        }
    }
    if args.cases.contains(&4) {
        // Wake-size sweep: transport, free wake, steady start lays the full wake at
        // once, so every step runs at the given size.
        let l = transport();
        let steps = scaled(50, args.scale.max(0.2));
        println!("case 4 (transport, free wake, wake-size sweep):");
        println!("    max_wake_rows  wake_panels  ms_per_step  wake_inwash  wake_convection");
        for rows in [10, 25, 50, 100, 200, 400] {
            let settings = Settings {
                max_wake_rows: rows,
                ..Settings::default()
            };
            let n_controls = l.controls.len();
            let r = run(l.clone(), settings, Evaluation::Fast, steps, dt, |_| {
                flight(speed, 2.0, n_controls)
            });
            let n = r.timings.steps.max(1) as f64;
            println!(
                "    {rows:>13}  {:>11}  {:>11.3}  {:>11.3}  {:>15.3}",
                r.wake_panels,
                mean_ms(&r.per_step),
                ms(r.timings.wake_inwash) / n,
                ms(r.timings.wake_convection) / n
            );
        }
    }
}
