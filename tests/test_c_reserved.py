"""Generated C never redeclares a name of the C headers it includes, nor of its own code.

Each identifier that ``gcc`` reports for the headers the generated code includes (macros,
typedef names, functions), every keyword and every name the driver declares gives the prefix
of a net (``uint32_t`` -> a net named ``uint32``): all of them are compiled together with
``gcc -fsyntax-only`` (header, net and driver).  Host hooks named after each member of the
hooks struct, each keyword and each macro compile too.  An explicit ``--prefix`` that would
clash is refused with a diagnostic instead.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from pnl.build import NetBuilder
from pnl.compiler.c.c_driver import generate_driver
from pnl.compiler.c.c_reserved import KEYWORDS, driver_names, hooks_members, support_names
from pnl.compiler.c.cgen import generate_c, write_c
from pnl.diagnostics import PnlError
from pnl.ir import HostCall, HostRole, Timing, TimingKind

GCC = shutil.which("gcc")
needs_gcc = pytest.mark.skipif(GCC is None, reason="gcc is not installed")
HEADERS = ("stdbool.h", "stddef.h", "stdint.h", "math.h", "string.h", "inttypes.h")
HEADERS += ("stdio.h", "stdlib.h")
IDENT = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")


def _header_names(tmp: Path) -> tuple[set[str], set[str]]:
    """(macros, every identifier) of the headers, as gcc on this machine sees them."""
    src = tmp / "inc.c"
    src.write_text("".join(f"#include <{h}>\n" for h in HEADERS))
    assert GCC is not None
    dm = subprocess.run([GCC, "-E", "-dM", str(src)], capture_output=True, text=True, check=True)
    macros = {line.split()[1].split("(")[0] for line in dm.stdout.splitlines() if line.strip()}
    pre = subprocess.run([GCC, "-E", "-P", str(src)], capture_output=True, text=True, check=True)
    text = re.sub(r"\s+", " ", pre.stdout)
    typedefs = re.findall(
        r"\b(\w+)\s*(?:\[[^]]*\])?\s*;", " ".join(re.findall(r"typedef[^;]*;", text))
    )
    functions = re.findall(r"\b(\w+)\s*\((?=[^;{]*\)\s*(?:__\w+\s*(?:\([^;]*?\))?\s*)*;)", text)
    declared = set(typedefs) | set(functions) | macros
    return {m for m in macros if IDENT.match(m)}, {n for n in declared if IDENT.match(n)}


def _net(name: str, hooks: list[str] = ()) -> NetBuilder:  # type: ignore[assignment]
    b = NetBuilder(name)
    b.place("IN", 1, 3, HostRole.INPUT)
    b.place("B", 0, 2)
    b.transition("T", {"IN": 1}, {"B": 1}, timing=Timing(TimingKind.FIXED, delay=2))
    b.transition("U", {"B": 1}, {"IN": 1}, inhibit={"IN": 3})
    for i, h in enumerate(hooks):
        guard = HostCall(h, (i,)) if i % 2 else None
        action = None if i % 2 else HostCall(h, (i,))
        b.transition(f"H{i}", read={"B": 1}, guard=guard, action=action)
    return b


def _write(net: NetBuilder, out: Path) -> list[Path]:
    n = net.build()
    files = generate_c(n)
    base = next(f[:-2] for f in files if f.endswith(".c"))
    files[f"{base}_driver.c"] = generate_driver(n)
    return [p for p in write_c(files, out) if p.suffix == ".c"]


def _gcc(sources: list[Path]) -> None:
    assert GCC is not None
    flags = ["-std=c11", "-fsyntax-only", "-Wall", "-Werror", "-Wno-unused-function"]
    proc = subprocess.run([GCC, *flags, *map(str, sources)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]


@pytest.mark.slow
@needs_gcc
def test_nets_named_after_header_names_compile(tmp_path: Path) -> None:
    macros, names = _header_names(tmp_path)
    names |= KEYWORDS | driver_names() | support_names()
    prefixes = {"size", "uint32", "int8", "pnl", "driver", "hook"}
    for n in names:
        parts = n.split("_")  # the prefix p of p_rest, and a lowercase macro itself
        prefixes.update("_".join(parts[:k]).lower() for k in range(1, len(parts)))
    prefixes |= {m for m in macros if m.islower()}
    prefixes = {p for p in prefixes if IDENT.match(p)}
    assert len(prefixes) > 100
    sources: list[Path] = []
    for i, p in enumerate(sorted(prefixes)):
        sources += _write(_net(p), tmp_path / f"n{i}")
    _gcc(sources)


@needs_gcc
def test_hooks_named_after_members_keywords_and_macros_compile(tmp_path: Path) -> None:
    macros, _ = _header_names(tmp_path)
    support = {n for n in support_names() if n.isupper()}  # PNL_RT(x), PNL_RT_LANES ...
    hooks = sorted(hooks_members() | KEYWORDS | macros | support | {"trace_hook", "hook_trace"})
    hooks = [h for h in hooks if IDENT.match(h)]
    sources: list[Path] = []
    for k in range(0, len(hooks), 60):
        sources += _write(_net(f"Hooks{k}", hooks[k : k + 60]), tmp_path / f"h{k}")
    _gcc(sources)


@pytest.mark.parametrize("prefix", ["size", "uint32", "int_least8", "driver", "hook", "pnl_rt"])
def test_an_explicit_prefix_that_clashes_is_refused(prefix: str) -> None:
    with pytest.raises(PnlError) as info:
        generate_c(_net("N").build(), prefix)
    assert "choose another prefix" in info.value.render()


def test_the_default_prefix_steps_aside() -> None:
    files = generate_c(_net("Uint32").build())
    assert "uint32_net.h" in files and "typedef struct uint32_net {" in files["uint32_net.h"]


def test_a_net_named_like_a_path_gets_a_prefix() -> None:
    """A PNML net's name may be a file path (one corpus net is named after the file it was
    made from): its default prefix starts with ``_``, which is reserved; the generator must
    step aside, not loop."""
    files = generate_c(_net("/nets/cc2-net.lola").build())
    assert any(f.startswith("net_nets_cc2") for f in files)
