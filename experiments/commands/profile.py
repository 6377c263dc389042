"""Profiles of the compiled kernels: ``python -m experiments profile WORKLOAD [--seconds S] [--top N]`` samples this
process with Linux ``perf`` while one core plays WORKLOAD, and prints each compiled function's share of the samples
under its Python name (``microrts_env.engine.pathfinding._search``, or the symbol of the interpreter, numba's
dispatch or numpy), after the share of all samples inside the compiled kernels.

Workloads: ``gprl`` / ``gp`` (``bt_gp.evaluate_tree`` on the bench's evolved trees, GP+RL / GP-only), ``dqn`` /
``ac`` (the same GP+RL evaluations with the DQN or the actor-critic gate at its default settings), ``engine``
(the engine's default game, rush against rush) and ``vec`` (``vector_env(1024)`` stepped with random legal
actions, drawn in the loop). A share counts the samples inside a function's own code, not its callees'; kernels
compiled as leaf kernels are inlined into their callers and count there.

perf names just-in-time code from ``/tmp/perf-PID.map`` (its convention for JIT runtimes). This command writes
that file from the compiled libraries of every numba dispatcher (each function of a library's modules and its
address), records with ``perf record -p PID`` after the workload is compiled and warm, and removes the file when
the report is read. It needs ``perf`` on PATH and the right to profile its own process
(``/proc/sys/kernel/perf_event_paranoid`` at most 2, or root).
"""

from __future__ import annotations

import gc
import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

from .. import cli

WORKLOADS = ("gprl", "gp", "dqn", "ac", "engine", "vec")
_GATE_KINDS = {"gprl": "tabular", "dqn": "dqn", "ac": "actor_critic"}  # the GP+RL workloads' gates
_NAME = re.compile(r"(\d+)")


def python_name(symbol: str) -> str:
    """The Python name of a numba symbol: ``_ZN5bt_gp10evaluation5fused12play_episodeB3v87B52...E...`` ->
    ``bt_gp.evaluation.fused.play_episode``; a wrapper (``_ZN7cpython...``, ``cfunc._ZN...``) gets `` (wrapper)``. A
    symbol that is not a numba name is returned as it is."""
    wrapper = symbol.startswith("cfunc.")
    text = symbol.removeprefix("cfunc.")
    if not text.startswith("_ZN"):
        return symbol
    parts, i = [], 3
    while i < len(text):
        m = _NAME.match(text, i)
        if m is None:  # 'B' (an ABI tag: numba's specialisation hash) or 'E': the name ends
            break
        n, start = int(m.group(1)), m.end()
        parts.append(text[start : start + n])
        i = start + n
    if parts[:1] == ["cpython"]:
        wrapper, parts = True, parts[1:]
    name = ".".join(parts) or symbol
    return name + " (wrapper)" if wrapper else name


def kernel_symbols() -> dict[int, str]:
    """``{address: symbol}`` of every function compiled by a numba dispatcher of this process: the functions defined
    in each compiled library's modules (the module it compiled, and for a library loaded from numba's cache the
    bitcode it keeps for linking), with the address its execution engine gives."""
    from numba.core.registry import CPUDispatcher

    symbols: dict[int, str] = {}
    for obj in gc.get_objects():
        if not isinstance(obj, CPUDispatcher):
            continue
        for result in obj.overloads.values():
            library = result.library  # type: ignore[attr-defined]  # not in numba's type stubs
            for module in (getattr(library, "_final_module", None), getattr(library, "_shared_module", None)):
                for function in module.functions if module is not None else ():
                    if not function.is_declaration:
                        address = library.get_pointer_to_function(function.name)
                        if address:
                            symbols[address] = function.name
    return symbols


def perf_map(symbols: dict[int, str], max_size: int = 1 << 20) -> str:
    """The lines of a ``perf-PID.map`` file (``START SIZE NAME``, hexadecimal, by address): each function extends to
    the next one's address, at most ``max_size`` bytes."""
    addresses = sorted(symbols)
    ends = addresses[1:] + [addresses[-1] + max_size] if addresses else []
    return "".join(f"{a:x} {min(b - a, max_size):x} {symbols[a]}\n" for a, b in zip(addresses, ends, strict=True))


def shares(report: str) -> dict[str, float]:
    """Per Python name (:func:`python_name`), the percentage of samples in a ``perf report --stdio --no-children
    --sort sym`` listing (its ``  12.34%  [.] symbol`` lines), largest first."""
    total: defaultdict[str, float] = defaultdict(float)
    for line in report.splitlines():
        m = re.match(r"\s*([\d.]+)%\s+\[[.k]\]\s+(\S+)", line)
        if m:
            total[python_name(m.group(2))] += float(m.group(1))
    return dict(sorted(total.items(), key=lambda item: -item[1]))


def _workload(name: str) -> Callable[[], object]:
    """A call that plays one unit of the workload ``name`` (compiled and warm once this returns)."""
    from . import bench

    if name == "engine":
        return bench.engine_game()
    if name == "gp":
        return bench.evolved_evaluations(False)
    if name in _GATE_KINDS:
        return bench.evolved_evaluations(True, _GATE_KINDS[name])
    import numpy as np

    envs, legal = bench.random_legal_actions(1024, np.random.default_rng(0))

    def step() -> object:
        return envs.step(legal())

    step()
    return step


@cli.command
def main(argv: list[str]) -> int:
    ap = cli.parser("profile", __doc__)
    ap.add_argument("workload", choices=WORKLOADS, help="what to play while perf samples")
    ap.add_argument("--seconds", type=float, default=10.0, help="how long to sample (default 10)")
    ap.add_argument("--top", type=cli.positive_arg, default=25, help="functions listed (default 25)")
    args = ap.parse_args(argv)
    if not args.seconds > 0:
        ap.error(f"--seconds must be > 0, got {args.seconds}")
    if shutil.which("perf") is None:
        return cli.fail("perf not found on PATH (Debian: apt-get install linux-perf)")
    play = _workload(args.workload)
    map_path = Path(tempfile.gettempdir()) / f"perf-{os.getpid()}.map"
    with tempfile.TemporaryDirectory(prefix="microrts_profile_") as out:
        data = os.path.join(out, "perf.data")
        try:
            map_path.write_text(perf_map(kernel_symbols()))
            recorder = subprocess.Popen(
                ["perf", "record", "-F", "2000", "-o", data, "-p", str(os.getpid())],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.PIPE,
                text=True,
            )
            time.sleep(0.5)  # perf attaches
            start = time.perf_counter()
            while time.perf_counter() - start < args.seconds and recorder.poll() is None:
                play()
            recorder.send_signal(signal.SIGINT)
            _, err = recorder.communicate(timeout=60)
            if not os.path.exists(data):
                return cli.fail(f"perf record failed: {(err.strip().splitlines() or ['no output'])[-1]}")
            report = subprocess.run(
                ["perf", "report", "-i", data, "--no-children", "--sort", "sym", "--stdio"],
                capture_output=True,
                text=True,
                check=False,
            ).stdout
        finally:
            map_path.unlink(missing_ok=True)
    table = shares(report)
    kernels = sum(v for k, v in table.items() if k.startswith(("microrts_env.", "bt_gp.")))
    print(f"{args.workload}: {args.seconds:g} s sampled; compiled kernels {kernels:.1f}% of the samples")
    for name, share in list(table.items())[: args.top]:
        print(f"{share:6.2f}%  {name}")
    return 0
