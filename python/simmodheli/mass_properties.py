"""Mass properties from components: the mass, the centre of mass and the full inertia tensor
of an airframe built from a list of parts (fuselage and engine block, rotor blades, flybar
rod and paddles, tail boom, tail rotor, fins, landing gear...), each with its mass, the
position of its own centre of mass and a shape.

Positions are in a *layout frame* of the user's choice with the body axes' directions
(x forward, y starboard, z down), for example with its origin at the main rotor hub. The
result gives everything about the centre of mass, in body axes, and turns layout points
(the hub, the tail rotor, the fin...) into the model's positions from the centre of mass::

    from simmodheli.mass_properties import load_components, mass_properties
    parts = load_components("xtreme")          # python/simmodheli/presets/components/xtreme.toml
    mp = mass_properties(parts)
    mp.mass, mp.cg, mp.inertia                  # [kg], [m] (layout frame), 3x3 [kg m^2]
    mp.parameters()                             # {"mass": ..., "Ixx": ..., "Ixz": ...}
    mp.from_cg((0, 0, 0))                       # the hub's position from the c.g.

Shapes (``size`` in metres), each a uniform solid about its own centre of mass:

========== ======================== ==============================================
shape      size                     inertia about its centre, along ``axis``
========== ======================== ==============================================
point      ()                       0
box        (lx, ly, lz)             m (ly^2 + lz^2)/12, ...
cylinder   (radius, length)         axial m r^2/2, transverse m (3 r^2 + L^2)/12
rod        (length,)                transverse m L^2/12 (thin rod), axial 0
rotor      (r_in, r_out)            ``count`` uniform radial members (``mass`` each) from
                                    r_in to r_out about a hub: J = count m (r_in^2 +
                                    r_in r_out + r_out^2)/3 about the spin ``axis``,
                                    J/2 about each in-plane axis (azimuth average)
========== ======================== ==============================================

Rotors count as their azimuth-averaged disc, the usual rigid-body inertia of a flight
mechanics model (the whole aircraft's; Padfield, *Helicopter Flight Dynamics*, 2nd ed.
2007, ch. 3): the flapping equations of the main rotor and the bar omit the hub's
angular-acceleration forcing, so the blades' tilt inertia J/2 belongs to the body's Ixx and
Iyy (exact for motions slow against the rotor speed, where the disc follows the shaft), and
the spin-axis moment J to Izz, for every model, with or without a rotor-speed state (the
convention of docs/airframes.md §1: the rotor-speed equation's Omega is relative to the
airframe, so the rotor's 1/2 J r^2 is in the body's energy). ``rotor_spin_inertia`` gives
each rotor's J (the drivetrain's ``mr_polar_inertia`` and ``tr_polar_inertia``). The main
rotor blade's flapping inertia about a central hinge is J / count of the blades' component.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterable, List, Mapping, Sequence, Tuple, Union

import numpy as np

from ._io import read_toml

__all__ = ["Component", "MassProperties", "mass_properties", "load_components", "model_parameters",
           "layout_parameters", "inertia_problems", "SHAPES"]

SHAPES = ("point", "box", "cylinder", "rod", "rotor")
_AXES = {"x": 0, "y": 1, "z": 2}
_SIZES = {"point": 0, "box": 3, "cylinder": 2, "rod": 1, "rotor": 2}
#: Largest component file read (a real one is a few kB).
MAX_COMPONENT_BYTES = 1 << 20
_COMPONENT_DIR = Path(__file__).resolve().parent / "presets" / "components"


@dataclass(frozen=True)
class Component:
    """One part: ``mass`` [kg] (for a rotor, of one member), ``position`` of its centre of
    mass in the layout frame [m], ``shape`` and ``size`` (module docstring), the ``axis`` of a
    cylinder, rod or rotor, the ``count`` of a rotor's members and the ``source`` of its
    values."""

    name: str
    mass: float
    position: Tuple[float, float, float]
    shape: str = "point"
    size: Tuple[float, ...] = ()
    axis: str = "z"
    count: int = 1
    source: str = ""

    def __post_init__(self):
        where = f"component {self.name!r}"
        if not (isinstance(self.mass, (int, float)) and math.isfinite(self.mass) and self.mass > 0):
            raise ValueError(f"{where}: mass = {self.mass!r} is invalid: must be a positive number [kg]")
        pos = tuple(float(v) for v in self.position)
        if len(pos) != 3 or not all(math.isfinite(v) for v in pos):
            raise ValueError(f"{where}: position = {self.position!r} is invalid: expected 3 finite numbers [m]")
        object.__setattr__(self, "position", pos)
        if self.shape not in SHAPES:
            raise ValueError(f"{where}: shape = {self.shape!r} is invalid: must be one of {', '.join(SHAPES)}")
        size = tuple(float(v) for v in self.size)
        if len(size) != _SIZES[self.shape]:
            raise ValueError(f"{where}: size = {self.size!r}: a {self.shape} expects {_SIZES[self.shape]} "
                             f"values, got {len(size)}")
        if not all(math.isfinite(v) and v >= 0 for v in size):
            raise ValueError(f"{where}: size = {self.size!r} is invalid: sizes must be finite and >= 0 [m]")
        if self.shape == "rotor" and not size[0] < size[1]:
            raise ValueError(f"{where}: size = {self.size!r} is invalid: a rotor needs r_in < r_out")
        object.__setattr__(self, "size", size)
        if self.axis not in _AXES:
            raise ValueError(f"{where}: axis = {self.axis!r} is invalid: must be 'x', 'y' or 'z'")
        if not (isinstance(self.count, int) and self.count >= 1):
            raise ValueError(f"{where}: count = {self.count!r} is invalid: must be an integer >= 1")

    @property
    def total_mass(self) -> float:
        return self.mass * self.count

    @property
    def spin_inertia(self) -> float:
        """A rotor's moment about its spin axis J [kg m^2] (0 for the other shapes)."""
        if self.shape != "rotor":
            return 0.0
        r1, r2 = self.size
        return self.count * self.mass * (r1 * r1 + r1 * r2 + r2 * r2) / 3.0

    def own_inertia(self) -> np.ndarray:
        """The inertia tensor about its own centre of mass [kg m^2]."""
        m, s, k = self.total_mass, self.size, _AXES[self.axis]
        if self.shape == "point":
            return np.zeros((3, 3))
        if self.shape == "box":
            lx, ly, lz = s
            return np.diag([m * (ly * ly + lz * lz), m * (lx * lx + lz * lz), m * (lx * lx + ly * ly)]) / 12.0
        if self.shape == "cylinder":
            r, length = s
            axial, transverse = m * r * r / 2.0, m * (3 * r * r + length * length) / 12.0
        elif self.shape == "rod":
            axial, transverse = 0.0, m * s[0] ** 2 / 12.0
        else:
            axial = self.spin_inertia
            transverse = axial / 2.0
        d = np.full(3, transverse)
        d[k] = axial
        return np.diag(d)


