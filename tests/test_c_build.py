"""The generated C is production-grade: strict warnings, C++ header, no heap, no writable
globals, sanitizers, cppcheck.

The nets compiled here are the small models of ``models/`` plus the dual-arm robots
(when they load), so every template branch (capacities, guards, actions, random
timings, host places) is exercised.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from builders import ring
from test_c_harness import ROOT, STRICT, build, c_program, need, run_c

import pnl
from pnl.build import NetBuilder
from pnl.compiler.c.cgen import SUPPORT_FILES as SUPPORT
from pnl.compiler.c.cgen import generate_c
from pnl.ir import HostCall, Net, Timing, TimingKind

NETS = [
    "models/producer_consumer.pnl",
    "models/pcb_assembly.pnl",
    "models/philosophers.pnl",
    "models/dual_arm/robot3.pnl",
    "wide:200",  # 7 bitmap words under one summary level
    "wide:4200",  # 132 words under two levels (not inline: 4200 functions)
]
SUPPRESSIONS = ROOT / "runtime" / "c" / "cppcheck-suppressions.txt"


def _wide(n: int) -> Net:
    """n guarded and unguarded transitions of two priorities around a ring of n places."""
    return ring(
        "wide",
        n,
        lambda i: 1 if i % 7 == 0 else 0,
        priority=lambda i: i % 2,
        guard=lambda i: HostCall("ok", (i % 5,)) if i % 4 == 0 else None,
    ).build()


def _net(rel: str) -> Net:
    if rel.startswith("wide:"):
        return _wide(int(rel.split(":")[1]))
    path = ROOT / rel
    if not path.exists():
        pytest.skip(f"{rel} is absent")
    return pnl.load(str(path))


def _write(files: dict[str, str], d: Path) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (d / name).write_text(text)
    return d


def _compile_obj(cc: str, src: Path, obj: Path, flags: list[str]) -> None:
    res = subprocess.run(
        [cc, *STRICT, *flags, "-c", str(src), "-o", str(obj)], capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr


CODES = ["inline", "shaped", "tables"]
# every net in every form, but no inline code for thousands of transitions
CASES = [(r, c) for r in NETS for c in CODES if not (r == "wide:4200" and c == "inline")]


@pytest.mark.slow
@pytest.mark.parametrize(("rel", "code"), CASES)
@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_warning_free_at_O0_and_O2(rel: str, cc: str, code: str, tmp_path: Path) -> None:
    need(cc)
    files = generate_c(_net(rel), firing_code=code)
    d = _write(files, tmp_path)
    src = next(d / n for n in files if n.endswith(".c"))
    for opt in ("-O0", "-O2"):
        _compile_obj(cc, src, tmp_path / f"x{opt}.o", [opt])


@pytest.mark.parametrize("rel", NETS[:2] + NETS[3:])
def test_header_compiles_as_cpp(rel: str, tmp_path: Path) -> None:
    need("g++")
    files = generate_c(_net(rel))
    d = _write(files, tmp_path)
    header = next(n for n in files if n.endswith(".h") and n not in SUPPORT)
    (d / "use.cpp").write_text(f'#include "{header}"\nint main() {{ return 0; }}\n')
    res = subprocess.run(
        [
            "g++",
            "-std=c++11",
            "-Wall",
            "-Wextra",
            "-Wpedantic",
            "-Werror",
            "-I",
            str(d),
            "-c",
            str(d / "use.cpp"),
            "-o",
            str(d / "use.o"),
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr


@pytest.mark.slow
@pytest.mark.parametrize(("rel", "code"), CASES)
def test_no_heap_and_no_writable_globals(rel: str, code: str, tmp_path: Path) -> None:
    need("gcc")
    need("nm")
    need("size")
    files = generate_c(_net(rel), firing_code=code)
    d = _write(files, tmp_path)
    src = next(d / n for n in files if n.endswith(".c"))
    obj = tmp_path / "net.o"
    # -fno-pic: as firmware is built; pointer tables then sit in .rodata, not .data.rel.ro
    _compile_obj("gcc", src, obj, ["-O2", "-fno-pic"])
    undefined = subprocess.run(["nm", "-u", str(obj)], capture_output=True, text=True).stdout
    for sym in ("malloc", "calloc", "realloc", "free"):
        assert sym not in undefined.split(), f"{sym} is used: {undefined}"
    sections = subprocess.run(["size", "-A", str(obj)], capture_output=True, text=True).stdout
    writable = {}
    for line in sections.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith((".data", ".bss")) and parts[1].isdigit():
            writable[parts[0]] = int(parts[1])
    assert all(v == 0 for v in writable.values()), sections


SANITIZE = (
    "-O1",
    "-g",
    "-fsanitize=address,undefined",
    "-fno-sanitize-recover=all",
    "-fno-omit-frame-pointer",
)


@pytest.mark.slow
@pytest.mark.parametrize("rel", ["models/producer_consumer.pnl", "models/mutex_inhibitor.pnl"])
@pytest.mark.parametrize("code", CODES)
def test_sanitizers_clean_over_a_long_random_run(rel: str, code: str) -> None:
    need("gcc")
    exe = c_program(_net(rel), flags=SANITIZE, firing_code=code)
    lines = run_c(exe, seed=11, policy="random", until=10**9, max_firings=150_000)
    assert lines[-1].endswith('"reason":"max_firings","firings":150000}'), lines[-3:]


@pytest.mark.parametrize("code", ["shaped", "tables"])
def test_sanitizers_clean_with_counts_moved_eight_at_a_time(code: str) -> None:
    """A place needed by 40 transitions of two conditions (the table walk's runs by chunks
    of eight counts, read and written 64 bits at a time) over a long random run."""
    need("gcc")
    b = NetBuilder("lanes")
    b.place("S", 3)
    for i in range(40):
        b.place(f"A{i}", 1)
        b.place(f"B{i}")
        b.transition(f"T{i}", pre={"S": 1, f"A{i}": 1}, post={f"B{i}": 1})
        b.transition(
            f"U{i}",
            pre={f"B{i}": 1},
            post={"S": 1, f"A{i}": 1},
            timing=Timing(TimingKind.FIXED, delay=1 + i % 3),
        )
    exe = c_program(b.build(), flags=SANITIZE, firing_code=code)
    lines = run_c(exe, seed=5, policy="random", until=10**9, max_firings=150_000)
    assert lines[-1].endswith('"reason":"max_firings","firings":150000}'), lines[-3:]


@pytest.mark.slow
def test_sanitizers_clean_on_the_robot_host() -> None:
    """Robot 3 driven by the C robot host for a whole component list, under ASan + UBSan."""
    need("gcc")
    dual = ROOT / "models" / "dual_arm"
    if not (dual / "robot3.pnl").exists():
        pytest.skip("the dual-arm models are absent")
    files: dict[str, str] = {}
    for i in (1, 2, 3):
        files.update(generate_c(pnl.load(str(dual / f"robot{i}.pnl")), prefix=f"robot{i}"))
    host = (ROOT / "runtime" / "robot" / "robot_host.c").read_text()
    exe = build(files, host, flags=SANITIZE)
    res = subprocess.run(
        [str(exe), "run", "3", str(dual / "components_100.csv"), "3", "1"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 0, res.stdout + res.stderr
    assert '"completed": true' in res.stdout


@pytest.mark.slow
# the shaped form of the widest net: its select and bitmap code is the table form's, and
# cppcheck takes 50 s on its 4200 functions
@pytest.mark.parametrize(("rel", "code"), [c for c in CASES if c != ("wide:4200", "shaped")])
def test_cppcheck_clean(rel: str, code: str, tmp_path: Path) -> None:
    need("cppcheck")
    files = generate_c(_net(rel), firing_code=code)
    d = _write(files, tmp_path)
    src = next(d / n for n in files if n.endswith(".c"))
    res = subprocess.run(
        [
            "cppcheck",
            "--enable=warning,style,performance,portability",
            "--std=c99",
            "--error-exitcode=1",
            "--inline-suppr",
            f"--suppressions-list={SUPPRESSIONS}",
            "-q",
            f"-I{d}",
            str(src),
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr + res.stdout


def test_o2_build_gives_the_same_trace_as_o0() -> None:
    need("gcc")
    net = _net("models/pcb_assembly.pnl")
    fast = c_program(net, flags=("-O2",))
    slow = c_program(net, flags=("-O0",))
    for seed in (0, 5):
        assert run_c(fast, seed, "random", 500, 500) == run_c(slow, seed, "random", 500, 500)


def test_two_nets_link_into_one_program(tmp_path: Path) -> None:
    """Several generated nets (and instances) live in one program: no clashing symbols."""
    need("gcc")
    a = generate_c(_net("models/producer_consumer.pnl"))
    b = generate_c(_net("models/philosophers.pnl"))
    main = """
