"""Layers run one way: every Python import and every C++ include uses its own layer or one
below it (tools/layers.py, bottom up), never one above; no module takes another module's
private names (shared private helpers live in a private module of their own, e.g.
``_io``, ``_check``, ``_solver_settings``)."""
import ast
import importlib.util
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PKG = ROOT / "python" / "simmodheli"
CPP = (ROOT / "cpp" / "include" / "simmodheli", ROOT / "cpp" / "src")


def _load_layers():
    spec = importlib.util.spec_from_file_location("layers", ROOT / "tools" / "layers.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["layers"] = module
    spec.loader.exec_module(module)
    return module


LAYERS = _load_layers()

#: Private names that modules outside their own take today, each "importer: module.name".
#: control/closed_loop.py is reworked by the results step (its run helpers are shared by
#: the batch runner, Monte Carlo and sysid's sweep flights; the run options are
#: _solver_settings.run_options); they move to a private module then. The test fails on
#: any other, and on an entry that no longer occurs (remove it then).
KNOWN_PRIVATE = {
    "batch.runner: control.closed_loop._reference_array",
    "batch.runner: control.closed_loop._run_bytes",
    "batch.runner: control.closed_loop._sample_times",
    "batch.runner: control.closed_loop._solver_settings",
    "montecarlo: control.closed_loop._reference_array",
    "montecarlo: control.closed_loop._sample_times",
    "montecarlo: control.closed_loop._solver_settings",
}


# --- Python ---------------------------------------------------------------------------

def _is_module(parts) -> bool:
    if tuple(parts) == ("_core",):  # the compiled core
        return True
    path = PKG.joinpath(*parts) if parts else PKG
    return bool(parts) and (path.with_suffix(".py").is_file() or (path / "__init__.py").is_file())


def _member(parts) -> str:
    """The layer table's member of a module given by its parts under simmodheli."""
    return parts[0] if parts else "__init__"


def _module_parts(path: Path):
    parts = path.relative_to(PKG).with_suffix("").parts
    return parts[:-1] if parts[-1] == "__init__" else parts


def imports(path: Path, source: str = None):
    """(line, imported module parts, imported name or None, alias) for every import of
    simmodheli in a file, function-level imports included (they hide cycles, not remove them)."""
    tree = ast.parse(source if source is not None else path.read_text(), str(path))
    here = path.relative_to(PKG).parts[:-1]  # the file's package
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "simmodheli" or a.name.startswith("simmodheli."):
                    yield node.lineno, tuple(a.name.split(".")[1:]), None, a.asname
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[:len(here) - (node.level - 1)] if node.level > 1 else here
                base = tuple(base) + (tuple(node.module.split(".")) if node.module else ())
            elif node.module and (node.module == "simmodheli" or node.module.startswith("simmodheli.")):
                base = tuple(node.module.split(".")[1:])
            else:
                continue
            for a in node.names:
                if _is_module(base + (a.name,)):
                    yield node.lineno, base + (a.name,), None, a.asname or a.name
                else:
                    yield node.lineno, base, a.name, a.asname or a.name


def _private(name) -> bool:
    return bool(name) and name.startswith("_") and not name.startswith("__")


def python_violations(path: Path, source: str = None):
    """The upward imports and the private names taken from other modules in one file."""
    parts = _module_parts(path)
    me = "__main__" if path.name == "__main__.py" else _member(parts)
    mine = LAYERS.layer_index(LAYERS.PYTHON_LAYERS, me)
    upward, private = [], []
    module_aliases = {}
    for line, target, name, alias in imports(path, source):
        member = _member(target)
        theirs = LAYERS.layer_index(LAYERS.PYTHON_LAYERS, member)
        if theirs > mine:
            what = ".".join(target) or "simmodheli"
            upward.append(f"{path.relative_to(ROOT)}:{line}: {'.'.join(parts) or 'simmodheli'} "
                          f"({LAYERS.PYTHON_LAYERS[mine].name}) imports {what}{'.' + name if name else ''} "
                          f"({LAYERS.PYTHON_LAYERS[theirs].name})")
        if target != parts and _private(name):
            private.append(f"{'.'.join(parts)}: {'.'.join(target)}.{name}")
        if name is None and alias:
            module_aliases[alias] = target
    tree = ast.parse(source if source is not None else path.read_text(), str(path))

    def module_of(node):  # the module an expression names (an imported alias, or a submodule of one)
        if isinstance(node, ast.Name):
            return module_aliases.get(node.id)
        if isinstance(node, ast.Attribute):
            base = module_of(node.value)
            if base is not None and _is_module(base + (node.attr,)):
                return base + (node.attr,)
        return None

    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _private(node.attr):
            target = module_of(node.value)
            if target is not None and target != parts:
                private.append(f"{'.'.join(parts)}: {'.'.join(target)}.{node.attr}")
    return upward, private


def _python_files():
    return sorted(p for p in PKG.rglob("*.py") if "__pycache__" not in p.parts)


def test_every_python_module_is_placed():
    for path in _python_files():
        parts = _module_parts(path)
        LAYERS.layer_index(LAYERS.PYTHON_LAYERS, "__main__" if path.name == "__main__.py" else _member(parts))
    for k, layer in enumerate(LAYERS.PYTHON_LAYERS):  # and every member of the table exists
        for member in layer.members:
            assert member in ("__init__", "__main__") or _is_module((member,)), (layer.name, member)


def test_python_imports_run_downward():
    upward = [v for path in _python_files() for v in python_violations(path)[0]]
    assert not upward, "imports of a layer above (tools/layers.py):\n" + "\n".join(upward)


def test_no_module_takes_another_modules_private_names():
    found = {v for path in _python_files() for v in python_violations(path)[1]}
    new = sorted(found - KNOWN_PRIVATE)
    assert not new, ("private names taken from another module (move the helper into a private module of "
                     "its own):\n" + "\n".join(new))
    gone = sorted(KNOWN_PRIVATE - found)
    assert not gone, "no longer taken: remove from KNOWN_PRIVATE:\n" + "\n".join(gone)


def test_the_python_checks_can_fail():
    """An upward import, even inside a function, and a private name are both found."""
    path = PKG / "helicopter.py"
    upward, private = python_violations(path, "def f():\n    from .cli import main\n    from .sweep import _x\n")
    assert len(upward) == 2 and "imports cli.main (cli)" in upward[0] and "imports sweep._x (batch)" in upward[1]
    assert private == ["helicopter: sweep._x"]
    upward, private = python_violations(PKG / "montecarlo.py", "from . import __version__\nimport simmodheli.cli\n"
                                        "from . import _check, control\nx = _check._show\ny = control.closed_loop._z\n")
    assert [u.split(": ", 1)[1] for u in upward] == ["montecarlo (batch) imports simmodheli.__version__ (package)",
                                                     "montecarlo (batch) imports cli (cli)"]
    assert private == ["montecarlo: _check._show", "montecarlo: control.closed_loop._z"]
    with pytest.raises(ValueError, match="'newmodule' is in no layer"):
        LAYERS.layer_index(LAYERS.PYTHON_LAYERS, "newmodule")


# --- C++ --------------------------------------------------------------------------------

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]simmodheli/([^">]+)[">]', re.M)


def _folder(rel: Path) -> str:
    return rel.parts[0] if len(rel.parts) > 1 else "."


def cpp_upward(path: Path, root: Path, text: str = None):
    """Each upward include of one C++ file, as "file -> header"."""
    rel = path.relative_to(root)
    mine = LAYERS.layer_index(LAYERS.CPP_LAYERS, _folder(rel))
    out = []
    for header in INCLUDE.findall(text if text is not None else path.read_text(errors="replace")):
        theirs = LAYERS.layer_index(LAYERS.CPP_LAYERS, _folder(Path(header)))
        if theirs > mine:
            out.append(f"{rel.as_posix()} -> {header}")
    return out


def _cpp_files():
    for root in CPP:
        for path in sorted(root.rglob("*")):
            if path.is_file() and path.suffix in (".hpp", ".h", ".cpp", ".in"):
                yield path, root


def test_every_cpp_folder_is_placed():
    for path, root in _cpp_files():
        LAYERS.layer_index(LAYERS.CPP_LAYERS, _folder(path.relative_to(root)))


def test_cpp_includes_run_downward():
    found = sorted(v for path, root in _cpp_files() for v in cpp_upward(path, root))
    assert not found, "includes of a layer above (tools/layers.py):\n" + "\n".join(found)


def test_the_cpp_check_can_fail():
    root = CPP[0]
    found = cpp_upward(root / "components" / "fin.hpp", root,
                       '#include "simmodheli/components/loads.hpp"\n#include <simmodheli/batch/run_batch.hpp>\n')
    assert found == ["components/fin.hpp -> batch/run_batch.hpp"]
    # The parameters sit below the components that read them.
    found = cpp_upward(root / "parameters" / "helicopter_parameters.hpp", root,
                       '#include "simmodheli/components/loads.hpp"\n')
    assert found == ["parameters/helicopter_parameters.hpp -> components/loads.hpp"]
