"""Parameter uncertainty: a distribution for each uncertain airframe parameter, drawn
about a nominal :class:`~simmodheli.Parameters` set.

The specification is a dict from parameter name to a distribution of its offset from
the nominal value::

    spec = {
        "mass": {"dist": "normal", "std": 0.05, "relative": True},        # 5 % (1 sigma)
        "mr_omega": {"dist": "uniform", "low": -0.03, "high": 0.03, "relative": True},
        "fus_cg_x": {"dist": "normal", "std": 0.005},                     # +-5 mm, absolute
    }

* ``"dist": "normal"``: offset ~ N(``mean`` (default 0), ``std``); with ``"truncate": k``
  draws beyond k standard deviations of the mean are redrawn (a truncated normal). k must
  be at least :data:`MIN_TRUNCATE` (0.01: 0.8 % of the draws kept), so that the redraws,
  bounded at :data:`MAX_REDRAWS`, find one inside (the chance that they do not is below
  1e-34); a narrower band is a uniform distribution to within 0.005 % of its density.
* ``"dist": "uniform"``: offset ~ U(``low``, ``high``).
* ``"relative": True``: the offset is a fraction of the nominal value, value = nominal *
  (1 + offset); ``False`` (the default): in the parameter's own unit, value = nominal +
  offset.

A draw uses the generator once per entry, in the order of the spec (a truncated normal
redraws until it is inside), so the same seed gives the same airframes. A draw that the
parameter validation refuses (e.g. a negative mass) raises ValueError naming the
parameter, its value and the rule: widen the nominal margin or truncate the
distribution; nothing is clipped.

Used by :mod:`simmodheli.envs` (domain randomisation) and meant for the Monte Carlo
runs.
"""
from __future__ import annotations

import math
from typing import Any, Dict, Mapping, Tuple

import numpy as np

from ._parameter_keys import INT_KEYS, KEYS, unknown_key_message
from .parameters import Parameters

__all__ = ["Uncertainty", "DISTRIBUTIONS", "MIN_TRUNCATE", "MAX_REDRAWS"]

#: Narrowest truncation [standard deviations]: a fraction erf(k / sqrt 2) = 0.8 % of the draws kept.
MIN_TRUNCATE = 0.01
#: Redraws of a truncated normal at most: (1 - 0.008)^10000 < 1e-34 at MIN_TRUNCATE.
MAX_REDRAWS = 10_000

#: The distribution names and their keys (required, optional).
DISTRIBUTIONS: Dict[str, Tuple[Tuple[str, ...], Tuple[str, ...]]] = {
    "normal": (("std",), ("mean", "truncate", "relative")),
    "uniform": (("low", "high"), ("relative",)),
}


def _number(name: str, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"uncertainty[{name!r}][{key!r}] = {value!r} must be a real number")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"uncertainty[{name!r}][{key!r}] = {value!r} is not finite")
    return v


