"""Long closed-loop runs answer Ctrl-C while the C++ core runs with the GIL released (the
signal handlers run every kInterruptPollSamples samples), the C++ core's interrupt check
stops a run where it is asked to, and a run whose signals and result would exceed the
stated memory budget is refused before anything is allocated."""
import signal
import traceback

import numpy as np
import pytest

import simmodheli as s
from simmodheli import _core, control, maneuvers
from simmodheli.control import closed_loop as cl


@pytest.fixture(scope="module")
def loop():
    h = s.Helicopter()
    tp = h.trim(speed=2.0)
    return h, tp, control.design_lq(h, tp)


def _core_run(loop, n_samples, **kw):
    h, tp, lq = loop
    refs = np.tile(np.array([[tp.x[h.state_index("z")]], [0.0], [2.0], [0.0]]), (1, n_samples))
    opts, policy = cl._solver_settings(h, "fast", max_steps=100000)
    return _core.simulate_closed_loop(h.core, lq.to_core("reference"), tp.x, tp.u, refs, np.zeros((0, 0)),
                                      np.zeros((0, 0)), opts, policy, **kw)


def test_the_interrupt_check_stops_the_run_where_asked(loop):
    calls = []

    def interrupt():
        calls.append(1)
        return len(calls) == 2  # the second poll: sample 2 * 250

    sol = _core_run(loop, 2000, interrupt=interrupt)
    assert len(calls) == 2 and not sol.success
    T = loop[2].sample_time
    assert sol.message == f"interrupted at t = {2 * _core.INTERRUPT_POLL_SAMPLES * T:g} s"
    assert sol.samples == 2 * _core.INTERRUPT_POLL_SAMPLES and sol.x.shape[1] == sol.samples + 1
    assert np.all(np.isfinite(sol.x))


def test_an_exception_from_the_check_ends_the_run(loop):
    def interrupt():
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        _core_run(loop, 1000, interrupt=interrupt)
    assert _core_run(loop, 600, interrupt=lambda: False).success  # polled, never stopping


def test_ctrl_c_interrupts_a_long_run_inside_the_core(loop):
    # SIGALRM's handler raises KeyboardInterrupt, as Ctrl-C's does. Without the polling it
    # would run only after the whole run returned, in the Python code after the call.
    h, tp, lq = loop

    def handler(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, handler)
    signal.setitimer(signal.ITIMER_REAL, 0.3)
    try:
        with pytest.raises(KeyboardInterrupt) as e:
            control.simulate_closed_loop(h, lq, maneuvers.paper_maneuver(), 4000.0, accuracy="fast")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    last = traceback.extract_tb(e.value.__traceback__)[-2]  # [-1]: the handler
    assert "_core.simulate_closed_loop(" in last.line, last  # raised from inside the C++ call


def test_a_run_beyond_the_memory_budget_is_refused(loop):
    h, tp, lq = loop
    with pytest.raises(ValueError, match=r"t_final = 1e\+06 s is 50000000 samples: about \d+\.\d GiB .* "
                                         r"memory budget MAX_RUN_BYTES = 4 GiB"):
        control.simulate_closed_loop(h, lq, maneuvers.paper_maneuver(), 1e6)
    # The largest accepted run is several hours at 50 Hz.
    samples = cl.MAX_RUN_BYTES // cl._run_bytes(h.n_states, 0)
    assert samples * lq.sample_time > 3 * 3600


def test_batches_beyond_the_memory_budget_are_refused(loop):
    # One call that holds every case at once. (montecarlo.closed_loop runs in chunks, on
    # Dask across machines: 100,000 flights there are the documented use, not refused.)
    from simmodheli import batch

    h, tp, lq = loop
    man = maneuvers.paper_maneuver()
    with pytest.raises(ValueError, match=r"100000 cases of 600 samples: about \d+\.\d GiB .* MAX_RUN_BYTES = 4 GiB"):
        batch.closed_loop(h, lq, man, man.t_final, n=100_000)
    # Fewer states kept: more cases fit.
    assert cl._run_bytes(h.n_states, 600, 1000, 4) < cl._run_bytes(h.n_states, 600, 1000)


