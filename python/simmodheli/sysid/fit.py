"""Physical-parameter identification: any ``Parameters`` fields of a model fitted to flight
records, in the frequency domain (the model's responses from its exact linearization at
each record's trim against the records' frequency responses, Tischler's coherence-weighted
cost) or in the time domain (output error of the nonlinear model replaying the records'
inputs); Cramer-Rao bounds, insensitivities and correlations, with Tischler & Remple's
guidelines flagging what the data cannot determine (docs/sysid.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .._core import SolverError
from .._io import write_text_atomic
from ..trim import TrimError
from . import cost as _cost
from .flight import excitation_name
from .frequency_response import FrequencyResponse, frequency_response, model_response
from .record import FlightRecord, stack
from .replay import reference_level, replay

#: The response each actuator is identified on first (its on-axis output).
ON_AXIS = {"theta0": "w", "theta1c": "p", "theta1s": "q", "theta0t": "r"}
#: A free name that is not a parameter field: a pure time delay on every input [s].
DELAY = "input_delay"
#: Tischler & Remple's guidelines (2012, ch. 11-12) for an identified parameter: a
#: Cramer-Rao bound over 20 % of the estimate, an insensitivity over 10 %, or a correlation
#: over 0.9 with another parameter says the data cannot determine it.
CR_LIMIT_PERCENT = 20.0
INSENSITIVITY_LIMIT_PERCENT = 10.0
CORRELATION_LIMIT = 0.9
#: The coherence below which a frequency is not used (Tischler & Remple: 0.6).
COHERENCE_MIN = 0.6


class FitError(SolverError):
    """The fit could not be carried out (a trim that cannot be found, an optimizer failure)."""


@dataclass
class FitResult:
    """The outcome of :func:`fit`.

    Attributes
    ----------
    names : the free names, in order.
    estimates, initial : their values after and before the fit (SI units).
    cr_bound : the Cramer-Rao bound of each (one standard deviation, SI).
    cr_percent, insensitivity_percent : both in percent of the estimate.
    correlation : (n, n) correlation matrix of the estimates.
    J : Tischler's cost of each response (frequency domain) by ``"output/input @ trim"``;
        the residual RMS of each output (time domain) by output name.
    flags : what the data cannot determine, one sentence each.
    heli : the model with the fitted parameters.
    domain, success, message, nfev : how it went.
    base : the preset the fitted TOML starts from.
    """

    names: List[str]
    estimates: Dict[str, float]
    initial: Dict[str, float]
    cr_bound: Dict[str, float]
    cr_percent: Dict[str, float]
    insensitivity_percent: Dict[str, float]
    correlation: np.ndarray
    J: Dict[str, float]
    flags: List[str]
    heli: object
    domain: str
    success: bool
    message: str
    nfev: int
    base: Optional[str] = None
    units: Dict[str, str] = field(default_factory=dict)
    responses: List[Tuple[str, str]] = field(default_factory=list)
    inputs: List[str] = field(default_factory=list)

    @property
    def J_average(self) -> float:
        return float(np.mean(list(self.J.values()))) if self.J else float("nan")

    def interval(self, name: str, level: float = 0.95) -> Tuple[float, float]:
        """The ``level`` confidence interval of one estimate from its Cramer-Rao bound
        (normal approximation)."""
        from scipy.stats import norm

        if name not in self.estimates:
            raise ValueError(f"no free name {name!r}; the fit's are {self.names}")
        if not 0.0 < level < 1.0:
            raise ValueError(f"level = {level} must be in (0, 1)")
        z = float(norm.ppf(0.5 + level / 2.0))
        e, s = self.estimates[name], self.cr_bound[name]
        return e - z * s, e + z * s

    def determined(self, name: str) -> bool:
        """Whether the guidelines accept the estimate of ``name``."""
        return not any(f.startswith(f"{name}:") for f in self.flags)

    def __repr__(self) -> str:
        parts = ", ".join(f"{k}={self.estimates[k]:.4g} ({self.cr_percent[k]:.1f} %)" for k in self.names)
        return (f"FitResult({self.domain}: {parts}; J average {self.J_average:.3g}, {len(self.flags)} flags, "
                f"{'success' if self.success else 'failed'})")

    def report(self) -> str:
        """The fit as Markdown: estimates with their bounds, the costs, the flags."""
        lines = [f"# Identification ({self.domain} domain)", "",
                 f"{self.message} after {self.nfev} model evaluations.", "",
                 "| parameter | initial | estimate | unit | CR bound | CR [%] | insensitivity [%] | determined |",
                 "|---|---|---|---|---|---|---|---|"]
        for k in self.names:
            lines.append(f"| `{k}` | {self.initial[k]:.5g} | {self.estimates[k]:.5g} | {self.units.get(k, '')} | "
                         f"{self.cr_bound[k]:.3g} | {self.cr_percent[k]:.1f} | {self.insensitivity_percent[k]:.1f} | "
                         f"{'yes' if self.determined(k) else '**no**'} |")
        lines += ["", "Correlations:", "", "| | " + " | ".join(f"`{k}`" for k in self.names) + " |",
                  "|---|" + "---|" * len(self.names)]
        for i, k in enumerate(self.names):
            lines.append(f"| `{k}` | " + " | ".join(f"{self.correlation[i, j]:+.2f}" for j in range(len(self.names)))
                         + " |")
        what = "J (Tischler; <= 100 is a good fit)" if self.domain == "frequency" else "residual RMS / output RMS"
        lines += ["", f"| response | {what} |", "|---|---|"]
        lines += [f"| {k} | {v:.3g} |" for k, v in self.J.items()]
        lines += ["", "Flags (Tischler & Remple's guidelines: CR bound <= 20 %, insensitivity <= 10 %, "
                  "correlation <= 0.9):", ""]
        lines += [f"- {f}" for f in self.flags] or ["- none: every parameter is determined by the data"]
        return "\n".join(lines) + "\n"

    def to_toml(self, path, base: Optional[str] = None) -> None:
        """The fitted parameters as a partial TOML preset: ``base = "<preset>"`` and the
        fitted keys (the time delay, not a parameter, as a comment)."""
        base = base or self.base
        if base is None:
            raise ValueError("to_toml: give base, the preset the fitted file changes (e.g. 'xtreme')")
        lines = ["# Fitted by simmodheli.sysid.fit " + f"({self.domain} domain, J average {self.J_average:.3g})",
                 f'base = "{base}"', ""]
        for k in self.names:
            note = (f"  # CR bound {self.cr_percent[k]:.1f} %, insensitivity {self.insensitivity_percent[k]:.1f} %"
                    + ("" if self.determined(k) else " -- NOT determined by the data"))
            if k == DELAY:
                lines.append(f"# {k} = {self.estimates[k]!r}{note}")
            else:
                lines.append(f"{k} = {self.estimates[k]!r}{note}")
        write_text_atomic(path, "\n".join(lines) + "\n")


# --- the free names -------------------------------------------------------------------
def _free_names(heli, free) -> List[str]:
    if isinstance(free, str):
        free = [s.strip() for s in free.split(",") if s.strip()]
    free = list(free)
    if not free:
        raise ValueError("free: no parameter given to fit")
    fields = set(heli.params.keys())
    for k in free:
        if k != DELAY and k not in fields:
            import difflib

            close = difflib.get_close_matches(k, sorted(fields), n=3)
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise ValueError(f"free: {k!r} is not a parameter{hint}; the parameters are the fields of "
                             f"simmodheli.Parameters, or {DELAY!r}")
        if k != DELAY and not isinstance(heli.params[k], float):
            raise ValueError(f"free: {k!r} = {heli.params[k]!r} is not a real-valued parameter")
    if len(set(free)) != len(free):
        raise ValueError(f"free: {free} names a parameter twice")
    return free


def _bounds(heli, names, bounds) -> Tuple[np.ndarray, np.ndarray]:
    """Each free name's search interval: the user's, else its valid range cut to a factor of
    5 around its value (a delay: 0 to 0.2 s)."""
    bounds = dict(bounds or {})
    for k in bounds:
        if k not in names:
            raise ValueError(f"bounds: {k!r} is not among the free names {names}")
    ranges = heli.params.ranges
    lo, hi = np.empty(len(names)), np.empty(len(names))
    for i, k in enumerate(names):
        v = 0.0 if k == DELAY else float(heli.params[k])
        if k in bounds:
            b = bounds[k]
            if len(b) != 2 or not (np.isfinite(b[0]) and np.isfinite(b[1])) or not b[0] < b[1]:
                raise ValueError(f"bounds[{k!r}] = {b!r}: expected (low, high) finite with low < high")
            lo[i], hi[i] = float(b[0]), float(b[1])
        elif k == DELAY:
            lo[i], hi[i] = 0.0, 0.2
        else:
            r = ranges[k]
            a, b = (v / 5.0, v * 5.0) if v > 0 else (v * 5.0, v / 5.0) if v < 0 else (-1.0, 1.0)
            lo[i], hi[i] = max(a, r.min), min(b, r.max)
            if r.min_open and lo[i] <= r.min:
                lo[i] = r.min + 1e-9 * max(1.0, abs(r.min))
            if r.max_open and hi[i] >= r.max:
                hi[i] = r.max - 1e-9 * max(1.0, abs(r.max))
        start = v
        if not lo[i] <= start <= hi[i]:
            raise ValueError(f"{k} = {start} lies outside its bounds ({lo[i]}, {hi[i]})")
    return lo, hi


class _Model:
    """The model at a vector of free values: a Helicopter with them, its trim at each
    condition (continued from the last trim), the input delay."""

    def __init__(self, heli, names, x0, linearization: str):
        self.heli = heli
        self.names = names
        self.scale = np.where(np.asarray(x0) != 0.0, np.abs(x0), 1.0)
        self.x0 = np.asarray(x0, dtype=float)
        self.linearization = linearization
        self.guesses: Dict[tuple, object] = {}
        self.evaluations = 0

    def values(self, theta) -> Dict[str, float]:
        return {k: float(v) for k, v in zip(self.names, np.asarray(theta) * self.scale)}

    def build(self, theta):
        vals = self.values(theta)
        delay = vals.pop(DELAY, 0.0)
        heli = self.heli.replace(**vals) if vals else self.heli
        return heli, delay

    def trim(self, heli, condition: dict, where: str):
        key = tuple(sorted(condition.items()))
        try:
            tp = heli.trim(guess=self.guesses.get(key), **condition)
        except TrimError as exc:
            raise FitError(f"{where}: no trim at {condition} with {self.describe(heli)}: {exc}") from None
        self.guesses[key] = tp
        return tp

    def describe(self, heli) -> str:
        return ", ".join(f"{k} = {heli.params[k]:.6g}" for k in self.names if k != DELAY) or "the initial parameters"


# --- frequency domain -----------------------------------------------------------------
@dataclass
class _Response:
    key: str          # "p/theta1c @ V = 0 m/s"
    group: int
    output: str
    input: str
    omega: np.ndarray  # the cost's frequencies [rad/s]
    H: np.ndarray      # the data's response there
    coherence: np.ndarray
    error: np.ndarray  # the data's normalized random error there
    hold: Optional[float]  # the zero-order hold the estimate was corrected for


def _condition(record: FlightRecord, i: int) -> dict:
    trim = record.metadata.get("trim")
    if not isinstance(trim, dict) or "speed" not in trim:
        raise ValueError(f"records[{i}]: its metadata has no 'trim' condition (speed, flight_path_angle, "
                         "turn_rate, ...), which the model's linearization needs")
    allowed = ("speed", "flight_path_angle", "turn_rate", "sideslip", "altitude")
    return {k: float(trim[k]) for k in allowed if k in trim}


def _groups(records: List[FlightRecord]) -> List[Tuple[dict, List[FlightRecord]]]:
    """The records grouped by trim condition, in order of first appearance."""
    out: List[Tuple[dict, List[FlightRecord]]] = []
    for i, r in enumerate(records):
        c = _condition(r, i)
        for cond, rs in out:
            if cond == c:
                rs.append(r)
                break
        else:
            out.append((c, [r]))
    return out


def _describe_condition(c: dict) -> str:
    s = f"V = {c['speed']:g} m/s"
    if c.get("flight_path_angle"):
        s += f", gamma = {math.degrees(c['flight_path_angle']):.3g} deg"
    if c.get("turn_rate"):
        s += f", psi_dot = {math.degrees(c['turn_rate']):.3g} deg/s"
    return s


def frequency_responses(records, inputs: Sequence[str], outputs: Sequence[str], **kwargs
                        ) -> List[Tuple[dict, FrequencyResponse]]:
    """The frequency response of each trim condition's records (grouped by their metadata's
    ``trim``), conditioned on all ``inputs``, with the injected excitations as instruments
    when every record carries them (closed-loop data): [(condition, FrequencyResponse)]."""
    out = []
    for cond, rs in _groups(stack(records)):
        instruments = [excitation_name(k) for k in inputs]
        if not all(all(c in r for c in instruments) for r in rs):
            instruments = None
        out.append((cond, frequency_response(rs, inputs=list(inputs), outputs=list(outputs),
                                             instruments=instruments, **kwargs)))
    return out


def coherent_band(omega, coherence, coherence_min: float = COHERENCE_MIN) -> Tuple[float, float]:
    """The longest run of frequencies where the coherence is at least ``coherence_min``:
    (w_low, w_high) [rad/s]. ValueError where no two neighbouring frequencies reach it."""
    ok = np.isfinite(coherence) & (np.asarray(coherence) >= coherence_min)
    best, start = (0, -1, -1), None
    for k, good in enumerate(np.append(ok, False)):
        if good and start is None:
            start = k
        elif not good and start is not None:
            if k - start > best[0]:
                best = (k - start, start, k - 1)
            start = None
    if best[0] < 2:
        raise ValueError(f"no band with coherence >= {coherence_min:g} (highest "
                         f"{np.nanmax(coherence) if np.isfinite(coherence).any() else float('nan'):.3g}): "
                         "the data cannot determine this response")
    return float(omega[best[1]]), float(omega[best[2]])


def estimation_outputs(responses, inputs) -> List[str]:
    """The outputs to estimate for ``responses``: theirs, and each input's on-axis output
    (the estimate checks that every input it conditions on explains some output)."""
    outs = list(dict.fromkeys(o for o, _ in responses))
    return outs + [ON_AXIS[k] for k in inputs if k in ON_AXIS and ON_AXIS[k] not in outs]


def _select_responses(fr_groups, responses, coherence_min, n_points) -> List[_Response]:
    out = []
    for g, (cond, fr) in enumerate(fr_groups):
        for (o, i) in responses:
            jo, ji = fr.output_names.index(o), fr.input_names.index(i)
            coh = fr.coherence[jo, ji]
            try:
                w_lo, w_hi = coherent_band(fr.omega, coh, coherence_min)
            except ValueError as exc:
                raise ValueError(f"{o}/{i} at {_describe_condition(cond)}: {exc}") from None
            w = _cost.cost_frequencies(w_lo, w_hi, n_points)
            H, c = _cost.interpolate_response(fr.omega, fr.H[jo, ji], coh, w)
            eps = np.exp(np.interp(np.log(w), np.log(fr.omega), np.log(np.maximum(fr.random_error[jo, ji], 1e-12))))
            out.append(_Response(f"{o}/{i} @ {_describe_condition(cond)}", g, o, i, w, H, c, eps, fr.zoh))
    return out


def _linear_model(heli, tp, linearization: str):
    if linearization == "exact":
        return heli.linearize(tp)
    from ..linear import LinearModel, KINEMATIC_STATES

    A, B = _finite_difference_jacobian(heli, tp.x, tp.u)
    keep = [i for i, n in enumerate(heli.state_names) if n not in KINEMATIC_STATES]
    return LinearModel(A[np.ix_(keep, keep)], B[keep], [heli.state_names[i] for i in keep],
                       list(heli.input_names), tp, float(heli.params.mr_omega), list(heli.input_quantities),
                       heli.mixer_ratio)


def _finite_difference_jacobian(heli, x, u):
    """df/dx and df/du by central differences (the baseline the exact linearization is
    benchmarked against)."""
    def columns(v, f):
        out = np.empty((x.size, v.size))
        for j in range(v.size):
            h = 1e-6 * max(1.0, abs(v[j]))
            vp, vm = v.copy(), v.copy()
            vp[j] += h
            vm[j] -= h
            out[:, j] = (f(vp) - f(vm)) / (2 * h)
        return out
    return (columns(x, lambda xv: heli.derivatives(xv, u)), columns(u, lambda uv: heli.derivatives(x, uv)))


def _frequency_residuals(model: _Model, theta, responses: List[_Response], conditions: List[dict]):
    heli, delay = model.build(theta)
    model.evaluations += 1
    lins = {}
    r = []
    for resp in responses:
        if resp.group not in lins:
            tp = model.trim(heli, conditions[resp.group], resp.key)
            lins[resp.group] = _linear_model(heli, tp, model.linearization)
        # the sampled-data response when the estimate is of staircase inputs (aliasing included)
        Hm = model_response(lins[resp.group], resp.omega, [resp.output], [resp.input], hold=resp.hold)[0, 0]
        if delay:
            Hm = Hm * np.exp(-1j * resp.omega * delay)
        # scaled so that the sum of squares of a response's residuals is its J
        r.append(_cost.tischler_residuals(Hm, resp.H, resp.coherence) * math.sqrt(20.0 / resp.omega.size))
    return np.concatenate(r)


# --- time domain ----------------------------------------------------------------------
def _time_residuals(model: _Model, theta, records, conditions, outputs, deviations, scales):
    """The model's output deviations against the measured ``deviations`` (per record, per
    output), each over its record's ``scales``."""
    heli, delay = model.build(theta)
    model.evaluations += 1
    r = []
    for i, (rec, cond) in enumerate(zip(records, conditions)):
        tp = model.trim(heli, cond, f"records[{i}]")
        y = replay(heli, tp, rec, outputs, delay=delay)
        for j in range(len(outputs)):
            r.append((y[j] - deviations[i][j]) / scales[i][j])
    return np.concatenate(r) / math.sqrt(sum(rec.t.size for rec in records))


