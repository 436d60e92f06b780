"""The ground option (docs/ground.md): skid landing gear on flat terrain, ground effect,
a drop, an open-loop crash that stops on the ground, and a closed-loop take-off and
landing."""
import math
import pickle

import numpy as np
import pytest

import simmodheli as sm
from simmodheli import control, maneuvers
from simmodheli.parameters import load_preset

XTREME = load_preset("xtreme")
M, K, G = XTREME.mass, 4 * XTREME.gear_stiffness, XTREME.gravity


def _bound(drop):
    """The undamped spring's penetration after a free fall of `drop` m: 1/2 K d^2 = m g (drop + d)."""
    return (M * G + math.sqrt((M * G) ** 2 + 2 * K * M * G * drop)) / K


@pytest.fixture(scope="module")
def heli():
    return sm.Helicopter(XTREME, ground=True)


@pytest.fixture(scope="module")
def hover(heli):
    return heli.trim(altitude=2.0)


def _above_ground(heli, tp, clearance):
    """The trim state moved down so that its lowest skid point is `clearance` m above the ground."""
    x = tp.x.copy()
    pen = heli.component_loads(x, tp.u)["gear_penetration"]
    x[heli.state_index("z")] += -pen - clearance
    return x


def _penetration(heli, res, u):
    return np.array([heli.component_loads(res.x[:, k], u)["gear_penetration"] for k in range(res.x.shape[1])])


def test_option_adds_the_bristle_states_and_round_trips(heli):
    plain = sm.Helicopter(XTREME)
    bristles = [f"bristle_{p}_{a}" for p in ("fl", "fr", "rl", "rr") for a in "xy"]
    assert list(heli.state_names) == list(plain.state_names) + bristles and heli.input_names == plain.input_names
    assert heli.options["ground"] is True and plain.options["ground"] is False
    assert "ground=True" in repr(heli) and "ground" not in repr(plain)
    assert pickle.loads(pickle.dumps(heli)) == heli != plain
    assert heli.with_options(ground=False) == plain
    assert heli.core.gear_points.shape == (3, 4)
    with pytest.raises(ValueError, match="ground = 'yes'"):
        sm.Helicopter(XTREME, ground="yes")


def test_rest_on_the_skids_is_an_equilibrium_with_no_drift(heli):
    """At flat pitch the rotor's torque and in-plane forces are held by the skids' LuGre
    friction through elastically deflected bristles: every derivative is zero, and 10 s
    later the helicopter has not moved (the regularised Coulomb friction it replaced let
    the X-Treme creep sideways at 1.2 mm/s and yaw at 0.3 deg/s)."""
    rest = heli.rest_state()
    assert rest.residual < 1e-10
    assert 0.0 < rest.friction_use < 1.0
    assert rest.penetration == pytest.approx(M * G / K, rel=0.5)  # the weight on four springs
    assert -rest.gear_force[2] > 0.5 * M * G
    res = sm.simulate(heli, rest.x, 10.0, rest.u, t_eval=[0.0, 10.0], rtol=1e-8, atol=1e-10)
    assert res.success
    moved = res.x[:, -1] - rest.x
    for name in ("x", "y", "z"):
        assert abs(moved[heli.state_index(name)]) < 1e-6, name
    assert abs(moved[heli.state_index("psi")]) < 1e-6
    # Elsewhere on the field, heading east: the same rest, moved and turned.
    east = heli.rest_state(x=3.0, y=-2.0, psi=math.pi / 2)
    assert east.penetration == pytest.approx(rest.penetration, rel=1e-6)
    assert east.x[heli.state_index("y")] == -2.0 and east.x[heli.state_index("psi")] == math.pi / 2


def test_rest_refuses_a_model_without_ground_and_a_sliding_load(heli):
    with pytest.raises(ValueError, match="no ground"):
        sm.Helicopter(XTREME).rest_state()
    with pytest.raises(ValueError, match="u"):
        heli.rest_state(u=[0.0, 0.0])
    # Full tail rotor pitch at rest yaws the helicopter: more than friction holds.
    with pytest.raises(sm.SolverError, match="slide|no rest"):
        heli.rest_state(u=[0.0, 0.0, 0.0, math.radians(20.0)])


