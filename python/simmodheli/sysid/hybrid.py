"""The hybrid (tip-path-plane) model of small-helicopter identification, and the physical
model reduced to it.

Identified models of small flybarless helicopters (Mettler, Tischler & Kanade, JAHS 47(1),
2002; Walker & Tischler, VFS Forum 77, 2021) couple the rigid body with first-order
tip-path-plane flapping, in body axes about hover (SI units, radians, perturbations):

    u' = Xu u - g theta - g a                 v' = Yv v + Yp p + g phi + g b
    w' = Zw w + Zcol col                      phi' = p,  theta' = q
    p' = Lb b + Lu u + Lv v                   q' = Ma a + Mu u + Mv v
    r' = Nr r + Nv v + Nw w + Nped ped + Ncol col
    tau a' = -a - tau q + Ba b + Mlat lat + Mlon lon      (a: longitudinal, positive aft)
    tau b' = -b - tau p + Ab a + Llat lat + Llon lon      (b: lateral, positive starboard)

with the inputs (lat, lon, col, ped) in the units of the identification (normalised stick
or servo commands) and one delay on every input. Ab and Ba are the flapping cross-couplings
(ArduPilot's ``Lfa1s`` and ``Mfb1s``); Llat..Mlon the quasi-steady flapping per input.

:func:`reduce_to_hybrid` brings the physical model's exact linearization to this structure,
so that its derivatives can be set beside identified ones term by term:

1. the flapping accelerations are dropped (beta'' = 0) and the three multiblade equations
   solved for the flapping rates: the first-order tip-path-plane equations of Chen (NASA
   TM 80016, 1980), whose time constant is 16 / (gamma Omega) for an articulated rotor in
   hover; the coning is then residualised (beta0' = 0);
2. the speeds' flapping terms (u, v, w, r in the flapping rows) are moved into the moment
   equations as quasi-steady flapping: with F the flapping block and F_s the speed columns,
   b = b' - F^-1 F_s x_s, so L_s gains -L_b F^-1 F_s (the identified models have no speed
   terms in the flapping rows: their Lu, Mv... are these totals);
3. the signs of the flapping states are taken so that a' = -q + ... and b' = -p + ...
   (the tip-path plane lags the shaft), whatever the rotor's sense of rotation.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

__all__ = ["HYBRID_STATES", "HYBRID_INPUTS", "HYBRID_DERIVATIVES", "HybridModel", "ReducedModel", "reduce",
           "reduce_to_hybrid", "input_map", "identified_models", "load_identified", "IdentifiedHelicopter"]

#: The hybrid model's states and inputs, in order.
HYBRID_STATES = ("u", "v", "w", "p", "q", "r", "phi", "theta", "a", "b")
HYBRID_INPUTS = ("lat", "lon", "col", "ped")

#: Every derivative of the hybrid structure: name -> (row, column, unit, meaning). The row
#: and column name where it sits in the hybrid A or B; ``tau`` and the flapping terms are
#: stored as their physical values (the A and B entries are these over tau).
HYBRID_DERIVATIVES: Dict[str, tuple] = {
    "tau_f": ("a", "a", "s", "tip-path-plane time constant"),
    "Lb": ("p", "b", "1/s^2", "roll moment per lateral flapping"),
    "Ma": ("q", "a", "1/s^2", "pitch moment per longitudinal flapping"),
    "Ab": ("b", "a", "-", "lateral flapping per longitudinal flapping (quasi-steady)"),
    "Ba": ("a", "b", "-", "longitudinal flapping per lateral flapping (quasi-steady)"),
    "Lu": ("p", "u", "rad/(m s)", "roll moment per forward speed"),
    "Lv": ("p", "v", "rad/(m s)", "roll moment per lateral speed"),
    "Mu": ("q", "u", "rad/(m s)", "pitch moment per forward speed"),
    "Mv": ("q", "v", "rad/(m s)", "pitch moment per lateral speed"),
    "Xu": ("u", "u", "1/s", "forward speed damping"),
    "Yv": ("v", "v", "1/s", "lateral speed damping"),
    "Yp": ("v", "p", "m/(s rad)", "side force per roll rate"),
    "Zw": ("w", "w", "1/s", "heave damping"),
    "Nr": ("r", "r", "1/s", "yaw damping"),
    "Nv": ("r", "v", "rad/(m s)", "yaw moment per lateral speed"),
    "Nw": ("r", "w", "rad/(m s)", "yaw moment per heave speed"),
    "Llat": ("b", "lat", "rad/unit", "quasi-steady lateral flapping per lateral input"),
    "Llon": ("b", "lon", "rad/unit", "quasi-steady lateral flapping per longitudinal input"),
    "Mlat": ("a", "lat", "rad/unit", "quasi-steady longitudinal flapping per lateral input"),
    "Mlon": ("a", "lon", "rad/unit", "quasi-steady longitudinal flapping per longitudinal input"),
    "Zcol": ("w", "col", "m/(s^2 unit)", "heave acceleration per collective input"),
    "Ncol": ("r", "col", "rad/(s^2 unit)", "yaw acceleration per collective input"),
    "Nped": ("r", "ped", "rad/(s^2 unit)", "yaw acceleration per pedal input"),
}

_FLAP = {"tau_f", "Ab", "Ba", "Llat", "Llon", "Mlat", "Mlon"}


@dataclass
class HybridModel:
    """A hybrid model: its derivatives (:data:`HYBRID_DERIVATIVES` names, SI) and input
    delay [s]. ``rate_coupling`` holds the flapping rows' body-rate terms that the identified
    structure fixes (a' per q and b' per p are -1, the cross terms 0): the reduced physical
    model reports its own there."""

    derivatives: Dict[str, float]
    delay: float = 0.0
    gravity: float = 9.80665
    rate_coupling: Dict[str, float] = field(default_factory=lambda: {"a_q": -1.0, "b_p": -1.0, "a_p": 0.0, "b_q": 0.0})

    def __post_init__(self):
        unknown = sorted(set(self.derivatives) - set(HYBRID_DERIVATIVES))
        if unknown:
            raise ValueError(f"HybridModel: unknown derivative {', '.join(map(repr, unknown))}; "
                             f"known: {', '.join(HYBRID_DERIVATIVES)}")
        for k, v in self.derivatives.items():
            if not np.isfinite(v):
                raise ValueError(f"HybridModel: derivative {k} = {v!r} is not finite")
        tau = self.derivatives.get("tau_f")
        if tau is None or not tau > 0:
            raise ValueError(f"HybridModel: tau_f = {tau!r} must be given and > 0 s")
        if not (np.isfinite(self.delay) and self.delay >= 0):
            raise ValueError(f"HybridModel: delay = {self.delay!r} must be finite and >= 0 s")

    def matrices(self):
        """(A, B) of the hybrid model, states :data:`HYBRID_STATES`, inputs :data:`HYBRID_INPUTS`."""
        d, g = self.derivatives, self.gravity
        si = {s: i for i, s in enumerate(HYBRID_STATES)}
        ui = {s: i for i, s in enumerate(HYBRID_INPUTS)}
        A = np.zeros((len(HYBRID_STATES), len(HYBRID_STATES)))
        B = np.zeros((len(HYBRID_STATES), len(HYBRID_INPUTS)))
        tau = d["tau_f"]
        A[si["u"], si["theta"]] = -g
        A[si["u"], si["a"]] = -g
        A[si["v"], si["phi"]] = g
        A[si["v"], si["b"]] = g
        A[si["phi"], si["p"]] = 1.0
        A[si["theta"], si["q"]] = 1.0
        A[si["a"], si["a"]] = A[si["b"], si["b"]] = -1.0 / tau
        rc = self.rate_coupling
        A[si["a"], si["q"]], A[si["b"], si["p"]] = rc["a_q"], rc["b_p"]
        A[si["a"], si["p"]], A[si["b"], si["q"]] = rc["a_p"], rc["b_q"]
        for name, value in d.items():
            if name == "tau_f":
                continue
            row, col = HYBRID_DERIVATIVES[name][:2]
            scale = 1.0 / tau if name in _FLAP else 1.0
            if col in ui:
                B[si[row], ui[col]] += scale * value
            else:
                A[si[row], si[col]] += scale * value
        return A, B

    def response(self, omega, output: str, input: str) -> np.ndarray:
        """The frequency response output/input at ``omega`` [rad/s], with the input delay."""
        if output not in HYBRID_STATES:
            raise ValueError(f"output = {output!r} is not a hybrid state ({', '.join(HYBRID_STATES)})")
        if input not in HYBRID_INPUTS:
            raise ValueError(f"input = {input!r} is not a hybrid input ({', '.join(HYBRID_INPUTS)})")
        A, B = self.matrices()
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        i, j = HYBRID_STATES.index(output), HYBRID_INPUTS.index(input)
        n = A.shape[0]
        M = 1j * w[:, None, None] * np.eye(n)[None] - A[None]
        X = np.linalg.solve(M, np.broadcast_to(B[:, j], (w.size, n))[..., None])[..., 0]
        return X[:, i] * np.exp(-1j * w * self.delay)

    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.matrices()[0])


def _solve_out(A: np.ndarray, B: np.ndarray, idx: Sequence[int]):
    """Eliminate the variables ``idx`` with their own equations set to zero
    (0 = A[idx] x + B[idx] u, solved for x[idx]); the remaining system and its indices."""
    idx = list(idx)
    keep = [i for i in range(A.shape[0]) if i not in idx]
    K = np.linalg.solve(A[np.ix_(idx, idx)], np.eye(len(idx)))
    # x[idx] = -K (A[idx, keep] x_keep + B[idx] u)
    Ar = A[np.ix_(keep, keep)] - A[np.ix_(keep, idx)] @ K @ A[np.ix_(idx, keep)]
    Br = B[keep] - A[np.ix_(keep, idx)] @ K @ B[idx]
    return Ar, Br, keep


@dataclass(frozen=True)
class ReducedModel:
    """A physical model's linearization in the hybrid states (steps 1-3 of the module
    docstring, :func:`reduce`): ``A``, ``B`` per radian of each of the model's inputs
    (``input_names``). Reduce once, then take its :meth:`input_map` and :meth:`hybrid`."""

    A: np.ndarray
    B: np.ndarray
    input_names: Tuple[str, ...]

    def input_map(self, gains: Mapping[str, float]) -> Dict[str, Dict[str, float]]:
        """:func:`input_map` of this reduction."""
        return _input_map((self.A, self.B, list(self.input_names)), gains)

    def hybrid(self, input_map=None, delay: float = 0.0, gravity: float = 9.80665) -> HybridModel:
        """:func:`reduce_to_hybrid` of this reduction."""
        return _hybrid((self.A, self.B, list(self.input_names)), input_map, delay, gravity)


def reduce(linear_model) -> ReducedModel:
    """Steps 1-3 of the module docstring on a ``LinearModel`` (see :func:`reduce_to_hybrid`)."""
    A, B, inputs = _reduced(linear_model)
    return ReducedModel(A, B, tuple(inputs))


def _reduced(linear_model):
    """Steps 1-3 of the module docstring: (A, B per radian of each blade pitch, the model's
    input names) in the hybrid states' order and signs."""
    names = list(linear_model.state_names)
    need = ["u", "v", "w", "p", "q", "r", "phi", "theta", "beta0", "beta1c", "beta1s",
            "beta0_dot", "beta1c_dot", "beta1s_dot"]
    missing = [n for n in need if n not in names]
    extra = [n for n in names if n not in need]
    if missing or extra:
        raise ValueError("reduce_to_hybrid: expected the states of flapping='dynamic', flybar='none' "
                         f"without heading and position; missing {missing}, unexpected {extra}")
    order = [names.index(n) for n in need]
    A = np.asarray(linear_model.A, float)[np.ix_(order, order)]
    B = np.asarray(linear_model.B, float)[order]
    ix = {n: i for i, n in enumerate(need)}
    # 1. beta'' = 0: the rows of the rates' derivatives solved for the rates; the angles'
    # rows (beta' = beta_dot) then hold the substituted rates. Coning residualised: beta0' = 0.
    rate_cols = [ix["beta0_dot"], ix["beta1c_dot"], ix["beta1s_dot"]]
    A1, B1, keep = _solve_out(A, B, rate_cols)
    n1 = [need[i] for i in keep]
    c = n1.index("beta0")
    A2, B2, keep2 = _solve_out(A1, B1, [c])
    n2 = [n1[i] for i in keep2]
    i2 = {n: i for i, n in enumerate(n2)}
    fl = [i2["beta1c"], i2["beta1s"]]
    # The longitudinal flapping state is the one whose rate responds to q.
    if abs(A2[fl[0], i2["q"]]) >= abs(A2[fl[1], i2["q"]]):
        lon, lat = fl[0], fl[1]
    else:
        lon, lat = fl[1], fl[0]
    s_a = -np.sign(A2[lon, i2["q"]])   # a' = -q + ...
    s_b = -np.sign(A2[lat, i2["p"]])   # b' = -p + ...
    # 2. The speeds' flapping terms into the moment equations (quasi-steady flapping).
    speeds = [i2[s] for s in ("u", "v", "w", "r")]
    body = [i for i in range(len(n2)) if i not in fl]
    F = A2[np.ix_(fl, fl)]
    Fs = A2[np.ix_(fl, speeds)]
    A3 = A2.copy()
    A3[np.ix_(body, speeds)] -= A2[np.ix_(body, fl)] @ np.linalg.solve(F, Fs)
    A3[np.ix_(fl, speeds)] = 0.0
    # 3. The hybrid states' order and signs.
    S = np.zeros((len(HYBRID_STATES), len(n2)))
    for k, s in enumerate(HYBRID_STATES):
        if s == "a":
            S[k, lon] = s_a
        elif s == "b":
            S[k, lat] = s_b
        else:
            S[k, i2[s]] = 1.0
    return S @ A3 @ S.T, S @ B2, list(linear_model.input_names)


