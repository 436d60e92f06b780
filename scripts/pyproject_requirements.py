"""Prints requirements listed in pyproject.toml, one a line, for scripts/install.sh:
    pyproject_requirements.py build      the build requirements ([build-system] requires)
    pyproject_requirements.py EXTRA      an optional extra's (e.g. test)
so that the install script can install them into the venv without building the package."""
import sys
from pathlib import Path

try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"
MAX_BYTES = 1 << 20  # pyproject.toml is a few kB


def requirements(which: str) -> list:
    with open(PYPROJECT, "rb") as f:
        data = tomllib.loads(f.read(MAX_BYTES).decode("utf-8"))
    if which == "build":
        return list(data["build-system"]["requires"])
    extras = data["project"]["optional-dependencies"]
    if which not in extras:
        raise SystemExit(f"pyproject_requirements.py: no extra {which!r} (extras: {', '.join(extras)})")
    return list(extras[which])


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    print("\n".join(requirements(sys.argv[1])))
