"""Interpreter speed: firings per second on dining philosophers, beside pm4py's token game.

Run: ``python bench/bench_runtime.py [--firings N] [--sizes 6,20,100]``.

Both sides run the same nets in the same process:

* **pnl** -- :class:`pnl.runtime.Simulator` on the net built with
  :class:`~pnl.build.NetBuilder`: (a) the timed philosophers (``hunger``
  ``delay 1 + exp(2)``, ``take`` immediate, ``release`` ``uniform(1, 3)``),
  policies ``order`` and ``random``; (b) the same net with every transition
  immediate under policy ``random`` -- the plain token game.
* **pm4py** -- the untimed net exported here to PNML, imported with pm4py's
  PNML importer, and played with ``semantics.enabled_transitions`` +
  ``semantics.execute`` choosing uniformly (``random.Random(0)``) among the
  enabled transitions, which scans every transition at each step.

The ratio column is pnl firings/s divided by pm4py firings/s for the same N.
Each figure is the best of ``--repeat`` runs of ``--firings`` firings, timed
with ``time.process_time`` (CPU time of this process: steadier than wall time
on a shared machine; both sides are timed the same way).
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from pathlib import Path
from xml.sax.saxutils import escape

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from builders import philosophers  # noqa: E402

from pnl.ir import Net
from pnl.runtime import Simulator


def to_pnml(net: Net) -> str:
    """A minimal PNML (2009 P/T grammar) of the untimed structure of ``net``."""
    out = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<pnml><net id="net" type="http://www.pnml.org/version-2009/grammar/ptnet">',
        f"<name><text>{escape(net.name)}</text></name><page id='page'>",
    ]
    for pl in net.places:
        marking = ""
        if pl.initial:
            marking = f"<initialMarking><text>{pl.initial}</text></initialMarking>"
        out.append(
            f'<place id="p{pl.index}"><name><text>{escape(pl.name)}</text></name>{marking}</place>'
        )
    arc = 0
    for t in net.transitions:
        out.append(
            f'<transition id="t{t.index}"><name><text>{escape(t.name)}</text></name></transition>'
        )
        for p, w in t.pre:
            out.append(
                f'<arc id="a{arc}" source="p{p}" target="t{t.index}">'
                f"<inscription><text>{w}</text></inscription></arc>"
            )
            arc += 1
        for p, w in t.post:
            out.append(
                f'<arc id="a{arc}" source="t{t.index}" target="p{p}">'
                f"<inscription><text>{w}</text></inscription></arc>"
            )
            arc += 1
    out.append("</page></net></pnml>")
    return "\n".join(out)


def bench_pnl(net: Net, firings: int, policy: str, repeat: int) -> float:
    best = 0.0
    for _ in range(repeat):
        sim = Simulator(net, seed=1, policy=policy, max_firings_per_instant=firings + 1)
        t0 = time.process_time()
        result = sim.run(max_firings=firings)
        dt = time.process_time() - t0
        if result.firings != firings:
            raise SystemExit(f"pnl run stopped early: {result}")
        best = max(best, firings / dt)
    return best


def bench_pm4py(net: Net, firings: int, repeat: int) -> float:
    sys._pm4py_welcome_shown = True  # type: ignore[attr-defined]  # no banner in the table
    from pm4py.objects.petri_net import semantics  # type: ignore[import-untyped]
    from pm4py.objects.petri_net.importer.variants import (  # type: ignore[import-untyped]
        pnml as pnml_importer,
    )

    pn, im, _ = pnml_importer.import_net_from_string(to_pnml(net))
    if len(pn.transitions) != len(net.transitions) or sum(im.values()) != sum(
        net.initial_marking()
    ):
        raise SystemExit("pm4py imported a different net")
    best = 0.0
    for _ in range(repeat):
        rng = random.Random(0)
        m = im
        t0 = time.process_time()
        for _ in range(firings):
            enabled = semantics.enabled_transitions(pn, m)
            if not enabled:
                raise SystemExit("pm4py: dead marking")
            t = rng.choice(list(enabled))
            m = semantics.execute(t, pn, m)
        dt = time.process_time() - t0
        best = max(best, firings / dt)
    return best


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--firings", type=int, default=100_000, help="pnl firings per run")
    ap.add_argument("--pm4py-firings", type=int, default=20_000, help="pm4py firings per run")
    ap.add_argument("--sizes", default="6,20", help="numbers of philosophers")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    print(
        f"python {sys.version.split()[0]}; pnl {args.firings} firings/run, "
        f"pm4py {args.pm4py_firings} firings/run, best of {args.repeat}"
    )
    header = (
        f"{'N':>4} {'pm4py':>10} {'pnl untimed':>12} {'ratio':>6} "
        f"{'pnl timed/order':>16} {'ratio':>6} {'pnl timed/random':>17} {'ratio':>6}"
    )
    print("firings per second")
    print(header)
    for n in sizes:
        pm = bench_pm4py(philosophers(n, timed=False), args.pm4py_firings, args.repeat)
        untimed = bench_pnl(philosophers(n, timed=False), args.firings, "random", args.repeat)
        order = bench_pnl(philosophers(n), args.firings, "order", args.repeat)
        rand = bench_pnl(philosophers(n), args.firings, "random", args.repeat)
        print(
            f"{n:>4} {pm:>10,.0f} {untimed:>12,.0f} {untimed / pm:>5.1f}x "
            f"{order:>16,.0f} {order / pm:>5.1f}x {rand:>17,.0f} {rand / pm:>5.1f}x"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
