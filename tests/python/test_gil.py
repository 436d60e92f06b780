"""The long C++ calls release the GIL: another Python thread keeps running meanwhile.

The measure is the longest time a ticking Python thread was held up while the main thread
was inside a call. On a shared machine a thread is also preempted by the operating system,
which has nothing to do with the GIL: a thread that waits for the GIL sleeps on a lock (a
voluntary context switch), one that is preempted does not. So the ticker counts a pause
(wall time minus its own CPU time) only when its voluntary context switches went up in it
(``getrusage(RUSAGE_THREAD)``).

A call that releases the GIL still hands it over twice (at its start and end), and on an
overloaded machine the thread holding it then can be preempted for a time slice (stalls of
15-50 ms were seen while landing runs built in parallel). So each attempt also measures a
baseline right after the call: the same ticker while the main thread sleeps for the call's
duration (``time.sleep``, a call that releases the GIL perfectly, with the same two
hand-overs). An attempt passes when the call's stall is within the baseline's plus the
issue's 5 ms, and below half the call's duration (a held GIL stalls the ticker for the
whole call, so a baseline that noisy decides nothing); the best of a few attempts is kept.
``test_the_measure_sees_a_held_gil`` is the negative control: a call holding the GIL fails
the same judgement.
"""
from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import simmodheli as smh
from simmodheli import control, maneuvers

try:
    import resource
    _RUSAGE_THREAD = resource.RUSAGE_THREAD  # Linux
except (ImportError, AttributeError):  # pragma: no cover
    resource = None

STALL_LIMIT = 5e-3  # [s], the limit
ATTEMPTS = 8


def _voluntary_switches() -> int:
    return resource.getrusage(_RUSAGE_THREAD).ru_nvcsw if resource else 0


def _stall_once(call):
    """(longest wait of a ticking thread during call() [s], duration of the call [s])."""
    result = {}
    inside = threading.Event()
    done = threading.Event()

    def ticker():
        def read():
            return time.perf_counter_ns(), time.thread_time_ns(), _voluntary_switches()

        last = read()
        worst, switched_before, finished_before = 0, False, False
        while not finished_before:
            finished_before = done.is_set()  # one more round after the call: a wait inside read()
            now = read()                     # shows in this round's time and the next's counter
            switched = now[2] != last[2]
            # A pause in which the ticker slept on a lock (without the counter: any pause).
            if inside.is_set() and (switched or switched_before or resource is None):
                worst = max(worst, (now[0] - last[0]) - (now[1] - last[1]))
            last, switched_before = now, switched
        result["stall"] = worst * 1e-9

    th = threading.Thread(target=ticker)
    th.start()
    time.sleep(0.005)
    inside.set()
    t0 = time.perf_counter()
    call()
    duration = time.perf_counter() - t0
    done.set()
    th.join()
    return result["stall"], duration


def _attempt(call, handovers: int = 1):
    """(the call's stall minus its sleeping baseline's [s], the call's stall, the baseline's,
    the call's duration); the attempt passes when the first is below STALL_LIMIT and the
    stall below half the duration. A call made of `handovers` C++ calls is compared with
    as many sleeps, each as long as one of them (as many hand-overs of the GIL)."""
    stall, duration = _stall_once(call)
    piece = duration / handovers
    baseline, _ = _stall_once(lambda: [time.sleep(piece) for _ in range(handovers)])
    return stall - baseline, stall, baseline, duration


def _passes(excess, stall, duration, limit=STALL_LIMIT, guard=True):
    return excess < limit and (stall < 0.5 * duration or not guard)


