"""Benchmark: Monte Carlo runs of the paper's 12 s closed-loop manoeuvre with parameter
uncertainty (mass 5 %, Ixx, Iyy, Izz 10 %, flap spring k_beta 20 %, all 1 sigma, unphysical
draws redrawn), sensor noise and MIL-HDBK-1797 Dryden gusts (5 m/s at 20 ft), on each
executor of simmodheli.montecarlo: serial, threads (the C++ pool), processes and a Dask
LocalCluster(processes=True, threads_per_worker=1).

For each accuracy preset asked (``--presets``, default fast and the closed loop's default)
it prints per executor the wall time of ``--n`` flights (10,000), the flights per second,
the speed-up over serial, the memory of the results per flight (the Dataset's bytes / n)
and the peak memory growth of this process per flight, and its CPU time per flight (all
its threads; serial and threads only: the other executors compute in other processes).
The CPU time tells contention from load: on a shared machine the threads' wall time can
exceed serial's while their CPU time per flight stays that of serial (measured: balanced,
32 flights, load average 10: 26-29 ms per flight serial, 28-31 ms on 2 threads, at 1.6 x
serial's wall speed); a lock or an allocator shared between the workers would raise it. Serial runs ``--serial-n``
flights (default 500) and is extrapolated linearly to n, which the output says. The
results of every executor are checked identical to serial on the cases they share.

The overhead per task is measured apart: ``--overhead-tasks`` (64) tasks of one flight of
one sample (20 ms) on each executor, the wall time per task minus the serial cost of that
flight, times the workers.

**Targets:** n = 10,000 flights in at most 60 s with the best executor and the "fast"
preset, and in at most 15 s with the default preset (``montecarlo.DEFAULT_ACCURACY``, the
error-controlled "balanced"); the script says ``met`` or ``NOT met`` for each, by the best
executor's wall time and by the CPU time (serial's CPU time per flight times 10,000 over the
workers: what the cores would take without the other jobs of a shared machine). Tests check only that the executors agree;
speed-ups depend on the machine (two virtual cores shared with other jobs do not give
two cores' speed), so the script states the machine's load.

    python bench/bench_montecarlo.py [--n 10000] [--serial-n 500] [--presets fast,balanced]
        [--executors serial,threads,processes,dask] [--workers 2] [--outputs z,u]
"""
from __future__ import annotations

import argparse
import os
import resource
import sys
import time

import numpy as np

import simmodheli
from simmodheli import control, maneuvers, montecarlo, wind
from simmodheli.batch import default_workers
from simmodheli.cli.montecarlo import DEFAULT_NOISE, DEFAULT_UNCERTAINTY
from simmodheli.uncertainty import Uncertainty

TARGET_S = {"fast": 60.0, montecarlo.DEFAULT_ACCURACY: 15.0}  # seconds for TARGET_N flights, per preset
TARGET_N = 10000  # the target is for this many flights: other --n are scaled to it


