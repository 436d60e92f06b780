"""Benchmark: environment steps per second of SimModHeli/Hover-v0, a single environment
stepped in a Python loop (the baseline) against the vectorised environment (N = 64
helicopters in one C++ call per step), in the same run, and the accuracy of the
environments' fixed-step integrators against a tight run.

The registered Hover-v0 configuration (xtreme preset, 22 states, 50 Hz, Dryden gusts for
a 4 m/s wind, the default initial perturbation) with the vector environment on each
integrator: ETDRK4 with its default steps per sample (2 at 50 Hz: a step of 4 evaluations
every 10 ms about each member's exact Jacobian), ETDRK4 with one step a sample (the
former setting), the classical RK4 with 4 substeps per sample, and the Simulator's preset
``--accuracy`` ("balanced", error-controlled), under two kinds of actions drawn
beforehand from a seeded generator:

* ``exploration``: uniform in [-0.1, 0.1] (a policy's exploration noise about the trim;
  the helicopters mostly stay up);
* ``random``: uniform in [-1, 1] (episodes end after a few seconds; resets are included,
  and with ETDRK4 each new episode takes its Jacobian and phi functions).

Each row prints the best of ``--repeat`` (3) runs of the environment steps per second,
by wall time and by the process's CPU time (time.process_time: on a shared machine the
CPU-time rate is the one-core figure), the integrator's steps per control sample, the share of
the time spent in the environment's one C++ call per step (``_core.EnvFleet.step``: the
integration and the environment's arithmetic), and the ratios to the single environment's
Python loop and to the vector environment on RK4 under the same actions. Ratios are
measured in one run; absolute rates only for context.

The accuracy part flies ``--accuracy-envs`` (16) members for 4 s under the exploration
actions with gusts on each fixed-step integrator and on the "accurate" preset (ARKODE's
Fehlberg 8(7), rtol 5e-8) as the reference, and prints per state group the largest error
over the group's peak excursion (samples of members whose episode ended in any run are
left out).

**Targets:** at least 250,000 environment steps per second vectorised (N = 64) on one
core (by CPU time), exploration actions, on the default integrator; every state group of
the default within 1 % of its excursion (the "fast" preset's promise, docs/integrators.md).
The script says ``met`` or ``NOT met``.

    python bench/bench_envs.py [--repeat 3] [--accuracy balanced] [--steps 2000] [--num-envs 64]
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from simmodheli._accuracy_groups import GROUPS
from simmodheli.envs import HoverEnv, HoverVectorEnv
from simmodheli.envs.config import INTEGRATORS as ENV_INTEGRATORS

#: The vector environment's fixed-step integrators compared, by label (the default first).
VARIANTS = {"ETDRK4": dict(integrator="etdrk4"), "ETDRK4, 1 step": dict(integrator="etdrk4", substeps=1),
            "RK4": dict(integrator="rk4")}
DEFAULT = "ETDRK4" if ENV_INTEGRATORS[0] == "etdrk4" else "RK4"

TARGET = 250_000.0
ACCURACY_TARGET = 0.01
class _Timed:
    """Wraps an environment's _core.EnvFleet to time its step calls (the C++ part of a step)."""

    def __init__(self, core):
        self._core = core
        self.cpu = 0.0

    def step(self, *args):
        t0 = time.process_time()
        out = self._core.step(*args)
        self.cpu += time.process_time() - t0
        return out

    def __getattr__(self, name):
        return getattr(self._core, name)


def _cvode_steps(batch) -> int:
    return sum(batch.stats(i).as_dict()["steps"] for i in range(batch.size))


def run(env, actions: np.ndarray):
    """Step env (single or vector) through the actions, resetting a single env at the end
    of an episode (the vector env autoresets). Returns (environment steps, wall time, CPU
    time, CPU time in the C++ batch call, integrator steps, episodes ended)."""
    timed = _Timed(env._fleet.core)
    env._fleet.core = timed
    env.reset(seed=0)
    vector = actions.ndim == 3
    ended = 0
    w0, c0 = time.perf_counter(), time.process_time()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        done = int(np.sum(term | trunc))
        ended += done
        if done and not vector:
            env.reset()
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    # The counters survive resets (the airframe is not randomised here).
    return int(np.prod(actions.shape[:-1])), wall, cpu, timed.cpu, _cvode_steps(env._fleet.batch), ended


