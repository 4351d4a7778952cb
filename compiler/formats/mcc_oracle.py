"""The Model Checking Contest's answer files (``oracle/*.out``), for tests and benchmarks.

An answer file starts with a line ``<Model> <Examination>`` and then holds one line per
answer: ``FORMULA <name> TRUE|FALSE|<integer> TECHNIQUES <words>`` (formulas, UpperBounds,
the global properties such as ``ReachabilityDeadlock``) or ``STATE_SPACE <what> <integer>
TECHNIQUES ...`` (read under the name ``STATE_SPACE <what>``).

>>> read_oracle_text('''Kanban-PT-00005 UpperBounds
... FORMULA Kanban-PT-00005-UpperBounds-00 5 TECHNIQUES ORACLE2025
... FORMULA Kanban-PT-00005-UpperBounds-01 TRUE TECHNIQUES ORACLE2025
... STATE_SPACE STATES 2546432 TECHNIQUES TEDD2023
... ''')
{'Kanban-PT-00005-UpperBounds-00': 5, 'Kanban-PT-00005-UpperBounds-01': True, \
'STATE_SPACE STATES': 2546432}
>>> oracle_path("mcc/Kanban-PT-00005", "CTLCardinality").name
'Kanban-PT-00005-CTLC.out'
"""

from __future__ import annotations

import re
from pathlib import Path

from pnl.diagnostics import Diagnostic, PnlError
from pnl.span import Source, Span

#: The suffix of the answer file of each examination (``oracle/<Model>-<suffix>.out``).
ORACLE_SUFFIX = {
    "ReachabilityCardinality": "RC",
    "ReachabilityFireability": "RF",
    "UpperBounds": "UB",
    "CTLCardinality": "CTLC",
    "CTLFireability": "CTLF",
    "LTLCardinality": "LTLC",
    "LTLFireability": "LTLF",
    "ReachabilityDeadlock": "RD",
    "OneSafe": "OS",
    "QuasiLiveness": "QL",
    "Liveness": "L",
    "StableMarking": "SM",
    "StateSpace": "SS",
}

_LINE = re.compile(r"^(?:FORMULA (\S+)|STATE_SPACE (\S+)) (TRUE|FALSE|-?\d+)(?: TECHNIQUES\b.*)?$")


def oracle_path(model_dir: str | Path, examination: str) -> Path:
    """Where the answers of ``examination`` for the model in ``model_dir`` are."""
    d = Path(model_dir)
    return d / "oracle" / f"{d.name}-{ORACLE_SUFFIX[examination]}.out"


def read_oracle_text(text: str, file: str = "<oracle>") -> dict[str, bool | int]:
    """The answers of an answer file's text, by name, in file order."""
    out: dict[str, bool | int] = {}
    errors: list[Diagnostic] = []
    for k, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if k == 1 or not s:
            continue
        m = _LINE.match(s)
        if m is None:
            errors.append(Diagnostic(Span(file, k, 1, k, len(line) + 1), "not an answer line"))
            continue
        name = m[1] if m[1] is not None else f"STATE_SPACE {m[2]}"
        v = m[3]
        out[name] = v == "TRUE" if v in ("TRUE", "FALSE") else int(v)
    if errors:
        raise PnlError(errors, {file: Source(file, text)})
    return out


def read_oracle(path: str | Path) -> dict[str, bool | int]:
    """The answers of the answer file at ``path`` (see :func:`read_oracle_text`)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise PnlError(
            [Diagnostic(Span(str(path), 0, 0, 0, 0), f"cannot read: {e.strerror}")]
        ) from e
    return read_oracle_text(text, str(path))


__all__ = ["ORACLE_SUFFIX", "oracle_path", "read_oracle", "read_oracle_text"]
