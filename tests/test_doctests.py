"""The examples in every docstring are tests: each module of the four packages (``pnl``,
``pnl.compiler``, ``pnl.runtime``, ``pnl.stdlib``) is found by walking them, never from a
hand-kept list, and its examples must pass."""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

PACKAGES = ("pnl", "pnl.compiler", "pnl.runtime", "pnl.stdlib")


def modules() -> list[str]:
    """Every module of the packages (they come from four folders, so each is walked)."""
    out = set(PACKAGES)
    for name in PACKAGES:
        package = importlib.import_module(name)
        out.update(m.name for m in pkgutil.walk_packages(package.__path__, name + "."))
    return sorted(out)


MODULES = modules()


def test_every_package_is_walked() -> None:
    for name in PACKAGES[:3]:  # pnl.stdlib holds .pnl files only
        assert any(m.startswith(name + ".") for m in MODULES), name
    assert {"pnl.compiler.analysis.verify", "pnl.runtime.simulator", "pnl.dump"} <= set(MODULES)


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name: str) -> None:
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
