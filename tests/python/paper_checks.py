"""The checks of the paper's closed-loop manoeuvre (Figs. 14-20), shared by the paper's
model (test_control.py) and the model with servos (test_servos.py)."""
import math

import numpy as np
import pytest

LIMIT = math.radians(8.0)


def assert_paper_maneuver_tracks(r):
    assert r.success
    assert r.x.shape == (len(r.state_names), 601)
    assert r.u.shape == (4, 601)
    # z climbs 2 m and u reaches 2.6 m/s, following the references.
    assert r["z"][-1] - r["z"][0] == pytest.approx(-2.0, abs=0.02)
    assert r["u"][-1] == pytest.approx(2.6, abs=0.02)
    assert np.max(np.abs(r.error[0])) < 0.5
    assert np.all(np.abs(r.u) <= LIMIT)


def assert_inside_published_ranges(r):
    """MODEL.md section 6, Figs. 16-20 (the ranges the paper's plots span): collectives
    2.5..5 deg, v and w -1.2..0.2 m/s, rates +-0.06 rad/s, pitch and the heading change
    within +-3 deg. The cyclics and the roll angle are checked on their changes from the
    trim (the ranges of Figs. 17 and 20 also hold the paper's trim values, which the
    estimated airframe does not match exactly: see summary.md)."""
    d = np.degrees
    for name in ("theta0", "theta0t"):
        assert 2.5 <= d(r[name]).min() and d(r[name]).max() <= 5.0, name
    for name in ("v", "w"):
        assert -1.2 <= r[name].min() and r[name].max() <= 0.2, name
    for name in ("p", "q", "r"):
        assert np.max(np.abs(r[name])) <= 0.06, name
    assert np.max(np.abs(d(r["theta"]))) <= 3.0
    assert np.max(np.abs(d(r["psi"] - r["psi"][0]))) <= 3.0
    for name in ("theta1c", "theta1s"):
        assert np.ptp(d(r[name])) <= 1.2, name  # Fig. 17 spans 1.2 deg
    assert np.ptp(d(r["phi"])) <= 3.0
