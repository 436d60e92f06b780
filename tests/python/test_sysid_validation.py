"""The hybrid (tip-path-plane) structure, the physical model reduced to it, and the
blade360cfx preset against the identified Blade 360 CFX (simmodheli.sysid.hybrid and
.validation, docs/validation.md)."""
import numpy as np
import pytest

import simmodheli as smh
from simmodheli.sysid import (HybridModel, fit_to_identified, identified_models, load_identified,
                              reduce_to_hybrid, validate)
from simmodheli.sysid.hybrid import HYBRID_INPUTS, HYBRID_STATES, input_map
from simmodheli.sysid.validation import FIT_RESPONSES


@pytest.fixture(scope="module")
def ident():
    return load_identified("blade360cfx")


@pytest.fixture(scope="module")
def blade():
    h = smh.Helicopter(smh.load_preset("blade360cfx"), flybar="none")
    return h, h.linearize(h.trim())


def test_the_identified_model_as_shipped(ident):
    """The numbers of the identified model, in the structure's places."""
    assert "blade360cfx" in identified_models()
    m = ident.model
    assert m.delay == 0.040 and ident.mass == 1.41 and ident.radius == 0.405 and ident.rotor_speed == 230.0
    A, B = m.matrices()
    s, u = {n: i for i, n in enumerate(HYBRID_STATES)}, {n: i for i, n in enumerate(HYBRID_INPUTS)}
    tau = 0.0353
    assert A[s["a"], s["a"]] == pytest.approx(-1 / tau) and A[s["b"], s["b"]] == pytest.approx(-1 / tau)
    assert A[s["b"], s["a"]] == pytest.approx(1.0477 / tau) and A[s["a"], s["b"]] == pytest.approx(-1.0057 / tau)
    assert A[s["a"], s["q"]] == -1 and A[s["b"], s["p"]] == -1
    assert A[s["p"], s["b"]] == 5115.2 and A[s["q"], s["a"]] == 796.7
    assert A[s["u"], s["theta"]] == A[s["u"], s["a"]] == -m.gravity
    assert B[s["b"], u["lat"]] == pytest.approx(0.2375 / tau) and B[s["w"], u["col"]] == -22.3239


def test_the_hybrid_heave_response_has_its_closed_form(ident):
    """w/col of the hybrid structure is Zcol e^(-j w d) / (j w - Zw): nothing else enters."""
    w = np.geomspace(0.1, 50, 30)
    d = ident.model.derivatives
    exact = d["Zcol"] * np.exp(-1j * w * 0.040) / (1j * w - d["Zw"])
    assert np.allclose(ident.model.response(w, "w", "col"), exact, rtol=1e-12)


def test_an_articulated_rotor_reduces_to_chens_time_constant():
    """No hub spring: the reduced tip-path-plane time constant. Dropping the accelerations
    of the hover multiblade equations, [g 2; -2 g] beta' = -Omega [0 g; -g 0] beta with
    g = gamma/8, gives tau = (g^2 + 4) / (2 g Omega) = 16 / (gamma Omega) (1 + (gamma/16)^2):
    Chen's 16 / (gamma Omega) (1980) with its neglected (gamma/16)^2 (5 % here)."""
    p = smh.load_preset("xcell60").replace(mr_hinge_stiffness=0.0)
    h = smh.Helicopter(p, flybar="none")
    hm = reduce_to_hybrid(h.linearize(h.trim()))
    gamma = p.sea_level_density * p.mr_lift_slope * p.mr_chord * p.mr_radius ** 4 / p.mr_flap_inertia
    assert hm.derivatives["tau_f"] == pytest.approx(16 / (gamma * p.mr_omega) * (1 + (gamma / 16) ** 2), rel=0.005)
    assert hm.derivatives["tau_f"] != pytest.approx(16 / (gamma * p.mr_omega), rel=0.03)


@pytest.mark.parametrize("preset", ["xtreme", "xcell60"])
def test_the_reduction_lags_the_shaft_for_either_rotation(preset):
    """a' = -q and b' = -p up to the aerodynamic terms, for an anticlockwise (xtreme) and a
    clockwise (xcell60) rotor, and a positive flapping moment on both axes."""
    h = smh.Helicopter(smh.load_preset(preset), flybar="none")
    hm = reduce_to_hybrid(h.linearize(h.trim()))
    assert hm.rate_coupling["a_q"] == pytest.approx(-1, abs=0.05)
    assert hm.rate_coupling["b_p"] == pytest.approx(-1, abs=0.05)
    assert hm.derivatives["Lb"] > 0 and hm.derivatives["Ma"] > 0
    assert hm.derivatives["Zcol"] < 0


