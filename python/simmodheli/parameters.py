"""Helicopter parameter sets: immutable, validated, documented.

A :class:`Parameters` holds one complete set of the keys of the C++ struct
``simmodheli::HelicopterParameters`` (SI units, radians), validated by the C++
``HelicopterParameters::validate()`` so that C++ and Python refuse exactly the same sets.
Sets come from the presets shipped with the package (:func:`load_preset`), from TOML files
(:meth:`Parameters.from_toml`) or from a complete set of keyword arguments; a partial
change is made with :meth:`Parameters.replace`::

    p = load_preset("xtreme").replace(mass=9.0)
    p.mass, p["mass"], p.notes["mass"]

TOML format: each key either plain, ``mass = 8.2``, or as an inline table
``mass = { value = 8.2, unit = "kg", source = "published", note = "..." }`` where source is
one of :data:`SOURCES`. A partial file starts from a preset (or another file, relative to
this one) and changes some keys::

    base = "xtreme"
    mass = 9.0
    mr_omega = { value = 150.0, note = "slowed down" }

Every error names the file; files over 1 MiB (:data:`MAX_TOML_BYTES`), text that is not
UTF-8, duplicate keys and values of the wrong type are refused.

Mixer semantics: the blade cyclic pitch is theta1 = c1*sigma + c2*(flybar flapping rotated
90 deg), c1 = mixer_l1/(mixer_l1+mixer_l2), c2 = mixer_l2/(mixer_l1+mixer_l2) *
mixer_flybar_arm/mixer_pitch_horn; mixer_l1 = 0 is a pure Hiller system. The flybar
flapping inertia per paddle (as the main rotor's I_beta is per blade) is
I_beta_f = m_f*(R1^2 + R1*R2 + R2^2)/3 + flybar_rod_inertia/2 and its Lock number
gamma_f = rho*c_f*a_0f*(R2^4 - R1^4)/I_beta_f (eq. 23).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Dict, Iterator, List, Mapping, NamedTuple, Optional, Tuple

from . import _check, _core
from ._io import read_toml
# KEYS: the keys, in the declaration order of the C++ struct; UNITS: key -> unit ("" for
# dimensionless). Read once, in _parameter_keys, with the other modules that check keys.
from ._parameter_keys import INT_KEYS as _INT_KEYS, KEYS, UNITS
from ._parameter_keys import unknown_key_message as _unknown_key_message

__all__ = ["Parameters", "Range", "MAX_TOML_BYTES", "load_preset", "load_airframe", "available_presets", "SOURCES", "KEYS", "UNITS", "RANGES"]

#: The allowed values of ``source`` in a TOML file.
SOURCES = ("published", "public-spec", "identified", "implied-by-paper", "estimated", "calibrated")


class Range(NamedTuple):
    """The physical range of a parameter in its unit: ``min <= v <= max``, strict at an
    open end. ``str(r)`` is interval notation, e.g. ``(0.0, 500.0]``."""

    min: float
    max: float
    min_open: bool
    max_open: bool

    def __contains__(self, value: object) -> bool:  # type: ignore[override]
        try:
            v = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError, OverflowError):
            return False
        return (v > self.min if self.min_open else v >= self.min) and \
            (v < self.max if self.max_open else v <= self.max)

    def __str__(self) -> str:
        return f"{'(' if self.min_open else '['}{self.min!r}, {self.max!r}{')' if self.max_open else ']'}"


#: key -> :class:`Range`, the physical range that ``validate()`` enforces (C++ table
#: ``HelicopterParameters::fields()``).
RANGES: Dict[str, Range] = {
    k: Range(int(lo), int(hi), a, b) if k in _INT_KEYS else Range(lo, hi, a, b)
    for k, (lo, hi, a, b) in _core.HelicopterParameters.ranges().items()}
_DIMENSIONLESS = ("", "-", "1")
#: Largest parameter file read (a real one is ~15 kB): /dev/zero or a 50 MB file fails fast.
MAX_TOML_BYTES = 1 << 20
_MAX_BASE_DEPTH = 8
_PRESET_DIR = Path(__file__).resolve().parent / "presets"


def _check_keys(keys, where: str = "") -> None:
    for k in keys:
        if k not in UNITS:
            raise ValueError(_unknown_key_message(k, where))


def _coerce(key: str, value: Any) -> Any:
    """The value as the field's Python type (int or float); ValueError naming key and value."""
    if isinstance(value, bool) or isinstance(value, (str, bytes)):
        raise ValueError(f"HelicopterParameters: {key} = {value!r} is invalid: "
                         f"must be {'an integer' if key in _INT_KEYS else 'a real number'}")
    if key in _INT_KEYS:
        if isinstance(value, int):
            if value not in RANGES[key]:
                raise ValueError(f"HelicopterParameters: {key} = {value!r} is invalid: must be an integer "
                                 f"in {RANGES[key]}")
            return int(value)
        try:
            f = float(value)
        except (TypeError, ValueError):
            f = math.nan
        if math.isfinite(f) and f == int(f) and f in RANGES[key]:
            return int(f)
        raise ValueError(f"HelicopterParameters: {key} = {value!r} is invalid: must be an integer "
                         f"in {RANGES[key]}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"HelicopterParameters: {key} = {value!r} is invalid: "
                         "must be a real number") from None


