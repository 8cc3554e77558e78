"""Mutation testing of the answer-deciding modules with mutmut 3 (a developer tool, not CI).

Run from anywhere with the project's interpreter::

    python tools/mutation.py [--modules GLOB ...] [--max-mutants N] [--jobs N] [--seed S]
                             [--recheck]

Each module is mutated on its own, in a scratch copy of the checkout
(``build/mutation/<module>/``: ``src``, ``tests``, ``robots``), against only the test files
:data:`MODULES` maps it to. mutmut runs those tests once to learn which tests call which
function, then runs each mutant under ``pytest -x`` with only the tests that call the
mutated function, in a process forked from a warmed-up fork server (no state left over from
the stats run). The report gives the score per module and every surviving mutant
(``file:line`` and the diff). The scratch copy stays, so ``cd build/mutation/<module> &&
mutmut browse`` (or ``mutmut show NAME``) can inspect a run afterwards.

``--recheck`` runs every survivor again with plain pytest, all the module's test files
and nothing selected (see :func:`recheck`): mutmut runs a mutant only against the tests
that *called* the mutated function during its statistics run, so a test that reads a
module-scoped fixture computed by an earlier test is never run against it. A survivor
that fails there is killed; the report gives the score both ways.

String mutants are made only as ``"XX...XX"`` (see :data:`DISABLED`). A run with
``--max-mutants N`` tests a seeded random sample of N mutants per module; the others count
as not checked and stay out of the score.

Why mutmut and not cosmic-ray: cosmic-ray starts the whole test command in a fresh process
for every mutant (Pinocchio and the robot models are loaded again each time) and has no
per-test selection; mutmut 3 selects the tests per mutated function, forks from a process
that has already imported everything, and understands a ``src/`` layout.
"""

from __future__ import annotations

import argparse
import contextlib
import fnmatch
import json
import os
import random
import shutil
import subprocess
import sys
import time
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

#: Modules to mutate (globs under ``src/dynsim/``) -> the test files (globs under
#: ``tests/``) that state their contract. A module takes the tests of the FIRST glob that
#: matches it, so specific entries come before catch-alls. Test globs that match nothing
#: (a test file another branch is still writing) are skipped.
MODULES: dict[str, list[str]] = {
    # serial arms: chain, hand kinematics, IK, Newton–Euler with the drive model
    "serial/chain.py": ["test_link_transforms.py", "test_random_dh.py", "test_urdf_chain.py",
                        "test_physics_serial*.py", "test_drive_model*.py", "test_chain*.py"],
    "serial/dynamics.py": ["test_dynamics*.py", "test_random_dh.py", "test_crosscheck.py",
                           "test_evaluation.py", "test_physics_serial*.py",
                           "test_drive_model*.py"],
    "serial/_tape.py": ["test_tape*.py", "test_dynamics.py", "test_random_dh.py",
                        "test_crosscheck.py", "test_physics_serial*.py"],
    "serial/kinematics.py": ["test_link_transforms.py", "test_random_dh.py", "test_ik.py",
                             "test_physics_serial*.py", "test_kinematics*.py"],
    # inverse kinematics: the numerical solver and reach bound, the closed forms, DH tables
    "serial/ik.py": ["test_ik*.py", "test_closed_form*.py", "test_follow*.py"],
    "serial/closed_form.py": ["test_closed_form*.py", "test_ik*.py", "test_follow*.py"],
    "serial/dh.py": ["test_dh*.py", "test_closed_form*.py", "test_ik*.py"],
    # motion: profiles, drive transform, Cartesian path, joint trajectory, summary
    "motion/profiles.py": ["test_profiles.py"],
    "motion/drive.py": ["test_drive.py"],
    "motion/cartesian.py": ["test_cartesian*.py"],
    "motion/plan.py": ["test_plan*.py", "test_metrics_contracts.py"],
    "motion/summary.py": ["test_cli_motion.py"],
    "motion/follow.py": ["test_follow*.py", "test_plan.py", "test_redundant*.py"],
    "motion/redundant.py": ["test_redundant*.py", "test_plan.py"],
    "motion/*.py": ["test_profiles.py", "test_drive.py", "test_cartesian.py", "test_plan.py"],
    # evaluation: cycle time, time-optimal timing (TOPP-RA), metrics, ranking, payload
    "evaluation/cycle_time.py": ["test_evaluation.py", "test_evaluation_edges*.py",
                                 "test_cycle_time*.py"],
    "evaluation/metrics.py": ["test_evaluation.py", "test_evaluation_edges*.py",
                              "test_metrics*.py"],
    "evaluation/time_optimal.py": ["test_time_optimal*.py", "test_topp*.py"],
    "evaluation/_topp.py": ["test_time_optimal*.py", "test_topp*.py"],
    "evaluation/_reachability.py": ["test_reachability.py", "test_topp_optimality.py"],
    "evaluation/ranking.py": ["test_ranking.py", "test_evaluation_edges*.py"],
    "evaluation/payload.py": ["test_evaluation.py", "test_evaluation_edges*.py",
                              "test_payload*.py"],
    # collisions: the sweep that certifies a motion clear, and its contacts
    "geometry/collisions.py": ["test_collisions*.py"],
    # the platform: kinematics, dynamics, spec check
    "stewart/geometry.py": ["test_stewart_geometry*.py", "test_stewart_jacobian.py",
                            "test_stewart_spec.py", "test_stewart_demand.py"],
    "stewart/jacobian.py": ["test_stewart_jacobian.py"],
    "stewart/forward.py": ["test_stewart_forward*.py"],
    "stewart/dynamics.py": ["test_stewart_dynamics*.py", "test_stewart_pinocchio.py"],
    "stewart/leg_motion.py": ["test_stewart_dynamics.py", "test_stewart_geometry.py"],
    "stewart/spec_check.py": ["test_stewart_spec_check.py"],
    "stewart/spec_sheet.py": ["test_stewart_envelope.py"],
}

