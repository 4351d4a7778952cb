"""Write a :class:`~pnl.ir.Net` as flat ``.pnl`` text (used by ``pnlc import``).

The output is one ``net NAME { ... }`` with every place and transition at top level.  Names
that are not identifiers of the grammar (``[A-Za-z_][A-Za-z0-9_]*``) or that are keywords are
mangled deterministically (invalid characters become ``_``, keywords get a trailing ``_``,
clashes get ``_2``, ``_3``, ... in declaration order) and the original name is kept in a
comment on the declaration.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); _ = b.place("a place", 1); _ = b.place("net")
>>> _ = b.transition("go", pre={"a place": 1}, post={"net": 2})
>>> print(write_pnl(b.build()))
net n {
    place a_place = 1;  // "a place"
    place net_;  // "net"
    transition go: a_place -> 2*net_;
}
<BLANKLINE>
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence

from pnl.ir import (
    And,
    BoolConst,
    Compare,
    HostCall,
    HostRole,
    Net,
    Not,
    Or,
    Predicate,
    PropertyKind,
)
from pnl.temporal import formula_text

KEYWORDS = frozenset(
    """import subnet net port in out shared place capacity host transition inhibit read delay
    priority guard action exp uniform instance property deadlock_free bound invariant reachable
    final mutex and or not true false""".split()
)
_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def mangle(name: str) -> str:
    """One name made a valid, non-keyword identifier (without clash handling)."""
    out = re.sub(r"[^A-Za-z0-9_]", "_", name) or "_"
    if out[0].isdigit():
        out = "_" + out
    if out in KEYWORDS:
        out += "_"
    return out


def mangle_all(names: Iterable[str], taken: set[str] | None = None) -> list[str]:
    """Mangle ``names`` in order, resolving clashes with ``_2``, ``_3``, ..."""
    used = set() if taken is None else taken
    out = []
    for n in names:
        base = mangle(n)
        cand, k = base, 2
        while cand in used:
            cand = f"{base}_{k}"
            k += 1
        used.add(cand)
        out.append(cand)
    return out


def _arcs(arcs: Sequence[tuple[int, int]], names: Sequence[str]) -> str:
    return ", ".join(names[p] if w == 1 else f"{w}*{names[p]}" for p, w in arcs)


def _call(c: HostCall) -> str:
    if not c.args:
        return c.name
    args = ", ".join(
        '"' + a.replace('"', '\\"') + '"' if isinstance(a, str) else str(a) for a in c.args
    )
    return f"{c.name}({args})"


def predicate_pnl(pred: Predicate, names: Sequence[str]) -> str:
    """A predicate in ``.pnl`` syntax (names already mangled)."""
    if isinstance(pred, Compare):
        parts: list[str] = []
        for p, c in pred.terms:
            term = names[p] if abs(c) == 1 else f"{abs(c)}*{names[p]}"
            if not parts:
                parts.append(term if c > 0 else f"0 - {term}")
            else:
                parts.append(f"+ {term}" if c > 0 else f"- {term}")
        lhs = " ".join(parts) if parts else "0"
        const = str(pred.const) if pred.const >= 0 else f"0 - {-pred.const}"
        return f"{lhs} {pred.op} {const}"
    if isinstance(pred, BoolConst):
        return "true" if pred.value else "false"
    if isinstance(pred, And):
        if not pred.items:
            return "true"
        return "(" + " and ".join(predicate_pnl(i, names) for i in pred.items) + ")"
    if isinstance(pred, Or):
        if not pred.items:
            return "false"
        return "(" + " or ".join(predicate_pnl(i, names) for i in pred.items) + ")"
    if isinstance(pred, Not):
        return "not (" + predicate_pnl(pred.item, names) + ")"
    raise TypeError(pred)


def _comment(orig: str, new: str) -> str:
    return "" if orig == new else "  // " + '"' + orig.replace("\n", " ") + '"'


def write_pnl(net: Net) -> str:
    """The flat ``.pnl`` text of ``net`` (see the module doc)."""
    taken: set[str] = set()
    pn = mangle_all(net.place_names, taken)
    tn = mangle_all((t.name for t in net.transitions), taken)
    net_name = mangle(net.name)
    lines = [f"net {net_name} {{" + _comment(net.name, net_name)]
    for p in net.places:
        item = pn[p.index]
        if p.initial:
            item += f" = {p.initial}"
        if p.capacity is not None:
            item += f" capacity {p.capacity}"
        if p.host is HostRole.INPUT:
            item += " host in"
        elif p.host is HostRole.OUTPUT:
            item += " host out"
        lines.append(f"    place {item};" + _comment(p.name, pn[p.index]))
    for t in net.transitions:
        text = f"    transition {tn[t.index]}: {_arcs(t.pre, pn)} -> {_arcs(t.post, pn)}"
        text = text.replace(":  ->", ": ->").rstrip()
        if t.inhibit:
            text += f" inhibit {_arcs(t.inhibit, pn)}"
        if t.read:
            text += f" read {_arcs(t.read, pn)}"
        if not t.timing.is_immediate:
            text += f" {t.timing}"
        if t.priority:
            text += f" priority {t.priority}" if t.priority > 0 else f" priority 0 - {-t.priority}"
        if t.guard is not None:
            text += f" guard {_call(t.guard)}"
        if t.action is not None:
            text += f" action {_call(t.action)}"
        lines.append(text + ";" + _comment(t.name, tn[t.index]))
    used = set(taken)
    for prop, pname in zip(
        net.properties, mangle_all((p.name for p in net.properties), used), strict=True
    ):
        kind = prop.kind.value
        body = kind if prop.predicate is None else f"{kind} {predicate_pnl(prop.predicate, pn)}"
        if prop.kind in (PropertyKind.CTL, PropertyKind.LTL) and prop.formula is not None:
            body = f"{kind} {formula_text(prop.formula, pn, tn)}"
        lines.append(f"    property {pname}: {body};" + _comment(prop.name, pname))
    for fin, fname in zip(net.finals, mangle_all((f.name for f in net.finals), used), strict=True):
        lines.append(
            f"    final {fname}: {predicate_pnl(fin.predicate, pn)};" + _comment(fin.name, fname)
        )
    lines.append("}")
    return "\n".join(lines) + "\n"
