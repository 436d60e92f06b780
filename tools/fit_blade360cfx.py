"""The blade360cfx preset: its component model and its fit to the identified Blade 360 CFX.

    python tools/fit_blade360cfx.py               # the comparison with the identified model (docs/validation.md)
    python tools/fit_blade360cfx.py --components  # write the component model's values into the preset
    python tools/fit_blade360cfx.py --fit         # fit FREE and the input gains; --write puts them into the
                                                  # preset and presets/identified/blade360cfx.toml

The fit (simmodheli.sysid.validation.fit_to_identified) frees only what the specifications
leave open: the hub's flapping spring, the blades' equivalent flapping inertia and the blade
pitch per unit of each identification input, against the identified model's four on-axis
frequency responses (Tischler's J). Everything else is predicted.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import simmodheli as smh
from simmodheli.sysid.hybrid import HYBRID_INPUTS, load_identified
from simmodheli.sysid.validation import FREE, fit_to_identified, validate

ROOT = Path(__file__).resolve().parents[1]
PRESET = ROOT / "python" / "simmodheli" / "presets" / "blade360cfx.toml"
IDENTIFIED = ROOT / "python" / "simmodheli" / "presets" / "identified" / "blade360cfx.toml"


def _put(path: Path, pattern: str, line: str) -> str:
    text = path.read_text()
    text, n = re.subn(pattern, line, text, flags=re.M)
    if n != 1:
        raise ValueError(f"{path}: {pattern!r} not found once")
    path.write_text(text)
    return text


def write(p: smh.Parameters, keys) -> None:
    """These keys' values (6 significant digits) into the preset's text; the notes stay."""
    for k in keys:
        v = float(f"{p[k]:.6g}")
        v = 0.0 if abs(v) < 1e-12 else v  # rounding noise of a balance (the c.g. on the shaft)
        _put(PRESET, rf"^{k} = {{ value = [^,]+,", f"{k} = {{ value = {v!r},")


def write_gains(gains) -> None:
    for h in HYBRID_INPUTS:
        _put(IDENTIFIED, rf"^{h} = .*$", f"{h} = {float(f'{gains[h]:.6g}')!r}")


def report(p: smh.Parameters, gains=None) -> None:
    ident = load_identified("blade360cfx")
    v = validate(smh.Helicopter(p, flybar="none"), ident, gains)
    print(v)
    for k, (a, b) in v.derivatives.items():
        print(f"  {k:6s} identified {a:10.4g}  model {b:10.4g}  ratio {b / a:7.3f}")
    print("  rate coupling of the reduced flapping:", {k: round(x, 4) for k, x in v.rate_coupling.items()})


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    base = smh.load_preset("blade360cfx")
    if "--components" in args:
        from simmodheli.mass_properties import model_parameters

        values = model_parameters("blade360cfx")
        write(base.replace(**values), list(values))
        return 0
    if "--fit" in args:
        p, gains, sol = fit_to_identified(base, load_identified("blade360cfx"))
        print(f"{sol.message} ({sol.nfev} evaluations):", {k: f"{p[k]:.6g}" for k in FREE},
              {h: f"{g:.6g}" for h, g in gains.items()})
        report(p, gains)
        if "--write" in args:
            write(p, list(FREE))
            write_gains(gains)
        return 0
    report(base)
    return 0


if __name__ == "__main__":
    sys.exit(main())
