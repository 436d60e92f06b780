"""Signs of the initial response to each input, and the mirror symmetry of the sense of
rotation.

Conventions: body axes x forward, y starboard, z down; NED earth frame; the default main
rotor turns anticlockwise seen from above (mr_rotation = +1). Every run starts from the
hover equilibrium of conftest.py (10 m, all derivatives zero) and steps one input by
+0.5 deg; with all the other inputs at trim, the response over the first 0.05..0.2 s is
dominated by the direct effect of that input.
"""
import numpy as np
import pytest

import simmodheli as smh
from conftest import hover_equilibrium, hover_for

STEP = np.radians(0.5)
MODELS = [("dynamic", "second_order"), ("quasi_steady", "none"), ("dynamic", "none"),
          ("dynamic", "first_order"), ("quasi_steady", "second_order")]
T_OUT = np.array([0.0, 0.05, 0.1, 0.2])


def step_response(flapping, flybar, k):
    hv = hover_for(flapping, flybar)
    u = hv.u.copy()
    u[k] += STEP
    r = smh.simulate(hv.heli, hv.x, T_OUT[-1], u, t_eval=T_OUT, rtol=1e-8, atol=1e-10)
    assert r.success
    # changes from the equilibrium (which stays put without the step: checked below)
    d = {name: r[name] - hv.x[hv.heli.state_index(name)] for name in
         ("w", "p", "q", "r", "phi", "theta", "psi", "z")}
    return d


