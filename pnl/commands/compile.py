"""``pnlc compile MODEL --target c|runtime -o OUT``: generated C, or the compiled IR.

``--target c`` writes ``<prefix>.h``, ``<prefix>.c`` and the support files
``pnl_prng.h`` and ``pnl_rt.h`` into the directory ``-o`` (default ``.``); ``--driver`` adds
``<prefix>_driver.c``, a ``main`` that runs the net and prints its trace.
``--target runtime`` writes the compiled-IR JSON file ``-o`` (default
``<net>.json``) that the interpreted runtime loads without the parser.
Exit codes: 0 written, 2 input or usage error (diagnostics on stderr).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from pnl.commands.load import load_model
from pnl.exitcodes import Exit


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "compile", help="generate embeddable C (--target c) or the compiled IR (--target runtime)"
    )
    p.add_argument("model", help=".pnl or .pnml file")
    p.add_argument("--net", help="the root net to use when a file has several")
    p.add_argument("--target", choices=("c", "runtime"), default="c", help="default: c")
    p.add_argument(
        "-o",
        "--output",
        help="c: output directory (default .); runtime: output file (default <net>.json)",
    )
    p.add_argument("--prefix", help="C symbol prefix (default: the net name in snake case)")
    p.add_argument(
        "--widths",
        choices=("verify", "declared"),
        default="verify",
        help="token width from the bounds pnlc verify proves (default) or from capacities only",
    )
    p.add_argument(
        "--verify-timeout",
        type=float,
        default=10.0,
        metavar="SECONDS",
        help="budget of the bound analysis for --widths verify (default 10)",
    )
    p.add_argument(
        "--max-inflight",
        type=int,
        metavar="N",
        help="size of the table of timed firings in progress (default 4 per timed transition)",
    )
    p.add_argument(
        "--firing-code",
        choices=("auto", "inline", "shaped", "tables"),
        default="auto",
        help="inline: straight-line code for each transition (fastest for small nets); "
        "shaped: the same code shared by the transitions of one shape, their numbers read "
        "from a table; tables: one copy walking the arc tables (code size independent of "
        "the net); auto (default): inline up to 64 transitions, else shaped up to 64 "
        "shapes (with the table walk for crowded places if that keeps it small), else tables",
    )
    p.add_argument("--driver", action="store_true", help="also write <prefix>_driver.c")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pnl.compiler.c.c_bounds import proved_bounds
    from pnl.compiler.c.c_driver import generate_driver
    from pnl.compiler.c.cgen import generate_c, write_c
    from pnl.fileio import OutputError, write_text_atomic
    from pnl.irjson import net_to_json

    if not (math.isfinite(args.verify_timeout) and args.verify_timeout > 0):
        sys.stderr.write("pnlc compile: error: --verify-timeout must be a finite number > 0\n")
        return Exit.ERROR
    if args.max_inflight is not None and not 1 <= args.max_inflight <= 0xFFFF:
        sys.stderr.write("pnlc compile: error: --max-inflight must be in 1 .. 65535\n")
        return Exit.ERROR
    net = load_model(args.model, args.net)
    try:
        if args.target == "runtime":
            out = Path(args.output or f"{net.name}.json")
            write_text_atomic(out, net_to_json(net))
            print(f"wrote {out}")
            return Exit.OK
        bounds = None
        if args.widths == "verify":
            try:
                bounds = proved_bounds(net, args.verify_timeout)
            except Exception as err:  # the widths are an optimisation: never fail on them
                sys.stderr.write(
                    f"pnlc compile: warning: the bound analysis failed ({type(err).__name__}: "
                    f"{err}); token widths from declared capacities\n"
                )
        files = generate_c(
            net, args.prefix, bounds, args.max_inflight, firing_code=args.firing_code
        )
        if args.driver:
            base = next(n[:-2] for n in files if n.endswith(".c"))
            files[f"{base}_driver.c"] = generate_driver(net, args.prefix, (), args.max_inflight)
        out_dir = Path(args.output or ".")
        if out_dir.exists() and not out_dir.is_dir():
            sys.stderr.write(f"pnlc compile: error: {out_dir} is not a directory\n")
            return Exit.ERROR
        for path in write_c(files, out_dir):
            print(f"wrote {path}")
    except OSError as err:
        what = str(err) if isinstance(err, OutputError) else f"cannot write: {err.strerror or err}"
        sys.stderr.write(f"pnlc compile: error: {what}\n")
        return Exit.ERROR
    return Exit.OK
