"""Declared experiments: a TOML file says which models, which host, which parameter
grid and which measure; :func:`run_experiment` runs the sweep and
:func:`write_outputs` writes ``NAME.json`` plus a bar chart (``NAME.png``, ``NAME.svg``).

The experiment file (``models/dual_arm/fig8.toml`` is the paper's Fig. 8)::

    name = "fig8"                       # output files are NAME.json / .png / .svg
    title = "..."                       # chart title
    host = "dual-arm-robot"             # the host program (the only one so far)
    seed = 1                            # the seed of the stored component lists

    [components]
    counts = [100, 200, 300]            # one list per count
    files = "components_{count}.csv"    # the stored lists (relative to the TOML file)

    [[robots]]                          # one entry per robot, in chart order
    name = "one-arm"
    model = "robot1.pnl"                # relative to the TOML file
    safety_distance = [0, 1]            # optional grid; omitted: no safety distance
    order = "file"                      # optional: "file" | "nearest"
    assign = "shared"                   # optional: "shared" | "split" (per-arm files)

    [measure]
    baselines = ["one-arm"]             # performance = baseline steps / robot steps;
                                        # further baselines add performance_vs_NAME

With ``--seed S`` different from ``seed`` the lists are generated afresh
(:func:`pnl.runtime.robot.components.generate`) and written next to the results.

Each result row: ``components, robot, safety_distance, steps, performance,
collisions, completed`` and ``model, out_of_range, placed, firings``.
"""

from __future__ import annotations

import json
import sys
import time
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pnl.fileio import write_text_atomic

HOSTS = ("dual-arm-robot",)
ProgressFn = Callable[[int, int, str], None]  # (done, total, label)


class ExperimentError(Exception):
    """A bad experiment file or a run that could not be made; the message names the file."""


@dataclass(frozen=True)
class RobotSpec:
    name: str
    model: Path
    safety_distances: tuple[int | None, ...]
    order: str = "file"
    assign: str = "shared"


@dataclass(frozen=True)
class Experiment:
    path: Path
    name: str
    title: str
    host: str
    seed: int
    counts: tuple[int, ...]
    files: str | None
    robots: tuple[RobotSpec, ...]
    baselines: tuple[str, ...]


@dataclass
class ExperimentResult:
    experiment: Experiment
    seed: int
    rows: list[dict[str, Any]] = field(default_factory=list)
    lists: dict[int, str] = field(default_factory=dict)  # count -> where the list came from
    wall_seconds: float = 0.0


# ------------------------------------------------------------------ loading


def _get(table: dict[str, Any], key: str, kind: type | tuple[type, ...], where: str) -> Any:
    if key not in table:
        raise ExperimentError(f"{where}: missing '{key}'")
    value = table[key]
    if not isinstance(value, kind) or isinstance(value, bool):
        raise ExperimentError(f"{where}: '{key}' has the wrong type ({type(value).__name__})")
    return value


