"""Promises kept under hostile input, one test per class of broken promise (issue 15).

Each test generates several instances of its class and runs them through ``pnl.cli.main``
(in this process): the answer is a located diagnostic and exit 2, or a normal result, never
a traceback nor the exit code of a verdict.
"""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path

import pytest

import pnl
from pnl.cli import main
from pnl.exitcodes import Exit
from pnl.limits import MAX_DEPTH, MAX_INT

LOCATED = re.compile(r"^\S+:\d+:\d+: error: ", re.M)
PNML_HEAD = (
    '<?xml version="1.0" encoding="{enc}"?>\n<pnml><net id="n" '
    'type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="pg">'
)
PLACE = '<place id="p"><initialMarking><text>{m}</text></initialMarking></place>'


def pnml(body: str, enc: str = "UTF-8") -> str:
    return PNML_HEAD.format(enc=enc) + body + "</page></net></pnml>\n"


def arc(src: str, dst: str, w: object, kind: str = "") -> str:
    typ = f' type="{kind}"' if kind else ""
    return (
        f'<arc id="{src}{dst}{w}{kind}" source="{src}" target="{dst}"{typ}>'
        f"<inscription><text>{w}</text></inscription></arc>"
    )


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return code, out, err


def located_error(capsys: pytest.CaptureFixture[str], *argv: str) -> str:
    code, _, err = run(capsys, *argv)
    assert code == 2, err
    assert LOCATED.search(err), err
    return err


