"""The ground option (docs/ground.md): skid landing gear on flat terrain, ground effect,
the rest state on the skids, a drop, an open-loop crash that stops on the ground, and a
closed-loop take-off and landing."""
import math
import pickle

import numpy as np
import pytest

import simmodheli as sm
from simmodheli import control, maneuvers
from simmodheli.parameters import load_preset

XTREME = load_preset("xtreme")


@pytest.fixture(scope="module")
def heli():
    return sm.Helicopter(XTREME, ground=True)


@pytest.fixture(scope="module")
def rest(heli):
    return heli.rest_on_ground()


def test_option_adds_no_states_and_round_trips(heli):
    plain = sm.Helicopter(XTREME)
    assert heli.state_names == plain.state_names and heli.input_names == plain.input_names
    assert heli.options["ground"] is True and plain.options["ground"] is False
    assert "ground=True" in repr(heli) and "ground" not in repr(plain)
    assert pickle.loads(pickle.dumps(heli)) == heli != plain
    assert heli.with_options(ground=False) == plain
    assert heli.core.gear_points.shape == (3, 4)
    with pytest.raises(ValueError, match="ground = 'yes'"):
        sm.Helicopter(XTREME, ground="yes")


def test_rest_on_the_skids_does_not_drift(heli, rest):
    """The rest state: the gear carries the weight less the rotor's thrust, each point
    pressed about a quarter of it over its stiffness, and 10 s of simulation from it move
    nothing (no creep: the rotors' horizontal forces and yaw moment are trimmed out)."""
    c = heli.component_loads(rest.x, rest.u)
    weight = XTREME.mass * XTREME.gravity
    thrust = -c["main_rotor"]["force"][2]
    gear = -c["landing_gear"]["force"][2]
    assert gear + thrust == pytest.approx(weight, rel=0.05)
    assert c["gear_penetration"] == pytest.approx(gear / (4 * XTREME.gear_stiffness), rel=0.2)
    assert np.max(np.abs(heli.derivatives(rest.x, rest.u)[:6])) < 1e-9
    res = sm.simulate(heli, rest.x, 10.0, rest.u, t_eval=np.linspace(0, 10, 11), rtol=1e-8, atol=1e-10)
    assert res.success
    for name in ("x", "y", "z"):
        assert np.max(np.abs(res[name] - rest[name])) < 1e-5, name
    for name in ("phi", "theta", "psi"):
        assert np.max(np.abs(res[name] - rest[name])) < 1e-5, name
    with pytest.raises(ValueError, match="no ground"):
        sm.Helicopter(XTREME).rest_on_ground()
    with pytest.raises(ValueError, match="freewheeling"):
        sm.Helicopter(XTREME, ground=True, rotor_speed="free").rest_on_ground()
    with pytest.raises(ValueError, match="lifts the helicopter off"):
        heli.rest_on_ground(collective=math.radians(9.0))


def test_drop_from_half_a_metre_settles_without_gaining_energy(heli, rest):
    """Dropped with the skids 0.5 m above the ground: the penetration stays below the
    undamped spring's bound, every bounce is lower than the one before (the contact only
    dissipates), and the helicopter comes to rest at the rest state's deflection."""
    x0 = rest.x.copy()  # the lowest skid point 0.5 m above the ground
    x0[heli.state_index("z")] -= 0.5 + heli.component_loads(rest.x, rest.u)["gear_penetration"]
    t = np.linspace(0.0, 4.0, 4001)
    res = sm.simulate(heli, x0, 4.0, rest.u, t_eval=t, rtol=1e-8, atol=1e-10)
    assert res.success
    pen = np.array([heli.component_loads(res.x[:, k], rest.u)["gear_penetration"] for k in range(len(t))])
    m, K, g = XTREME.mass, 4 * XTREME.gear_stiffness, XTREME.gravity
    d_bound = (m * g + math.sqrt((m * g) ** 2 + 2 * K * m * g * 0.5)) / K  # 1/2 K d^2 = m g (0.5 + d)
    assert 0.3 * d_bound < pen.max() < d_bound
    # Bounce apexes (local maxima of the height above ground while airborne) decrease.
    h = -pen
    apex = [h[k] for k in range(1, len(t) - 1) if h[k] > 0 and h[k] >= h[k - 1] and h[k] > h[k + 1]]
    assert all(b < a for a, b in zip([0.5] + apex, apex))
    # At rest at the end, on the skids, at the rest deflection.
    assert np.max(np.abs(res.x[:6, -1])) < 1e-3
    assert pen[-1] == pytest.approx(heli.component_loads(rest.x, rest.u)["gear_penetration"], abs=5e-4)
    pytest.drop_results = {"max_penetration": float(pen.max()), "bound": d_bound, "apexes": apex[:3]}


