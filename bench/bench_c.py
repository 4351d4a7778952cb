"""Benchmark: the generated C against the interpreter, side by side in one run.

1. Firings per second on the same nets (rings of timed transitions, the robot 3 net is
   exercised by part 3), C compiled with ``-O2``, the interpreter without a trace.  Both
   are timed in CPU time of their process (``clock()``, ``time.process_time()``), so
   other processes on a shared machine do not count against either.
2. Step cost against net size: rings of 10 .. 10000 places with the same number of
   tokens, so every instant has the same work; the C cost per firing should stay flat.
   Each ring also with every firing code (``--firing-code inline|shaped|tables``; ``auto``
   inlines up to 64 transitions, then shares one function a shape), to show where each
   one pays.
3. The Fig. 8 sweep (3 lists x (Robot 1, Robot 2, Robot 3 with SD 0..7)): the C host
   ``runtime/robot/robot_host.c`` against ``pnl.runtime.robot.run_robot``.
4. Nets nobody here wrote: models of the corpus (``tests/corpus/``, or ``$PNL_CORPUS``)
   with 72 to 1111 transitions, untimed, so
   every firing is in one instant (both sides get the same raised zeno bound), policy
   random, then once more under policy order (the first enabled by rank: no random draw,
   and the C's branches predictable).  Their places are read by many transitions: a
   firing re-checks dozens.

    python bench/bench_c.py                 # all parts (about six minutes)
    python bench/bench_c.py --quick         # smaller sizes, no Fig. 8 in Python
    python bench/bench_c.py --instructions  # instructions per firing (valgrind), repeatable

``--instructions`` counts with callgrind instead of timing: the difference between runs
of 200000 and 100000 firings, divided by 100000, so start-up costs drop out (the
interpreter: 10000 and 5000).  Unlike times, the counts do not depend on the load of a
shared machine; the time ratio is their ratio times the C's higher instructions per cycle.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from corpus_files import corpus_dir  # noqa: E402

CORPUS = corpus_dir()  # tests/corpus/, or $PNL_CORPUS
# MCC models of the corpus (72 .. 1111 transitions; ``auto`` picks inline, shaped or tables)
CORPUS_NETS = (
    "DrinkVendingMachine-PT-02",
    "Peterson-PT-2",
    "Anderson-PT-04",
    "SharedMemory-PT-000010",
    "TokenRing-PT-010",
)
ZENO_OFF = 1 << 30  # the zeno bound for untimed nets, on both sides
REPEAT = 3  # rounds of each measurement (the median is printed, the range beside it)

BENCH_MAIN = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "bench.h"

static bench_t net;

int main(int argc, char **argv)
{
    const uint32_t max_firings = (uint32_t)strtoul(argv[1], NULL, 10);
    const int random = argc > 2 && argv[2][0] == 'r';
    uint32_t fired = 0U;
    bench_tick_t dl;
    clock_t t0;
    int32_t r;
    if (bench_init(&net, NULL, 1U, random ? BENCH_POLICY_RANDOM : BENCH_POLICY_ORDER) != 0)
        return 2;
    t0 = clock();
    /* one call runs every instant up to the limit, as Simulator.run(max_firings) does */
    r = bench_step_limit(&net, 0x7FFFFFFFU, max_firings);
    if (r >= 0) fired = (uint32_t)r;
    (void)dl;
    printf("%lu %.6f\n", (unsigned long)fired, (double)(clock() - t0) / CLOCKS_PER_SEC);
    return r < 0 ? 1 : 0;
}
"""


