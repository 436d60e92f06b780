"""Typed stubs (PEP 561) of the compiled module simmodheli._core, by pybind11-stubgen.

The build runs it (bindings/CMakeLists.txt, target simmodheli_stubs) on the module it has
just built, so that the installed stubs always match the bindings::

    python bindings/generate_stubs.py --module path/to/_core.cpython-311-x86_64-linux-gnu.so -o OUT

writes OUT/simmodheli/_core/__init__.pyi (and one file per submodule). Without --module
it reads the installed simmodheli._core. ``--check`` writes nothing and exits 1 if
pybind11-stubgen reports an error in the bindings (a default value without a Python
repr: bind it with ``py::arg_v(name, value, "Python expression")``; a C++ type in a
signature), or, with ``--compare DIR``, if the stubs installed in DIR differ from the
module's. tests/python/test_stubs.py runs that and mypy's stubtest.

Four facts of pybind11 that pybind11-stubgen does not write are added, from the module
itself: a bound class has the metaclass ``pybind11_type``; a class bound without a
constructor accepts any arguments and raises TypeError; a class with ``__eq__`` and no
``__hash__`` has ``__hash__ = None`` (unhashable, as in typeshed); an argument whose
default is None accepts None (``T | None``, which PEP 484 no longer implies). The runtime module has
no ``__all__``, so neither have the stubs.
"""
from __future__ import annotations

import argparse
import filecmp
import importlib
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

MODULE = "simmodheli._core"
#: Every enum of the bindings lives in simmodheli._core: print its defaults as
#: ``InputChange.Continue`` instead of ``<InputChange.Continue: 0>``.
ENUM_LOCATIONS = r"[A-Za-z_][A-Za-z0-9_]*:simmodheli._core"
#: Defaults that are a default-constructed bound class (py::arg_v(..., "IntegratorOptions()")):
#: printed as they are, not as ``...``.
SAFE_REPRS = r"[A-Z][A-Za-z0-9_]*\(\)"
METACLASS = "_pybind11_type"

_CLASS = re.compile(r"^(?P<indent>\s*)class (?P<name>\w+)(?:\((?P<bases>.*)\))?:\s*$")
_HASH_NONE = re.compile(r"^(\s*__hash__: typing\.ClassVar\[None\] = None)\s*$")
_ALL = re.compile(r"^__all__: list\[str\] = \[.*\]\s*$")


def _optional_defaults(line: str) -> str:
    """``name: T = None`` -> ``name: T | None = None`` in a signature: pybind11 accepts None
    for an argument whose default is None (a pointer or holder bound with ``= nullptr`` or
    ``= py::none()``), which PEP 484 no longer implies."""
    out, pos = line, 0
    while True:
        k = out.find(" = None", pos)
        if k < 0:
            return out
        pos = k + 7
        if pos < len(out) and out[pos] not in ",)":
            continue
        depth, j = 0, k - 1
        while j > 0:  # back to the ": " that starts the annotation, outside brackets
            c = out[j]
            if c in ")]":
                depth += 1
            elif c in "([":
                if depth == 0:
                    break
                depth -= 1
            elif c == ":" and depth == 0:
                break
            j -= 1
        if out[j] != ":":
            continue
        annotation = out[j + 1:k].strip()
        if "None" in annotation or annotation in ("typing.Any", "object"):
            continue
        out = out[:k] + " | None" + out[k:]
        pos = k + 7 + 7


def _postprocess(text: str, module) -> str:
    """Add what pybind11-stubgen leaves out (see the module docstring) to one stub file."""
    lines = text.splitlines()
    out = []
    stack = []  # (indent, runtime object) of the enclosing classes
    i = 0
    uses_metaclass = False
    while i < len(lines):
        line = lines[i]
        if _ALL.match(line):
            i += 1
            continue
        if line.lstrip().startswith("def "):
            line = _optional_defaults(line)
        m = _CLASS.match(line)
        if not m:
            h = _HASH_NONE.match(line)
            out.append(h.group(1) + "  # type: ignore[assignment]" if h else line)
            i += 1
            continue
        indent = len(m.group("indent"))
        while stack and stack[-1][0] >= indent:
            stack.pop()
        owner = stack[-1][1] if stack else module
        obj = getattr(owner, m.group("name"), None)
        stack.append((indent, obj))
        if not (isinstance(obj, type) and type(obj).__name__ == "pybind11_type"):
            out.append(line)
            i += 1
            continue
        bases = m.group("bases")
        uses_metaclass = True
        out.append(f"{m.group('indent')}class {m.group('name')}("
                   f"{bases + ', ' if bases else ''}metaclass={METACLASS}):")
        i += 1
        # Keep the class docstring first.
        body = " " * (indent + 4)
        if i < len(lines) and lines[i].strip().startswith('"""'):
            first = lines[i]
            out.append(first)
            i += 1
            if not (first.strip().count('"""') >= 2 and len(first.strip()) > 3):
                while i < len(lines):
                    out.append(lines[i])
                    i += 1
                    if lines[i - 1].strip().endswith('"""'):
                        break
        # pybind11 gives a class bound without py::init a C slot __init__ that raises.
        init_owner = next(c for c in obj.__mro__ if "__init__" in c.__dict__)
        if init_owner is not object and type(init_owner.__dict__["__init__"]).__name__ == "wrapper_descriptor":
            out.append(f"{body}def __init__(self, *args: typing.Any, **kwargs: typing.Any) -> None:")
            out.append(f'{body}    """Not constructible from Python (raises TypeError): the library returns it."""')
    if uses_metaclass:
        # After the imports: a private, stub-only name for pybind11's metaclass.
        at = max(k for k, line in enumerate(out[:60]) if line.startswith(("import ", "from "))) + 1
        out[at:at] = ["@typing.type_check_only",
                      f"class {METACLASS}(type):",
                      '    """The metaclass of every pybind11 class (pybind11_builtins.pybind11_type)."""']
    if "typing." in "\n".join(out) and not any(line == "import typing" for line in out):
        at = max(k for k, line in enumerate(out[:60]) if line.startswith(("import ", "from "))) + 1
        out.insert(at, "import typing")
    return "\n".join(out) + "\n"


