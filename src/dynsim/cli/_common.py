"""Small helpers shared by the CLI subcommands: tables, JSON, argument types, --out checks."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from typing import Any


def print_table(headers: Sequence[str], rows: Sequence[Sequence[Any]], file=None) -> None:
    """Print a plain aligned text table."""
    file = file or sys.stdout
    cells = [[str(h) for h in headers]] + [[_cell(v) for v in row] for row in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    for k, row in enumerate(cells):
        print("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip(), file=file)
        if k == 0:
            print("  ".join("-" * w for w in widths), file=file)


def print_json(data: Any) -> None:
    """Print strict JSON (indent 2) to stdout; non-finite numbers become null."""
    from dynsim._io import to_json

    print(to_json(data), end="")


def _cell(value: Any) -> str:
    if isinstance(value, float):  # three significant digits, trailing zeros kept (2.60)
        return f"{value:#.3g}".rstrip(".")
    return "-" if value is None else str(value)


def finite_float(text: str) -> float:
    """An argparse type: a finite number (``nan`` and ``inf`` are refused by the option)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def int_range(low: int, high: int):
    """An argparse type: an integer in ``[low, high]``."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected an integer from {low:,} to {high:,}, "
                                             f"got {value:,}")
        return value

    parse.__name__ = "integer"
    return parse


def add_catalog_option(parser: argparse.ArgumentParser) -> None:
    """``--catalog FILE``: a user catalog whose robots join the bundled ones."""
    parser.add_argument("--catalog", metavar="FILE",
                        help="a user catalog .yaml whose robots join the bundled ones (the "
                        "same as DYNSIM_CATALOG=FILE)")


def check_out(path: str | None) -> None:
    """Check an ``--out`` folder before any work (the write checks it again)."""
    if path is not None:
        from dynsim._io import check_output_folder

        check_output_folder(path)