@dataclass(frozen=True)
class MassProperties:
    """The result: ``mass`` [kg], ``cg`` (the centre of mass in the layout frame [m]) and
    ``inertia``, the inertia tensor about the centre of mass in body axes [kg m^2]
    (I = sum over the parts of I_own + m (d.d E - d d^T), d from the c.g.)."""

    mass: float
    cg: np.ndarray
    inertia: np.ndarray
    components: Tuple[Component, ...] = field(repr=False, default=())

    @property
    def Ixx(self) -> float:
        return float(self.inertia[0, 0])

    @property
    def Iyy(self) -> float:
        return float(self.inertia[1, 1])

    @property
    def Izz(self) -> float:
        return float(self.inertia[2, 2])

    @property
    def Ixz(self) -> float:
        """The product of inertia integral of x z dm, the sign of HelicopterParameters.Ixz
        (I = [[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]])."""
        return float(-self.inertia[0, 2])

    @property
    def second_moments(self) -> np.ndarray:
        """(sum m x^2, sum m y^2, sum m z^2) about the c.g. [kg m^2]: ((Iyy + Izz - Ixx)/2, ...)."""
        t = np.trace(self.inertia)
        return np.array([t / 2 - self.inertia[i, i] for i in range(3)])

    def from_cg(self, point: Sequence[float]) -> np.ndarray:
        """A layout point's position from the centre of mass (body axes) [m]."""
        return np.asarray(point, dtype=float) - self.cg

    def parameters(self) -> Dict[str, float]:
        """The model's rigid-body keys: mass, Ixx, Iyy, Izz, Ixz. The model has no Ixy, Iyz:
        ValueError if the airframe is not symmetric enough for that (Ixy or Iyz above
        1e-9 of the trace in magnitude)."""
        tol = 1e-9 * np.trace(self.inertia)
        if abs(self.inertia[0, 1]) > tol or abs(self.inertia[1, 2]) > tol:
            raise ValueError(f"the inertia tensor has Ixy = {-self.inertia[0, 1]:.3g}, Iyz = {-self.inertia[1, 2]:.3g} "
                             "kg m^2: the model's rigid body needs a laterally symmetric airframe")
        return {"mass": self.mass, "Ixx": self.Ixx, "Iyy": self.Iyy, "Izz": self.Izz, "Ixz": self.Ixz}

    @property
    def rotor_spin_inertia(self) -> Dict[str, float]:
        """Each rotor's moment about its spin axis J [kg m^2], by component name."""
        return {c.name: c.spin_inertia for c in self.components if c.shape == "rotor"}

    def table(self) -> List[Tuple[str, float, np.ndarray]]:
        """Per component: (name, mass, its part of (sum m x^2, sum m y^2, sum m z^2) about the c.g.)."""
        out = []
        for c in self.components:
            d = np.asarray(c.position) - self.cg
            own = c.own_inertia()
            t = np.trace(own)
            out.append((c.name, c.total_mass, c.total_mass * d * d + np.array([t / 2 - own[i, i] for i in range(3)])))
        return out


