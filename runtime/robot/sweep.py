"""Running a declared experiment: every (grid point, list, robot, safety distance, seed)
is one :class:`Run`, keyed by a hash of exactly what determines its result; finished
runs are kept in a :class:`RunStore`, so a sweep resumes where it stopped.

* :func:`plan` makes the runs (component lists fresh per seed, as ``--seed`` did);
* :func:`execute` is one run: a pure function of the :class:`Run`, so it gives the same
  result in this process and on any Dask worker;
* :func:`run_sweep` runs the missing ones, in this process (``workers=1``) or on Dask
  (``workers=N``: a ``LocalCluster`` of N processes; ``scheduler``: an existing cluster),
  stores each as it completes (atomic writes) and returns the rows in plan order.

**The key** of a run is the SHA-256 of: the net as the simulator sees it (places and
transitions without their source positions, so a comment in a model changes nothing,
a delay does), the component file(s) the robot reads, the safety distance, the host
settings and the geometry (the retreat only for nets that call ``leave_shared``: it
changes nothing else), and the code that runs it (:func:`code_digest`: the sources of
the simulator, the host and the run, so a new version of them reruns everything).  A
changed experiment file or model therefore invalidates exactly the runs whose inputs
changed; labels (robot names, titles) are not part of it.

A worker that dies mid-sweep loses only its runs in flight; the scheduler gives them to
another worker (Dask's ``allowed-failures``), and since every run is deterministic the
table is the same.  A run that raises is counted as failed, not stored (the next
sweep tries it again).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from pnl.fileio import write_text_atomic
from pnl.ir import Net
from pnl.runtime.robot.components import (
    Component,
    ComponentFileError,
    generate,
    list_seed,
    read_csv,
    write_csv,
)
from pnl.runtime.robot.experiment import Experiment, ExperimentError, Point, RobotSpec
from pnl.runtime.robot.geometry import GEOMETRY, Geometry
from pnl.runtime.robot.settings import (
    GEOMETRY_SETTINGS,
    HOST_DEFAULTS,
    geometry_for,
    transition_of,
    with_delays,
)
from pnl.runtime.robot.strategy import prepare

KEY_VERSION = 1
MEASURES = (
    "steps",
    "collisions",
    "completed",
    "out_of_range",
    "swept_collisions",
    "placed",
    "firings",
)
Files = list[Component] | dict[int, list[Component]]
# (done, failed, total) after every finished run
ProgressFn = Callable[[int, int, int], None]


@dataclass(frozen=True)
class Run:
    """One run: its labels (for the table) and its inputs (for :func:`execute`)."""

    key: str
    point: Point
    components: int
    robot: str
    safety_distance: int | None
    seed: int
    net: Net
    files: Files
    pcbs: int
    retreat: int
    geometry: Geometry
    settings: tuple[tuple[str, int], ...]  # the effective value of every grid axis


@dataclass
class SweepResult:
    experiment: Experiment
    seeds: tuple[int, ...]
    rows: list[dict[str, Any]] = field(default_factory=list)
    lists: dict[str, str] = field(default_factory=dict)  # "count/seed" -> origin
    ran: int = 0  # runs executed by this sweep
    reused: int = 0  # runs found in the store
    failures: list[str] = field(default_factory=list)
    wall_seconds: float = 0.0
    workers: str = "in-process"

    @property
    def seed(self) -> int | None:
        return self.seeds[0] if len(self.seeds) == 1 else None

    @property
    def succeeded(self) -> bool:
        """Every row's run completed without collision (failed runs have no row)."""
        return all(r["completed"] and not r["collisions"] for r in self.rows)


# ------------------------------------------------------------------ keys


# the modules of pnl.runtime that do not determine a run's result
_NOT_RESULTS = {
    "experiment.py",
    "facade.py",
    "pages.py",
    "progress.py",
    "report.py",
    "stats.py",
    "sweep.py",
    "view.py",
}
_CODE: list[str] = []


