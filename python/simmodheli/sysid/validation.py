"""The physical model against an identified one: derivative by derivative, response by
response (Tischler's J), mode by mode; and the fit of what a helicopter's specifications
leave open to the identified model's frequency responses.

The comparison is made in the identified model's structure (:mod:`.hybrid`): the model's
exact hover linearization reduced to first-order tip-path-plane flapping. The responses are
the full linearization's (every rotor state kept), through the identified input scaling and
with the identified input delay on both sides, against the identified model's. J follows
Tischler & Remple (:mod:`.cost`): J <= 100 is an acceptable fit, J <= 50 nearly
indistinguishable.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .cost import N_COST_FREQUENCIES, cost_frequencies, tischler_residuals
from .hybrid import HYBRID_DERIVATIVES, HYBRID_INPUTS, HybridModel, IdentifiedHelicopter, input_map, reduce

__all__ = ["RESPONSES", "FIT_RESPONSES", "FREE", "Validation", "validate", "fit_to_identified", "model_responses"]

#: The responses compared (output, input, lowest and highest frequency [rad/s]): the four
#: on-axis responses and the two cyclic cross-axis ones, over the range a hover sweep of a
#: small helicopter covers (Tischler & Remple ch. 15; the flapping mode near 30-60 rad/s
#: inside it).
RESPONSES: Tuple[Tuple[str, str, float, float], ...] = (
    ("p", "lat", 1.0, 40.0),
    ("q", "lon", 1.0, 40.0),
    ("w", "col", 0.5, 20.0),
    ("r", "ped", 0.5, 20.0),
    ("q", "lat", 1.0, 40.0),
    ("p", "lon", 1.0, 40.0),
)


#: The responses a fit matches: the on-axis ones, the cyclic from 2 rad/s (below it the
#: hover phugoid's speed derivatives dominate, which the fit does not touch).
FIT_RESPONSES: Tuple[Tuple[str, str, float, float], ...] = (
    ("p", "lat", 2.0, 40.0),
    ("q", "lon", 2.0, 40.0),
    ("w", "col", 0.5, 20.0),
    ("r", "ped", 0.5, 20.0),
)
#: What a fit frees by default: the flapping spring of the hub and the blades' equivalent
#: flapping inertia (the Lock number), the two rotor properties a helicopter's specifications
#: do not give.
FREE = ("mr_hinge_stiffness", "mr_flap_inertia")


def _linear(heli, trim_point=None):
    if trim_point is None:
        trim_point = heli.trim()
    return heli.linearize(trim_point)


def model_responses(linear_model, gains: Mapping[str, float], delay: float,
                    responses: Sequence[Tuple[str, str, float, float]] = RESPONSES,
                    n: int = N_COST_FREQUENCIES) -> List[np.ndarray]:
    """The physical model's responses (full linearization, every rotor state) to the hybrid
    inputs scaled by ``gains`` [rad/unit] and delayed by ``delay`` [s], at each response's
    ``n`` cost frequencies."""
    return _model_responses(linear_model, input_map(linear_model, gains), delay, responses, n)


def _model_responses(linear_model, imap, delay: float, responses, n: int) -> List[np.ndarray]:
    """:func:`model_responses` through an input map (:func:`.hybrid.input_map`)."""
    names = list(linear_model.input_names)
    T = np.zeros((len(names), len(HYBRID_INPUTS)))
    for j, h in enumerate(HYBRID_INPUTS):
        for name, g in imap[h].items():
            T[names.index(name), j] = g
    A = np.asarray(linear_model.A, float)
    B = np.asarray(linear_model.B, float) @ T
    states = list(linear_model.state_names)
    out = []
    eye = np.eye(A.shape[0])
    for o, i, lo, hi in responses:
        w = cost_frequencies(lo, hi, n)
        X = np.linalg.solve(1j * w[:, None, None] * eye[None] - A[None],
                            np.broadcast_to(B[:, HYBRID_INPUTS.index(i)], (w.size, A.shape[0]))[..., None])[..., 0]
        out.append(X[:, states.index(o)] * np.exp(-1j * w * delay))
    return out


def _identified_responses(model: HybridModel, responses, n: int) -> List[np.ndarray]:
    return [model.response(cost_frequencies(lo, hi, n), o, i) for o, i, lo, hi in responses]


def _residuals(linear_model, identified: IdentifiedHelicopter, imap, responses, n, data=None) -> List[np.ndarray]:
    data = _identified_responses(identified.model, responses, n) if data is None else data
    model = _model_responses(linear_model, imap, identified.model.delay, responses, n)
    return [tischler_residuals(m, d, np.ones(d.size)) for m, d in zip(model, data)]


def _costs(residuals: Sequence[np.ndarray], n: int) -> List[float]:
    return [float(20.0 / n * np.sum(r ** 2)) for r in residuals]


@dataclass
class Validation:
    """A physical model against an identified one.

    ``derivatives``: name -> (identified, model) in the hybrid structure (SI; the input
    derivatives per unit of the identified inputs, through ``gains``). ``costs``: (output,
    input) -> Tischler's J. ``rate_coupling``: the reduced model's flapping body-rate terms
    (the identified structure fixes a' per q and b' per p at -1). ``eigenvalues``: the
    identified model's and the reduced model's (hybrid structure) and the full model's
    (heading and position dropped)."""

    derivatives: Dict[str, Tuple[float, float]]
    costs: Dict[Tuple[str, str], float]
    gains: Dict[str, float]
    rate_coupling: Dict[str, float]
    identified_eigenvalues: np.ndarray
    reduced_eigenvalues: np.ndarray
    model_eigenvalues: np.ndarray

    def __repr__(self) -> str:
        j = ", ".join(f"{o}/{i} {c:.0f}" for (o, i), c in self.costs.items())
        return f"Validation({len(self.derivatives)} derivatives; J: {j})"

    def rotor_body_modes(self) -> Dict[str, List[complex]]:
        """The coupled rotor-body oscillations of each model ("identified", "model",
        "reduced"): the eigenvalues with positive imaginary part between 5 and 200 rad/s,
        by frequency (pitch-flap, then roll-flap)."""
        def pick(ev):
            ev = np.asarray(ev)
            return sorted(ev[(ev.imag > 0) & (np.abs(ev) > 5) & (np.abs(ev) < 200)], key=abs)

        return {"identified": pick(self.identified_eigenvalues), "model": pick(self.model_eigenvalues),
                "reduced": pick(self.reduced_eigenvalues)}

    def ratio(self, name: str) -> float:
        """The model's derivative over the identified one."""
        ident, model = self.derivatives[name]
        return model / ident


