"""Benchmark: ``pnlc export`` on the models too large for the test suite.

For each model: export it (``--timed-abstraction`` too where asked), read the file with the
plain PNML reader of ``tests/test_pnml_export.py`` (core PNML and ``type="inhibitor"`` only,
``<toolspecific>`` ignored), explore it with that test's plain search, and check markings, edges
and dead markings against ``pnlc verify`` (``--untimed`` for the plain export).  Prints the
sizes, the seconds of pnl's verifier and of the plain search, and their ratio.  Usage::

    python bench/bench_pnml_export.py                    # robot2 and robot2_zones timed,
                                                         # robot3_no_parking, robot3 untimed
    python bench/bench_pnml_export.py models/dual_arm/robot4.pnl --untimed
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from test_pnml_export import Plain, _pnl_space  # noqa: E402

import pnl  # noqa: E402
from pnl.compiler.analysis.verify import Options, verify  # noqa: E402
from pnl.compiler.formats.pnml_write import write_pnml  # noqa: E402

DEFAULT = [
    ("models/dual_arm/robot2.pnl", True),
    ("models/dual_arm/robot2_zones.pnl", True),
    ("models/dual_arm/naive/robot3_no_parking.pnl", False),
    ("models/dual_arm/robot3.pnl", False),
]


def run(path: str, timed: bool) -> bool:
    net = pnl.load(str(ROOT / path))
    t0 = time.perf_counter()
    r = verify(net, Options(untimed=not timed))
    t_pnl = time.perf_counter() - t0
    if not r.space.complete:
        print(f"{path}: pnl's exploration is incomplete ({r.space.reason}); skipped")
        return True
    text, _ = write_pnml(net, timed_abstraction=timed)
    t1 = time.perf_counter()
    plain = Plain(text)
    states, edges, dead = plain.explore(r.space.n_states)
    t_plain = time.perf_counter() - t1
    cols = [plain.places.index(n) for n in r.abstraction.net.place_names]

    def proj(m: tuple[int, ...]) -> tuple[int, ...]:
        return tuple(m[c] for c in cols)

    p_states, p_edges, p_dead = _pnl_space(r)
    ok = (
        {proj(m) for m in states} == p_states
        and len(states) == len(p_states)
        and Counter((proj(a), t, proj(b)) for a, t, b in edges) == p_edges
        and {proj(m) for m in dead} == p_dead
    )
    mode = "pnlc verify" if timed else "pnlc verify --untimed"
    print(
        f"{path} ({mode}): {len(states)} markings, {len(edges)} edges, {len(dead)} dead; "
        f"{'agree' if ok else 'DISAGREE'}; pnl {t_pnl:.1f} s, plain search {t_plain:.1f} s "
        f"(ratio {t_plain / max(t_pnl, 1e-9):.1f}x)"
    )
    return ok


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("models", nargs="*")
    ap.add_argument("--untimed", action="store_true", help="the plain export (default: timed)")
    args = ap.parse_args()
    todo = [(m, not args.untimed) for m in args.models] or DEFAULT
    ok = all([run(m, t) for m, t in todo])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