#: mutmut operators left out: a string's upper- and lower-case copies repeat what its
#: "XX...XX" copy already asks (is this text checked?), and mostly in error messages.
DISABLED = ["string.lower", "string.upper"]

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = Path("src") / "dynsim"
SCRATCH = ROOT / "build" / "mutation"
#: Statuses that count as caught; everything tested and not caught is a survivor.
CAUGHT = ("killed", "timeout", "caught by type check", "killed on re-check",
          "timeout on re-check")
#: Statuses mutmut alone counts as caught (the score before the re-check).
CAUGHT_BY_MUTMUT = CAUGHT[:3]


@dataclass
class ModuleResult:
    """The outcome of mutating one module.

    Attributes:
        path: the module, relative to the checkout (``src/dynsim/...``).
        tests: the test files it was run against.
        counts: mutants per mutmut status (``killed``, ``survived``, ``no tests``, ...).
        survivors: ``(status, "file:line", mutant name, diff)`` of every mutant tested and
            not caught.
        seconds: wall time of the run [s].
        error: why the run failed, or "".
    """

    path: str
    tests: list[str]
    counts: Counter = field(default_factory=Counter)
    survivors: list[tuple[str, str, str, str]] = field(default_factory=list)
    seconds: float = 0.0
    error: str = ""

    @property
    def tested(self) -> int:
        """Mutants with a verdict (not skipped, not left out by sampling)."""
        return sum(n for s, n in self.counts.items() if s not in ("skipped", "not checked"))

    @property
    def score(self) -> float | None:
        """Caught / tested, in [0, 1] (None if nothing was tested)."""
        caught = sum(self.counts[s] for s in CAUGHT)
        return caught / self.tested if self.tested else None

    @property
    def mutmut_score(self) -> float | None:
        """Caught by mutmut alone / tested (as :attr:`score` without the re-check)."""
        caught = sum(self.counts[s] for s in CAUGHT_BY_MUTMUT)
        return caught / self.tested if self.tested else None

    @property
    def rechecked(self) -> int:
        """Survivors of mutmut caught by the re-check."""
        return self.counts["killed on re-check"] + self.counts["timeout on re-check"]


def modules_to_run(patterns: list[str] | None) -> dict[str, list[str]]:
    """Module path -> its test files, for the configured modules matching ``patterns``.

    Args:
        patterns: globs relative to ``src/dynsim/`` (e.g. ``evaluation/*``); None: all.

    Raises:
        ValueError: a pattern matches no configured module.
    """
    selected: dict[str, list[str]] = {}
    for path in sorted((ROOT / PACKAGE).rglob("*.py")):
        rel = path.relative_to(ROOT / PACKAGE).as_posix()
        owner = next((g for g in MODULES if fnmatch.fnmatch(rel, g)), None)
        if owner is None or (patterns and not any(fnmatch.fnmatch(rel, p) for p in patterns)):
            continue
        tests = sorted({t.relative_to(ROOT).as_posix() for g in MODULES[owner]
                        for t in (ROOT / "tests").glob(g)})
        selected[(PACKAGE / rel).as_posix()] = tests
    for p in patterns or ():
        if not any(fnmatch.fnmatch(Path(m).relative_to(PACKAGE).as_posix(), p) for m in selected):
            raise ValueError(f"--modules {p!r}: matches none of the configured modules "
                             f"({', '.join(MODULES)})")
    return selected


@contextlib.contextmanager
def _inside(work: Path) -> Iterator[None]:
    """Run mutmut's library functions as if started in ``work`` (its config is per folder)."""
    from mutmut.configuration import reset_config

    old = Path.cwd()
    os.chdir(work)
    reset_config()
    try:
        yield
    finally:
        os.chdir(old)
        reset_config()


