"""The parameter-uncertainty specification (simmodheli.uncertainty)."""
import numpy as np
import pytest

import simmodheli as smh
from simmodheli.uncertainty import Uncertainty

NOMINAL = smh.load_preset("xtreme")


def test_draws_follow_the_spec_and_the_seed():
    spec = {"mass": {"dist": "normal", "std": 0.05, "relative": True},
            "mr_omega": {"dist": "uniform", "low": -3.0, "high": 3.0},
            "fus_x": {"dist": "normal", "mean": 0.01, "std": 0.002, "truncate": 2.0}}
    unc = Uncertainty(spec, NOMINAL)
    assert unc.names == ("mass", "mr_omega", "fus_x")
    a = [unc.sample(np.random.default_rng(7)) for _ in range(2)]
    assert a[0] == a[1]  # same seed, same airframe
    rng = np.random.default_rng(1)
    draws = [unc.sample_values(rng) for _ in range(4000)]
    mass = np.array([d["mass"] for d in draws])
    omega = np.array([d["mr_omega"] for d in draws])
    cg = np.array([d["fus_x"] for d in draws])
    assert abs(mass.mean() / NOMINAL.mass - 1) < 0.005 and abs(mass.std() / NOMINAL.mass - 0.05) < 0.005
    assert omega.min() >= NOMINAL.mr_omega - 3 and omega.max() <= NOMINAL.mr_omega + 3
    assert abs(omega.std() - 6 / np.sqrt(12)) < 0.1
    off = cg - NOMINAL.fus_x
    assert np.all(np.abs(off - 0.01) <= 2 * 0.002 + 1e-15)  # truncated at 2 sigma
    assert abs(off.mean() - 0.01) < 2e-4
    p = unc.sample(np.random.default_rng(3))
    assert isinstance(p, smh.Parameters) and p.mass != NOMINAL.mass and p.mr_radius == NOMINAL.mr_radius
    assert "mass" in repr(unc)


def test_bad_specs_name_the_offender():
    cases = [({"masss": {"dist": "normal", "std": 0.1}}, "masss"),
             ({"mass": {"dist": "lognormal", "std": 0.1}}, "dist"),
             ({"mass": {"dist": "normal"}}, "std"),
             ({"mass": {"dist": "normal", "std": -1}}, "std"),
             ({"mass": {"dist": "uniform", "low": 1, "high": 0}}, "low"),
             ({"mass": {"dist": "uniform", "low": 0, "high": 1, "std": 2}}, "unknown key"),
             ({"mass": {"dist": "normal", "std": float("nan")}}, "not finite"),
             ({"mass": {"dist": "normal", "std": 0.1, "relative": "yes"}}, "relative"),
             ({"mass": 0.1}, "expected a dict")]
    for spec, match in cases:
        with pytest.raises(ValueError, match=match):
            Uncertainty(spec, NOMINAL)
    int_keys = [k for k in NOMINAL if isinstance(NOMINAL[k], int)]
    if int_keys:
        with pytest.raises(ValueError, match="integer"):
            Uncertainty({int_keys[0]: {"dist": "normal", "std": 1}}, NOMINAL)
    # A draw that is no valid airframe is refused, not clipped.
    unc = Uncertainty({"mass": {"dist": "uniform", "low": -2.0, "high": -1.5, "relative": True}}, NOMINAL)
    with pytest.raises(ValueError, match="mass"):
        unc.sample(np.random.default_rng(0))


@pytest.mark.parametrize("k", [1e-300, 1e-3, 0.0099])
def test_truncation_that_cannot_be_met_is_refused(k):
    spec = {"mass": {"dist": "normal", "std": 0.05, "relative": True, "truncate": k}}
    with pytest.raises(ValueError, match=r"uncertainty\['mass'\]\['truncate'\] = .* redraws cannot be bounded") as e:
        Uncertainty(spec, NOMINAL)
    assert f"{k:g}" in str(e.value) and "0.01" in str(e.value)


def test_narrowest_truncation_draws_inside():
    from simmodheli.uncertainty import MIN_TRUNCATE

    spec = {"fus_x": {"dist": "normal", "std": 0.01, "truncate": MIN_TRUNCATE}}
    unc = Uncertainty(spec, NOMINAL)
    rng = np.random.default_rng(5)
    off = np.array([unc.sample_values(rng)["fus_x"] for _ in range(200)]) - NOMINAL.fus_x
    assert np.all(np.abs(off) <= MIN_TRUNCATE * 0.01 + 1e-15)


class _OutsideRng:
    """A generator whose normals are all far outside any truncation (counts its calls)."""

    calls = 0

    def standard_normal(self):
        self.calls += 1
        assert self.calls < 1_000_000, "the redraw loop is not bounded"
        return 50.0


def test_redraw_loop_is_bounded():
    from simmodheli.uncertainty import MAX_REDRAWS, _Entry

    entry = _Entry("fus_x", {"dist": "normal", "std": 0.01, "truncate": 1.0})
    rng = _OutsideRng()
    with pytest.raises(ValueError, match=rf"uncertainty\['fus_x'\]: no draw within truncate = 1 standard "
                                         rf"deviations in {MAX_REDRAWS} tries"):
        entry.offset(rng)
    assert rng.calls == MAX_REDRAWS


def test_value_range_holds_every_draw():
    nominal = NOMINAL
    spec = {"mr_omega": {"dist": "uniform", "low": -0.03, "high": 0.03, "relative": True},
            "mass": {"dist": "normal", "std": 0.5, "truncate": 2.0},
            "fus_x": {"dist": "normal", "std": 0.01}}
    unc = Uncertainty(spec, nominal)
    lo, hi = unc.value_range("mr_omega")
    assert np.isclose(lo, 0.97 * nominal["mr_omega"]) and np.isclose(hi, 1.03 * nominal["mr_omega"])
    assert np.allclose(unc.value_range("mass"), (nominal["mass"] - 1.0, nominal["mass"] + 1.0))
    # An untruncated normal reaches the parameter's physical range; an undrawn parameter is its nominal.
    r = nominal.ranges["fus_x"]
    assert unc.value_range("fus_x") == (float(r.min), float(r.max))
    assert unc.value_range("Ixx") == (nominal["Ixx"], nominal["Ixx"])
    rng = np.random.default_rng(0)
    for _ in range(200):
        draw = unc.sample_values(rng)
        for name, v in draw.items():
            low, high = unc.value_range(name)
            assert low <= v <= high, (name, v)
    with pytest.raises(ValueError, match="masss"):
        unc.value_range("masss")
