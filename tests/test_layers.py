"""The hourglass, enforced: who may import whom (``docs/architecture.md``).

* the language core (``pnl``: sources, diagnostics, parser, AST, resolution, elaboration,
  the Net IR, the firing rule) imports no consumer: neither ``pnl.compiler`` nor
  ``pnl.runtime``;
* the consumers take a ``Net`` from the core and never import each other:
  ``pnl.compiler`` imports the core, never ``pnl.runtime``; ``pnl.runtime`` imports the
  core's IR and semantics, never ``pnl.compiler`` and never the parser;
* the application layer — the command line (``pnl.cli``, ``pnl.commands``) — may import
  anything.  The robot application lives in the runtime (``pnl.runtime.robot``), which is
  handed the front end (``pnl.load``) and the page maker by the commands that join them.

Every ``import`` statement counts, at any depth (a lazy import inside a function is a
dependency too); the one exception is the notebook display hook ``Net._repr_svg_``, which
draws with ``pnl.compiler.formats.dot`` when a notebook asks.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = {
    "pnl": ROOT / "pnl",
    "pnl.compiler": ROOT / "compiler",
    "pnl.runtime": ROOT / "runtime",
    "pnl.stdlib": ROOT / "stdlib",
}
APPLICATION = ("pnl.cli", "pnl.commands")
PARSER = ("pnl.parser", "pnl.frontend", "pnl.grammar", "lark")
# (importing module, imported module): the documented exceptions
ALLOWED = {("pnl.ir", "pnl.compiler.formats.dot")}


def _modules() -> dict[str, Path]:
    out = {}
    for package, folder in FOLDERS.items():
        for path in sorted(folder.rglob("*.py")):
            rel = path.relative_to(folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            out[".".join([package, *parts])] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*up, base] if base else up)
            out.add(base)
            out.update(f"{base}.{a.name}" for a in node.names)
    return out


def layer(module: str) -> str:
    """``"application"``, ``"compiler"``, ``"runtime"`` or ``"core"``.

    >>> layer("pnl.commands.verify"), layer("pnl.compiler.formats.dot"), layer("pnl.ir")
    ('application', 'compiler', 'core')
    """
    if any(module == a or module.startswith(a + ".") for a in APPLICATION):
        return "application"
    for lay in ("compiler", "runtime"):
        if module == f"pnl.{lay}" or module.startswith(f"pnl.{lay}."):
            return lay
    return "core"


def _under(module: str, prefix: str) -> bool:
    return module == prefix or module.startswith(prefix + ".")


def test_the_modules_are_found() -> None:
    assert {"pnl.ir", "pnl.compiler.analysis.verify", "pnl.runtime.simulator", "pnl.cli"} <= set(
        MODULES
    )


def violations(name: str, path: Path) -> list[str]:
    """The imports of module ``name`` (source ``path``) that its layer forbids."""
    own = layer(name)
    if own == "application":
        return []
    bad = []
    for imported in sorted(_imports(name, path)):
        if any(name == a and _under(imported, b) for a, b in ALLOWED):
            continue
        if not _under(imported, "pnl") and imported != "lark":
            continue
        target = layer(imported) if _under(imported, "pnl") else "core"
        if own == "core" and target != "core":
            bad.append(imported)
        elif own == "compiler" and target in ("runtime", "application"):
            bad.append(imported)
        elif own == "runtime" and (
            target in ("compiler", "application") or any(_under(imported, p) for p in PARSER)
        ):
            bad.append(imported)
    return bad


@pytest.mark.parametrize("name", sorted(MODULES))
def test_imports_follow_the_hourglass(name: str) -> None:
    bad = violations(name, MODULES[name])
    assert not bad, f"{name} ({layer(name)}) imports {bad}"


def test_the_check_sees_violations(tmp_path: Path) -> None:
    """The test itself: lazy and relative imports across the layers are caught."""
    path = tmp_path / "bad.py"
    path.write_text(
        "def f():\n    from pnl.runtime import Simulator\n    from .compiler import x\n"
    )
    assert violations("pnl.bad", path) == [
        "pnl.compiler",
        "pnl.compiler.x",
        "pnl.runtime",
        "pnl.runtime.Simulator",
    ]
    path.write_text("import lark\nfrom pnl.compiler.formats import dot\nfrom pnl import ir\n")
    assert violations("pnl.runtime.bad", path) == [
        "lark",
        "pnl.compiler.formats",
        "pnl.compiler.formats.dot",
    ]
    path.write_text("from pnl.runtime import trace\nfrom pnl.commands import load\n")
    assert violations("pnl.compiler.bad", path) == [
        "pnl.commands",
        "pnl.commands.load",
        "pnl.runtime",
        "pnl.runtime.trace",
    ]
    assert violations("pnl.commands.bad", path) == []