def accuracy(n: int, steps: int = 200):
    """Per state group of Hover-v0 (n members, exploration actions, gusts): the largest
    error of each fixed-step integrator over the group's peak excursion, against the
    "accurate" preset."""
    rng = np.random.default_rng(2)
    acts = (0.1 * rng.uniform(-1, 1, (steps, n, 4))).astype(np.float32)
    kinds = tuple(VARIANTS) + ("reference",)
    runs = {k: HoverVectorEnv(n, **(dict(integrator="cvode", accuracy="accurate") if k == "reference"
                                    else VARIANTS[k])) for k in kinds}
    xs = {k: [] for k in kinds}
    alive = np.ones(n, dtype=bool)
    masks = []
    for k, env in runs.items():
        env.reset(seed=0)
        xs[k].append(env.states)
    masks.append(alive.copy())
    for a in acts:
        for k, env in runs.items():
            _, _, term, trunc, _ = env.step(a)
            alive &= ~(term | trunc)
            xs[k].append(env.states)
        masks.append(alive.copy())
    names = list(runs["reference"].config.heli.state_names)
    mask = np.array(masks)  # (steps + 1, n)
    ref = np.array(xs["reference"])
    out = {}
    for label, states in GROUPS.items():  # the accuracy presets' groups (simmodheli._accuracy_groups)
        idx = [names.index(s) for s in states if s in names]
        if not idx:
            continue
        peak = np.max(np.where(mask[:, :, None], np.abs(ref[:, :, idx] - ref[:1, :, idx]), 0.0))
        out[label] = {k: float(np.max(np.where(mask[:, :, None], np.abs(np.array(xs[k])[:, :, idx] - ref[:, :, idx]),
                                               0.0))) / peak for k in VARIANTS}
    return out, int(mask[-1].sum())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--accuracy", default="balanced", choices=["fast", "balanced", "accurate"],
                    help="the Simulator preset of the comparison row")
    ap.add_argument("--steps", type=int, default=2000, help="environment steps of the single environment")
    ap.add_argument("--num-envs", type=int, default=64)
    ap.add_argument("--accuracy-envs", type=int, default=16, help="members of the accuracy part (0: skip it)")
    args = ap.parse_args(argv)
    n = args.num_envs
    vec_steps = max(1, args.steps * 2 // n)
    print(f"Hover-v0 (gusts), single env: {args.steps} steps; vector env: N = {n}, {vec_steps} steps of all; "
          f"best of {args.repeat}")
    print(f"{'actions':12s} {'environment':34s} {'steps/s (wall)':>15s} {'steps/s (CPU)':>14s} "
          f"{'steps/sample':>13s} {'C++ share':>10s} {'episodes':>9s} {'x single (CPU)':>15s} {'x RK4 (CPU)':>12s}")
    verdict = None
    for kind, scale in (("exploration", 0.1), ("random", 1.0)):
        rng = np.random.default_rng(1)
        single_a = (scale * rng.uniform(-1, 1, (args.steps, 4))).astype(np.float32)
        vec_a = (scale * rng.uniform(-1, 1, (vec_steps, n, 4))).astype(np.float32)
        rows = {}
        cvode = dict(integrator="cvode", accuracy=args.accuracy)
        single = "single, RK4 (Python loop)"
        cases = [(single, lambda: HoverEnv(integrator="rk4"), single_a)]
        cases += [(f"vector N = {n}, {m}", lambda m=m: HoverVectorEnv(n, **VARIANTS[m]), vec_a) for m in VARIANTS]
        cases += [(f"vector N = {n}, preset {args.accuracy}", lambda: HoverVectorEnv(n, **cvode), vec_a)]
        for _ in range(args.repeat):  # the cases interleaved, so that a load change hits them alike
            for name, make, acts in cases:
                r = run(make(), acts)
                if name not in rows or r[2] < rows[name][2]:
                    rows[name] = r
        base = rows[single]
        rk4 = rows[f"vector N = {n}, RK4"]
        for name, (steps, wall, cpu, cxx, nsteps, ends) in rows.items():
            ratio = (steps / cpu) / (base[0] / base[2])
            vs_rk4 = (steps / cpu) / (rk4[0] / rk4[2])
            print(f"{kind:12s} {name:34s} {steps / wall:15,.0f} {steps / cpu:14,.0f} {nsteps / steps:13.1f} "
                  f"{cxx / cpu:10.0%} {ends:9d} {ratio:15.1f} {vs_rk4:12.2f}")
            if kind == "exploration" and name == f"vector N = {n}, {DEFAULT}":
                verdict = steps / cpu
    ok = verdict >= TARGET
    print(f"\ntarget: >= {TARGET:,.0f} steps/s vectorised on one core (exploration actions, {DEFAULT}): "
          f"{verdict:,.0f} -> {'met' if ok else 'NOT met'}")
    if args.accuracy_envs > 0:
        errs, kept = accuracy(args.accuracy_envs)
        print(f"\naccuracy: {args.accuracy_envs} members, 4 s of exploration actions with gusts, against the "
              f"'accurate' preset ({kept} members flew the whole run); largest error / peak excursion")
        print(f"{'group':16s}" + "".join(f"{m:>16s}" for m in VARIANTS))
        for label, e in errs.items():
            print(f"{label:16s}" + "".join(f"{e[m]:16.2%}" for m in VARIANTS))
        worst = max(errs.items(), key=lambda kv: kv[1][DEFAULT])
        ok = worst[1][DEFAULT] <= ACCURACY_TARGET
        print(f"target: every group of {DEFAULT} within {ACCURACY_TARGET:.0%} of its excursion: worst "
              f"{worst[0]} {worst[1][DEFAULT]:.2%} -> {'met' if ok else 'NOT met'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
