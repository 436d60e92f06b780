"""Property tests (hypothesis, derandomized: reproducible): over random valid parameter
sets, states and inputs, ``derivatives`` and ``jacobian`` either return finite values or
raise ValueError / SolverError with a message; never a silent NaN, never a crash. Random
invalid parameters always raise ValueError naming the key.
"""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import simmodheli as smh
from simmodheli.parameters import KEYS

OPTIONS = [("dynamic", "second_order"), ("dynamic", "first_order"), ("dynamic", "none"),
           ("quasi_steady", "second_order"), ("quasi_steady", "first_order"), ("quasi_steady", "none")]
PRESETS = {name: smh.load_preset(name) for name in ("xtreme", "xcell60")}
SETTINGS = dict(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


def fl(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def parameter_sets(draw):
    """A preset with several keys replaced by plausible values (kept valid: R1 < R2)."""
    base = PRESETS[draw(st.sampled_from(sorted(PRESETS)))]
    candidates = {
        "mass": fl(3.0, 15.0),
        "mr_blades": st.integers(2, 5),
        "mr_rotation": st.sampled_from([-1, 1]),
        "mr_radius": fl(0.6, 1.1),
        "mr_chord": fl(0.04, 0.09),
        "mr_twist": fl(-0.2, 0.0),
        "mr_omega": fl(110.0, 200.0),
        "mr_flap_inertia": fl(0.02, 0.15),
        "mr_hinge_stiffness": fl(0.0, 200.0),
        "mr_hub_z": fl(-0.4, -0.1),
        "mr_hub_x": fl(-0.05, 0.05),
        "flybar_paddle_mass": fl(0.02, 0.06),
        "mixer_l1": fl(0.0, 0.04),
        "mixer_l2": fl(0.01, 0.04),
        "tr_radius": fl(0.1, 0.2),
        "tr_gear_ratio": fl(3.5, 6.0),
        "tr_twist": fl(-0.1, 0.0),
        "fus_area_x": fl(0.01, 0.2),
        "fus_area_z": fl(0.1, 0.3),
        "tp_area": fl(0.0, 0.03),
        "tp_wash_fraction": fl(0.0, 1.0),
        "fin_area": fl(0.0, 0.03),
        "fin_tr_wash_fraction": fl(0.0, 1.0),
    }
    keys = draw(st.lists(st.sampled_from(sorted(candidates)), min_size=3, max_size=10, unique=True))
    changes = {k: draw(candidates[k]) for k in keys}
    if draw(st.booleans()):
        # a realisable inertia tensor: the triangle inequalities, a small product Ixz
        ixx, izz = draw(fl(0.08, 0.6)), draw(fl(0.12, 0.8))
        lo, hi = abs(ixx - izz), ixx + izz
        changes["Ixx"], changes["Izz"] = ixx, izz
        changes["Iyy"] = lo + (hi - lo) * draw(fl(0.05, 0.95))
        ixz = draw(fl(-0.1, 0.1)) * min(ixx, izz)
        pm = sorted(np.linalg.eigvalsh([[ixx, -ixz], [-ixz, izz]]).tolist() + [changes["Iyy"]])
        changes["Ixz"] = ixz if pm[2] < 0.999 * (pm[0] + pm[1]) else 0.0
    if draw(st.booleans()):
        r2 = min(draw(fl(0.3, 0.62)), 0.9 * changes.get("mr_radius", base.mr_radius))
        changes["flybar_R2"] = r2
        changes["flybar_R1"] = r2 * draw(fl(0.4, 0.9))
    return base.replace(**changes)


@st.composite
def states_and_inputs(draw, n_states):
    x = np.zeros(n_states)
    x[0:3] = [draw(fl(-30.0, 30.0)) for _ in range(3)]
    x[3:6] = [draw(fl(-3.0, 3.0)) for _ in range(3)]
    x[6] = draw(fl(-math.pi, math.pi))
    x[7] = draw(fl(-1.4, 1.4))
    x[8] = draw(fl(-math.pi, math.pi))
    x[9:11] = [draw(fl(-100.0, 100.0)) for _ in range(2)]
    x[11] = -draw(fl(0.0, 3000.0))
    extra = n_states - 12
    flap = n_states in (22, 20, 18)
    for i in range(extra):
        # first the angles (flapping beta0..beta1s; bar theta1c, theta1s), then their rates
        is_rate = (flap and 3 <= i < 6) or (i - (6 if flap else 0) >= 2)
        x[12 + i] = draw(fl(-20.0, 20.0)) if is_rate else draw(fl(-0.3, 0.3))
    u = np.array([draw(fl(-0.4, 0.4)) for _ in range(4)])
    return x, u


@st.composite
def cases(draw):
    params = draw(parameter_sets())
    flapping, flybar = draw(st.sampled_from(OPTIONS))
    heli = smh.Helicopter(params, flapping, flybar)
    x, u = draw(states_and_inputs(heli.n_states))
    return heli, x, u


def _check_outcome(fn):
    """Run fn: finite result, or a ValueError / SolverError with a non-empty message."""
    try:
        out = fn()
    except (ValueError, smh.SolverError) as exc:
        assert str(exc).strip(), f"{type(exc).__name__} without a message"
        return None
    return out


@settings(max_examples=150, **SETTINGS)
@given(cases())
def test_derivatives_finite_or_clean_error(case):
    heli, x, u = case
    f = _check_outcome(lambda: heli.derivatives(x, u))
    if f is not None:
        assert f.shape == (heli.n_states,)
        assert np.all(np.isfinite(f)), f"non-finite derivatives {f} at x={x}, u={u}"
        # and the loads breakdown agrees with the derivatives' success
        L = heli.component_loads(x, u)
        for k in ("main_rotor", "tail_rotor", "fuselage", "tailplane", "fin", "total"):
            assert np.all(np.isfinite(L[k]["force"])) and np.all(np.isfinite(L[k]["moment"]))


@settings(max_examples=60, **SETTINGS)
@given(cases())
def test_jacobian_finite_or_clean_error(case):
    heli, x, u = case
    f = _check_outcome(lambda: heli.derivatives(x, u))
    J = _check_outcome(lambda: heli.jacobian(x, u))
    if J is not None:
        A, B = J
        assert A.shape == (heli.n_states, heli.n_states) and B.shape == (heli.n_states, 4)
        assert np.all(np.isfinite(A)) and np.all(np.isfinite(B)), f"non-finite Jacobian at x={x}, u={u}"
    # the two entry points agree on the domain
    assert (f is None) == (J is None), f"derivatives {'failed' if f is None else 'ok'} but jacobian did not"


def test_outcome_checker_can_fail():
    """_check_outcome lets other exceptions through, and the tests see NaN results."""
    with pytest.raises(RuntimeError):
        _check_outcome(lambda: (_ for _ in ()).throw(RuntimeError("x")))
    with pytest.raises(AssertionError):
        _check_outcome(lambda: (_ for _ in ()).throw(ValueError("")))


@settings(max_examples=400, **SETTINGS)
@given(parameter_sets())
def test_random_valid_sets_are_valid(params):
    """The generator makes valid sets that survive a TOML-free rebuild and build a model."""
    assert smh.Parameters(**params.as_dict()) == params
    assert smh.Helicopter(params).n_states == 22


# --- invalid parameters ------------------------------------------------------------------
FLOAT_KEYS = [k for k in KEYS if k not in ("mr_blades", "tr_blades", "mr_rotation")]
POSITIVE_KEYS = ("mass", "Ixx", "Iyy", "Izz", "mr_radius", "mr_chord", "mr_omega", "mr_flap_inertia",
                 "tr_radius", "tr_chord", "sea_level_density", "flybar_paddle_mass", "gravity")


@st.composite
def invalid_changes(draw):
    kind = draw(st.sampled_from(["nan", "inf", "negative", "radii", "blades", "unknown"]))
    if kind == "nan":
        key = draw(st.sampled_from(FLOAT_KEYS))
        return key, {key: float("nan")}
    if kind == "inf":
        key = draw(st.sampled_from(FLOAT_KEYS))
        return key, {key: draw(st.sampled_from([math.inf, -math.inf]))}
    if kind == "negative":
        key = draw(st.sampled_from(POSITIVE_KEYS))
        return key, {key: -draw(fl(0.0, 100.0))}
    if kind == "radii":
        r2 = draw(fl(0.2, 0.6))
        r1 = r2 * draw(fl(1.0, 2.0))
        # R1 >= R2: either key may be named, the validator checks R1 against R2
        return ("flybar_R1", "flybar_R2"), {"flybar_R1": r1, "flybar_R2": r2}
    if kind == "blades":
        key = draw(st.sampled_from(["mr_blades", "tr_blades"]))
        return key, {key: draw(st.integers(-3, 1))}
    key = draw(st.sampled_from(KEYS)) + draw(st.sampled_from(["_x", "2", "s"]))
    return key, {key: 1.0}


@settings(max_examples=150, **SETTINGS)
@given(st.sampled_from(sorted(PRESETS)), invalid_changes())
def test_invalid_parameters_name_the_key(preset, change):
    keys, changes = change
    keys = keys if isinstance(keys, tuple) else (keys,)
    with pytest.raises(ValueError) as info:
        PRESETS[preset].replace(**changes)
    msg = str(info.value)
    assert any(repr(k) in msg or f"{k} =" in msg for k in keys), msg


# --- flat pitch at rest (ground idle): the inflow root at CT = 0 ---------------------------
@pytest.mark.parametrize("which", ["main", "tail"])
@pytest.mark.parametrize("flapping,flybar", [("dynamic", "second_order"), ("quasi_steady", "none")])
def test_flat_pitch_at_rest_is_evaluable(which, flapping, flybar):
    h = smh.Helicopter(flapping=flapping, flybar=flybar)
    u = [0.0, 0.0, 0.0, 0.1] if which == "main" else [0.08, 0.0, 0.0, 0.0]
    f = h.derivatives(h.state(z=-10.0), u)
    assert np.all(np.isfinite(f))