def test_skids_break_away_beyond_the_friction_limit(heli):
    """Below the friction limit the skids stick (the rest under a small tail pitch holds);
    beyond it they slide, at Coulomb's mu N: the helicopter yaws under full tail pitch."""
    held = heli.rest_state(u=[0.0, 0.0, 0.0, math.radians(2.0)])
    assert held.friction_use < 1.0
    rest = heli.rest_state()
    u = np.array([0.0, 0.0, 0.0, math.radians(20.0)])
    res = sm.simulate(heli, rest.x, 1.0, u, t_eval=np.linspace(0.0, 1.0, 11))
    assert res.success
    assert abs(res["r"][-1]) > math.radians(5.0)  # turning on the ground
    assert abs(res["psi"][-1] - rest.x[heli.state_index("psi")]) > math.radians(1.0)


def test_drop_from_half_a_metre_settles_without_gaining_energy(heli, hover):
    """Dropped at flat pitch with the skids 0.5 m above the ground: the penetration stays
    below the undamped spring's bound, every bounce is lower than the one before (the
    contact only dissipates), and the helicopter settles on its skids."""
    u = hover.u.copy()
    u[0] = 0.0
    x0 = _above_ground(heli, hover, 0.5)
    t = np.linspace(0.0, 4.0, 4001)
    res = sm.simulate(heli, x0, 4.0, u, t_eval=t, rtol=1e-8, atol=1e-10)
    assert res.success
    pen = _penetration(heli, res, u)
    assert 0.3 * _bound(0.5) < pen.max() < _bound(0.5)
    h = -pen
    apex = [h[k] for k in range(1, len(t) - 1) if h[k] > 0 and h[k] >= h[k - 1] and h[k] > h[k + 1]]
    assert all(b < a for a, b in zip([0.5] + apex, apex))
    assert pen[-1] > 0 and abs(res["w"][-1]) < 1e-3 and abs(res["p"][-1]) < 1e-2 and abs(res["q"][-1]) < 1e-2


def test_hover_collective_in_ground_effect():
    """At a hub height of half the rotor radius (z/R = 0.5, skids lowered so they clear),
    Cheeseman & Bennett's ground effect lowers the inflow by (R/4z)^2 = 1/4 at the same
    thrust, so blade-element theory predicts a hover collective lower by
    (3/2) (R/4z)^2 lambda_OGE; the trims agree within 10 %."""
    params = XTREME.replace(gear_z=0.10)
    ige_model = sm.Helicopter(params, ground=True)
    oge_model = sm.Helicopter(params)
    altitude = 0.5 * params.mr_radius + params.mr_hub_z  # of the c.g.: the hub at z/R = 0.5
    ige = ige_model.trim(altitude=altitude)
    oge = oge_model.trim(altitude=altitude)
    c = ige_model.component_loads(ige.x, ige.u)
    assert c["rotor_height"] / params.mr_radius == pytest.approx(0.5, abs=0.01)
    assert c["gear_penetration"] < -0.05  # in the air
    lam_oge = oge_model.component_loads(oge.x, oge.u)["main_rotor_lambda0"]
    g = (params.mr_radius / (4 * c["rotor_height"])) ** 2
    drop = oge["theta0"] - ige["theta0"]
    assert drop == pytest.approx(1.5 * g * lam_oge, rel=0.10)
    assert c["main_rotor_torque"] < oge_model.component_loads(oge.x, oge.u)["main_rotor_torque"]


