"""SimModHeli: first-principles flight dynamics of model-scale helicopters.

The compiled core (``simmodheli._core``) holds the models and the integrators (SUNDIALS
CVODE and ARKODE); the Python package holds the analyses.
"""
from ._interrupts import quiet_while_loading as _quiet_while_loading

_quiet_while_loading()  # first: a Ctrl-C while `simmodheli ...` starts exits 130, no traceback

from . import _core
from ._core import (
    RIGID_BODY_STATE_NAMES,
    STANDARD_GRAVITY,
    CvodeIntegrator,
    Integrator,
    IntegratorOptions,
    RigidBody,
    SolverError,
    euler_rate_matrix,
    rotation_body_to_earth,
)
from .cmake_dir import get_cmake_dir
from .helicopter import Helicopter, Simulator, simulate
from .integrate import ERK_TABLES, METHODS, integrate, simulate_rigid_body
from .parameters import Parameters, available_presets, load_preset
from .results import SimulationResult
from .servos import ServoModel
from .trim import TrimError, TrimPoint
from . import control, maneuvers, wind  # noqa: E402  (the control design and closed loop)
from . import batch, montecarlo, sweep  # noqa: E402  (many runs: Monte Carlo, sweeps)
from ._version import __version__  # noqa: E402

__all__ = [
    "__version__",
    "batch",
    "control",
    "maneuvers",
    "montecarlo",
    "sweep",
    "wind",
    "Helicopter",
    "Simulator",
    "TrimError",
    "TrimPoint",
    "simulate",
    "RIGID_BODY_STATE_NAMES",
    "STANDARD_GRAVITY",
    "CvodeIntegrator",
    "ERK_TABLES",
    "Integrator",
    "IntegratorOptions",
    "METHODS",
    "Parameters",
    "RigidBody",
    "ServoModel",
    "SimulationResult",
    "SolverError",
    "available_presets",
    "euler_rate_matrix",
    "get_cmake_dir",
    "integrate",
    "load_preset",
    "rotation_body_to_earth",
    "simulate_rigid_body",
]
