"""The C back end: ``pnlc compile MODEL --target c -o DIR``.

:func:`generate_c` renders the Jinja2 templates in ``compiler/c/templates/``
(``StrictUndefined``: a missing variable is an error, never empty text) from
the :class:`~pnl.compiler.c.cview.CView` of a net and returns the files to write:
``<prefix>.h``, ``<prefix>.c`` and the fixed support files :data:`SUPPORT_FILES`
(``runtime/c/``: the PRNG and the part of the engine that is the same for every net).
:func:`write_c` writes them atomically.  Generation is deterministic: the same
net and options give byte-identical files (no dates, no absolute paths).

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("blink"); _ = b.place("ON", 1); _ = b.transition("T", pre={"ON": 1})
>>> sorted(generate_c(b.build()))
['blink.c', 'blink.h', 'pnl_prng.h', 'pnl_rt.h']
"""

from __future__ import annotations

import functools
import os
from collections.abc import Iterable, Sequence
from pathlib import Path

import jinja2

from pnl.compiler.c.c_reserved import SUPPORT, clashes
from pnl.compiler.c.cview import CView, build_view
from pnl.diagnostics import Diagnostic, PnlError
from pnl.fileio import write_text_atomic
from pnl.ir import Net

TEMPLATES = Path(__file__).parent / "templates"
# The fixed support files live with the runtime's C sources; read as data, not imported.
SUPPORT_DIR = Path(__file__).resolve().parents[2] / "runtime" / "c"
SUPPORT_FILES = SUPPORT


def ctable(values: Iterable[int | str], per_line: int = 12) -> str:
    """The body of a C initializer: comma-separated, ``per_line`` values a line, indented.

    >>> print(ctable(range(5), per_line=3))
        0, 1, 2,
        3, 4
    """
    items = [str(v) for v in values]
    lines = [", ".join(items[i : i + per_line]) for i in range(0, len(items), per_line)]
    return ",\n".join("    " + line for line in lines)


def chex(values: Iterable[int], per_line: int = 6) -> str:
    """:func:`ctable` of 32-bit masks, in hexadecimal.

    >>> print(chex([1, 0x80000000]))
        0x00000001U, 0x80000000U
    """
    return ctable((f"0x{v:08X}U" for v in values), per_line)


def chex64(values: Iterable[int], per_line: int = 3) -> str:
    """:func:`ctable` of 64-bit constants, in hexadecimal.

    >>> print(chex64([0x101]))
        UINT64_C(0x0000000000000101)
    """
    return ctable((f"UINT64_C(0x{v:016X})" for v in values), per_line)


@functools.cache
def _environment() -> jinja2.Environment:
    """The Jinja2 environment (one per process: it compiles each template once)."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["ctable"] = ctable
    env.filters["chex"] = chex
    env.filters["chex64"] = chex64
    return env


def render(view: CView) -> dict[str, str]:
    """The generated files of ``view``: file name -> text."""
    env = _environment()
    files = {
        f"{view.file_base}.h": env.get_template("net.h.j2").render(v=view),
        f"{view.file_base}.c": env.get_template("net.c.j2").render(v=view),
    }
    for name in SUPPORT_FILES:
        files[name] = (SUPPORT_DIR / name).read_text(encoding="utf-8")
    return files


def generate_c(
    net: Net,
    prefix: str | None = None,
    bounds: Sequence[int | None] | None = None,
    max_inflight: int | None = None,
    firing_code: str = "auto",
) -> dict[str, str]:
    """Generate the C files of ``net`` (see :func:`pnl.compiler.c.cview.build_view`).

    Raises :class:`~pnl.diagnostics.PnlError` when an explicit ``prefix`` would declare a
    name of the C standard headers (``size`` declares ``size_t``); the default prefix
    never does (:func:`pnl.compiler.c.c_reserved.safe_prefix`).
    """
    view = build_view(net, prefix, bounds, max_inflight, firing_code=firing_code)
    files = render(view)
    check_prefix(net, view.prefix, files)
    return files


def check_prefix(net: Net, prefix: str, files: dict[str, str]) -> None:
    """Refuse generated ``files`` whose names clash with the headers' (see :func:`clashes`)."""
    clash = clashes(files, prefix)
    if clash:
        shown = ", ".join(clash[:4]) + (", ..." if len(clash) > 4 else "")
        raise PnlError(
            [
                Diagnostic(
                    net.origin,
                    f"the C prefix {prefix!r} declares {shown}, also declared by the C "
                    "standard headers or the support files: choose another prefix",
                )
            ]
        )


def write_c(files: dict[str, str], out_dir: str | os.PathLike[str]) -> list[Path]:
    """Write ``files`` into ``out_dir`` atomically; returns the paths in name order."""
    paths = []
    for name in sorted(files):
        path = Path(out_dir) / name
        write_text_atomic(path, files[name])
        paths.append(path)
    return paths
