"""One solver-settings object from Python to C++: the method names, the presets and their
descriptions come from the C++ tables, every runner resolves its keywords through one
SolverSettings (simmodheli::apply_solver_settings), and each integrator declares what it
supports."""
from __future__ import annotations

import numpy as np
import pytest

import simmodheli as smh
from simmodheli import _core, _solver_settings, control


@pytest.fixture(scope="module")
def heli():
    return smh.Helicopter(smh.load_preset("xtreme"))


def test_the_names_and_descriptions_are_the_cpp_tables():
    rows = _core.method_table()
    assert smh.METHODS == tuple(r["name"] for r in rows)
    assert smh.METHODS[:4] == ("bdf", "adams", "rk4", "etdrk4")
    assert smh.ERK_TABLES == tuple(r["name"] for r in rows if r["method"] == "erk")
    assert "ark436l2sa_erk_6_3_4" in smh.ERK_TABLES and len(smh.ERK_TABLES) == 10
    assert control.ACCURACY_PRESETS == dict(_core.accuracy_table())
    assert tuple(control.ACCURACY_PRESETS) == ("fast", "balanced", "accurate")
    assert "ETDRK4" in control.ACCURACY_PRESETS["fast"]
    for r in rows:
        caps = r["capabilities"]
        assert caps["error_control"] != caps["fixed_step"], r["name"]  # one or the other sets the steps
        assert r["description"], r["name"]
    by_name = {r["name"]: r["capabilities"] for r in rows}
    assert by_name["bdf"]["jacobian"] and by_name["bdf"]["history"] and by_name["bdf"]["stability_limit_detection"]
    assert by_name["rk4"]["fixed_step"] and not by_name["rk4"]["dense_output"]
    assert by_name["etdrk4"]["jacobian"] and not by_name["adams"]["jacobian"]


def test_each_integrator_declares_its_capabilities():
    rows = {r["name"]: r["capabilities"] for r in _core.method_table()}
    for name in ("bdf", "adams", "rk4", "etdrk4", "dormand_prince_7_4_5"):
        opts = smh.IntegratorOptions(max_step=0.01)
        _solver_settings.set_method(opts, name)
        integ = smh.Integrator(lambda t, x: -x, np.ones(1), options=opts)
        assert integ.capabilities == rows[name], name
        np.testing.assert_allclose(integ.advance_to(0.05, stop=True), np.exp([-0.05]), rtol=1e-5)


def test_the_settings_resolve_as_the_keywords_did(heli):
    omega = heli.params["mr_omega"]
    # No preset: BDF at rtol 1e-6, atol 1e-8, restart; then the overrides.
    opts, policy = _solver_settings.run_options(heli)
    assert (opts.method, opts.rtol, opts.atol, opts.max_step, policy) == ("bdf", 1e-6, 1e-8, 0.0,
                                                                        _core.InputChange.restart)
    opts, policy = _solver_settings.run_options(heli, None, rtol=1e-7, atol=np.full(heli.n_states, 1e-9),
                                                method="fehlberg_13_7_8", on_input_change="continue")
    assert (opts.method, opts.erk_table, opts.rtol, policy) == ("erk", "fehlberg_13_7_8", 1e-7,
                                                                _core.InputChange.continue_)
    np.testing.assert_array_equal(opts.atol_vector, np.full(heli.n_states, 1e-9))
    # A preset: its options, then the overrides (a scalar atol replaces its per-state ones).
    preset, preset_policy = _core.accuracy_preset(heli.core, "fast")
    opts, policy = _solver_settings.run_options(heli, "fast")
    assert (opts.method, opts.max_step, opts.relinearization_threshold) == (
        "etdrk4", preset.max_step, preset.relinearization_threshold)
    assert opts.max_step == pytest.approx(3.5 / omega) and policy == preset_policy
    np.testing.assert_array_equal(opts.atol_vector, preset.atol_vector)
    opts, _ = _solver_settings.run_options(heli, "fast", atol=1e-7, method="rk4", max_step=0.7 / omega,
                                           max_steps=500)
    assert (opts.method, opts.atol, opts.atol_vector.size, opts.max_step, opts.max_steps) == (
        "rk4", 1e-7, 0, 0.7 / omega, 500)
    # The object itself, as the runners hand it to C++.
    s = _solver_settings.settings("balanced", rtol=1e-6, max_order=3)
    assert (s.accuracy, s.rtol, s.max_order, s.method, s.max_step) == ("balanced", 1e-6, 3, None, None)
    opts, _ = _core.apply_solver_settings(heli.core, s)
    assert (opts.method, opts.rtol, opts.max_order) == ("adaptive_etdrk4", 1e-6, 3)