@pytest.mark.parametrize("flapping,flybar", MODELS)
def test_equilibrium_stays_put(flapping, flybar):
    hv = hover_for(flapping, flybar)
    r = smh.simulate(hv.heli, hv.x, 0.2, hv.u, t_eval=T_OUT, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(r.x, np.repeat(hv.x[:, None], T_OUT.size, axis=1), atol=1e-7)


@pytest.mark.parametrize("flapping,flybar", MODELS)
def test_collective_up_climbs(flapping, flybar):
    """theta0 up: more thrust along -z (up): the helicopter climbs, w < 0 (NED, z down)
    and z decreases."""
    d = step_response(flapping, flybar, 0)
    assert np.all(d["w"][1:] < 0), d["w"]
    assert d["z"][-1] < 0, d["z"]
    # the heave response dominates the rotational ones
    assert abs(d["w"][2]) > 3 * abs(d["q"][2]) and abs(d["w"][2]) > 3 * abs(d["p"][2])


@pytest.mark.parametrize("flapping,flybar", MODELS)
def test_longitudinal_cyclic_up_pitches_nose_up(flapping, flybar):
    """theta1s up (longitudinal cyclic): eq. (10) beta1c = -theta1s, the disc tilts back,
    the thrust and the hub spring moment pitch the nose up: q > 0, theta increases."""
    d = step_response(flapping, flybar, 2)
    assert np.all(d["q"][1:] > 0), d["q"]
    assert d["theta"][-1] > 0 and d["theta"][1] > 0, d["theta"]
    assert abs(d["q"][2]) > abs(d["p"][2])


@pytest.mark.parametrize("flapping,flybar", MODELS)
def test_lateral_cyclic_up_rolls_left(flapping, flybar):
    """theta1c up (lateral cyclic): eq. (10) beta1s = theta1c, the disc tilts to port for the
    anticlockwise rotor, the rotor rolls the helicopter left: p < 0, phi decreases."""
    d = step_response(flapping, flybar, 1)
    assert np.all(d["p"][1:] < 0), d["p"]
    assert d["phi"][-1] < 0, d["phi"]
    assert abs(d["p"][2]) > abs(d["q"][2])


@pytest.mark.parametrize("flapping,flybar", MODELS)
def test_tail_collective_up_yaws_left(flapping, flybar):
    """theta0t up: the tail thrust (to starboard for the anticlockwise rotor, at the tail
    behind the c.g.) grows and yaws the nose left: r < 0, psi decreases."""
    d = step_response(flapping, flybar, 3)
    assert np.all(d["r"][1:] < 0), d["r"]
    assert d["psi"][-1] < 0, d["psi"]
    assert abs(d["r"][2]) > 3 * abs(d["q"][2])


@pytest.mark.parametrize("flapping,flybar", MODELS[:2])
def test_collective_up_yaws_right(flapping, flybar):
    """theta0 up also raises the main rotor torque; its reaction on the fuselage of an
    anticlockwise rotor yaws the nose right: r > 0."""
    d = step_response(flapping, flybar, 0)
    assert np.all(d["r"][1:] > 0), d["r"]


@pytest.mark.parametrize("preset", ["xtreme", "xcell60"])
def test_hover_roll_sign_follows_rotation(preset):
    """The tail rotor side force (to starboard for the anticlockwise rotor) is balanced by
    tilting the rotor to port: the hover roll is negative (paper Fig. 8) for mr_rotation = +1
    and positive for mr_rotation = -1 (the xcell60 preset turns clockwise)."""
    p = smh.load_preset(preset).replace(mr_shaft_tilt_lat=0.0)  # the tilt would offset the roll
    hv = hover_equilibrium(smh.Helicopter(p.replace(mr_rotation=1)))
    hm = hover_equilibrium(smh.Helicopter(p.replace(mr_rotation=-1)))
    assert hv.x[6] < 0 < hm.x[6]
    # exact mirror images (test_mirror_derivatives)
    np.testing.assert_allclose(hm.x[6], -hv.x[6], rtol=1e-8)
    np.testing.assert_allclose(hm.u[[0, 3]], hv.u[[0, 3]], rtol=1e-8)


# --- mirror symmetry ---------------------------------------------------------------------------
LATERAL_KEYS = ("mr_hub_y", "tr_y", "fus_y", "tp_y", "fin_y")
#: Lateral asymmetries that the mirror image flips: the shaft's lateral tilt.
MIRROR_FLIPPED = ("mr_shaft_tilt_lat",)
MIRRORED = ("v", "p", "r", "phi", "psi", "y")


@pytest.mark.parametrize("preset", ["xtreme", "xcell60"])
def test_presets_are_laterally_symmetric(preset):
    """Symmetric about the x-z plane but for the lateral shaft tilt, which the mirror image
    flips (mirror_pair)."""
    p = smh.load_preset(preset)
    for k in LATERAL_KEYS:
        assert p[k] == 0.0, k
    assert "Ixy" not in p and "Iyz" not in p  # only Ixz: symmetric about the x-z plane


def mirror_matrix(heli):
    s = np.ones(heli.n_states)
    for name in MIRRORED:
        s[heli.state_index(name)] = -1.0
    return s


def random_state(heli, rng):
    x = heli.state()
    x[0:3] = rng.uniform(-10, 10, 3)
    x[3:6] = rng.uniform(-1, 1, 3)
    x[6] = rng.uniform(-0.8, 0.8)
    x[7] = rng.uniform(-0.6, 0.6)
    x[8] = rng.uniform(-3, 3)
    x[9:11] = rng.uniform(-50, 50, 2)
    x[11] = -rng.uniform(0, 500)
    n = heli.n_states - 12
    x[12:] = rng.uniform(-0.05, 0.05, n)
    if heli.flapping == "dynamic":
        x[15:18] = rng.uniform(-2, 2, 3)
    return x


ALL_MODELS = MODELS + [("quasi_steady", "first_order")]


def mirror_pair(preset, flapping, flybar):
    """The preset and its mirror image in the x-z plane: the other sense of rotation and the
    lateral shaft tilt to the other side."""
    p = smh.load_preset(preset)
    h = smh.Helicopter(p, flapping, flybar)
    flipped = {k: -p[k] for k in MIRROR_FLIPPED}
    hm = smh.Helicopter(p.replace(mr_rotation=-p.mr_rotation, **flipped), flapping, flybar)
    return h, hm, mirror_matrix(h)


def mirror_samples(h, n=20, seed=12345):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        x = random_state(h, rng)
        u = rng.uniform(-0.1, 0.2, 4)
        try:
            h.derivatives(x, u)
        except smh.SolverError:  # an inflow iteration that fails: not a mirror question
            continue
        out.append((x, u))
    return out


@pytest.mark.parametrize("flapping,flybar", ALL_MODELS)
@pytest.mark.parametrize("preset", ["xtreme", "xcell60"])
def test_mirror_derivatives(preset, flapping, flybar):
    """mr_rotation = -1 is the mirror image in the x-z plane: from the mirrored state and the
    SAME inputs (cyclic inputs and flapping/bar states are relative to the sense of
    rotation), the derivatives are mirrored: v p r phi psi y negated, the rest equal."""
    h, hm, S = mirror_pair(preset, flapping, flybar)
    for x, u in mirror_samples(h):
        f = h.derivatives(x, u)
        fm = hm.derivatives(S * x, u)
        np.testing.assert_allclose(fm, S * f, rtol=1e-12, atol=1e-12 * max(1.0, np.max(np.abs(f))))
        A, B = h.jacobian(x, u)
        Am, Bm = hm.jacobian(S * x, u)
        sa, sb = max(1.0, np.max(np.abs(A))), max(1.0, np.max(np.abs(B)))
        np.testing.assert_allclose(Am, S[:, None] * A * S[None, :], rtol=1e-10, atol=1e-10 * sa)
        np.testing.assert_allclose(Bm, S[:, None] * B, rtol=1e-10, atol=1e-10 * sb)


def test_mirror_is_not_trivial():
    """The mirrored model differs from the original (the checks above can fail)."""
    h = smh.Helicopter()
    hm = smh.Helicopter(h.params.replace(mr_rotation=-1, mr_shaft_tilt_lat=-h.params.mr_shaft_tilt_lat))
    x = h.state(u=3.0, v=1.0, p=0.2, z=-10.0)
    u = [0.07, 0.01, 0.0, 0.1]
    assert np.max(np.abs(hm.derivatives(x, u) - h.derivatives(x, u))) > 1e-2


@pytest.mark.parametrize("flapping,flybar", MODELS[:3])
def test_mirror_trajectory(flapping, flybar):
    h, hm, S = mirror_pair("xtreme", flapping, flybar)
    hv = hover_for(flapping, flybar)
    x0 = hv.x + h.state(u=1.0, v=0.5, p=0.05, r=-0.1, psi=0.3)
    u = hv.u + np.array([0.005, 0.003, -0.002, 0.01])
    t = np.linspace(0, 0.5, 11)
    a = smh.simulate(h, x0, 0.5, u, t_eval=t, rtol=1e-10, atol=1e-12)
    b = smh.simulate(hm, S * x0, 0.5, u, t_eval=t, rtol=1e-10, atol=1e-12)
    assert np.max(np.abs(a.x[:, -1] - a.x[:, 0])) > 1e-2
    np.testing.assert_allclose(b.x, S[:, None] * a.x, rtol=0, atol=1e-7)
