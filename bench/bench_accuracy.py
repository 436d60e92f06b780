"""Benchmark: accuracy per cost of the integrators, per state group, on the reference cases.

Cases (the default ``simmodheli.Helicopter()``: xtreme preset, 22 states):

* ``paper``: the paper's 12 s closed-loop manoeuvre (trim at 2 m/s, ``control.design_lq``
  at 50 Hz, ``maneuvers.paper_maneuver()``), in C++ (``control.simulate_closed_loop``);
* ``gusty``: the same with MIL-HDBK-1797 low-altitude Dryden turbulence (5 m/s at 20 ft,
  10 m up, seed 1), continuous (linear between the exact samples, the default): its cost
  against ``paper``'s at the same configuration (target <= 2x); ``gusty-hold`` (not run
  by default) holds each sample's wind instead, as the closed loop did before;
* ``doublet``: open loop from the hover trim, theta1c +0.5 deg over [0.5, 1.0) s and
  -0.5 deg over [1.0, 1.5) s, held at 50 Hz (zero-order hold), 3 s;
* far from the point of the first Jacobian (not run by default; ``--cases far`` runs them
  all): ``sweep`` (the gain-scheduled LQ from hover to 14 m/s and back), ``skids`` (the
  take-off and landing on the skids, ``ground=True``), ``collective-step`` (a 1.5 deg
  collective step with the governed rotor speed, open loop), ``throttle-cut`` and
  ``collective-dump`` (the X-Cell cases of bench_fast_relinearization.py, open loop).

The configurations ``aetd-*`` are candidates of the error-controlled ETDRK4
(``adaptive_etdrk4``) at other tolerances, on the "fast" preset's step bound; the targets
at the end are checked on ``--candidate`` (default ``balanced``, the default preset).

Each is run with every configuration of ``CONFIGS``: the accuracy presets as they are now
(``accuracy=...``) and, under ``today-*``, the presets as they were before this benchmark
was written (BDF up to order 5, no stability-limit detection; spelled out here so that the
comparison stays honest whatever the presets become), and compared, at the 50 Hz samples,
with a reference run at rtol 1e-10 (atol 1e-12, CVODE BDF restarted at every sample). Per
state group it prints the largest error and that error over the group's true peak
excursion (the largest |x_ref(t) - x_ref(0)| in the group), and the speed as a real-time
ratio (simulated time / best wall time of ``--repeat`` interleaved runs; the doublet's
includes the Python loop over ``Simulator.step``).

The physical floor: the right-hand side's cost (measured here over many columns in one
C++ call) times the evaluations that resolving the fastest lightly damped mode (the bar's
and the advancing flap's, about 51 Hz, from the linear model) needs: 2 per period
(Nyquist), and the classical fourth-order Runge-Kutta method at its stability limit on
the imaginary axis (|h omega| <= 2.83, 4 evaluations a step).

    python bench/bench_accuracy.py [--repeat 3] [--cases paper,gusty,doublet] [--configs a,b]
"""
from __future__ import annotations

import argparse
import math
import sys

import numpy as np

import simmodheli
from simmodheli import control, maneuvers, wind
from simmodheli._accuracy_groups import GROUPS
from simmodheli.control import closed_loop
import time