def validate(heli, identified: IdentifiedHelicopter, gains: Optional[Mapping[str, float]] = None,
             trim_point=None, responses: Sequence[Tuple[str, str, float, float]] = RESPONSES,
             n: int = N_COST_FREQUENCIES) -> Validation:
    """Compares a flybarless Helicopter (``flapping="dynamic"``, ``flybar="none"``) in hover
    with an identified model (:func:`.hybrid.load_identified`). ``gains``: blade pitch per
    unit of the identified inputs (default: the identified model's ``input_gain``)."""
    gains = dict(identified.input_gain if gains is None else gains)
    lin = _linear(heli, trim_point)
    red = reduce(lin)  # once: the input map and the hybrid model both read it
    imap = red.input_map(gains)
    reduced = red.hybrid(imap, identified.model.delay, float(heli.params.gravity))
    derivs = {k: (float(identified.model.derivatives[k]), float(reduced.derivatives[k]))
              for k in HYBRID_DERIVATIVES if k in identified.model.derivatives}
    costs = dict(zip([(o, i) for o, i, _, _ in responses],
                     _costs(_residuals(lin, identified, imap, responses, n), n)))
    return Validation(derivs, costs, gains, dict(reduced.rate_coupling), identified.model.eigenvalues(),
                      reduced.eigenvalues(), np.linalg.eigvals(lin.A))


def fit_to_identified(params, identified: IdentifiedHelicopter, free: Sequence[str] = FREE,
                      *, responses: Sequence[Tuple[str, str, float, float]] = FIT_RESPONSES,
                      n: int = N_COST_FREQUENCIES, options: Optional[Mapping] = None):
    """Fits the parameters ``free`` (positive ones, fitted in their logarithm) and the four
    input gains to the identified model's responses, minimising the sum of Tischler's J over
    ``responses``. Returns (fitted Parameters, gains, scipy's OptimizeResult)."""
    from scipy.optimize import least_squares

    from ..helicopter import Helicopter

    options = dict(options or {"flybar": "none"})
    free = list(free)
    for k in free:
        if not float(params[k]) > 0:
            raise ValueError(f"fit_to_identified: {k} = {params[k]!r} must be > 0 to be fitted in its logarithm")
    data = _identified_responses(identified.model, responses, n)
    z0 = np.log(np.r_[[float(params[k]) for k in free], [identified.input_gain[h] for h in HYBRID_INPUTS]])

    def unpack(z):
        e = np.exp(z)
        return params.replace(**dict(zip(free, e[:len(free)]))), dict(zip(HYBRID_INPUTS, e[len(free):]))

    def res(z):
        p, gains = unpack(z)
        lin = _linear(Helicopter(p, **options))
        return np.concatenate(_residuals(lin, identified, input_map(lin, gains), responses, n, data))

    sol = least_squares(res, z0, x_scale=1.0, diff_step=1e-4, max_nfev=200)
    p, gains = unpack(sol.x)
    return p, gains, sol
