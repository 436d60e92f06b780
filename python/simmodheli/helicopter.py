"""The helicopter model, its simulation and fixed-rate stepping.

``Helicopter`` is a stateless model (Drake's style): it holds the parameters and the
model options; states, inputs and the integrator live elsewhere. State vector (SI,
radians): ``u v w p q r phi theta psi x y z`` (body velocities and rates, Z-Y-X Euler
angles, north-east-down position), then ``beta0 beta1c beta1s`` and their rates
(dynamic flapping), then ``beta1c_flybar beta1s_flybar`` (the bar's flapping; and their rates for the
second-order bar), then ``omega`` (a variable rotor speed), ``engine_speed`` (the engine behind
its one-way clutch, governed and throttle) and ``governor_integral`` (the governor's), then
with servos the servo positions ``theta0_servo`` ... ``theta0t_servo``
and their rates ``theta0_servo_dot`` ... (the blade pitch the rotors see). Inputs
``theta0 theta1c theta1s theta0t`` [rad] (with servos, the servos' commands), and
``throttle`` (0..1) for ``rotor_speed="throttle"``.
"""
from __future__ import annotations

from typing import Callable, Dict, Optional, Sequence, Union

import numpy as np

from . import _check, _core
from . import servos as _servos
from ._tables import MODEL_OPTIONS
from ._solver_settings import ACCURACIES, input_change_policy  # noqa: F401  (public names of this module)
from ._solver_settings import options as _options, pick as _pick_settings, run_options as _run_options, times as _times
from .parameters import DEFAULT_AIRFRAME, Parameters, load_preset
from .results import SimulationResult


def _enum_items(enum) -> dict:
    """name: value of a bound option enumeration (its C++ EnumTable, in its order)."""
    return dict(enum.__members__)


FLAPPING_MODELS = _enum_items(_core.FlappingModel)
FLYBAR_MODELS = _enum_items(_core.FlybarModel)
ROTOR_SPEED_MODELS = _enum_items(_core.RotorSpeedModel)
#: The blade-pitch inputs, the controllers' actuators (a "throttle" model adds ``throttle``).
INPUT_NAMES = ("theta0", "theta1c", "theta1s", "theta0t")
#: What an input is (:attr:`Helicopter.input_quantities`): the same name is not always the
#: same quantity. With a bar the cyclic inputs are the swashplate's commands, which the
#: Bell-Hiller mixer turns into blade cyclic (eq. 13: c1 times the command plus the bar's
#: feedback); without one they are the blade cyclic pitch itself (``flybar="none"``).
INPUT_QUANTITIES = {
    "blade_pitch": "blade pitch [rad]",
    "swashplate_cyclic": "swashplate cyclic command [rad]: the blade cyclic is c1 times it plus the bar's "
                         "feedback (eq. 13)",
    "throttle": "engine throttle, 0 to 1",
}


_FLOAT64 = np.dtype(np.float64)


def _plain_vector(v) -> bool:
    """A 1-D native float64 array (what the bound model reads without conversion)."""
    return type(v) is np.ndarray and v.ndim == 1 and v.dtype is _FLOAT64


def _named_vector(what: str, values, names) -> np.ndarray:
    """A 1-D float vector of len(names) entries; errors name the offending entry."""
    return _check.vector(what, values, names=names)


#: The model options by name (C++ ``ModelOptions::fields()``, read through
#: ``_tables.MODEL_OPTIONS``): the keyword arguments of :class:`Helicopter`. Each a dict of
#: name, doc, default, type ("enum" or "bool") and items ((name, doc) of each enumerator).
OPTIONS: Dict[str, dict] = {row["name"]: row for row in MODEL_OPTIONS}


#: Values beyond True and False that ``Helicopter`` takes by name for a flag of the table:
#: ``servos`` "airframe" (the parameter set's own servo fields) or "rc_standard" (digital RC
#: servos, their numbers written into the parameters); the command line offers them.
NAMED_OPTION_VALUES: Dict[str, tuple] = {"servos": _servos.NAMED_MODELS}


