"""Result objects shaped like scipy's: ``t``, states ``x`` shaped (n_states, n_times)."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Optional, Sequence

import numpy as np

from ._equality import dataclass_eq


@dataclass(repr=False)
class SimulationResult:
    """Output of a simulation.

    ``to_xarray()`` gives the run as an ``xarray.Dataset`` over ``time``, its variables named,
    with units and long names, as in the Monte Carlo and sweep Datasets (one table,
    ``simmodheli._dataset``); ``to_dataframe()`` as a pandas DataFrame indexed by time.

    Attributes
    ----------
    t : (n_times,) array of output times [s].
    x : (n_states, n_times) array of states.
    state_names : names of the rows of ``x``; ``result["theta"]`` gives a row by name.
    success, message : whether the integration reached the end, and the solver's message.
    stats : the solver counters (steps, rhs_evals, jac_evals, error_test_failures, ...).
    extras : the other series by name (e.g. the inputs ``theta0``... and ``inputs``).
    input_names : the names of the input series among the extras (a model's run).
    attrs : what made the run (the model, the method...), the Dataset's attributes.
    """

    t: np.ndarray
    x: np.ndarray
    state_names: Sequence[str]
    success: bool = True
    message: str = ""
    stats: Dict[str, int] = field(default_factory=dict)
    extras: Dict[str, np.ndarray] = field(default_factory=dict)
    input_names: Sequence[str] = ()
    attrs: Dict[str, Any] = field(default_factory=dict)

    __eq__ = dataclass_eq
    #: The title of the Dataset.
    DATASET_TITLE = "SimModHeli simulation"
    #: Extras that are not series over time (whatever their length).
    NOT_SERIES: frozenset = frozenset()

    def __repr__(self) -> str:
        # One line: the arrays are a result's bulk (the generated repr printed hundreds of
        # lines, also for a bound method such as ``r.index`` typed at a prompt).
        return f"{type(self).__name__}({self._summary()})"

    def _summary(self) -> str:
        span = f"t = {self.t[0]:g}..{self.t[-1]:g} s" if self.t.size else "no samples"
        status = "success" if self.success else f"failed: {self.message}"
        return f"{span}, {self.t.size} samples, {len(self.state_names)} states; {status}"

    def to_xarray(self):
        """The run as an ``xarray.Dataset`` over ``time`` (see the class docstring)."""
        from . import _dataset

        xr = _dataset.require("xarray", f"{type(self).__name__}.to_xarray()")
        data, coords = self._dataset_variables()
        return xr.Dataset(data, coords=coords, attrs=_dataset.dataset_attrs(self.DATASET_TITLE, **self.attrs))

    def to_dataframe(self):
        """The run as a pandas DataFrame indexed by time [s]: a column per series of
        :meth:`to_xarray`, named as there (a series over a second dimension as
        ``<name>_<label>``, e.g. ``saturated_theta0``), the units in ``df.attrs["units"]``."""
        from . import _dataset

        return _dataset.frame(self.to_xarray())

    def _dataset_variables(self):
        """(data variables, coordinates) of :meth:`to_xarray`: the states, the inputs, any
        other series of one value per sample, and success, message and steps."""
        from . import _dataset

        data: Dict[str, Any] = {s: ("time", self.x[j], _dataset.state_attrs(s)) for j, s in enumerate(self.state_names)}
        for name in self.input_names:
            data[name] = ("time", np.asarray(self.extras[name]), _dataset.input_attrs(name))
        for name, v in self.extras.items():
            v = np.asarray(v)
            if name not in data and name not in self.NOT_SERIES and v.shape == self.t.shape:
                data[name] = ("time", v)
        data["success"] = ((), bool(self.success), _dataset.metric_attrs("success"))
        data["message"] = ((), str(self.message), _dataset.metric_attrs("message"))
        data["steps"] = ((), int(self.stats.get("steps", 0)), _dataset.metric_attrs("steps"))
        return data, {"time": _dataset.time_coord(self.t)}

    @property
    def nfev(self) -> int:
        """Right-hand-side evaluations (scipy's name)."""
        return int(self.stats.get("rhs_evals", 0) + self.stats.get("rhs_evals_for_jacobian", 0))

    @property
    def njev(self) -> int:
        """Jacobian evaluations (scipy's name)."""
        return int(self.stats.get("jac_evals", 0))

    @property
    def nsteps(self) -> int:
        return int(self.stats.get("steps", 0))

    def index(self, name: str) -> int:
        try:
            return list(self.state_names).index(name)
        except ValueError:
            raise KeyError(f"no state named {name!r}; states are {list(self.state_names)}") from None

    def __getitem__(self, name: str) -> np.ndarray:
        # States first: an extra never shadows a state of the same name.
        if name in self.state_names:
            return self.x[self.index(name)]
        if name in self.extras:
            return self.extras[name]
        raise KeyError(f"no state or output named {name!r}; states are {list(self.state_names)}, "
                       f"outputs {sorted(self.extras)}")

    @classmethod
    def from_solution(cls, sol, state_names: Optional[Sequence[str]] = None) -> "SimulationResult":
        x = np.asarray(sol.x)
        names = list(state_names) if state_names is not None else [f"x{i}" for i in range(x.shape[0])]
        return cls(
            t=np.asarray(sol.t),
            x=x,
            state_names=names,
            success=bool(sol.success),
            message=str(sol.message),
            stats=sol.stats.as_dict(),
        )
