"""Size a platform for a requirement sheet: a seeded search over a design family.

The search (``dynsim platform design FAMILY SHEET``):

1. **Global**: SciPy's ``differential_evolution`` (Storn & Price) over the free variables
   of the family (:mod:`dynsim.stewart.families`; a variable whose bounds are equal is
   fixed), seeded, ``updating="deferred"`` so that each generation is one batch evaluated on
   the executor (:class:`~dynsim.platforms.executor.Executor`: in-process or Dask).
2. **Local**: a compass search from the best design (± a step along each free variable,
   the step halved when no neighbour is better, down to ``1e-3`` of each range), batched
   the same way.

Each candidate is held against the sheet in the fast mode of
:func:`dynsim.stewart.assessment.assess` (no envelope, no Pinocchio, a coarser motion
scan): its corner lines imply the envelope rows. The score is the objective for a design
that meets every line and ``INFEASIBLE + Σ shortfall`` otherwise, so any feasible design
beats any infeasible one and infeasible ones are ordered by how far they miss. The chosen
design is then held against the sheet in full (envelope, Pinocchio, fine scan); the result
says whether it passes.

Objectives (:data:`OBJECTIVES`): ``force`` the peak actuator force over the demanded
sinusoids [N], ``stroke`` the largest leg excursion over the required motion [m],
``footprint`` the floor area of the joints' convex hull [m²]. Every feasible design seen is
kept; the front is the non-dominated set in (peak force, footprint).

Deterministic for a seed: the optimiser draws from ``rng=seed`` and every map returns its
results in order, wherever they were computed.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from dynsim._io import atomic_directory, to_json
from dynsim.errors import DynsimError, SpecError
from dynsim.platforms.executor import Executor
from dynsim.specs.platform import load_platform, platform_spec
from dynsim.specs.requirements import load_requirements
from dynsim.stewart.assessment import Assessment, assess
from dynsim.stewart.families import Family, family
from dynsim.stewart.geometry import StewartPlatform
from dynsim.stewart.requirements import Requirements

#: Objective name -> (metric of the assessment, description).
OBJECTIVES = {"force": ("peak_force_N", "peak actuator force [N]"),
              "stroke": ("stroke_needed_m", "largest leg excursion [m]"),
              "footprint": ("footprint_m2", "floor area [m²]")}

#: Score offset of a design that misses a line (any feasible objective is far below).
INFEASIBLE = 1e9

#: The compass search stops when its step is below this fraction of every range.
POLISH_TOL = 1e-3


@dataclass(frozen=True)
class Candidate:
    """One evaluated design.

    Attributes:
        values: every variable (free and fixed), in the family's order and units.
        feasible: meets every line of the sheet (fast mode).
        violation: total shortfall of the failing lines (0 when feasible).
        metrics: ``peak_force_N``, ``stroke_needed_m``, ``footprint_m2`` (None: unknown).
        reasons: the first failing lines, worst first.
        objective: the objective's value (None when not computed).
    """

    values: tuple[float, ...]
    feasible: bool
    violation: float
    metrics: dict[str, float | None]
    reasons: tuple[str, ...]
    objective: float | None

    @property
    def score(self) -> float:
        """What the optimiser minimises (see the module docstring)."""
        if self.feasible and self.objective is not None:
            return self.objective
        return INFEASIBLE * (1.0 + self.violation)


def evaluate_design(job: tuple) -> Candidate:
    """Build and assess one design (fast mode); runs in a worker.

    Args:
        job: ``(family name, template platform, sheet, values (all variables), objective)``.
    """
    name, template, req, values, objective = job
    fam = family(name)
    try:
        platform = fam.build(dict(zip(fam.names, values, strict=True)), template)
    except SpecError as err:  # an impossible geometry: as far off as can be
        return Candidate(tuple(values), False, 10.0, {}, (f"invalid geometry: {err}",), None)
    result = assess(platform, req, envelope=False, crosscheck=False, scan=256)
    metrics = {k: result.metrics.get(k) for k in ("peak_force_N", "stroke_needed_m",
                                                  "footprint_m2")}
    value = metrics[OBJECTIVES[objective][0]]
    return Candidate(tuple(float(v) for v in values), result.feasible, result.violation(),
                     metrics, tuple(result.reasons[:3]), value)


def front_indices(force: np.ndarray, footprint: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated points (both minimised), sorted by footprint."""
    order = np.lexsort((force, footprint))
    keep, best = [], math.inf
    for i in order:
        if force[i] < best:
            keep.append(int(i))
            best = force[i]
    return np.array(keep, dtype=int)