def _pitch_inputs(Bh_pitch: np.ndarray, inputs: Sequence[str]) -> Dict[str, str]:
    """Which blade pitch drives each hybrid input: the cyclic with the larger lateral
    flapping is "lat"."""
    b = HYBRID_STATES.index("b")
    roll = "theta1c" if abs(Bh_pitch[b, inputs.index("theta1c")]) >= abs(Bh_pitch[b, inputs.index("theta1s")]) \
        else "theta1s"
    return {"lat": roll, "lon": "theta1s" if roll == "theta1c" else "theta1c", "col": "theta0", "ped": "theta0t"}


def input_map(linear_model, gains: Mapping[str, float]) -> Dict[str, Dict[str, float]]:
    """The blade pitch of each hybrid input for a physical model: ``gains`` [rad/unit] of
    lat, lon, col and ped on the cyclic that rolls, the cyclic that pitches, the collective
    and the tail collective, signed so that a positive input has the identified models'
    sense (lat: flap right, lon: flap aft, col: up, ped: nose right)."""
    return _input_map(_reduced(linear_model), gains)


def _input_map(reduced, gains: Mapping[str, float]) -> Dict[str, Dict[str, float]]:
    """:func:`input_map` of a model already reduced (:func:`_reduced`)."""
    _, Bp, inputs = reduced
    which = _pitch_inputs(Bp, inputs)
    si = {s: i for i, s in enumerate(HYBRID_STATES)}
    effect = {"lat": Bp[si["b"], inputs.index(which["lat"])], "lon": Bp[si["a"], inputs.index(which["lon"])],
              "col": -Bp[si["w"], inputs.index("theta0")], "ped": Bp[si["r"], inputs.index("theta0t")]}
    out = {}
    for h in HYBRID_INPUTS:
        if h not in gains:
            raise ValueError(f"input gains: no entry for {h!r} (expected {', '.join(HYBRID_INPUTS)})")
        g = float(gains[h])
        if not (np.isfinite(g) and g > 0):
            raise ValueError(f"input gain {h} = {gains[h]!r} must be a positive number [rad/unit]")
        out[h] = {which[h]: float(np.sign(effect[h])) * g}
    return out


