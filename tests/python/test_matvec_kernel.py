"""The matrix-vector kernel of the exponential integrators (numerics/matvec.hpp), chosen per
process by the processor or SIMMODHELI_MATVEC: the portable kernel forced in a child process
flies the paper manoeuvre's closed loop on "balanced" (the adaptive ETDRK4) to the states of
the default choice within rounding's reach, and a bad value is refused, naming it, where the
integrator is built."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np

_CHILD = r"""
import json, signal, sys
signal.signal(signal.SIGINT, signal.SIG_DFL)
import numpy as np
import simmodheli
from simmodheli import control, maneuvers
heli = simmodheli.Helicopter()
tp = heli.trim(speed=2.0)
ctl = control.design_lq(heli, tp)
try:
    r = control.simulate_closed_loop(heli, ctl, maneuvers.paper_maneuver(), 12.0, x0=np.array(tp.x),
                                     u0=np.array(tp.u), accuracy="balanced")
except ValueError as e:
    print(json.dumps({"error": str(e)}))
    sys.exit(0)
print(json.dumps({"x": np.asarray(r.x).tolist()}))
"""


def _run(kernel):
    env = dict(os.environ)
    env.pop("SIMMODHELI_MATVEC", None)
    if kernel is not None:
        env["SIMMODHELI_MATVEC"] = kernel
    proc = subprocess.run([sys.executable, "-c", _CHILD], capture_output=True, text=True, env=env, timeout=300,
                          check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_portable_kernel_forced_flies_the_same_closed_loop():
    default, portable = _run(None), _run("portable")
    X, Y = np.asarray(default["x"]), np.asarray(portable["x"])
    assert X.shape == Y.shape and X.shape[1] == 601
    # Per state, the largest difference over the manoeuvre against the state's own span:
    # rounding (the fused multiply-add), amplified by the closed loop, stays far below the
    # preset's tolerance.
    span = np.maximum(np.ptp(X, axis=1), 1e-9)
    assert np.max(np.max(np.abs(X - Y), axis=1) / span) < 1e-7


def test_bad_kernel_name_is_refused():
    out = _run("sse9")
    assert "SIMMODHELI_MATVEC" in out["error"] and "sse9" in out["error"]
