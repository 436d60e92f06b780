"""The foundation: package metadata, the CVODE wrapper and the rigid body from Python."""
import subprocess
import sys
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

import numpy as np
import pytest
from scipy.linalg import expm

import simmodheli as smh

ROOT = Path(__file__).resolve().parents[2]


def test_single_version_from_pyproject():
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert smh.__version__ == version
    assert smh._core.__version__ == version


def stiff():
    V = np.array([[1.0, 0.3], [-0.4, 1.0]])
    return V @ np.diag([-1.0, -322.0]) @ np.linalg.inv(V)


@pytest.mark.parametrize("with_jac", [True, False])
def test_stiff_linear_system_against_matrix_exponential(with_jac):
    A = stiff()
    x0 = np.array([1.0, 2.0])
    t = np.linspace(0.0, 3.0, 31)
    res = smh.integrate(lambda t, x: A @ x, t, x0, jac=(lambda t, x: A) if with_jac else None,
                        rtol=1e-10, atol=1e-12)
    assert res.success
    assert res.x.shape == (2, 31)
    exact = np.column_stack([expm(A * tk) @ x0 for tk in t])
    np.testing.assert_allclose(res.x, exact, atol=1e-8)
    assert res.stats["steps"] > 10
    if with_jac:
        assert res.njev > 0 and res.stats["rhs_evals_for_jacobian"] == 0
    else:
        assert res.stats["rhs_evals_for_jacobian"] > 0


def test_throwing_rhs_raises_solver_error_and_process_survives():
    def f(t, x):
        if t > 0.5:
            raise ValueError("blade strike")
        return -x

    with pytest.raises(smh.SolverError) as info:
        smh.integrate(f, [0.0, 1.0], [1.0])
    err = info.value
    assert "right-hand side routine failed" in str(err)  # CVODE's own message
    assert "blade strike" in str(err)
    assert isinstance(err.__cause__, ValueError)
    assert err.flag_name == "CV_RHSFUNC_FAIL" and err.function == "CVode"
    assert 0.4 < err.t <= 1.0
    # The interpreter and the library go on working.
    res = smh.integrate(lambda t, x: -x, [0.0, 1.0], [1.0], rtol=1e-10, atol=1e-12)
    assert res.x[0, -1] == pytest.approx(np.exp(-1.0), rel=1e-8)


def test_wrong_sized_rhs_output_is_reported():
    with pytest.raises(smh.SolverError, match="expected 2, got 3"):
        smh.integrate(lambda t, x: np.zeros(3), [0.0, 1.0], [1.0, 2.0])


def test_partial_result_without_raising():
    res = smh.integrate(lambda t, x: stiff() @ x, [0.0, 1e-6, 100.0], [1.0, 1.0], max_steps=5,
                        raise_on_failure=False)
    assert not res.success
    assert "CV_TOO_MUCH_WORK" in res.message
    assert res.t.size == 2 and res.x.shape == (2, 2)


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        (dict(rtol=-1.0), "rtol = -1"),
        (dict(atol=0.0), "atol = 0"),
        (dict(atol=[1e-9, -1.0]), "atol_vector[1] = -1"),
    ],
)
def test_bad_options_name_the_value(kwargs, needle):
    with pytest.raises(ValueError, match=needle.replace("[", r"\[").replace("]", r"\]")):
        smh.integrate(lambda t, x: -x, [0.0, 1.0], [1.0, 1.0], **kwargs)


def test_bad_times_and_states():
    with pytest.raises(ValueError, match=r"t_eval\[2\] = 0.5"):
        smh.integrate(lambda t, x: -x, [0.0, 1.0, 0.5], [1.0])
    with pytest.raises(ValueError, match=r"x0\[1\] = nan"):
        smh.integrate(lambda t, x: -x, [0.0, 1.0], [1.0, np.nan])


def body(gravity=smh.STANDARD_GRAVITY):
    return smh.RigidBody.from_moments(8.2, 0.18, 0.34, 0.28, Ixz=0.03, gravity=gravity)


def test_free_fall_closed_form():
    x0 = np.zeros(12)
    x0[6:9] = [0.3, -0.2, 1.1]
    t = np.linspace(0.0, 3.0, 7)
    res = smh.simulate_rigid_body(body(), x0, t)
    g = smh.STANDARD_GRAVITY
    np.testing.assert_allclose(res["z"], 0.5 * g * t**2, atol=1e-8)
    R = smh.rotation_body_to_earth(0.3, -0.2, 1.1)
    v_body = R.T @ np.vstack([0 * t, 0 * t, g * t])
    np.testing.assert_allclose(res.x[0:3], v_body, atol=1e-8)
    assert res.state_names == list(smh.RIGID_BODY_STATE_NAMES)


def test_torque_free_conservation_from_python():
    b = body(gravity=0.0)
    x0 = np.zeros(12)
    x0[0:3] = [1.0, -0.5, 0.2]
    x0[3:6] = [0.6, 2.0, -0.8]
    x0[6:9] = [1.4, -0.2, 0.3]
    res = smh.simulate_rigid_body(b, x0, np.linspace(0.0, 100.0, 501), rtol=1e-12, atol=1e-14)
    E = np.array([b.kinetic_energy(c) for c in res.x.T])
    H = np.array([b.angular_momentum_earth(c) for c in res.x.T])
    assert np.max(np.abs(E / E[0] - 1.0)) < 1e-8
    assert np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0]) < 1e-8


def test_rigid_body_jacobian_matches_central_differences():
    b = body()
    x = np.array([3.0, -0.5, 0.4, 0.2, -0.3, 0.5, 0.1, -0.2, 2.0, 1.0, 2.0, -3.0])
    f, n = np.array([1.0, -2.0, -70.0]), np.array([0.1, 0.2, -0.3])
    A, B = b.jacobian(x, f, n)
    h = 1e-6
    Afd = np.column_stack([(b.derivatives(x + h * e, f, n) - b.derivatives(x - h * e, f, n)) / (2 * h)
                           for e in np.eye(12)])
    z = np.concatenate([f, n])
    Bfd = np.column_stack([(b.derivatives(x, *np.split(z + h * e, 2)) - b.derivatives(x, *np.split(z - h * e, 2))) / (2 * h)
                           for e in np.eye(6)])
    np.testing.assert_allclose(A, Afd, atol=1e-7)
    np.testing.assert_allclose(B, Bfd, atol=1e-7)


def test_bad_rigid_body_input():
    with pytest.raises(ValueError, match="mass = -2"):
        smh.RigidBody.from_moments(-2.0, 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="positive definite"):
        smh.RigidBody.from_moments(1.0, 1.0, 1.0, 1.0, Ixz=3.0)
    with pytest.raises(ValueError, match="expected 12, got 11"):
        body().derivatives(np.zeros(11))
    x = np.zeros(12)
    x[7] = np.pi / 2
    with pytest.raises(ValueError, match="Euler angle singularity"):
        body().derivatives(x)
    with pytest.raises(ValueError, match="expected 12, got 3"):
        smh.simulate_rigid_body(body(), np.zeros(3), [0.0, 1.0])


def test_demo_command(tmp_path):
    out = tmp_path / "res"
    proc = subprocess.run([sys.executable, "-m", "simmodheli", "demo", "--out", str(out), "--t-final", "5"],
                          capture_output=True, text=True, check=True)
    assert "kinetic energy drift" in proc.stdout
    data = np.loadtxt(out / "rigid_body_tumble.csv", delimiter=",", skiprows=1)
    assert data.shape == (251, 13)
    assert (out / "summary.md").exists()
