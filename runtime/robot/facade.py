"""Declared experiments from Python: :func:`load_experiment` reads an experiment file and
loads its models with the loader it is given, :func:`run_experiment` runs the sweep, and
:func:`write_outputs` writes ``NAME.json``, ``NAME.csv``, ``NAME_stats.csv`` and the chart.

The robot application never imports the front end: the caller hands it one, like the
CLI (``pnlc experiment``) does::

    import pnl
    exp = load_experiment("models/dual_arm/fig8.toml", pnl.load)
    result = run_experiment(exp, seeds=range(1, 21), out_dir=Path("out/fig8"), workers=2)
    print(format_table(result)); write_outputs(result, Path("out/fig8"))

This module only gathers the machinery: :mod:`pnl.runtime.robot.experiment` (the file
format, in its docstring), :mod:`pnl.runtime.robot.sweep` (runs, their keys, the store,
in-process and Dask execution), :mod:`pnl.runtime.robot.stats` and
:mod:`pnl.runtime.robot.report`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from pnl.diagnostics import PnlError
from pnl.ir import Net
from pnl.runtime.robot import experiment as _experiment
from pnl.runtime.robot.experiment import Experiment, ExperimentError, RobotSpec, parse_seeds
from pnl.runtime.robot.report import format_table, to_csv, to_json, write_outputs
from pnl.runtime.robot.sweep import ProgressFn, SweepResult, run_sweep

ExperimentResult = SweepResult
ModelLoader = Callable[[str], Net]  # e.g. pnl.load: a model's path to its net


def checked(load: ModelLoader) -> Callable[[Path], Net]:
    """``load`` with a bad model as an :class:`ExperimentError` that carries every
    diagnostic of the failing stage (the rendered :class:`~pnl.diagnostics.PnlError`).

    >>> from pnl.diagnostics import Diagnostic
    >>> from pnl.span import Span
    >>> def bad(path: str) -> Net:
    ...     raise PnlError([Diagnostic(Span(path, 1, 8, 1, 9), "syntax error")])
    >>> try:
    ...     checked(bad)(Path("m.pnl"))
    ... except ExperimentError as err:
    ...     print(err)
    m.pnl:1:8: error: syntax error
    """

    def load_net(path: Path) -> Net:
        try:
            return load(str(path))
        except PnlError as err:
            raise ExperimentError(err.render()) from None

    return load_net


def load_experiment(path: str | Path, load: ModelLoader) -> Experiment:
    """Read and check an experiment file, loading its models with ``load`` (``pnl.load``
    for ``.pnl`` models); every problem is an :class:`ExperimentError`."""
    return _experiment.load_experiment(path, checked(load))


def run_experiment(
    exp: Experiment,
    seed: int | None = None,
    out_dir: Path | None = None,
    progress: ProgressFn | None = None,
    *,
    seeds: Sequence[int] | None = None,
    workers: int = 1,
    scheduler: str | None = None,
) -> SweepResult:
    """Run ``exp`` over ``seeds`` (or the one ``seed``; neither: the file's ``seeds``,
    else its ``seed``); with ``out_dir`` finished runs are stored there and reused."""
    if seed is not None and seeds is not None:
        raise ValueError("give seed or seeds, not both")
    chosen = (seed,) if seed is not None else None if seeds is None else tuple(seeds)
    return run_sweep(exp, chosen, out_dir, workers, scheduler, progress)


__all__ = [
    "Experiment",
    "ExperimentError",
    "ExperimentResult",
    "ModelLoader",
    "RobotSpec",
    "SweepResult",
    "checked",
    "format_table",
    "load_experiment",
    "parse_seeds",
    "run_experiment",
    "to_csv",
    "to_json",
    "write_outputs",
]