def best_times(fn, repeat):
    """(best wall time, best CPU time of this process, last result) over repeat calls."""
    wall = cpu = float("inf")
    out = None
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        wall = min(wall, time.perf_counter() - w0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu, out

T_SAMPLE = 0.02
DOUBLET_DEG = 0.5

#: The presets before this benchmark (rtol, atol scale, rotor-rate atol, policy), as
#: control.ACCURACY_PRESETS had them; BDF up to order 5, no stability-limit detection.
TODAY = {
    "fast": (1e-4, 1.0, 1e-2, "continue"),
    "balanced": (1e-4, 0.1, None, "continue"),
    "accurate": (1e-7, None, None, "restart"),
}


def today_options(names, preset):
    rtol, scale, rate, policy = TODAY[preset]
    atol = 1e-9 if scale is None else control.closed_loop_atol(names, scale, rate)
    return dict(rtol=rtol, atol=atol, on_input_change=policy, method="bdf", max_order=5,
                stability_limit_detection=False)


def bdf2_fast_options(names):
    """The "fast" preset before the fixed-step RK4 (CVODE BDF capped at order 2, rtol 3e-4,
    closed_loop_atol x 2, rotor and bar rates 3e-2, rotor and bar angles 2e-6 rad), spelled
    out: the cheapest in calm air, where the held command hardly moves."""
    atol = np.array(control.closed_loop_atol(names, 2.0, 3e-2))
    for i, s in enumerate(names):
        if s.startswith("beta") and not s.endswith("_dot"):
            atol[i] = 2e-6
    return dict(rtol=3e-4, atol=atol, on_input_change="continue", method="bdf", max_order=2)


def explicit(names, rtol, scale=None, rate=None, policy="continue", method="bdf", **kw):
    """A configuration spelled out: rtol, the per-state atol of closed_loop_atol(names, scale,
    rate) (or, with rate="flat", the scalar atol scale), the input-change policy and the
    integrator keywords (method, max_order, stability_limit_detection)."""
    if isinstance(scale, float) and rate == "flat":
        atol = scale
    else:
        atol = control.closed_loop_atol(names, 1.0 if scale is None else scale, rate)
    return dict(rtol=rtol, atol=atol, on_input_change=policy, method=method, **kw)


#: Configurations explored with --explore (name -> explicit(...) arguments after names):
#: what the presets were chosen against (docs/integrators.md).
EXPLORE = {
    # CVODE BDF at the former fast and balanced tolerances: stability-limit detection, order caps.
    "bdf-fast-sld": dict(rtol=1e-4, scale=1.0, rate=1e-2, stability_limit_detection=True),
    "bdf-fast-q2": dict(rtol=1e-4, scale=1.0, rate=1e-2, max_order=2),
    "bdf-fast-q3": dict(rtol=1e-4, scale=1.0, rate=1e-2, max_order=3),
    "bdf-bal-sld": dict(rtol=1e-4, scale=0.1, stability_limit_detection=True),
    "bdf-bal-q2": dict(rtol=1e-4, scale=0.1, max_order=2),
    "bdf-bal-q3": dict(rtol=1e-4, scale=0.1, max_order=3),
    "adams": dict(rtol=1e-4, scale=1.0, method="adams"),
}
for _table in ("bogacki_shampine_4_2_3", "ark324l2sa_erk_4_2_3", "zonneveld_5_3_4", "ark436l2sa_erk_6_3_4",
               "cash_karp_6_4_5", "dormand_prince_7_4_5", "verner_8_5_6", "fehlberg_13_7_8"):
    _short = _table.split("_")[0]
    EXPLORE[f"{_short}-1e-3"] = dict(rtol=1e-3, scale=1.0, method=_table)   # loose: stability-bound
    EXPLORE[f"{_short}-1e-5"] = dict(rtol=1e-5, scale=0.1, method=_table)   # the balanced tolerances
    EXPLORE[f"{_short}-1e-8"] = dict(rtol=1e-8, scale=1e-10, rate="flat", method=_table)  # tight


def groups(names):
    """State groups: (label, indices, unit scale for printing, unit)."""
    by = {g: tuple(s for s in states if s in names) for g, states in GROUPS.items()}
    unit = {"body velocity": (1.0, "m/s"), "position": (1.0, "m")}
    out = []
    for label, states in by.items():
        if not states:
            continue
        k, u = unit.get(label, (180.0 / math.pi, "deg/s" if "rates" in label else "deg"))
        out.append((label, [names.index(s) for s in states], k, u))
    return out


class Case:
    """A reference case: run(config) -> (t, x (n, m), commands (4, m) or None, stats)."""

    def __init__(self, name, heli, duration):
        self.name, self.heli, self.duration = name, heli, duration


class ClosedLoopCase(Case):
    """The paper's manoeuvre, or (man, ctl, x0, u0 given) another closed-loop run."""

    def __init__(self, name, heli, gusts=None, wind_interpolation=None, man=None, ctl=None, x0=None, u0=None,
                 tp=None):
        man = man or maneuvers.paper_maneuver()
        super().__init__(name, heli, 12.0 if man.name == maneuvers.paper_maneuver().name else man.t_final)
        self.tp = tp or heli.trim(speed=2.0)
        self.ctl = ctl or control.design_lq(heli, self.tp)
        self.man = man
        self.x0 = self.tp.x if x0 is None else x0
        self.u0 = self.tp.u if u0 is None else u0
        self.gusts = gusts
        self.wind_interpolation = wind_interpolation

    def run(self, **kw):
        extra = dict(wind=self.gusts, seed=1) if self.gusts is not None else {}
        if self.gusts is not None and self.wind_interpolation is not None:  # None: simulate_closed_loop's default
            extra["wind_interpolation"] = self.wind_interpolation
        r = control.simulate_closed_loop(self.heli, self.ctl, self.man, self.duration, x0=self.x0, u0=self.u0,
                                         max_steps=10 ** 6, **extra, **kw)
        if not r.success:
            raise RuntimeError(f"{self.name}: {r.message}")
        return r.t, r.x, r.u, r.stats

    def reference(self):
        return self.run(rtol=1e-10, atol=1e-12, on_input_change="restart", method="bdf", max_order=5)

    def preset(self, p):
        return self.run(accuracy=p)

    def today(self, p):
        return self.run(**today_options(list(self.heli.state_names), p))

    def explicit(self, kw):
        return self.run(**explicit(list(self.heli.state_names), **kw))


class SampledCase(Case):
    """Open loop: the inputs U[:, k] held over the k-th 50 Hz sample from x0."""

    def __init__(self, name, heli, x0, U, tp=None):
        super().__init__(name, heli, U.shape[1] * T_SAMPLE)
        self.x0, self.U, self.tp = np.asarray(x0, dtype=float), U, tp

    def run(self, **kw):
        sim = simmodheli.Simulator(self.heli, self.x0, max_steps=10 ** 6, **kw)
        X = np.empty((self.heli.n_states, self.U.shape[1] + 1))
        X[:, 0] = sim.x
        for k in range(self.U.shape[1]):
            X[:, k + 1] = sim.step(self.U[:, k], (k + 1) * T_SAMPLE - sim.t)
        return np.arange(X.shape[1]) * T_SAMPLE, X, None, sim.stats

    def reference(self):
        return self.run(rtol=1e-10, atol=1e-12, on_input_change="restart", method="bdf", max_order=5)

    def preset(self, p):
        return self.run(accuracy=p)

    def today(self, p):
        return self.run(**today_options(list(self.heli.state_names), p))

    def explicit(self, kw):
        return self.run(**explicit(list(self.heli.state_names), **kw))


def doublet_case(heli):
    """theta1c +-0.5 deg from the hover trim over [0.5, 1.0) and [1.0, 1.5) s, 3 s."""
    tp = heli.trim(speed=0.0)
    n = int(round(3.0 / T_SAMPLE))
    t = np.arange(n) * T_SAMPLE
    d = np.where((t >= 0.5 - 1e-9) & (t < 1.0 - 1e-9), 1.0, 0.0) - np.where((t >= 1.0 - 1e-9) & (t < 1.5 - 1e-9), 1.0, 0.0)
    U = np.repeat(np.asarray(tp.u, dtype=float)[:, None], n, axis=1)
    U[1] += math.radians(DOUBLET_DEG) * d
    return SampledCase("doublet", heli, tp.x, U, tp)


def collective_step_case():
    """Governed rotor speed (the default airframe): collective +1.5 deg at 0.5 s from hover, 3 s."""
    heli = simmodheli.Helicopter(rotor_speed="governed")
    tp = heli.trim(speed=0.0)
    n = int(round(3.0 / T_SAMPLE))
    U = np.repeat(np.asarray(tp.u, dtype=float)[:, None], n, axis=1)
    U[0, int(round(0.5 / T_SAMPLE)):] += math.radians(1.5)
    return SampledCase("collective-step", heli, tp.x, U, tp)


def rotor_moves_case(name):
    """The X-Cell throttle cut (collective to -2 deg in 0.5 s) or the collective dump to near-zero
    thrust at constant speed, 2 s (bench_fast_relinearization.py's cases)."""
    import bench_fast_relinearization as bfr
    heli, x0, U = bfr.case(name)
    return SampledCase(name, heli, x0, U, heli.trim(altitude=100.0))


def sweep_case():
    """The gain-scheduled LQ (designs at 0, 2, ..., 14 m/s) from hover to 14 m/s at 1 m/s^2 and back."""
    heli = simmodheli.Helicopter()
    sched = control.design_scheduled(heli, np.arange(0.0, 14.01, 2.0), reference_feedforward=True)
    tp = heli.trim(speed=0.0)
    return ClosedLoopCase("sweep", heli, man=maneuvers.speed_sweep(top_speed=14.0, acceleration=1.0, t_hold=2.0),
                          ctl=sched, tp=tp)


def skids_case():
    """On the skids (ground=True, the X-Treme's gear_z 0.01) settled 2 s with the collective 1 deg below the
    hover's, then the LQ designed at a 2 m hover flies the take-off and the landing (tests/python/test_ground.py)."""
    params = simmodheli.load_preset("xtreme")
    heli = simmodheli.Helicopter(params, ground=True)
    hover = heli.trim(altitude=2.0)
    u0 = hover.u.copy()
    u0[0] -= math.radians(1.0)
    x = hover.x.copy()
    x[heli.state_index("z")] += -heli.component_loads(x, hover.u)["gear_penetration"] - 0.005
    x0 = simmodheli.simulate(heli, x, 2.0, u0, t_eval=[0.0, 2.0]).x[:, -1]
    tp = heli.trim(altitude=-x0[heli.state_index("z")] + 2.0)
    man = maneuvers.takeoff_and_landing(height=2.0, press=0.1)
    return ClosedLoopCase("skids", heli, man=man, ctl=control.design_lq(heli, tp), x0=x0, u0=u0, tp=tp)


#: The candidate configurations of the error-controlled ETDRK4 (adaptive_etdrk4): rtol and the
#: closed_loop_atol scale, on the "fast" preset's step bound and relinearization rule.
AETD = {"aetd-1e-2": (1e-2, 10.0), "aetd-3e-3": (3e-3, 3.0), "aetd-2e-3": (2e-3, 2.0), "aetd-1e-3": (1e-3, 1.0),
        "aetd-3e-4": (3e-4, 1.0), "aetd-1e-4": (1e-4, 1.0), "aetd-1e-4s": (1e-4, 0.3)}


def configs(explore=False):
    """name -> callable(case) -> run output."""
    out = {}
    for p in TODAY:
        out[f"today-{p}"] = (lambda p: lambda c: c.today(p))(p)
    out["bdf2-fast"] = lambda c: c.run(**bdf2_fast_options(list(c.heli.state_names)))
    # The "fast" preset before ETDRK4: the classical RK4, 5 fixed steps a 50 Hz sample.
    out["rk4-fast"] = lambda c: c.run(accuracy="fast", method="rk4", max_step=0.7 / c.heli.params["mr_omega"])
    # The "balanced" preset before adaptive_etdrk4: ARKODE's ARK4(3)6L explicit table, rtol 1e-5, atol x 0.1.
    out["erk-balanced"] = lambda c: c.run(accuracy="accurate", method="ark436l2sa_erk_6_3_4", rtol=1e-5,
                                          atol=control.closed_loop_atol(list(c.heli.state_names), 0.1))
    for p in control.ACCURACY_PRESETS:
        out[p] = (lambda p: lambda c: c.preset(p))(p)
    for k, (rtol, scale) in AETD.items():
        out[k] = (lambda rtol, scale: lambda c: c.run(
            accuracy="fast", method="adaptive_etdrk4", rtol=rtol,
            atol=control.closed_loop_atol(list(c.heli.state_names), scale)))(rtol, scale)
    if explore:
        for k, kw in EXPLORE.items():
            out[k] = (lambda kw: lambda c: c.explicit(kw))(kw)
    return out


def group_errors(case, ref, run):
    """Per group: (max error, error / peak excursion, peak excursion); commands last (or None)."""
    names = list(case.heli.state_names)
    _, xr, ur, _ = ref
    _, x, u, _ = run
    rows = []
    for label, idx, k, unit in groups(names):
        err = float(np.max(np.abs(x[idx] - xr[idx])))
        peak = float(np.max(np.abs(xr[idx] - xr[idx, :1])))
        rows.append((label, err * k, err / peak if peak > 0 else float("nan"), peak * k, unit))
    if ur is not None:
        err = float(np.max(np.abs(u - ur)))
        peak = float(np.max(np.abs(ur - ur[:, :1])))
        rows.append(("commands", math.degrees(err), err / peak, math.degrees(peak), "deg"))
    return rows


def rhs_cost(heli, x, u, m=20000):
    """Seconds per right-hand-side evaluation, over m columns in one C++ call."""
    X = np.repeat(np.asarray(x, dtype=float)[:, None], m, axis=1)
    X += 1e-6 * np.random.default_rng(0).standard_normal(X.shape)  # not one cached point
    U = np.repeat(np.asarray(u, dtype=float)[:, None], m, axis=1)
    _, t, _ = best_times(lambda: heli.core.derivatives_columns(X, U), 5)  # CPU time: robust to other load
    return t / m


def fastest_mode(heli, tp):
    """(frequency [Hz], eigenvalue) of the lightly damped mode of largest imaginary part."""
    A, _ = heli.jacobian(tp.x, tp.u)
    lam = np.linalg.eigvals(A)
    lam = lam[np.imag(lam) > 0]
    k = int(np.argmax(np.imag(lam)))
    return float(np.imag(lam[k]) / (2 * math.pi)), lam[k]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="timed repetitions of each run, best taken (default 3)")
    ap.add_argument("--cases", default="paper,gusty,doublet", help="comma-separated cases (default all)")
    ap.add_argument("--configs", default="", help="comma-separated configurations (default all)")
    ap.add_argument("--explore", action="store_true", help="also the configurations of EXPLORE")
    ap.add_argument("--candidate", default="balanced", help="the configuration the targets of the default are "
                    "checked on (default balanced)")
    args = ap.parse_args(argv)

    heli = simmodheli.Helicopter()
    gust = wind.DrydenTurbulence.low_altitude(airspeed=2.0, altitude=10.0, wind_20ft=5.0)
    all_cases = {"paper": lambda: ClosedLoopCase("paper", heli),
                 "gusty": lambda: ClosedLoopCase("gusty", heli, gust, wind_interpolation=None),
                 **{f"gusty-{w}": (lambda w=w: ClosedLoopCase(f"gusty-{w}", heli, gust, wind_interpolation=w))
                    for w in closed_loop.WIND_INTERPOLATION},
                 "doublet": lambda: doublet_case(heli),
                 "collective-step": collective_step_case,
                 "throttle-cut": lambda: rotor_moves_case("throttle-cut"),
                 "collective-dump": lambda: rotor_moves_case("collective-dump"),
                 "sweep": sweep_case, "skids": skids_case}
    cfgs = configs(args.explore)
    import fnmatch
    chosen = [k for pat in args.configs.split(",") if pat for k in cfgs if fnmatch.fnmatch(k, pat)] or list(cfgs)
    if args.configs and not chosen:
        ap.error(f"no configuration matches {args.configs!r}; known: {', '.join(cfgs)}")
    print(f"model: {heli!r}, xtreme preset; reference: rtol 1e-10, atol 1e-12, restart at every sample; "
          f"best of {args.repeat}")

    speed, steps, errs = {}, {}, {}
    cases = args.cases.replace("far", ",".join(FAR_CASES)).split(",")
    for cname in cases:
        case = all_cases[cname]()
        ref = case.reference()
        # The reference's own error: against ARKODE's Fehlberg 8(7) at rtol 1e-12.
        tight = case.run(rtol=1e-12, atol=1e-14, on_input_change="continue", method="fehlberg_13_7_8")
        ref_err = max(r for _, _, r, _, _ in group_errors(case, tight, ref))
        freq, lam = fastest_mode(case.heli, case.tp)
        c_rhs = rhs_cost(case.heli, case.tp.x, case.tp.u)
        nyq = 2.0 * freq * case.duration
        rk4 = 4.0 * (2 * math.pi * freq) * case.duration / 2.83
        print()
        print(f"=== {cname}: {case.duration:g} s; fastest lightly damped mode {freq:.1f} Hz "
              f"({lam.real:.1f} {lam.imag:+.1f}j rad/s); rhs {1e6 * c_rhs:.2f} us")
        print(f"    physical floor: {nyq:.0f} evaluations (2 per period) x rhs = {1e3 * nyq * c_rhs:.2f} ms "
              f"({case.duration / (nyq * c_rhs):.0f}x real time); RK4 at its stability limit: {rk4:.0f} "
              f"evaluations, {1e3 * rk4 * c_rhs:.2f} ms ({case.duration / (rk4 * c_rhs):.0f}x)")
        print(f"    the reference's own largest error / peak (against Fehlberg 8(7) at rtol 1e-12): {ref_err:.1e}")
        best = {k: float("inf") for k in chosen}
        best_cpu = dict(best)
        outs = {}
        failed = {}
        for _ in range(args.repeat):  # interleaved, so that a change of load affects all alike
            for k in chosen:
                if k in failed:
                    continue
                try:
                    t, c, outs[k] = best_times(lambda: cfgs[k](case), 1)
                except Exception as e:  # a configuration the case defeats: say so, go on
                    failed[k] = str(e).splitlines()[0][:150]
                    continue
                best[k] = min(best[k], t)
                best_cpu[k] = min(best_cpu[k], c)
        glabels = [g[0] for g in group_errors(case, ref, ref)]
        head = (f"{'config':20s} {'x RT':>6s} {'cpu':>6s} {'/bal':>5s} {'floor':>6s} {'steps':>6s} {'rhs':>6s} | "
                + " ".join(f"{g:>16s}" for g in glabels))
        print(head)
        print(f"{'':20s} {'':>6s} {'':>6s} {'':>5s} {'':>6s} {'':>6s} {'':>6s} | " + " ".join(
            f"{'peak ' + format(p, '.3g') + ' ' + u:>16s}" for _, _, _, p, u in group_errors(case, ref, ref)))
        for k in chosen:
            if k in failed:
                print(f"{k:20s} failed: {failed[k]}")
                continue
            rows = group_errors(case, ref, outs[k])
            errs[(cname, k)] = {label: r for label, _, r, _, _ in rows}
            st = outs[k][3]
            rt = case.duration / best[k]
            speed[(cname, k)] = case.duration / best_cpu[k]
            steps[(cname, k)] = st["steps"]
            base = best_cpu.get("today-balanced", float("nan"))
            print(f"{k:20s} {rt:6.0f} {case.duration / best_cpu[k]:6.0f} {base / best_cpu[k]:5.2f} "
                  f"{best_cpu[k] / (nyq * c_rhs):6.1f} {st['steps']:6d} {st['rhs_evals']:6d} | "
                  + " ".join(f"{e:8.1e} {100 * r:6.2g}%" for _, e, r, _, _ in rows))
        print("  each group: max |x - x_ref| over the samples [unit of its peak] and that over the group's peak "
              "excursion |x_ref - x_ref(0)|; x RT = simulated time / wall time (cpu: / this process's CPU time); "
              "/bal = speed (CPU) over today-balanced's in this run; floor = CPU time over the physical floor's; "
              "rhs = evaluations by the integrator")
    gusty_cases = [c for c in cases if c.startswith("gusty")]
    if gusty_cases and "paper" in cases:
        print()
        print("cost of the gusts (the gusty case over paper's at the same configuration, same run; target <= 2): "
              "CPU time, and steps in ()")
        for gusty in gusty_cases:
            print(f"  {gusty:14s} " + ", ".join(
                f"{k} {speed[('paper', k)] / speed[(gusty, k)]:.2f} ({steps[(gusty, k)] / steps[('paper', k)]:.2f})"
                for k in chosen if (gusty, k) in speed and ("paper", k) in speed))
    verdicts = targets(speed, errs, args.candidate)
    if verdicts:
        print()
        print("targets:")
        for line in verdicts:
            print("  " + line)
    return 0