def _warm(_):
    """Import the package in a worker (outside the timings)."""
    import importlib

    importlib.import_module("simmodheli.montecarlo")
    return os.getpid()


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def cpu_seconds() -> float:
    """This process's CPU time, every thread's (user + system)."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10000, help="flights per executor (default 10000)")
    ap.add_argument("--serial-n", type=int, default=500, help="flights of the serial run, extrapolated to n")
    ap.add_argument("--presets", default=f"fast,{montecarlo.DEFAULT_ACCURACY}",
                    help="accuracy presets, comma-separated (default fast and the default preset)")
    ap.add_argument("--executors", default="serial,threads,processes,dask")
    ap.add_argument("--workers", type=int, default=None, help="threads / processes / Dask workers (default: cores)")
    ap.add_argument("--outputs", default="z,u", help="the time series kept (default z,u; 'all'; '' metrics only)")
    ap.add_argument("--overhead-tasks", type=int, default=64)
    ap.add_argument("--seed", type=int, default=2003)
    args = ap.parse_args(argv)
    workers = args.workers or default_workers()
    executors = [e for e in args.executors.split(",") if e]
    outputs = None if args.outputs == "all" else [s for s in args.outputs.split(",") if s]

    heli = simmodheli.Helicopter()
    man = maneuvers.paper_maneuver()
    lq = control.design_lq(heli, heli.trim(speed=man.initial_speed))
    gust = wind.DrydenTurbulence.low_altitude(airspeed=man.initial_speed, altitude=10.0, wind_20ft=5.0)
    load = os.getloadavg()
    print(f"simmodheli {simmodheli.__version__}: {man.description}; {heli!r}, xtreme preset")
    print(f"  uncertainty {Uncertainty(DEFAULT_UNCERTAINTY, heli.params)!r}; noise {DEFAULT_NOISE}; "
          f"Dryden low altitude 5 m/s at 20 ft; outputs {outputs if outputs is not None else 'all'}")
    print(f"  {os.cpu_count()} cores, {workers} workers; load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f} "
          f"(other jobs share the cores: the speed-ups are this machine's today)")

    client = cluster = pool = None
    if "processes" in executors:  # started once, outside the timings (its start is printed)
        from simmodheli.batch.executors import _process_pool

        t0 = time.perf_counter()
        pool = _process_pool(workers)
        list(pool.map(_warm, range(workers)))
        print(f"  process pool of {workers} workers started in {time.perf_counter() - t0:.1f} s (not in the timings)")
    if "dask" in executors:
        from distributed import Client, LocalCluster

        t0 = time.perf_counter()
        cluster = LocalCluster(processes=True, n_workers=workers, threads_per_worker=1, host="127.0.0.1",
                               dashboard_address=None, silence_logs=50)
        client = Client(cluster)
        client.run(_warm, 0)
        print(f"  Dask LocalCluster of {workers} workers started in {time.perf_counter() - t0:.1f} s "
              "(not in the timings)")

    def resolve(executor):
        return client if executor == "dask" else pool if executor == "processes" else executor

    def run(preset, executor, n, **kw):
        ex = resolve(executor)
        extra = {"threads": workers} if executor == "threads" else {}
        rss0 = peak_rss_mb()
        t0, c0 = time.perf_counter(), cpu_seconds()
        ds = montecarlo.closed_loop(heli, lq, man, n, uncertain=DEFAULT_UNCERTAINTY, noise=DEFAULT_NOISE, wind=gust,
                                    seed=args.seed, accuracy=preset, executor=ex, progress=False, outputs=outputs,
                                    redraw_invalid=True, **extra, **kw)
        return time.perf_counter() - t0, ds, peak_rss_mb() - rss0, cpu_seconds() - c0

    best = {}
    cpu_per_flight = {}
    try:
        run("fast", "serial", 2)  # warm-up: imports, caches
        for preset in [p for p in args.presets.split(",") if p]:
            print()
            print(f"accuracy={preset}: {args.n} flights")
            print(f"  {'executor':10s} {'flights':>7s} {'wall [s]':>9s} {'for n [s]':>9s} {'flights/s':>9s} "
                  f"{'x serial':>8s} {'CPU/flight':>10s} {'result/flight':>13s} {'peak RSS/flight':>15s} "
                  f"{'failed':>6s}")
            serial = None
            ref = None
            for ex in executors:
                n = min(args.serial_n, args.n) if ex == "serial" else args.n
                wall, ds, rss, cpu = run(preset, ex, n)
                scaled = wall * args.n / n
                if ex == "serial":
                    serial, ref = scaled, ds
                elif ref is not None:
                    same = ds.isel(case=slice(0, ref.sizes["case"])).identical(ref.assign_attrs(n=ds.attrs["n"]))
                    if not same:
                        print(f"  WARNING: {ex} differs from serial")
                speed = f"{serial / scaled:8.2f}" if serial else f"{'-':>8s}"
                mem = f"{ds.nbytes / n / 1024:10.1f} kB"
                here = ex in ("serial", "threads")  # the others run in other processes
                rss_txt = f"{1024 * rss / n:12.1f} kB" if here else f"{'-':>15s}"
                cpu_txt = f"{1e3 * cpu / n:7.1f} ms" if here else f"{'-':>10s}"
                note = " (extrapolated)" if n != args.n else ""
                print(f"  {ex:10s} {n:7d} {wall:9.1f} {scaled:9.1f} {n / wall:9.1f} {speed} {cpu_txt} {mem:>13s} "
                      f"{rss_txt:>15s} "
                      f"{int((~ds.success).sum()):6d}{note}")
                if ex != "serial" or n == args.n:
                    best[preset] = min(best.get(preset, (np.inf, "")), (scaled, ex))
                if ex == "serial":
                    cpu_per_flight[preset] = cpu / n
                steps = float(ds.steps.where(ds.success).mean())
            print(f"  integrator steps per flight (mean): {steps:.0f}; {np.mean(ds.refused_draws):.2f} unphysical draws "
                  f"redrawn per flight")

        # Overhead per task: m one-sample flights as m tasks against as one task per worker.
        print()
        short = maneuvers.paper_maneuver(t_level=0.02, t_climb=0.0, t_hold=0.0, t_accelerate=0.0, t_final=0.02)
        m = args.overhead_tasks
        print(f"overhead per task: {m} one-sample (20 ms) flights as {m} tasks against one task per worker")

        def timed(ex, chunk):
            t0 = time.perf_counter()
            montecarlo.closed_loop(heli, lq, short, m, executor=resolve(ex), chunk_size=chunk, progress=False,
                                   outputs=[], accuracy="fast", **({"threads": workers} if ex == "threads" else {}))
            return time.perf_counter() - t0

        for ex in executors:
            par = 1 if ex == "serial" else workers
            few = timed(ex, -(-m // par))
            many = timed(ex, 1)
            print(f"  {ex:10s} {1e3 * (many - few) * par / (m - par):8.2f} ms per task and worker "
                  f"({1e3 * many / m:.2f} ms per one-flight task, {1e3 * few / m:.2f} ms per flight in {par} task(s))")
    finally:
        if client is not None:
            client.close()
            cluster.close()
        if pool is not None:
            pool.shutdown()

    print()
    for preset, (t, ex) in best.items():
        t_target = t * TARGET_N / args.n
        limit = TARGET_S.get(preset)
        scaled = "" if args.n == TARGET_N else f", {t_target:.0f} s scaled to {TARGET_N} flights"
        target = ""
        if limit is not None:
            target = f" (target <= {limit:g} s for {TARGET_N} flights: {'met' if t_target <= limit else 'NOT met'})"
        print(f"best for {args.n} flights, accuracy={preset}: {t:.1f} s with {ex}{scaled}{target}")
        if limit is not None and preset in cpu_per_flight:
            t_cpu = cpu_per_flight[preset] * TARGET_N / workers
            print(f"  by CPU time: {1e3 * cpu_per_flight[preset]:.1f} ms per flight serial, {t_cpu:.0f} s for "
                  f"{TARGET_N} flights on {workers} workers (target <= {limit:g} s: "
                  f"{'met' if t_cpu <= limit else 'NOT met'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
