"""A flight record: time histories of the actuator inputs, the injected excitation and the
measured outputs, uniformly sampled, with units and metadata; and its CSV schema.

The CSV schema (one file a record, UTF-8, comma-separated):

    # simmodheli flight record 1
    # metadata: {"preset": "xtreme", "axis": "theta1c", ...}      (one line of JSON)
    t [s],theta0 [rad],theta1c [rad],...,p [rad/s],...
    0.000,0.0873,...

The first line names the schema and its version; the second holds the metadata as one line
of JSON; the third is the header, each column ``name [unit]`` in SI units (radians, not
degrees); then one row per sample. ``t [s]`` comes first and is strictly increasing. The
flight-log readers (``simmodheli.sysid.read_log``) produce the same record.
"""
from __future__ import annotations

import csv
import io
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Mapping, Sequence

import numpy as np

from .._io import MAX_NESTING, nesting, write_text_atomic

SCHEMA = "simmodheli flight record"
SCHEMA_VERSION = 1
#: The largest CSV file read (a record of 90 s at 1 kHz with 40 channels is about 60 MB).
MAX_CSV_BYTES = 256 * 1024 * 1024
_HEADER = re.compile(r"^\s*(?P<name>[A-Za-z_][\w.]*)\s*\[(?P<unit>[^\]]*)\]\s*$")