@dataclass(frozen=True, eq=False)
class DesignResult:
    """The outcome of a design search.

    Attributes:
        family: the family's name.
        sheet: the sheet.
        objective: a key of :data:`OBJECTIVES`.
        names: the family's variables, in order; ``bounds`` (lower, upper) for each.
        best: the chosen candidate (the best score found).
        platform: the chosen design as a platform.
        assessment: the chosen design held against the sheet in full (or, without
            ``verify``, in the search's fast mode).
        history: every candidate evaluated, in evaluation order.
        seed, generations, seconds, executor: how the search ran.
    """

    family: str
    sheet: Requirements
    objective: str
    names: tuple[str, ...]
    bounds: tuple[tuple[float, float], ...]
    best: Candidate
    platform: StewartPlatform
    assessment: Assessment
    history: tuple[Candidate, ...] = field(repr=False)
    seed: int = 0
    generations: int = 0
    seconds: float = 0.0
    executor: str = ""

    @property
    def variables(self) -> dict[str, float]:
        """The chosen design's variables (family units)."""
        return dict(zip(self.names, self.best.values, strict=True))

    @property
    def feasible(self) -> bool:
        """The chosen design meets every line in the full check."""
        return self.assessment.feasible

    def front(self) -> list[int]:
        """Indices into ``history`` of the feasible (force, footprint) front."""
        ok = [i for i, c in enumerate(self.history) if c.feasible
              and c.metrics.get("peak_force_N") is not None]
        if not ok:
            return []
        force = np.array([self.history[i].metrics["peak_force_N"] for i in ok])
        area = np.array([self.history[i].metrics["footprint_m2"] for i in ok])
        return [ok[k] for k in front_indices(force, area)]

    def as_dict(self) -> dict[str, object]:
        """JSON-ready summary: variables, objective, verdict, front, how it ran."""
        return {"family": self.family, "sheet": self.sheet.name, "objective": self.objective,
                "objective_meaning": OBJECTIVES[self.objective][1],
                "variables": self.variables,
                "bounds": {n: list(b) for n, b in zip(self.names, self.bounds, strict=True)},
                "objective_value": self.best.objective, "feasible": self.feasible,
                "assessment": self.assessment.as_dict(),
                "front": [{"variables": dict(zip(self.names, self.history[i].values,
                                                 strict=True)),
                           **self.history[i].metrics} for i in self.front()],
                "evaluations": len(self.history),
                "feasible_evaluations": sum(c.feasible for c in self.history),
                "seed": self.seed, "generations": self.generations, "seconds": self.seconds,
                "executor": self.executor}


def parse_bounds(fam: Family, bounds: Mapping[str, object] | None) -> dict[str, tuple]:
    """Every variable's (lower, upper), the family's defaults overridden by ``bounds``.

    ``bounds`` maps a variable name to ``[lower, upper]`` or to one number (fixed).

    Raises:
        DynsimError: an unknown name, not lower <= upper, or a lower bound <= 0.
    """
    out = {v.name: (v.lower, v.upper) for v in fam.variables}
    for name, value in (bounds or {}).items():
        if name not in out:
            raise DynsimError(f"{fam.name}: unknown variable {name!r}; variables: "
                              f"{', '.join(fam.names)}")
        pair = (value, value) if isinstance(value, (int, float)) else tuple(value)
        try:
            lo, hi = (float(v) for v in pair)
        except (TypeError, ValueError) as err:
            raise DynsimError(f"{fam.name}: bounds of {name} must be [lower, upper] or one "
                              f"number, got {value!r}") from err
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise DynsimError(f"{fam.name}: bounds of {name} need lower <= upper, "
                              f"got {value!r}")
        if lo <= 0.0:  # every variable of a family is a radius, height, offset or angle
            raise DynsimError(f"{fam.name}: bounds of {name} must be > 0 (a size or angle "
                              f"of the layout), got {value!r}")
        out[name] = (lo, hi)
    return out


