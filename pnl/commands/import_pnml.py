"""``pnlc import x.pnml -o x.pnl``: a PNML P/T net as flat ``.pnl`` text."""

from __future__ import annotations

import argparse
import sys

from pnl.compiler.formats.pnl_writer import write_pnl
from pnl.compiler.formats.pnml_read import load_pnml
from pnl.exitcodes import Exit
from pnl.fileio import write_text_atomic


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("import", help="convert a PNML P/T net to a flat .pnl model")
    p.add_argument("pnml", help=".pnml file (TAPAAL, PIPE, ProM/pm4py, SNAKES, MCC dialects)")
    p.add_argument("-o", "--output", help="output .pnl file (default: standard output)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    text = write_pnl(load_pnml(args.pnml))
    if args.output:
        write_text_atomic(args.output, text)
    else:
        sys.stdout.write(text)
    return Exit.OK