def _best_stall(call, limit: float = STALL_LIMIT, handovers: int = 1, guard: bool = True,
                relative: float = 0.0):
    """(whether an attempt passed, the last duration, every attempt as (stall, baseline)
    in ms): up to ATTEMPTS attempts, stopping at the first that passes. guard=False drops
    the condition stall < duration / 2, for calls too short for a held GIL to show.
    relative > 0: an attempt passes when the stall is below that fraction of its duration
    (no baseline: for a call that hands the GIL over thousands of times)."""
    attempts = []
    for _ in range(ATTEMPTS):
        if relative > 0.0:
            stall, duration = _stall_once(call)
            attempts.append((round(1e3 * stall, 1), None))
            if stall < relative * duration:
                return True, duration, attempts
            continue
        excess, stall, baseline, duration = _attempt(call, handovers)
        attempts.append((round(1e3 * stall, 1), round(1e3 * baseline, 1)))
        if _passes(excess, stall, duration, limit, guard):
            return True, duration, attempts
    return False, duration, attempts


@pytest.fixture(scope="module")
def hover_case():
    heli = smh.Helicopter()
    tp = heli.trim()
    u = tp.u + np.radians([0.5, 0.0, 0.0, 0.0])  # a collective step: the rotor and bar modes are excited
    return heli, tp, u


def _long_simulate(heli, x0, u):
    """A constant-input simulate that takes at least about 50 ms here (t_final doubled until it does)."""
    t_final = 0.5
    while True:
        t0 = time.perf_counter()
        smh.simulate(heli, x0, t_final, u, rtol=1e-8, atol=1e-10)
        if time.perf_counter() - t0 >= 0.05 or t_final >= 32.0:
            return t_final
        t_final *= 2.0


def test_simulate_releases_the_gil(hover_case):
    heli, tp, u = hover_case
    t_final = _long_simulate(heli, tp.x, u)
    ok, duration, stalls = _best_stall(lambda: smh.simulate(heli, tp.x, t_final, u, rtol=1e-8, atol=1e-10))
    assert ok, f"a {1e3 * duration:.0f} ms simulate stalled another thread (stall, baseline ms): {stalls}"


def test_simulate_with_a_python_input_law_lets_other_threads_run(hover_case):
    """With an input law in Python the GIL is taken back for each call of u(t, x) (thousands
    per run) and released between them: the other thread runs through the call. Each
    hand-over costs it a wake-up, which a loaded machine delays, so the check is that no
    pause comes near the call's length (a held GIL would stall it for all of it)."""
    heli, tp, u = hover_case
    law = lambda t, x: u  # noqa: E731
    run = lambda: smh.simulate(heli, tp.x, 2.0, law, rtol=1e-8, atol=1e-10)  # noqa: E731
    ok, duration, stalls = _best_stall(run, relative=0.25)
    assert ok, f"simulate(u=callable), {1e3 * duration:.0f} ms, stalled another thread (stall, baseline ms): {stalls}"


def test_simulator_step_releases_the_gil(hover_case):
    heli, tp, u = hover_case
    sim = smh.Simulator(heli, tp.x, rtol=1e-8, atol=1e-10)
    # An input that alternates, so that each step is long (~20-40 ms: a step that held the
    # GIL would stall the ticker that long, far beyond the 5 ms switch interval).
    u2 = 2 * tp.u - u
    ok, _, stalls = _best_stall(lambda: [sim.step(u if k % 2 else u2, 0.2) for k in range(3)], handovers=3)
    assert ok, f"Simulator.step stalled another thread (stall, baseline ms): {stalls}"


def test_closed_loop_and_trim_sweep_release_the_gil(hover_case):
    heli, tp, _ = hover_case
    ctl = control.design_lq(heli, heli.trim(speed=2.0))
    man = maneuvers.paper_maneuver()
    ok, _, stalls = _best_stall(lambda: control.simulate_closed_loop(heli, ctl, man, 12.0, accuracy="accurate"))
    assert ok, f"simulate_closed_loop stalled another thread (stall, baseline ms): {stalls}"
    # A trim takes ~0.1-1 ms, less than the 5 ms switch interval: one that held the GIL
    # could not be told from one that does not, so only the excess over the sleeping
    # baseline is checked (nothing in the sweep may block the other thread).
    ok, _, stalls = _best_stall(lambda: heli.trim_sweep(np.arange(0.0, 10.0), progress=False), handovers=10,
                                guard=False)
    assert ok, f"trim_sweep stalled another thread (stall, baseline ms): {stalls}"