# --- the fit --------------------------------------------------------------------------
def fit(heli, records, free, *, domain: str = "frequency", bounds: Optional[dict] = None,
        responses: Optional[Sequence[Tuple[str, str]]] = None, inputs: Optional[Sequence[str]] = None,
        outputs: Optional[Sequence[str]] = None, f_min_hz: Optional[float] = None,
        f_max_hz: Optional[float] = None, coherence_min: float = COHERENCE_MIN, n_points: int = 20,
        linearization: str = "exact", max_evaluations: int = 400, base: Optional[str] = None,
        progress: Optional[bool] = None) -> FitResult:
    """Fit the free ``Parameters`` fields of ``heli`` to flight records.

    Parameters
    ----------
    heli : the model whose parameters start the fit (its options are kept).
    records : FlightRecords (``sweep_flight``, ``FlightRecord.from_csv``, ``read_log``), each
        with its trim condition in ``metadata["trim"]``.
    free : the names fitted: any real ``Parameters`` fields, and ``"input_delay"`` (a time
        delay on every input [s]); a list or a comma-separated string.
    domain : "frequency" (default: the records' frequency responses, conditioned on all the
        inputs, against the model's from its exact linearization at each record's trim, by
        Tischler's coherence-weighted cost on ``n_points`` log-spaced frequencies where the
        coherence is at least ``coherence_min``) or "time" (output error: the nonlinear model
        replays each record's input deviations from its own trim, against the measured
        output deviations; for short records such as doublets and 3211s, since an unstable
        airframe diverges over a long open-loop replay).
    bounds : {name: (low, high)}; by default each parameter's valid range cut to a factor
        of 5 around its value (the delay: 0 to 0.2 s).
    responses : frequency domain: the (output, input) pairs fitted; by default each
        excited input's on-axis response (theta0 -> w, theta1c -> p, theta1s -> q, theta0t -> r).
    inputs : the inputs the responses are conditioned on (default: the actuators the records'
        excitation channels excite, else all four). An actuator that the controller moves but
        that no record excites is then left out of the conditioning, which biases the estimate
        where it moves the outputs (low frequencies in closed loop): excite every axis.
    outputs : time domain: the outputs compared (default ``("p", "q", "r", "u", "v", "w")``).
    f_min_hz, f_max_hz : the band of the frequency responses.
    linearization : "exact" (the model's automatic-differentiation Jacobian) or
        "finite_difference" (central differences: the baseline of bench/bench_sysid.py).
    max_evaluations : of the model (each a trim and a linearization per condition).
    base : the preset name the fitted TOML starts from (default: the records' ``preset``).
    progress : a line on stderr per model evaluation with the cost (default: when stderr is
        a terminal).

    Returns
    -------
    FitResult
        With Cramer-Rao bounds from the Gauss-Newton information matrix at the optimum,
        scaled by the residual variance (sigma^2 (S^T S)^-1, S the residuals' sensitivities by
        central differences), insensitivities 1/sqrt(M_ii), correlations, J per response and
        the flags of Tischler & Remple's guidelines.
    """
    from scipy.optimize import least_squares

    records = stack(records)
    names = _free_names(heli, free)
    if domain not in ("frequency", "time"):
        raise ValueError(f"domain = {domain!r}: expected 'frequency' or 'time'")
    if linearization not in ("exact", "finite_difference"):
        raise ValueError(f"linearization = {linearization!r}: expected 'exact' or 'finite_difference'")
    lo, hi = _bounds(heli, names, bounds)
    x0 = np.array([0.0 if k == DELAY else float(heli.params[k]) for k in names])
    model = _Model(heli, names, x0, linearization)
    if DELAY in names:  # a delay starts at 0: scale it by its upper bound instead
        model.scale[names.index(DELAY)] = hi[names.index(DELAY)]
    th0, th_lo, th_hi = x0 / model.scale, lo / model.scale, hi / model.scale
    if inputs is None:  # the excited actuators, where the records say; else all four
        actuators = list(heli.input_names)[:4]
        excited = [k for k in actuators if any(np.any(r.channels.get(excitation_name(k), 0.0) != 0.0)
                                               for r in records)]
        inputs = excited or actuators
    inputs = list(inputs)

    if domain == "frequency":
        if responses is None:
            excited = [k for k in inputs if any(np.any(r.channels.get(excitation_name(k), 0.0) != 0.0)
                                                for r in records)]
            if not excited:
                raise ValueError("the records carry no excitation channel (excitation_<input>) that is not zero: "
                                 "give responses=[(output, input), ...]")
            responses = [(ON_AXIS[k], k) for k in excited if k in ON_AXIS]
        responses = [tuple(p) for p in responses]
        for o, i in responses:
            if i not in inputs:
                raise ValueError(f"responses: input {i!r} is not among the inputs {inputs}")
        fr_groups = frequency_responses(records, inputs, estimation_outputs(responses, inputs),
                                        f_min_hz=f_min_hz, f_max_hz=f_max_hz)
        conditions = [c for c, _ in fr_groups]
        resp = _select_responses(fr_groups, responses, coherence_min, n_points)

        def fun(theta):
            return _frequency_residuals(model, theta, resp, conditions)
    else:
        outputs = list(outputs or ("p", "q", "r", "u", "v", "w"))
        conditions = [_condition(r, i) for i, r in enumerate(records)]
        for i, rec in enumerate(records):
            missing = [k for k in list(outputs) + inputs if k not in rec]
            if missing:
                raise ValueError(f"records[{i}] has no channel {missing}; it has {list(rec.names)}")
            rec.check_uniform()
        scales = []
        # the measured deviations from the level before the excitation, once
        deviations = [[rec[o] - reference_level(rec, o) for o in outputs] for rec in records]
        for i, rec in enumerate(records):
            s = [float(np.std(d)) for d in deviations[i]]
            if not any(v > 0 for v in s):
                raise ValueError(f"records[{i}]: the outputs {outputs} do not move: no excitation to fit")
            if not any(np.ptp(rec[k]) > 0 for k in inputs):
                raise ValueError(f"records[{i}]: the inputs {inputs} do not move: no excitation to fit")
            scales.append([v if v > 0 else 1.0 for v in s])

        def fun(theta):
            return _time_residuals(model, theta, records, conditions, outputs, deviations, scales)

    try:
        r0 = fun(th0)
    except FitError as exc:
        raise ValueError(f"the initial parameters: {exc}") from None
    if not np.all(np.isfinite(r0)):
        raise FitError("the residuals at the initial parameters are not finite")
    penalty = 10.0 * float(np.abs(r0).max() + 1.0)

    import sys

    show = sys.stderr.isatty() if progress is None else bool(progress)

    def safe(theta):  # a trim or a replay that fails is a step the trust region rejects
        try:
            r = fun(theta)
        except (FitError, SolverError, ValueError):  # ValueError: a parameter set the model refuses
            return np.full_like(r0, penalty)
        r = np.where(np.isfinite(r), r, penalty)
        if show:
            sys.stderr.write(f"\rfit: evaluation {model.evaluations}, cost {float(r @ r):.6g}   ")
            sys.stderr.flush()
        return r

    sol = least_squares(safe, th0, bounds=(th_lo, th_hi), method="trf", x_scale=1.0, diff_step=1e-4,
                        max_nfev=max_evaluations, xtol=1e-10, ftol=1e-10, gtol=1e-10)
    if show:
        sys.stderr.write("\n")
    theta = sol.x
    # The sensitivities at the optimum by central differences (more accurate than the
    # optimizer's forward ones), for the information matrix.
    S = _central_jacobian(safe, theta, th_lo, th_hi)
    r = safe(theta)
    scale = model.scale
    StS_inv = _inverse(S.T @ S)
    if domain == "frequency":
        # The residuals' own noise: each point's estimate has the normalized random error eps
        # (the frequency response's), so its magnitude in dB has the standard deviation
        # 8.686 eps and its phase in degrees 57.3 eps, times the cost's weights. The
        # covariance of the weighted least-squares estimate is the sandwich
        # (S^T S)^-1 S^T Sigma S (S^T S)^-1 (Sigma that noise's variances): the estimates'
        # scatter over repeated flights, whatever the weights (the coherence weights of the
        # cost are not the inverse variances).
        # Where a response's residuals exceed what its random error explains (model-structure
        # error, errors correlated between neighbouring frequencies, estimation bias), its
        # noise is scaled up by its reduced chi-square (the Birge ratio, response by
        # response, with the degrees of freedom shared out): never below the random error.
        sig = []
        dof_share = 1.0 - len(names) / max(r.size, len(names) + 1)
        for x, part in zip(resp, np.split(r, np.cumsum([2 * y.omega.size for y in resp])[:-1])):
            sd = _residual_sd(x)
            chi2 = float(np.sum((part / sd) ** 2)) / max(part.size * dof_share, 1.0)
            sig.append(sd * math.sqrt(max(1.0, chi2) * _correlation_factor(part / sd)))
        sig = np.concatenate(sig)
        SS = S * sig[:, None]
        cov = StS_inv @ (SS.T @ SS) @ StS_inv
        # The points' errors are correlated along frequency (neighbouring frequencies share
        # spectral lines of every window), which the sandwich's independent points do not
        # see: each bound is at least the classical one from the pooled residual variance,
        # sigma^2 (S^T S)^-1, which does (measured on repeated flights: the sandwich alone
        # covered the truth half the time for the noisiest axis, this 95 %).
        pooled = float(r @ r) / max(r.size - len(names), 1) * np.diag(StS_inv)
        # and at least the Cramer-Rao bound of the noise itself, (S^T Sigma^-1 S)^-1, which
        # also gives a parameter the responses do not depend on (a zero column of S) the
        # enormous variance it has, where the sandwich would give it none
        Sw = S / sig[:, None]
        info = Sw.T @ Sw
        var = np.maximum(np.maximum(np.diag(cov), pooled), np.diag(_inverse(info)))
        d0 = np.sqrt(np.maximum(np.diag(cov), 1e-300))
        with np.errstate(over="ignore", invalid="ignore"):
            cor = np.clip(cov / np.outer(d0, d0), -1.0, 1.0)
        cov = cor * np.sqrt(np.outer(var, var))
        insens = 1.0 / np.sqrt(np.maximum(np.sum((S / sig[:, None]) ** 2, axis=0), 1e-300)) * scale
    else:
        # Output error with the residual variance estimated from the fit (one per output after
        # the scaling by each output's spread): sigma^2 (S^T S)^-1.
        sigma2 = float(r @ r) / max(r.size - len(names), 1)
        cov = sigma2 * StS_inv
        insens = np.sqrt(sigma2 / np.maximum(np.sum(S ** 2, axis=0), 1e-300)) * scale
    cov = cov * np.outer(scale, scale)
    sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    d = np.sqrt(np.maximum(np.diag(cov), 1e-300))
    corr = np.clip(cov / np.outer(d, d), -1.0, 1.0)
    est = model.values(theta)
    init = dict(zip(names, map(float, x0)))
    cr = dict(zip(names, map(float, sd)))
    crp = {k: 100.0 * cr[k] / abs(est[k]) if est[k] != 0 else float("inf") for k in names}
    inp = {k: 100.0 * float(v) / abs(est[k]) if est[k] != 0 else float("inf") for k, v in zip(names, insens)}
    flags = []
    for i, k in enumerate(names):
        if not crp[k] <= CR_LIMIT_PERCENT:  # (nan: not determined either)
            flags.append(f"{k}: Cramer-Rao bound {crp[k]:.1f} % of the estimate (over {CR_LIMIT_PERCENT:g} %)")
        if not inp[k] <= INSENSITIVITY_LIMIT_PERCENT:
            flags.append(f"{k}: insensitivity {inp[k]:.1f} % (over {INSENSITIVITY_LIMIT_PERCENT:g} %): "
                         "the responses hardly depend on it")
        for j in range(len(names)):
            if j != i and abs(corr[i, j]) > CORRELATION_LIMIT:
                flags.append(f"{k}: correlated with {names[j]} ({corr[i, j]:+.2f}, over {CORRELATION_LIMIT:g})")
    fitted, _ = model.build(theta)
    if domain == "frequency":
        J = {}
        for resp_, part in zip(resp, np.split(r, np.cumsum([2 * x.omega.size for x in resp])[:-1])):
            J[resp_.key] = float(part @ part)
    else:
        J = {}
        y_all = np.split(r * math.sqrt(sum(rec.t.size for rec in records)),
                         np.cumsum([rec.t.size for rec in records for _ in outputs])[:-1])
        k = 0
        for i, rec in enumerate(records):
            for o in outputs:
                J[f"{o} (records[{i}])"] = float(np.sqrt(np.mean(y_all[k] ** 2)))
                k += 1
    units = {k: ("s" if k == DELAY else heli.params.units.get(k, "")) for k in names}
    if base is None:
        base = next((r.metadata.get("preset") for r in records if isinstance(r.metadata.get("preset"), str)), None)
    return FitResult(names=names, estimates=est, initial=init, cr_bound=cr, cr_percent=crp,
                     insensitivity_percent=inp, correlation=corr, J=J, flags=flags, heli=fitted, domain=domain,
                     success=bool(sol.success), message=str(sol.message), nfev=int(model.evaluations), base=base,
                     units=units, responses=list(responses) if domain == "frequency" else [], inputs=inputs)