class _Entry:
    __slots__ = ("name", "dist", "relative", "a", "b", "truncate")

    def __init__(self, name: str, spec: Any):
        if name not in KEYS:
            raise ValueError(unknown_key_message(name, " in the uncertainty specification"))
        if name in INT_KEYS:
            raise ValueError(f"uncertainty[{name!r}]: {name} is an integer parameter and cannot be drawn "
                             f"from a continuous distribution")
        if not isinstance(spec, Mapping):
            raise ValueError(f"uncertainty[{name!r}] = {spec!r}: expected a dict such as "
                             f"{{'dist': 'normal', 'std': 0.05, 'relative': True}}")
        dist = spec.get("dist")
        if dist not in DISTRIBUTIONS:
            raise ValueError(f"uncertainty[{name!r}]['dist'] = {dist!r}: expected one of {sorted(DISTRIBUTIONS)}")
        required, optional = DISTRIBUTIONS[dist]
        for key in spec:
            if key != "dist" and key not in required and key not in optional:
                raise ValueError(f"uncertainty[{name!r}]: unknown key {key!r} for a {dist} distribution "
                                 f"(keys: {', '.join(('dist',) + required + optional)})")
        for key in required:
            if key not in spec:
                raise ValueError(f"uncertainty[{name!r}]: a {dist} distribution needs {key!r}")
        relative = spec.get("relative", False)
        if not isinstance(relative, (bool, np.bool_)):
            raise ValueError(f"uncertainty[{name!r}]['relative'] = {relative!r} must be True or False")
        self.name, self.dist, self.relative, self.truncate = name, dist, bool(relative), None
        if dist == "normal":
            self.a = _number(name, "mean", spec.get("mean", 0.0))
            self.b = _number(name, "std", spec["std"])
            if self.b < 0:
                raise ValueError(f"uncertainty[{name!r}]['std'] = {self.b} must be >= 0")
            if "truncate" in spec and spec["truncate"] is not None:
                k = _number(name, "truncate", spec["truncate"])
                if not k >= MIN_TRUNCATE:
                    kept = math.erf(k / math.sqrt(2.0)) if k > 0 else 0.0
                    raise ValueError(f"uncertainty[{name!r}]['truncate'] = {k:g} standard deviations keeps a "
                                     f"fraction {kept:.3g} of the draws, so the redraws cannot be bounded; it must "
                                     f"be >= {MIN_TRUNCATE:g} (for a narrower band use a uniform distribution)")
                self.truncate = k
        else:
            self.a = _number(name, "low", spec["low"])
            self.b = _number(name, "high", spec["high"])
            if self.a > self.b:
                raise ValueError(f"uncertainty[{name!r}]: low = {self.a} is above high = {self.b}")

    def offset(self, rng: np.random.Generator) -> float:
        if self.dist == "uniform":
            return float(rng.uniform(self.a, self.b))
        for _ in range(MAX_REDRAWS):
            z = float(rng.standard_normal())
            if self.truncate is None or abs(z) <= self.truncate:
                return self.a + self.b * z
        raise ValueError(f"uncertainty[{self.name!r}]: no draw within truncate = {self.truncate:g} standard "
                         f"deviations in {MAX_REDRAWS} tries")

    def value(self, nominal: float, offset: float) -> float:
        return nominal * (1.0 + offset) if self.relative else nominal + offset

    def offset_range(self) -> Tuple[float, float]:
        """The offsets a draw can take (+-inf for an untruncated normal)."""
        if self.dist == "uniform":
            return self.a, self.b
        k = math.inf if self.truncate is None else self.truncate
        if self.b == 0.0:
            return self.a, self.a
        return self.a - k * self.b, self.a + k * self.b

    def describe(self) -> str:
        unit = " (relative)" if self.relative else ""
        if self.dist == "uniform":
            return f"{self.name}: uniform offset in [{self.a:g}, {self.b:g}]{unit}"
        trunc = f", truncated at {self.truncate:g} sigma" if self.truncate else ""
        return f"{self.name}: normal offset, mean {self.a:g}, std {self.b:g}{trunc}{unit}"


class Uncertainty:
    """Distributions of airframe parameters about ``nominal`` (see the module docstring for
    the form of ``spec``). ``sample(rng)`` draws one :class:`Parameters` set."""

    def __init__(self, spec: Mapping[str, Any], nominal: Parameters):
        if not isinstance(nominal, Parameters):
            raise ValueError(f"nominal must be a simmodheli.Parameters, got {type(nominal).__name__}")
        if not isinstance(spec, Mapping):
            raise ValueError(f"the uncertainty specification must be a dict name -> distribution, got "
                             f"{type(spec).__name__}")
        self._nominal = nominal
        self._entries = [_Entry(str(name), s) for name, s in spec.items()]

    @property
    def nominal(self) -> Parameters:
        return self._nominal

    @property
    def names(self) -> Tuple[str, ...]:
        """The uncertain parameters, in the order they are drawn."""
        return tuple(e.name for e in self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def value_range(self, name: str) -> Tuple[float, float]:
        """(low, high): the values a draw of parameter ``name`` can take and the parameter
        validation accepts (the nominal value for a parameter that is not drawn); a draw
        outside the parameter's physical range is refused, never used."""
        if name not in KEYS:
            raise ValueError(unknown_key_message(name, ""))
        rng = self._nominal.ranges[name]
        nominal = float(self._nominal[name])
        lo = hi = nominal
        for e in self._entries:
            if e.name == name:
                # (a relative offset of a nominal 0 gives 0 whatever its range: nan -> nominal)
                ends = [nominal if math.isnan(v) else v for v in map(lambda o: e.value(nominal, o), e.offset_range())]
                lo, hi = min(ends), max(ends)
        return max(lo, float(rng.min)), min(hi, float(rng.max))

    def sample_values(self, rng: np.random.Generator) -> Dict[str, float]:
        """One draw: the values of the uncertain parameters (not yet validated)."""
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        return {e.name: e.value(float(self._nominal[e.name]), e.offset(rng)) for e in self._entries}

    def sample(self, rng: np.random.Generator) -> Parameters:
        """One validated parameter set; ValueError (naming the parameter) if the draw is
        physically invalid."""
        values = self.sample_values(rng)
        if not values:
            return self._nominal
        try:
            return self._nominal.replace(**values)
        except ValueError as exc:
            raise ValueError(f"a draw of the uncertainty specification is not a valid airframe: {exc}") from None

    def __repr__(self) -> str:
        return "Uncertainty(" + "; ".join(e.describe() for e in self._entries) + ")"
