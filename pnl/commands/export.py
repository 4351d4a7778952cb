"""``pnlc export MODEL -o x.pnml``: a model as PNML that other tools read as the net pnl
verifies, saying per element what a reader of the chosen dialect will not see; with
``--properties x.xml`` also the model's questions as an MCC property file."""

from __future__ import annotations

import argparse
import json
import sys

from pnl.commands.load import load_model
from pnl.compiler.formats.mcc_write import write_mcc_properties
from pnl.compiler.formats.pnml_write import DEFAULT_DIALECT, DIALECTS, write_pnml
from pnl.exitcodes import Exit
from pnl.fileio import write_text_atomic


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("export", help="write a model as a PNML P/T net")
    p.add_argument("model", help=".pnl (or .pnml) file")
    p.add_argument("--net", help="the root net to use when a file has several")
    p.add_argument("-o", "--output", help="output .pnml file (default: standard output)")
    p.add_argument(
        "--dialect",
        choices=tuple(DIALECTS),
        default=DEFAULT_DIALECT,
        help=f"how inhibitor arcs are written (default {DEFAULT_DIALECT})",
    )
    p.add_argument(
        "--timed-abstraction",
        action="store_true",
        help="write the net `pnlc verify` explores (timed transitions split into start/finish)",
    )
    p.add_argument("--properties", metavar="X.XML", help="also write an MCC property file")
    p.add_argument("--format", choices=("text", "json"), default="text")
    p.add_argument("-q", "--quiet", action="store_true", help="do not list what is not seen")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.format == "json" and not args.output:
        sys.stderr.write("pnlc export: error: --format json needs -o (stdout holds the JSON)\n")
        return Exit.ERROR
    net = load_model(args.model, args.net)
    text, losses = write_pnml(net, args.dialect, args.timed_abstraction)
    ids: list[str] = []
    skipped: list[str] = []
    try:
        if args.properties:
            xml, ids, skipped = write_mcc_properties(net, args.timed_abstraction)
            write_text_atomic(args.properties, xml)
            elsewhere = "not in PNML; --properties writes it as an MCC property file"
            losses = [x for x in losses if x.reader_sees != elsewhere]
        if args.output:
            write_text_atomic(args.output, text)
        else:
            sys.stdout.write(text)
    except OSError as e:
        sys.stderr.write(f"pnlc export: error: cannot write {e.filename}: {e.strerror}\n")
        return Exit.ERROR
    if args.format == "json":
        out = {
            "model": net.name,
            "output": args.output,
            "dialect": args.dialect,
            "semantics": "timed-abstraction" if args.timed_abstraction else "untimed",
            "not_seen": [x.to_json() for x in losses],
            "properties": {"file": args.properties, "ids": ids, "not_written": skipped},
        }
        sys.stdout.write(json.dumps(out, indent=2) + "\n")
    elif not args.quiet:
        for x in losses:
            sys.stderr.write(f"pnlc export: warning: a {args.dialect} reader will not see: {x}\n")
        for s in skipped:
            sys.stderr.write(f"pnlc export: warning: not written to {args.properties}: {s}\n")
    return Exit.OK
