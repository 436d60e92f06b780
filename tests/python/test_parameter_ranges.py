"""Issue 13, parameters: every field has a physical range (with its unit) that validate()
enforces by key, value and range; integer fields refuse non-integers and huge values;
derivatives and jacobian check their output; flapping and bar angles are bounded."""
import math
import re

import numpy as np
import pytest

import simmodheli as s
from simmodheli import _core
from simmodheli.parameters import KEYS, RANGES, UNITS, Range

INT_KEYS = set(_core.HelicopterParameters.int_keys())


@pytest.fixture(scope="module")
def xtreme():
    return s.load_preset("xtreme")


def test_every_key_has_a_finite_range_holding_both_presets():
    assert set(RANGES) == set(KEYS)
    for name in s.available_presets():
        p = s.load_preset(name)
        for k in KEYS:
            r = RANGES[k]
            assert math.isfinite(r.min) and math.isfinite(r.max) and r.min < r.max, k
            assert p[k] in r, (name, k, p[k], str(r))
    assert s.load_preset("xtreme").ranges["mass"] == RANGES["mass"]


def test_range_notation():
    assert str(RANGES["mass"]) == "(0.0, 500.0]"
    assert str(RANGES["mr_blades"]) == "[2, 12]"
    assert str(RANGES["tp_stall_angle"]).startswith("(0.0, 1.5707963")
    r = Range(0.0, 1.0, True, False)
    assert 0.0 not in r and 1.0 in r and 0.5 in r and "x" not in r and math.nan not in r


@pytest.mark.parametrize("key", KEYS)
@pytest.mark.parametrize("huge", [1e300, -1e300])
def test_huge_values_refused_naming_key_value_and_range(xtreme, key, huge):
    with pytest.raises(ValueError) as e:
        xtreme.replace(**{key: huge})
    msg = str(e.value)
    assert msg.startswith(f"HelicopterParameters: {key} = "), msg
    assert str(RANGES[key]) in msg, msg
    if key not in INT_KEYS:
        assert UNITS[key] in msg and f"{huge!r}" in msg, msg


@pytest.mark.parametrize("value", [1e300, 10**30, 2.5, 13, -3, True, "2"])
def test_integer_fields_refuse_with_a_clear_message(xtreme, value):
    with pytest.raises(ValueError) as e:
        xtreme.replace(mr_blades=value)
    msg = str(e.value)
    assert "Unable to cast" not in msg
    assert msg.startswith(f"HelicopterParameters: mr_blades = {value!r} is invalid: must be an integer"), msg
    # the C++ struct refuses the same directly, never "Unable to cast"
    with pytest.raises(ValueError, match="must be an integer") as e2:
        _core.HelicopterParameters.from_dict({"mr_blades": value})
    assert "Unable to cast" not in str(e2.value)


def test_a_huge_integer_in_toml_is_refused(tmp_path, xtreme):
    path = tmp_path / "p.toml"
    xtreme.to_toml(path)
    text = path.read_text().replace("mr_blades = { value = 2,", "mr_blades = { value = " + "9" * 40 + ",")
    path.write_text(text)
    with pytest.raises(ValueError, match=r"mr_blades = 9+ is invalid: must be an integer in \[2, 12\]"):
        s.Parameters.from_toml(path)


@pytest.mark.parametrize("key", [k for k in KEYS if k not in INT_KEYS])
def test_range_ends_never_give_silent_nan(xtreme, key):
    """At each end of every range (others as the preset) the model is refused by a rule
    between fields, or its derivatives are finite, or it raises naming the entry."""
    r = RANGES[key]
    for end in (r.min, r.max):
        v = end
        if (end == r.min and r.min_open) or (end == r.max and r.max_open):
            v = end + (1e-9 if end == r.min else -1e-9) * max(1.0, abs(end))
        try:
            heli = s.Helicopter(xtreme.replace(**{key: v}))
        except ValueError as e:
            assert "is invalid" in str(e)
            continue
        x = heli.state(z=-10.0, u=2.0)
        try:
            d = heli.derivatives(x, np.radians([5, 0, 0.5, 3]))
        except (ValueError, s.SolverError) as e:
            assert "not finite" in str(e) or "did not converge" in str(e) or "Atmosphere" in str(e), str(e)
            continue
        assert np.all(np.isfinite(d)), (key, v, d)


@pytest.mark.parametrize("name", ["beta0", "beta1c", "beta1s", "beta1c_flybar", "beta1s_flybar"])
def test_rotor_angles_beyond_the_bound_are_refused_by_name(xtreme, name):
    h = s.Helicopter(xtreme)
    tp = h.trim(speed=2.0)
    x = tp.x.copy()
    x[h.state_index(name)] = 1e300
    for call in (lambda: h.derivatives(x, tp.u), lambda: h.jacobian(x, tp.u),
                 lambda: s.simulate(h, x, 0.1, tp.u)):
        # simulate names the argument and its index: "simulate: x0[12] (beta0) = 1e+300 rad ..."
        with pytest.raises(ValueError, match=rf"(state {name}|x0\[\d+\] \({name}\)) = 1e\+300 rad is beyond "
                                             r"the bound \|angle\| <= 1 rad"):
            call()
    x[h.state_index(name)] = 0.9  # inside the bound: evaluated
    assert np.all(np.isfinite(h.derivatives(x, tp.u)))


def test_a_bar_rate_that_drives_the_angle_out_is_a_solver_error_naming_it(xtreme):
    h = s.Helicopter(xtreme)
    tp = h.trim(speed=2.0)
    x = tp.x.copy()
    i = h.state_index("beta1c_flybar_dot")
    x[i] = 1e300  # was "Atmosphere: altitude = nan m", then "state beta0 = -nan"
    with pytest.raises(ValueError, match=rf"simulate: x0\[{i}\] \(beta1c_flybar_dot\) = 1e\+300 rad/s is beyond "
                                         r"the bound \|rate\| <= 1610 rad/s"):
        s.simulate(h, x, 0.1, tp.u)
    x[i] = 1600.0  # inside the bound, but it drives the bar's angle past 1 rad in ~1 ms
    with pytest.raises(s.SolverError) as e:
        s.simulate(h, x, 0.1, tp.u)
    # the first state driven out is named (the rate spreads through the step)
    assert re.search(r"state beta\w+ = \S+ rad(/s)? is beyond the bound", str(e.value)), str(e.value)