# ---------------------------------------------------------------- 1. numbers
@pytest.mark.parametrize(
    "text",
    [
        "net N { place A = 100000000000000000000000000000; transition T: A -> A; }",
        "net N { place A = 1; transition T: 9223372036854775808*A -> A; }",
        f"net N {{ place A = 1; transition T: A -> A inhibit {2**63}*A; }}",
        f"net N {{ place A = 1 capacity {MAX_INT + 1}; transition T: A -> A; }}",
        f"net N {{ place A = 1; transition T: {MAX_INT}*A, 1*A -> A; }}",
        "net N { place A = 1; transition T: A -> A delay exp(1" + "0" * 30 + "); }",
        "net N { place A = 1; transition T: A -> A delay exp(1" + "0" * 400 + ".0); }",
        "net N { place A = 1; transition T: A -> A delay " + "9" * 5000 + "; }",
        "net N { place A = 1; transition T: A -> A priority 3000000000; }",
        f"net N {{ place A = 1; property p: invariant {MAX_INT + 1}*A <= 1; }}",
        "net N { place A = 1; transition T: A -> A delay exp(1e300 * 1e300 - 1e300 * 1e300); }",
        f"net N {{ place A = {MAX_INT} * {MAX_INT} * 1.5; }}",
    ],
)
def test_numbers_beyond_the_limits_are_located_errors(
    text: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "n.pnl"
    path.write_text(text)
    for command in ("check", "verify"):
        located_error(capsys, command, str(path))


def test_the_largest_numbers_verify_and_compare_exactly(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    m = MAX_INT
    path = tmp_path / "m.pnl"
    path.write_text(
        f"net N {{ place A = {m}, B = {m} capacity {m}, C = {m};\n"
        f"transition T: {m}*A -> {m}*A, C inhibit {m}*C;\n"
        f"property p: invariant {m}*A + {m}*B + {m}*C <= {m}; }}\n"
    )
    code, out, _ = run(capsys, "verify", str(path), "--max-states", "50", "--no-progress")
    assert code == 1 and "property p             violated" in out  # no int64 wrap-around


@pytest.mark.parametrize(
    "body",
    [
        PLACE.format(m=10**30) + '<transition id="t"/>',
        PLACE.format(m=1) + '<transition id="t"/>' + arc("p", "t", 2**63),
        PLACE.format(m=1) + '<transition id="t"/>' + arc("p", "t", 2**31, "inhibitor"),
        PLACE.format(m="9" * 5000) + '<transition id="t"/>',
        PLACE.format(m=1)
        + '<transition id="t"><toolspecific tool="pnl" timing="delay 99999999999"/></transition>',
    ],
)
def test_pnml_numbers_beyond_the_limits(
    body: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "n.pnml"
    path.write_text(pnml(body))
    for command in ("check", "verify"):
        err = located_error(capsys, command, str(path))
        assert "out of range" in err or "outside" in err


# ---------------------------------------------------------------- 2. depth
@pytest.mark.parametrize(
    "value",
    ["-" * 3000 + "1", "+".join(["1"] * 20000), "1" + "-1+1" * 5000, "(" * 500 + "1" + ")" * 500],
)
def test_long_sums_and_minus_chains_fold(
    value: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "d.pnl"
    path.write_text(f"net N {{ place A = 1, B; property q: invariant A - {value} <= 5; }}\n")
    code, _, err = run(capsys, "check", str(path))
    assert code in (0, 2) and (code == 0 or LOCATED.search(err)), err


@pytest.mark.parametrize(
    "value",
    [
        "(" * (MAX_DEPTH + 5) + "2*" + "2)*" * (MAX_DEPTH + 4) + "1)",
        "not " * 3000 + "A >= 0",
        "A >= 0 and (B >= 0 or (" * 300 + "A >= 1" + "))" * 300,
    ],
)
def test_deep_nesting_is_refused_with_its_depth(
    value: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "d.pnl"
    what = f"place A = {value};" if "A" not in value else f"place A, B; property p: {value};"
    what = what.replace("property p:", "property p: invariant")
    path.write_text(f"net N {{ {what} }}\n")
    err = located_error(capsys, "check", str(path))
    assert f"more than {MAX_DEPTH} levels" in err


@pytest.mark.parametrize("depth", [99, 100, 1500])  # S0 .. S{depth}: depth + 1 levels
def test_deeply_nested_instances(
    depth: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "chain.pnl"
    text = "".join(f"subnet S{i} {{ place A; instance x = S{i + 1}(); }}\n" for i in range(depth))
    path.write_text(text + f"subnet S{depth} {{ place A; }}\nnet N {{ instance r = S0(); }}\n")
    code, _, err = run(capsys, "check", str(path))
    if depth + 1 <= 100:
        assert code == 0, err
    else:
        assert code == 2 and "instances nested more than 100 levels" in err


@pytest.mark.parametrize("length", [2, 1500])
def test_long_import_chains(
    length: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for i in range(length):
        (tmp_path / f"m{i}.pnl").write_text(f'import "m{i + 1}.pnl";\nsubnet S{i} {{ place A; }}\n')
    (tmp_path / f"m{length}.pnl").write_text("subnet Last { place A; }\n")
    root = tmp_path / "root.pnl"
    root.write_text('import "m0.pnl";\nnet N { instance x = S1(); instance y = Last(); }\n')
    code, out, err = run(capsys, "check", str(root))
    assert code == 0 and "2 places" in out, err


@pytest.mark.parametrize("depth", [1, 2000, 5000])
def test_nested_pnml_pages(depth: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "p.pnml"
    inner = PLACE.format(m=1) + '<transition id="t"/>' + arc("p", "t", 1)
    path.write_text(pnml("<page>" * depth + inner + "</page>" * depth))
    code, out, _ = run(capsys, "check", str(path))
    assert code == 0 and "1 places, 1 transitions" in out


# ---------------------------------------------------------------- 3. the file system
@pytest.mark.parametrize(
    "imp", ["a" * 300, '"' + "b" * 300 + '.pnl"', ".".join(["c" * 200] * 3), '"x\\u0000y.pnl"']
)
def test_import_names_the_file_system_refuses(
    imp: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "i.pnl"
    path.write_text(f"import {imp};\nnet N {{ place A; }}\n")
    located_error(capsys, "check", str(path))


MODEL = Path(__file__).resolve().parent.parent / "models" / "philosophers.pnl"


@pytest.mark.parametrize(
    "argv",
    [
        ["dot", str(MODEL), "-o", "{d}"],
        ["export", str(MODEL), "-q", "-o", "{d}"],
        ["compile", str(MODEL), "--target", "runtime", "-o", "{d}"],
        ["run", str(MODEL), "--max-firings", "5", "--trace", "{d}"],
    ],
)
def test_a_directory_as_output(
    argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    d = tmp_path / "out"
    d.mkdir()
    code, _, err = run(capsys, *[a.format(d=d) for a in argv])
    assert code == 2 and "is a directory" in err, err
    assert sorted(os.listdir(tmp_path)) == ["out"] and os.listdir(d) == []  # nothing left


def test_outputs_into_devices_fifos_and_stdout(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, _ = run(capsys, "dot", str(MODEL), "-o", "-")
    assert code == 0 and out.startswith("digraph")
    code, _, _ = run(capsys, "dot", str(MODEL), "-o", os.devnull)
    assert code == 0 and stat.S_ISCHR(os.stat(os.devnull).st_mode)
    if os.path.exists("/dev/full"):
        code, _, err = run(capsys, "export", str(MODEL), "-q", "-o", "/dev/full")
        assert code == 2 and "No space left" in err
        assert stat.S_ISCHR(os.stat("/dev/full").st_mode)  # still the device
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    try:
        code, _, _ = run(capsys, "export", str(MODEL), "-q", "-o", str(fifo))
        assert code == 0 and os.read(reader, 5) == b"<?xml"
    finally:
        os.close(reader)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


# ---------------------------------------------------------------- 4. PNML corner cases
@pytest.mark.parametrize("enc", ["klingon", "x" * 80, "utf-99"])
def test_unknown_xml_encodings(
    enc: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "e.pnml"
    path.write_text(pnml(PLACE.format(m=1), enc))
    err = located_error(capsys, "check", str(path))
    assert "encoding" in err


@pytest.mark.parametrize(
    "inhibitor",
    [
        arc("p", "t", 0, "inhibitor"),
        '<arc id="a" source="p" target="t"><type value="inhibitor"/>'
        "<inscription><text>0</text></inscription></arc>",
        '<arc id="a" source="p" target="t"><arctype>inhibitor</arctype>'
        "<inscription><text>0</text></inscription></arc>",
        '<arc id="a" source="p" target="t"><toolspecific><inhibitorArc/></toolspecific>'
        "<inscription><text>0</text></inscription></arc>",
    ],
)
def test_zero_inhibitor_weights_in_every_dialect(
    inhibitor: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "z.pnml"
    path.write_text(pnml(PLACE.format(m=1) + '<transition id="t"/>' + inhibitor))
    for command in ("check", "verify", "export"):
        assert "weight 0 must be >= 1" in located_error(capsys, command, str(path))


# ---------------------------------------------------------------- 6. budgets
@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "-1", "0"])
def test_timeouts_that_are_not_positive_numbers(
    value: str, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = run(capsys, "verify", str(MODEL), f"--timeout={value}")
    assert code == 2 and "--timeout" in err


UNBOUNDED = """net Unb {
  place A = 1, B, C, D, E, F;
  transition T1: A -> A, B;
  transition T2: B -> C, D;
  transition T3: C -> E;
  transition T4: D, E -> F, A;
  transition T5: F -> B, B;
}
"""
PEAK = """
import sys
import pnl, pnl.cli, pnl.compiler.analysis.verify
from pnl.compiler.analysis.memory import peak_rss_bytes
from pnl.compiler.analysis.verify import Options, verify
net = pnl.load(sys.argv[1])
base = peak_rss_bytes()
report = verify(net, Options(max_states=10**8, max_bytes=int(sys.argv[2]) * 10**6))
print(base, peak_rss_bytes(), report.space.reason)
"""


@pytest.mark.slow
@pytest.mark.parametrize("mb", [20, 40])
def test_the_memory_budget_bounds_the_peak(mb: int, tmp_path: Path) -> None:
    import subprocess
    import sys

    model = tmp_path / "unb.pnl"
    model.write_text(UNBOUNDED)
    proc = subprocess.run(
        [sys.executable, "-c", PEAK, str(model), str(mb)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    base, peak, *reason = proc.stdout.split()
    assert "memory budget" in " ".join(reason), proc.stdout + proc.stderr
    assert int(peak) - int(base) <= mb * 10**6, (int(peak) - int(base)) / 1e6


# ---------------------------------------------------------------- 7. diagnostics
@pytest.mark.parametrize(
    "data,col",
    [
        (b"net N {\n  place A\0 = 1; }\n", 10),
        (b"net N {\n  place A\xff = 1; }\n", 10),
        (b"\xef\xbb\xbfnet \xc3\xa9 N {\xc3", 10),
        (b"net N { place \xe2\x82 B; }", 15),
    ],
)
def test_encoding_errors_show_the_line_and_a_caret(
    data: bytes, col: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "b.pnl"
    path.write_bytes(data)
    err = located_error(capsys, "check", str(path))
    head, line, caret = err.splitlines()[:3]
    assert f":{col}: error: not a text file" in head
    assert ("N" in line or "place" in line) and caret.strip() == "^"
    assert caret.index("^") - 4 == col - 1  # under the offending character


# ---------------------------------------------------------------- 8. files
@pytest.mark.parametrize("umask", [0o022, 0o027, 0o077])
def test_outputs_respect_the_umask(
    umask: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    old = os.umask(umask)
    try:
        outs = {
            "x.dot": ["dot", str(MODEL), "-o", str(tmp_path / "x.dot")],
            "x.pnml": ["export", str(MODEL), "-q", "-o", str(tmp_path / "x.pnml")],
            "x.json": [
                "compile",
                str(MODEL),
                "--target",
                "runtime",
                "-o",
                str(tmp_path / "x.json"),
            ],
            "t.jsonl": [
                "run",
                str(MODEL),
                "--max-firings",
                "3",
                "-q",
                "--trace",
                str(tmp_path / "t.jsonl"),
            ],
        }
        for name, argv in outs.items():
            assert run(capsys, *argv)[0] == 0
            assert stat.S_IMODE(os.stat(tmp_path / name).st_mode) == 0o666 & ~umask, name
        (tmp_path / "x.dot").chmod(0o640)  # an existing file keeps its mode
        assert run(capsys, *outs["x.dot"])[0] == 0
        assert stat.S_IMODE(os.stat(tmp_path / "x.dot").st_mode) == 0o640
    finally:
        os.umask(old)


# ---------------------------------------------------------------- 9. the command line
@pytest.mark.parametrize(
    "argv,command",
    [
        (["verify", str(MODEL), "--max-state", "10"], "verify"),
        (["verify", str(MODEL), "--foo"], "verify"),
        (["run", str(MODEL), "--max-firing", "3"], "run"),
        (["check", str(MODEL), "--dump"], "check"),
        (["compile", str(MODEL), "--targ", "c"], "compile"),
    ],
)
def test_options_are_never_abbreviated_and_usage_is_the_commands(
    argv: list[str], command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"usage: pnlc {command} ")


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out.strip() == f"pnlc {pnl.__version__}"


def test_both_replays_read_the_same_witnesses(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    trace = tmp_path / "t.jsonl"
    assert (
        run(capsys, "run", str(MODEL), "--max-firings", "15", "-q", "--trace", str(trace))[0] == 0
    )
    listing = tmp_path / "w.txt"
    listing.write_text("ph0.TAKE_LEFT\nph1.TAKE_LEFT  # two steps\n")
    for witness in (str(trace), str(listing), "ph0.TAKE_LEFT,ph1.TAKE_LEFT"):
        for command in ("verify", "run"):
            code, _, err = run(capsys, command, str(MODEL), "--replay", witness)
            assert code == 0, (command, witness, err)
    for bad, expected in (("ph0.TAKE_LEFT,NOPE", 2), ("ph0.TAKE_LEFT,ph0.TAKE_LEFT", 1)):
        codes = {run(capsys, c, str(MODEL), "--replay", bad)[0] for c in ("verify", "run")}
        assert codes == {expected}, bad


# ---------------------------------------------------------------- the contract
@pytest.mark.parametrize(
    "exc", [RuntimeError("boom"), RecursionError(), KeyError("k"), ValueError()]
)
def test_an_escaping_exception_is_an_internal_error_exit_4(
    exc: Exception, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import pnl.frontend

    def explode(*args: object, **kwargs: object) -> None:
        raise exc

    monkeypatch.setattr(pnl.frontend, "check_file", explode)
    monkeypatch.setattr(pnl.frontend, "load_file", explode)
    for command in ("check", "verify", "dot"):
        code, _, err = run(capsys, command, str(MODEL))
        assert code == Exit.INTERNAL == 4
        assert err.count("\n") == 1 and err.startswith("pnlc: internal error: ")
        assert "report" in err


def test_every_command_reads_every_format(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pnml_path = tmp_path / "m.pnml"
    ir_path = tmp_path / "m.json"
    assert run(capsys, "export", str(MODEL), "-q", "-o", str(pnml_path))[0] == 0
    assert run(capsys, "compile", str(MODEL), "--target", "runtime", "-o", str(ir_path))[0] == 0
    for path in (str(MODEL), str(pnml_path), str(ir_path)):
        for argv in (
            ["check", path],
            ["dot", path],
            ["verify", path, "--max-states", "100", "--no-progress"],
            ["run", path, "--max-firings", "5", "-q"],
            ["export", path, "-q"],
            ["compile", path, "--target", "runtime", "-o", str(tmp_path / "again.json")],
        ):
            code, _, err = run(capsys, *argv)
            assert code in (0, 1, 3), (argv, err)


def test_a_closed_pipe_is_an_error_naming_the_output(tmp_path: Path) -> None:
    from pnl.fileio import Output, OutputError

    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    out = Output(fifo)
    os.close(reader)
    with pytest.raises(OutputError) as info:
        out.write(b"x" * 200_000)
        out.commit()
    assert info.value.filename == str(fifo) and "Broken pipe" in str(info.value)
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