def check_options(options: Dict[str, object], who: str = "Helicopter") -> Dict[str, object]:
    """Every option of :data:`OPTIONS`, in table order: those given, checked (ValueError
    naming an unknown option or a bad value), and the defaults of the others."""
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise ValueError(f"{who}: unknown option {', '.join(map(repr, unknown))}; the options are "
                         f"{', '.join(OPTIONS)}")
    out = {}
    for name, row in OPTIONS.items():
        value = options.get(name, row["default"])
        if row["type"] == "bool":
            if not isinstance(value, (bool, np.bool_)):
                raise ValueError(f"{name} = {value!r} must be True or False")
            value = bool(value)
        elif not (isinstance(value, str) and value in [item for item, _ in row["items"]]):
            raise ValueError(f"{name} = {value!r} is not one of {sorted(item for item, _ in row['items'])}")
        out[name] = value
    return out


def positional_options(positional: Sequence[object], options: Dict[str, object],
                       who: str = "Helicopter") -> Dict[str, object]:
    """The options by name, with those given by position in the table's order
    (``Helicopter(p, "quasi_steady", "none")``); ValueError for too many or one given twice."""
    if len(positional) > len(OPTIONS):
        raise ValueError(f"{who}: {len(positional)} positional options given, there are {len(OPTIONS)} "
                         f"({', '.join(OPTIONS)})")
    options = dict(options)
    for name, value in zip(OPTIONS, positional):
        if name in options:
            raise ValueError(f"{who}: option {name!r} given both by position and by name")
        options[name] = value
    return options


def resolve_options(params: Parameters, options: Dict[str, object],
                    who: str = "Helicopter") -> "tuple[Parameters, Dict[str, object]]":
    """(parameters, options) as ``Helicopter(params, **options)`` builds its model: ``servos``
    resolved (:func:`simmodheli.servos.resolve`: "rc_standard" or a ServoModel writes its
    numbers into the parameters) and every option of the table checked and completed
    (:func:`check_options`)."""
    options = dict(options)
    params, with_servos = _servos.resolve(options.pop("servos", None), params)
    return params, check_options({**options, "servos": with_servos}, who)


def _option_property(name: str) -> property:
    return property(lambda self: self._options[name], doc=f"The model option {name}: {OPTIONS[name]['doc']}.")


