//! The initialization's check that the lattice resolves the initial flight state
//! (`uvlm::analysis::derivatives::unresolved`): an aircraft with a wake leg passing
//! a collocation point closer than the strips resolve logs it as a warning, once per
//! instance; the default aircraft logs none. The crossing: `tests/data/tail_crossing.toml`
//! at 4 deg angle of attack with `k_encounter` 0, where the wing's wake passes a
//! collocation point of the fin 0.6 mm away by the plain law (the default encounter
//! core resolves it).

use super::support::{self, Fmu, Slave};
use std::path::Path;
use std::sync::OnceLock;
use uvlm::fmi::types::*;

/// The aircraft of `tests/data/tail_crossing.toml`.
fn crossing() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tail_crossing.toml");
        support::load(&file, "tail_crossing")
    })
}

/// The crossing's start: 50 m/s at 4 deg angle of attack, no encounter core.
fn crossing_start() -> [(&'static str, f64); 3] {
    let (sa, ca) = 4f64.to_radians().sin_cos();
    [("u", 50.0 * ca), ("w", 50.0 * sa), ("k_encounter", 0.0)]
}

/// The warnings about an unresolved lattice among `log`: a wake by the plain law
/// near a collocation point, a lift not smooth in alpha, a lift slope beyond the
/// planform's.
fn unresolved(log: &[support::Message]) -> Vec<&support::Message> {
    log.iter()
        .filter(|m| {
            m.text.contains("closer than the lattice resolves")
                || m.text.contains("does not resolve this crossing")
        })
        .collect()
}

#[test]
fn unresolved_crossing_is_logged_as_a_warning_once() {
    let s = Slave::logging(crossing());
    s.initialise(&crossing_start());
    let log = s.take_log();
    let found = unresolved(&log);
    assert!(!found.is_empty(), "no warning about the crossing: {log:?}");
    for m in &found {
        assert_eq!(m.status, FMI2_WARNING, "{m:?}");
        assert_eq!(m.category, "logStatusWarning", "{m:?}");
    }
    assert!(
        found
            .iter()
            .any(|m| m.text.contains("\"wing\"") && m.text.contains("\"fin\"")),
        "{found:?}"
    );
    // Once per instance: a reset and a second initialization do not repeat it.
    assert_eq!(s.reset(), FMI2_OK);
    s.initialise(&crossing_start());
    let log = s.take_log();
    assert!(unresolved(&log).is_empty(), "{log:?}");
    // The loads are still published: the initialization did not fail.
    let (status, cl) = s.get_real(&["CL"]);
    assert_eq!(status, FMI2_OK);
    assert!(cl[0].is_finite());
}

#[test]
fn default_aircraft_logs_no_resolution_warning() {
    let s = Slave::logging(support::transport());
    s.initialise(&[]);
    let log = s.take_log();
    assert!(
        log.iter().all(|m| m.status != FMI2_WARNING),
        "warnings at the default start: {log:?}"
    );
}