def test_hover_collective_in_ground_effect(heli):
    """At a hub height of half the rotor radius (z/R = 0.5, skids lowered so they clear),
    Cheeseman & Bennett's ground effect lowers the inflow by (R/4z)^2 = 1/4 at the same
    thrust, so blade-element theory predicts a hover collective lower by
    (3/2) (R/4z)^2 lambda_OGE; the trims agree within 10 %."""
    params = XTREME.replace(gear_z=0.10)
    ige_model = sm.Helicopter(params, ground=True)
    oge_model = sm.Helicopter(params)
    hub_above_cg = -params.mr_hub_z
    altitude = 0.5 * params.mr_radius - hub_above_cg  # of the c.g.: the hub at z/R = 0.5
    ige = ige_model.trim(altitude=altitude)
    oge = oge_model.trim(altitude=altitude)
    c = ige_model.component_loads(ige.x, ige.u)
    assert c["rotor_height"] / params.mr_radius == pytest.approx(0.5, abs=0.01)  # the attitude tilts it a little
    assert c["gear_penetration"] < -0.05  # in the air
    lam_oge = oge_model.component_loads(oge.x, oge.u)["main_rotor_lambda0"]
    g = (params.mr_radius / (4 * c["rotor_height"])) ** 2
    predicted = 1.5 * g * lam_oge
    drop = oge["theta0"] - ige["theta0"]
    assert drop > 0
    assert drop == pytest.approx(predicted, rel=0.10)
    # ... and the power falls by about the induced power's quarter.
    q_ige, q_oge = c["main_rotor_torque"], oge_model.component_loads(oge.x, oge.u)["main_rotor_torque"]
    assert q_ige < q_oge
    pytest.ige_results = {"theta0_oge_deg": math.degrees(oge["theta0"]), "theta0_ige_deg": math.degrees(ige["theta0"]),
                          "drop_deg": math.degrees(drop), "predicted_deg": math.degrees(predicted),
                          "torque_ratio": q_ige / q_oge}


def test_open_loop_crash_stops_on_the_ground(heli, rest):
    """From a hover 2 m up with the collective cut to flat pitch (cyclic and tail as at rest
    on the ground): without the ground the run passes through the terrain; with it the
    helicopter lands hard, the skids' penetration below the undamped bound of a free fall
    from that height, and stays on them."""
    tp = heli.trim(altitude=2.0)
    u = rest.u.copy()
    t = np.linspace(0.0, 6.0, 601)
    plain = sm.Helicopter(XTREME)
    through = sm.simulate(plain, tp.x, 6.0, u, t_eval=t)
    assert through["z"][-1] > 10.0  # metres below the terrain
    res = sm.simulate(heli, tp.x, 6.0, u, t_eval=t)
    assert res.success
    pen = np.array([heli.component_loads(res.x[:, k], u)["gear_penetration"] for k in range(len(t))])
    m, K, g = XTREME.mass, 4 * XTREME.gear_stiffness, XTREME.gravity
    drop = -pen[0]
    assert pen.max() < (m * g + math.sqrt((m * g) ** 2 + 2 * K * m * g * drop)) / K
    assert -res["z"][-1] > XTREME.gear_z - 0.05  # the c.g. still above the terrain, on the skids
    assert abs(res["w"][-1]) < 0.05 and pen[-1] > 0.0


def test_takeoff_hover_and_landing_in_closed_loop(heli, rest):
    """The LQ controller designed at a 2 m hover flies the take-off from the rest state,
    holds 2 m and lands: on the skids at the end, the weight on the gear."""
    tp = heli.trim(altitude=rest.condition["altitude"] + 2.0)
    design = control.design_lq(heli, tp)
    man = maneuvers.takeoff_and_landing(height=2.0, press=0.1)
    r = control.simulate_closed_loop(heli, design, man, man.t_final, x0=rest.x, u0=rest.u)
    assert r.success
    z0 = rest["z"]
    hover = (r.t > 7.0) & (r.t < 9.0)
    assert np.max(np.abs(r["z"][hover] - (z0 - 2.0))) < 0.1
    assert np.max(np.abs(r["x"])) < 1.0 and np.max(np.abs(r["y"])) < 1.0  # velocities held, not position
    u_end = np.array([r[name][-1] for name in heli.input_names])
    end = heli.component_loads(r.x[:, -1], u_end)
    assert end["gear_penetration"] > 0.0
    assert -end["landing_gear"]["force"][2] > 0.1 * XTREME.mass * XTREME.gravity
    assert np.max(np.abs(r.x[:6, -1])) < 0.05