class Helicopter:
    """The nonlinear helicopter model of Cunha & Silvestre (2003), eqs. (1)-(24).

    Parameters
    ----------
    params : Parameters, optional
        The physical parameters; default the default airframe, ``Parameters()``
        (``load_preset("xtreme")``).
    *positional, **options
        The model options (by name, or by position in the table's order), each a field of the C++ ``ModelOptions::fields()`` table (listed
        below from it, with their defaults; :data:`OPTIONS`): an option not given takes its
        default, an unknown one is refused by name. ``servos`` also takes "rc_standard"
        (digital RC servos, :meth:`simmodheli.servos.ServoModel.rc_standard`), a
        :class:`simmodheli.servos.ServoModel` (their numbers written into ``params``;
        ``heli.options["servos"]`` is then True), or "airframe" (the parameter set's own
        ``servo_*`` fields). See docs/model.md (the option and state tables),
        docs/rotor_speed.md, docs/ground.md and docs/servos.md.
    """

    def __init__(self, params: Optional[Parameters] = None, *positional, **options):
        options = positional_options(positional, options)
        if params is None:
            params = load_preset(DEFAULT_AIRFRAME)
        if not isinstance(params, Parameters):
            raise ValueError(f"params must be a simmodheli.Parameters, got {type(params).__name__}")
        params, self._options = resolve_options(params, options)
        self._params = params
        self._model = _core.HelicopterModel(params.to_core(), **self._options)
        self._state_names = tuple(self._model.state_names)
        self._input_names = tuple(self._model.input_names)

    # --- description -------------------------------------------------------------------
    @property
    def params(self) -> Parameters:
        return self._params

    @property
    def servos(self) -> "Optional[_servos.ServoModel]":
        """The servos' numbers (from the parameters), or None without servos."""
        return _servos.ServoModel.from_parameters(self._params) if self._options["servos"] else None

    @property
    def options(self) -> dict:
        """The model options (:data:`OPTIONS`), as keyword arguments of ``Helicopter`` (and
        ``with_options``)."""
        return dict(self._options)

    @property
    def state_names(self) -> tuple:
        return self._state_names

    @property
    def state_table(self) -> tuple:
        """Each state's row (state_names order), a dict of name, unit, group (longitudinal,
        lateral, position, coning, flap, bar, drivetrain, servo_<input>, gear), block (the
        component), option (the option that enables it), doc, bound (its rule), lower and
        upper (this model's bounds, +-inf: only finite), atol (the absolute tolerance at
        rtol 1e-4), trim_unknown and trim_start, from the C++ state table."""
        return tuple(self._model.state_table)

    @property
    def state_units(self) -> tuple:
        """The unit of each state, in state_names order ("m/s", "rad/s", "rad", "m")."""
        return tuple(row["unit"] for row in self._model.state_table)

    @property
    def state_bounds(self) -> tuple:
        """(lower, upper) arrays: the physical bound of each state (in state_names order,
        SI units and rad) that every simulation, trim guess and checked evaluation enforces
        by name: body speeds within the speed of sound (340 m/s), body rates within the
        rotor speed mr_omega, rotor angles within 1 rad, flapping and bar rates within
        10 mr_omega rad/s, the rotor speed in (0, 3 mr_omega], servo positions within pi/2
        rad and servo rates within 10 times their rate limit; +-inf where a state need only
        be finite (docs/robustness.md)."""
        lo, hi = self._model.state_bounds
        return np.array(lo), np.array(hi)

    @property
    def input_names(self) -> tuple:
        return self._input_names

    @property
    def input_quantities(self) -> tuple:
        """What each input is, a key of :data:`INPUT_QUANTITIES` per input: "blade_pitch",
        "swashplate_cyclic" (the cyclic inputs of a model with a bar) or "throttle". A Bode
        plot of p/theta1c with and without a bar compares two quantities unless the
        flybarless model's inputs are taken through the mixer
        (:meth:`simmodheli.linear.LinearModel.as_swashplate_inputs`)."""
        bar = self._options["flybar"] != "none"
        return tuple("throttle" if n == "throttle" else
                     "swashplate_cyclic" if bar and n in ("theta1c", "theta1s") else "blade_pitch"
                     for n in self._input_names)

    @property
    def mixer_ratio(self) -> float:
        """The Bell-Hiller mixer's direct share c1 = l1 / (l1 + l2) (eq. 13): blade cyclic per
        unit of swashplate cyclic command before the bar acts."""
        p = self._params
        return float(p.mixer_l1 / (p.mixer_l1 + p.mixer_l2))

    @property
    def n_inputs(self) -> int:
        return len(self._input_names)

    @property
    def n_states(self) -> int:
        return len(self._state_names)

    @property
    def core(self) -> "_core.HelicopterModel":
        """The bound C++ model."""
        return self._model

    def state_index(self, name: str) -> int:
        try:
            return self._state_names.index(name)
        except ValueError:
            raise ValueError(f"no state named {name!r}; states are {list(self._state_names)}") from None

    def state(self, **values: float) -> np.ndarray:
        """A state vector, zero but for the named values, e.g. ``heli.state(z=-10.0, u=3.0)``."""
        x = np.zeros(self.n_states)
        for k, v in values.items():
            x[self.state_index(k)] = v
        return x

    def rest_state(self, u=None, **kwargs):
        """The helicopter at rest on its skids (ground option): a RestPoint with the state
        whose every derivative is zero; see :func:`simmodheli.ground.rest_state`."""
        from .ground import rest_state
        return rest_state(self, u, **kwargs)

    def replace(self, **changes) -> "Helicopter":
        """The same model with some parameters changed."""
        return Helicopter(self._params.replace(**changes), **self.options)

    def with_options(self, **options) -> "Helicopter":
        """The same airframe with other model options (a reduced or a fuller model), e.g.
        ``heli.with_options(flybar="none")`` or ``heli.with_options(rotor_speed="governed")``."""
        unknown = sorted(set(options) - set(self.options))
        if unknown:
            raise ValueError(f"with_options: unknown option {unknown[0]!r}; options are {sorted(self.options)}")
        merged = dict(self.options)
        merged.update({k: v for k, v in options.items() if v is not None or k == "servos"})
        return Helicopter(self._params, **merged)

    def __repr__(self) -> str:
        # flapping and flybar always (the paper's two options), the others when not default
        shown = "".join(f"{k}={v!r}, " for k, v in self._options.items()
                        if k in ("flapping", "flybar") or v != OPTIONS[k]["default"])
        return f"Helicopter({shown}{self.n_states} states, {self.n_inputs} inputs)"

    # A value: equal when the parameters and the model options are; pickled as them (the
    # compiled model is rebuilt on unpickling, e.g. in a worker process).
    def __eq__(self, other):
        if not isinstance(other, Helicopter):
            return NotImplemented
        return (self._params, self.options) == (other._params, other.options)

    def __hash__(self) -> int:
        return hash((self._params, tuple(sorted(self.options.items()))))

    def __reduce__(self):
        return (_rebuild_helicopter, (self._params, self.options))

    # --- evaluation --------------------------------------------------------------------
    def _x(self, x) -> np.ndarray:
        return _named_vector("state", x, self._state_names)

    def _u(self, u) -> np.ndarray:
        return _named_vector("input", u, self._input_names)

    def derivatives(self, x, u, wind_ned=None) -> np.ndarray:
        """dx/dt at the state x and the inputs u; ``wind_ned``: a uniform wind (north, east,
        down) [m/s] that the aerodynamic loads see (the air-relative velocity is
        v - R^T wind), or None for still air."""
        if wind_ned is None and _plain_vector(x) and _plain_vector(u):
            # Straight to C++, which checks the sizes, finiteness and bounds as well; what it
            # refuses is checked below, for the same messages as any other argument's.
            try:
                return self._model.derivatives(x, u, None)
            except ValueError:
                pass
        return self._model.derivatives(self._x(x), self._u(u), self._wind(wind_ned))

    def jacobian(self, x, u, wind_ned=None):
        """Exact Jacobians (A, B) = (df/dx, df/du), by automatic differentiation in C++."""
        return self._model.jacobian(self._x(x), self._u(u), self._wind(wind_ned))

    @staticmethod
    def _wind(wind_ned):
        if wind_ned is None:
            return None
        w = _check.array("wind_ned", wind_ned)
        if w.shape != (3,):
            raise ValueError(f"wind_ned: expected 3 values (north, east, down), got shape {w.shape}")
        if not np.all(np.isfinite(w)):
            raise ValueError(f"wind_ned = {w.tolist()} is not finite")
        return w

    def component_loads(self, x, u) -> dict:
        """Force and moment of each component (main_rotor, tail_rotor, fuselage, tailplane,
        fin, landing_gear, total) at the centre of mass in body axes, and the rotor quantities
        (with the drivetrain's ``rotor_speed``, ``rotor_speed_dot``, ``throttle``,
        ``engine_torque`` at the main shaft through the clutch, ``engine_power``, ``engine_speed``
        and ``clutch_torque`` at the engine shaft; with the ground,
        ``gear_penetration`` [m] of the deepest skid point (negative: its height above the
        ground), ``rotor_height`` [m] of the hub and ``ground_effect`` (R/4h)^2)."""
        return self._model.component_loads(self._x(x), self._u(u))

    @property
    def mixer(self) -> dict:
        """Mixer ratios c1, c2 (eq. 13), flybar inertia, kappa2 (eq. 22)."""
        m = self._model
        return {"c1": m.mixer_c1, "c2": m.mixer_c2, "flybar_inertia": m.flybar_inertia, "kappa2": m.flybar_kappa2}

    def trim(self, speed: float = 0.0, flight_path_angle: float = 0.0, turn_rate: float = 0.0,
             sideslip: float = 0.0, altitude: float = 0.0, guess=None, tolerance: float = 1e-10,
             max_evaluations: int = 2000, allow_beyond_limits: bool = False, allow_inverted: bool = False):
        """Trim on a helix, eqs. (25)-(28): speed [m/s], flight_path_angle [rad, climb
        positive], turn_rate [rad/s], sideslip [rad], altitude [m]. Returns a TrimPoint;
        raises simmodheli.TrimError with the last iterate and the residuals on failure,
        and for a trim whose inputs lie beyond the airframe's actuator limits
        (``limit_theta0`` ...), naming the input and its limit, unless
        ``allow_beyond_limits=True`` (then a TrimLimitWarning), and for one that is not of
        a flying helicopter: a state beyond the model's bounds (the rotor turning
        backwards), or inverted (phi or theta beyond +-90 deg) unless ``allow_inverted=True``.
        With the ground option a trim is in the air: an ``altitude`` at which the skids are in
        the terrain (at the default 0 they are ``gear_z`` deep) raises a ValueError naming
        their depth and the altitude that clears them (:func:`simmodheli.ground.clear_altitude`)."""
        from .trim import trim
        return trim(self, speed, flight_path_angle, turn_rate, sideslip, altitude, guess, tolerance,
                    max_evaluations, allow_beyond_limits, allow_inverted)

    def linearize(self, trim_point, drop=("psi", "x", "y", "z")):
        """The exact linear model (A, B from the AD Jacobian) at a trim point, every rotor
        state kept; the heading and the position are left out by default. See
        simmodheli.linear.LinearModel (.to_statespace(), .modes(), .select())."""
        from .linear import linearize
        return linearize(self, trim_point, drop)

    def trim_sweep(self, speeds, progress=None, **condition):
        """Trims at each speed with continuation; see simmodheli.trim.trim_sweep."""
        from .trim import trim_sweep
        return trim_sweep(self, speeds, progress=progress, **condition)

    def lock_numbers(self, rho: Optional[float] = None) -> dict:
        """Main rotor and flybar (eq. 23) Lock numbers at density rho (sea level by default)."""
        rho = self._params.sea_level_density if rho is None else _check.real("rho", rho, positive=True)
        return {"main_rotor": self._model.main_rotor_lock_number(rho), "flybar": self._model.flybar_lock_number(rho)}


