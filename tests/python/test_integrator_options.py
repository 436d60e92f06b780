"""IntegratorOptions from its C++ table (IntegratorOptions::fields()): every option is an
attribute with the C++ default and a constructor argument, by name or by position in the
table's order, and a bad one is refused by name."""
from __future__ import annotations

import numpy as np
import pytest

import simmodheli as smh

FIELDS = smh.IntegratorOptions.fields()
NAMES = [f["name"] for f in FIELDS]
# A value other than the default, of the field's type, for each option.
OTHER = {"rtol": 1e-5, "atol": 1e-7, "atol_vector": np.array([1e-6, 2e-6]), "max_steps": 123, "max_step": 0.25,
         "initial_step": 1e-3, "max_order": 3, "linear_solver": "sundials_dense", "method": "adams",
         "erk_table": "dormand_prince_7_4_5", "stability_limit_detection": True, "relinearization_threshold": 0.05}


def test_the_table_lists_every_attribute_with_its_default_and_doc():
    assert NAMES[:2] == ["rtol", "atol"]  # IntegratorOptions(rtol, atol) by position, as in C++
    assert set(NAMES) == set(OTHER), "a new option needs a value in OTHER"
    default = smh.IntegratorOptions()
    for f in FIELDS:
        assert f["doc"], f["name"]
        np.testing.assert_array_equal(getattr(default, f["name"]), f["default"])
        assert f["name"] in smh.IntegratorOptions.__init__.__doc__
    assert (default.method, default.linear_solver, default.rtol) == ("bdf", "eigen_dense", 1e-8)


@pytest.mark.parametrize("name", NAMES)
def test_each_option_by_name_by_attribute_and_in_the_repr(name):
    value = OTHER[name]
    by_name = smh.IntegratorOptions(**{name: value})
    np.testing.assert_array_equal(getattr(by_name, name), value)
    by_attribute = smh.IntegratorOptions()
    setattr(by_attribute, name, value)
    np.testing.assert_array_equal(getattr(by_attribute, name), value)
    assert f"{name}=" in repr(by_name)
    for other in NAMES:  # the others keep their defaults
        if other != name:
            np.testing.assert_array_equal(getattr(by_name, other), getattr(smh.IntegratorOptions(), other))


def test_options_by_position_in_the_tables_order():
    values = [OTHER[n] for n in NAMES]
    opts = smh.IntegratorOptions(*values)
    for n, v in zip(NAMES, values):
        np.testing.assert_array_equal(getattr(opts, n), v)
    assert smh.IntegratorOptions(1e-6, 1e-9).atol == 1e-9


def test_bad_options_are_refused_by_name():
    with pytest.raises(ValueError, match=r"unknown option 'rtoll'; the options are rtol, atol"):
        smh.IntegratorOptions(rtoll=1e-6)
    with pytest.raises(ValueError, match="rtol given twice"):
        smh.IntegratorOptions(1e-6, rtol=1e-7)
    with pytest.raises(ValueError, match=f"{len(NAMES) + 1} positional values, but {len(NAMES)} options"):
        smh.IntegratorOptions(*([1.0] * (len(NAMES) + 1)))
    with pytest.raises(ValueError, match=r"IntegratorOptions.rtol: expected a number, got 'tight'"):
        smh.IntegratorOptions(rtol="tight")
    with pytest.raises(ValueError, match=r"IntegratorOptions.max_steps: expected an integer, got 1.5"):
        smh.IntegratorOptions(max_steps=1.5)
    with pytest.raises(ValueError, match=r"IntegratorOptions.stability_limit_detection: expected True or False"):
        smh.IntegratorOptions(stability_limit_detection="yes")
    with pytest.raises(ValueError, match=r"method = 'euler' is not one of bdf, adams"):
        smh.IntegratorOptions(method="euler")
    with pytest.raises(ValueError, match=r"linear_solver = 'klu' is not one of eigen_dense, sundials_dense"):
        smh.IntegratorOptions(linear_solver="klu")
    opts = smh.IntegratorOptions()
    with pytest.raises(ValueError, match=r"IntegratorOptions.max_step: expected a number, got None"):
        opts.max_step = None
    opts.atol_vector = [1e-6]
    opts.atol_vector = None  # back to the scalar atol
    assert opts.atol_vector.size == 0


def test_both_linear_solvers_solve_alike():
    # A stiff linear system, BDF with each dense solver: the same solution within the tolerance.
    A = np.array([[-1000.0, 1.0], [0.0, -1.0]])
    out = {}
    for solver in ("eigen_dense", "sundials_dense"):
        opts = smh.IntegratorOptions(rtol=1e-9, atol=1e-12, linear_solver=solver)
        integ = smh.Integrator(lambda t, x: A @ x, np.array([1.0, 1.0]), jac=lambda t, x: A, options=opts)
        out[solver] = integ.advance_to(1.0)
    np.testing.assert_allclose(out["eigen_dense"], out["sundials_dense"], rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(out["eigen_dense"][1], np.exp(-1.0), rtol=1e-7)