def code_digest() -> str:
    """SHA-256 of the sources that determine a run: ``pnl.runtime`` (the simulator, its
    kernels, the robot host, checker, geometry, strategies, ``run_robot``; not this
    module's bookkeeping, the statistics or the outputs) and ``pnl.ir``."""
    if not _CODE:
        import pnl.ir
        import pnl.runtime

        root = Path(pnl.runtime.__file__).parent
        files = sorted(root.glob("*.py")) + sorted(
            f for f in (root / "robot").glob("*.py") if f.name not in _NOT_RESULTS
        )
        h = hashlib.sha256()
        for f in [*files, Path(pnl.ir.__file__)]:
            h.update(f.relative_to(f.parent.parent).as_posix().encode() + b"\0")
            h.update(f.read_bytes())
        _CODE.append(h.hexdigest())
    return _CODE[0]


def net_digest(net: Net) -> str:
    """SHA-256 of what the simulator uses of ``net`` (no source positions, no properties)."""
    places = [(p.name, p.initial, p.capacity, p.host.value) for p in net.places]
    trans = [replace(t, origin=None) for t in net.transitions]  # type: ignore[arg-type]
    return hashlib.sha256(repr((net.name, places, trans)).encode()).hexdigest()


def files_digest(files: Files) -> Any:
    if isinstance(files, dict):
        return {str(a): [(c.feeder, c.x, c.y) for c in files[a]] for a in sorted(files)}
    return [(c.feeder, c.x, c.y) for c in files]


def run_key(
    net_hash: str, files: Files, sd: int | None, pcbs: int, retreat: int, g: Geometry
) -> str:
    doc = {
        "v": KEY_VERSION,
        "code": code_digest(),
        "net": net_hash,
        "files": files_digest(files),
        "sd": sd,
        "pcbs": pcbs,
        "retreat": retreat,
        "geometry": repr(g),
    }
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()


# ------------------------------------------------------------------ planning


def _effective(point: Point, net: Net) -> tuple[tuple[str, int], ...]:
    out = []
    for axis, value in point:
        if value is None:
            t = transition_of(axis)
            if t is None:
                value = HOST_DEFAULTS[axis]
            else:
                value = next(x.timing.delay for x in net.transitions if x.local == t)
        out.append((axis, value))
    return tuple(out)


def component_list(
    exp: Experiment, n: int, seed: int, g: Geometry, out_dir: Path | None
) -> tuple[list[Component], str]:
    """The list of ``n`` components of ``seed``: the stored file for the experiment's own
    seed and the default geometry, else generated (and written to ``out_dir`` for the
    default geometry)."""
    if exp.files is not None and seed == exp.seed and g == GEOMETRY:
        f = exp.path.parent / exp.files.format(count=n)
        try:
            comps = read_csv(f)
        except ComponentFileError as err:
            raise ExperimentError(str(err)) from None
        if len(comps) != n:
            raise ExperimentError(f"{f}: {len(comps)} components, expected {n}")
        return comps, str(f)
    comps = generate(n, list_seed(seed, n), g)
    origin = f"generated, seed {list_seed(seed, n)}"
    if g != GEOMETRY:
        origin += ", on the grid point's board"
    elif out_dir is not None:
        target = out_dir / f"components_{n}_seed{seed}.csv"
        write_csv(target, comps)
        origin += f", written to {target}"
    return comps, origin


