"""What every ``python -m experiments`` command shares: exit codes, a parser whose errors take one line, argparse
types, the ``--set`` / ``--seed`` / ``--backend`` glue that gives :meth:`bt_gp.Config.from_toml` its overrides,
the one-line report of a user error, and the progress displays.

A command's ``main(argv)`` is wrapped in :func:`command`: a user error (a bad config key or value, malformed TOML,
an unknown scenario or a broken scenario file, a folder that is not a run directory, a folder another process is
writing, an unreadable or unwritable path, ...) is printed as one line ``error: ...`` on stderr and the command
exits with :data:`EXIT_USAGE`, never with a traceback; warnings (a stale lock taken over) print as one line
``warning: ...``.
"""

from __future__ import annotations

import argparse
import functools
import logging
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

from bt_gp.config import ConfigError
from bt_gp.runs.backends import BACKENDS
from bt_gp.runs.dirlock import DirLockedError
from bt_gp.trees.nodes import BTSyntaxError
from microrts_env.engine.scenario import ScenarioError
from microrts_env.trace.page import PageError

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130
"""Exit statuses: done; some work failed (a run crashed; the others finished); a user error; Ctrl-C."""
USER_ERRORS = (ConfigError, ScenarioError, BTSyntaxError, PageError, DirLockedError, OSError)
"""What a user's input can cause; anything else is a bug and keeps its traceback."""


def one_line(e: BaseException) -> str:
    """The message of a user error on one line (an OSError as ``path: reason``)."""
    if isinstance(e, FileExistsError) and e.filename is not None:  # mkdir of a folder where a file is
        return f"{e.filename} is a file, not a folder"
    if isinstance(e, OSError) and e.strerror:
        return f"{e.filename}: {e.strerror}" if e.filename is not None else e.strerror
    lines = [line.strip() for line in str(e).splitlines() if line.strip()]
    return "; ".join(lines) or type(e).__name__


def fail(message: str) -> int:
    """Print ``error: message`` on stderr; :data:`EXIT_USAGE`."""
    print(f"error: {message}", file=sys.stderr)
    return EXIT_USAGE


class _StderrLine(logging.Handler):
    """A log record as one line ``LEVEL: message`` on the current ``sys.stderr``."""

    def emit(self, record: logging.LogRecord) -> None:
        print(f"{record.levelname.lower()}: {record.getMessage()}", file=sys.stderr)


def _show_warnings() -> None:
    """Warnings of the library (logger ``bt_gp``) and of the commands as ``warning: ...`` lines on stderr."""
    for name in ("bt_gp", "experiments"):
        logger = logging.getLogger(name)
        if not any(isinstance(h, _StderrLine) for h in logger.handlers):
            logger.addHandler(_StderrLine())


def command(main: Callable[[list[str]], int]) -> Callable[[list[str] | None], int]:
    """Wrap a command's ``main(argv)``: a user error (:data:`USER_ERRORS`) becomes one ``error:`` line and
    :data:`EXIT_USAGE`; Ctrl-C not handled by the command becomes :data:`EXIT_INTERRUPTED`."""

    @functools.wraps(main)
    def wrapped(argv: list[str] | None = None) -> int:
        _show_warnings()
        try:
            return main(sys.argv[1:] if argv is None else list(argv))
        except USER_ERRORS as e:
            return fail(one_line(e))
        except KeyboardInterrupt:
            print("\ninterrupted", file=sys.stderr)
            return EXIT_INTERRUPTED

    return wrapped


class Parser(argparse.ArgumentParser):
    """An ``argparse.ArgumentParser`` whose errors are one line, ``PROG: error: MESSAGE (see PROG --help)``, with
    exit status :data:`EXIT_USAGE`."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def parser(command_name: str, doc: str | None) -> Parser:
    """The parser of ``python -m experiments COMMAND_NAME``, described by the first paragraph of ``doc``."""
    return Parser(prog=f"python -m experiments {command_name}", description=(doc or "").split("\n\n")[0])


# ---- argparse types ----------------------------------------------------------------------------------------------


def count_arg(text: str) -> int:
    """A non-negative integer."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {text!r}")
    return value


def positive_arg(text: str) -> int:
    """An integer >= 1."""
    value = count_arg(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {text!r}")
    return value


def episodes_arg(text: str) -> int:
    """A number of episodes, at least 2 (a mean and its interval)."""
    value = count_arg(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"must be at least 2 (a mean and its interval), got {text!r}")
    return value


def parse_seeds(text: str) -> list[int]:
    """``"1..10"`` (inclusive range), ``"1,4,7"``, or one integer, each >= 0; :class:`ConfigError` otherwise."""
    try:
        if ".." in text:
            lo, hi = (int(x) for x in text.split("..", 1))
            seeds = list(range(lo, hi + 1))
        else:
            seeds = [int(x) for x in text.split(",") if x.strip()]
        if not seeds or min(seeds) < 0:
            raise ValueError
        return seeds
    except ValueError:
        raise ConfigError(f"bad seed list {text!r}: use A..B, a comma list, or one integer (seeds >= 0)") from None


def parse_floats(text: str) -> list[float]:
    """``"0,0.1,0.3"``; :class:`ConfigError` otherwise."""
    try:
        values = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        values = []
    if not values:
        raise ConfigError(f"bad number list {text!r}: use comma-separated numbers like 0,0.1,0.3")
    return values


def _argparse_type(parse: Callable[[str], Any]) -> Callable[[str], Any]:
    def convert(text: str) -> Any:
        try:
            return parse(text)
        except ConfigError as e:
            raise argparse.ArgumentTypeError(str(e)) from None

    convert.__name__ = parse.__name__
    return convert


seeds_arg = _argparse_type(parse_seeds)
floats_arg = _argparse_type(parse_floats)


# ---- configs -----------------------------------------------------------------------------------------------------


def add_set(
    ap: argparse.ArgumentParser, help: str = "override a config key (dotted for tables: rl.epsilon=0.05); repeatable"
) -> None:
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help=help)


