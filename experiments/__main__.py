"""``python -m experiments COMMAND ...``: the application entry point.

Commands: ``evolve`` (one evolution run), ``bench`` (speed figures). Further commands (reproduce, replicate, sweep,
report, replay) arrive with the experiments issue.
"""

from __future__ import annotations

import sys

COMMANDS = {"bench": "experiments.bench", "evolve": "experiments.evolve"}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in COMMANDS:
        known = ", ".join(COMMANDS)
        if argv and argv[0] not in ("-h", "--help"):
            print(f"unknown command {argv[0]!r}; expected one of: {known}", file=sys.stderr)
            return 2
        print(f"usage: python -m experiments {{{known}}} ...\n\n{__doc__}")
        return 0
    import importlib

    return importlib.import_module(COMMANDS[argv[0]]).main(argv[1:])


if __name__ == "__main__":
    raise SystemExit(main())