def plan(
    exp: Experiment, seeds: Sequence[int], out_dir: Path | None = None
) -> tuple[list[Run], dict[str, str]]:
    """Every run of ``exp`` over ``seeds``, in table order (point, list, robot, SD, seed)."""
    runs: list[Run] = []
    seen: set[tuple[Any, ...]] = set()  # two points that give the same settings
    origins: dict[str, str] = {}
    lists: dict[tuple[int, int, Geometry], list[Component]] = {}
    nets: dict[tuple[str, Point], tuple[Net, str]] = {}
    for point in exp.points:
        values = {a: v for a, v in point if v is not None}
        g = geometry_for({a: v for a, v in values.items() if a in GEOMETRY_SETTINGS})
        pcbs = values.get("pcbs", HOST_DEFAULTS["pcbs"])
        retreat = values.get("retreat", HOST_DEFAULTS["retreat"])
        delays = {t: v for a, v in values.items() if (t := transition_of(a)) is not None}
        for n in exp.counts:
            for r in exp.robots:
                net, digest = _net(nets, r, point, delays)
                for sd in r.safety_distances:
                    for s in seeds:
                        if (n, s, g) not in lists:
                            lists[(n, s, g)], origin = component_list(exp, n, s, g, out_dir)
                            if g == GEOMETRY:
                                origins[f"{n}/{s}"] = origin
                        files = prepare(lists[(n, s, g)], r.order, r.assign, g)
                        # the retreat determines only runs of nets that leave the space
                        used = retreat if _leaves_shared(net) else 0
                        key = run_key(digest, files, sd, pcbs, used, g)
                        settings = _effective(point, net)
                        if (r.name, n, sd, s, settings) in seen:
                            continue
                        seen.add((r.name, n, sd, s, settings))
                        runs.append(
                            Run(
                                key,
                                point,
                                n,
                                r.name,
                                sd,
                                s,
                                net,
                                files,
                                pcbs,
                                retreat,
                                g,
                                settings,
                            )
                        )
    return runs, origins


def _leaves_shared(net: Net) -> bool:
    return any(t.action is not None and t.action.name == "leave_shared" for t in net.transitions)


def _net(
    cache: dict[tuple[str, Point], tuple[Net, str]],
    r: RobotSpec,
    point: Point,
    delays: dict[str, int],
) -> tuple[Net, str]:
    k = (r.name, tuple((a, v) for a, v in point if transition_of(a) is not None))
    if k not in cache:
        assert r.net is not None
        net = with_delays(r.net, delays)
        cache[k] = (net, net_digest(net))
    return cache[k]


# ------------------------------------------------------------------ one run


def execute(run: Run) -> dict[str, Any]:
    """The measures of one run (a pure function of ``run``)."""
    from pnl.runtime.robot.run import run_robot

    res = run_robot(
        run.net,
        run.files,
        sd=run.safety_distance,
        pcbs=run.pcbs,
        geometry=run.geometry,
        retreat=run.retreat,
    )
    return {
        "steps": res.steps,
        "collisions": res.collisions,
        "completed": res.completed,
        "out_of_range": res.out_of_range,
        "swept_collisions": res.swept,
        "placed": res.placed,
        "firings": res.firings,
    }


# ------------------------------------------------------------------ the store


