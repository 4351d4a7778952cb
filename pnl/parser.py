"""Parse ``.pnl`` text into a :class:`pnl.ast.Module` (Lark, LALR(1)).

Syntax errors are collected (the parser resumes after each one) and raised
together as one :class:`~pnl.diagnostics.PnlError`.

>>> from pnl.span import Source
>>> mod = parse(Source("m.pnl", "net N { place A = 1; transition T: A -> A; }"))
>>> [type(m).__name__ for m in mod.nets[0].members]
['PlaceDecl', 'TransDecl']
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any, TypeVar

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from pnl import ast
from pnl.diagnostics import Diagnostics
from pnl.ir import HostRole, PropertyKind, TimingKind
from pnl.lexer import PnlLexer
from pnl.limits import MAX_DEPTH, MAX_INT, MAX_LITERAL_DIGITS
from pnl.span import Source, Span

_GRAMMAR = Path(__file__).with_name("grammar.lark")
MAX_SYNTAX_ERRORS = 20


_N = TypeVar("_N")


class _LimitError(Exception):
    """A limit of :mod:`pnl.limits` passed while parsing: reported at ``span``."""

    def __init__(self, span: Span, message: str) -> None:
        super().__init__(message)
        self.span = span
        self.message = message


class _ToAst(Transformer[Token, Any]):
    """Parse tree -> AST, run inside the LALR parser (no tree is built).

    Every node gets a span covering its children's spans; keywords are not
    children, so a statement's span starts at its first name or value.
    """

    def __init__(self) -> None:
        super().__init__()
        self.file = "<string>"
        self.depth: dict[int, int] = {}  # id(node) -> nesting depth (see pnl.limits)

    def _nest(self, node: _N, *children: Any, flat: Any = None) -> _N:
        """Record the nesting depth of ``node``: one more than its deepest child, except for
        the ``flat`` child (the left operand of a sum, the operand of a minus sign), which
        the folding functions walk iteratively; refuse it past ``MAX_DEPTH``."""
        depth = 1 + max((self.depth.get(id(c), 0) for c in children), default=0)
        if flat is not None:
            depth = max(depth, self.depth.get(id(flat), 1))
        if depth > MAX_DEPTH:
            span = getattr(node, "span", Span(self.file, 0, 0, 0, 0))
            message = f"expression nested more than {MAX_DEPTH} levels deep (see pnl.limits)"
            raise _LimitError(span, message)
        self.depth[id(node)] = depth
        return node

    # -- spans: a rule's span covers its first to its last child that has one
    @staticmethod
    def _edge(item: Any, last: bool) -> tuple[int, int] | None:
        """(line, col) where ``item`` starts, or where it ends if ``last``."""
        kind = type(item)
        if kind is Token:
            if last:
                return item.end_line, item.end_column
            return item.line, item.column
        if kind is list or kind is tuple:
            for x in reversed(item) if last else item:
                pos = _ToAst._edge(x, last)
                if pos is not None:
                    return pos
            return None
        span = getattr(item, "span", None)
        if span is None or span.line == 0:
            return None
        return (span.end_line, span.end_col) if last else (span.line, span.col)

    def _cover(self, ch: list[Any]) -> Span:
        first, last = self._edge(ch, False), self._edge(ch, True)
        if first is None or last is None:
            return Span(self.file, 0, 0, 0, 0)
        return Span(self.file, first[0], first[1], last[0], last[1])

    def _tok(self, tok: Token) -> Span:
        return Span(self.file, tok.line, tok.column, tok.end_line, tok.end_column)  # type: ignore[arg-type]

    # -- module
    def start(self, items: list[Any]) -> list[Any]:
        return items

    def import_decl(self, ch: list[Any]) -> ast.ImportDecl:
        target = ch[0]
        if isinstance(target, Token) and target.type == "STRING":
            return ast.ImportDecl(_unquote(str(target)), True, self._cover(ch))
        return ast.ImportDecl(str(target), False, self._cover(ch))

    def dotted(self, ch: list[Token]) -> Token:
        tok = Token.new_borrow_pos("DOTTED", ".".join(str(t) for t in ch), ch[0])
        tok.end_line, tok.end_column = ch[-1].end_line, ch[-1].end_column
        return tok

    def net_decl(self, ch: list[Any]) -> ast.NetDecl:
        return ast.NetDecl(str(ch[0]), True, (), _flatten(ch[1:]), self._cover(ch))

    def subnet_decl(self, ch: list[Any]) -> ast.NetDecl:
        params = tuple(ch[1] or ())
        return ast.NetDecl(str(ch[0]), False, params, _flatten(ch[2:]), self._cover(ch))

    def params(self, ch: list[Any]) -> list[ast.Param]:
        return [p for p in ch if p is not None]

    def param(self, ch: list[Any]) -> ast.Param:
        return ast.Param(str(ch[0]), ch[1], self._cover(ch))

    # -- members
    def port_decl(self, ch: list[Any]) -> list[ast.PortDecl]:
        kind: ast.PortKind = ch[0]
        return [ast.PortDecl(kind, str(t), self._tok(t)) for t in ch[1:]]

    def arc_kind(self, ch: list[Token]) -> ast.ArcKind:
        return ast.ArcKind(str(ch[0]))

    def port_kind(self, ch: list[Token]) -> ast.PortKind:
        return ast.PortKind(str(ch[0]))

    def place_decl(self, ch: list[ast.PlaceDecl]) -> list[ast.PlaceDecl]:
        return list(ch)

    def place_item(self, ch: list[Any]) -> ast.PlaceDecl:
        capacity: ast.Expr | None = None
        host = HostRole.NONE
        for opt, value in ch[2:]:
            if opt == "capacity":
                capacity = value
            else:
                host = value
        return ast.PlaceDecl(str(ch[0]), ch[1], capacity, host, self._cover(ch))

    def capacity(self, ch: list[Any]) -> tuple[str, Any]:
        return ("capacity", ch[0])

    def host(self, ch: list[Any]) -> tuple[str, Any]:
        return ("host", ch[0])

    def host_dir(self, ch: list[Token]) -> HostRole:
        return HostRole(str(ch[0]))

    def trans_decl(self, ch: list[Any]) -> ast.TransDecl:
        inputs, outputs = ch[1] if ch[1] is not None else ((), ())
        return ast.TransDecl(
            str(ch[0]), inputs, outputs, ch[2], tuple(ch[3:]), self._cover(ch), ch[1] is not None
        )

    def arcs(self, ch: list[Any]) -> tuple[tuple[ast.Arc, ...], tuple[ast.Arc, ...]]:
        return tuple(ch[0] or ()), tuple(ch[1] or ())

    def arc_decl(self, ch: list[Any]) -> ast.ArcDecl:
        return ast.ArcDecl(ch[0], ch[1], ch[2], self._cover(ch))

    def refinement(self, ch: list[Any]) -> ast.Refinement:
        binds = tuple(b for b in ch[1:] if b is not None)
        return ast.Refinement(str(ch[0]), binds, self._cover(ch))

    def arc_list(self, ch: list[ast.Arc]) -> list[ast.Arc]:
        return list(ch)

    def weighted_int(self, ch: list[Any]) -> ast.Arc:
        return ast.Arc(ast.Num(int(ch[0]), self._tok(ch[0])), ch[1], self._cover(ch))

    def weighted_name(self, ch: list[Any]) -> ast.Arc:
        return ast.Arc(ast.Ref((str(ch[0]),), self._tok(ch[0])), ch[1], self._cover(ch))

    def weighted_expr(self, ch: list[Any]) -> ast.Arc:
        return ast.Arc(ch[0], ch[1], self._cover(ch))

    def unit_arc(self, ch: list[Any]) -> ast.Arc:
        return ast.Arc(None, ch[0], self._cover(ch))

    def ref(self, ch: list[Token]) -> ast.Ref:
        return ast.Ref(tuple(str(t) for t in ch), self._cover(ch))

    def inhibit(self, ch: list[Any]) -> ast.TransOption:
        return ast.ArcsOption(ast.OptKind.INHIBIT, tuple(ch[0]), self._cover(ch))

    def read(self, ch: list[Any]) -> ast.TransOption:
        return ast.ArcsOption(ast.OptKind.READ, tuple(ch[0]), self._cover(ch))

    def delay(self, ch: list[Any]) -> ast.TransOption:
        return ast.DelayOption(ch[0], self._cover(ch))

    def priority(self, ch: list[Any]) -> ast.TransOption:
        return ast.PriorityOption(ch[0], self._cover(ch))

    def guard(self, ch: list[Any]) -> ast.TransOption:
        return ast.CallOption(ast.OptKind.GUARD, ch[0], self._cover(ch))

    def action(self, ch: list[Any]) -> ast.TransOption:
        return ast.CallOption(ast.OptKind.ACTION, ch[0], self._cover(ch))

    def fixed(self, ch: list[Any]) -> ast.Delay:
        return ast.Delay(TimingKind.FIXED, ch[0], None, self._cover(ch))

    def exponential(self, ch: list[Any]) -> ast.Delay:
        return ast.Delay(TimingKind.EXPONENTIAL, ch[0], ch[1], self._cover(ch))

    def pure_exponential(self, ch: list[Any]) -> ast.Delay:
        return ast.Delay(TimingKind.EXPONENTIAL, None, ch[0], self._cover(ch))

    def uniform(self, ch: list[Any]) -> ast.Delay:
        return ast.Delay(TimingKind.UNIFORM, ch[0], ch[1], self._cover(ch))

    def host_call(self, ch: list[Any]) -> ast.HostCallNode:
        args = tuple(a for a in ch[1:] if a is not None)
        return ast.HostCallNode(str(ch[0]), args, self._cover(ch))

    def inst_decl(self, ch: list[Any]) -> ast.InstDecl:
        binds = tuple(b for b in ch[2:] if b is not None)
        return ast.InstDecl(str(ch[0]), str(ch[1]), binds, self._cover(ch), self._tok(ch[1]))

    def binding(self, ch: list[Any]) -> ast.Binding:
        return ast.Binding(str(ch[0]), ch[1], self._cover(ch))

    def prop_decl(self, ch: list[Any]) -> ast.PropDecl:
        kind, expr = ch[1]
        if kind in (PropertyKind.CTL, PropertyKind.LTL):
            return ast.PropDecl(str(ch[0]), kind, None, self._cover(ch), expr)
        return ast.PropDecl(str(ch[0]), kind, expr, self._cover(ch))

    def p_deadlock(self, ch: list[Any]) -> tuple[PropertyKind, None]:
        return (PropertyKind.DEADLOCK_FREE, None)

    def p_bound(self, ch: list[Any]) -> tuple[PropertyKind, Any]:
        return (PropertyKind.BOUND, ch[0])

    def p_invariant(self, ch: list[Any]) -> tuple[PropertyKind, Any]:
        return (PropertyKind.INVARIANT, ch[0])

    def p_reachable(self, ch: list[Any]) -> tuple[PropertyKind, Any]:
        return (PropertyKind.REACHABLE, ch[0])

    def p_ctl(self, ch: list[Any]) -> tuple[PropertyKind, Any]:
        return (PropertyKind.CTL, ch[0])

    def p_ltl(self, ch: list[Any]) -> tuple[PropertyKind, Any]:
        return (PropertyKind.LTL, ch[0])

    def final_decl(self, ch: list[Any]) -> ast.FinalDecl:
        return ast.FinalDecl(str(ch[0]), ch[1], self._cover(ch))

    # -- predicates
    def b_or(self, ch: list[Any]) -> ast.BOr:
        left = ch[0].items if isinstance(ch[0], ast.BOr) else (ch[0],)
        return self._nest(ast.BOr((*left, ch[1]), self._cover(ch)), *left, ch[1])

    def b_and(self, ch: list[Any]) -> ast.BAnd:
        left = ch[0].items if isinstance(ch[0], ast.BAnd) else (ch[0],)
        return self._nest(ast.BAnd((*left, ch[1]), self._cover(ch)), *left, ch[1])

    def b_not(self, ch: list[Any]) -> ast.BNot:
        return self._nest(ast.BNot(ch[0], self._cover(ch)), ch[0])

    def b_cmp(self, ch: list[Any]) -> ast.Cmp:
        return self._nest(ast.Cmp(ch[0], str(ch[1]), ch[2], self._cover(ch)), ch[0], ch[2])

    def b_true(self, ch: list[Any]) -> ast.BConst:
        return ast.BConst(True, self._cover(ch))

    def b_false(self, ch: list[Any]) -> ast.BConst:
        return ast.BConst(False, self._cover(ch))

    def b_mutex(self, ch: list[Any]) -> ast.Mutex:
        return ast.Mutex(tuple(ch), self._cover(ch))

    # -- temporal formulas
    def query(self, ch: list[Any]) -> Any:
        return ch[0]

    def _op(self, op: str, args: list[Any], op_span: Span | None = None) -> ast.Temporal:
        span = self._cover(args)
        return ast.Temporal(op, tuple(args), span, op_span or span)

    def unary_op(self, ch: list[Token]) -> Token:
        return ch[0]

    def binary_op(self, ch: list[Token]) -> Token:
        return ch[0]

    def f_temporal(self, ch: list[Any]) -> ast.Temporal:
        tok, item = ch
        op, whole, at = str(tok), self._cover(ch), self._tok(tok)
        if len(op) == 1:
            return ast.Temporal(op, (item,), whole, at)
        first = Span(at.file, at.line, at.col, at.line, at.col + 1)
        second = Span(at.file, at.line, at.col + 1, at.line, at.col + 2)
        inner_span = Span(at.file, at.line, at.col + 1, whole.end_line, whole.end_col)
        inner = ast.Temporal(op[1], (item,), inner_span, second)
        return ast.Temporal(op[0], (inner,), whole, first)

    def f_not(self, ch: list[Any]) -> ast.Temporal:
        return self._op("not", ch)

    def f_and(self, ch: list[Any]) -> ast.Temporal:
        return self._op("and", ch)

    def f_or(self, ch: list[Any]) -> ast.Temporal:
        return self._op("or", ch)

    def f_implies(self, ch: list[Any]) -> ast.Temporal:
        return self._op("->", ch)

    def f_iff(self, ch: list[Any]) -> ast.Temporal:
        return self._op("<->", ch)

    def f_binary(self, ch: list[Any]) -> ast.Temporal:
        left, tok, right = ch
        return ast.Temporal(str(tok), (left, right), self._cover(ch), self._tok(tok))

    def f_deadlock(self, ch: list[Any]) -> ast.Deadlock:
        return ast.Deadlock(self._tok(ch[0]))

    def quoted_ref(self, ch: list[Token]) -> ast.Ref:
        """A name in double quotes (``fireable("t6.3")``): one part, taken as it is."""
        return ast.Ref((_unquote(str(ch[0])),), self._tok(ch[0]))

    def f_fireable(self, ch: list[Any]) -> ast.Fireable:
        return ast.Fireable(tuple(ch), self._cover(ch))

    # -- integer expressions
    def _bin(self, op: str, ch: list[Any]) -> ast.BinOp:
        node = ast.BinOp(op, ch[0], ch[1], self._cover(ch))
        left = ch[0]
        if op in "+-" and isinstance(left, ast.BinOp) and left.op in "+-":
            return self._nest(node, ch[1], flat=left)  # a sum: walked iteratively
        return self._nest(node, left, ch[1])

    def add(self, ch: list[Any]) -> ast.BinOp:
        return self._bin("+", ch)

    def sub(self, ch: list[Any]) -> ast.BinOp:
        return self._bin("-", ch)

    def mul(self, ch: list[Any]) -> ast.BinOp:
        return self._bin("*", ch)

    def div(self, ch: list[Any]) -> ast.BinOp:
        return self._bin("/", ch)

    def neg(self, ch: list[Any]) -> ast.Neg:
        node = ast.Neg(ch[0], self._cover(ch))
        if isinstance(ch[0], ast.Neg):
            return self._nest(node, flat=ch[0])  # minus signs in a row: walked iteratively
        return self._nest(node, ch[0])

    def num(self, ch: list[Token]) -> ast.Num:
        text = str(ch[0])
        if len(text) > MAX_LITERAL_DIGITS:
            raise _LimitError(
                self._tok(ch[0]),
                f"a number written with {len(text)} characters (at most "
                f"{MAX_LITERAL_DIGITS}): pnl integers lie within ±{MAX_INT:,} (see pnl.limits)",
            )
        value: int | float = float(text) if any(c in text for c in ".eE") else int(text)
        return ast.Num(value, self._tok(ch[0]))

    def string(self, ch: list[Token]) -> ast.Str:
        return ast.Str(_unquote(str(ch[0])), self._tok(ch[0]))


@functools.cache
def lark_parser(reference: bool = False) -> Lark:
    """The (cached) Lark LALR parser for the pnl grammar, building the AST as it parses.

    It scans with :class:`pnl.lexer.PnlLexer`; ``reference=True`` gives the same
    parser with Lark's own contextual lexer (the tests compare the two).
    """
    return Lark(
        _GRAMMAR.read_text(encoding="utf-8"),
        parser="lalr",
        start=["start", "query"],
        lexer="contextual" if reference else PnlLexer,
        maybe_placeholders=True,
        transformer=_ToAst(),
    )


def grammar_words() -> list[str]:
    """Every literal of the grammar (keywords and punctuation), sorted: the vocabulary a
    fuzzer splices into models.

    >>> words = grammar_words()
    >>> {"net", "transition", "inhibit", "->", ";"} <= set(words)
    True
    """
    return sorted(
        {str(t.pattern.value) for t in lark_parser().terminals if t.pattern.type == "str"}
    )


def _unquote(text: str) -> str:
    body = text[1:-1]
    return body.replace('\\"', '"').replace("\\\\", "\\")


def _flatten(items: list[Any]) -> tuple[Any, ...]:
    out: list[Any] = []
    for it in items:
        if isinstance(it, list):
            out.extend(it)
        else:
            out.append(it)
    return tuple(out)


# ------------------------------------------------------------------- errors


_READABLE = {
    "NAME": "a name",
    "INT": "an integer",
    "NUMBER": "a number",
    "STRING": "a string",
    "CMP": "a comparison (==, <=, ...)",
    "$END": "end of file",
}


def _expected_text(expected: set[str]) -> str:
    parser = lark_parser()
    names: set[str] = set()
    for term in expected:
        if term in _READABLE:
            names.add(_READABLE[term])
            continue
        try:
            pattern = parser.get_terminal(term).pattern
        except KeyError:
            names.add(term)
            continue
        if pattern.type == "str":
            names.add(f"'{pattern.value}'")
        else:
            names.add(term.lower())
    ordered = sorted(names, key=lambda s: (s != "';'", not s.startswith("'"), s))
    if len(ordered) > 8:
        ordered = ordered[:8] + ["..."]
    return ", ".join(ordered)


def _describe(tok: Token) -> str:
    if tok.type == "$END":
        return "end of file"
    return f"'{tok}'"


def _syntax_error(source: Source, err: UnexpectedInput, diags: Diagnostics) -> None:
    if isinstance(err, UnexpectedToken):
        tok = err.token
        if tok.type == "$END":
            span = _end_span(source)
        else:
            span = Span(
                source.name,
                tok.line or 1,
                tok.column or 1,
                tok.end_line or tok.line or 1,
                tok.end_column or (tok.column or 1) + max(1, len(str(tok))),
            )
        msg = f"syntax error: unexpected {_describe(tok)}, expected {_expected_text(err.expected)}"
        diags.error(span, msg)
    elif isinstance(err, UnexpectedCharacters):
        pos = err.pos_in_stream or 0
        ch = source.text[pos] if pos < len(source.text) else "?"
        span = Span(source.name, err.line, err.column, err.line, err.column + 1)
        diags.error(span, f"syntax error: unexpected character {ch!r}")
    elif isinstance(err, UnexpectedEOF):
        diags.error(_end_span(source), "syntax error: unexpected end of file")
    else:  # pragma: no cover - other UnexpectedInput kinds
        diags.error(_end_span(source), f"syntax error: {err}")


def _end_span(source: Source) -> Span:
    line = source.text.count("\n") + 1
    col = len(source.line_text(line)) + 1
    if col == 1 and line > 1 and not source.line_text(line):
        line -= 1
        col = len(source.line_text(line)) + 1
    return Span(source.name, line, col, line, col + 1)


def _error_offset(source: Source, text: str, err: UnexpectedInput) -> int:
    if isinstance(err, UnexpectedToken) and err.token.type == "$END":
        return len(text)
    pos = getattr(err, "pos_in_stream", None)
    if pos is None and isinstance(err, UnexpectedToken):
        pos = err.token.start_pos
    return int(pos) if pos is not None else len(text)


def _blank_statement(text: str, offset: int) -> str:
    """Blank (with spaces, keeping newlines) the statement around ``offset``.

    The statement runs from after the previous ``;``/``{``/``}`` to the next
    ``;`` (inclusive) or up to the next ``}``.  Used for error recovery only.
    """
    begin = max(text.rfind(c, 0, offset) for c in ";{}") + 1
    if offset < len(text) and text[offset] == "}":
        end = offset + 1  # an unexpected '}': drop it
    else:
        semi, brace = text.find(";", offset), text.find("}", offset)
        cands = [(semi + 1) if semi >= 0 else len(text), brace if brace >= 0 else len(text)]
        end = min(cands)
    end = max(end, offset + 1)
    blanked = "".join("\n" if ch == "\n" else " " for ch in text[begin:end])
    return text[:begin] + blanked + text[end:]


def parse_formula(source: Source) -> ast.TExpr:
    """Parse ``source`` as one temporal formula (the grammar's ``query`` start symbol, the
    rules of ``property NAME: ctl ...;``); raises ``PnlError`` on a syntax error.

    >>> f = parse_formula(Source("--query", "AG EF idle == 1"))
    >>> f.op, f.args[0].op, f.op_span.col
    ('A', 'G', 1)
    """
    diags = Diagnostics({source.name: source})
    parser = lark_parser()
    transformer = parser.options.transformer
    assert isinstance(transformer, _ToAst)
    transformer.file = source.name
    try:
        result: ast.TExpr = parser.parse(source.text, start="query")  # type: ignore[assignment]
    except UnexpectedInput as err:
        _syntax_error(source, err, diags)
    diags.raise_if_errors()
    return result


def parse(source: Source, reference: bool = False) -> ast.Module:
    """Parse one source; raises ``PnlError`` with all syntax errors found.

    After a syntax error the statement that holds it is blanked out and the
    text parsed again, so later, independent errors are reported too (up to
    ``MAX_SYNTAX_ERRORS``); the first error is always exact.
    """
    diags = Diagnostics({source.name: source})
    text = source.text
    items: list[Any] | None = None
    parser = lark_parser(reference)
    transformer = parser.options.transformer
    assert isinstance(transformer, _ToAst)
    transformer.file = source.name
    while True:
        transformer.depth = {}
        try:
            items = parser.parse(text, start="start")  # type: ignore[assignment]
            break
        except _LimitError as err:
            diags.error(err.span, err.message)
            break
        except UnexpectedInput as err:
            _syntax_error(source, err, diags)
            offset = _error_offset(source, text, err)
            if offset >= len(text) or len(diags.items) >= MAX_SYNTAX_ERRORS:
                break
            new_text = _blank_statement(text, offset)
            if new_text == text:
                break
            text = new_text
    transformer.depth = {}
    diags.raise_if_errors()
    assert items is not None
    imports = tuple(i for i in items if isinstance(i, ast.ImportDecl))
    nets = tuple(i for i in items if isinstance(i, ast.NetDecl))
    return ast.Module(source, imports, nets)