def test_open_loop_crash_stops_on_the_ground(heli, hover):
    """From a hover 2 m up with the collective cut to flat pitch: without the ground the
    run passes through the terrain; with it the helicopter lands hard, the skids'
    penetration below the undamped bound of a free fall from that height, and stays on them."""
    u = hover.u.copy()
    u[0] = 0.0
    t = np.linspace(0.0, 6.0, 601)
    through = sm.simulate(sm.Helicopter(XTREME), hover.x[:-8], 6.0, u, t_eval=t)
    assert through["z"][-1] > 10.0  # metres below the terrain
    res = sm.simulate(heli, hover.x, 6.0, u, t_eval=t)
    assert res.success
    pen = _penetration(heli, res, u)
    assert pen.max() < _bound(-pen[0])
    assert -res["z"][-1] > XTREME.gear_z - 0.05 and pen[-1] > 0.0  # on the skids
    assert abs(res["w"][-1]) < 0.05


def test_takeoff_hover_and_landing_in_closed_loop(heli, hover):
    """The LQ controller designed at a 2 m hover flies the take-off from the skids (settled
    there for 2 s with the collective 1 deg below the hover's), holds 2 m and lands: on
    the skids at the end, the weight on the gear."""
    u0 = hover.u.copy()
    u0[0] -= math.radians(1.0)
    settle = sm.simulate(heli, _above_ground(heli, hover, 0.005), 2.0, u0, t_eval=[0.0, 2.0])
    x0 = settle.x[:, -1]
    assert heli.component_loads(x0, u0)["gear_penetration"] > 0.0
    design = control.design_lq(heli, heli.trim(altitude=-x0[heli.state_index("z")] + 2.0))
    man = maneuvers.takeoff_and_landing(height=2.0, press=0.1)
    r = control.simulate_closed_loop(heli, design, man, man.t_final, x0=x0, u0=u0)
    assert r.success
    z0 = x0[heli.state_index("z")]
    hov = (r.t > 7.0) & (r.t < 9.0)
    assert np.max(np.abs(r["z"][hov] - (z0 - 2.0))) < 0.1
    u_end = np.array([r[name][-1] for name in heli.input_names])
    end = heli.component_loads(r.x[:, -1], u_end)
    assert end["gear_penetration"] > 0.0
    assert -end["landing_gear"]["force"][2] > 0.1 * M * G
    assert np.max(np.abs(r.x[:6, -1])) < 0.05


@pytest.mark.parametrize("altitude", [1000.0, 3000.0, 10000.0])
def test_rest_at_a_high_airfield(altitude):
    """The contact forces see z + ground_altitude: at 3000 m a skid's penetration carries
    about 1e-12 m of rounding, so a fixed 1e-10 tolerance refused every rest from 1000 m up
    ("no rest found ... The solution converged"). The same rest as at sea level (the
    lighter air changes only the idling rotor's loads a little)."""
    low = sm.Helicopter(XTREME, ground=True).rest_state()
    heli = sm.Helicopter(XTREME.replace(ground_altitude=altitude), ground=True)
    rest = heli.rest_state()
    assert rest.residual < 1e-8
    assert rest.penetration == pytest.approx(low.penetration, rel=1e-2)
    assert rest.x[heli.state_index("z")] == pytest.approx(low.x[heli.state_index("z")] - altitude, abs=1e-4)
    assert 0.0 < rest.friction_use < 1.0


def test_rest_never_calls_a_failure_converged(heli, monkeypatch):
    from simmodheli import ground

    class Stalled:  # "converged" (an xtol test) at the start, which is not a rest
        def __init__(self, x0):
            self.x, self.success, self.message = x0 + 0.01, True, "The solution converged."

    monkeypatch.setattr(ground.optimize, "root", lambda f, x0, **k: Stalled(x0))
    with pytest.raises(sm.SolverError, match="no rest on the skids found") as e:
        heli.rest_state()
    assert "converged" not in str(e.value) and "the equations do not hold" in str(e.value)