def _inverse(M: np.ndarray) -> np.ndarray:
    """The inverse of a symmetric positive semi-definite matrix, with the directions it does
    not determine (eigenvalues below 1e-14 of the largest) given an enormous variance rather
    than none (a pseudo-inverse would call an undetermined parameter exact)."""
    w, V = np.linalg.eigh(0.5 * (M + M.T))
    floor = 1e-14 * max(float(w.max()), 1e-300)
    return (V / np.maximum(w, floor)) @ V.T


def _correlation_factor(z: np.ndarray) -> float:
    """(1 + rho) / (1 - rho), rho the lag-one correlation along frequency of a response's
    normalized residuals (its magnitudes, then its phases, each a sequence): the factor by
    which errors that are correlated between neighbouring frequencies (as a first-order
    autoregression) raise the variance of what is fitted to them, n / n_eff. Clipped to
    rho in [0, 0.9]."""
    halves = np.split(np.asarray(z, dtype=float), 2)
    num = sum(float(np.dot(h[1:], h[:-1])) for h in halves)
    den = sum(float(np.dot(h, h)) for h in halves)
    rho = min(max(num / den if den > 0 else 0.0, 0.0), 0.9)
    return (1.0 + rho) / (1.0 - rho)


def _residual_sd(resp: "_Response") -> np.ndarray:
    """The standard deviation of each residual of a response (tischler_residuals' order:
    magnitudes, then phases), from the estimate's normalized random error."""
    f = math.sqrt(20.0 / resp.omega.size)
    sw = np.sqrt(_cost.coherence_weight(resp.coherence)) * f
    return np.concatenate([sw * (20.0 / math.log(10.0)) * resp.error,
                           sw * math.sqrt(_cost.PHASE_WEIGHT) * math.degrees(1.0) * resp.error])


