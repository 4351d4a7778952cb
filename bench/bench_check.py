"""Benchmark: front-end throughput of ``pnlc check`` on generated hierarchical models.

Generates models with nested subnets (a Cell subnet of transitions, a Block subnet of
cells, a root net of blocks) and times parse + resolve + elaborate, each in a fresh
process so that peak memory (max RSS) is per run.  Prints lines/s, transitions/s
and peak memory.  Usage::

    python bench/bench_check.py            # 10,000 transitions and a 100,000-line model
    python bench/bench_check.py --lines 20000
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

CHILD = r"""
import gc, json, resource, sys, time
t0 = time.perf_counter()
import pnl
net = pnl.load(sys.argv[1])
dt = time.perf_counter() - t0
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
# the parse alone, with our lexer and with Lark's own contextual lexer (the peer)
from pnl.parser import parse
from pnl.span import Source
text = open(sys.argv[1], encoding="utf-8").read()
parse_s = {}
for reference in (False, True):
    gc.disable()
    t1 = time.perf_counter()
    parse(Source(sys.argv[1], text), reference=reference)
    parse_s["lark" if reference else "pnl"] = time.perf_counter() - t1
    gc.enable()
print(json.dumps({"seconds": dt, "places": len(net.places),
                  "transitions": len(net.transitions), "max_rss_kib": rss,
                  "parse_pnl": parse_s["pnl"], "parse_lark": parse_s["lark"]}))
"""


def generate(cells_per_block: int, blocks: int, steps: int) -> str:
    """A model: root -> `blocks` Block instances -> Cell instances -> `steps` transitions."""
    out = [
        "// generated benchmark model",
        "subnet Cell(k) {",
        "    port in start;",
        "    port out done;",
    ]
    out.append("    place " + ", ".join(f"s{i}" for i in range(steps - 1)) + ";")
    chain = ["start", *[f"s{i}" for i in range(steps - 1)], "done"]
    for i in range(steps):
        out.append(
            f"    transition t{i}: {chain[i]} -> {chain[i + 1]} delay {i % 3} + exp(0.5)"
            f" priority {i % 2};"
        )
    out.append("    property chain: bound start + done <= k;")
    out += ["}", "", "subnet Block(k) {", "    port in start;", "    port out done;"]
    out.append("    place " + ", ".join(f"c{i}" for i in range(cells_per_block - 1)) + ";")
    links = ["start", *[f"c{i}" for i in range(cells_per_block - 1)], "done"]
    for i in range(cells_per_block):
        out.append(
            f"    instance cell{i} = Cell(k = k, start = {links[i]}, done = {links[i + 1]});"
        )
    out += ["}", "", "net Bench {", "    place home = 1;"]
    out.append("    place " + ", ".join(f"b{i}" for i in range(blocks)) + ";")
    links = ["home", *[f"b{i}" for i in range(blocks)]]
    for i in range(blocks):
        out.append(
            f"    instance block{i} = Block(k = 1, start = {links[i]}, done = {links[i + 1]});"
        )
    out.append(f"    transition BACK: b{blocks - 1} -> home;")
    out += ["    property no_deadlock: deadlock_free;", "}"]
    return "\n".join(out) + "\n"


def generate_flat_lines(lines: int) -> str:
    """A flat model of about `lines` lines: one place and one transition per line pair."""
    n = lines // 2
    out = ["net Big {"]
    for i in range(n):
        out.append(f"    place p{i} = {1 if i == 0 else 0};")
        out.append(f"    transition t{i}: p{i} -> p{(i + 1) % n} delay 1;")
    out.append("}")
    return "\n".join(out) + "\n"


def measure(text: str) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "bench.pnl"
        path.write_text(text)
        proc = subprocess.run(
            [sys.executable, "-c", CHILD, str(path)], capture_output=True, text=True, check=True
        )
        result: dict[str, float] = json.loads(proc.stdout)
        result["lines"] = text.count("\n")
        return result


def report(title: str, r: dict[str, float]) -> None:
    print(
        f"{title}: {int(r['lines'])} lines, {int(r['transitions'])} transitions, "
        f"{int(r['places'])} places: {r['seconds']:.2f} s, "
        f"{r['lines'] / r['seconds']:,.0f} lines/s, {r['transitions'] / r['seconds']:,.0f} "
        f"transitions/s, peak RSS {r['max_rss_kib'] / 1024:.0f} MiB"
    )
    print(
        f"    parse only: pnl lexer {r['parse_pnl']:.2f} s, Lark's contextual lexer "
        f"{r['parse_lark']:.2f} s: {r['parse_lark'] / r['parse_pnl']:.2f}x"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--lines", type=int, default=100_000)
    args = ap.parse_args()
    # 10 blocks x 50 cells x 20 transitions = 10,000 transitions, 3 levels of nesting
    report("nested 10k", measure(generate(cells_per_block=50, blocks=10, steps=20)))
    report(f"flat {args.lines // 1000}k lines", measure(generate_flat_lines(args.lines)))


if __name__ == "__main__":
    main()