def reduce_to_hybrid(linear_model, input_map: Optional[Mapping[str, Mapping[str, float]]] = None,
                     *, delay: float = 0.0, gravity: float = 9.80665) -> HybridModel:
    """The hybrid model (module docstring) of a physical model's linearization about hover.

    ``linear_model``: a ``LinearModel`` of a Helicopter with ``flapping="dynamic"`` and
    ``flybar="none"`` (states ``beta0``..``beta1s_dot``; heading and position dropped).
    ``input_map``: the blade pitches of each hybrid input [rad per unit], e.g.
    ``{"lat": {"theta1c": -0.2}, ...}`` (:func:`input_map` builds one from gains); by
    default one radian of the cyclic that rolls, of the other, of theta0 and of theta0t.
    The returned model carries ``delay`` [s] and, in ``rate_coupling``, the reduced
    flapping rows' body-rate terms (the identified structure's -1 and 0)."""
    return _hybrid(_reduced(linear_model), input_map, delay, gravity)


def _hybrid(reduced, input_map, delay: float, gravity: float) -> HybridModel:
    """:func:`reduce_to_hybrid` of a model already reduced (:func:`_reduced`)."""
    Ah, Bp, inputs = reduced
    if input_map is None:
        input_map = {h: {p: 1.0} for h, p in _pitch_inputs(Bp, inputs).items()}
    T = np.zeros((len(inputs), len(HYBRID_INPUTS)))
    for j, h in enumerate(HYBRID_INPUTS):
        if h not in input_map:
            raise ValueError(f"input_map: no entry for the hybrid input {h!r}")
        for name, gain in input_map[h].items():
            if name not in inputs:
                raise ValueError(f"input_map[{h!r}]: {name!r} is not an input of the model ({', '.join(inputs)})")
            T[inputs.index(name), j] = float(gain)
    Bh = Bp @ T
    si = {s: i for i, s in enumerate(HYBRID_STATES)}
    ui = {s: i for i, s in enumerate(HYBRID_INPUTS)}
    tau = float(-2.0 / (Ah[si["a"], si["a"]] + Ah[si["b"], si["b"]]))
    d = {"tau_f": tau}
    for name, (row, col, _, _) in HYBRID_DERIVATIVES.items():
        if name == "tau_f":
            continue
        v = Bh[si[row], ui[col]] if col in ui else Ah[si[row], si[col]]
        d[name] = float(v * tau if name in _FLAP else v)
    rc = {"a_q": Ah[si["a"], si["q"]], "b_p": Ah[si["b"], si["p"]],
          "a_p": Ah[si["a"], si["p"]], "b_q": Ah[si["b"], si["q"]]}
    return HybridModel(d, delay=delay, gravity=gravity, rate_coupling={k: float(v) for k, v in rc.items()})


