"""The MCC property-file reader and the answer-file reader, on the whole corpus and on bad input."""

from __future__ import annotations

import functools
from pathlib import Path

import pytest

from pnl.compiler.formats.mcc_oracle import oracle_path, read_oracle, read_oracle_text
from pnl.compiler.formats.mcc_xml import (
    examination,
    loads_properties,
    oracle_labels,
    read_labelled_properties,
    read_properties,
)
from pnl.compiler.formats.pnml_read import loads_pnml, read_pnml_ids
from pnl.diagnostics import PnlError
from pnl.ir import Compare, Net
from pnl.temporal import (
    FALSE,
    TRUE,
    All,
    And,
    Atom,
    Deadlock,
    Exists,
    Finally,
    Fireable,
    Globally,
    Next,
    Not,
    Or,
    Query,
    Until,
    is_ctl,
    is_ltl,
    reachability,
)

NET = loads_pnml(
    '<pnml><net id="n"><page id="g">'
    '<place id="p"><name><text>P</text></name></place><place id="q"/><place id="r"/>'
    '<transition id="t"/><transition id="u"/></page></net></pnml>'
)
IDS = {"p": "P", "q": "q", "r": "r", "t": "t", "u": "u"}


def _set(*formulas: str, exam: str = "CTLCardinality") -> str:
    props = "".join(
        f"<property><id>M-{exam}-{k:02d}</id><description>d</description>"
        f"<formula>{f}</formula></property>"
        for k, f in enumerate(formulas)
    )
    return (
        f'<?xml version="1.0"?>\n<property-set xmlns="http://mcc.lip6.fr/">{props}</property-set>'
    )


def _tc(*places: str) -> str:
    return "<tokens-count>" + "".join(f"<place>{p}</place>" for p in places) + "</tokens-count>"


def _le(a: str, b: str) -> str:
    return f"<integer-le>{a}{b}</integer-le>"


def _c(k: int | str) -> str:
    return f"<integer-constant>{k}</integer-constant>"


def _one(xml: str, exam: str = "CTLCardinality") -> Query:
    (q,) = loads_properties(_set(xml, exam=exam), NET, IDS)
    return q


def _errors(text: str, file: str = "CTLCardinality.xml") -> list[str]:
    with pytest.raises(PnlError) as e:
        loads_properties(text, NET, IDS, file)
    return e.value.render().splitlines()


# ---------------------------------------------------------------- the elements


def test_comparisons_are_linear_either_side() -> None:
    q = _one(f"<exists-path><finally>{_le(_tc('p', 'q'), _tc('r', 'p'))}</finally></exists-path>")
    assert q.formula == Exists(Finally(Atom(Compare(((1, 1), (2, -1)), "<=", 0))))
    q = _one(f"<exists-path><finally>{_le(_c(3), _tc('q', 'q'))}</finally></exists-path>")
    assert q.formula == Exists(Finally(Atom(Compare(((1, 2),), ">=", 3))))
    q = _one(f"<all-paths><globally>{_le(_tc('r'), _c(1))}</globally></all-paths>")
    assert q.formula == All(Globally(Atom(Compare(((2, 1),), "<=", 1))))
    assert q.logic == "ctl"


def test_tapaal_comparisons() -> None:
    for tag, op in [("integer-eq", "=="), ("integer-lt", "<"), ("integer-ge", ">=")]:
        q = _one(f"<exists-path><finally><{tag}>{_tc('p')}{_c(2)}</{tag}></finally></exists-path>")
        assert q.formula == Exists(Finally(Atom(Compare(((0, 1),), op, 2))))


def test_connectives_fireability_deadlock_until_next() -> None:
    f = (
        "<exists-path><until><before><conjunction><is-fireable><transition>u</transition>"
        "<transition>t</transition></is-fireable><negation><deadlock/></negation></conjunction>"
        "</before><reach><disjunction><true/><false/></disjunction></reach></until></exists-path>"
    )
    q = _one(f)
    assert q.formula == Exists(Until(And((Fireable((0, 1)), Not(Deadlock()))), Or((TRUE, FALSE))))
    q = _one("<all-paths><next><deadlock/></next></all-paths>", exam="LTLFireability")
    assert q.formula == All(Next(Deadlock())) and q.logic == "ltl"


