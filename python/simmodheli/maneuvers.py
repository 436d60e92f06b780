"""Reference manoeuvres for the closed loop, as functions of time.

A :class:`Maneuver` gives the four references of the controller, ``(z_c, psi_c, u_c,
v_c)``: the altitude and heading as changes from the start (the closed loop adds the
initial state's ``z`` and ``psi``), the body velocities absolute. Calling it with an
array of times returns an array shaped (4, n_times).

* :func:`paper_maneuver`: the manoeuvre of the paper's Figs. 14-20 about the trim
  V_c = 2 m/s.
* :func:`speed_sweep`: hover to a top speed and back (for the scheduled controller).
* :func:`coordinated_turn`: a heading ramp at constant speed with zero sideslip velocity.
* :func:`takeoff_and_landing`: from the skids to a hover and back down (the
  ``ground=True`` model, started on its skids).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, List, Optional, Tuple

import numpy as np


def _zero(t) -> np.ndarray:
    return np.zeros_like(np.asarray(t, dtype=float))


def ramp(t, t0: float, t1: float, a: float, b: float) -> np.ndarray:
    """a before t0, b after t1, linear between."""
    t = np.asarray(t, dtype=float)
    if t1 <= t0:
        return np.where(t < t0, a, b)
    s = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    return a + (b - a) * s


# The signals of the built-in manoeuvres are small value objects rather than lambdas, so
# that a Maneuver pickles (process pools, Dask workers) and compares by value.

@dataclass(frozen=True)
class Constant:
    """t -> value."""

    value: float

    def __call__(self, t) -> np.ndarray:
        return np.full_like(np.asarray(t, dtype=float), self.value)


@dataclass(frozen=True)
class Ramp:
    """t -> ramp(t, t0, t1, a, b), minus ramp(t, t2, t3, 0, b - a) when ``back`` (up and
    down again)."""

    t0: float
    t1: float
    a: float
    b: float
    back: Optional[Tuple[float, float]] = None

    def __call__(self, t) -> np.ndarray:
        out = ramp(t, self.t0, self.t1, self.a, self.b)
        if self.back is not None:
            out = out - ramp(t, self.back[0], self.back[1], 0.0, self.b - self.a)
        return out


def _int_ramp(tt, a, b):
    """The integral from -inf of ramp(., a, b, 0, 1)."""
    if b <= a:
        return np.maximum(tt - a, 0.0)
    s = np.clip(tt, a, b)
    return (s - a) ** 2 / (2 * (b - a)) + np.maximum(tt - b, 0.0)


@dataclass(frozen=True)
class PiecewiseLinear:
    """t -> the piecewise-linear interpolation of (times, values), held at both ends."""

    times: Tuple[float, ...]
    values: Tuple[float, ...]

    def __call__(self, t) -> np.ndarray:
        return np.interp(np.asarray(t, dtype=float), self.times, self.values)


@dataclass(frozen=True)
class TurnHeading:
    """The heading of a turn at ``rate`` whose rate ramps in over [t1, t1 + t_ramp] and out
    over [t4 - t_ramp, t4]: the integral of the rate, in closed form (piecewise quadratic)."""

    rate: float
    t1: float
    t4: float
    t_ramp: float

    def __call__(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return self.rate * (_int_ramp(t, self.t1, self.t1 + self.t_ramp) - _int_ramp(t, self.t4 - self.t_ramp, self.t4))


@dataclass
class Maneuver:
    """References as functions of time. ``dz(t)`` and ``dpsi(t)`` are the changes of the NED
    z (negative is up) and of the heading from the start; ``u(t)`` and ``v(t)`` the
    commanded body velocities [m/s]. ``phases``: (start, end, description) for plots."""

    name: str
    t_final: float
    dz: Callable
    dpsi: Callable
    u: Callable
    v: Callable
    phases: List[Tuple[float, float, str]] = field(default_factory=list)
    description: str = ""

    def __call__(self, t, z0: float = 0.0, psi0: float = 0.0) -> np.ndarray:
        """The references (z_c, psi_c, u_c, v_c) at the times t: shape (4,) for a scalar t,
        (4, n) for n times."""
        ta = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(ta)):
            raise ValueError("Maneuver: the times are not all finite")
        tt = np.atleast_1d(ta)
        out = np.vstack([z0 + np.broadcast_to(self.dz(tt), tt.shape),
                         psi0 + np.broadcast_to(self.dpsi(tt), tt.shape),
                         np.broadcast_to(self.u(tt), tt.shape),
                         np.broadcast_to(self.v(tt), tt.shape)]).astype(float)
        return out[:, 0] if ta.ndim == 0 else out

    @property
    def initial_speed(self) -> float:
        return float(np.asarray(self.u(np.array([0.0])))[0])


def paper_maneuver(speed: float = 2.0, final_speed: float = 2.6, climb: float = 2.0,
                   t_level: float = 1.0, t_climb: float = 2.0, t_hold: float = 3.0,
                   t_accelerate: float = 2.0, t_final: float = 12.0) -> Maneuver:
    """The manoeuvre of the paper's Figs. 14-20 about the trim (V_c = 2 m/s, gamma_c = 0,
    psi_dot_c = 0), in five stages: (i) level flight for ``t_level`` s; (ii) a ramp up of
    ``climb`` m in altitude over ``t_climb`` s; (iii) hold the new altitude for ``t_hold``
    s; (iv) a ramp of the forward speed to ``final_speed`` over ``t_accelerate`` s;
    (v) hold the new equilibrium to ``t_final`` = 12 s.

    The paper gives the stages but not every number. Decoded from its figures: Fig. 14's
    speed axis spans 1.9..2.7 m/s with the command going 2 -> 2.6 m/s; Fig. 15's altitude
    axis spans 0..2 m; the text says the collective rises "between the first and third
    seconds" (the climb ramp is t = 1..3 s); Fig. 18's w reaching about -1 m/s matches a
    2 m climb over 2 s. The acceleration ramp (t = 6..8 s) is our reading of Fig. 14."""
    for name, v in (("speed", speed), ("final_speed", final_speed), ("climb", climb)):
        if not np.isfinite(v):
            raise ValueError(f"paper_maneuver: {name} = {v} is not finite")
    for name, v in (("t_level", t_level), ("t_climb", t_climb), ("t_hold", t_hold),
                    ("t_accelerate", t_accelerate)):
        if not (v >= 0 and np.isfinite(v)):
            raise ValueError(f"paper_maneuver: {name} = {v} must be finite and >= 0")
    t1 = t_level
    t2 = t1 + t_climb
    t3 = t2 + t_hold
    t4 = t3 + t_accelerate
    if not (t_final >= t4 and np.isfinite(t_final)):
        raise ValueError(f"paper_maneuver: t_final = {t_final} must be finite and at least the end of the "
                         f"acceleration, {t4} s")
    return Maneuver(
        name="paper",
        t_final=float(t_final),
        dz=Ramp(t1, t2, 0.0, -climb),
        dpsi=_zero,
        u=Ramp(t3, t4, speed, final_speed),
        v=_zero,
        phases=[(0.0, t1, "level"), (t1, t2, "climb"), (t2, t3, "hold altitude"),
                (t3, t4, "accelerate"), (t4, t_final, "hold")],
        description=f"Figs. 14-20: level {t_level} s, climb {climb} m over {t_climb} s, hold {t_hold} s, "
                    f"speed {speed} -> {final_speed} m/s over {t_accelerate} s, hold to {t_final} s",
    )


def speed_sweep(top_speed: float = 10.0, acceleration: float = 1.0, t_hold: float = 4.0,
                t_start: float = 1.0) -> Maneuver:
    """From hover to ``top_speed`` at ``acceleration`` [m/s^2], hold ``t_hold`` s, back to
    hover, hold ``t_hold`` s; altitude and heading held."""
    if not (top_speed > 0 and np.isfinite(top_speed)):
        raise ValueError(f"speed_sweep: top_speed = {top_speed} must be positive and finite")
    if not (acceleration > 0 and np.isfinite(acceleration)):
        raise ValueError(f"speed_sweep: acceleration = {acceleration} must be positive and finite")
    if not (t_hold >= 0 and t_start >= 0):
        raise ValueError(f"speed_sweep: t_hold = {t_hold} and t_start = {t_start} must be >= 0")
    tr = top_speed / acceleration
    t1, t2 = t_start, t_start + tr
    t3, t4 = t2 + t_hold, t2 + t_hold + tr
    tf = t4 + t_hold
    return Maneuver(
        name="speed sweep", t_final=float(tf), dz=_zero, dpsi=_zero,
        u=Ramp(t1, t2, 0.0, top_speed, back=(t3, t4)),
        v=_zero,
        phases=[(0, t1, "hover"), (t1, t2, "accelerate"), (t2, t3, "hold"), (t3, t4, "decelerate"),
                (t4, tf, "hover")],
        description=f"hover -> {top_speed} m/s at {acceleration} m/s^2, hold {t_hold} s, back to hover",
    )


def coordinated_turn(speed: float = 5.0, turn_rate: float = 0.2, t_turn: float = 10.0,
                     t_start: float = 1.0, t_ramp: float = 1.0, t_after: float = 4.0) -> Maneuver:
    """At ``speed``, a turn at ``turn_rate`` [rad/s] (positive right) for ``t_turn`` s, the
    heading command ramping in its rate over ``t_ramp`` s at both ends; v_c = 0 (no
    sideslip velocity: coordinated)."""
    for name, v in (("speed", speed), ("turn_rate", turn_rate)):
        if not np.isfinite(v):
            raise ValueError(f"coordinated_turn: {name} = {v} is not finite")
    if not (t_turn > 0 and t_ramp >= 0 and t_start >= 0 and t_after >= 0 and 2 * t_ramp <= t_turn):
        raise ValueError(f"coordinated_turn: need t_turn > 0, 0 <= 2 t_ramp <= t_turn, t_start, t_after >= 0; "
                         f"got t_turn = {t_turn}, t_ramp = {t_ramp}")
    t1, t4 = t_start, t_start + t_turn
    return Maneuver(
        name="coordinated turn", t_final=float(t4 + t_after),
        dz=_zero, dpsi=TurnHeading(turn_rate, t1, t4, t_ramp),
        u=Constant(speed),
        v=_zero,
        phases=[(0, t1, "straight"), (t1, t4, "turn"), (t4, t4 + t_after, "straight")],
        description=f"{speed} m/s, turn at {turn_rate} rad/s for {t_turn} s",
    )


def takeoff_and_landing(height: float = 2.0, t_rest: float = 1.0, t_climb: float = 4.0, t_hover: float = 4.0,
                        t_descend: float = 5.0, t_settle: float = 3.0, press: float = 0.05) -> Maneuver:
    """Take-off from the skids to a hover ``height`` m above the start, hover, and land: at
    rest for ``t_rest`` s, climb over ``t_climb`` s, hover ``t_hover`` s, descend over
    ``t_descend`` s to ``press`` m below the start (so the controller keeps the skids
    loaded after touchdown instead of hovering at the resting height) and hold that for
    ``t_settle`` s. Heading held, no horizontal speed. Fly it on a ``ground=True`` model from
    a state on the skids (x0, u0 of the closed loop; tests/python/test_ground.py settles one),
    with a controller designed at a hover in the air; the climb and descent ramps are
    smoothed (cosine) so that the touchdown is gentle."""
    for name, v in (("height", height), ("press", press)):
        if not (np.isfinite(v) and v >= 0):
            raise ValueError(f"takeoff_and_landing: {name} = {v} must be finite and >= 0")
    for name, v in (("t_rest", t_rest), ("t_climb", t_climb), ("t_hover", t_hover), ("t_descend", t_descend),
                    ("t_settle", t_settle)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"takeoff_and_landing: {name} = {v} must be finite and > 0")
    t1 = t_rest
    t2 = t1 + t_climb
    t3 = t2 + t_hover
    t4 = t3 + t_descend
    tf = t4 + t_settle
    # Cosine-smoothed ramps as piecewise-linear samples (picklable values).
    k = np.linspace(0.0, 1.0, 33)
    s = 0.5 - 0.5 * np.cos(np.pi * k)
    times = np.concatenate([[0.0], t1 + t_climb * k, t3 + t_descend * k, [tf]])
    values = np.concatenate([[0.0], -height * s, -height + (height + press) * s, [press]])
    return Maneuver(
        name="take-off and landing", t_final=float(tf),
        dz=PiecewiseLinear(tuple(map(float, times)), tuple(map(float, values))),
        dpsi=_zero, u=_zero, v=_zero,
        phases=[(0.0, t1, "on the skids"), (t1, t2, "take-off"), (t2, t3, "hover"), (t3, t4, "descend"),
                (t4, tf, "landed")],
        description=f"take-off to {height} m over {t_climb} s, hover {t_hover} s, land over {t_descend} s",
    )