for _name in OPTIONS:  # one read-only property per option of the table (servos: the ServoModel, above)
    if _name != "servos":
        setattr(Helicopter, _name, _option_property(_name))
Helicopter.__doc__ += "\n    Options (the table, with their defaults):\n\n" + "\n".join(
    f"    - ``{row['name']}`` = {row['default']!r}: {row['doc']}"
    + "".join(f"\n        ``{item}``: {doc}" for item, doc in row["items"]) for row in OPTIONS.values()) + "\n"


def _rebuild_helicopter(params, options):
    """Unpickling: the model from its parameters and options."""
    return Helicopter(params, **options)


InputLaw = Union[Sequence[float], np.ndarray, Callable[[float, np.ndarray], Sequence[float]]]


def open_loop_bytes(n_states: int, n_inputs: int, n_times: int, cases: int = 1) -> int:
    """The bytes ``cases`` open-loop runs of ``n_times`` outputs hold at their peak: t, x
    and the inputs per output, the C++ result and its numpy copy both alive as it returns
    (without t_eval, every step: n_times is then max_steps + 1, the bound)."""
    return 8 * cases * n_times * 2 * (1 + n_states + n_inputs)


def check_open_loop_budget(heli, t_eval, max_steps: int, cases: int = 1) -> None:
    """simmodheli._check.check_budget for open-loop runs (ValueError naming the budget)."""
    n_times = len(t_eval) if t_eval is not None and len(t_eval) else int(max_steps) + 1
    what = (f"{cases} runs of " if cases > 1 else "") + (
        f"{n_times} output times" if t_eval is not None and len(t_eval) else
        f"up to max_steps + 1 = {n_times} outputs (t_eval None: every step)")
    _check.check_budget(what, open_loop_bytes(heli.n_states, heli.n_inputs, n_times, cases),
                        "give fewer output times (t_eval), a smaller max_steps, or split the run")