def load_bounds(path: str | Path) -> dict[str, object]:
    """``{variables: {name: [lower, upper] | value}}`` from a small YAML file."""
    from dynsim._io import read_yaml
    from dynsim.fields import check_keys, mapping

    source = Path(path).name
    data = mapping(source, "", read_yaml(path))
    check_keys(source, "", data, ("variables",), ("description",))
    return dict(mapping(source, "variables", data["variables"]))


class _Search:
    """The objective as the optimiser sees it, and the record of every evaluation."""

    def __init__(self, fam: Family, template: StewartPlatform, req: Requirements,
                 objective: str, bounds: dict[str, tuple], ex: Executor,
                 progress: Callable[[str], None] | None) -> None:
        self.fam, self.template, self.req, self.objective = fam, template, req, objective
        self.bounds = bounds
        self.free = [n for n in fam.names if bounds[n][0] < bounds[n][1]]
        self.ex = ex
        self.progress = progress
        self.history: list[Candidate] = []
        self.start = time.perf_counter()
        self.generation = 0

    def full(self, x: np.ndarray) -> tuple[float, ...]:
        """All variables from the free ones (unit-scaled [0, 1])."""
        values = {n: self.bounds[n][0] for n in self.fam.names}
        for n, u in zip(self.free, x, strict=True):
            lo, hi = self.bounds[n]
            values[n] = lo + float(np.clip(u, 0.0, 1.0)) * (hi - lo)
        return tuple(values[n] for n in self.fam.names)

    def evaluate(self, xs: list[np.ndarray]) -> list[Candidate]:
        jobs = [(self.fam.name, self.template, self.req, self.full(x), self.objective)
                for x in xs]
        out = self.ex.map(evaluate_design, jobs)
        self.history += out
        return out

    def __call__(self, func: Callable, population) -> list[float]:
        """The optimiser's map: each member's score (``func`` is the same score)."""
        return [c.score for c in self.evaluate([np.asarray(x) for x in population])]

    def say(self, what: str) -> None:
        if self.progress is not None:
            feasible = sum(c.feasible for c in self.history)
            best = min((c.score for c in self.history), default=math.inf)
            shown = f"{best:.6g}" if best < INFEASIBLE else "none feasible yet"
            self.progress(f"{what}: {len(self.history)} designs, {feasible} feasible, best "
                          f"{OBJECTIVES[self.objective][1]} {shown} "
                          f"({time.perf_counter() - self.start:.1f} s)")


def _score_only(x: np.ndarray) -> float:  # pragma: no cover - the map evaluates instead
    raise DynsimError("the design search evaluates through its executor")


def _polish(search: _Search, x0: np.ndarray, score0: float, budget: int) -> np.ndarray:
    """Compass search from ``x0`` (unit-scaled), batched per step, at most ``budget`` designs."""
    x, best = np.array(x0, dtype=float), score0
    step = 0.1
    n = x.size
    used = 0
    while step >= POLISH_TOL and used + 2 * n <= budget:
        moves = [np.clip(x + s * step * np.eye(n)[i], 0.0, 1.0)
                 for i in range(n) for s in (1.0, -1.0)]
        moves = [m for m in moves if not np.array_equal(m, x)]
        scores = [c.score for c in search.evaluate(moves)] if moves else []
        used += len(moves)
        k = int(np.argmin(scores)) if scores else -1
        if k >= 0 and scores[k] < best * (1 - 1e-12):
            x, best = moves[k], scores[k]
        else:
            step /= 2
    search.say("polished" if step < POLISH_TOL else "polish stopped at its budget")
    return x


