"""Make the screenshots of ``docs/animate.md``: three ``pnlc animate`` pages in headless Chromium.

* ``docs/animate_pcb.png``: the PCB controller (``models/pcb_assembly.pnl``) with a small
  host (four components per board), at a step with a timed firing in flight;
* ``docs/animate_robot3.png``: ``pnlc robot --html`` of Robot 3 on the list of 100
  components (SD 2), mid-run, the collision manager folded, the workspace beside the net;
* ``docs/animate_witness.png``: the philosophers' deadlock witness (``pnlc verify
  --untimed --witness-html``), at its last step.

    python docs/make_screenshots.py [--chromium PATH]

Needs Playwright for Python and Debian's ``chromium``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import pnl  # noqa: E402
from pnl.cli import main as pnlc  # noqa: E402
from pnl.compiler.pages.animate import write_page  # noqa: E402
from pnl.ir import HostCall, Transition  # noqa: E402
from pnl.runtime import Host, JsonlTrace, Simulator  # noqa: E402

DOCS = ROOT / "docs"


class PcbHost(Host):
    """The PCB controller's computer, reduced: ``records`` components per board."""

    def __init__(self, records: int) -> None:
        self.records = self.left = records

    def action(self, call: HostCall, transition: Transition) -> None:
        if call.name == "read_record":
            self.left -= 1
            if self.left == 0:
                assert self.sim is not None
                self.sim.inject("END_OF_FILE")
        elif call.name == "reset_file_pointer":
            self.left = self.records
        elif call.name not in ("move_to_target", "eject_pcb", "feed_pcb"):
            super().action(call, transition)


def pages(folder: Path) -> list[tuple[Path, str, str | None, Path]]:
    """(page, fragment, subnet to fold, screenshot) for the three pages."""
    pcb = pnl.load(ROOT / "models" / "pcb_assembly.pnl")
    with JsonlTrace(folder / "pcb.jsonl") as trace:
        Simulator(pcb, host=PcbHost(4), seed=3, policy="random", trace=trace).run(until=400)
    write_page(pcb, folder / "pcb.jsonl", folder / "pcb.html", "PcbAssembly: a run")
    os.chdir(ROOT)  # the page titles name the files as given: relative to the checkout
    robot = ["models/dual_arm/robot3.pnl", "--components", "models/dual_arm/components_100.csv"]
    model = str(ROOT / "models" / "philosophers.pnl")
    witness = folder / "witness.html"
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        if pnlc(["robot", *robot, "--sd", "2", "--html", str(folder / "robot3.html")]) != 0:
            sys.exit("Robot 3 was expected to complete without collision")
        if pnlc(["verify", "--untimed", model, "--witness-html", str(witness)]) != 1:
            sys.exit("the philosophers were expected to deadlock")
    return [
        (folder / "pcb.html", "#step=17", None, DOCS / "animate_pcb.png"),
        (folder / "robot3.html", "#step=2403", "cm", DOCS / "animate_robot3.png"),
        (witness, "#step=5", None, DOCS / "animate_witness.png"),
    ]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--chromium", default=shutil.which("chromium"))
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=args.chromium, args=["--no-sandbox"])
        for page, fragment, fold, shot in pages(Path(tmp)):
            p = browser.new_page(viewport={"width": 1400, "height": 900})
            p.goto(page.resolve().as_uri() + fragment)
            p.wait_for_selector("html[data-ready=true]")
            if fold:
                p.evaluate(f"window.pnl.fold({fold!r}, true)")
            p.screenshot(path=str(shot))
            p.close()
            print(f"{shot.relative_to(ROOT)}: {page.name}{fragment}")
        browser.close()


if __name__ == "__main__":
    main()