def _central_jacobian(fun, theta, lo, hi, rel: float = 1e-4) -> np.ndarray:
    """The Jacobian of fun at theta by central differences (one-sided at a bound)."""
    f0 = fun(theta)
    S = np.empty((f0.size, theta.size))
    for j in range(theta.size):
        h = rel * max(1.0, abs(theta[j]))
        tp, tm = theta.copy(), theta.copy()
        tp[j] = min(theta[j] + h, hi[j])
        tm[j] = max(theta[j] - h, lo[j])
        S[:, j] = (fun(tp) - fun(tm)) / (tp[j] - tm[j])
    return S


def verify(heli, record: FlightRecord, outputs: Sequence[str] = ("p", "q", "r", "u", "v", "w")) -> Dict[str, dict]:
    """Time-domain verification on a flight not used in the fit (a doublet, a 3211): the
    model replays the record's input deviations from its own trim at the record's condition;
    for each output, the Theil inequality coefficient
    TIC = RMS(y_model - y) / (RMS(y_model) + RMS(y)) (0 perfect, 1 no agreement; under about
    0.25-0.3 is a good match) and the RMS error, of the deviations from the level before the excitation."""
    if not isinstance(record, FlightRecord):
        raise ValueError(f"record must be a FlightRecord, got {type(record).__name__}")
    outputs = list(outputs)
    missing = [k for k in outputs if k not in record]
    if missing:
        raise ValueError(f"the record has no channel {missing}; it has {list(record.names)}")
    cond = _condition(record, 0)
    try:
        tp = heli.trim(**cond)
    except TrimError as exc:
        raise ValueError(f"verify: no trim of the model at the record's condition {cond}: {exc}") from None
    y = replay(heli, tp, record, outputs)
    out = {}
    for j, o in enumerate(outputs):
        meas = record[o] - reference_level(record, o)
        err = y[j] - meas
        rms = float(np.sqrt(np.mean(err ** 2)))
        den = float(np.sqrt(np.mean(y[j] ** 2)) + np.sqrt(np.mean(meas ** 2)))
        out[o] = {"theil": rms / den if den > 0 else float("nan"), "rms": rms}
    return out