def mass_properties(components: Iterable[Component]) -> MassProperties:
    """Mass, centre of mass and inertia tensor about it of the parts together."""
    parts = tuple(components)
    if not parts:
        raise ValueError("mass_properties: expected at least one component, got none")
    m = sum(c.total_mass for c in parts)
    cg = sum(c.total_mass * np.asarray(c.position) for c in parts) / m
    inertia = np.zeros((3, 3))
    for c in parts:
        d = np.asarray(c.position) - cg
        inertia += c.own_inertia() + c.total_mass * (d @ d * np.eye(3) - np.outer(d, d))
    return MassProperties(float(m), cg, inertia, parts)


def _component(name: str, data: Mapping, where: str) -> Component:
    allowed = {"mass", "position", "shape", "size", "axis", "count", "source"}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise ValueError(f"{where}: component {name!r}: unknown key {unknown[0]!r} (allowed: {', '.join(sorted(allowed))})")
    for key in ("mass", "position"):
        if key not in data:
            raise ValueError(f"{where}: component {name!r}: missing key {key!r}")
    return Component(name=name, mass=data["mass"], position=tuple(data["position"]), shape=data.get("shape", "point"),
                     size=tuple(data.get("size", ())), axis=data.get("axis", "z"), count=data.get("count", 1),
                     source=data.get("source", ""))


def load_components(name_or_path: Union[str, Path]) -> Tuple[Dict[str, Component], Dict]:
    """Reads a component file: a preset name (``presets/components/<name>.toml``) or a path.
    Returns (components by name, the file's other tables). Each component is a table
    ``[component.<name>]`` with mass, position, shape, size, axis, count, source."""
    path = Path(name_or_path)
    if not path.suffix:
        path = _COMPONENT_DIR / f"{name_or_path}.toml"
    if not path.is_file():
        available = sorted(p.stem for p in _COMPONENT_DIR.glob("*.toml"))
        raise ValueError(f"component file {str(name_or_path)!r} not found (available: {', '.join(available)})")
    data = read_toml(path, MAX_COMPONENT_BYTES, "a component file")
    comps = data.pop("component", None)
    if not isinstance(comps, dict) or not comps:
        raise ValueError(f"{path}: expected [component.<name>] tables")
    return {n: _component(n, d, str(path)) for n, d in comps.items()}, data


def inertia_problems(Ixx: float, Iyy: float, Izz: float, Ixz: float = 0.0) -> List[str]:
    """Why an inertia tensor [[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]] cannot be a real
    body's: not positive definite, or a principal moment larger than the sum of the other
    two (sum m x^2, sum m y^2, sum m z^2 must all be >= 0). Empty if none."""
    I = np.array([[Ixx, 0.0, -Ixz], [0.0, Iyy, 0.0], [-Ixz, 0.0, Izz]])
    out = []
    ev = np.linalg.eigvalsh(I)
    if ev.min() <= 0:
        out.append(f"not positive definite (principal moments {np.round(ev, 6).tolist()})")
    for i, n in enumerate(("x", "y", "z")):
        if ev[i] > ev.sum() - ev[i] + 1e-12 * ev.sum():
            out.append(f"principal moment {ev[i]:.6g} exceeds the sum of the other two")
    return out


def model_parameters(name_or_path: Union[str, Path]) -> Dict[str, float]:
    """The model's keys that a component file determines (:func:`layout_parameters` of its
    components and its ``[model]`` table)."""
    comps, other = load_components(name_or_path)
    return layout_parameters(comps, other.get("model", {}))


def layout_parameters(components: Mapping[str, Component], model: Mapping) -> Dict[str, float]:
    """The model's keys from components and a ``model`` table: mass, Ixx, Iyy, Izz, Ixz, the
    positions from the c.g. of the points of ``model["positions"]`` (``<name>_x``, ``_y``,
    ``_z``), and, when ``model`` names them, ``mr_flap_inertia`` (one blade about the hub:
    J / count of the ``blades`` component), ``flybar_rod_inertia`` (J of the ``flybar_rod``
    component), ``flybar_paddle_mass`` (the mass of one of ``flybar_paddles``) and
    ``tr_polar_inertia`` (J of the ``tail_rotor`` component about its shaft)."""
    mp = mass_properties(components.values())
    out = dict(mp.parameters())
    for name, point in model.get("positions", {}).items():
        d = mp.from_cg(point)
        out.update({f"{name}_x": float(d[0]), f"{name}_y": float(d[1]), f"{name}_z": float(d[2])})

    def part(role: str) -> Component:
        key = model[role]
        if key not in components:
            raise ValueError(f"[model] {role} = {key!r} is not a component")
        return components[key]

    if "blades" in model:
        b = part("blades")
        out["mr_flap_inertia"] = b.spin_inertia / b.count
    if "flybar_rod" in model:
        out["flybar_rod_inertia"] = part("flybar_rod").spin_inertia
    if "flybar_paddles" in model:
        out["flybar_paddle_mass"] = part("flybar_paddles").mass
    if "tail_rotor" in model:
        out["tr_polar_inertia"] = part("tail_rotor").spin_inertia
    return out