def test_bad_settings_are_refused_by_name(heli):
    with pytest.raises(ValueError, match="accuracy = 'quick'"):
        _solver_settings.run_options(heli, "quick")
    with pytest.raises(ValueError, match="method = 'rk45'"):
        _solver_settings.run_options(heli, "fast", method="rk45")
    with pytest.raises(ValueError, match="rtol"):
        _solver_settings.run_options(heli, None, rtol=-1.0)
    with pytest.raises(ValueError, match="on_input_change = 'later'"):
        _solver_settings.run_options(heli, "balanced", on_input_change="later")
    with pytest.raises(ValueError, match="is not one of"):  # the C++ check, for a caller of the core
        _core.SolverSettings(method="rk45")


def test_every_runner_takes_the_same_settings(heli):
    # The closed loop, the Simulator and the batch runner resolve the same keywords to the
    # same options: the same first sample, bit for bit.
    tp = heli.trim(speed=2.0)
    lq = control.design_lq(heli, tp)
    man = smh.maneuvers.paper_maneuver()
    for kw in ({"accuracy": "fast"}, {"accuracy": "balanced", "method": "bdf", "rtol": 1e-6},
               {"accuracy": "fast", "method": "rk4", "max_step": 0.7 / heli.params["mr_omega"]}):
        res = control.simulate_closed_loop(heli, lq, man, 0.04, **kw)
        batch = smh.batch.closed_loop(heli, lq, man, 0.04, n=1, **kw)
        np.testing.assert_array_equal(np.asarray(batch.x)[0], res.x)


def test_the_settings_are_one_table():
    # The C++ table (SolverSettings::fields()) is the one list: the bindings' attributes,
    # the Python checks and every runner's keywords read it.
    import inspect

    rows = _core.SolverSettings.fields()
    names = [r["name"] for r in rows]
    assert names[:3] == ["accuracy", "method", "rtol"] and "atol_vector" in names and all(r["doc"] for r in rows)
    defaults = {r["name"]: r["default"] for r in rows}
    assert defaults["max_steps"] == 100000 and defaults["accuracy"] is None
    s = _core.SolverSettings()
    for r in rows:
        value = getattr(s, r["name"])
        assert (value.size == 0) if r["name"] == "atol_vector" else value == r["default"], r["name"]
        assert r["name"] + "=" in repr(s)
    assert _solver_settings.NAMES == tuple(n for n in names if n != "atol_vector")
    assert set(_solver_settings._CHECKS) == set(_solver_settings.NAMES)
    runners = (control.simulate_closed_loop, smh.Simulator.__init__, smh.batch.closed_loop,
               smh.montecarlo.closed_loop)
    for f in runners:
        missing = set(_solver_settings.NAMES) - set(inspect.signature(f).parameters)
        assert not missing, (f.__qualname__, missing)
    s = _core.SolverSettings(accuracy="fast", rtol=1e-5, atol_vector=np.ones(3), on_input_change=_core.InputChange.restart)
    assert (s.accuracy, s.rtol, s.atol, s.on_input_change) == ("fast", 1e-5, None, _core.InputChange.restart)
    np.testing.assert_array_equal(s.atol_vector, np.ones(3))
    assert "SolverSettings(accuracy='fast', method=None, rtol=1e-05" in repr(s)


def test_unknown_or_mistyped_settings_are_refused_by_name():
    with pytest.raises(ValueError, match="unknown setting 'rtoll'; the settings are accuracy, method, rtol"):
        _core.SolverSettings(rtoll=1e-6)
    with pytest.raises(ValueError, match=r"SolverSettings.max_order: 'three' is of the wrong type"):
        _core.SolverSettings(max_order="three")
    with pytest.raises(ValueError, match="accuracy = 'quick' is not one of fast, balanced, accurate"):
        _core.SolverSettings(accuracy="quick")
    with pytest.raises(ValueError, match=r"unknown solver setting 'rtoll'; the settings are \['accuracy'"):
        _solver_settings.settings("fast", rtoll=1e-6)
    with pytest.raises(ValueError, match="max_steps"):
        _solver_settings.settings("fast", max_steps=0)
