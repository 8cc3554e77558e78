"""Run a sweep on dask.distributed: a LocalCluster of worker processes, or a given scheduler.

Rows are independent jobs (one robot on one combination of the varied task fields); each
travels as plain values (the task's YAML, the combination, the robot's name or file) and
comes back as a plain row, so the rows are the same whatever the workers. Within each
combination the rows are then ranked as ``dynsim compare`` ranks robots.
"""

from __future__ import annotations

import contextlib
import os
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from dynsim.evaluation.ranking import rank
from dynsim.parallel import dask_client
from dynsim.sweep.output import RESULT_COLUMNS, read_rows, write_folder
from dynsim.sweep.spec import SweepSpec, row_key, sweep_spec
from dynsim.sweep.worker import run_row

#: Seconds between two commits of the output folder while a sweep runs.
COMMIT_EVERY_S = 20.0


@dataclass(frozen=True, eq=False)
class SweepResult:
    """The rows of a sweep, in output order (combination by combination, robot by robot).

    Attributes:
        spec: the sweep.
        rows: one ranking row per (combination, robot), with the varied values, ``robot``
            (as given), ``rank`` within the combination and ``error`` (None if it ran).
        computed: how many rows this run computed (the others came from the folder).
        out: the output folder, or None.
    """

    spec: SweepSpec
    rows: list[dict]
    computed: int
    out: Path | None = None

    @property
    def errors(self) -> list[dict]:
        """The rows that could not be computed."""
        return [r for r in self.rows if r.get("error")]


def sweep(spec: SweepSpec | Mapping | str | os.PathLike[str], workers: int | None = None,
          scheduler: str | None = None, out: str | os.PathLike[str] | None = None,
          progress: bool = False) -> SweepResult:
    """Run every combination of the varied task fields for every robot.

    Args:
        spec: a :class:`SweepSpec`, a mapping as in a sweep file, or a sweep file path
            (see :mod:`dynsim.sweep.spec`).
        workers: worker processes of the local cluster (default: one per CPU); 0 runs the
            rows in this process, without Dask.
        scheduler: address of a running Dask scheduler (``tcp://HOST:PORT``); its workers
            run the rows (``workers`` is then ignored).
        out: output folder (results.csv, results.parquet, summary.png, ...); a rerun into
            it skips the rows already done.
        progress: show a progress bar on stderr.

    Raises:
        SpecError: the sweep or its task is malformed.
        DynsimError: the output folder cannot be written, or the scheduler not reached.
    """
    spec = sweep_spec(spec)
    jobs = spec.jobs()
    keys = [row_key(c, r) for c, r in jobs]
    fingerprint = spec.fingerprint()
    done = read_rows(out, fingerprint) if out is not None else {}
    done = {k: v for k, v in done.items() if k in set(keys)}
    pending = [i for i, k in enumerate(keys) if k not in done]
    writer = _Writer(spec, jobs, keys, fingerprint, out)
    with _executor(workers, scheduler, len(pending)) as run:
        writer.commit(done)  # the folder is checked (and the old rows kept) before the work
        bar = _progress(len(pending), progress)
        try:
            for i, row in run(spec, jobs, pending):
                done[keys[i]] = row
                bar.update(1)
                writer.commit(done, every=COMMIT_EVERY_S)
        except BaseException:
            writer.commit(done)  # keep what is done, for the rerun
            raise
        finally:
            bar.close()
    rows = writer.commit(done, final=True)
    return SweepResult(spec, rows, len(pending), None if out is None else Path(out))


