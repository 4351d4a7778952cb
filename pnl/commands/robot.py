"""``pnlc robot MODEL --components FILE [--sd N] [--trace out.jsonl]``: run one robot.

The virtual robot (``pnl.runtime.robot``) is the host of the robot net: it reads
the component file, moves the arms, and checks every time step with the
independent geometric checker.  Prints the steps, the collisions and whether
the run completed; ``--trace`` writes both arms' positions (pixels) at every
time step as JSON Lines, ``--net-trace`` the net's own trace, ``--html`` a page that
plays the run (the net and the workspace, ``docs/animate.md``).  Exit 0 when the run
completed without collision, 1 otherwise, 2 for bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

import pnl
from pnl.exitcodes import Exit
from pnl.fileio import write_text_atomic
from pnl.ir import Net


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("robot", help="run a dual-arm robot model with the virtual robot")
    p.add_argument("model", help="a robot net, e.g. models/dual_arm/robot3.pnl")
    p.add_argument("--components", required=True, help="component list (CSV feeder,x,y)")
    p.add_argument(
        "--sd", type=int, help="safety distance in steps (robots with collision manager)"
    )
    p.add_argument("--pcbs", type=int, default=1, help="number of PCBs to assemble (default 1)")
    p.add_argument("--order", default="file", help="component order: file | nearest")
    p.add_argument("--assign", default="shared", help="arm files: shared | split (Robot 4)")
    p.add_argument("--trace", help="write the arms' positions per time step (JSON Lines)")
    p.add_argument(
        "--net-trace",
        metavar="OUT.jsonl",
        help="write the net's own trace (docs/runtime.md), e.g. for pnlc animate",
    )
    p.add_argument(
        "--html",
        metavar="OUT.html",
        help="write a web page playing the run: the net and the workspace (docs/animate.md)",
    )
    p.add_argument("--limit", type=int, help="time limit (default 2000 + 400 per component)")
    p.add_argument(
        "--naive",
        action="store_true",
        help="the naive x safety margin (SD_x = SD), which can get stuck",
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def _fail(msg: str) -> int:
    sys.stderr.write(f"pnlc robot: error: {msg}\n")
    return Exit.ERROR


def _bad_option(args: argparse.Namespace) -> str | None:
    if args.sd is not None and args.sd < 0:
        return "--sd must be >= 0"
    if args.pcbs < 1:
        return "--pcbs must be >= 1"
    if args.limit is not None and args.limit < 0:
        return "--limit must be >= 0"
    return None


def _bad_sd(args: argparse.Namespace, net: Net) -> str | None:
    from pnl.runtime.robot.run import has_collision_manager

    if has_collision_manager(net) and args.sd is None:
        return f"{args.model} has a collision manager: give its safety distance with --sd"
    if not has_collision_manager(net) and args.sd is not None:
        return f"{args.model} has no collision manager: --sd does not apply"
    return None


def run(args: argparse.Namespace) -> int:
    from pnl.runtime.errors import HostError
    from pnl.runtime.robot.components import ComponentFileError, read_csv
    from pnl.runtime.robot.run import run_recorded
    from pnl.runtime.robot.strategy import prepare

    problem = _bad_option(args)
    if problem is not None:
        return _fail(problem)
    net = pnl.load(args.model)  # a PnlError is rendered by the CLI (exit 2)
    problem = _bad_sd(args, net)
    if problem is not None:
        return _fail(problem)
    try:
        comps = read_csv(args.components)
        files = prepare(comps, args.order, args.assign)
    except (ComponentFileError, ValueError) as err:
        return _fail(str(err))
    try:
        run = run_recorded(
            net,
            files,
            args.sd,
            args.pcbs,
            trace=args.trace,
            net_trace=args.net_trace,
            record=bool(args.html),
            limit=args.limit,
            cap_x_margin=not args.naive,
        )
    except OSError as err:
        return _fail(f"cannot write the trace: {err}")
    except HostError as err:
        return _fail(f"{net.name}: {err}")
    if run.records is not None and run.positions is not None:
        code = _html(args, net, files, run.records, run.positions)
        if code:
            return code
    res = run.result
    if args.json:
        doc = {
            "model": args.model,
            "components": len(comps),
            "pcbs": args.pcbs,
            "safety_distance": args.sd,
            **res.measures(),
        }
        print(json.dumps(doc))
    else:
        state = "completed" if res.completed else f"NOT completed (stopped: {res.reason})"
        print(
            f"{net.name}: {state}: {res.placed}/{res.components} placed, {res.steps} steps, "
            f"{res.collisions} collisions (checked {res.check.states} states), "
            f"{res.firings} firings"
        )
    return Exit.OK if res.succeeded else Exit.VIOLATED


def _html(
    args: argparse.Namespace,
    net: Net,
    files: Any,
    records: list[dict[str, Any]],
    positions: str,
) -> int:
    """Write the page of the run (``--html``); 0, or 2 when it cannot be made."""
    from pnl.commands.robot_page import page_of_records

    try:
        title = f"{net.name}: {args.components}" + (
            f", SD {args.sd}" if args.sd is not None else ""
        )
        write_text_atomic(
            args.html, page_of_records(net, files, records, positions, args.sd, title)
        )
    except (ValueError, RuntimeError) as err:
        sys.stderr.write(f"pnlc robot: error: --html: {err}\n")
        return Exit.ERROR
    except OSError as err:
        sys.stderr.write(f"pnlc robot: error: cannot write {args.html}: {err.strerror}\n")
        return Exit.ERROR
    return Exit.OK