def _inner(staged: Path) -> None:
    """In the child that can import the module: post-process every stub file."""
    for pyi in sorted(staged.rglob("*.pyi")):
        rel = pyi.relative_to(staged).with_suffix("")
        parts = list(rel.parts[:-1]) if rel.name == "__init__" else list(rel.parts)
        module = importlib.import_module(".".join(parts))
        pyi.write_text(_postprocess(pyi.read_text(), module))


def generate(out: "Path | None", module: "Path | None" = None, check: bool = False) -> "tuple[int, str]":
    """Write the stubs under ``out`` (or only check them): (exit code, stubgen's report).
    Writing, an error of pybind11-stubgen (an invalid expression, written as ``...``) is
    reported but does not stop it: the build goes on, and tests/python/test_stubs.py fails."""
    with tempfile.TemporaryDirectory(prefix="simmodheli-stubs-") as tmp:
        tmp = Path(tmp)
        env = dict(os.environ)
        if module is not None:
            # The built module alone, as simmodheli._core (its classes' __module__), without
            # the Python package around it (which needs the runtime dependencies).
            pkg = tmp / "pkg" / "simmodheli"
            pkg.mkdir(parents=True)
            (pkg / "__init__.py").write_text("")
            shutil.copy2(module, pkg / Path(module).name)
            env["PYTHONPATH"] = os.pathsep.join([str(tmp / "pkg")] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else []))
        staged = tmp / "out"
        cmd = [sys.executable, "-m", "pybind11_stubgen", MODULE, "-o", str(staged),
               "--enum-class-locations", ENUM_LOCATIONS, "--print-safe-value-reprs", SAFE_REPRS]
        if check:
            cmd += ["--exit-code", "--dry-run"]
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=tmp)
        report = (proc.stdout + proc.stderr).strip()
        if proc.returncode != 0 or check:
            return proc.returncode, report
        post = subprocess.run([sys.executable, __file__, "--_postprocess", str(staged)], env=env,
                              capture_output=True, text=True, cwd=tmp)
        if post.returncode != 0:
            return post.returncode, (post.stdout + post.stderr).strip()
        dest = out / "simmodheli" / "_core"
        if dest.exists():
            shutil.rmtree(dest)
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copytree(staged / "simmodheli" / "_core", dest)
    return 0, report


def differing(a: Path, b: Path) -> "list[str]":
    """The stub files (relative paths) that differ between two trees, or exist in one only."""
    names = {p.relative_to(a) for p in a.rglob("*.pyi")} | {p.relative_to(b) for p in b.rglob("*.pyi")}
    return sorted(str(n) for n in names
                  if not ((a / n).is_file() and (b / n).is_file() and filecmp.cmp(a / n, b / n, shallow=False)))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("-o", "--out", type=Path, help="output root (writes OUT/simmodheli/_core/)")
    p.add_argument("--module", type=Path, default=None,
                   help="the built extension module file (default: the installed simmodheli._core)")
    p.add_argument("--check", action="store_true", help="write nothing; exit 1 on any pybind11-stubgen error")
    p.add_argument("--compare", type=Path, default=None, metavar="DIR",
                   help="with --check: also compare with the stubs in DIR/_core (an installed simmodheli/)")
    p.add_argument("--_postprocess", type=Path, default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args._postprocess is not None:
        _inner(args._postprocess)
        return 0
    if args.check:
        rc, report = generate(None, args.module, check=True)
        if rc != 0:
            print(f"generate_stubs: pybind11-stubgen reports errors in the bindings:\n{report}", file=sys.stderr)
            return 1
        if args.compare is not None:
            with tempfile.TemporaryDirectory() as fresh:
                rc, report = generate(Path(fresh), args.module)
                if rc != 0:
                    print(report, file=sys.stderr)
                    return 1
                diff = differing(Path(fresh) / "simmodheli" / "_core", args.compare / "_core")
            if diff:
                print(f"generate_stubs: the stubs in {args.compare} differ from the module's: {', '.join(diff)} "
                      "(reinstall the package: its build generates them)", file=sys.stderr)
                return 1
        return 0
    if args.out is None:
        p.error("give -o OUT (or --check)")
    rc, report = generate(args.out, args.module)
    if rc != 0:
        print(f"generate_stubs: pybind11-stubgen failed on {MODULE}:\n{report}", file=sys.stderr)
        return rc
    if "ERROR" in report:
        print(f"generate_stubs: warning: pybind11-stubgen reports errors (written as '...'; "
              f"tests/python/test_stubs.py fails until the bindings are fixed):\n{report}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