@dataclass
class FlightRecord:
    """Time histories of one flight, uniformly sampled.

    Attributes
    ----------
    t : (n,) sample times [s], strictly increasing.
    channels : each channel's (n,) samples by name: the actuator inputs the rotors receive
        (``theta0``, ``theta1c``, ``theta1s``, ``theta0t``), the injected excitation
        (``excitation_theta1c`` ...), the measured outputs (state names such as ``p`` or
        ``w``, and the body accelerations ``ax``, ``ay``, ``az``).
    units : each channel's unit (SI), by name.
    metadata : what describes the flight: the airframe (``preset``), the trim condition
        (``trim``: speed [m/s], flight_path_angle [rad], turn_rate [rad/s]), the excited
        axis, the sweep's settings, ``input_hold_s`` (the zero-order hold of the inputs, when
        they are a staircase held over each sample: a sampled-data loop's), the seed.
    """

    t: np.ndarray
    channels: Dict[str, np.ndarray]
    units: Dict[str, str] = field(default_factory=dict)
    metadata: Dict[str, object] = field(default_factory=dict)

    def __post_init__(self):
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size < 2:
            raise ValueError(f"FlightRecord: t must be a 1-D array of at least 2 times, got shape {t.shape}")
        if not np.all(np.isfinite(t)):
            bad = int(np.argmax(~np.isfinite(t)))
            raise ValueError(f"FlightRecord: t[{bad}] = {t[bad]} is not finite")
        dt = np.diff(t)
        if np.any(dt <= 0):
            bad = int(np.argmax(dt <= 0))
            raise ValueError(f"FlightRecord: t is not strictly increasing: t[{bad}] = {t[bad]}, "
                             f"t[{bad + 1}] = {t[bad + 1]}")
        self.t = t
        if not isinstance(self.channels, Mapping) or not self.channels:
            raise ValueError("FlightRecord: channels must be a non-empty dict of name -> samples")
        chans = {}
        for name, values in self.channels.items():
            if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z_][\w.]*", name):
                raise ValueError(f"FlightRecord: channel name {name!r} is not an identifier")
            if name == "t":
                raise ValueError("FlightRecord: 't' is the time, not a channel")
            a = np.asarray(values, dtype=float)
            if a.shape != t.shape:
                raise ValueError(f"FlightRecord: channel {name!r}: expected {t.size} samples, got shape {a.shape}")
            chans[name] = a
        self.channels = chans
        self.units = {str(k): str(v) for k, v in dict(self.units or {}).items()}
        unknown = sorted(set(self.units) - set(chans))
        if unknown:
            raise ValueError(f"FlightRecord: units given for no channel: {unknown}")
        self.metadata = dict(self.metadata or {})

    # --- access ------------------------------------------------------------------------
    def __getitem__(self, name: str) -> np.ndarray:
        if name == "t":
            return self.t
        try:
            return self.channels[name]
        except KeyError:
            raise KeyError(f"no channel named {name!r}; the record has {list(self.channels)}") from None

    def __contains__(self, name: object) -> bool:
        return name in self.channels

    @property
    def names(self) -> tuple:
        """The channel names, in order."""
        return tuple(self.channels)

    @property
    def sample_time(self) -> float:
        """The mean sample interval [s]."""
        return float((self.t[-1] - self.t[0]) / (self.t.size - 1))

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    def unit(self, name: str) -> str:
        return self.units.get(name, "")

    def __repr__(self) -> str:
        return (f"FlightRecord({self.t.size} samples over {self.duration:.4g} s at "
                f"{1.0 / self.sample_time:.4g} Hz, channels {list(self.channels)})")

    def __eq__(self, other) -> bool:
        if not isinstance(other, FlightRecord):
            return NotImplemented
        return (np.array_equal(self.t, other.t) and list(self.channels) == list(other.channels)
                and all(np.array_equal(self.channels[k], other.channels[k]) for k in self.channels)
                and self.units == other.units and self.metadata == other.metadata)

    def check_uniform(self, rtol: float = 1e-6) -> float:
        """The sample interval, after checking that the samples are uniform within ``rtol``
        of it; ValueError naming the first interval that is not."""
        dt = np.diff(self.t)
        h = self.sample_time
        bad = np.flatnonzero(np.abs(dt - h) > rtol * h + 1e-12)
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"the record is not uniformly sampled: t[{i + 1}] - t[{i}] = {dt[i]:.6g} s against "
                             f"a mean interval of {h:.6g} s (resample it, or cut it at the gap)")
        return h

    # --- CSV ---------------------------------------------------------------------------
    def to_csv(self, path) -> Path:
        """Write the record in the CSV schema (module docstring); whole or absent: written
        beside ``path`` and moved into place."""
        path = Path(path)
        buf = io.StringIO()
        buf.write(f"# {SCHEMA} {SCHEMA_VERSION}\n")
        buf.write("# metadata: " + json.dumps(_jsonable(self.metadata), sort_keys=True, allow_nan=False) + "\n")
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["t [s]"] + [f"{k} [{self.units.get(k, '')}]" for k in self.channels])
        data = np.column_stack([self.t] + [self.channels[k] for k in self.channels])
        for row in data:
            w.writerow([repr(float(v)) for v in row])
        write_text_atomic(path, buf.getvalue())
        return path

    @classmethod
    def from_csv(cls, path, max_bytes: int = MAX_CSV_BYTES) -> "FlightRecord":
        """Read a record written by :meth:`to_csv` (or by hand in the same schema).
        ValueError naming the file, the line and what is wrong."""
        path = Path(path)
        try:
            size = path.stat().st_size
        except OSError as exc:
            raise ValueError(f"{path}: cannot read the flight record: {exc.strerror or exc}") from None
        if not path.is_file():
            raise ValueError(f"{path}: not a regular file")
        if size > max_bytes:
            raise ValueError(f"{path}: {size} bytes, more than the {max_bytes} bytes a flight record may have")
        with open(path, "rb") as fh:
            raw = fh.read(max_bytes + 1)
        if len(raw) > max_bytes:
            raise ValueError(f"{path}: more than the {max_bytes} bytes a flight record may have")
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as exc:
            raise ValueError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
        lines = text.splitlines()
        if not lines:
            raise ValueError(f"{path}: empty file, expected a '# {SCHEMA} {SCHEMA_VERSION}' line")
        m = re.fullmatch(rf"#\s*{SCHEMA}\s+(\d+)\s*", lines[0])
        if not m:
            raise ValueError(f"{path}, line 1: expected '# {SCHEMA} {SCHEMA_VERSION}', got {lines[0][:80]!r}")
        if int(m.group(1)) != SCHEMA_VERSION:
            raise ValueError(f"{path}, line 1: schema version {m.group(1)}; this reader knows {SCHEMA_VERSION}")
        if len(lines) < 3 or not lines[1].startswith("# metadata:"):
            raise ValueError(f"{path}, line 2: expected '# metadata: {{...}}' (one line of JSON)")
        deep = False
        try:
            metadata = json.loads(lines[1][len("# metadata:"):])
        except json.JSONDecodeError as exc:
            raise ValueError(f"{path}, line 2: the metadata is not JSON ({exc.msg})") from None
        except RecursionError:
            deep = True
        if deep or nesting(metadata) > MAX_NESTING:
            raise ValueError(f"{path}, line 2: the metadata is nested more than {MAX_NESTING} levels deep")
        if not isinstance(metadata, dict):
            raise ValueError(f"{path}, line 2: the metadata must be a JSON object")
        header = next(csv.reader([lines[2]]))
        names, units = [], {}
        for j, col in enumerate(header):
            hm = _HEADER.match(col)
            if not hm:
                raise ValueError(f"{path}, line 3: column {j + 1} {col!r} is not 'name [unit]'")
            names.append(hm.group("name"))
            units[hm.group("name")] = hm.group("unit").strip()
        if not names or names[0] != "t" or units["t"] != "s":
            raise ValueError(f"{path}, line 3: the first column must be 't [s]', got {header[0]!r}")
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            raise ValueError(f"{path}, line 3: duplicate columns {dup}")
        rows = []
        for i, line in enumerate(lines[3:], start=4):
            if not line.strip():
                continue
            parts = line.split(",")
            if len(parts) != len(names):
                raise ValueError(f"{path}, line {i}: {len(parts)} values, expected {len(names)} "
                                 "(a truncated or malformed row)")
            try:
                row = [float(v) for v in parts]
            except ValueError:
                bad = next(v for v in parts if not _is_float(v))
                raise ValueError(f"{path}, line {i}: {bad.strip()!r} is not a number") from None
            if not all(math.isfinite(v) for v in row):
                j = next(k for k, v in enumerate(row) if not math.isfinite(v))
                raise ValueError(f"{path}, line {i}: {names[j]} = {row[j]} is not finite")
            rows.append(row)
        if len(rows) < 2:
            raise ValueError(f"{path}: {len(rows)} data rows, a record needs at least 2")
        data = np.array(rows)
        del units["t"]
        try:
            return cls(t=data[:, 0], channels={n: data[:, j] for j, n in enumerate(names) if j > 0},
                       units=units, metadata=metadata)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None


def _is_float(v: str) -> bool:
    try:
        float(v)
        return True
    except ValueError:
        return False


def _jsonable(value):
    """Metadata as JSON: numpy scalars and arrays as numbers and lists; NaN refused."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        v = float(value)
        if not math.isfinite(v):
            raise ValueError(f"FlightRecord metadata: {v} is not finite (JSON has no NaN)")
        return v
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if value is None or isinstance(value, (str, int, bool)):
        return value
    raise ValueError(f"FlightRecord metadata: {value!r} ({type(value).__name__}) cannot be written as JSON")


def stack(records: Sequence[FlightRecord]) -> Sequence[FlightRecord]:
    """The records as a list, after checking each is a FlightRecord."""
    if isinstance(records, FlightRecord):
        return [records]
    out = list(records)
    if not out:
        raise ValueError("no flight record given")
    for i, r in enumerate(out):
        if not isinstance(r, FlightRecord):
            raise ValueError(f"records[{i}] is a {type(r).__name__}, not a FlightRecord")
    return out
