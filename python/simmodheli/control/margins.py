"""The loop crossovers and phase margins of a designed controller on another plant, e.g. a
design without servos flown with them (docs/servos.md): the same analysis as
:func:`simmodheli.control.design_lq` reports (each actuator's loop broken at its command
with the other loops closed, continuous and sampled-data crossovers, the phase margin),
with the controller's gains on the plant's feedback states and zero gain on the states
the controller does not know (the servo states)."""
from __future__ import annotations

from typing import List

import numpy as np

from .design import TRACKED, UNFED_STATES, LoopCrossover, LQController, _crossovers, _discrete_plant


def loop_crossovers(controller: LQController, heli, trim_point) -> List[LoopCrossover]:
    """Per actuator, the :class:`LoopCrossover` of ``controller`` (an LQController) on
    ``heli`` linearized at ``trim_point`` (a trim of ``heli``). Every state the controller
    feeds back must be a state of ``heli``; states of ``heli`` it does not feed back (e.g.
    the servo states) get zero gain."""
    from ..helicopter import Helicopter
    from ..trim import TrimPoint

    if not isinstance(controller, LQController):
        raise ValueError(f"controller must be a simmodheli.control.LQController, got {type(controller).__name__}")
    if not isinstance(heli, Helicopter):
        raise ValueError(f"heli must be a simmodheli.Helicopter, got {type(heli).__name__}")
    if not isinstance(trim_point, TrimPoint) or trim_point.x.size != heli.n_states or trim_point.u.size != 4:
        raise ValueError("trim_point must be a simmodheli.TrimPoint of heli (from heli.trim)")
    names_all = list(heli.state_names)
    fb = [i for i, s in enumerate(names_all) if s not in UNFED_STATES]
    names = [names_all[i] for i in fb]
    missing = [s for s in controller.feedback_states if s not in names]
    if missing:
        raise ValueError(f"the controller feeds back {missing}, which the model {heli!r} does not have")
    A_full, B_full = heli.jacobian(trim_point.x, trim_point.u)
    A = np.asarray(A_full)[np.ix_(fb, fb)]
    B = np.asarray(B_full)[fb]
    C = np.zeros((len(TRACKED), len(fb)))
    for r, s in enumerate(TRACKED):
        C[r, names.index(s)] = 1.0
    Kx = np.zeros((4, len(fb)))
    for j, s in enumerate(controller.feedback_states):
        Kx[:, names.index(s)] = controller.Kx[:, j]
    K = np.hstack([Kx, controller.Ki])
    T = controller.sample_time
    return _crossovers(A, B, C, K, T, heli.input_names, _discrete_plant(A, B, T))