def ranked(spec: SweepSpec, jobs: Sequence[tuple[dict, str]], keys: Sequence[str],
           done: Mapping[str, dict]) -> list[dict]:
    """The rows done, in output order, with the varied values and the rank in each combination."""
    out: list[dict] = []
    for combo in spec.combinations():
        group = [(k, dict(done[k])) for (c, _), k in zip(jobs, keys, strict=True)
                 if c == combo and k in done]
        good = [row for _, row in group if not row.get("error")]
        if good:
            _, ranked_rows, _ = rank([_Row(r) for r in good], spec.criterion)
            by_name = {r["robot"]: r for r in ranked_rows}
            for _, row in group:
                if not row.get("error"):
                    row.update({k: by_name[row["robot"]][k] for k in ("rank", "score",
                                                                       "verdict")})
        for _, row in group:  # every row has every column (None where it did not run)
            out.append({**combo, **dict.fromkeys(RESULT_COLUMNS), **row})
    return out


class _Row:
    """A finished row in the shape :func:`dynsim.evaluation.ranking.rank` reads."""

    def __init__(self, row: dict) -> None:
        self.row = row

    def to_dict(self) -> dict:
        return dict(self.row)


class _Writer:
    """Commits the output folder: at the start, every few seconds, on failure, at the end."""

    def __init__(self, spec: SweepSpec, jobs, keys, fingerprint: str, out) -> None:
        self.spec, self.jobs, self.keys, self.out = spec, jobs, keys, out
        self.fingerprint = fingerprint
        self.last = time.monotonic()

    def commit(self, done: Mapping[str, dict], every: float = 0.0,
               final: bool = False) -> list[dict]:
        if every and time.monotonic() - self.last < every:
            return []
        rows = ranked(self.spec, self.jobs, self.keys, done)
        if self.out is None:
            return rows
        order = [k for k in self.keys if k in done]
        info = {"task": self.spec.task_source, "robots": list(self.spec.robots),
                "vary": {k: list(v) for k, v in self.spec.vary.items()},
                "place": self.spec.place, "motor": self.spec.motor,
                "criterion": self.spec.criterion, "fingerprint": self.fingerprint,
                "rows": len(self.keys), "done": len(order),
                "errors": sum(1 for r in rows if r.get("error")), "complete": final}
        figure = None
        if final and rows:
            from dynsim.plots.sweep import sweep_summary

            figure = sweep_summary(rows, list(self.spec.vary), title=self.spec.task_source)
        write_folder(self.out, list(self.spec.vary), rows, order, info, figure)
        self.last = time.monotonic()
        return rows


def _progress(total: int, show: bool):
    from tqdm import tqdm

    return tqdm(total=total, unit="row", file=sys.stderr, disable=not show or not total,
                dynamic_ncols=True)


@contextlib.contextmanager
def _executor(workers: int | None, scheduler: str | None, count: int) -> Iterator:
    """A function ``run(spec, jobs, pending)`` yielding (job index, row) as rows finish."""
    if not count:
        yield lambda spec, jobs, pending: iter(())
        return
    if workers == 0 and scheduler is None:
        yield _in_process
        return
    with dask_client(workers, scheduler, most=count) as client:
        yield lambda spec, jobs, pending: _on_dask(client, spec, jobs, pending)


def _in_process(spec: SweepSpec, jobs, pending) -> Iterator[tuple[int, dict]]:
    for i in pending:
        combo, robot = jobs[i]
        yield i, run_row(spec.task_data, spec.task_source, combo, robot, spec.place, spec.motor)


def _on_dask(client, spec: SweepSpec, jobs, pending) -> Iterator[tuple[int, dict]]:
    from dask.distributed import as_completed

    task = client.scatter(dict(spec.task_data), broadcast=True)
    futures = {}
    for i in pending:
        combo, robot = jobs[i]
        fut = client.submit(run_row, task, spec.task_source, combo, robot, spec.place,
                            spec.motor, pure=False)
        futures[fut] = i
    for fut in as_completed(futures):
        try:
            row = fut.result()
        except Exception as err:  # noqa: BLE001 - a lost worker fails one row, not the sweep
            combo, robot = jobs[futures[fut]]
            row = {"name": robot, "robot": robot,
                   "error": f"internal error: {type(err).__name__}: {err}"}
        yield futures[fut], row