def design(family_name: str, sheet: Requirements | str, objective: str = "force",
           bounds: Mapping[str, object] | None = None,
           template: StewartPlatform | str = "vibration_simulator", seed: int = 0,
           popsize: int = 5, maxiter: int = 6, polish: int = 80,
           workers: int | None = None, scheduler: str | None = None, client: object = None,
           progress: Callable[[str], None] | None = None, verify: bool = True
           ) -> DesignResult:
    """Search ``family_name`` for the design that meets ``sheet`` with the best objective.

    Args:
        family_name: ``hexapod`` or ``orthogonal`` (:data:`dynsim.stewart.FAMILIES`).
        sheet: a :class:`Requirements`, a bundled sheet name or a sheet file.
        objective: a key of :data:`OBJECTIVES`.
        bounds: variable -> ``[lower, upper]`` or a fixed value (others: the defaults).
        template: the platform whose bodies, friction and stiffness the designs take.
        seed: the optimiser's seed.
        popsize: population = ``popsize × free variables`` (SciPy's convention).
        maxiter: generations at most.
        polish: most designs the compass search may evaluate after the evolution (0: none).
        workers: 1 in-process; more, or None (one per CPU), on a Dask LocalCluster.
        scheduler: address of a Dask scheduler to use instead.
        client: a ``distributed.Client`` to use instead.
        progress: called with a line of text per generation.
        verify: hold the chosen design against the sheet in full (envelope, Pinocchio);
            without it ``assessment`` is the search's own fast-mode check.

    Raises:
        DynsimError: unknown family, objective or variable; bad bounds; nothing to vary.
    """
    from scipy.optimize import differential_evolution

    if objective not in OBJECTIVES:
        raise DynsimError(f"unknown objective {objective!r}; expected one of "
                          f"{', '.join(OBJECTIVES)}")
    fam = family(family_name)
    req = sheet if isinstance(sheet, Requirements) else load_requirements(sheet)
    base = template if isinstance(template, StewartPlatform) else load_platform(template)
    limits = parse_bounds(fam, bounds)
    start = time.perf_counter()
    with Executor(workers, scheduler, client) as ex:
        search = _Search(fam, base, req, objective, limits, ex, progress)
        if not search.free:
            search.evaluate([np.zeros(0)])
        else:
            def generation(intermediate_result: object) -> None:
                search.generation += 1
                search.say(f"generation {search.generation}")

            differential_evolution(_score_only, [(0.0, 1.0)] * len(search.free),
                                   workers=search, updating="deferred", polish=False,
                                   rng=seed, popsize=popsize, maxiter=maxiter,
                                   init="latinhypercube", callback=generation)
            if polish:
                k = int(np.argmin([c.score for c in search.history]))
                unit = _unit(search, search.history[k].values)
                _polish(search, unit, search.history[k].score, polish)
        where = ex.description
    history = tuple(search.history)
    best = min(history, key=lambda c: (c.score, c.values))
    platform = fam.build(dict(zip(fam.names, best.values, strict=True)), base,
                         name=f"{fam.name}_for_{req.name or 'sheet'}")
    full = assess(platform, req) if verify else \
        assess(platform, req, envelope=False, crosscheck=False, scan=256)
    seconds = time.perf_counter() - start
    if progress is not None:
        progress(f"chosen design: {'meets' if full.feasible else 'MISSES'} the sheet in the "
                 f"{'full' if verify else 'fast'} check ({seconds:.1f} s in all)")
    return DesignResult(fam.name, req, objective, fam.names,
                        tuple(limits[n] for n in fam.names), best, platform, full, history,
                        seed, search.generation, seconds, where)


def _unit(search: _Search, values: tuple[float, ...]) -> np.ndarray:
    """The free variables of ``values`` scaled to [0, 1]."""
    named = dict(zip(search.fam.names, values, strict=True))
    return np.array([(named[n] - search.bounds[n][0])
                     / (search.bounds[n][1] - search.bounds[n][0]) for n in search.free])