def test_a_trim_with_the_skids_in_the_terrain_says_so(heli):
    """At altitude 0 (the default) the skids are gear_z = 0.21 m into the terrain: the trim
    is refused with that cause and the altitude at which they clear it (it was a theta0
    beyond its actuator limit: the rotor pushing the helicopter into the ground)."""
    with pytest.raises(ValueError, match=r"trim: altitude = 0 m puts the skids 0\.212 m into the terrain \(level; "
                                         r"the terrain at ground_altitude = 0 m.*above altitude 0\.212 m.*rest_state"):
        heli.trim()
    with pytest.raises(ValueError, match=r"altitude = 0\.1 m puts the skids 0\.112 m"):
        heli.trim(speed=3.0, altitude=0.1)
    assert sm.ground.clear_altitude(heli) == pytest.approx(XTREME.gear_z)
    tp = heli.trim(altitude=sm.ground.clear_altitude(heli) + 0.05)  # just clear: a trim in ground effect
    assert heli.component_loads(tp.x, tp.u)["gear_penetration"] < 0
    # On a high airfield the altitude that clears is the terrain's plus gear_z.
    high = sm.Helicopter(XTREME.replace(ground_altitude=1500.0), ground=True)
    with pytest.raises(ValueError, match=r"altitude = 1000 m puts the skids 500\.212 m.*above altitude 1500\.21[23] m"):
        high.trim(altitude=1000.0)
    assert sm.Helicopter(XTREME).trim().residual_norm < 1e-8  # without the ground, altitude 0 is free air


def test_the_skid_depth_follows_the_attitude(heli):
    x = np.zeros(heli.n_states)
    x[heli.state_index("theta")] = 0.2  # nose up: the rear skid ends go down
    rear_down = -XTREME.gear_x_rear * math.sin(0.2) + XTREME.gear_z * math.cos(0.2)
    assert sm.ground.skid_depth(heli, 1.0, x) == pytest.approx(rear_down - 1.0, abs=1e-12)
    assert sm.ground.skid_depth(heli, 1.0) == pytest.approx(XTREME.gear_z - 1.0, abs=1e-12)
    assert sm.ground.skid_depth(heli, 1.0, x) == pytest.approx(
        heli.component_loads(heli.state(theta=0.2, z=-1.0), np.zeros(4))["gear_penetration"], abs=1e-12)


def test_closed_loop_without_a_start_on_the_ground_says_what_to_give(heli, hover):
    lq = control.design_lq(heli, hover)
    with pytest.raises(ValueError, match=r"simulate_closed_loop: without x0 the run starts from the trim at "
                                         r"altitude 0: .* 0\.212 m into the terrain.*give x0 and u0"):
        control.simulate_closed_loop(heli, lq, maneuvers.paper_maneuver(), 1.0)


def test_every_trim_path_refuses_the_skids_in_the_terrain(heli):
    """allow_beyond_limits does not make the rotor pushing into the ground a trim (it gave
    theta0 = -38.9 deg as success), and batch.trim and sweep.grid mark such cases with the
    same message, per case with the case's own gear geometry."""
    with pytest.raises(ValueError, match="into the terrain"):
        heli.trim(allow_beyond_limits=True)
    tb = sm.batch.trim(heli, {"altitude": [0.0, 2.0]})
    assert list(tb.success) == [False, True]
    assert tb.message[0].startswith("trim: altitude = 0 m puts the skids 0.212 m into the terrain")
    assert np.all(np.isnan(tb.u[0])) and np.array_equal(tb.u[1], heli.trim(altitude=2.0).u)
    tb = sm.batch.trim(heli, {"altitude": 0.25}, parameters={"gear_z": [0.2, 0.3]})
    assert list(tb.success) == [True, False] and "0.050 m into the terrain" in tb.message[1]
    ds = sm.sweep.grid(heli, {"altitude": [0.0, 2.0]}, "trim")
    assert list(ds.success.values) == [False, True] and "into the terrain" in str(ds.message.values[0])


def test_closed_loop_batches_without_a_start_on_the_ground_say_what_to_give(heli, hover):
    lq = control.design_lq(heli, hover)
    man = maneuvers.paper_maneuver()
    with pytest.raises(ValueError, match=r"montecarlo.closed_loop: without x0 each case starts .*give x0 and u0"):
        sm.montecarlo.closed_loop(heli, lq, man, 2, executor="serial", progress=False)
    with pytest.raises(ValueError, match=r"batch.closed_loop: without x0 each case starts .*into the terrain"):
        sm.batch.closed_loop(heli, lq, man, 1.0, n=2)