def _toml_list(values: list[str]) -> str:
    return json.dumps(values)  # a JSON list of strings is a valid TOML array


def prepare(module: str, tests: list[str]) -> Path:
    """A fresh scratch copy of the checkout configured to mutate ``module`` only.

    Returns:
        The scratch folder, ``build/mutation/<module with dots>``.
    """
    work = SCRATCH / Path(module).relative_to(PACKAGE).with_suffix("").as_posix().replace("/", ".")
    shutil.rmtree(work, ignore_errors=True)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis", ".pytest_cache")
    for name in ("src", "tests", "robots"):
        shutil.copytree(ROOT / name, work / name, ignore=ignore)
    (work / "pyproject.toml").write_text(
        "[tool.mutmut]\n"
        'source_paths = ["src"]\n'
        f"only_mutate = {_toml_list([module])}\n"
        'also_copy = ["robots"]\n'
        f"disable_mutation_types = {_toml_list(DISABLED)}\n"
        f"pytest_add_cli_args_test_selection = {_toml_list(tests)}\n"
        'pytest_add_cli_args = ["-p", "no:cacheprovider"]\n'
        'process_isolation = "forkserver"\n'
        "use_git_change_detection = false\n"
        "\n[tool.pytest.ini_options]\n"
        'testpaths = ["tests"]\n', encoding="utf-8")
    return work


def mutant_names(work: Path, module: str) -> list[str]:
    """Every mutant mutmut will generate for ``module`` in ``work`` (as ``mutmut run`` takes)."""
    from mutmut.mutation.file_mutation import mutate_file_contents
    from mutmut.utils.format_utils import get_mutant_name

    with _inside(work):
        mutated = mutate_file_contents(module, Path(module).read_text(encoding="utf-8"))
        return [get_mutant_name(Path(module), name) for name in mutated.mutant_names]


def _mutmut() -> str:
    beside = Path(sys.executable).with_name("mutmut")
    return str(beside) if beside.exists() else (shutil.which("mutmut") or "mutmut")


def run_module(module: str, tests: list[str], max_mutants: int | None, jobs: int,
               seed: int, verbose: bool, recheck_survivors: bool = False) -> ModuleResult:
    """Mutate ``module``, run its tests against each mutant, and collect the verdicts."""
    result = ModuleResult(module, tests)
    if not tests:
        result.error = "no test files mapped (see MODULES)"
        return result
    start = time.perf_counter()
    work = prepare(module, tests)
    names = mutant_names(work, module)
    if not names:  # nothing to mutate (e.g. an __init__ of imports)
        shutil.rmtree(work)
        return result
    chosen: list[str] = []
    if max_mutants is not None and len(names) > max_mutants:
        chosen = sorted(random.Random(seed).sample(names, max_mutants))
    env = _environment()
    log = work / "mutmut.log"
    with open(log, "w", encoding="utf-8") as out:
        proc = subprocess.run([_mutmut(), "run", "--max-children", str(jobs), *chosen], cwd=work,
                              env=env, stdout=None if verbose else out, stderr=subprocess.STDOUT,
                              check=False)
    if proc.returncode != 0:
        result.error = f"mutmut exited {proc.returncode}; see {log.relative_to(ROOT)}"
    collect(work, module, result)
    if recheck_survivors and not result.error:
        recheck(work, result)
    result.seconds = time.perf_counter() - start
    return result


def _environment() -> dict[str, str]:
    """This process's environment for mutmut's and the re-check's runs.

    No PYTHONPATH (only the mutated copy is imported), Agg plots, and numba's code run as
    Python (mutmut's trampolines are Python: numba cannot compile them).
    """
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(MPLBACKEND="Agg", NUMBA_DISABLE_JIT="1")
    return env


def _pytest(mutants: Path, tests: list[str], mutant: str, timeout: float | None
            ) -> int | None:
    """Exit status of plain pytest on ``tests`` with ``mutant`` switched on (None: timeout)."""
    env = _environment()
    env.update(PYTHONPATH=str(mutants / "src"), MUTANT_UNDER_TEST=mutant)
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
    try:
        return subprocess.run(cmd, cwd=mutants, env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, timeout=timeout, check=False).returncode
    except subprocess.TimeoutExpired:
        return None


