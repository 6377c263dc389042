"""``python -m experiments COMMAND ...``: the application entry point.

Commands: ``evolve`` (one run), ``coevolve`` (Blue's and Red's BTs evolved against each other),
``coevolution-report`` (coevolved Blue trees against rush-trained ones, on fresh episodes), ``reproduce`` (the
paper's GP-only vs GP+RL comparison, then the report),
``replicate`` (one config over seeds), ``sweep`` (lambda sweep), ``factorial`` (gate x lambda and the Lamarckian
arm), ``sensitivity`` (the gate's alpha, gamma, epsilon and threshold factor one at a time), ``scenario-search`` (a
documented search for a scenario where GP has room to learn), ``report`` (Table 4, figures, statistics from run
logs), ``aggregate`` (arms compared across training settings: IQM and probability of improvement with
stratified bootstrap intervals), ``replay`` (watch a run's best BT: GIF, trace, interactive HTML page),
``bench`` (speed figures), ``profile`` (where the compiled kernels' time goes, sampled with Linux ``perf``),
``gate-readings`` (the evidence behind the gate's default reading), ``gate-pilot``
(the evidence behind the learned gates' default settings), ``crosscheck`` (the engine against the real Java
MicroRTS engine, trace line for line), ``positive-control`` (the gate's positive control measured before
evolution: fixed trees, the oracle gate, the patience gate and the studies' gates), ``baldwin`` (the
Baldwin-effect measures of finished runs: generations to a held-out threshold, the share of runs that reach it,
the final bests with the gate off), ``battle-cost`` (what the large battles cost on one core: held-out episodes and
generations of N 100), ``fullgame`` (the full-game BT campaign, GP-only and GP+RL, and its
held-out win rates against each MicroRTS AI).
``--version`` prints the distribution's version.

A user error (a bad option, config key or value, scenario, run directory, a folder another command is writing)
is one line ``error: ...`` on stderr and exit status 2; see ``experiments.cli``.
"""

from __future__ import annotations

import sys

COMMANDS = (
    "evolve",
    "coevolve",
    "coevolution-report",
    "reproduce",
    "replicate",
    "sweep",
    "factorial",
    "scenario-search",
    "report",
    "replay",
    "bench",
    "profile",
    "gate-readings",
    "gate-pilot",
    "crosscheck",
    "sensitivity",
    "aggregate",
    "positive-control",
    "baldwin",
    "battle-cost",
    "fullgame",
)
"""The commands, in the order ``--help`` lists them; command ``NAME`` is ``main`` of
``experiments.commands.NAME`` (``-`` written ``_``)."""


def command_module(name: str) -> str:
    """The module of command ``name``: ``scenario-search`` is ``experiments.commands.scenario_search``."""
    return "experiments.commands." + name.replace("-", "_")


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] in (["--version"], ["-V"]):
        from microrts_env import __version__

        print(f"microrts-bt-gp {__version__}")
        return 0
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in COMMANDS:
        known = ", ".join(COMMANDS)
        if argv and argv[0] not in ("-h", "--help"):
            print(f"error: unknown command {argv[0]!r}; expected one of: {known}", file=sys.stderr)
            return 2
        print(f"usage: python -m experiments {{{known}}} ...\n\n{__doc__}")
        return 0
    import importlib

    return importlib.import_module(command_module(argv[0])).main(argv[1:])


if __name__ == "__main__":
    raise SystemExit(main())