#: The cases where the helicopter flies far from the point of the first Jacobian.
FAR_CASES = ("sweep", "skids", "collective-step", "throttle-cut", "collective-dump")


def targets(speed, errs, candidate="balanced"):
    """The targets that this run measured, each with its figure and met / NOT met: the
    error-controlled default (``candidate``) at 3000x real time or more on the paper manoeuvre
    calm and gusty and on the doublet, every group within 5 % of its excursion there and far
    from the first Jacobian (FAR_CASES), gusts at most 1.3x the calm cost; then fast and accurate."""
    out = []

    def say(ok, text):
        out.append(f"{'met' if ok else 'NOT met'}: {text}")

    for case in ("paper", "gusty", "doublet"):
        if (case, candidate) in speed:
            say(speed[(case, candidate)] >= 3000, f"{candidate} at {speed[(case, candidate)]:.0f}x real time on "
                f"{case} (>= 3000x{'; the Python loop over Simulator.step included' if case == 'doublet' else ''})")
    for case in ("paper", "gusty", "doublet") + FAR_CASES:
        if (case, candidate) in errs:
            g, r = max(errs[(case, candidate)].items(), key=lambda kv: kv[1])
            say(r <= 0.05, f"{candidate} on {case}: the largest group error {100 * r:.2g} % of its excursion "
                f"({g}; <= 5 %)")
    if ("paper", candidate) in speed and ("gusty", candidate) in speed:
        ratio = speed[("paper", candidate)] / speed[("gusty", candidate)]
        say(ratio <= 1.3, f"{candidate}: gusts cost {ratio:.2f}x the calm run (<= 1.3x)")
    if ("paper", "fast") in speed:
        say(speed[("paper", "fast")] >= 2500, f"fast at {speed[('paper', 'fast')]:.0f}x real time on the paper "
            "manoeuvre (>= 2500x)")
    if ("doublet", "fast") in errs:
        g, r = max(errs[("doublet", "fast")].items(), key=lambda kv: kv[1])
        say(r <= 0.25, f"fast on the doublet: the largest group error {100 * r:.2g} % of its excursion ({g}; <= 25 %)")
    for case in ("paper", "doublet"):
        if (case, "accurate") in errs:
            g, r = max(errs[(case, "accurate")].items(), key=lambda kv: kv[1])
            say(r < 1e-6, f"accurate on {case}: the largest group error {r:.1e} of its excursion ({g}; < 1e-6)")
    return out


if __name__ == "__main__":
    sys.exit(main())