def recheck(work: Path, result: ModuleResult) -> None:
    """Run every survivor of ``result`` with plain pytest on all of its test files.

    In ``work/mutants`` (mutmut's copy, every mutant behind ``MUTANT_UNDER_TEST``) with the
    tests of the scratch copy: the unmutated code must pass first (else ``result.error``);
    a survivor that fails is ``killed on re-check``, one that runs longer than ten times
    the unmutated tests (and 60 s) ``timeout on re-check``.
    """
    mutants = work / "mutants"
    shutil.rmtree(mutants / "tests", ignore_errors=True)
    shutil.copytree(work / "tests", mutants / "tests",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    start = time.perf_counter()
    if _pytest(mutants, result.tests, "", None) != 0:
        result.error = "the tests fail on the unmutated copy; no re-check"
        return
    limit = max(60.0, 10 * (time.perf_counter() - start))
    kept = []
    for status, where, name, diff in result.survivors:
        code = _pytest(mutants, result.tests, name, limit)
        if code == 0 or code == 5:  # passed, or no test collected: still a survivor
            kept.append((status, where, name, diff))
            continue
        verdict = "timeout on re-check" if code is None else "killed on re-check"
        result.counts[status] -= 1
        result.counts[verdict] += 1
    result.survivors = kept


def collect(work: Path, module: str, result: ModuleResult) -> None:
    """Read mutmut's verdicts for ``module`` into ``result`` (counts and survivors)."""
    from mutmut.mutation.data import SourceFileMutationData
    from mutmut.mutation.diff_apply import get_diff_for_mutant
    from mutmut.stats import status_by_exit_code

    with _inside(work):
        data = SourceFileMutationData(path=Path(module))
        data.load()
        for name, code in sorted(data.exit_code_by_key.items()):
            status = status_by_exit_code[code]
            result.counts[status] += 1
            if status in CAUGHT or status in ("skipped", "not checked"):
                continue
            span = data.source_span_by_key.get(name)
            where = f"{module}:{span.start_line if span else '?'}"
            diff = get_diff_for_mutant(name, path=Path(module))
            body = "\n".join(line for line in diff.splitlines()
                             if line[:1] in "+-" and not line.startswith(("+++", "---")))
            result.survivors.append((status, where, name, body))


def report(results: list[ModuleResult]) -> str:
    """The score table, then every survivor with its place and diff."""
    head = ("module", "mutants", "tested", "killed", "survived", "no tests", "timeout",
            "re-check", "mutmut score", "score", "time")
    rows = []

    def percent(value: float | None) -> str:
        return "-" if value is None else f"{100 * value:.1f} %"

    for r in results:
        if not r.counts and not r.error:
            continue  # nothing to mutate (e.g. an __init__ of imports)
        score = percent(r.score)
        rows.append((Path(r.path).relative_to(PACKAGE).as_posix(), str(sum(r.counts.values())),
                     str(r.tested), str(r.counts["killed"]), str(r.counts["survived"]),
                     str(r.counts["no tests"]), str(r.counts["timeout"]), str(r.rechecked),
                     percent(r.mutmut_score), score if not r.error else f"{score} ({r.error})",
                     f"{r.seconds:.0f} s"))
    widths = [max(len(row[i]) for row in [head, *rows]) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip()
             for row in [head, tuple("-" * w for w in widths), *rows]]
    for r in results:
        for status, where, name, diff in r.survivors:
            lines += ["", f"{where}  [{status}]  {name}", diff]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Command line entry point; returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--modules", nargs="+", metavar="GLOB",
                        help="modules to mutate, globs under src/dynsim/ (default: all of MODULES)")
    parser.add_argument("--tests", nargs="+", metavar="GLOB",
                        help="test files (globs under tests/) instead of the MODULES mapping")
    parser.add_argument("--max-mutants", type=int, metavar="N",
                        help="test a random sample of N mutants per module (default: all)")
    parser.add_argument("--jobs", type=int, default=1, help="mutants run in parallel (default 1)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the mutant sample")
    parser.add_argument("--verbose", action="store_true", help="show mutmut's own output")
    parser.add_argument("--recheck", action="store_true",
                        help="run every survivor again with plain pytest on all its test files")
    args = parser.parse_args(argv)
    if args.max_mutants is not None and args.max_mutants < 1:
        parser.error("--max-mutants: expected a positive integer")
    if args.jobs < 1:
        parser.error("--jobs: expected a positive integer")
    try:
        import mutmut  # noqa: F401
    except ImportError:
        parser.error('mutmut is not installed: pip install ".[mutation]"')
    try:
        selected = modules_to_run(args.modules)
    except ValueError as err:
        parser.error(str(err))
    if args.tests:
        tests = sorted({t.relative_to(ROOT).as_posix() for g in args.tests
                        for t in (ROOT / "tests").glob(g)})
        selected = dict.fromkeys(selected, tests)
    results = []
    for module, tests in selected.items():
        print(f"mutating {module} against {', '.join(Path(t).name for t in tests) or '-'} ...",
              file=sys.stderr, flush=True)
        results.append(run_module(module, tests, args.max_mutants, args.jobs, args.seed,
                                  args.verbose, args.recheck))
    print(report(results))
    return 1 if any(r.error for r in results) else 0


if __name__ == "__main__":
    sys.exit(main())
