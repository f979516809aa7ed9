"""The FMU's loads are the Rust library's: the same input history through `uvlm run`
(the library without FMI) and through the FMU gives the same outputs to 1e-12."""

import csv
import subprocess

import numpy as np

from conftest import OUTPUTS, UVLM_BIN, ROOT, doublet, level_flight, run_schedule

H = 0.01
N = 40
PARAMS = {"max_wake_rows": 25}


def schedule(t):
    x = level_flight(40.0, np.radians(4.0))
    x["delta_elevator"] = doublet(t, np.radians(3.0), start=0.05, half=0.1)
    x["delta_aileron"] = np.radians(1.0) if t > 0.2 else 0.0
    x["q"] = 0.2 * np.sin(10.0 * t)
    x["wind_d"] = 0.5
    return x


def test_fmu_equals_library(model_description, unzipped, tmpdir_path):
    fmu = run_schedule(model_description, unzipped, schedule, H, N, PARAMS)
    names = list(schedule(0.0))
    inputs = tmpdir_path / "inputs.csv"
    with open(inputs, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + names)
        for k in range(N + 1):
            t = k * H
            w.writerow([repr(t)] + [repr(float(schedule(t)[n])) for n in names])
    out = tmpdir_path / "out.csv"
    subprocess.run([str(UVLM_BIN), "run", str(ROOT / "aircraft" / "transport.toml"),
                    "--inputs", str(inputs), "--csv", str(out), "--max-wake-rows",
                    str(PARAMS["max_wake_rows"])], check=True)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == N + 1
    lib = np.array([[float(r["time"])] + [float(r[n]) for n in OUTPUTS] for r in rows])
    assert np.allclose(lib[:, 0], fmu[:, 0], rtol=0, atol=1e-12)
    scale = np.maximum(np.abs(fmu[:, 1:]).max(axis=0), 1e-300)
    err = np.abs(lib[:, 1:] - fmu[:, 1:]) / scale
    assert err.max() <= 1e-12, dict(zip(OUTPUTS, err.max(axis=0)))