class RunStore:
    """Finished runs under ``DIR/runs/KEY.json`` (one small JSON file each, written
    atomically); ``None`` keeps nothing."""

    def __init__(self, out_dir: Path | None) -> None:
        self.dir = None if out_dir is None else out_dir / "runs"

    def get(self, key: str) -> dict[str, Any] | None:
        if self.dir is None:
            return None
        try:
            doc = json.loads((self.dir / f"{key}.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(doc, dict) or doc.get("key") != key:
            return None
        measures = doc.get("measures")
        if not isinstance(measures, dict) or set(measures) != set(MEASURES):
            return None
        return measures

    def put(self, key: str, measures: dict[str, Any]) -> None:
        if self.dir is not None:
            doc = {"key": key, "measures": measures}
            write_text_atomic(self.dir / f"{key}.json", json.dumps(doc) + "\n")

    def __len__(self) -> int:
        """The stored files (what an interrupted sweep keeps)."""
        if self.dir is None or not self.dir.is_dir():
            return 0
        return len(list(self.dir.glob("*.json")))


# ------------------------------------------------------------------ engines

Done = Callable[[Run, dict[str, Any] | None, str | None], None]  # (run, measures, error)


def _in_process(runs: Iterable[Run], done: Done) -> None:
    from pnl.runtime.errors import HostError

    for run in runs:
        try:
            measures = execute(run)
        except (HostError, ValueError) as err:
            done(run, None, str(err))
            continue
        done(run, measures, None)


def _on_dask(runs: list[Run], done: Done, workers: int | None, scheduler: str | None) -> str:
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ExperimentError(
            "--workers N / --scheduler need dask.distributed: pip install 'dask[distributed]'"
        ) from None
    cluster = None
    try:
        if scheduler is not None:
            try:
                client = Client(scheduler, timeout=20)  # type: ignore[no-untyped-call]
            except OSError as err:
                raise ExperimentError(f"cannot reach the scheduler {scheduler}: {err}") from None
            where = f"scheduler {scheduler}"
        else:
            import dask

            # the workers' statistical profiler samples every run's stack each 10 ms (2 % of a
            # run, measured): off in the workers started here
            with dask.config.set({"distributed.worker.profile.enabled": False}):
                cluster = LocalCluster(  # type: ignore[no-untyped-call]
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",  # this machine only
                    dashboard_address="127.0.0.1:0",  # its HTTP server too, on any free port
                )
            client = Client(cluster)  # type: ignore[no-untyped-call]
            where = f"LocalCluster of {workers}"
        with client:
            by_key: dict[Any, list[Run]] = {}
            futures = []
            nets: dict[int, Any] = {}  # each net goes to every worker once, not with each run
            for batch in _batches(runs):
                net = batch[0].net
                if id(net) not in nets:
                    nets[id(net)] = client.scatter(  # type: ignore[no-untyped-call]
                        net, broadcast=True, hash=False
                    )
                fut = client.submit(
                    _execute_batch,
                    nets[id(net)],
                    [replace(run, net=_SENT_APART) for run in batch],
                    key=f"pnl-runs-{batch[0].key}-{len(batch)}",
                    pure=False,
                )
                by_key[fut.key] = batch
                futures.append(fut)
            for fut in as_completed(futures):  # type: ignore[no-untyped-call]
                batch = by_key[fut.key]
                if fut.status == "error":
                    failure = f"{type(fut.exception()).__name__}: {fut.exception()}"
                    for run in batch:
                        done(run, None, failure)
                else:
                    for run, (m, why) in zip(batch, fut.result(), strict=True):
                        done(run, m, why)
                fut.release()
    finally:
        if cluster is not None:
            cluster.close()
    return where


# what a run carries to a Dask worker in place of its net, which is scattered apart: a worker
# then keeps one copy of each net for all its runs (and the kernels the simulator compiles
# for it), instead of unpickling a new net, and compiling again, for every run
_SENT_APART = Net("sent apart", (), ())


# runs of one net a Dask task executes: fewer tasks through the scheduler, and still many
# tasks for each worker (batching moved the measured overhead little: docs/robot.md)
BATCH = 4


def _batches(runs: list[Run]) -> list[list[Run]]:
    """``runs`` in batches of at most :data:`BATCH` runs of the same net, in plan order, and
    never fewer than 8 batches while there are runs enough (every worker stays busy)."""
    size = max(1, min(BATCH, len(runs) // 8))
    out: list[list[Run]] = []
    open_: dict[int, list[Run]] = {}
    for run in runs:
        cur = open_.setdefault(id(run.net), [])
        cur.append(run)
        if len(cur) == size:
            out.append(cur)
            open_[id(run.net)] = []
    out += [b for b in open_.values() if b]
    return out


def _execute_batch(net: Net, runs: list[Run]) -> list[tuple[dict[str, Any] | None, str | None]]:
    """:func:`execute` of each of ``runs`` with their ``net`` (scattered to the worker
    apart): ``(measures, None)``, or ``(None, error)`` for a run that raised."""
    out: list[tuple[dict[str, Any] | None, str | None]] = []
    for run in runs:
        try:
            out.append((execute(replace(run, net=net)), None))
        except Exception as err:  # a failed run is reported, as Dask reports a failed task
            out.append((None, f"{type(err).__name__}: {err}"))
    return out


def default_workers() -> int:
    return os.cpu_count() or 1


# ------------------------------------------------------------------ the sweep


def run_sweep(
    exp: Experiment,
    seeds: Sequence[int] | None = None,
    out_dir: Path | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    progress: ProgressFn | None = None,
) -> SweepResult:
    """Run every missing run of ``exp`` over ``seeds`` (default: the file's), storing each
    under ``out_dir`` as it completes; the rows come in plan order, with performance.

    ``workers=1`` and no ``scheduler``: in this process, without Dask.
    """
    t0 = time.perf_counter()
    seeds = tuple(exp.default_seeds if seeds is None else seeds)
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
    runs, origins = plan(exp, seeds, out_dir)
    store = RunStore(out_dir)
    result = SweepResult(exp, seeds, lists=origins)
    measures: dict[str, dict[str, Any]] = {}
    missing: list[Run] = []
    wanted: set[str] = set()
    for run in runs:
        if run.key in measures or run.key in wanted:
            continue  # the same run under two names (two robots of one model)
        found = store.get(run.key)
        if found is None:
            wanted.add(run.key)
            missing.append(run)
        else:
            measures[run.key] = found
    result.reused = len(measures)
    total = len(measures) + len(missing)
    counts = {"done": len(measures), "failed": 0}

    def done(run: Run, m: dict[str, Any] | None, error: str | None) -> None:
        if m is None:
            counts["failed"] += 1
            result.failures.append(f"{describe(run)}: {error}")
        else:
            store.put(run.key, m)
            measures[run.key] = m
            counts["done"] += 1
            result.ran += 1
        if progress is not None:
            progress(counts["done"], counts["failed"], total)

    if progress is not None:
        progress(counts["done"], 0, total)
    if missing:
        if workers <= 1 and scheduler is None:
            _in_process(missing, done)
        else:
            result.workers = _on_dask(missing, done, workers, scheduler)
    result.rows = _rows(exp, runs, measures)
    result.wall_seconds = time.perf_counter() - t0
    return result


def describe(run: Run) -> str:
    """``robot SD n, N components, seed S, axis = v``: a run as a person names it."""
    sd = "" if run.safety_distance is None else f" SD {run.safety_distance}"
    point = "".join(f", {a} = {v}" for a, v in run.settings)
    return f"{run.robot}{sd}, {run.components} components, seed {run.seed}{point}"


def _rows(
    exp: Experiment, runs: list[Run], measures: dict[str, dict[str, Any]]
) -> list[dict[str, Any]]:
    specs = {r.name: r for r in exp.robots}
    rows = []
    base: dict[tuple[tuple[tuple[str, int], ...], int, int, str], int] = {}
    for run in runs:
        m = measures.get(run.key)
        if m is None:
            continue  # failed: reported, not a row
        r = specs[run.robot]
        row: dict[str, Any] = {
            "components": run.components,
            "robot": run.robot,
            "safety_distance": run.safety_distance,
            "seed": run.seed,
            **dict(run.settings),
            "steps": m["steps"],
            "performance": None,
            "collisions": m["collisions"],
            "completed": m["completed"],
            "model": r.model.name,
            "order": r.order,
            "assign": r.assign,
            "out_of_range": m["out_of_range"],
            "swept_collisions": m["swept_collisions"],
            "placed": m["placed"],
            "firings": m["firings"],
            "run": run.key[:16],
        }
        rows.append((run, row))
        if run.robot in exp.baselines and m["completed"]:
            base[(run.settings, run.components, run.seed, run.robot)] = m["steps"]
    first = exp.baselines[0]
    for run, row in rows:
        for b in exp.baselines:
            steps = base.get((run.settings, run.components, run.seed, b))
            ok = steps is not None and row["completed"] and row["steps"] > 0
            value = round(steps / row["steps"], 4) if ok and steps is not None else None
            row["performance" if b == first else f"performance_vs_{b}"] = value
    return [row for _, row in rows]