#: The default airframe: the preset that ``Parameters()``, ``Helicopter()``, the command
#: line, the FMU and the C++ ``HelicopterParameters{}`` (tools/generate_default_parameters.py)
#: all fly. docs/airframes.md says why it is the one.
DEFAULT_AIRFRAME = "xtreme"


class Parameters(Mapping[str, Any]):
    """An immutable, validated, complete set of helicopter parameters (SI units, radians).

    ``Parameters()`` is the default airframe (:data:`DEFAULT_AIRFRAME`, its notes and sources
    included); ``Parameters(**values)`` needs every key (:data:`KEYS`); for a partial set
    start from a preset: ``load_preset("xtreme").replace(mass=9.0)``. Values are read as attributes
    (``p.mass``) or items (``p["mass"]``); ``notes``, ``sources`` and ``units`` say where
    each value comes from. Equality compares the values only.
    """

    __slots__ = ("_values", "_notes", "_sources")

    def __init__(self, *, _notes: Optional[Mapping[str, str]] = None,
                 _sources: Optional[Mapping[str, str]] = None, **values: Any) -> None:
        if not values and _notes is None and _sources is None:
            default = load_preset(DEFAULT_AIRFRAME)
            values, _notes, _sources = dict(default._values), default._notes, default._sources
        _check_keys(values)
        missing = [k for k in KEYS if k not in values]
        if missing:
            raise ValueError(
                f"incomplete parameter set: missing {', '.join(missing)} (build a partial set "
                "with load_preset(...).replace(...))")
        self._set({k: _coerce(k, values[k]) for k in KEYS},
                  {k: str(v) for k, v in (_notes or {}).items() if k in values},
                  {k: str(v) for k, v in (_sources or {}).items() if k in values})

    def _set(self, vals: Dict[str, Any], notes: Dict[str, str], sources: Dict[str, str]) -> None:
        """Validate a complete set of coerced values (every key of KEYS, in order) and keep it."""
        core = _core.HelicopterParameters.from_dict(vals, validate=False)
        core.validate()  # ValueError "HelicopterParameters: <key> = <value> is invalid: <rule>"
        object.__setattr__(self, "_values", vals)
        object.__setattr__(self, "_notes", notes)
        object.__setattr__(self, "_sources", sources)

    # --- construction -------------------------------------------------------------------
    @classmethod
    def from_toml(cls, path) -> "Parameters":
        """Read a complete set from a TOML file (plain ``key = value`` or inline tables
        ``key = { value = ..., unit = "...", source = "...", note = "..." }``)."""
        return cls._from_file(_check.path("path", path), 0)

    @classmethod
    def _from_file(cls, path: Path, depth: int) -> "Parameters":
        data = _read_toml(path)
        where = f" in {path}"
        base = data.pop("base", None)
        if base is None:
            return cls._from_mapping(data, where=where)
        if not isinstance(base, str):
            raise ValueError(f"{path}: base = {base!r} must be a preset name ({', '.join(available_presets())}) "
                             "or the path of a parameter file")
        if depth >= _MAX_BASE_DEPTH:
            raise ValueError(f"{path}: base = {base!r}: more than {_MAX_BASE_DEPTH} levels of base files")
        if base.strip().lower() in available_presets():
            start = load_preset(base)
        else:
            base_path = (path.parent / base) if not Path(base).is_absolute() else Path(base)
            if not base_path.is_file():
                raise ValueError(f"{path}: base = {base!r} is neither a preset ({', '.join(available_presets())}) "
                                 f"nor a file")
            start = cls._from_file(base_path, depth + 1)
        values, notes, sources = _parse_entries(data, where)
        merged = dict(start._values)
        merged.update(values)
        notes = {**{k: v for k, v in start._notes.items() if k not in values}, **notes}
        sources = {**{k: v for k, v in start._sources.items() if k not in values}, **sources}
        try:
            return cls(_notes=notes, _sources=sources, **merged)
        except ValueError as exc:
            raise ValueError(f"{exc}{where}") from None

    @classmethod
    def _from_mapping(cls, data: Mapping[str, Any], where: str = "") -> "Parameters":
        values, notes, sources = _parse_entries(data, where)
        try:
            return cls(_notes=notes, _sources=sources, **values)
        except ValueError as exc:
            if where:
                raise ValueError(f"{exc}{where}") from None
            raise

    def replace(self, **changes: Any) -> "Parameters":
        """A new validated set with some values changed; the changed keys lose their notes."""
        _check_keys(changes, " in replace()")
        values = dict(self._values)  # already coerced: only the changes need it (a Monte Carlo checks every draw)
        values.update({k: _coerce(k, v) for k, v in changes.items()})
        out = Parameters.__new__(Parameters)
        out._set(values, {k: v for k, v in self._notes.items() if k not in changes},
                 {k: v for k, v in self._sources.items() if k not in changes})
        return out

    # --- output -------------------------------------------------------------------------
    def to_toml(self, path) -> None:
        """Write the set as TOML (inline tables with value, unit, source, note)."""
        lines = ["# SimModHeli helicopter parameters: SI units, radians.",
                 "# key = { value, unit, source, note }; source is one of "
                 + ", ".join(SOURCES) + "."]
        for key in KEYS:
            fields = [f"value = {_toml_value(self._values[key])}",
                      f"unit = {_toml_string(UNITS[key] or '-')}"]
            if key in self._sources:
                fields.append(f"source = {_toml_string(self._sources[key])}")
            if key in self._notes:
                fields.append(f"note = {_toml_string(self._notes[key])}")
            lines.append(f"{key} = {{ {', '.join(fields)} }}")
        Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")

    def to_core(self) -> "_core.HelicopterParameters":
        """A fresh, validated C++ struct (``simmodheli._core.HelicopterParameters``)."""
        return _core.HelicopterParameters.from_dict(self._values, validate=True)

    def as_dict(self) -> Dict[str, Any]:
        """A copy of the values, key -> value, in key order."""
        return dict(self._values)

    def keys(self):  # type: ignore[override]
        """The keys, in the declaration order of the C++ struct."""
        return list(KEYS)

    @property
    def notes(self) -> Dict[str, str]:
        """key -> note saying where the value comes from (where known)."""
        return dict(self._notes)

    @property
    def sources(self) -> Dict[str, str]:
        """key -> source category (one of :data:`SOURCES`, where known)."""
        return dict(self._sources)

    @property
    def units(self) -> Dict[str, str]:
        """key -> unit ("" for dimensionless)."""
        return dict(UNITS)

    @property
    def ranges(self) -> Dict[str, Range]:
        """key -> :class:`Range`, the physical range of each value (in its unit)."""
        return dict(RANGES)

    # --- mapping and attribute access ---------------------------------------------------
    def __getitem__(self, key: str) -> Any:
        try:
            return self._values[key]
        except KeyError:
            raise KeyError(_unknown_key_message(key, "")) from None

    def __iter__(self) -> Iterator[str]:
        return iter(KEYS)

    def __len__(self) -> int:
        return len(KEYS)

    def __getattr__(self, name: str) -> Any:
        values = object.__getattribute__(self, "_values")
        if name in values:
            return values[name]
        raise AttributeError(_unknown_key_message(name, ""))

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"Parameters are immutable; use replace({name}=...)")

    def __delattr__(self, name: str) -> None:
        raise AttributeError("Parameters are immutable")

    def __dir__(self) -> List[str]:
        return sorted(set(super().__dir__()) | set(KEYS))

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Parameters):
            return self._values == other._values
        return NotImplemented

    def __ne__(self, other: object) -> bool:
        eq = self.__eq__(other)
        return eq if eq is NotImplemented else not eq

    def __hash__(self) -> int:
        return hash(tuple(self._values[k] for k in KEYS))

    def __repr__(self) -> str:
        return "Parameters(" + ", ".join(f"{k}={self._values[k]!r}" for k in KEYS) + ")"

    def __reduce__(self):
        return (_rebuild, (self._values, self._notes, self._sources))


