"""Rigid-body demonstration on the default airframe's mass properties."""
from __future__ import annotations

import numpy as np

from . import _core
from .integrate import simulate_rigid_body

# Mass properties of the default airframe (Vario X-Treme), estimated: the paper's table is
# not public. Mass and inertias are of the class of the published X-Cell 60 (Gavrilets,
# MODEL.md section 7) scaled to the X-Treme's size; the model issue replaces this with the
# documented `xtreme` preset.
DEFAULT_AIRFRAME = {
    "name": "Vario X-Treme (estimated mass properties)",
    "mass": 8.5,
    "Ixx": 0.25,
    "Iyy": 0.55,
    "Izz": 0.40,
    "Ixz": 0.02,
}


def rigid_body_demo(t_final: float = 20.0) -> dict:
    a = DEFAULT_AIRFRAME
    body = _core.RigidBody.from_moments(a["mass"], a["Ixx"], a["Iyy"], a["Izz"], a["Ixz"], gravity=0.0)
    x0 = np.zeros(12)
    x0[0:3] = [2.0, 0.0, 0.0]
    x0[3:6] = [0.6, 2.0, -0.8]
    x0[6:9] = [1.4, -0.2, 0.3]
    t = np.linspace(0.0, t_final, int(round(t_final * 50)) + 1)
    res = simulate_rigid_body(body, x0, t, rtol=1e-12, atol=1e-14)
    E = np.array([body.kinetic_energy(res.x[:, k]) for k in range(res.t.size)])
    H = np.array([body.angular_momentum_earth(res.x[:, k]) for k in range(res.t.size)])
    falling = _core.RigidBody.from_moments(a["mass"], a["Ixx"], a["Iyy"], a["Izz"], a["Ixz"])
    fall = simulate_rigid_body(falling, np.zeros(12), [0.0, 2.0])
    return {
        "airframe": a["name"],
        "result": res,
        "energy_drift": float(np.max(np.abs(E - E[0])) / E[0]),
        "momentum_drift": float(np.max(np.linalg.norm(H - H[0], axis=1)) / np.linalg.norm(H[0])),
        "free_fall_error": float(abs(fall["z"][-1] - 0.5 * _core.STANDARD_GRAVITY * 4.0)),
    }
