"""The layers of the library, bottom up, in C++ and in Python: the one table that
tests/python/test_layers.py checks every import and include against (a module may use its
own layer and those below it, never one above) and that docs/development.md's module map
is generated from (tools/docs_numbers.py, block ``module-map``).

A new module or header folder is placed here first; the test fails naming any that is not.
"""
from __future__ import annotations

from typing import NamedTuple, Tuple


class Layer(NamedTuple):
    name: str
    members: Tuple[str, ...]  # Python: module or package names under simmodheli; C++: folders
    role: str


#: Python, bottom up (the modules of python/simmodheli; a package stands for its modules).
PYTHON_LAYERS = (
    Layer("foundation", ("_core", "_check", "_equality", "_interrupts", "_io", "_plotting", "_tables", "_version",
                         "_solver_settings", "_disturbances", "_accuracy_groups", "_parameter_keys", "_dataset",
                         "cmake_dir"),
          "the compiled core and the private helpers every module shares: argument checks, capped reads "
          "and atomic writes, the state and option tables, the names and units of Datasets, solver settings, "
          "a run's noise and wind draws, matplotlib's backend, where the installed C++ package is"),
    Layer("components", ("parameters", "mass_properties", "servos", "ground", "wind", "results", "maneuvers"),
          "airframe parameters and presets, the Python sides of the components, wind, manoeuvres, "
          "the result container"),
    Layer("model", ("integrate", "trim", "linear", "helicopter"),
          "the helicopter: simulation, trim, linearization and modes"),
    Layer("analysis", ("control",), "the LQ design, its loop analysis and the closed loop"),
    Layer("batch", ("batch", "sweep", "uncertainty", "montecarlo"),
          "many runs: the batch runner and executors, sweeps, uncertainty, Monte Carlo"),
    Layer("applications", ("sysid", "envs", "interop", "reproduce", "reproduce_control", "demo"),
          "system identification, reinforcement-learning environments, the FMU, the paper's "
          "reproduction, the rigid-body demonstration"),
    Layer("cli", ("cli",), "the command line: one module per command and what they share"),
    Layer("package", ("__init__", "__main__"), "the package's public names and `python -m simmodheli`"),
)

#: C++, bottom up (the folders of cpp/include/simmodheli and cpp/src; "." the files at the top).
CPP_LAYERS = (
    Layer("base", (".", "detail"), "errors, automatic differentiation, capped reads"),
    Layer("numerics", ("numerics",), "the ODE system interface, the integrators and their factory, the phi "
                                     "functions, the SUNDIALS glue"),
    Layer("parameters", ("parameters",), "the airframe's parameters: HelicopterParameters, its field table "
                                         "(keys, units, physical ranges) and the X-Cell 60 of the C++ tests"),
    Layer("components", ("components",), "one physical component per file: rotor, bar, fuselage, fins, "
                                         "drivetrain, servos, landing gear, atmosphere, turbulence"),
    Layer("model", ("model",), "the helicopter: options, state layout, derivatives"),
    Layer("simulation", ("simulation",), "the helicopter ODE, simulators, accuracy presets and the solver "
                                         "settings"),
    Layer("analysis", ("analysis", "control"), "trim, the sampled-data controller and the closed loop"),
    Layer("batch", ("batch",), "many runs on a thread pool, vectorized environments"),
    Layer("interop", ("interop",), "the FMU"),
)


def layer_index(layers, member: str) -> int:
    """The index of the layer holding ``member`` (ValueError naming an unplaced one)."""
    for k, layer in enumerate(layers):
        if member in layer.members:
            return k
    raise ValueError(f"{member!r} is in no layer of tools/layers.py: place it there")