def _read_toml(path: Path) -> Dict[str, Any]:
    """The TOML table of a parameter file; every error a ValueError naming the file (an
    OSError, e.g. a missing file, is raised as it is: it names the file)."""
    return read_toml(path, MAX_TOML_BYTES, "a parameter file")


def _parse_entries(data: Mapping[str, Any], where: str) -> Tuple[Dict[str, Any], Dict[str, str], Dict[str, str]]:
    """(values, notes, sources) of the entries of a parameter table; ValueError naming the
    key, the field and ``where`` (" in <file>")."""
    values: Dict[str, Any] = {}
    notes: Dict[str, str] = {}
    sources: Dict[str, str] = {}
    _check_keys(data, where)
    for key, entry in data.items():
        if isinstance(entry, Mapping):
            extra = set(entry) - {"value", "unit", "source", "note"}
            if extra:
                raise ValueError(f"parameter {key!r}{where}: unknown field(s) {sorted(extra)} "
                                 "(allowed: value, unit, source, note)")
            if "value" not in entry:
                raise ValueError(f"parameter {key!r}{where}: the table has no 'value'")
            for name in ("unit", "source", "note"):
                if name in entry and not isinstance(entry[name], str):
                    raise ValueError(f"parameter {key!r}{where}: {name} = {entry[name]!r} must be a string")
            unit = entry.get("unit")
            if unit is not None:
                expected = UNITS[key]
                ok = (unit in _DIMENSIONLESS) if expected == "" else (unit == expected)
                if not ok:
                    raise ValueError(f"parameter {key!r}{where}: unit {unit!r} is not the "
                                     f"expected {expected or '-'!r} (values are SI, radians)")
            source = entry.get("source")
            if source is not None:
                if source not in SOURCES:
                    raise ValueError(f"parameter {key!r}{where}: source {source!r} is not one "
                                     f"of {', '.join(SOURCES)}")
                sources[key] = source
            if "note" in entry:
                notes[key] = entry["note"]
            values[key] = entry["value"]
        else:
            values[key] = entry
        if key in _INT_KEYS and isinstance(values[key], float):
            raise ValueError(f"HelicopterParameters: {key} = {values[key]!r} is invalid: must be an integer "
                             f"in {RANGES[key]} (write it without a decimal point){where}")
    return values, notes, sources