def write_design(result: DesignResult, out: str | Path, plots: bool = True) -> Path:
    """Write the design folder, atomically.

    Files: ``<name>.yaml`` (the chosen design, a platform file), ``design.json``,
    ``front.csv``, ``history.csv`` (every design), ``report.md`` and ``front.png``.

    Returns:
        The output folder.
    """
    names = result.names
    history = result.history
    front = result.front()
    chosen = history.index(result.best)
    yaml_name = f"{result.platform.name}.yaml"
    header = ("# Written by dynsim platform design: a platform file "
              "(docs/platform_spec.md).\n"
              f"# family {result.family}, sheet {result.sheet.name}, objective "
              f"{result.objective}, seed {result.seed}; the full check "
              f"{'passes' if result.feasible else 'FAILS'}.\n")
    with atomic_directory(out) as tmp:
        text = platform_yaml(platform_spec(result.platform))
        (tmp / yaml_name).write_text(header + text, encoding="utf-8")
        (tmp / "design.json").write_text(to_json(result.as_dict()), encoding="utf-8")
        cols = (*names, "feasible", "peak_force_N", "stroke_needed_m", "footprint_m2",
                "score")
        rows = [(*c.values, c.feasible, c.metrics.get("peak_force_N"),
                 c.metrics.get("stroke_needed_m"), c.metrics.get("footprint_m2"), c.score)
                for c in history]
        (tmp / "history.csv").write_text(_csv(cols, rows), encoding="utf-8")
        (tmp / "front.csv").write_text(_csv(cols, [rows[i] for i in front]), encoding="utf-8")
        figures = []
        if plots:
            from dynsim.plots import save
            from dynsim.plots.platform import plot_design_front

            def metric(key: str) -> list[float]:
                return [np.nan if c.metrics.get(key) is None else c.metrics[key]
                        for c in history]

            fig = plot_design_front(metric("peak_force_N"), metric("footprint_m2"),
                                    [c.feasible for c in history], front, chosen,
                                    f"{result.family} designs for {result.sheet.name}")
            save(fig, tmp / "front.png", dpi=100)
            figures.append("front.png")
        (tmp / "report.md").write_text(_design_md(result, yaml_name, figures),
                                       encoding="utf-8")
    return Path(out)


class _Dumper(yaml.SafeDumper):
    """Lists of numbers on one line (``[x, y, z]``), everything else in block style."""


def _represent_list(dumper: yaml.SafeDumper, data: list) -> yaml.Node:
    flow = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in data)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=flow)


_Dumper.add_representer(list, _represent_list)


def platform_yaml(data: dict) -> str:
    """A platform-file mapping as YAML text: keys in order, coordinates one per line."""
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100)


def _value(candidate: Candidate) -> str:
    """The objective's value as text (``—`` when unknown)."""
    return "—" if candidate.objective is None else f"{candidate.objective:.6g}"


def _csv(columns: tuple, rows: list[tuple]) -> str:
    lines = [",".join(columns)]
    for row in rows:
        lines.append(",".join("" if v is None else f"{v:.9g}" if isinstance(v, float)
                              else str(v) for v in row))
    return "\n".join(lines) + "\n"


def _design_md(result: DesignResult, yaml_name: str, figures: list[str]) -> str:
    a = result.assessment
    lines = [f"# dynsim platform design: {result.family} for {result.sheet.name}\n",
             f"Objective: {OBJECTIVES[result.objective][1]} = {_value(result.best)}. "
             "The chosen design "
             f"**{'meets every line of' if a.feasible else 'does NOT meet'}** the sheet in the "
             f"full check (envelope, Pinocchio); it is `{yaml_name}`.\n",
             "| variable | value | bounds |", "|---|---|---|"]
    for name, value, (lo, hi) in zip(result.names, result.best.values, result.bounds,
                                     strict=True):
        lines.append(f"| {name} | {value:.6g} | {'fixed' if lo == hi else f'{lo:g} – {hi:g}'}"
                     " |")
    lines.append("")
    lines.append("Smallest margin per group: " + ", ".join(
        f"{g} {m:+.1%}" for g, m in a.margins.items()
        if m is not None and g not in ("model", "min")) + ".")
    needs = {k: a.metrics.get(k) for k in ("stroke_needed_m", "base_joint_angle_rad",
                                            "platform_joint_angle_rad", "first_mode_Hz")}
    lines.append("It needs: " + ", ".join(f"{k} {v:.4g}" for k, v in needs.items()
                                          if v is not None) + ".")
    lines.append(f"\n{len(result.history)} designs evaluated "
                 f"({sum(c.feasible for c in result.history)} feasible) in "
                 f"{result.seconds:.1f} s, {result.generations} generations, seed "
                 f"{result.seed}, {result.executor}. The front (peak force against "
                 f"footprint) holds {len(result.front())} designs: front.csv.\n")
    lines += [f"- {r}" for r in a.reasons]
    lines += [f"\n![{f}]({f})\n" for f in figures]
    return "\n".join(lines)