def test_the_batch_runner_releases_the_gil(hover_case):
    from simmodheli import batch

    heli, tp, u = hover_case
    for threads in (1, 2):
        ok, _, stalls = _best_stall(lambda: batch.simulate(heli, tp.x, 0.5, u, np.linspace(0.0, 0.5, 11), n=4,
                                                           rtol=1e-8, atol=1e-10, threads=threads))
        assert ok, f"the batch runner ({threads} threads) stalled another thread (stall, baseline ms): {stalls}"


def test_threads_give_the_serial_results(hover_case):
    """Runs in parallel threads (the GIL released) equal the serial ones, bit for bit,
    also with a Python input law that takes the GIL back at every call."""
    heli, tp, u = hover_case
    law = lambda t, x: u * (1.0 + 0.1 * np.sin(5.0 * t))  # noqa: E731
    jobs = [lambda: smh.simulate(heli, tp.x, 0.3, u), lambda: smh.simulate(heli, tp.x, 0.3, law)] * 2
    serial = [job() for job in jobs]
    out = [None] * len(jobs)

    def run(k):
        out[k] = jobs[k]()

    threads = [threading.Thread(target=run, args=(k,)) for k in range(len(jobs))]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    for a, b in zip(serial, out):
        assert np.array_equal(a.t, b.t) and np.array_equal(a.x, b.x)


def test_one_simulator_stepped_from_two_threads_is_refused(hover_case):
    """Two threads stepping the same Simulator at once: a RuntimeError for the second, no
    corrupted solver (each Simulator is for one thread at a time)."""
    heli, tp, u = hover_case
    sim = smh.Simulator(heli, tp.x, rtol=1e-9, atol=1e-11)
    errors = []
    for _ in range(5):
        worker = threading.Thread(target=lambda: sim.step(u, 3.0))
        worker.start()
        while worker.is_alive() and not errors:
            try:
                sim.step(u, 1e-4)
            except RuntimeError as exc:
                errors.append(str(exc))
        worker.join()
        if errors:
            break
    assert errors and "in use by another thread" in errors[0]
    x = sim.step(u, 0.02)  # still usable
    assert np.all(np.isfinite(x))


def _python_work() -> int:
    return sum(range(5_000_000))  # a fixed amount of work (about 0.1 s), whatever the load


def test_the_measure_sees_a_held_gil():
    """The negative control: the main thread in a long C loop that holds the GIL (builtin
    sum over a range never hands it over) fails the judgement of the tests above in every
    attempt that saw the ticker wait (under a heavy load the ticker may be preempted
    through a whole attempt: it then never asks for the GIL and sees nothing), and one
    attempt in three must see it."""
    attempts = [_attempt(_python_work) for _ in range(3)]
    seen = [a for a in attempts if a[1] > 0.25 * a[3]]
    assert seen, [(round(1e3 * a[1], 1), round(1e3 * a[2], 1)) for a in attempts]
    for excess, stall, _, duration in seen:
        assert not _passes(excess, stall, duration), (excess, stall, duration)


def test_the_judgement_tells_a_c_call_that_releases_the_gil_from_one_that_holds_it():
    """The same C call (libc usleep, 60 ms) through ctypes.CDLL, which releases the GIL
    around it, passes the judgement of the tests above; through ctypes.PyDLL, which holds
    it, fails it in every attempt that saw the ticker wait."""
    import ctypes
    import ctypes.util

    name = ctypes.util.find_library("c")
    if name is None:  # pragma: no cover
        pytest.skip("no libc for ctypes")
    released, held = ctypes.CDLL(name).usleep, ctypes.PyDLL(name).usleep
    ok, _, attempts = _best_stall(lambda: released(60_000))
    assert ok, attempts
    seen = [a for a in (_attempt(lambda: held(60_000)) for _ in range(3)) if a[1] > 0.25 * a[3]]
    assert seen
    for excess, stall, _, duration in seen:
        assert not _passes(excess, stall, duration), (excess, stall, duration)
