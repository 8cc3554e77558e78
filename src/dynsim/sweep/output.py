"""A sweep's output folder: results.csv, results.parquet, the rows to resume from, a figure.

The folder is written as every dynsim output folder is (:func:`dynsim._io.atomic_directory`):
all files at once, never half-written. A running sweep commits it now and then, so a
rerun into the same folder finds the rows already done (``rows.jsonl``) and skips them.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from dynsim._io import atomic_directory, json_ready, to_json
from dynsim.evaluation.report import CSV_COLUMNS

#: Columns of results.csv after the varied fields and the robot: ranking.csv's, then the
#: sweep's own (the score the ranking used, the placement offset and screen count, the error).
RESULT_COLUMNS = ("name", "rank", *(c for c in CSV_COLUMNS if c not in ("name", "rank")),
                  "score", "placement_offset", "placements_screened", "error")

ROWS_FILE = "rows.jsonl"


def read_rows(folder: str | Path, fingerprint: str) -> dict[str, dict]:
    """Rows of an earlier run into ``folder`` with the same fingerprint, by row key.

    Rows that failed with an internal error are left out (they run again); a missing
    folder, a foreign or unreadable rows file, or another sweep's rows give none.
    """
    path = Path(folder) / ROWS_FILE
    if not path.is_file():
        return {}
    done = {}
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError):
        return {}
    for line in lines:
        try:
            entry = json.loads(line)
        except json.JSONDecodeError:
            continue
        if not isinstance(entry, dict) or entry.get("fingerprint") != fingerprint:
            continue
        row = entry.get("row")
        if isinstance(row, dict) and not str(row.get("error") or "").startswith("internal"):
            done[str(entry.get("key"))] = row
    return done


def write_folder(folder: str | Path, varied: Sequence[str], rows: Sequence[Mapping],
                 keys: Sequence[str], info: Mapping[str, Any],
                 figure: Any | None = None) -> Path:
    """Write the sweep folder: every file at once (see the module docstring).

    Args:
        folder: the output folder.
        varied: the varied task fields (the first columns).
        rows: the rows done so far, in output order.
        keys: each row's key (:func:`dynsim.sweep.spec.row_key`).
        info: what ``sweep.json`` records (spec, fingerprint, counts).
        figure: the summary figure, or None (not written yet).
    """
    with atomic_directory(folder) as tmp:
        lines = [json.dumps(json_ready({"key": k, "fingerprint": info["fingerprint"],
                                        "row": r}), allow_nan=False) for k, r in
                 zip(keys, rows, strict=True)]
        (tmp / ROWS_FILE).write_text("".join(f"{line}\n" for line in lines), encoding="utf-8")
        table = [flat_row(r, varied) for r in rows]
        (tmp / "results.csv").write_text(_csv(table, columns(varied)), encoding="utf-8")
        _parquet(table, columns(varied), tmp / "results.parquet")
        (tmp / "sweep.json").write_text(to_json(info), encoding="utf-8")
        if figure is not None:
            from dynsim.plots import save

            save(figure, tmp / "summary.png")
    return Path(folder)


def columns(varied: Sequence[str]) -> list[str]:
    """Result columns: the varied fields, the robot, then :data:`RESULT_COLUMNS`."""
    return [*varied, "robot", *RESULT_COLUMNS]


def flat_row(row: Mapping, varied: Sequence[str]) -> dict[str, Any]:
    """One result row: scalars as they are, lists of numbers kept, the rest as text."""
    out: dict[str, Any] = {}
    for key in columns(varied):
        value = row.get(key)
        if key == "reasons":
            value = "; ".join(f"{r['kind']}: {r['message']}" for r in value or ())
        elif key == "warnings":
            value = "; ".join(value or ())
        out[key] = _plain(value)
    return out


def _plain(value: Any) -> Any:
    value = json_ready(value)
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, float)):
        return value
    if isinstance(value, list) and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                       for v in value):
        return [float(v) for v in value]
    return json.dumps(value, sort_keys=True)


def _csv(table: Sequence[Mapping], cols: Sequence[str]) -> str:
    import csv
    import io

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(cols)
    for row in table:
        writer.writerow([_cell(row[c]) for c in cols])
    return buf.getvalue()


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if not math.isfinite(value) else repr(value)
    if isinstance(value, list):
        return json.dumps(value)
    return str(value)


def _parquet(table: Sequence[Mapping], cols: Sequence[str], path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    data = {c: [row[c] for row in table] for c in cols}
    arrays = {}
    for c, values in data.items():
        kinds = {type(v) for v in values if v is not None}
        if kinds == {int, float}:
            values = [None if v is None else float(v) for v in values]
        elif len(kinds) > 1:  # mixed (e.g. numbers and text in a varied field): as text
            values = [None if v is None else json.dumps(v) if isinstance(v, list) else str(v)
                      for v in values]
        arrays[c] = pa.array(values, type=None if any(v is not None for v in values)
                             else pa.null())
    pq.write_table(pa.table(arrays), path)
