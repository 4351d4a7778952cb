"""``pnlc animate TRACE.jsonl --model MODEL -o run.html``: a web page that plays a run.

The trace is one of ``pnlc run --trace`` (or of :class:`pnl.runtime.JsonlTrace`); the
page (``docs/animate.md``) is one self-contained HTML file: the net as graphviz draws it,
marked step by step, with a timeline.  A trace that is not a run of the model is an
error at its line (exit 2).
"""

from __future__ import annotations

import argparse
import sys

from pnl.commands.load import load_model
from pnl.exitcodes import Exit


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "animate",
        help="write a web page that plays a run (a trace of pnlc run) over the net",
        description="Write one self-contained HTML page that plays the trace of a run "
        "over the model's net: tokens, enabled and firing transitions, a timeline.",
    )
    p.add_argument("trace", help="JSON Lines trace (pnlc run --trace)")
    p.add_argument("--model", required=True, help=".pnl or .pnml file, or compiled IR (.json)")
    p.add_argument("--net", help="the root net to use when the file has several")
    p.add_argument("-o", "--output", required=True, help="the page to write (.html)")
    p.add_argument("--title", help="the page's title (default: net and trace names)")
    p.add_argument(
        "--every",
        type=int,
        default=64,
        metavar="K",
        help="keep a full snapshot every K steps (default 64)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pnl.compiler.pages.animate import write_page

    if args.every < 1:
        sys.stderr.write("pnlc animate: error: --every must be at least 1\n")
        return Exit.ERROR
    net = load_model(args.model, args.net)
    try:
        tl = write_page(net, args.trace, args.output, args.title, args.every)
    except RuntimeError as err:
        sys.stderr.write(f"pnlc animate: error: {err}\n")
        return Exit.ERROR
    except OSError as err:
        sys.stderr.write(f"pnlc animate: error: cannot write {args.output}: {err.strerror}\n")
        return Exit.ERROR
    print(f"animate: {args.output}: {tl.steps} steps of net {net.name}")
    return Exit.OK