# A child process runs each long open-loop call in turn (one output interval of 50,000 s);
# the parent sends SIGINT about 1 s into each and the child reports when its
# KeyboardInterrupt arrived (CLOCK_MONOTONIC is shared by the processes).
_OPEN_LOOP_CHILD = r"""
import signal, sys, time
# Ctrl-C as a user's program gets it: a child inherits an ignored or blocked SIGINT from its
# parent (something in the suite's process leaves it so), and Python then installs no
# KeyboardInterrupt at all, so the run went on until it fell out of the atmosphere.
signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
signal.signal(signal.SIGINT, signal.default_int_handler)
import numpy as np
import simmodheli as s
from simmodheli import batch

h = s.Helicopter()
tp = h.trim(altitude=8000.0)  # room to fall: the open loop diverges from the trim within the second
T = 5e4
# At the trim BDF would stride to the end in a few long steps: the steps are bounded (short
# enough that no run reaches the open loop's divergence from the trim, about a minute of
# flight, before the signal), and the explicit methods are held to short steps by the rotor
# modes anyway.
N = 10**9
ERK = "ark436l2sa_erk_6_3_4"  # ARKODE's explicit Runge-Kutta
calls = {
    "simulate bdf": lambda: s.simulate(h, tp.x, T, tp.u, t_eval=[0.0, T], max_step=1e-4, max_steps=N),
    "simulate erk": lambda: s.simulate(h, tp.x, T, tp.u, t_eval=[0.0, T], method=ERK, max_steps=N),
    "simulate rk4": lambda: s.simulate(h, tp.x, T, tp.u, t_eval=[0.0, T], method="rk4", max_step=1e-4,
                                       max_steps=N),
    "simulate u(t, x)": lambda: s.simulate(h, tp.x, T, lambda t, x: tp.u, t_eval=[0.0, T], max_step=1e-4,
                                           max_steps=N),
    "simulate every step": lambda: s.simulate(h, tp.x, T, tp.u, method=ERK, max_steps=10**6),
    "Simulator.step": lambda: s.Simulator(h, tp.x, method=ERK, max_steps=N).step(tp.u, T),
    "integrate": lambda: s.integrate(lambda t, x: -x, [0.0, T], np.ones(3), method=ERK, max_step=1e-4,
                                     max_steps=N),
    "batch.simulate": lambda: batch.simulate(h, tp.x, T, tp.u, [0.0, T], n=2, max_step=1e-4, max_steps=N,
                                             threads=2),
}
for name, call in calls.items():
    print("start", name, flush=True)
    try:
        call()
        print("finished", name, flush=True)
    except KeyboardInterrupt as e:
        print("interrupted", time.monotonic(), type(e).__name__, flush=True)
print("done", flush=True)
"""


def test_ctrl_c_interrupts_long_open_loop_runs_within_a_second(tmp_path):
    import subprocess
    import sys
    import time

    script = tmp_path / "child.py"
    script.write_text(_OPEN_LOOP_CHILD)
    child = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    late = {}
    try:
        while True:
            line = child.stdout.readline()
            assert line, f"the child ended early: {child.stderr.read()}"
            if line.startswith("done"):
                break
            assert line.startswith("start "), line
            name = line[len("start "):].strip()
            time.sleep(0.3)  # inside the run (it diverges from the trim: seconds of flight, not hours)
            sent = time.monotonic()
            child.send_signal(signal.SIGINT)
            answer = child.stdout.readline().split()
            assert answer[:1] == ["interrupted"], (name, answer, child.stderr.read() if not answer else "")
            assert answer[2] == "KeyboardInterrupt", (name, answer)  # as it is, not a SolverError
            late[name] = float(answer[1]) - sent
    finally:
        child.kill()
        child.wait()
    assert len(late) == 8
    assert all(dt < 1.0 for dt in late.values()), late


def test_an_open_loop_run_beyond_the_memory_budget_is_refused(loop):
    h, tp, lq = loop
    n_times = cl.MAX_RUN_BYTES // s.helicopter.open_loop_bytes(h.n_states, h.n_inputs, 1) + 1
    with pytest.raises(ValueError, match=rf"{n_times} output times: about \d+\.\d GiB .* MAX_RUN_BYTES = 4 GiB"):
        s.simulate(h, tp.x, 1e6, tp.u, t_eval=np.linspace(0.0, 1e6, n_times))
    assert s.helicopter.open_loop_bytes(h.n_states, h.n_inputs, n_times - 1) <= cl.MAX_RUN_BYTES  # one fewer fits
    with pytest.raises(ValueError, match=r"max_steps \+ 1 = 1000000001 outputs .*MAX_RUN_BYTES = 4 GiB"):
        s.simulate(h, tp.x, 1e6, tp.u, max_steps=10**9)
    from simmodheli import batch
    with pytest.raises(ValueError, match=r"10000 runs of 100001 output times: .*MAX_RUN_BYTES = 4 GiB"):
        batch.simulate(h, tp.x, 1e3, tp.u, np.linspace(0.0, 1e3, 100_001), n=10_000)
    # A long run at a sensible output rate fits: a day at 1 Hz.
    assert s.helicopter.open_loop_bytes(h.n_states, h.n_inputs, 86_401) < cl.MAX_RUN_BYTES
