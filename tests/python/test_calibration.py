"""The xtreme preset's calibration (tools/calibrate_xtreme.py): its identifiability report
reproduces (free values determined by the paper's numbers, well inside their bounds, with
small standard errors and no strong correlation; the preset at the fit), the values set for
a qualitative result inside the interval it allows, the calibrated keys are exactly those,
and every check of the paper passes."""
import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

import simmodheli as smh

TOOL = Path(__file__).resolve().parents[2] / "tools" / "calibrate_xtreme.py"


@pytest.fixture(scope="module")
def cal():
    spec = importlib.util.spec_from_file_location("calibrate_xtreme", TOOL)
    module = importlib.util.module_from_spec(spec)
    sys.modules["calibrate_xtreme"] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def preset():
    return smh.load_preset("xtreme")


@pytest.fixture(scope="module")
def rep(cal, preset):
    return cal.report(preset)


def test_fitted_targets_within_issue_4_tolerances(cal, rep):
    for key, t in cal.TARGETS.items():
        if t.fitted:
            assert abs(rep["targets"][key] - t.paper) <= 2 * t.sigma, (key, rep["targets"][key])


def test_free_values_are_identified(cal, rep, preset):
    """Each free value moves the fitted targets: the smallest singular value of the weighted
    sensitivity to the values' logarithms is at least 1 (a 100 % change moves them by one
    standard deviation), the Gauss-Newton standard errors are under 30 %, no two free values
    correlate above 0.9, and each lies well inside its physical bounds."""
    ident = rep["identifiability"]
    assert ident["singular_values"].min() >= 1.0
    assert np.all(ident["relative_errors"] < 0.30), ident["relative_errors"]
    assert ident["high_correlations"] == []
    for key, (lo, hi, _) in cal.FREE.items():
        z = math.log(preset[key])
        assert math.log(lo) + 0.1 < z < math.log(hi) - 0.1, (key, preset[key], lo, hi)


def test_preset_is_at_the_fit(cal, rep, preset):
    """One Gauss-Newton step from the preset moves no free value by 1 %: the written values
    are the least-squares fit."""
    fitted = np.array([t.fitted for t in cal.TARGETS.values()])
    S = rep["identifiability"]["S"][fitted]
    r = cal.weighted(rep["targets"])
    step = -np.linalg.lstsq(S, r, rcond=None)[0]
    assert np.all(np.abs(step) < 0.01), dict(zip(cal.FREE, step))


def test_calibrated_keys_are_the_free_and_set_values(cal, preset):
    calibrated = {k for k, s in preset.sources.items() if s == "calibrated"}
    assert calibrated == set(cal.FREE) | set(cal.SET)
    for k in calibrated:
        assert "tools/calibrate_xtreme.py" in preset.notes[k], k


def test_set_values_inside_what_the_paper_allows(cal, rep, preset):
    for key, (lo, hi) in rep["set_intervals"].items():
        assert lo < preset[key] < hi, (key, preset[key], lo, hi)


def test_every_check_of_the_paper_passes(rep):
    failed = [(what, model) for what, model, ok in rep["checks"] if not ok]
    assert failed == []


def test_tail_rotor_in_real_proportions(preset):
    """R_tr / R 0.16..0.19 and a tail tip speed 0.7..0.85 of the main rotor's, as on real
    model helicopters (the X-Cell 60: 0.168 and 0.78)."""
    assert 0.16 <= preset.tr_radius / preset.mr_radius <= 0.19
    assert 0.70 <= preset.tr_radius * preset.tr_gear_ratio / preset.mr_radius <= 0.85
    assert preset.flybar_rod_inertia > 0.0


def test_paddle_lift_slope_follows_its_aspect_ratio(cal, preset):
    span = preset.flybar_R2 - preset.flybar_R1
    assert preset.flybar_lift_slope == pytest.approx(cal.paddle_lift_slope(span, preset.flybar_paddle_chord), rel=1e-5)
    assert cal.paddle_lift_slope(1e3, 1.0) == pytest.approx(2 * math.pi, rel=1e-2)  # the 2-D limit


def test_report_command():
    """`python tools/calibrate_xtreme.py --report` prints the identifiability report (the same
    numbers as the report above: docs/airframes.md's generated block holds them) and every
    check passes."""
    import subprocess

    out = subprocess.run([sys.executable, str(TOOL), "--report"], capture_output=True, text=True, check=True).stdout
    for heading in ("Targets (paper, model", "Free values (bounds; standard error from the Gauss-Newton covariance)",
                    "Singular values (fitted targets):", "Correlations above 0.9: none",
                    "Values set to satisfy a qualitative result", "Checks:"):
        assert heading in out, heading
    assert "[FAIL]" not in out and out.count("[pass]") >= 11