def ring(n_places: int, tokens: int):  # type: ignore[no-untyped-def]
    """A ring of ``n_places`` places and timed transitions, ``tokens`` tokens spread out."""
    from builders import ring as open_ring

    step = max(1, n_places // tokens)
    return open_ring(
        "Ring", n_places, lambda i: 1 if i % step == 0 and i // step < tokens else 0
    ).build()


def compile_c(files: dict[str, str], main_c: str, out: Path, extra: list[str]) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (out / name).write_text(text)
    (out / "main.c").write_text(main_c)
    sources = [str(out / n) for n in files if n.endswith(".c")] + [str(out / "main.c")]
    exe = out / "bench"
    subprocess.run(
        ["gcc", "-std=c99", "-O2", "-I", str(out), *sources, *extra, "-o", str(exe), "-lm"],
        check=True,
    )
    return exe


def _zeno_flags(zeno: int | None) -> list[str]:
    return [] if zeno is None else [f"-DBENCH_MAX_FIRINGS_PER_INSTANT={zeno}UL"]


def _zeno_args(zeno: int | None) -> dict[str, int]:
    return {} if zeno is None else {"max_firings_per_instant": zeno}


def rates(  # type: ignore[no-untyped-def]
    net,
    label: str,
    c_firings: int,
    py_firings: int,
    tmp: Path,
    policy: str,
    codes: tuple[str, ...] = ("auto",),
    repeat: int = REPEAT,
    zeno: int | None = None,
) -> None:
    """Firings per second of the interpreter and of the generated C (each firing code of
    ``codes``), ``repeat`` rounds of the interpreter then each C program right after it;
    one line a code: the medians and the range of the per-round ratios.  ``zeno``: the
    firings allowed in one instant on both sides (untimed nets), else the default."""
    from pnl.compiler.c.cgen import generate_c
    from pnl.compiler.c.cview import build_view
    from pnl.runtime.simulator import Simulator

    exes = []
    for code in codes:
        d = tmp / f"n{len(list(tmp.iterdir()))}"
        files = generate_c(net, prefix="bench", max_inflight=4096, firing_code=code)
        exes.append(compile_c(files, BENCH_MAIN, d, _zeno_flags(zeno)))
    py_ns: list[float] = []
    c_ns: list[list[float]] = [[] for _ in codes]
    for _ in range(repeat):
        sim = Simulator(net, policy=policy, seed=1, **_zeno_args(zeno))
        t0 = time.process_time()  # CPU time, as the C program's clock()
        res = sim.run(max_firings=py_firings)
        py_ns.append((time.process_time() - t0) * 1e9 / max(res.firings, 1))
        for k, exe in enumerate(exes):
            out = subprocess.run(
                [str(exe), str(c_firings), policy], capture_output=True, text=True, check=True
            )
            fired, secs = out.stdout.split()
            c_ns[k].append(max(float(secs), 1e-9) * 1e9 / max(int(fired), 1))
    for k, code in enumerate(codes):
        mode = build_view(net, firing_code=code).firing_mode
        ratios = sorted(p / c for p, c in zip(py_ns, c_ns[k], strict=True))
        name = f"{label} [{mode if code != 'auto' else 'auto: ' + mode}]"
        print(
            f"{name:<46} | C {statistics.median(c_ns[k]):6.1f} ns "
            f"| interpreter {statistics.median(py_ns) / 1e3:5.2f} us "
            f"| C/interpreter {statistics.median(ratios):5.0f}x "
            f"({ratios[0]:.0f}-{ratios[-1]:.0f}x over {repeat} rounds)"
        )


def _instructions(exe: Path, firings: int, policy: str) -> int:
    """Instructions of one run of a bench program under callgrind."""
    res = subprocess.run(
        [
            "valgrind",
            "--tool=callgrind",
            "--callgrind-out-file=/dev/null",
            str(exe),
            str(firings),
            policy,
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    for line in res.stderr.splitlines():
        if "refs:" in line:
            return int(line.split("refs:")[1].strip().replace(",", ""))
    raise RuntimeError(f"no instruction count in: {res.stderr[-500:]}")


PY_RUN = """
import sys
sys.path.insert(0, {bench!r})
from bench_c import load_net, ring
from pnl.runtime.simulator import Simulator
spec, policy, firings, zeno = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
net = ring(int(spec[5:]), 10) if spec.startswith("ring:") else load_net(spec)
more = {{"max_firings_per_instant": int(zeno)}} if zeno != "-" else {{}}
res = Simulator(net, policy=policy, seed=1, **more).run(max_firings=firings)
assert res.firings == firings, res.firings
"""


def _py_instructions(spec: str, policy: str, tmp: Path, zeno: int | None = None) -> float:
    """The interpreter's instructions per firing on ``spec`` (``ring:N`` or a model path):
    the difference of runs of 10000 and 5000 firings under callgrind, over 5000."""
    script = tmp / "py_run.py"
    script.write_text(PY_RUN.format(bench=str(ROOT / "bench")))
    counts = []
    for firings in (10_000, 5_000):
        res = subprocess.run(
            [
                "valgrind",
                "--tool=callgrind",
                "--callgrind-out-file=/dev/null",
                sys.executable,
                str(script),
                spec,
                policy,
                str(firings),
                "-" if zeno is None else str(zeno),
            ],
            capture_output=True,
            text=True,
            check=True,
        )
        counts.append(
            next(
                int(x.split("refs:")[1].replace(",", ""))
                for x in res.stderr.splitlines()
                if "refs:" in x
            )
        )
    return (counts[0] - counts[1]) / 5_000


def instructions(  # type: ignore[no-untyped-def]
    net,
    spec: str,
    label: str,
    tmp: Path,
    policy: str,
    codes: tuple[str, ...],
    zeno: int | None = None,
) -> None:
    """Instructions per firing of the generated C under each firing code of ``codes``, and
    of the interpreter on the same net; the ratio is the interpreter's over the C's of the
    form ``auto`` chooses."""
    from pnl.compiler.c.cgen import generate_c
    from pnl.compiler.c.cview import build_view

    cells = []
    auto = build_view(net).firing_mode
    counts: dict[str, float] = {}
    for code in codes:
        d = tmp / f"n{len(list(tmp.iterdir()))}"
        exe = compile_c(
            generate_c(net, prefix="bench", max_inflight=4096, firing_code=code),
            BENCH_MAIN,
            d,
            _zeno_flags(zeno),
        )
        per = (_instructions(exe, 200_000, policy) - _instructions(exe, 100_000, policy)) / 100_000
        counts[code] = per
        mode = build_view(net, firing_code=code).firing_mode
        cells.append(f"{'auto: ' + mode if code == 'auto' else mode} {per:6.1f}")
    py = _py_instructions(spec, policy, tmp, zeno)
    ref = counts["auto"] if "auto" in counts else counts[auto]
    cells.append(f"interpreter {py:7.0f} ({py / ref:.0f}x the {auto} C)")
    print(f"{label:<34} | instructions per firing: " + " | ".join(cells))


def bench_fig8(tmp: Path, python_too: bool) -> None:
    import pnl
    from pnl.compiler.c.cgen import generate_c

    dual = ROOT / "models" / "dual_arm"
    csvs = [dual / f"components_{n}.csv" for n in (100, 200, 300)]
    files: dict[str, str] = {}
    nets = {i: pnl.load(str(dual / f"robot{i}.pnl")) for i in (1, 2, 3)}
    for i, net in nets.items():
        files.update(generate_c(net, prefix=f"robot{i}"))
    host = (ROOT / "runtime" / "robot" / "robot_host.c").read_text()
    exe = compile_c(files, host, tmp / "robot", [])
    out = subprocess.run(
        [str(exe), "sweep", "7", *map(str, csvs)], capture_output=True, text=True, check=True
    )
    # the host's own clock() over the sweep (CSV reading included, process start not)
    c_secs = float(out.stderr.strip().rsplit(":", 1)[1])
    runs = len(out.stdout.splitlines())
    line = f"Fig. 8 sweep ({runs} runs): C {c_secs:7.3f} s CPU"
    if python_too:
        from pnl.runtime.robot.components import read_csv
        from pnl.runtime.robot.run import run_robot

        t0 = time.process_time()
        for path in csvs:
            comps = read_csv(path)
            for robot, sds in ((1, [None]), (2, [None]), (3, list(range(8)))):
                for sd in sds:
                    run_robot(nets[robot], comps, sd)
        py_secs = time.process_time() - t0
        line += f" | Python {py_secs:7.2f} s CPU | Python/C {py_secs / c_secs:6.0f}x"
    print(line)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--instructions", action="store_true", help="count with valgrind instead")
    args = ap.parse_args()
    if shutil.which("gcc") is None:
        print("gcc is not installed", file=sys.stderr)
        return 2
    if args.instructions and shutil.which("valgrind") is None:
        print("valgrind is not installed", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="pnl-bench-c-") as d:
        tmp = Path(d)
        if args.instructions:
            import pnl

            every = ("inline", "shaped", "tables")
            for n in (10, 64, 1000, 10000):
                codes = every if n <= 1000 else every[1:]  # no inline code for 10000
                label = f"ring {n} places, 10 tokens"
                instructions(ring(n, 10), f"ring:{n}", label, tmp, "order", codes)
            for name in ("producer_consumer", "mutex_inhibitor"):
                path = str(ROOT / "models" / f"{name}.pnl")
                instructions(pnl.load(path), path, f"{name} (random)", tmp, "random", every)
            for name, path in corpus_nets():
                label = f"{name} (corpus, random)"
                instructions(load_net(path), path, label, tmp, "random", every, ZENO_OFF)
            for name, path in corpus_nets():  # the same nets without the random draw
                label = f"{name} (corpus, order)"
                instructions(load_net(path), path, label, tmp, "order", ("auto",), ZENO_OFF)
            return 0
        sizes = (10, 64, 100, 1000) if args.quick else (10, 64, 100, 1000, 10000)
        c_n = 2_000_000 if args.quick else 20_000_000
        py_n = 100_000 if args.quick else 300_000
        print("-- firings per second and step cost against net size (same work per instant)")
        for n in sizes:
            rates(ring(n, 10), f"ring {n} places, 10 tokens", c_n, py_n, tmp, "order")
        print("-- every firing code on the same rings (--firing-code inline | shaped | tables)")
        for n in sizes:
            if n <= 1000:
                codes = ("inline", "shaped", "tables")
                rates(ring(n, 10), f"ring {n} places, 10 tokens", c_n, py_n, tmp, "order", codes)
        print("-- models of models/ (no host), policy random")
        import pnl

        for name in ("producer_consumer", "mutex_inhibitor"):
            net = pnl.load(str(ROOT / "models" / f"{name}.pnl"))
            rates(net, name, c_n, py_n, tmp, "random")
        print("-- Fig. 8")
        bench_fig8(tmp, python_too=not args.quick)
        print("-- models of the corpus (untimed, policy random), every firing code")
        every = ("auto", "inline", "shaped", "tables")
        for name, path in corpus_nets():
            net = load_net(path)
            label = f"{name} ({len(net.transitions)} transitions)"
            rates(net, label, c_n // 10, py_n // 10, tmp, "random", every, zeno=ZENO_OFF)
        print("-- the same models under policy order (the first enabled by rank, no draw), auto")
        for name, path in corpus_nets():
            net = load_net(path)
            label = f"{name} ({len(net.transitions)} transitions)"
            rates(net, label, c_n // 10, py_n // 10, tmp, "order", zeno=ZENO_OFF)
    return 0


def load_net(path: str):  # type: ignore[no-untyped-def]
    """A ``.pnl`` model or a PNML file of the corpus."""
    if path.endswith(".pnml"):
        from pnl.compiler.formats.pnml_read import load_pnml

        return load_pnml(path)
    import pnl

    return pnl.load(path)


def corpus_nets() -> list[tuple[str, str]]:
    """(name, path) of the corpus models the bench runs; none if the corpus is absent."""
    paths = [(n, CORPUS / "mcc" / n / "model.pnml") for n in CORPUS_NETS]
    if not all(p.is_file() for _, p in paths):
        print(f"-- no corpus at {CORPUS} (set PNL_CORPUS): its models are skipped")
        return []
    return [(n, str(p)) for n, p in paths]


if __name__ == "__main__":
    raise SystemExit(main())
