"""From servo signals to blade pitch: the swashplate's mixing and its inverse.

A logged servo signal s_i (a PWM pulse width in microseconds, or a normalized command) moves
servo i by d_i = k_i (s_i - s0_i), expressed in radians of blade pitch: k_i is the blade
pitch per unit of signal measured with a pitch gauge when all the swashplate servos move
together (collective), negative for a reversed servo; s0_i is the signal at zero blade pitch.

The swashplate is a plane. With servo i at azimuth a_i around the shaft (measured from the
nose towards the right, seen from above), its displacement is

    d_i = c - R sin(a_i) + P cos(a_i)

for a collective c, a tilt to the right R (the right side down) and a tilt back P (the
front up), each in radians of blade pitch. For three servos this is three equations in three
unknowns; for four, the least-squares solution (the pseudo-inverse of the mixing matrix).
Servo azimuths follow ArduPilot's swashplate types (``H_SW_TYPE``; the servo order is
ArduPilot's motor order: for a three-servo plate with the elevator servo at the rear, the left
servo, the right servo, the rear servo; ArduPilot's Traditional Helicopter swashplate setup
pages and ``AP_MotorsHeli_Swash``):

=========  =====================================================================
H1         no mixing: the servos are roll (R), pitch (P) and collective (c)
H3-120     servos at -60, 60, 180 deg
H3-140     ArduPilot's 1:1 mixing: left c + R + P, right c - R + P, rear c - P
           (the 140 deg plate's servo arms are set so that this is pure)
H4-90      servos at -90, 90, 180, 0 deg
H4-45      servos at -45, 45, -135, 135 deg
custom     servos at the given ``azimuths_deg``
=========  =====================================================================

The model's cyclic inputs are blade pitch harmonics about the azimuth measured from the tail
in the direction of rotation (docs/model.md): with the rotor head phased as it is on a
correctly set up helicopter (tilting the swashplate to the right rolls it right), a tilt to
the right is -theta1c for an anticlockwise rotor (``rotation=+1``; theta1c up rolls left)
and +theta1c for a clockwise one, and a tilt back is +theta1s (nose up) for both:

    theta0 = c,   theta1c = -rotation R,   theta1s = P,   theta0t = k_t (s_t - s0_t).

Example (an H3-120 plate on outputs 1-3, 0.6 deg of blade pitch per 10 us, the left servo
reversed, the tail servo on output 4)::

    m = SwashplateMapping("H3-120", channels=(1, 2, 3), gains=(-1e-3, 1e-3, 1e-3),
                          trims=(1500, 1500, 1500), tail_channel=4, tail_gain=2e-3)
    pitch = m.blade_pitch({1: 1510.0, 2: 1490.0, 3: 1500.0, 4: 1520.0})
    pwm = m.servo_signals(**pitch)         # the mixing: back to the servo signals
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from .. import _check

#: Servo azimuths [deg] of the geometric swashplate types, in ArduPilot's motor order.
AZIMUTHS_DEG = {"H3-120": (-60.0, 60.0, 180.0), "H4-90": (-90.0, 90.0, 180.0, 0.0),
                "H4-45": (-45.0, 45.0, -135.0, 135.0)}
#: Mixing rows (collective, roll right, tilt back) of the types that are not geometric.
RAW_MIXING = {"H1": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0)),
              "H3-140": ((1.0, 1.0, 1.0), (1.0, -1.0, 1.0), (1.0, 0.0, -1.0))}
TYPES = tuple(RAW_MIXING) + tuple(AZIMUTHS_DEG) + ("custom",)
#: Largest mapping file read (a real one is a few hundred bytes).
MAX_MAPPING_BYTES = 1 << 16
#: The inputs the mapping gives, in the model's order.
INPUTS = ("theta0", "theta1c", "theta1s", "theta0t")


@dataclass
class SwashplateMapping:
    """The user's description of the servo linkage (module docstring).

    Parameters
    ----------
    type
        "H1", "H3-120", "H3-140", "H4-90", "H4-45" or "custom".
    channels
        the output channel (1-based, as RCOU's C1.. or PX4's output index + 1) of each
        swashplate servo, in the type's order.
    gains
        each servo's blade pitch per unit of signal [rad/us, or rad per normalized
        unit]; negative for a reversed servo. For H1: the roll servo's cyclic pitch, the pitch
        servo's, the collective servo's.
    trims
        each servo's signal at zero blade pitch (1500 us by default).
    tail_channel, tail_gain, tail_trim
        the tail rotor's pitch servo (None: no tail input).
    azimuths_deg
        the servo azimuths of a "custom" plate (from the nose, positive right).
    rotation
        +1 for a rotor turning anticlockwise seen from above, -1 clockwise (the
        parameter ``mr_rotation``).
    signal
        "pwm" (microseconds; ArduPilot's RCOU, PX4's actuator_outputs) or "normalized"
        (PX4's actuator_servos, -1..1).
    limits
        optional (low, high) signal limits of the servos (e.g. SERVOn_MIN/MAX), used by
        the saturation check.
    """

    type: str
    channels: Sequence[int]
    gains: Sequence[float]
    trims: Optional[Sequence[float]] = None
    tail_channel: Optional[int] = None
    tail_gain: Optional[float] = None
    tail_trim: Optional[float] = None
    azimuths_deg: Optional[Sequence[float]] = None
    rotation: int = 1
    signal: str = "pwm"
    limits: Optional[Tuple[float, float]] = None
    _M: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        if self.type not in TYPES:
            raise ValueError(f"SwashplateMapping: type = {self.type!r}; the types are {list(TYPES)}")
        if self.signal not in ("pwm", "normalized"):
            raise ValueError(f"SwashplateMapping: signal = {self.signal!r}; expected 'pwm' or 'normalized'")
        if self.type == "custom":
            if self.azimuths_deg is None:
                raise ValueError("SwashplateMapping: a 'custom' plate needs azimuths_deg")
            az = tuple(_check.real(f"azimuths_deg[{i}]", a) for i, a in enumerate(self.azimuths_deg))
        elif self.azimuths_deg is not None:
            raise ValueError(f"SwashplateMapping: azimuths_deg is for a 'custom' plate, not {self.type!r}")
        else:
            az = AZIMUTHS_DEG.get(self.type)
        if az is not None:
            a = np.radians(az)
            M = np.column_stack([np.ones_like(a), -np.sin(a), np.cos(a)])
        else:
            M = np.array(RAW_MIXING[self.type], dtype=float)
        n = M.shape[0]
        if np.linalg.matrix_rank(M) < 3:
            raise ValueError(f"SwashplateMapping: the servo azimuths {az} do not determine collective, roll "
                             "and pitch (three servos not all on one diameter are needed)")
        self.channels = tuple(_check.integer(f"channels[{i}]", c, minimum=1) for i, c in enumerate(self.channels))
        if len(self.channels) != n:
            raise ValueError(f"SwashplateMapping: a {self.type} plate has {n} servos, got {len(self.channels)} "
                             f"channels {self.channels}")
        self.gains = tuple(_check.real(f"gains[{i}]", g) for i, g in enumerate(self.gains))
        if len(self.gains) != n or any(g == 0 for g in self.gains):
            raise ValueError(f"SwashplateMapping: expected {n} non-zero gains (rad per unit of signal), "
                             f"got {self.gains}")
        default = 1500.0 if self.signal == "pwm" else 0.0
        trims = [default] * n if self.trims is None else list(self.trims)
        if len(trims) != n:
            raise ValueError(f"SwashplateMapping: expected {n} trims, got {len(trims)}")
        self.trims = tuple(_check.real(f"trims[{i}]", s) for i, s in enumerate(trims))
        if self.tail_channel is not None:
            self.tail_channel = _check.integer("tail_channel", self.tail_channel, minimum=1)
            if self.tail_channel in self.channels:
                raise ValueError(f"SwashplateMapping: tail_channel {self.tail_channel} is also a swashplate servo")
            if self.tail_gain is None:
                raise ValueError("SwashplateMapping: tail_channel needs tail_gain (rad per unit of signal)")
            self.tail_gain = _check.real("tail_gain", self.tail_gain)
            if self.tail_gain == 0:
                raise ValueError("SwashplateMapping: tail_gain = 0 would make the tail pitch undetermined")
            self.tail_trim = default if self.tail_trim is None else _check.real("tail_trim", self.tail_trim)
        if len(set(self.channels)) != n:
            raise ValueError(f"SwashplateMapping: channels {self.channels} name a servo twice")
        if self.rotation not in (1, -1):
            raise ValueError(f"SwashplateMapping: rotation = {self.rotation!r}; expected +1 or -1")
        if self.limits is not None:
            lo, hi = (_check.real("limits[0]", self.limits[0]), _check.real("limits[1]", self.limits[1]))
            if not lo < hi:
                raise ValueError(f"SwashplateMapping: limits = {self.limits} must be (low, high) with low < high")
            self.limits = (lo, hi)
        self._M = M

    @property
    def mixing_matrix(self) -> np.ndarray:
        """(n_servos, 3): each servo's displacement [rad] per unit of collective, roll right
        and tilt back."""
        return self._M.copy()

    @property
    def inputs(self) -> Tuple[str, ...]:
        """The inputs this mapping gives."""
        return INPUTS if self.tail_channel is not None else INPUTS[:3]

    @property
    def all_channels(self) -> Tuple[int, ...]:
        return self.channels + ((self.tail_channel,) if self.tail_channel is not None else ())

    def blade_pitch(self, signals: Mapping[int, object]) -> Dict[str, np.ndarray]:
        """The blade pitch [rad] from the servo signals by channel (arrays or numbers):
        theta0, theta1c, theta1s and (with a tail servo) theta0t."""
        missing = [c for c in self.all_channels if c not in signals]
        if missing:
            raise ValueError(f"SwashplateMapping.blade_pitch: no signal for channels {missing}")
        d = np.array([g * (np.asarray(signals[c], dtype=float) - s0)
                      for c, g, s0 in zip(self.channels, self.gains, self.trims)])
        crp = np.tensordot(np.linalg.pinv(self._M), d, axes=1)     # collective, roll right, tilt back
        out = {"theta0": crp[0], "theta1c": -self.rotation * crp[1], "theta1s": crp[2]}
        if self.tail_channel is not None:
            out["theta0t"] = self.tail_gain * (np.asarray(signals[self.tail_channel], dtype=float) - self.tail_trim)
        return out

    def servo_signals(self, theta0, theta1c, theta1s, theta0t=None) -> Dict[int, np.ndarray]:
        """The mixing: the servo signals by channel that give these blade pitches [rad]."""
        crp = np.array(np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in
                                             (theta0, -self.rotation * np.asarray(theta1c, float), theta1s))))
        d = np.tensordot(self._M, crp, axes=1)
        out = {c: s0 + d[i] / g for i, (c, g, s0) in enumerate(zip(self.channels, self.gains, self.trims))}
        if self.tail_channel is not None:
            if theta0t is None:
                raise ValueError("SwashplateMapping.servo_signals: the mapping has a tail servo: give theta0t")
            out[self.tail_channel] = self.tail_trim + np.asarray(theta0t, dtype=float) / self.tail_gain
        return out

    @classmethod
    def from_toml(cls, path) -> "SwashplateMapping":
        """A mapping from a TOML file whose keys are this class's fields (``type``,
        ``channels``, ``gains``, ``trims``, ``tail_channel``, ``tail_gain``, ``tail_trim``,
        ``azimuths_deg``, ``rotation``, ``signal``, ``limits``), as :meth:`to_toml` writes it;
        ValueError naming the file and an unknown or missing key."""
        from .._io import read_toml

        data = read_toml(path, MAX_MAPPING_BYTES, "a swashplate mapping")
        fields = set(cls.__dataclass_fields__) - {"_M"}
        unknown = sorted(set(data) - fields)
        if unknown:
            raise ValueError(f"{path}: unknown key {', '.join(map(repr, unknown))} in a swashplate mapping; "
                             f"the keys are {', '.join(sorted(fields))}")
        missing = [k for k in ("type", "channels", "gains") if k not in data]
        if missing:
            raise ValueError(f"{path}: a swashplate mapping needs {', '.join(missing)}")
        if "limits" in data:
            data["limits"] = tuple(data["limits"])
        try:
            return cls(**data)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{path}: {e}") from None

    def to_toml(self, path) -> None:
        """Writes the mapping as :meth:`from_toml` reads it (atomically)."""
        from .._io import write_atomic

        lines = ["# SimModHeli swashplate mapping (simmodheli.sysid.SwashplateMapping): servo signals to blade pitch"]
        for k, v in self.describe().items():
            if v is None:
                continue
            if isinstance(v, str):
                lines.append(f'{k} = "{v}"')
            elif isinstance(v, list):
                lines.append(f"{k} = [{', '.join(repr(float(x)) if isinstance(x, float) else str(x) for x in v)}]")
            else:
                lines.append(f"{k} = {v!r}")
        text = "\n".join(lines) + "\n"
        write_atomic(path, lambda tmp: tmp.write_text(text))

    def describe(self) -> dict:
        """The mapping as JSON-able metadata."""
        return {"type": self.type, "channels": list(self.channels), "gains": list(self.gains),
                "trims": list(self.trims), "tail_channel": self.tail_channel, "tail_gain": self.tail_gain,
                "tail_trim": self.tail_trim, "rotation": self.rotation, "signal": self.signal,
                "azimuths_deg": None if self.azimuths_deg is None else [float(a) for a in self.azimuths_deg],
                "limits": None if self.limits is None else list(self.limits)}


