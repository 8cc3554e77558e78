"""Rank candidate platforms against a requirement sheet, as ``dynsim compare`` ranks arms.

Each candidate is held against every line of the sheet
(:func:`dynsim.stewart.assessment.assess`: motion, stroke, cones, envelope, speeds and
forces at the envelope corners, first mode, closed form vs Pinocchio). Order: feasible
candidates first, then the others; within each, by the criterion (best first), then the
smallest margin (larger first), then the name — a total, reproducible order.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from dynsim.errors import DynsimError
from dynsim.platforms.executor import Executor
from dynsim.specs.platform import available_platforms, load_platform
from dynsim.specs.requirements import load_requirements
from dynsim.stewart.assessment import Assessment, assess
from dynsim.stewart.geometry import StewartPlatform
from dynsim.stewart.requirements import Requirements

#: Criteria: (where in a row, key, +1 larger is better / -1 smaller is better, description).
CRITERIA = {
    "min_margin": ("margins", "min", 1, "the smallest margin of any line"),
    "force_margin": ("margins", "force", 1, "the smallest actuator-force margin"),
    "stroke_margin": ("margins", "stroke", 1, "the actuator-stroke margin"),
    "speed_margin": ("margins", "speed", 1, "the smallest actuator-speed margin"),
    "motion_margin": ("margins", "motion", 1, "the smallest motion-range margin"),
    "acceleration_margin": ("margins", "acceleration", 1, "the smallest acceleration margin"),
    "first_mode": ("metrics", "first_mode_Hz", 1, "the lowest first natural frequency [Hz]"),
    "peak_force": ("metrics", "peak_force_N", -1, "the peak actuator force [N]"),
    "footprint": ("metrics", "footprint_m2", -1, "the floor area [m²]"),
    "condition": ("metrics", "condition_max", -1, "the worst condition number"),
}


def criterion_key(criterion: str) -> Callable[[dict], float]:
    """``row -> score`` (larger is better; a missing value scores −∞)."""
    if criterion not in CRITERIA:
        raise DynsimError(f"unknown criterion {criterion!r}; expected one of "
                          f"{', '.join(CRITERIA)}")
    where, key, sign, _ = CRITERIA[criterion]

    def score(row: dict) -> float:
        value = row[where].get(key)
        return -math.inf if value is None else sign * float(value)

    return score


def rank_rows(assessments: Sequence[Assessment], criterion: str = "min_margin") -> list[dict]:
    """Ranking rows (``Assessment.as_dict`` with ``rank`` and ``score``), best first."""
    key = criterion_key(criterion)
    rows = [a.as_dict() for a in assessments]
    for row in rows:
        row["score"] = key(row)

    def order(row: dict) -> tuple:
        low = row["margins"]["min"]
        return (not row["feasible"], -row["score"], -(low if low is not None else -math.inf),
                row["name"])

    rows.sort(key=order)
    for k, row in enumerate(rows, 1):
        row["rank"] = k
    return rows


@dataclass(frozen=True, eq=False)
class PlatformComparison:
    """A ranked platform comparison.

    Attributes:
        sheet: the requirement sheet.
        criterion: the ranking criterion (a key of :data:`CRITERIA`).
        rows: ranking rows, best first (JSON-ready).
        assessments: the assessments in the rows' order.
        seconds: wall time of the evaluation [s].
        executor: where the candidates were evaluated.
    """

    sheet: Requirements
    criterion: str
    rows: list[dict]
    assessments: list[Assessment]
    seconds: float
    executor: str

    @property
    def best(self) -> Assessment | None:
        """The top-ranked feasible candidate, or None."""
        first = self.assessments[0] if self.assessments else None
        return first if first is not None and first.feasible else None

    def as_dict(self) -> dict[str, object]:
        """``{"sheet", "criterion", "platforms": rows, …}`` for ranking.json."""
        return {"sheet": self.sheet.name, "payload": self.sheet.payload_name,
                "criterion": self.criterion, "criterion_meaning": CRITERIA[self.criterion][3],
                "seconds": self.seconds, "executor": self.executor, "platforms": self.rows}


def _assess(job: tuple[StewartPlatform, Requirements]) -> Assessment:
    """One candidate against the sheet (runs in a worker)."""
    return assess(*job)


def resolve_platforms(names: Sequence[str | StewartPlatform] | str | None
                      ) -> list[StewartPlatform]:
    """The candidates as platforms (``None`` or ``"all"``: every bundled one).

    Names, paths or platforms; a comma-separated string is split.
    """
    if names is None or names == "all":
        names = available_platforms()
    elif isinstance(names, str):
        names = [n.strip() for n in names.split(",") if n.strip()]
    if not names:
        raise DynsimError("no platforms to compare")
    return [n if isinstance(n, StewartPlatform) else load_platform(n) for n in names]


def compare_platforms(sheet: Requirements | str | os.PathLike[str],
                      platforms: Sequence[str | StewartPlatform] | str | None = None,
                      criterion: str = "min_margin", workers: int | None = 1,
                      scheduler: str | None = None, client: object = None,
                      progress: Callable[[str], None] | None = None) -> PlatformComparison:
    """Hold every candidate against every line of ``sheet`` and rank them.

    Args:
        sheet: a :class:`Requirements`, or a bundled sheet name / sheet file.
        platforms: names, paths or :class:`StewartPlatform` objects; default every bundled
            platform.
        criterion: a key of :data:`CRITERIA`.
        workers: 1 (default) evaluates in this process; more, or None (one per CPU), on a
            Dask LocalCluster of processes.
        scheduler: address of a Dask scheduler to use instead.
        client: a ``distributed.Client`` to use instead.
        progress: called with a line of text per finished stage.
    """
    criterion_key(criterion)
    req = sheet if isinstance(sheet, Requirements) else load_requirements(sheet)
    candidates = resolve_platforms(platforms)
    names = [c.name for c in candidates]
    if len(set(names)) != len(names):
        raise DynsimError("two candidates share a name: " + ", ".join(sorted(names)))
    start = time.perf_counter()
    with Executor(workers, scheduler, client) as ex:
        if progress:
            progress(f"assessing {len(candidates)} platforms against {req.name or 'the sheet'} "
                     f"({ex.description})")
        assessments = ex.map(_assess, [(c, req) for c in candidates])
        where = ex.description
    seconds = time.perf_counter() - start
    rows = rank_rows(assessments, criterion)
    by_name = {a.name: a for a in assessments}
    if progress:
        progress(f"assessed {len(assessments)} platforms in {seconds:.1f} s")
    return PlatformComparison(req, criterion, rows, [by_name[r["name"]] for r in rows],
                              seconds, where)
