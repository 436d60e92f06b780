"""The helicopter at rest on its skids (the ``ground=True`` model; docs/ground.md).

:func:`rest_on_ground` solves the equilibrium of the helicopter standing on flat terrain
with its rotor turning at a given collective: every acceleration and every rotor-state
derivative zero with the body at rest. Friction then carries nothing: the regularised
Coulomb law (``gear_slip_velocity``) would let a point under a steady tangential load
creep, so the horizontal forces and the yaw moment of the rotors are balanced by the
cyclic and the tail collective, as a pilot holds a helicopter light on its skids. The
unknowns are the height of the centre of mass, the roll and pitch attitude (the gear's
compression), the cyclic and tail collective, and the rotor, bar and drivetrain states.
The result is a :class:`simmodheli.TrimPoint`, a state to start a simulation from that does
not drift (tests/python/test_ground.py).
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

from . import _check
from .trim import TrimError, TrimPoint

_BODY_RATES = ("u", "v", "w", "p", "q", "r")


def _lifts_off(collective, loads, weight) -> ValueError:
    return ValueError(f"rest_on_ground: at collective {math.degrees(collective):.2f} deg the rotor lifts the "
                      f"helicopter off its skids (its thrust {-loads['main_rotor']['force'][2]:.4g} N against the "
                      f"weight {weight:.4g} N, gear load {-loads['landing_gear']['force'][2]:.3g} N)")


def rest_on_ground(heli, collective: float = 0.0, heading: float = 0.0, throttle: Optional[float] = None,
                   tolerance: float = 1e-10, max_iterations: int = 50) -> TrimPoint:
    """The helicopter at rest on its skids at the main rotor ``collective`` [rad] and
    ``heading`` [rad], at the origin of the north-east plane on the terrain at the
    airframe's ``ground_altitude``. ``throttle`` (the "throttle" rotor-speed model only):
    the engine's throttle, default the one that holds ``mr_omega`` (then solved for).

    Raises ValueError for a model without the ground, a freewheeling rotor (it has no rest
    state: it spins down) or a collective whose thrust lifts the helicopter off, and
    TrimError if Newton's method does not converge."""
    if not getattr(heli, "ground", False):
        raise ValueError("rest_on_ground: the model has no ground; build it with Helicopter(..., ground=True)")
    if heli.rotor_speed == "free":
        raise ValueError("rest_on_ground: a freewheeling rotor (rotor_speed='free') has no rest state on the "
                         "ground (it spins down)")
    collective = _check.real("collective", collective)
    heading = _check.real("heading", heading)
    tolerance = _check.real("tolerance", tolerance, positive=True)
    max_iterations = _check.integer("max_iterations", max_iterations, minimum=1)
    p = heli.params
    names = heli.state_names
    idx = {n: i for i, n in enumerate(names)}
    n, m = heli.n_states, heli.n_inputs
    x = np.zeros(n)
    u = np.zeros(m)
    weight = p.mass * p.gravity
    # Start with each skid point deflected by a quarter of the weight.
    x[idx["z"]] = -p.ground_altitude - p.gear_z + 0.25 * weight / p.gear_stiffness
    x[idx["psi"]] = heading
    u[0] = collective
    rotor = [i for i in range(12, n)]
    unknown_x = [idx["z"], idx["phi"], idx["theta"]] + rotor
    unknown_u = [1, 2, 3]
    if "omega" in idx:
        x[idx["omega"]] = p.mr_omega
    if heli.rotor_speed == "throttle":
        if throttle is None:
            unknown_x.remove(idx["omega"])  # held at mr_omega: the throttle is the unknown
            unknown_u.append(4)
            u[4] = 0.3
        else:
            u[4] = _check.real("throttle", throttle)
    elif throttle is not None:
        raise ValueError(f"rest_on_ground: throttle is an input of the 'throttle' rotor-speed model only "
                         f"(this model: rotor_speed={heli.rotor_speed!r})")
    equations = [idx[k] for k in _BODY_RATES] + rotor
    if len(equations) != len(unknown_x) + len(unknown_u):  # pragma: no cover - by construction
        raise AssertionError("rest_on_ground: not a square system")

    def residual(x, u):
        return heli.derivatives(x, u)[equations]

    r = residual(x, u)
    it = 0
    for it in range(1, max_iterations + 1):
        loads = heli.component_loads(x, u)
        if not loads["gear_penetration"] > 0.0:
            raise _lifts_off(collective, loads, weight)
        A, B = heli.jacobian(x, u)
        J = np.hstack([A[np.ix_(equations, unknown_x)], B[np.ix_(equations, unknown_u)]])
        try:
            step = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            break
        # Damped Newton: halve the step until the residual falls (the contact force is
        # only C1 where a point leaves the ground).
        norm0, lam = np.linalg.norm(r), 1.0
        while True:
            xt, ut = x.copy(), u.copy()
            xt[unknown_x] += lam * step[:len(unknown_x)]
            ut[unknown_u] += lam * step[len(unknown_x):]
            try:
                rt = residual(xt, ut)
            except ValueError:
                rt = None
            if rt is not None and np.linalg.norm(rt) < norm0 or lam < 1e-4:
                break
            lam *= 0.5
        if rt is None:
            break
        x, u, r = xt, ut, rt
        if np.linalg.norm(r) <= tolerance:
            break
    residuals = dict(zip((names[i] for i in equations), map(float, r)))
    condition = {"speed": 0.0, "flight_path_angle": 0.0, "turn_rate": 0.0, "sideslip": 0.0,
                 "altitude": float(-x[idx["z"]]), "on_ground": 1.0, "collective": float(collective)}
    norm = float(np.linalg.norm(r))
    loads = heli.component_loads(x, u)
    if not norm <= tolerance and (not loads["gear_penetration"] > 0.0 or -loads["main_rotor"]["force"][2] >= weight):
        raise _lifts_off(collective, loads, weight)
    if not norm <= tolerance:
        raise TrimError(f"rest_on_ground: no equilibrium on the skids at collective {math.degrees(collective):.2f} "
                        f"deg (residual {norm:.3g} after {it} Newton steps)", condition, x, u, residuals)
    if not loads["gear_penetration"] > 0.0 or -loads["landing_gear"]["force"][2] < 0.01 * weight:
        raise _lifts_off(collective, loads, weight)
    return TrimPoint(heli, condition, x, u, norm, residuals, it, it + 1, it,
                     "at rest on the skids (Newton on the exact Jacobian)")
