"""Forward-flight LQ control with integral action, discretised at 50 Hz and implemented by
the D-methodology, as in the paper's section "Control system design and simulation".

Design (:func:`design_lq`), on the exact linear model at a trim point with every rotor
state kept:

* the plant state ``x`` is every model state but the north and east position (they do
  not enter the dynamics; the paper's ``x`` includes the blade flapping and the bar);
* four integrators on ``e = (z_c - z, psi_c - psi, u_c - u, v_c - v)`` (zero steady-state
  error to constant commands);
* the continuous-time LQ problem on the augmented system
  ``d/dt [dx; xi] = [[A, 0], [-C, 0]] [dx; xi] + [[B], [0]] du`` (scipy's
  ``solve_continuous_are``), with the weights chosen (Bryson's rule, then the control
  weight of each actuator raised until its loop meets the bandwidth limit) so that every
  actuator loop, broken at that actuator with the others closed, crosses over at no
  more than ``max_bandwidth`` (30 rad/s in the paper);
* discretisation at ``rate_hz``: the integrators by backward Euler,
  ``xi_k = xi_{k-1} + T e_k``, and ``du_k = -Kx dx_k - Ki xi_k``.

Implementation by the D-methodology (Kaminer, Pascoal, Khargonekar & Coleman, "A velocity
algorithm for the implementation of gain-scheduled controllers", Automatica 31(8), 1995;
the paper's ref. 8 and Fig. 13): the integrators move to the plant input and the state
feedback acts on differences,

    u_k = sat(u_{k-1} - Kx (x_k - x_{k-1}) - T Ki e_k),

which is the same discrete controller (subtract two consecutive samples of the design
law) but needs no trim values: the integrator holding ``u`` supplies them. Saturating the
integrator's own state is the anti-windup: the integrator can never hold more than the
actuator gives. Gains scheduled on the speed keep the linearization property, because
the scheduled gains multiply differences that vanish at every equilibrium.

The closed loop (:func:`simulate_closed_loop`) is a sampled-data simulation in C++: the
full nonlinear model integrated by CVODE between the samples under a zero-order hold, the
D controller at each sample, optional sensor noise and wind, reproducible from a seed.
"""
from .design import (  # noqa: F401
    DEFAULT_INTEGRATOR_SCALES, DEFAULT_LIMIT, DEFAULT_STATE_SCALES, TRACKED, UNFED_STATES,
    Controller, LoopCrossover, LQController, ScheduledController, design_lq, design_scheduled, load_core,
)
from ._loops import augmented as _augmented  # noqa: F401  (the augmented plant, for the tests)
from .margins import extend_to, loop_crossovers  # noqa: F401
from .closed_loop import (  # noqa: F401
    ACCURACY_PRESETS, ClosedLoopResult, accuracy_options, closed_loop_atol, simulate_closed_loop,
)
