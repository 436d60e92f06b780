"""How every xarray Dataset of the package names and labels its variables: the Monte Carlo
Dataset, the sweep Dataset and a single run's ``to_xarray()`` (and ``to_dataframe()``) read
their names, units and long names here, so that the same quantity looks the same in each.

States carry the unit of the model's state table (:data:`simmodheli._tables.STATE_UNITS`);
the inputs are blade pitch [rad] but for the throttle (a fraction); the tracked channels
``z psi u v`` have the references ``z_c ...`` and the tracking errors ``e_z ...``
(reference minus the true state, heading wrapped), in the unit of their state.
"""
from __future__ import annotations

from typing import Any, Dict, Optional

from ._tables import STATE_UNITS

#: The unit of each input that is not a blade pitch [rad].
INPUT_UNITS = {"throttle": "1"}
#: The axes of a wind vector (north, east, down), the coordinate of a run's ``wind``.
NED = ("north", "east", "down")


def input_unit(name: str) -> str:
    return INPUT_UNITS.get(name, "rad")


def _attrs(units: Optional[str], long_name: str) -> Dict[str, str]:
    return {"long_name": long_name} if units is None else {"units": units, "long_name": long_name}


def state_attrs(name: str, what: str = "state") -> Dict[str, str]:
    """A state's attributes (no ``units`` for a name outside the model's state table, e.g.
    the ``x0``... of a generic :func:`simmodheli.integrate`)."""
    return _attrs(STATE_UNITS.get(name), f"{what} {name}")


def input_attrs(name: str, what: str = "command") -> Dict[str, str]:
    return _attrs(input_unit(name), f"{what} {name}")


def reference_attrs(channel: str) -> Dict[str, str]:
    return _attrs(STATE_UNITS[channel], f"reference of {channel}")


def error_attrs(channel: str) -> Dict[str, str]:
    return _attrs(STATE_UNITS[channel], f"tracking error {channel}_c - {channel} (true state)")


#: The attributes of the per-run metrics and counters (a Monte Carlo case, a single run).
METRIC_ATTRS = {
    "saturated": {"long_name": "actuator at a limit"},
    "max_abs_error": {"long_name": "max |reference - true state| over the run"},
    "rms_error": {"long_name": "RMS of reference - true state"},
    "saturation_fraction": {"long_name": "fraction of the samples with the actuator at a limit"},
    "success": {"long_name": "the flight reached its end time"},
    "message": {"long_name": "the run's or the failure's message"},
    "samples": {"long_name": "samples completed"},
    "steps": {"long_name": "integrator steps (CVODE, ARKODE, RK4 or ETDRK4)"},
    "start_inputs": {"units": "rad", "long_name": "inputs at the start (the trim's unless u0 is given)"},
}


def metric_attrs(name: str) -> Dict[str, str]:
    """A copy (xarray keeps the dict it is given)."""
    return dict(METRIC_ATTRS[name])


def time_coord(times) -> tuple:
    return ("time", times, {"units": "s"})


def dataset_attrs(title: str, **more: Any) -> Dict[str, Any]:
    """The attributes every Dataset opens with: its title and the package's version."""
    from ._version import __version__

    return {"title": title, "simmodheli_version": __version__, **more}


def require(module: str, what: str):
    """The module ``module`` (xarray, pandas), or an ImportError saying what needs it and
    how to install it: xarray is one of the package's own dependencies (pandas is one of
    xarray's), so only an installation without them (``pip install --no-deps``) lacks it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise ImportError(f"{what} needs {module}, a dependency of simmodheli (its [project] dependencies, "
                          f"with pandas through xarray) that is not installed here: "
                          f"pip install xarray (or reinstall simmodheli with its dependencies)") from exc


def frame(ds):
    """A time-indexed pandas DataFrame of a single run's Dataset: one column per series of
    ``time`` alone, named as in the Dataset, and ``<variable>_<coordinate>`` (e.g.
    ``saturated_theta0``, ``wind_north``) for a series over ``time`` and one other dimension;
    ``df.attrs`` holds the Dataset's attributes and ``units``, the unit of each column."""
    pd = require("pandas", "to_dataframe()")
    columns: Dict[str, Any] = {}
    units: Dict[str, str] = {}
    for name, var in ds.data_vars.items():
        if var.dims == ("time",):
            columns[name] = var.values
            if "units" in var.attrs:
                units[name] = var.attrs["units"]
        elif len(var.dims) == 2 and var.dims[1] == "time":
            for label, row in zip(ds[var.dims[0]].values, var.values):
                columns[f"{name}_{label}"] = row
                if "units" in var.attrs:
                    units[f"{name}_{label}"] = var.attrs["units"]
    index = pd.Index(ds["time"].values, name="time")
    df = pd.DataFrame(columns, index=index)
    df.attrs = {**ds.attrs, "units": units, "time_units": "s"}
    return df
