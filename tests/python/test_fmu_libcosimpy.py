"""A second master: libcosim (Open Simulation Platform) through libcosimpy runs the FMU
and gets the same loads as fmpy for the same inputs."""

import numpy as np
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from conftest import OUTPUTS, level_flight, run_schedule

H = 0.01
N = 20
SPEED = 40.0
ALPHA = np.radians(3.0)
DELTA_E = np.radians(-1.0)
PARAMS = {"max_wake_rows": 30}


def inputs(_t=0.0):
    x = level_flight(SPEED, ALPHA)
    x["delta_elevator"] = DELTA_E
    return x


def test_libcosim_runs_the_fmu_like_fmpy(fmu_path, model_description, unzipped):
    execution = CosimExecution.from_step_size(step_size=int(round(H * 1e9)))
    slave = CosimLocalSlave(fmu_path=fmu_path, instance_name="aero")
    index = execution.add_local_slave(local_slave=slave)
    refs = {v.name: v.valueReference for v in model_description.modelVariables}
    for name, value in inputs().items():
        execution.real_initial_value(index, refs[name], float(value))
    execution.integer_initial_value(index, refs["max_wake_rows"], PARAMS["max_wake_rows"])
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    assert execution.step(step_count=N)
    values = observer.last_real_values(index, [refs[n] for n in OUTPUTS])
    cosim = dict(zip(OUTPUTS, values))
    wake = observer.last_integer_values(index, [refs["wake_panels"]])[0]

    reference = run_schedule(model_description, unzipped, inputs, H, N, PARAMS)[-1]
    fmpy_out = dict(zip(OUTPUTS, reference[1:]))
    assert wake > 0
    for name in OUTPUTS:
        assert np.isfinite(cosim[name]), name
        assert np.isclose(cosim[name], fmpy_out[name], rtol=1e-12, atol=1e-12), (
            name, cosim[name], fmpy_out[name])
