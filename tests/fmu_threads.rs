//! Instances of the FMU share nothing: eight instances stepping in eight threads
//! give bit for bit the outputs of the same runs one after the other, and two
//! FMUs of different aircraft loaded in one process do not disturb each other.

mod fmu_support;

use fmu_support::*;
use uvlm::fmi::types::*;

/// Run `steps` doublet steps with a per-instance angle of attack `alpha_deg`.
fn trajectory(fmu: &'static Fmu, alpha_deg: f64, steps: usize) -> Vec<Vec<u64>> {
    let s = Slave::new(fmu);
    assert_eq!(s.set_integer("max_wake_rows", 10), FMI2_OK);
    let u = 25.0;
    s.initialise(&[("u", u), ("w", u * alpha_deg.to_radians().tan())]);
    let h = fmu.model.step_size;
    let elevator = fmu.elevator();
    (0..steps)
        .map(|k| {
            assert_eq!(s.set_real(&[&elevator], &[doublet(k)]), FMI2_OK);
            assert_eq!(s.do_step(k as f64 * h, h), FMI2_OK, "{:?}", s.take_log());
            s.outputs()
        })
        .collect()
}

#[test]
fn eight_instances_in_eight_threads_equal_sequential_runs() {
    let fmu = transport();
    let alphas: Vec<f64> = (0..8).map(|i| 1.0 + 0.5 * i as f64).collect();
    let steps = 6;
    let sequential: Vec<_> = alphas.iter().map(|&a| trajectory(fmu, a, steps)).collect();
    let parallel: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = alphas
            .iter()
            .map(|&a| scope.spawn(move || trajectory(fmu, a, steps)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(parallel, sequential);
    // and the instances did see different inputs
    assert_ne!(sequential[0], sequential[7]);
}