def add_backend(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--backend", choices=BACKENDS, help="evaluation backend")


def add_jobs(ap: argparse.ArgumentParser, help: str = "processes (default: one per core)") -> None:
    ap.add_argument("--jobs", type=count_arg, default=0, help=help)


def add_no_progress(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--no-progress", action="store_true", help="no progress display")


def overrides(sets: Sequence[str], *extra: str, seed: int | None = None, backend: str | None = None) -> list[str]:
    """``--set`` items, then ``extra`` ones, then ``seed=S`` and ``backend="B"`` when given (a later item wins)."""
    return [
        *sets,
        *extra,
        *([f"seed={seed}"] if seed is not None else []),
        *([f'backend="{backend}"'] if backend else []),
    ]


# ---- progress ----------------------------------------------------------------------------------------------------


def _eta(seconds: float) -> str:
    return f"ETA {int(seconds // 60)}m{int(seconds % 60):02d}s"


def progress_bar(stream: Any = sys.stderr) -> Callable[[dict[str, Any], int], None]:
    """A one-line display of one run (``bt_gp.runs.evolution.run``'s ``progress``): generation, best and mean fitness,
    evaluations, ETA."""
    state: dict[str, float] = {}

    def show(row: dict[str, Any], total: int) -> None:
        gen, wall = row["gen"], row["wall_s"]
        state.setdefault("gen0", gen)
        state.setdefault("wall0", wall)
        done = gen - state["gen0"]
        per_gen = (wall - state["wall0"]) / done if done else 0.0
        width = 24
        filled = int(width * (gen + 1) / (total + 1))
        bar = "#" * filled + "-" * (width - filled)
        stream.write(
            f"\r[{bar}] gen {gen}/{total} best {row['best_fitness']:.2f} mean {row['mean_fitness']:.2f} "
            f"evals {row['evaluations']} {_eta(per_gen * (total - gen))} "
        )
        if gen == total:
            stream.write("\n")
        stream.flush()

    return show


class CampaignProgress:
    """One line over the runs of a campaign: how many are finished, each running run's generation and best
    fitness, and the overall ETA (from the generations done in this session); a line per finished, skipped or
    failed run. Runs are named by their ``name`` and sized by ``config.generations``."""

    def __init__(self, specs: Sequence[Any], stream: Any = sys.stderr) -> None:
        self.total = sum(s.config.generations + 1 for s in specs)
        self.todo = self.total
        self.done = 0
        self.finished = 0
        self.failed = 0
        self.n = len(specs)
        self.running: dict[str, str] = {}
        self.start = time.perf_counter()
        self.stream = stream

    def skipped(self, spec: Any) -> None:
        self.finished += 1
        self.todo -= spec.config.generations + 1
        self.stream.write(f"{spec.name}: already finished, skipped\n")

    def fail(self, spec: Any, message: str) -> None:
        """``spec`` stopped with an error (``message``, one line)."""
        self.running.pop(spec.name, None)
        self.failed += 1
        self.stream.write(f"\r{spec.name}: failed: {message}\033[K\n")
        self.stream.flush()

    def update(self, spec: Any, row: dict[str, Any], total: int, generations: int = 1) -> None:
        """``generations`` generations of ``spec`` were logged, the last of them ``row`` (as in generations.jsonl)."""
        self.done += generations
        self.running[spec.name] = f"{spec.name} gen {row['gen']}/{total} best {row['best_fitness']:.2f}"
        if row["gen"] == total:
            del self.running[spec.name]
            self.finished += 1
            self.stream.write(
                f"\r{spec.name}: finished, best {row['best_fitness']:.2f} (F_base {row['best_f_base']:.2f})\033[K\n"
            )
        elapsed = time.perf_counter() - self.start
        eta = elapsed / max(self.done, 1) * max(self.todo - self.done, 0)
        width = 20
        filled = int(width * (self.total - self.todo + self.done) / max(self.total, 1))
        parts = [
            f"{self.finished}/{self.n} runs",
            *([f"{self.failed} failed"] if self.failed else []),
            *self.running.values(),
            _eta(eta),
        ]
        self.stream.write(f"\r[{'#' * filled}{'-' * (width - filled)}] {' | '.join(parts)}\033[K")
        if self.finished + self.failed == self.n:
            self.stream.write("\n")
        self.stream.flush()