def load_experiment(path: str | Path) -> Experiment:
    """Read and check an experiment file; every problem is an :class:`ExperimentError`."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except OSError as err:
        raise ExperimentError(f"{p}: cannot read the experiment file: {err.strerror}") from None
    except UnicodeDecodeError:
        raise ExperimentError(f"{p}: the experiment file is not UTF-8 text") from None
    except tomllib.TOMLDecodeError as err:
        raise ExperimentError(f"{p}: invalid TOML: {err}") from None
    where = str(p)
    name = _get(data, "name", str, where)
    host = _get(data, "host", str, where)
    if host not in HOSTS:
        raise ExperimentError(f"{where}: unknown host '{host}' (known: {', '.join(HOSTS)})")
    seed = data.get("seed", 1)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ExperimentError(f"{where}: 'seed' must be an integer >= 0")
    comps = _get(data, "components", dict, where)
    counts = _get(comps, "counts", list, f"{where}: [components]")
    if not counts or not all(
        isinstance(c, int) and not isinstance(c, bool) and c >= 0 for c in counts
    ):
        raise ExperimentError(f"{where}: [components] 'counts' must be integers >= 0")
    files = comps.get("files")
    if files is not None and (not isinstance(files, str) or "{count}" not in files):
        raise ExperimentError(f"{where}: [components] 'files' must be a text with '{{count}}'")
    robots = _robots(data, p)
    measure = _get(data, "measure", dict, where)
    baselines = _get(measure, "baselines", list, f"{where}: [measure]")
    names = {r.name for r in robots}
    for b in baselines:
        if b not in names:
            raise ExperimentError(f"{where}: [measure] baseline '{b}' is not a robot")
        spec = next(r for r in robots if r.name == b)
        if len(spec.safety_distances) != 1:
            raise ExperimentError(f"{where}: baseline '{b}' must have one configuration")
    if not baselines:
        raise ExperimentError(f"{where}: [measure] needs at least one baseline")
    return Experiment(
        p,
        name,
        str(data.get("title", name)),
        host,
        seed,
        tuple(counts),
        files,
        robots,
        tuple(baselines),
    )


def _robots(data: dict[str, Any], p: Path) -> tuple[RobotSpec, ...]:
    from pnl.runtime.robot.strategy import ASSIGNMENTS, ORDERS

    entries = _get(data, "robots", list, str(p))
    out: list[RobotSpec] = []
    for i, r in enumerate(entries, start=1):
        where = f"{p}: robot {i}"
        if not isinstance(r, dict):
            raise ExperimentError(f"{where}: expected a table [[robots]]")
        name = _get(r, "name", str, where)
        model = p.parent / _get(r, "model", str, where)
        if not model.is_file():
            raise ExperimentError(f"{where} ({name}): model file {model} not found")
        sds = r.get("safety_distance")
        if sds is None:
            grid: tuple[int | None, ...] = (None,)
        elif (
            isinstance(sds, list)
            and sds
            and all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in sds)
        ):
            grid = tuple(sds)
        else:
            raise ExperimentError(f"{where} ({name}): 'safety_distance' must be integers >= 0")
        order = r.get("order", "file")
        assign = r.get("assign", "shared")
        if order not in ORDERS:
            raise ExperimentError(f"{where} ({name}): unknown order '{order}'")
        if assign not in ASSIGNMENTS:
            raise ExperimentError(f"{where} ({name}): unknown assign '{assign}'")
        if any(o.name == name for o in out):
            raise ExperimentError(f"{where}: duplicate robot name '{name}'")
        out.append(RobotSpec(name, model, grid, order, assign))
    if not out:
        raise ExperimentError(f"{p}: no [[robots]]")
    return tuple(out)


# ------------------------------------------------------------------ running


def component_lists(
    exp: Experiment, seed: int | None, out_dir: Path | None
) -> tuple[dict[int, list[Any]], dict[int, str]]:
    """The component list of every count: the stored files for the experiment's own seed,
    freshly generated ones (written to ``out_dir``) for another seed."""
    from pnl.runtime.robot.components import (
        ComponentFileError,
        generate,
        list_seed,
        read_csv,
        write_csv,
    )

    lists: dict[int, list[Any]] = {}
    origin: dict[int, str] = {}
    use_files = exp.files is not None and (seed is None or seed == exp.seed)
    s = exp.seed if seed is None else seed
    for n in exp.counts:
        if use_files:
            assert exp.files is not None
            f = exp.path.parent / exp.files.format(count=n)
            try:
                lists[n] = read_csv(f)
            except ComponentFileError as err:
                raise ExperimentError(str(err)) from None
            if len(lists[n]) != n:
                raise ExperimentError(f"{f}: {len(lists[n])} components, expected {n}")
            origin[n] = str(f)
        else:
            lists[n] = generate(n, list_seed(s, n))
            origin[n] = f"generated, seed {list_seed(s, n)}"
            if out_dir is not None:
                target = out_dir / f"components_{n}_seed{s}.csv"
                write_csv(target, lists[n])
                origin[n] += f", written to {target}"
    return lists, origin


def run_experiment(
    exp: Experiment,
    seed: int | None = None,
    out_dir: Path | None = None,
    progress: ProgressFn | None = None,
) -> ExperimentResult:
    """Run every (count, robot, safety distance) of ``exp``; rows in chart order."""
    import pnl
    from pnl.runtime.robot.run import run_robot
    from pnl.runtime.robot.strategy import prepare

    t0 = time.perf_counter()
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
    lists, origin = component_lists(exp, seed, out_dir)
    nets = {}
    for r in exp.robots:
        try:
            nets[r.name] = pnl.load(str(r.model))
        except pnl.PnlError as err:
            raise ExperimentError(err.render()) from None
    jobs = [(n, r, sd) for n in exp.counts for r in exp.robots for sd in r.safety_distances]
    result = ExperimentResult(exp, exp.seed if seed is None else seed, lists=origin)
    steps: dict[tuple[int, str], int] = {}
    for k, (n, r, sd) in enumerate(jobs):
        if progress is not None:
            label = f"{n} components, {r.name}" + ("" if sd is None else f", SD {sd}")
            progress(k, len(jobs), label)
        files = prepare(lists[n], r.order, r.assign)
        res = run_robot(nets[r.name], files, sd=sd)
        if r.name in exp.baselines and res.completed:
            steps[(n, r.name)] = res.steps
        result.rows.append(
            {
                "components": n,
                "robot": r.name,
                "safety_distance": sd,
                "steps": res.steps,
                "performance": None,
                "collisions": res.collisions,
                "completed": res.completed,
                "model": r.model.name,
                "order": r.order,
                "assign": r.assign,
                "out_of_range": res.out_of_range,
                "swept_collisions": res.swept,
                "placed": res.placed,
                "firings": res.firings,
            }
        )
    if progress is not None:
        progress(len(jobs), len(jobs), "done")
    first = exp.baselines[0]
    for row in result.rows:
        for b in exp.baselines:
            base = steps.get((row["components"], b))
            ok = base is not None and row["completed"] and row["steps"] > 0
            value = round(base / row["steps"], 4) if ok and base is not None else None
            row["performance" if b == first else f"performance_vs_{b}"] = value
    result.wall_seconds = time.perf_counter() - t0
    return result


# ------------------------------------------------------------------ outputs


def _label(row: dict[str, Any]) -> str:
    sd = row["safety_distance"]
    return row["robot"] if sd is None else f"{row['robot']} SD {sd}"


def format_table(result: ExperimentResult) -> str:
    """A text table: one line per robot configuration, one column per list."""
    exp = result.experiment
    extra = [f"performance_vs_{b}" for b in exp.baselines[1:]]
    labels: list[str] = []
    cells: dict[tuple[str, int], dict[str, Any]] = {}
    for row in result.rows:
        lab = _label(row)
        if lab not in labels:
            labels.append(lab)
        cells[(lab, row["components"])] = row
    width = max(len(s) for s in labels) + 2
    head = "".join(f"{n:>22}" for n in exp.counts)
    lines = [f"{exp.title} (seed {result.seed})", f"{'robot':<{width}}{head}"]
    lines.append(f"{'':<{width}}" + "".join(f"{'steps  perf':>22}" for _ in exp.counts))
    for lab in labels:
        parts = []
        for n in exp.counts:
            cell = cells.get((lab, n))
            if cell is None:
                parts.append(f"{'-':>22}")
                continue
            row = cell
            perf = row["performance"]
            ptxt = "  n/a" if perf is None else f"{perf:5.2f}"
            for key in extra:
                v = row.get(key)
                if v is not None and row["robot"] not in exp.baselines:
                    ptxt += f"/{v:4.2f}"
            flag = "" if row["completed"] else " INCOMPLETE"
            flag += "" if row["collisions"] == 0 else f" {row['collisions']} COLLISIONS"
            parts.append(f"{row['steps']:>10} {ptxt:>10}{flag}")
        lines.append(f"{lab:<{width}}" + "".join(parts))
    if extra:
        lines.append(
            f"(perf: against {exp.baselines[0]}; after '/': against "
            + ", ".join(exp.baselines[1:])
            + ")"
        )
    bad = [r for r in result.rows if not r["completed"] or r["collisions"]]
    swept = [r for r in result.rows if r.get("swept_collisions")]
    if swept:
        lines.append(
            "continuous-time overlaps between time steps (in no recorded state): "
            + ", ".join(f"{_label(r)}/{r['components']}: {r['swept_collisions']}" for r in swept)
        )
    lines.append(
        f"{len(result.rows)} runs, {len(bad)} incomplete or colliding, {result.wall_seconds:.1f} s"
    )
    return "\n".join(lines)


def to_json(result: ExperimentResult) -> str:
    exp = result.experiment
    doc = {
        "experiment": exp.name,
        "title": exp.title,
        "host": exp.host,
        "seed": result.seed,
        "baselines": list(exp.baselines),
        "lists": {str(k): v for k, v in result.lists.items()},
        "rows": result.rows,
    }
    return json.dumps(doc, indent=1) + "\n"


def chart(result: ExperimentResult, out_dir: Path) -> list[Path]:
    """A grouped bar chart like the paper's Fig. 8: one group per robot configuration,
    one bar per component list; written as PNG and SVG."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    exp = result.experiment
    labels: list[str] = []
    for row in result.rows:
        lab = _label(row).replace("collision-avoidance", "CA")
        if lab not in labels:
            labels.append(lab)
    width = 0.8 / max(1, len(exp.counts))
    fig, ax = plt.subplots(figsize=(max(8.0, 0.9 * len(labels)), 4.5))
    for j, n in enumerate(exp.counts):
        xs, ys = [], []
        for row in result.rows:
            if row["components"] != n or row["performance"] is None:
                continue
            xs.append(labels.index(_label(row).replace("collision-avoidance", "CA")))
            ys.append(row["performance"])
        ax.bar(
            [x + (j - (len(exp.counts) - 1) / 2) * width for x in xs],
            ys,
            width,
            label=f"{n} components",
        )
    ax.axhline(1.0, color="grey", linewidth=0.8)
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, rotation=30, ha="right")
    ax.set_ylabel(f"performance ({exp.baselines[0]} steps / steps)")
    ax.set_title(f"{exp.title} (seed {result.seed})")
    ax.legend()
    fig.tight_layout()
    written = []
    for ext in ("png", "svg"):
        buf = io.BytesIO()
        meta = {"Date": None} if ext == "svg" else {}
        fig.savefig(buf, format=ext, dpi=110, metadata=meta)
        target = out_dir / f"{exp.name}.{ext}"
        from pnl.fileio import write_bytes_atomic

        write_bytes_atomic(target, buf.getvalue())
        written.append(target)
    plt.close(fig)
    return written


def write_outputs(result: ExperimentResult, out_dir: Path) -> list[Path]:
    """Write ``NAME.json`` and the chart into ``out_dir``; returns the paths written."""
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"{result.experiment.name}.json"
    write_text_atomic(target, to_json(result))
    return [target, *chart(result, out_dir)]


def main_progress(enabled: bool) -> tuple[ProgressFn | None, Callable[[], None]]:
    """A rich progress bar on stderr (only when stderr is a terminal)."""
    if not enabled or not sys.stderr.isatty():
        return None, lambda: None
    from rich.console import Console
    from rich.progress import Progress

    prog = Progress(console=Console(stderr=True), transient=True)
    prog.start()
    task = prog.add_task("runs", total=1)

    def update(done: int, total: int, label: str) -> None:
        prog.update(task, completed=done, total=total, description=label)

    return update, prog.stop


__all__ = [
    "Experiment",
    "ExperimentError",
    "ExperimentResult",
    "RobotSpec",
    "format_table",
    "load_experiment",
    "run_experiment",
    "to_json",
    "write_outputs",
]