def simulate(heli: Helicopter, x0, t_final: float, u: InputLaw, t_eval=None, rtol: float = 1e-6,
             atol=1e-8, max_steps: int = 100000, max_step: float = 0.0,
             raise_on_failure: bool = True, wind_ned=None, method: str = "bdf", max_order: int = 0,
             stability_limit_detection: bool = False) -> SimulationResult:
    """Simulate the helicopter from (t = 0, x0) to t_final, by default with CVODE (BDF, exact
    Jacobian). ``method``: "bdf" (``max_order`` 1..5, ``stability_limit_detection``),
    "adams", "rk4" (the classical Runge-Kutta method with fixed steps of at most ``max_step``,
    which it needs), "etdrk4" (Cox & Matthews' exponential RK4: the Jacobian at ``x0`` integrated
    exactly, fixed steps of at most ``max_step``), or one of ARKODE's explicit Runge-Kutta tables (``simmodheli.ERK_TABLES``,
    e.g. "ark436l2sa_erk_6_3_4"); docs/integrators.md says which suits what.

    ``wind_ned``: a steady uniform wind (north, east, down) [m/s], or None for still air
    (time-varying wind: :func:`simmodheli.control.simulate_closed_loop` or
    :meth:`Simulator.set_wind`).

    ``u`` is a constant input vector (the run is then entirely in C++) or a callable
    ``u(t, x)`` returning the model's inputs (``heli.input_names``), called at every
    right-hand-side evaluation. Output
    at ``t_eval`` or, if None, at every internal step of the solver. A run whose result would
    exceed the memory budget ``simmodheli._check.MAX_RUN_BYTES`` (4 GiB) is refused
    (ValueError naming it). Ctrl-C raises KeyboardInterrupt within a fraction of a second: the
    C++ integrator runs the signal handlers every 1000 steps. The result has ``t``,
    ``x`` (n_states, n_times), ``res["theta"]`` by name, ``res["inputs"]`` (n_inputs, n_times) the
    inputs at the output times (and ``res["theta0"]`` etc. by name), ``success``, ``message`` and the solver counters. A solver failure
    raises :class:`simmodheli.SolverError` unless ``raise_on_failure=False``.
    """
    if not isinstance(heli, Helicopter):
        raise ValueError(f"heli must be a simmodheli.Helicopter, got {type(heli).__name__}")
    x0 = heli._x(x0)
    t_final = _check.real("t_final", t_final, non_negative=True)
    te = np.zeros(0) if t_eval is None else _times(t_eval)
    opts = _options(rtol, atol, max_steps, max_step, method, max_order, stability_limit_detection)
    check_open_loop_budget(heli, te if te.size else None, opts.max_steps)
    wind = np.zeros(3) if wind_ned is None else Helicopter._wind(wind_ned)
    m = heli.n_inputs
    if callable(u):
        law = u

        def u_fn(t, x):  # refused by name, never cast: a complex, text or non-finite input
            return _check.vector("u(t, x)", _check.array("u(t, x)", law(t, x)).reshape(-1), m)

        sol = _core.simulate_function(heli.core, x0, t_final, u_fn, te, opts, raise_on_failure, wind)
        inputs = np.column_stack([u_fn(t, sol.x[:, k]) for k, t in enumerate(sol.t)]) if sol.t.size else np.zeros((m, 0))
    else:
        uv = heli._u(u)
        sol = _core.simulate_constant(heli.core, x0, t_final, uv, te, opts, raise_on_failure, wind)
        inputs = np.repeat(uv[:, None], sol.t.size, axis=1)
    res = SimulationResult.from_solution(sol, heli.state_names)
    res.extras.update({name: inputs[i] for i, name in enumerate(heli.input_names)})
    res.extras["inputs"] = inputs
    res.input_names = tuple(heli.input_names)
    res.attrs = {"model": repr(heli), "method": method, "rtol": float(opts.rtol),
                 "inputs": "u(t, x)" if callable(u) else "constant",
                 "wind": "none" if wind_ned is None else repr(wind.tolist())}
    return res


