"""A helicopter at rest on its skids (the ground option; docs/ground.md, section 3).

With the LuGre friction of the skids (components/landing_gear.hpp) a helicopter standing on
the ground under a steady input is an equilibrium: its rotor turns, the skids are pressed
in by the weight the rotor does not carry, and the friction holds the rotor's in-plane
forces and torque through elastically deflected bristles, with no creep. ``rest_state``
finds that equilibrium: every derivative of the state is zero.

The bristle deflections of four contact points are not fixed by the three in-plane balance
equations alone (the skids are statically indeterminate in the ground plane); the rest
takes the deflections of a small rigid displacement of the helicopter from where its skids
touched down unstrained (dx, dy and a yaw dpsi), which is what a helicopter set down and
then loaded by its rotor does.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from . import _check
from ._core import SolverError, rotation_body_to_earth

__all__ = ["RestPoint", "rest_state", "skid_depth", "clear_altitude"]


def skid_depth(heli, altitude: float, x=None) -> float:
    """How deep [m] the lowest skid point is below the terrain (negative: its height above
    it) with the centre of mass at ``altitude``, level, or at the attitude of the state
    ``x`` when given; the terrain is at ``ground_altitude``."""
    points = np.asarray(heli.core.gear_points)  # (3, 4) body axes from the c.g.
    if x is not None:
        names = heli.state_names
        R = np.asarray(rotation_body_to_earth(*(float(x[names.index(k)]) for k in ("phi", "theta", "psi"))))
        points = R @ points
    return float(-altitude + np.max(points[2]) + heli.params.ground_altitude)


def clear_altitude(heli) -> float:
    """The altitude [m] of the centre of mass, level, at which the skids just touch the
    terrain: a trim in the air is above it."""
    return skid_depth(heli, 0.0)


def airborne_problem(heli, altitude: float, what: str, x=None, remedy: str = "") -> str:
    """Why a trim of a ground model at ``altitude`` is not in the air (its skids in the
    terrain, level or at the attitude of ``x``), or "" when it is or the model has no
    ground. (At altitude 0, the default, the X-Treme's skids are 0.21 m deep, which a trim
    meets with the collective pushing the helicopter into the ground, theta0 = -38.9 deg.)
    ``what`` opens the message, ``remedy`` replaces its advice."""
    if not heli.options.get("ground"):
        return ""
    depth = skid_depth(heli, altitude, x)
    if depth <= 0.0:
        return ""
    attitude = "at the trim's attitude" if x is not None else "level"
    hover = math.ceil(100.0 * (clear_altitude(heli) + 2.0)) / 100.0
    remedy = remedy or (f"trim higher (e.g. altitude={hover:g}, the skids 2 m up), or use rest_state() for the "
                        f"helicopter on its skids")
    return (f"{what}altitude = {altitude:g} m puts the skids {depth:.3f} m into the terrain ({attitude}; the "
            f"terrain at ground_altitude = {heli.params.ground_altitude:g} m, the skids gear_z = "
            f"{heli.params.gear_z:g} m below the centre of mass): a trim is of the helicopter in the air, above "
            f"altitude {altitude + depth:.3f} m where its skids clear the terrain; {remedy}")


def check_airborne(heli, altitude: float, what: str, x=None, remedy: str = "") -> None:
    """ValueError with :func:`airborne_problem`'s message when there is one: a trim is of
    free flight."""
    why = airborne_problem(heli, altitude, what, x, remedy)
    if why:
        raise ValueError(why)


@dataclass(frozen=True)
class RestPoint:
    """The helicopter at rest on its skids under the input ``u``.

    ``x``: the state (zero velocities and rates); ``u``: the input; ``penetration``: the
    deepest contact point's penetration [m]; ``gear_force``: the skids' load at the centre
    of mass in body axes [N]; ``friction_use``: the largest tangential force over mu N of
    the contact points (below 1: every skid sticks); ``residual``: the largest derivative
    of the state left."""

    x: np.ndarray
    u: np.ndarray
    penetration: float
    gear_force: np.ndarray
    friction_use: float
    residual: float

    def __repr__(self) -> str:
        return (f"RestPoint(penetration={1e3 * self.penetration:.1f} mm, "
                f"friction_use={self.friction_use:.3f}, residual={self.residual:.1e})")


def rest_state(heli, u=None, *, x: float = 0.0, y: float = 0.0, psi: float = 0.0,
               tol: float = 1e-10) -> RestPoint:
    """The helicopter resting on its skids under the input ``u`` (default: zero blade pitch,
    the rotor turning at its speed model's rate; a throttle input must be given), at the
    earth position (x, y) and heading ``psi`` [rad] on the terrain at ``ground_altitude``.

    Raises ValueError for a model without the ground option or a bad argument, and
    SolverError when no rest exists (the rotor lifts the helicopter off, or a skid slides:
    friction_use >= 1) or the solver does not converge. A rest holds when every derivative
    is within ``tol`` plus the rounding noise of the height (which grows with the
    terrain's altitude: 16 ulp of z times the derivatives' slope in z)."""
    if not heli.options.get("ground"):
        raise ValueError("rest_state: the model has no ground (build it with ground=True)")
    x_e, y_e, psi = (_check.real(name, v) for name, v in (("x", x), ("y", y), ("psi", psi)))
    tol = _check.real("tol", tol, positive=True)
    if u is None:
        if heli.n_inputs > 4:
            raise ValueError("rest_state: u must be given for a model with a throttle input")
        u = np.zeros(heli.n_inputs)
    u = _check.vector("u", u, heli.n_inputs)
    core, p = heli.core, heli.params
    names = heli.state_names
    go = names.index("bristle_fl_x")
    idx = {k: names.index(k) for k in ("phi", "theta", "psi", "x", "y", "z")}
    rotor = list(range(12, go))  # flapping, bar, rotor speed, governor
    points = np.asarray(core.gear_points)  # (3, 4) body axes from the c.g.

    def state(q: np.ndarray) -> np.ndarray:
        s = np.zeros(heli.n_states)
        s[idx["x"]], s[idx["y"]], s[idx["psi"]] = x_e, y_e, psi
        s[idx["z"]], s[idx["phi"]], s[idx["theta"]] = q[0], q[1], q[2]
        dx, dy, dpsi = q[3:6]
        s[rotor] = q[6:]
        # The bristles of a small rigid displacement (dx, dy, dpsi) in the ground plane.
        R = np.asarray(rotation_body_to_earth(q[1], q[2], psi))
        r_e = R @ points
        s[go:go + 8:2] = dx - dpsi * r_e[1]
        s[go + 1:go + 8:2] = dy + dpsi * r_e[0]
        return s

    balance = list(range(6)) + rotor  # u v w p q r and the rotor states' derivatives

    def residual(q: np.ndarray) -> np.ndarray:
        return heli.derivatives(state(q), u)[balance]

    # Start with the skids pressed in by the weight, level, the rotor at rest in its
    # frame (omega at its nominal value for a variable rotor speed).
    q0 = np.zeros(6 + len(rotor))
    q0[0] = -p.ground_altitude - p.gear_z + p.mass * p.gravity / (4 * p.gear_stiffness)
    for k, i in enumerate(rotor):
        if names[i] == "omega":
            q0[6 + k] = p.mr_omega
    sol = optimize.root(residual, q0, method="hybr", options={"xtol": 1e-13})
    xs = state(sol.x)
    f = heli.derivatives(xs, u)
    res = float(np.max(np.abs(f)))
    limit = tol + _rounding_floor(lambda z: heli.derivatives(_with(xs, idx["z"], z), u), xs[idx["z"]])
    if not sol.success or res > limit:
        why = sol.message if not sol.success else "the solver stopped where the equations do not hold"
        raise SolverError(f"rest_state: no rest on the skids found under u = {np.round(u, 6).tolist()}: "
                          f"{why} (largest derivative {res:.3g}, tolerance {limit:.3g})")
    loads = heli.component_loads(xs, u)
    use = float(core.gear_friction_use(xs[go:go + 8]))
    if use >= 1.0:
        raise SolverError(f"rest_state: the skids slide under u = {np.round(u, 6).tolist()} "
                          f"(tangential load {use:.3f} of the friction limit mu N)")
    if loads["gear_penetration"] <= 0.0:
        raise SolverError(f"rest_state: the rotor lifts the helicopter off under u = {np.round(u, 6).tolist()}")
    return RestPoint(x=xs, u=u.copy(), penetration=float(loads["gear_penetration"]),
                     gear_force=np.asarray(loads["landing_gear"]["force"], dtype=float).copy(),
                     friction_use=use, residual=res)


def _with(x: np.ndarray, i: int, value: float) -> np.ndarray:
    y = x.copy()
    y[i] = value
    return y


def _rounding_floor(f, z: float) -> float:
    """The derivatives' rounding noise from the height z: max |df/dz| times 16 ulp of z. The
    contact forces see z + ground_altitude, so at 3000 m a skid's penetration carries about
    1e-12 m of rounding and the roll acceleration about 1e-9 rad/s^2: a fixed tolerance
    would refuse every rest there."""
    dz = 1e-6 * max(1.0, abs(z))
    slope = np.max(np.abs(f(z + dz) - f(z - dz))) / (2.0 * dz)
    return float(slope * 16.0 * np.spacing(max(1.0, abs(z))))
