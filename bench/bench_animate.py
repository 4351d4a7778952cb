"""Benchmark: a ``pnlc animate`` page of a 100,000-event trace in headless Chromium.

The trace: Robot 3 (``models/dual_arm/robot3.pnl``, 46 places, 63 transitions) on the
list of 300 components at SD 2, its net trace cut after the first 100,000 events.  Two
pages of it: the page as ``pnlc animate`` makes it (a snapshot every 64 steps) and, as the
peer in the same run, the same page with a single snapshot at step 0, so that every
``goto(k)`` replays the run from the start.  Printed per page: its size, the Python time
to build it, the time to interactive (navigation start to the end of the page's script,
``performance.now()`` in the page, and the wall time of ``page.goto`` until ready), and
``goto(k)`` for 300 random ``k`` measured in the page with ``performance.now()`` (median,
95th percentile, max), and the ratios.  Goals (issue 19): page < 10 MB, interactive < 2 s,
``goto`` < 16 ms.

    python bench/bench_animate.py [--events N] [--chromium PATH]

Needs Playwright for Python and Debian's ``chromium`` (``.ci/setup`` installs both).
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import pnl  # noqa: E402
from pnl.compiler.pages.animate import net_svg, page  # noqa: E402
from pnl.compiler.pages.trace_states import load_timeline  # noqa: E402
from pnl.runtime import JsonlTrace  # noqa: E402
from pnl.runtime.robot.components import read_csv  # noqa: E402
from pnl.runtime.robot.run import run_robot  # noqa: E402

MODEL = ROOT / "models" / "dual_arm" / "robot3.pnl"
COMPONENTS = ROOT / "models" / "dual_arm" / "components_300.csv"

GOTO = """n => { const ks = [], ts = []; let seed = 12345;
  for (let i = 0; i < n; i++) { seed = (seed * 1103515245 + 12345) % 2147483648;
    ks.push(seed % (window.pnl.steps + 1)); }
  for (const k of ks) { const t0 = performance.now(); window.pnl.goto(k);
    ts.push(performance.now() - t0); }
  return ts; }"""


def make_trace(folder: Path, events: int) -> Path:
    full, cut = folder / "robot3_full.jsonl", folder / "robot3.jsonl"
    net = pnl.load(MODEL)
    with JsonlTrace(full) as trace:
        run_robot(net, read_csv(COMPONENTS), sd=2, net_trace=trace)
    lines = full.read_text().splitlines(keepends=True)
    if len(lines) - 1 < events:
        sys.exit(f"the run has only {len(lines) - 1} events, fewer than {events}")
    cut.write_text("".join(lines[: events + 1]))
    return cut


def build(trace: Path, out: Path, every: int) -> float:
    net = pnl.load(MODEL)
    t0 = time.perf_counter()
    tl = load_timeline(net, trace, every)
    out.write_text(page(tl, f"Robot 3: {tl.steps} events", net_svg(net)))
    return time.perf_counter() - t0


def measure(browser: object, path: Path, gotos: int) -> dict[str, float]:
    p = browser.new_page(viewport={"width": 1200, "height": 900})  # type: ignore[attr-defined]
    errors: list[str] = []
    p.on("pageerror", lambda e: errors.append(str(e)))
    t0 = time.perf_counter()
    p.goto(path.resolve().as_uri())
    p.wait_for_selector("html[data-ready=true]")
    wall = time.perf_counter() - t0
    ready = p.evaluate("window.pnl.readyAt") / 1000
    ts = sorted(p.evaluate(GOTO, gotos))
    slow = sum(1 for t in ts if t >= 16)
    p.close()
    if errors:
        sys.exit(f"page errors: {errors}")
    return {
        "ready": ready,
        "wall": wall,
        "median": statistics.median(ts),
        "p95": ts[int(len(ts) * 0.95)],
        "max": ts[-1],
        "slow": slow,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--events", type=int, default=100_000)
    ap.add_argument("--gotos", type=int, default=300)
    ap.add_argument("--chromium", default=shutil.which("chromium"))
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        trace = make_trace(folder, args.events)
        print(f"trace: {args.events:,} events of Robot 3, {trace.stat().st_size / 1e6:.1f} MB")
        pages = {"snapshots every 64": (folder / "a.html", 64)}
        pages["replay from step 0"] = (folder / "b.html", args.events + 1)
        rows = {}
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=args.chromium, args=["--no-sandbox"])
            for name, (path, every) in pages.items():
                built = build(trace, path, every)
                rows[name] = {"size": path.stat().st_size / 1e6, "build": built}
                rows[name] |= measure(browser, path, args.gotos)
            browser.close()
    print(
        f"{'page':<20} {'size MB':>8} {'build s':>8} {'ready s':>8} {'wall s':>7} "
        f"{'goto median ms':>15} {'p95 ms':>7} {'max ms':>7} {'>= 16 ms':>9}"
    )
    for name, r in rows.items():
        print(
            f"{name:<20} {r['size']:>8.2f} {r['build']:>8.2f} {r['ready']:>8.2f} "
            f"{r['wall']:>7.2f} {r['median']:>15.3f} {r['p95']:>7.3f} {r['max']:>7.3f} "
            f"{int(r['slow']):>5}/{args.gotos}"
        )
    a, b = rows["snapshots every 64"], rows["replay from step 0"]
    print(
        f"goto: snapshots are {b['median'] / max(a['median'], 1e-6):.0f}x faster (median) "
        f"than replay from the start; size ratio {a['size'] / b['size']:.2f}"
    )
    ok = a["size"] < 10 and a["ready"] < 2 and a["p95"] < 16
    print("goals (< 10 MB, interactive < 2 s, goto < 16 ms at p95):", "met" if ok else "NOT met")


if __name__ == "__main__":
    main()