#include "producer_consumer.h"
#include "philosophers.h"
int main(void) {
    producer_consumer_t p1, p2; philosophers_t q;
    if (producer_consumer_init(&p1, NULL, 1U, PRODUCER_CONSUMER_POLICY_ORDER) != 0) return 1;
    if (producer_consumer_init(&p2, NULL, 2U, PRODUCER_CONSUMER_POLICY_ORDER) != 0) return 1;
    if (philosophers_init(&q, NULL, 3U, PHILOSOPHERS_POLICY_RANDOM) != 0) return 1;
    if (producer_consumer_step(&p1, 10U) < 0 || philosophers_step(&q, 0U) < 0) return 2;
    if (producer_consumer_now(&p2) != 0U || producer_consumer_now(&p1) != 10U) return 3;
    return 0;
}
"""
    exe = build({**a, **b}, main)
    assert subprocess.run([str(exe)]).returncode == 0


def test_robot_host_is_cppcheck_and_clang_clean(tmp_path: Path) -> None:
    need("cppcheck")
    need("clang")
    dual = ROOT / "models" / "dual_arm"
    if not (dual / "robot3.pnl").exists():
        pytest.skip("the dual-arm models are absent")
    files: dict[str, str] = {}
    for i in (1, 2, 3):
        files.update(generate_c(pnl.load(str(dual / f"robot{i}.pnl")), prefix=f"robot{i}"))
    d = _write(files, tmp_path)
    host = ROOT / "runtime" / "robot" / "robot_host.c"
    res = subprocess.run(
        [
            "cppcheck",
            "--enable=warning,style,performance,portability",
            "--std=c99",
            "--error-exitcode=1",
            f"--suppressions-list={SUPPRESSIONS}",
            "-q",
            f"-I{d}",
            str(host),
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr + res.stdout
    _compile_obj("clang", host, tmp_path / "host.o", ["-O2", "-I", str(d)])