class Simulator:
    """Fixed-rate stepping with a zero-order hold, for sampled-data loops.

    Example::

        sim = Simulator(heli, x0)
        for k in range(500):
            x = sim.step(controller(x), 0.02)
    """

    def __init__(self, heli: Helicopter, x0, t0: float = 0.0, rtol: Optional[float] = None, atol=None,
                 max_steps: int = 100000, on_input_change: Optional[str] = None, method: Optional[str] = None,
                 max_order: Optional[int] = None, stability_limit_detection: Optional[bool] = None,
                 accuracy: Optional[str] = None, max_step: Optional[float] = None):
        """accuracy: an accuracy preset ("fast", "balanced", "accurate"; see
        :data:`simmodheli.control.ACCURACY_PRESETS`) for the method, tolerances and input-change
        policy, which the other arguments then override; without one, CVODE's BDF with
        rtol 1e-6, atol 1e-8 and "restart".

        on_input_change: what the integrator does when the held input (or wind) changes at a
        sample: "restart" (CVodeReInit, the textbook treatment of a discontinuity),
        "restart_keep_step" (restart with the last step as the first) or "continue" (no
        restart; the integrator stops exactly at each sample and goes on: CVODE with its
        history, every step still passing the local error test, several times cheaper; an
        explicit Runge-Kutta method evaluates f anew at the sample, which is exact).
        method, max_order, stability_limit_detection, max_step: as for :func:`simulate` (None:
        the preset's)."""
        if not isinstance(heli, Helicopter):
            raise ValueError(f"heli must be a simmodheli.Helicopter, got {type(heli).__name__}")
        self.heli = heli
        opts, policy = _run_options(heli, **_pick_settings(locals()))
        self._sim = _core.Simulator(heli.core, heli._x(x0), _check.real("t0", t0), opts, policy)

    def set_wind(self, wind_ned, rate=None, acceleration=None, jerk=None) -> None:
        """A uniform wind (north, east, down) [m/s] from the next step on: held, or varying
        from ``wind_ned`` now as the cubic wind_ned + rate s + acceleration s^2 / 2 +
        jerk s^3 / 6 (3 values each, [m/s^2], [m/s^3], [m/s^4]; missing ones zero); giving
        each step the last one's end value makes the wind continuous (no step in the air
        velocity). ``simmodheli._core.wind_pieces`` gives these for the samples of a
        turbulence (linear, cubic Hermite or spline)."""
        if rate is None and acceleration is None and jerk is None:
            self._sim.set_wind(Helicopter._wind(wind_ned))
            return
        zero = np.zeros(3)
        self._sim.set_wind(Helicopter._wind(wind_ned),
                           *(zero if v is None else _check.vector(name, v, 3)
                             for name, v in (("rate", rate), ("acceleration", acceleration), ("jerk", jerk))))

    def step(self, u, dt: float) -> np.ndarray:
        """Hold u over [t, t + dt]; return the state at t + dt. A failed step raises
        :class:`simmodheli.SolverError` and leaves the Simulator at the start of the step
        (``t`` and ``x`` as before the call), ready for another step or a reset."""
        return np.array(self._sim.step(self.heli._u(u), _check.real("dt", dt, positive=True)))

    def reset(self, t: float, x) -> None:
        self._sim.reset(_check.real("t", t), self.heli._x(x))

    @property
    def t(self) -> float:
        return self._sim.t

    @property
    def x(self) -> np.ndarray:
        return np.array(self._sim.x)

    @property
    def stats(self) -> dict:
        """CVODE's counters, with ``restarts_after_failure`` (samples the "continue" policy
        redid with a restart)."""
        out = self._sim.stats.as_dict()
        out["restarts_after_failure"] = int(self._sim.restarts_after_failure)
        return out
