"""examples/sixdof.py: the 6-DoF loop through the FMU has the short period of the
linear model built from `uvlm derivatives` of the same aircraft (within 15 %)."""

import sys

from conftest import ROOT

sys.path.insert(0, str(ROOT / "examples"))
import sixdof  # noqa: E402


def test_short_period_matches_linear_model(fmu_path):
    result, hist = sixdof.run(fmu_path, ROOT / "aircraft" / "transport.toml", t_end=1.6,
                              params={"max_wake_rows": 40})
    assert abs(result["omega_sixdof"] / result["omega_linear"] - 1.0) < 0.15, result
    assert abs(result["zeta_sixdof"] / result["zeta_linear"] - 1.0) < 0.15, result
    # the doublet excites the mode: pitch rate reaches several deg/s
    assert abs(hist[:, 6]).max() > 0.05
