"""The ``dynsim`` command line: parse, call the library, print. Nothing else lives here.

Exit status: 0 success, 2 bad input (one line on stderr, no traceback), 1 internal error,
128 + N when stopped by signal N (SIGINT, SIGTERM, SIGHUP: temporary files are removed
first). Each subcommand lives in its own module with a ``register(subparsers)`` function.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
import threading
from collections.abc import Iterator, Sequence

from dynsim.errors import DynsimError
from dynsim.parallel import one_blas_thread

#: Subcommand modules, in the order ``dynsim --help`` lists them.
_COMMANDS: tuple[str, ...] = (
    "dynsim.cli.compare_cmd",
    "dynsim.cli.arms_cmd",
    "dynsim.cli.platform_cmd",
    "dynsim.cli.motion_cmd",
    "dynsim.cli.sweep_cmd",
)

#: Signals that stop a run the way Ctrl-C does (unwinding, so temporary folders go).
_STOP_SIGNALS = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP")
                      if hasattr(signal, name))


class _UsageError(Exception):
    """A command-line usage error (argparse's), reported as one line."""


class _Stopped(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised in the main thread like SIGINT's KeyboardInterrupt."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (no usage dump) and exit status 2."""

    def error(self, message: str):  # noqa: D102 - argparse's hook
        raise _UsageError(f"{self.prog}: error: {message} (see {self.prog} --help)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand registered."""
    import importlib
    from importlib.metadata import version

    from dynsim.specs.platform import available_platforms
    from dynsim.specs.task import available_tasks

    parser = _Parser(
        prog="dynsim",
        description="Kinematics and dynamics of robots, to choose the most suitable one for a "
        "job: rank candidate arms on a task, cross-check the hand-written path against "
        "Pinocchio, analyse six-axis parallel platforms.",
        epilog=f"Bundled tasks: {', '.join(available_tasks())}. Platform presets: "
        f"{', '.join(available_platforms())}. Robots: dynsim robots. Bad input exits with "
        "status 2 and one line on stderr.",
    )
    parser.add_argument("--version", action="version", version=f"dynsim {version('dynsim')}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _COMMANDS:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (0, 1, 2 or 128 + signal)."""
    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        with _stop_signals_unwind(), one_blas_thread():
            return _run(argv)
    except _UsageError as err:
        return _fail(str(err))
    except DynsimError as err:
        return _fail(f"dynsim: error: {err}")
    except OSError as err:
        if err.filename is None:
            raise
        return _fail(f"dynsim: error: {err.filename}: {err.strerror or err}")
    except KeyboardInterrupt as err:
        signum = getattr(err, "signum", signal.SIGINT)
        print(f"dynsim: interrupted ({signal.Signals(signum).name})", file=sys.stderr)
        return 128 + signum


def _run(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as done:  # --help, --version
        return done.code if isinstance(done.code, int) else 0
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    with _user_catalog(getattr(args, "catalog", None)):
        return int(args.func(args) or 0)


def _fail(message: str) -> int:
    print(one_line(message), file=sys.stderr)
    return 2


def one_line(text: str) -> str:
    """``text`` with control characters (a newline in a file name) escaped: one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


@contextlib.contextmanager
def _stop_signals_unwind() -> Iterator[None]:
    """Make SIGTERM and SIGHUP raise in the main thread, as SIGINT does, for the block."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise _Stopped(signum)

    before = {s: signal.signal(s, stop) for s in _STOP_SIGNALS}
    try:
        yield
    finally:
        for s, handler in before.items():
            signal.signal(s, handler)


@contextlib.contextmanager
def _user_catalog(path: str | None) -> Iterator[None]:
    """``--catalog FILE`` for the block: the same as ``DYNSIM_CATALOG=FILE``."""
    from dynsim.catalog import CATALOG_ENV

    if path is None:
        yield
        return
    before = os.environ.get(CATALOG_ENV)
    os.environ[CATALOG_ENV] = path
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(CATALOG_ENV, None)
        else:
            os.environ[CATALOG_ENV] = before
