"""``pnlc dot MODEL [-o out.dot|.svg|.png] [--flat]``: draw the net."""

from __future__ import annotations

import argparse
import sys

from pnl.commands.load import load_model
from pnl.exitcodes import Exit


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("dot", help="draw a model as a Graphviz diagram")
    p.add_argument("model", help=".pnl, .pnml or compiled IR .json file")
    p.add_argument("--net", help="the root net to use when a file has several")
    p.add_argument(
        "-o",
        "--output",
        help="output file: .dot (text), .svg, .png or .pdf; default: DOT text on stdout",
    )
    p.add_argument("--flat", action="store_true", help="no subnet clusters")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pnl.compiler.formats.dot import render, to_dot

    net = load_model(args.model, args.net)
    if args.output is None:
        sys.stdout.write(to_dot(net, args.flat))
        return Exit.OK
    try:
        render(net, args.output, args.flat)
    except (ValueError, RuntimeError) as err:
        sys.stderr.write(f"pnlc dot: error: {err}\n")
        return Exit.ERROR
    return Exit.OK