def test_place_bound_is_a_bound_query() -> None:
    (q,) = loads_properties(
        _set("<place-bound><place>q</place><place>p</place></place-bound>", exam="UpperBounds"),
        NET,
        IDS,
        "UpperBounds.xml",
    )
    assert (q.formula, q.logic, q.bound) == (None, "bound", (1, 0))


def test_ids_map_to_the_nets_names() -> None:
    q = _one(f"<exists-path><finally>{_le(_tc('p'), _c(0))}</finally></exists-path>")
    assert q.formula == Exists(Finally(Atom(Compare(((0, 1),), "<=", 0))))
    # Without the map an id must be a name: "p" is not, "P" is.
    with pytest.raises(PnlError, match="unknown place 'p'"):
        loads_properties(
            _set(f"<exists-path><finally>{_le(_tc('p'), _c(0))}</finally></exists-path>"), NET
        )


def test_logic_from_the_examination_and_nested_all_paths() -> None:
    g = f"<globally>{_le(_tc('q'), _c(1))}</globally>"
    assert _one(f"<all-paths>{g}</all-paths>", "ReachabilityCardinality").logic == "reachability"
    assert _one(f"<all-paths>{g}</all-paths>", "CTLCardinality").logic == "ctl"
    q = _one(f"<all-paths><all-paths>{g}</all-paths></all-paths>", "LTLCardinality")
    assert q.logic == "ltl" and isinstance(q.formula, All) and isinstance(q.formula.path, Globally)


def test_examination_names() -> None:
    assert examination("x/UpperBounds.xml") == "UpperBounds"
    assert examination("q.xml", "M-ReachabilityFireability-2025-03") == "ReachabilityFireability"
    assert examination("q.xml", "M.TRUE-1") is None


def test_oracle_labels_put_2023_ids_first() -> None:
    ids = [f"M-CTLCardinality-2025-{k:02d}" for k in range(12)]
    ids += [f"M-CTLCardinality-2023-{k:02d}" for k in range(12, 16)]
    labelled = oracle_labels([Query(i, None, "ctl") for i in ids])
    assert [q.id for _, q in labelled[:5]] == ids[12:] + ids[:1]
    assert [label for label, _ in labelled] == [f"M-CTLCardinality-{k:02d}" for k in range(16)]
    with pytest.raises(ValueError):
        oracle_labels([Query("nonsense", None, "ctl")])


# ---------------------------------------------------------------- bad files