def test_the_reduction_keeps_the_rotor_body_modes(blade):
    """The reduced model's pitch-flap and roll-flap modes are the full linearization's."""
    h, lin = blade
    m = validate(h, load_identified("blade360cfx"), trim_point=lin.trim_point).rotor_body_modes()
    assert len(m["reduced"]) == len(m["model"]) == 2
    for a, b in zip(m["reduced"], m["model"]):
        assert abs(a - b) < 0.03 * abs(b)


def test_the_preset_matches_the_identified_on_axis_responses(ident, blade):
    """J <= 100 (Tischler's acceptable fit) on the four on-axis responses; the flapping
    moments within 25 %; the signs a clockwise rotor gives."""
    h, _ = blade
    v = validate(h, ident)
    for o, i, _, _ in FIT_RESPONSES:
        assert v.costs[(o, i)] <= 100, (o, i, v.costs[(o, i)])
    for k in ("Lb", "Ma"):
        assert v.ratio(k) == pytest.approx(1, abs=0.25), k
    for k in ("Lu", "Mu", "Mv", "Zcol", "Ncol", "Nped", "Llat", "Mlon"):
        assert v.ratio(k) > 0, k
    assert "p/lat" in repr(v)


def test_the_preset_has_the_identified_rotor_body_modes(ident, blade):
    """The hover pitch-flap and roll-flap modes: natural frequency within 15 % of the
    identified model's, damping ratio within a factor of 2 (docs/validation.md §4)."""
    h, lin = blade
    m = validate(h, ident, trim_point=lin.trim_point).rotor_body_modes()
    ours, theirs = m["model"], m["identified"]
    assert len(ours) == len(theirs) == 2
    for a, b in zip(ours, theirs):
        assert abs(a) == pytest.approx(abs(b), rel=0.15)
        za, zb = -a.real / abs(a), -b.real / abs(b)
        assert 0.5 < za / zb < 2


def test_the_fit_from_the_parts_reaches_the_preset(ident):
    """From the parts' blade inertia and a guessed spring, the fit returns to the preset's
    values (a fixed point, not a number written once) with J <= 100 on-axis."""
    start = smh.load_preset("blade360cfx").replace(mr_hinge_stiffness=30.0, mr_flap_inertia=0.00154)
    p, gains, sol = fit_to_identified(start, ident)
    preset = smh.load_preset("blade360cfx")
    assert sol.success
    for k in ("mr_hinge_stiffness", "mr_flap_inertia"):
        assert p[k] == pytest.approx(preset[k], rel=0.02), k
    for h in HYBRID_INPUTS:
        assert gains[h] == pytest.approx(ident.input_gain[h], rel=0.02), h
    v = validate(smh.Helicopter(p, flybar="none"), ident, gains)
    assert max(v.costs[(o, i)] for o, i, _, _ in FIT_RESPONSES) <= 100


def test_bad_input_is_refused_by_name(ident, blade):
    _, lin = blade
    with pytest.raises(ValueError, match="no_such"):
        load_identified("no_such")
    with pytest.raises(ValueError, match="'Lx'"):
        HybridModel({"tau_f": 0.03, "Lx": 1.0})
    with pytest.raises(ValueError, match="tau_f"):
        HybridModel({"Lb": 1.0})
    with pytest.raises(ValueError, match="Lb = nan"):
        HybridModel({"tau_f": 0.03, "Lb": float("nan")})
    with pytest.raises(ValueError, match="delay"):
        HybridModel({"tau_f": 0.03}, delay=-1.0)
    with pytest.raises(ValueError, match="lat = -1"):
        input_map(lin, {"lat": -1, "lon": 1, "col": 1, "ped": 1})
    with pytest.raises(ValueError, match="'ped'"):
        input_map(lin, {"lat": 1, "lon": 1, "col": 1})
    with pytest.raises(ValueError, match="output = 'x'"):
        ident.model.response([1.0], "x", "lat")
    bar = smh.Helicopter(smh.load_preset("xtreme"))
    with pytest.raises(ValueError, match="flybar='none'"):
        reduce_to_hybrid(bar.linearize(bar.trim()))
    with pytest.raises(ValueError, match="mr_twist"):
        fit_to_identified(smh.load_preset("blade360cfx"), ident, free=("mr_twist",))