#: Where the identified models shipped with the package are.
_IDENTIFIED_DIR = Path(__file__).resolve().parent.parent / "presets" / "identified"


def identified_models() -> List[str]:
    """The names of the identified models shipped with the package
    (``presets/identified/<name>.toml``)."""
    return sorted(p.stem for p in _IDENTIFIED_DIR.glob("*.toml"))


@dataclass(frozen=True)
class IdentifiedHelicopter:
    """An identified hybrid model with what it was identified on: ``model`` (a
    :class:`HybridModel` with its input delay), ``input_gain`` (blade pitch per unit of each
    of its inputs [rad/unit], :data:`HYBRID_INPUTS`), ``name``, ``source``, and the
    helicopter's ``mass`` [kg], rotor ``radius`` [m] and ``rotor_speed`` [rad/s]."""

    name: str
    source: str
    model: HybridModel
    input_gain: Dict[str, float]
    mass: float
    radius: float
    rotor_speed: float


def load_identified(name: str) -> IdentifiedHelicopter:
    """An identified model shipped with the package by name (:func:`identified_models`)."""
    from .._io import read_toml

    names = identified_models()
    key = str(name).strip().lower()
    if key not in names:
        raise ValueError(f"load_identified: name = {name!r} is not an identified model; available: {', '.join(names)}")
    path = _IDENTIFIED_DIR / f"{key}.toml"
    data = read_toml(path, 1 << 20, "an identified model")
    try:
        gains = {k: float(data["input_gain"][k]) for k in HYBRID_INPUTS}
        model = HybridModel({k: float(v) for k, v in data["derivatives"].items()}, delay=float(data["delay"]))
        return IdentifiedHelicopter(str(data["name"]), str(data["source"]), model, gains, float(data["mass"]),
                                    float(data["radius"]), float(data["rotor_speed"]))
    except KeyError as e:
        raise ValueError(f"{path}: missing {e}") from None