def test_truncated_file_is_located() -> None:
    text = _set(f"<exists-path><finally>{_le(_tc('q'), _c(1))}</finally></exists-path>")
    for cut in (len(text) // 3, len(text) - 5):
        lines = _errors(text[:cut])
        assert lines[0].startswith("CTLCardinality.xml:") and "malformed XML" in lines[0]


def test_unknown_element_place_transition_and_bad_integer_all_at_once() -> None:
    text = _set(
        "<exists-path><finally><frobnicate/></finally></exists-path>",
        f"<exists-path><finally>{_le(_tc('nowhere'), _c(1))}</finally></exists-path>",
        "<exists-path><finally><is-fireable><transition>T9</transition></is-fireable>"
        "</finally></exists-path>",
        f"<exists-path><finally>{_le(_tc('q'), _c('two'))}</finally></exists-path>",
    )
    heads = [ln for ln in _errors(text) if ": error: " in ln]
    assert len(heads) == 4
    assert "unknown element <frobnicate>" in heads[0]
    assert "unknown place 'nowhere'" in heads[1]
    assert "unknown transition 'T9'" in heads[2]
    assert "not an integer: 'two'" in heads[3]
    assert all(h.startswith("CTLCardinality.xml:2:") for h in heads)


def test_located_with_line_and_caret() -> None:
    text = (
        '<property-set xmlns="http://mcc.lip6.fr/">\n<property><id>M-CTLCardinality-00</id>\n'
        "<formula>\n  <exists-path><next/></exists-path>\n</formula></property></property-set>"
    )
    lines = _errors(text)
    assert lines[0] == "CTLCardinality.xml:4:16: error: <next> needs 1 child element(s), has 0"
    assert lines[1].strip() == "<exists-path><next/></exists-path>"
    assert lines[2].strip().startswith("^")


def test_formula_outside_its_logic() -> None:
    ctl = f"<exists-path><finally><all-paths><next>{_le(_tc('q'), _c(1))}</next></all-paths>"
    ctl += "</finally></exists-path>"
    assert (
        "not an LTL formula" in _errors(_set(ctl, exam="LTLCardinality"), "LTLCardinality.xml")[0]
    )
    assert "E F or A G" in _errors(_set(ctl), "ReachabilityCardinality.xml")[0]
    ltl = f"<all-paths><finally><globally>{_le(_tc('q'), _c(1))}</globally></finally></all-paths>"
    assert "not a CTL formula" in _errors(_set(ltl))[0]
    assert "<place-bound>" in _errors(_set(ltl), "UpperBounds.xml")[0]
    assert "<place-bound> in a" in _errors(_set("<place-bound><place>q</place></place-bound>"))[0]


def test_not_a_property_set_and_unsafe_xml() -> None:
    assert "root is <pnml>" in _errors("<pnml/>")[0]
    bomb = '<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "aaaa">]><property-set>&a;</property-set>'
    assert "unsafe XML" in _errors(bomb)[0]


def test_missing_file() -> None:
    with pytest.raises(PnlError, match="cannot read"):
        read_properties("/nonexistent/CTLCardinality.xml", NET)


def test_oracle_reader_rejects_garbage() -> None:
    with pytest.raises(PnlError, match="not an answer line"):
        read_oracle_text("M UpperBounds\nFORMULA M-UpperBounds-00 maybe\n")


# ---------------------------------------------------------------- the corpus


def _property_files(corpus: Path) -> list[Path]:
    files = [
        f
        for f in sorted((corpus / "mcc").glob("*/*.xml"))
        if f.name != "GenericPropertiesVerdict.xml"
    ]
    assert len(files) >= 180
    return files


@functools.cache
def _corpus_queries(corpus: Path) -> list[tuple[Path, str, Net, list[tuple[str, Query]], dict]]:  # type: ignore[type-arg]
    """Every property file of the corpus, read once: (file, examination, net, labelled
    queries, the oracle's answers)."""
    out = []
    nets: dict[Path, tuple[Net, dict[str, str]]] = {}
    for f in _property_files(corpus):
        if f.parent not in nets:
            nets[f.parent] = read_pnml_ids(str(f.parent / "model.pnml"))
        net, ids = nets[f.parent]
        exam = examination(f)
        assert exam is not None
        labelled = read_labelled_properties(f, net, ids)
        out.append((f, exam, net, labelled, read_oracle(oracle_path(f.parent, exam))))
    return out


def test_every_corpus_property_file_reads_and_matches_its_oracle(corpus: Path) -> None:
    for f, exam, _, labelled, answers in _corpus_queries(corpus):
        assert [label for label, _ in labelled] == list(answers), f
        for _, q in labelled:
            if exam == "UpperBounds":
                assert q.logic == "bound" and q.bound and q.formula is None
                assert all(isinstance(answers[lbl], int) for lbl, _ in labelled)
            else:
                assert q.formula is not None
                assert {"ctl": is_ctl, "ltl": is_ltl}.get(q.logic, reachability)(q.formula)
                assert isinstance(next(iter(answers.values())), bool)


def test_docs_examples_run(corpus: Path, root: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import re

    text = (root / "docs" / "queries.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 3
    model_dir = corpus / "mcc" / "Kanban-PT-00005"
    monkeypatch.chdir(model_dir)
    env: dict[str, object] = {"model_dir": model_dir}
    for code in blocks:
        exec(compile(code, "queries.md", "exec"), env)
    assert len(env["pairs"]) == 16 and env["expected"] in (True, False)  # type: ignore[arg-type]


# ---------------------------------------------------------------- labels against the oracle


def _at_start(f: object, net: object) -> bool | None:
    """What the initial marking alone decides about ``f`` (None: it does not decide).

    Every path starts in m0, so ``F p``/``[q U p]`` hold there when ``p`` does, ``G p``
    fails when ``p`` fails, whatever the quantifier.
    """
    from pnl.ir import evaluate
    from pnl.temporal import Const, Release, WeakUntil

    m0 = net.initial_marking()  # type: ignore[attr-defined]
    ev = lambda g: _at_start(g, net)  # noqa: E731
    if isinstance(f, Atom):
        return evaluate(f.pred, m0)
    if isinstance(f, Const):
        return f.value
    if isinstance(f, Fireable):
        ts = [net.transitions[t] for t in f.transitions]  # type: ignore[attr-defined]
        return any(all(m0[p] >= w for p, w in t.pre) and not t.inhibit for t in ts)
    if isinstance(f, Not):
        v = ev(f.item)
        return None if v is None else not v
    if isinstance(f, And | Or):
        vals = [ev(i) for i in f.items]
        decisive = isinstance(f, Or)
        if decisive in vals:
            return decisive
        return None if None in vals else not decisive
    if isinstance(f, All | Exists):
        return ev(f.path)
    if isinstance(f, Finally):
        return True if ev(f.item) is True else None
    if isinstance(f, Globally):
        return False if ev(f.item) is False else None
    if isinstance(f, Until):
        right = ev(f.right)
        if right is True:
            return True
        return False if right is False and ev(f.left) is False else None
    assert not isinstance(f, Release | WeakUntil)
    return None  # Next, Deadlock


def test_labels_match_the_oracle_where_the_initial_marking_decides(corpus: Path) -> None:
    decided = quirk = 0
    for _, exam, net, labelled, answers in _corpus_queries(corpus):
        if exam == "UpperBounds":
            continue
        for label, q in labelled:
            v = _at_start(q.formula, net)
            if v is not None:
                decided += 1
                quirk += "-2023-" in q.id
                assert answers[label] is v, (label, q.id)
    assert decided >= 300 and quirk >= 5, (decided, quirk)


def test_ctl_2023_ids_come_first(corpus: Path) -> None:
    f = corpus / "mcc" / "Kanban-PT-00005" / "CTLCardinality.xml"
    net, ids = read_pnml_ids(str(f.parent / "model.pnml"))
    labelled = read_labelled_properties(f, net, ids)
    if not any("-2023-" in q.id for _, q in labelled):
        pytest.skip("this corpus version has no 2023 ids in Kanban's CTLCardinality")
    assert labelled[0][0] == "Kanban-PT-00005-CTLCardinality-00"
    assert labelled[0][1].id == "Kanban-PT-00005-CTLCardinality-2023-12"
    assert labelled[4][1].id == "Kanban-PT-00005-CTLCardinality-2025-00"


def test_mangled_corpus_files_fail_cleanly(corpus: Path) -> None:
    import random

    f = corpus / "mcc" / "Kanban-PT-00005" / "LTLCardinality.xml"
    net, ids = read_pnml_ids(str(f.parent / "model.pnml"))
    data = f.read_bytes()
    rng = random.Random(17)
    for _ in range(40):
        k = rng.randrange(len(data))
        variants = [data[:k], data[:k] + b"x" + data[k + 1 :], data[:k] + data[k + 7 :]]
        for v in variants:
            try:
                loads_properties(v, net, ids, "LTLCardinality.xml")
            except PnlError as e:
                assert e.diagnostics and e.diagnostics[0].span.file == "LTLCardinality.xml"
