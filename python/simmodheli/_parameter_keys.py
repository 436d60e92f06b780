"""The airframe parameters' keys, read once from C++ (``HelicopterParameters::fields()``):
every module that checks a parameter name reads them here (simmodheli.parameters shows
KEYS and UNITS as its public names)."""
from __future__ import annotations

import difflib
from typing import Dict, Tuple

from . import _core

#: The keys, in the declaration order of the C++ struct.
KEYS: Tuple[str, ...] = tuple(_core.HelicopterParameters.keys())
#: key -> unit ("" for dimensionless).
UNITS: Dict[str, str] = dict(_core.HelicopterParameters.units())
#: The keys whose values are integers.
INT_KEYS = frozenset(_core.HelicopterParameters.int_keys())


def unknown_key_message(key: str, where: str) -> str:
    """"unknown parameter key 'x'<where>; did you mean ...?" with the closest keys."""
    close = difflib.get_close_matches(str(key), KEYS, n=3, cutoff=0.6)
    hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
    return f"unknown parameter key {key!r}{where}{hint}"
