"""A designed controller on another plant, e.g. a design without servos flown with them
(docs/servos.md). :func:`loop_crossovers`: its loop crossovers and phase margins there, the
same analysis as
:func:`simmodheli.control.design_lq` reports (each actuator's loop broken at its command
with the other loops closed, continuous and sampled-data crossovers, the phase margin),
with the controller's gains on the plant's feedback states and zero gain on the states
the controller does not know (the servo states). :func:`extend_to`: the controller as a
design for that plant (the same gains, zero on the new states), to fly it there with
:func:`simmodheli.control.simulate_closed_loop`."""
from __future__ import annotations

import dataclasses
from typing import List

import numpy as np

from ._loops import LoopCrossover, augmented, crossovers, discrete_closed_loop, discrete_plant
from .design import TRACKED, UNFED_STATES, LQController


def _plant(controller, heli, trim_point):
    """(A, B, C, K, names, fb) of heli at trim_point in its feedback states, with the
    controller's gains placed on them (zero on the states it does not feed back)."""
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
    return A, B, C, np.hstack([Kx, controller.Ki]), names, fb


def loop_crossovers(controller: LQController, heli, trim_point) -> List[LoopCrossover]:
    """Per actuator, the :class:`LoopCrossover` of ``controller`` (an LQController) on
    ``heli`` linearized at ``trim_point`` (a trim of ``heli``). Every state the controller
    feeds back must be a state of ``heli``; states of ``heli`` it does not feed back (e.g.
    the servo states) get zero gain."""
    A, B, C, K, _, _ = _plant(controller, heli, trim_point)
    T = controller.sample_time
    return crossovers(A, B, C, K, T, heli.input_names, discrete_plant(A, B, T))


def extend_to(controller: LQController, heli, trim_point) -> LQController:
    """``controller`` as a controller of ``heli`` at ``trim_point`` (a trim of ``heli``): the
    same gains on the states it feeds back, zero on ``heli``'s other states (e.g. the paper's
    design on a model with servos); its crossovers, eigenvalues and linear model are those
    of the loop on ``heli``, its weights Q padded with zeros. Raises ValueError if the closed
    sampled-data loop on ``heli`` is unstable."""
    A, B, C, K, names, fb = _plant(controller, heli, trim_point)
    nx, T = A.shape[0], controller.sample_time
    Kx, Ki = K[:, :nx], K[:, nx:]
    plant = discrete_plant(A, B, T)
    Aa, Ba = augmented(A, B, C)
    Phi, _ = discrete_closed_loop(plant, C, Kx, Ki, T, controller.reference_feedforward)
    deig = np.linalg.eigvals(Phi)
    if np.max(np.abs(deig)) >= 1.0:
        raise ValueError(f"the controller's sampled-data loop on {heli!r} is unstable (largest |z| = "
                         f"{np.max(np.abs(deig)):.6g})")
    index = {s: j for j, s in enumerate(controller.feedback_states)}
    keep = [index.get(s) for s in names] + [len(index) + k for k in range(len(TRACKED))]
    Q = np.zeros((nx + len(TRACKED),) * 2)
    for a, ia in enumerate(keep):
        for b, ib in enumerate(keep):
            if ia is not None and ib is not None:
                Q[a, b] = controller.Q[ia, ib]
    return dataclasses.replace(
        controller, Kx=Kx, Ki=Ki, feedback_states=names, feedback_index=fb, Q=Q,
        crossovers=crossovers(A, B, C, K, T, heli.input_names, plant),
        eigenvalues=np.linalg.eigvals(Aa - Ba @ K), discrete_eigenvalues=deig, trim_point=trim_point,
        A=A, B=B, C=C)
