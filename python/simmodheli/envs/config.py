"""The configuration shared by the single and the vectorised environments: the airframe
and its trim, the integrator, the task's reference over an episode, and the options of
observation, reward and termination, each checked once at construction."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Optional, Union

import numpy as np

from .. import _check
from ..control.closed_loop import ACCURACY_PRESETS, accuracy_options
from ..helicopter import INPUT_NAMES, Helicopter, resolve_options
from ..maneuvers import Maneuver, paper_maneuver
from ..parameters import Parameters, available_presets, load_preset
from ..uncertainty import Uncertainty
from ..wind import DrydenTurbulence

#: The observation, in this order (SI units, radians; the errors are reference minus
#: actual, in the heading frame: x forward along the helicopter's heading, y to the right,
#: z down).
OBSERVATION_NAMES = (
    "u", "v", "w",                     # body velocities [m/s]
    "p", "q", "r",                     # body rates [rad/s]
    "phi", "theta", "psi",             # Z-Y-X Euler angles [rad], psi wrapped to [-pi, pi)
    "x_error", "y_error", "z_error",   # position error [m]
    "vx_error", "vy_error", "vz_error",  # velocity error [m/s]
    "psi_error",                       # heading error [rad], wrapped to [-pi, pi)
    "previous_theta0", "previous_theta1c", "previous_theta1s", "previous_theta0t",  # last action, [-1, 1]
)
#: The observations that sensor noise may act on (all but the previous action).
MEASURED = OBSERVATION_NAMES[:16]
#: Default scales of the quadratic tracking cost (see docs/envs.md).
DEFAULT_REWARD_SCALES = {"position": 1.0, "velocity": 1.0, "heading": 0.3, "rate": 1.0}
#: Default half-widths of the uniform initial perturbation about the trim, by state.
DEFAULT_PERTURBATION = {"u": 0.3, "v": 0.3, "w": 0.2, "p": 0.1, "q": 0.1, "r": 0.1,
                        "phi": 0.03, "theta": 0.03, "psi": 0.1, "x": 0.5, "y": 0.5, "z": 0.5}
#: Samples of random numbers drawn at once per member (sensor noise and gusts).
NOISE_BLOCK = 64
#: The environments' integrators (the first the default; docs/envs.md, "Integration"):
#: the exponential ETDRK4 of the "fast" preset about each member's exact Jacobian, in steps
#: of half its step (2 a 50 Hz sample: within 0.2 % in every state group under gusts, and
#: faster than RK4); the classical RK4 in fixed substeps (the former default,
#: 11-24 % off in the flapping and bar rates); the Simulator's presets of ``accuracy``
#: (bench/bench_envs.py).
INTEGRATORS = ("etdrk4", "rk4", "cvode")
#: The environments' ETDRK4 steps are at most this fraction of the "fast" preset's step
#: (3.5 / Omega): 1.75 / Omega, 10.9 ms for the xtreme preset, 2 steps a 50 Hz sample. Under
#: the gusts, which jump at every sample, one step a sample is 4-8 % off in the body states
#: and the bar, two are within 0.2 % in every state group (re-taking L at every sample
#: instead of halving the step leaves 5.5 %): bench/bench_envs.py, docs/envs.md "Integration".
ETDRK4_STEP_FRACTION = 0.5
#: The largest h |lambda| of the RK4 substeps chosen by default (the method is stable to
#: 2.78 on the imaginary axis and 2.79 on the negative real axis).
RK4_STABILITY = 2.0


def rk4_substeps(heli: Helicopter, trim_point, dt: float) -> int:
    """Substeps per sample that keep RK4's h |lambda| <= RK4_STABILITY for the fastest
    eigenvalue of the model linearised at the trim (the rotor and bar modes)."""
    A, _ = heli.jacobian(trim_point.x, trim_point.u)
    lam = float(np.max(np.abs(np.linalg.eigvals(np.asarray(A)))))
    return max(1, int(math.ceil(dt * lam / RK4_STABILITY)))


def etdrk4_substeps(fast_step: float, dt: float) -> int:
    """ETDRK4 steps per sample: the fewest of at most ETDRK4_STEP_FRACTION of the "fast"
    preset's step ``fast_step`` (a span a rounding error above a whole number of steps
    takes no extra step, as the integrator divides a sample)."""
    return max(1, int(math.ceil(dt / (ETDRK4_STEP_FRACTION * fast_step) * (1.0 - 1e-12))))


@dataclass(frozen=True)
class Reference:
    """The task's reference at the control samples k = 0..n_steps (t = k T): NED position
    and velocity (n_steps + 1, 3), heading (n_steps + 1,), and the paper's controller
    references (z_c, psi_c, u_c, v_c), (n_steps + 1, 4)."""

    position: np.ndarray
    velocity: np.ndarray
    heading: np.ndarray
    controller: np.ndarray


def hover_reference(n_steps: int, start: np.ndarray) -> Reference:
    """Hold the start point (NED) and heading 0."""
    n = n_steps + 1
    pos = np.repeat(np.asarray(start, dtype=float)[None, :], n, axis=0)
    ctl = np.zeros((n, 4))
    ctl[:, 0] = start[2]
    return Reference(pos, np.zeros((n, 3)), np.zeros(n), ctl)


def maneuver_reference(maneuver: Maneuver, n_steps: int, T: float, start: np.ndarray) -> Reference:
    """The path of a manoeuvre flown from ``start`` (NED) at heading 0: its heading
    psi_c(t), its horizontal velocity the body references (u_c, v_c) turned by psi_c, its
    vertical velocity dz_c/dt (central differences), its position their integral
    (trapezoidal rule) with the altitude z_c itself."""
    t = np.arange(n_steps + 1) * T
    z_c, psi_c, u_c, v_c = maneuver(t, float(start[2]), 0.0)
    c, s = np.cos(psi_c), np.sin(psi_c)
    vel = np.column_stack([u_c * c - v_c * s, u_c * s + v_c * c,
                           np.gradient(z_c, T) if t.size > 1 else np.zeros(1)])
    pos = np.empty_like(vel)
    for j in range(2):
        pos[:, j] = start[j] + np.concatenate([[0.0], np.cumsum(0.5 * T * (vel[1:, j] + vel[:-1, j]))])
    pos[:, 2] = z_c
    return Reference(pos, vel, psi_c, np.column_stack([z_c, psi_c, u_c, v_c]))


def _airframe(airframe: Union[str, Path, Parameters]) -> Parameters:
    if isinstance(airframe, Parameters):
        return airframe
    if isinstance(airframe, Path) or (isinstance(airframe, str) and airframe.endswith(".toml")):
        return Parameters.from_toml(airframe)
    if isinstance(airframe, str):
        if airframe not in available_presets():
            raise ValueError(f"airframe = {airframe!r}: expected a preset ({', '.join(available_presets())}), "
                             f"a .toml file or a simmodheli.Parameters")
        return load_preset(airframe)
    raise ValueError(f"airframe: expected a preset name, a .toml path or a simmodheli.Parameters, got "
                     f"{type(airframe).__name__}")


def _positive(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} must be a positive number") from None
    if not (v > 0 and math.isfinite(v)):
        raise ValueError(f"{name} = {value!r} must be positive and finite")
    return v


#: Largest observation noise (1 sigma) and initial perturbation, in each quantity's SI unit
#: (m, m/s, rad, rad/s): a sensor that bad measures nothing, and 1e300 overflowed the
#: float32 observations to -inf.
MAX_MAGNITUDE = 1000.0


def _by_name(what: str, values: Optional[Mapping[str, float]], names, positive: bool = False) -> np.ndarray:
    """A vector over ``names`` from a dict (missing names 0) or an array of len(names), each
    entry in [0, MAX_MAGNITUDE]."""
    out = np.zeros(len(names))
    if values is None:
        return out
    if isinstance(values, Mapping):
        for k, v in values.items():
            if k not in names:
                raise ValueError(f"{what}: no entry named {k!r}; the names are {list(names)}")
            out[list(names).index(k)] = _check.real(f"{what}[{k!r}]", v, finite=False)
    else:
        arr = _check.array(what, values)
        if arr.shape != (len(names),):
            raise ValueError(f"{what}: expected a dict by name or {len(names)} values, got shape {arr.shape}")
        out[:] = arr
    bad = np.flatnonzero(~np.isfinite(out) | (out < 0) | (out > MAX_MAGNITUDE))
    if bad.size:
        raise ValueError(f"{what}[{names[bad[0]]!r}] = {out[bad[0]]} must be finite, >= 0 and at most "
                         f"{MAX_MAGNITUDE:g} (in its SI unit)")
    return out


@dataclass
class EnvConfig:
    """Everything an environment needs, resolved from the constructor's options (see
    :class:`simmodheli.envs.HelicopterEnv` for their meaning)."""

    task: str
    heli: Helicopter
    trim_point: Any
    x_trim: np.ndarray
    u_trim: np.ndarray
    limit: np.ndarray
    rate_hz: float
    n_steps: int
    reference: Reference
    integrator: str
    substeps: int
    accuracy: str
    options: Any
    policy: Any
    gusts: Optional[DrydenTurbulence]
    uncertainty: Optional[Uncertainty]
    noise_std: np.ndarray
    perturbation: np.ndarray
    reward_scales: dict
    action_rate_weight: float
    max_tilt: float
    altitude_band: float
    max_distance: Optional[float]
    render_mode: Optional[str]
    maneuver: Optional[Maneuver] = None

    @property
    def dt(self) -> float:
        return 1.0 / self.rate_hz

    @property
    def duration(self) -> float:
        return self.n_steps * self.dt


def make_config(task: str = "hover", *, airframe="xtreme",
                maneuver: Optional[Maneuver] = None, duration: Optional[float] = None, rate_hz: float = 50.0,
                integrator: str = INTEGRATORS[0], substeps: Optional[int] = None, accuracy: str = "fast",
                max_solver_steps: int = 5000, altitude: float = 10.0, gusts=None, randomize=None,
                observation_noise=None, initial_perturbation="default", reward_scales=None,
                action_rate_weight: float = 0.1, max_tilt: float = math.radians(45.0),
                altitude_band: float = 5.0, max_distance: Optional[float] = 20.0,
                render_mode: Optional[str] = None, **options) -> EnvConfig:
    """The environment's configuration; ``**options``: the model options, every one of the
    table (:data:`simmodheli.helicopter.OPTIONS`) by name, as ``Helicopter`` takes them
    (an unknown name is refused by name; the four blade-pitch actions leave out
    ``rotor_speed="throttle"``)."""
    if task not in ("hover", "track"):
        raise ValueError(f"task = {task!r}: expected 'hover' or 'track'")
    params = _airframe(airframe)
    params, options = resolve_options(params, options, "environment")
    heli = Helicopter(params, **options)
    if tuple(heli.input_names) != INPUT_NAMES:
        raise ValueError(f"rotor_speed = {options['rotor_speed']!r}: the model's inputs are "
                         f"{list(heli.input_names)}, the environments' actions the blade pitch "
                         f"{list(INPUT_NAMES)} (rotor_speed='governed' holds the rotor speed with the throttle)")
    rate_hz = _positive("rate_hz", rate_hz)
    T = 1.0 / rate_hz
    altitude = _positive("altitude", altitude)
    if task == "track":
        maneuver = paper_maneuver() if maneuver is None else maneuver
        if not isinstance(maneuver, Maneuver):
            raise ValueError(f"maneuver must be a simmodheli.maneuvers.Maneuver, got {type(maneuver).__name__}")
        speed0 = maneuver.initial_speed
        duration = maneuver.t_final if duration is None else duration
    else:
        if maneuver is not None:
            raise ValueError("maneuver is for the track task; the hover task holds its start point")
        speed0 = 0.0
        duration = 20.0 if duration is None else duration
    duration = _positive("duration", duration)
    n_steps = int(round(duration * rate_hz))
    if n_steps < 1 or abs(n_steps * T - duration) > 1e-9 * max(1.0, duration):
        raise ValueError(f"duration = {duration} s is not a whole number of control samples of {T} s")
    tp = heli.trim(speed=speed0, altitude=altitude)
    x_trim = np.array(tp.x, dtype=float)
    u_trim = np.array(tp.u, dtype=float)
    limit = np.array([params[f"limit_{name}"] for name in heli.input_names], dtype=float)
    for i, name in enumerate(heli.input_names):
        if abs(u_trim[i]) >= limit[i]:
            raise ValueError(f"the trim input {name} = {u_trim[i]:.4g} rad is not inside the actuator limit "
                             f"+-{limit[i]:.4g} rad (limit_{name})")
    start = x_trim[[heli.state_index(s) for s in ("x", "y", "z")]]
    ref = (maneuver_reference(maneuver, n_steps, T, start) if task == "track"
           else hover_reference(n_steps, start))

    if integrator not in INTEGRATORS:
        raise ValueError(f"integrator = {integrator!r}: expected one of {list(INTEGRATORS)}")
    if heli.options["ground"] and integrator != "cvode":
        # The fixed steps are chosen from the modes in flight: the skids' contact stiffness
        # (a touchdown) would leave RK4 unstable and ETDRK4's linear part far behind, which is
        # why the "fast" preset itself takes BDF2 with the skids.
        raise ValueError(f"integrator = {integrator!r} with ground = True: the fixed-step integrators are "
                         f"sized for flight, not for the skids' contact; use integrator='cvode' (with "
                         f"accuracy 'balanced', or 'fast', which takes BDF2 with the skids)")
    if substeps is not None and (isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer))
                                 or substeps < 1):
        raise ValueError(f"substeps = {substeps!r} must be a positive integer")
    if accuracy not in ACCURACY_PRESETS:
        raise ValueError(f"accuracy = {accuracy!r}: expected one of {sorted(ACCURACY_PRESETS)}")
    if isinstance(max_solver_steps, bool) or not isinstance(max_solver_steps, (int, np.integer)) \
            or max_solver_steps < 1:
        raise ValueError(f"max_solver_steps = {max_solver_steps!r} must be a positive integer")
    # "etdrk4": the "fast" preset's ETDRK4 (one step a 50 Hz sample); the batch steps it
    # itself, as it does any options whose method is ETDRK4 ("cvode" with "fast" too).
    options, policy = accuracy_options(heli, "fast" if integrator == "etdrk4" else accuracy, int(max_solver_steps))
    if integrator == "etdrk4":
        options.method = "etdrk4"  # (the preset's for the environments' models, which have no skids)
        if substeps is None:
            substeps = etdrk4_substeps(options.max_step, T)
        options.max_step = T / substeps  # the batch divides a sample into the fewest steps of at most this
    elif substeps is None:
        substeps = rk4_substeps(heli, tp, T)

    if gusts is None or isinstance(gusts, DrydenTurbulence):
        turbulence = gusts
    else:
        w20 = float(gusts) if not isinstance(gusts, bool) else math.nan
        if not (w20 > 0 and math.isfinite(w20)):
            raise ValueError(f"gusts = {gusts!r}: expected None, the wind speed at 20 ft [m/s] (> 0) or a "
                             f"simmodheli.wind.DrydenTurbulence")
        # Taylor's frozen field needs a speed through the air: in hover the air moves
        # past the helicopter at about the wind speed.
        turbulence = DrydenTurbulence.low_altitude(airspeed=max(speed0, w20), altitude=max(altitude, 3.0),
                                                   wind_20ft=w20)
    uncertainty = None
    if randomize is not None:
        uncertainty = randomize if isinstance(randomize, Uncertainty) else Uncertainty(randomize, params)
        if uncertainty.nominal != params:
            raise ValueError("randomize: the Uncertainty's nominal parameters are not the environment's airframe")
    noise = _by_name("observation_noise", observation_noise, MEASURED)
    if isinstance(initial_perturbation, str) and initial_perturbation == "default":
        initial_perturbation = {k: v for k, v in DEFAULT_PERTURBATION.items() if k in heli.state_names}
    perturbation = _by_name("initial_perturbation", initial_perturbation, heli.state_names)
    scales = dict(DEFAULT_REWARD_SCALES)
    for k, v in (reward_scales or {}).items():
        if k not in scales:
            raise ValueError(f"reward_scales: no term named {k!r}; the terms are {sorted(scales)}")
        scales[k] = _positive(f"reward_scales[{k!r}]", v)
    arw = float(action_rate_weight)
    if not (arw >= 0 and math.isfinite(arw)):
        raise ValueError(f"action_rate_weight = {action_rate_weight!r} must be finite and >= 0")
    max_tilt = _positive("max_tilt", max_tilt)
    if max_tilt >= math.pi / 2:
        raise ValueError(f"max_tilt = {max_tilt} rad must be below pi/2")
    if altitude_band is not None:
        altitude_band = _positive("altitude_band", altitude_band)
        if altitude_band >= altitude:
            raise ValueError(f"altitude_band = {altitude_band} m reaches the ground from the start altitude "
                             f"{altitude} m")
    if max_distance is not None:
        max_distance = _positive("max_distance", max_distance)
    if render_mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode = {render_mode!r}: expected None or 'rgb_array'")
    return EnvConfig(task=task, heli=heli, trim_point=tp, x_trim=x_trim, u_trim=u_trim, limit=limit, rate_hz=rate_hz,
                     n_steps=n_steps, reference=ref, integrator=integrator,
                     substeps=int(substeps), accuracy=accuracy, options=options, policy=policy,
                     gusts=turbulence, uncertainty=uncertainty, noise_std=noise, perturbation=perturbation,
                     reward_scales=scales, action_rate_weight=arw, max_tilt=max_tilt, altitude_band=altitude_band,
                     max_distance=max_distance, render_mode=render_mode, maneuver=maneuver)