def _rebuild(values, notes, sources) -> Parameters:
    return Parameters(_notes=notes, _sources=sources, **values)


def _toml_value(v: Any) -> str:
    if isinstance(v, int):
        return str(v)
    return repr(float(v))  # shortest round-trip form, valid TOML (finite values only)


def _toml_string(s: str) -> str:
    out = ['"']
    for ch in s:
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def available_presets() -> List[str]:
    """The names of the presets shipped with the package."""
    return sorted(p.stem for p in _PRESET_DIR.glob("*.toml"))


def load_preset(name: str) -> Parameters:
    """A preset airframe by name (case-insensitive): "xtreme" (:data:`DEFAULT_AIRFRAME`, the
    Vario X-Treme as Cunha & Silvestre 2003 model it, estimated) or "xcell60" (MIT X-Cell
    60 SE, Gavrilets 2015 Table 15.1)."""
    available = available_presets()
    key = str(name).strip().lower()
    if key not in available:
        raise ValueError(f"load_preset: name = {name!r} is not a preset; available presets: {', '.join(available)}")
    return Parameters.from_toml(_PRESET_DIR / f"{key}.toml")


def load_airframe(preset, option: str = "--preset") -> Parameters:
    """Parameters from a preset name or the path of a TOML file (``base = "xtreme"`` plus
    changed keys is a partial file over a preset), as every command's ``--preset`` takes
    them; ``option`` names the argument in the ValueError for a bad one."""
    text = str(preset)
    if text.strip().lower() in available_presets():
        return load_preset(text)
    path = Path(text)
    if path.suffix.lower() == ".toml" or path.exists():
        if not path.is_file():
            raise ValueError(f"{option} {text}: no such file")
        return Parameters.from_toml(path)
    raise ValueError(f"{option} {text!r} is neither a preset ({', '.join(available_presets())}) nor a TOML file")
