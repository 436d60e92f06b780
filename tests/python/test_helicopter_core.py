"""The C++ helicopter model from Python: names, derivatives, exact Jacobian."""
import numpy as np
import pytest

import simmodheli as smh
from simmodheli import _core


@pytest.fixture(scope="module")
def model():
    return _core.HelicopterModel(smh.load_preset("xtreme").to_core())


def test_names(model):
    assert model.n_states == 22
    assert model.state_names[:12] == list(smh.RIGID_BODY_STATE_NAMES)
    assert model.input_names == ["theta0", "theta1c", "theta1s", "theta0t"]


def test_jacobian_matches_central_differences(model):
    rng = np.random.default_rng(1)
    x = np.zeros(22)
    x[:12] = [2.0, 0.3, -0.2, 0.05, -0.04, 0.1, 0.02, -0.03, 0.4, 0.0, 0.0, -20.0]
    x[12:] = rng.normal(scale=0.01, size=10)
    u = np.array([0.08, 0.01, -0.01, 0.06])
    A, B = model.jacobian(x, u)
    h = 1e-6
    Afd = np.column_stack([(model.derivatives(x + h * e, u) - model.derivatives(x - h * e, u)) / (2 * h) for e in np.eye(22)])
    Bfd = np.column_stack([(model.derivatives(x, u + h * e) - model.derivatives(x, u - h * e)) / (2 * h) for e in np.eye(4)])
    np.testing.assert_allclose(A, Afd, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(B, Bfd, rtol=1e-5, atol=1e-5)


def test_bad_state_is_a_value_error(model):
    with pytest.raises(ValueError, match="expected 22, got 5"):
        model.derivatives(np.zeros(5), np.zeros(4))
    x = np.zeros(22)
    x[3] = np.nan
    with pytest.raises(ValueError, match="state p = nan"):
        model.derivatives(x, np.zeros(4))
