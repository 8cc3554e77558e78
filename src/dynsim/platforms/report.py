"""Write a platform comparison to a folder: ranking.json/.csv, report.md and the figures.

Everything goes into a temporary sibling folder that replaces the target only when
complete (:func:`dynsim._io.atomic_directory`), so a failed run leaves nothing half-written.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from dynsim._io import atomic_directory, to_json
from dynsim.platforms.compare import CRITERIA, PlatformComparison
from dynsim.stewart.assessment import GROUPS

#: Columns of ranking.csv, in order (margins are relative: 0.1 = 10 % spare).
CSV_COLUMNS = ("rank", "name", "feasible", "score", *[f"{g}_margin" for g in GROUPS if
                                                       g != "conditioning"],
               "min_margin", "first_mode_Hz", "peak_force_N", "stroke_needed_m",
               "condition_max", "footprint_m2", "force_residual", "reasons")

#: What the report's table and ranking.csv mean.
COLUMNS = """What the numbers mean:

- every line holds what the platform gives (*available*) against what the sheet asks
  (*required*); *margin* = available / required − 1 (for a line that must stay below its
  limit, such as a force or a stroke: limit / need − 1), so 0.10 is 10 % to spare and a
  negative margin fails the line. A group's margin (`*_margin` in ranking.csv) is its
  smallest line's; `min_margin` the smallest of all.
- *motion*: each axis alone over ± the required range (and the simultaneous box, if the
  sheet gives one); *stroke*: the largest leg excursion from neutral over those poses
  against the sheet's actuator stroke; *cones*: the largest universal-joint deflection
  against the platform's cone; *acceleration*, *speed* (velocity r.m.s.) and the *force* at
  the top of the band: the rows of `dynsim platform spec`; *speed* and *force* also at the
  corners of the required envelope (displacement–velocity and velocity–acceleration
  corners and the band edges), with the sheet's payload, gravity and friction;
  *first_mode*: the lowest first natural frequency over home, the axis ends and the box
  vertices (axial leg stiffness, platform, payload and leg masses); *model*: the closed-form
  forces at the corners and the stiffness and mass matrices at home against Pinocchio's
  loop-closure model (relative, at most 1e-6).
- `peak_force_N`: the largest actuator force over the demanded sinusoids; `footprint_m2`:
  the floor area of the convex hull of all joints; `force_residual`: max |τ − τ_Pinocchio| /
  max |τ_Pinocchio| at the corner samples.
"""


def _csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for row in rows:
        cells = []
        for col in CSV_COLUMNS:
            if col == "reasons":
                value = "; ".join(row["reasons"])
            elif col.endswith("_margin"):
                value = row["margins"].get(col.removesuffix("_margin"))
            elif col in row:
                value = row[col]
            else:
                value = row["metrics"].get(col)
            cells.append(_cell(value))
        writer.writerow(cells)
    return buf.getvalue()


def _cell(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def _pct(value: float | None) -> str:
    return "—" if value is None else f"{value:+.1%}"


def _num(value: float | None, fmt: str = ".3g") -> str:
    return "—" if value is None else format(value, fmt)


def markdown_table(rows: list[dict]) -> str:
    """The ranking as a Markdown table."""
    head = ("| rank | platform | feasible | min margin | force margin | stroke margin | "
            "first mode [Hz] | peak force [kN] | worst line |\n"
            "|---|---|---|---|---|---|---|---|---|\n")
    body = []
    for r in rows:
        force = r["metrics"].get("peak_force_N")
        body.append(f"| {r['rank']} | {r['name']} | {'yes' if r['feasible'] else 'no'} | "
                    f"{_pct(r['margins']['min'])} | {_pct(r['margins']['force'])} | "
                    f"{_pct(r['margins']['stroke'])} | "
                    f"{_num(r['metrics'].get('first_mode_Hz'))} | "
                    f"{_num(None if force is None else force / 1e3)} | "
                    f"{r['reasons'][0] if r['reasons'] else '—'} |")
    return head + "\n".join(body) + "\n"


def _reasons_md(rows: list[dict]) -> str:
    parts = []
    for row in rows:
        items = [f"- {text}" for text in row["reasons"]]
        items += [f"- warning: {w}" for w in row["warnings"]]
        if items:
            n = len(row["reasons"])
            parts += [f"\n**{row['name']}** ({n} failing line{'' if n == 1 else 's'}, worst "
                      "first)\n", *items]
    return "\n## Why not, and what to doubt\n" + "\n".join(parts) + "\n" if parts else ""


def _report_md(comparison: PlatformComparison, figures: list[str]) -> str:
    sheet = comparison.sheet
    best = comparison.best
    headline = (f"**Most suitable: {best.name}**." if best is not None
                else "**No candidate meets every line of the sheet.**")
    meaning = CRITERIA[comparison.criterion][3]
    parts = [f"# dynsim platform comparison: {sheet.name or 'requirement sheet'}\n",
             f"{sheet.description}\n" if sheet.description else "",
             f"Payload: {sheet.payload_name}. Criterion: {comparison.criterion} ({meaning}), "
             f"feasible candidates first. {headline}\n", markdown_table(comparison.rows),
             COLUMNS, _reasons_md(comparison.rows)]
    if sheet.assumptions:
        parts.append("\n## How the sheet is read\n")
        parts += [f"- {a}" for a in sheet.assumptions]
    if figures:
        parts.append("\n## Figures\n")
        parts += [f"![{name}]({name})\n" for name in figures]
    parts.append(f"\n_Evaluated {len(comparison.rows)} platforms in "
                 f"{comparison.seconds:.1f} s ({comparison.executor})._\n")
    return "\n".join(parts)


def comparison_figures(comparison: PlatformComparison) -> dict[str, object]:
    """The report's figures by file name: ``envelopes.png`` (a panel per axis), ``margins.png``."""
    from dynsim.plots.platform import plot_envelope_comparison, plot_margins

    envelopes = {a.name: a.envelope for a in comparison.assessments if a.envelope is not None}
    figures: dict[str, object] = {}
    if envelopes:
        figures["envelopes.png"] = plot_envelope_comparison(envelopes, comparison.sheet)
    figures["margins.png"] = plot_margins(comparison.rows)
    return figures


def write_comparison(comparison: PlatformComparison, out: str | Path,
                     plots: bool = True) -> Path:
    """Write ranking.json, ranking.csv, report.md and (with ``plots``) the figures to ``out``.

    Returns:
        The output folder.
    """
    from dynsim.plots import save

    with atomic_directory(out) as tmp:
        (tmp / "ranking.json").write_text(to_json(comparison.as_dict()), encoding="utf-8")
        (tmp / "ranking.csv").write_text(_csv(comparison.rows), encoding="utf-8")
        figures = comparison_figures(comparison) if plots else {}
        for name, fig in figures.items():
            save(fig, tmp / name, dpi=100)
        (tmp / "report.md").write_text(_report_md(comparison, list(figures)),
                                       encoding="utf-8")
    return Path(out)
