"""Smoke test of an installed wheel, run by .ci/run from a directory outside the checkout.

``python wheel_smoke.py CHECKOUT VERSION``: checks that the packages are imported from the installed distribution
(not from CHECKOUT), that they report VERSION and ship ``py.typed`` and their data files, loads a packaged map, then
plays an env episode, evaluates a tree with ``bt_gp.evaluate_tree``, writes a replay page and a packaged map's trace
with the trace CLI and runs ``python -m experiments reproduce --quick``. Any failure exits non-zero with a one-line
reason.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from importlib import resources
from pathlib import Path


def check(ok: bool, what: str) -> None:
    if not ok:
        raise SystemExit(f"wheel smoke test failed: {what}")


def run(*args: str, cwd: Path) -> str:
    done = subprocess.run([sys.executable, *args], cwd=cwd, capture_output=True, text=True, check=False)
    check(done.returncode == 0, f"{' '.join(args)} exited {done.returncode}: {done.stderr.strip()[-500:]}")
    return done.stdout


def main(checkout: str, version: str) -> None:
    import bt_gp
    import experiments
    import microrts_env

    root = Path(checkout).resolve()
    for module in (microrts_env, bt_gp, experiments):
        where = Path(module.__file__).resolve()
        check(root not in where.parents, f"{module.__name__} was imported from the checkout ({where})")
    check(
        microrts_env.__version__ == bt_gp.__version__ == version,
        f"versions {microrts_env.__version__} / {bt_gp.__version__}, expected {version}",
    )
    for package in ("microrts_env", "bt_gp"):
        check(resources.files(package).joinpath("py.typed").is_file(), f"{package}/py.typed is not installed")
    for name in ("quick.toml", "paper.toml", "paper_gp_only.toml"):
        check(resources.files("experiments").joinpath("configs", name).is_file(), f"configs/{name} missing")
    check(resources.files("experiments").joinpath("bench_workload.json").is_file(), "bench_workload.json missing")

    from microrts_env.engine.scenario import NAMED_SCENARIOS

    for name in ("default", *NAMED_SCENARIOS):
        microrts_env.Scenario.named(name)  # every shipped scenario file loads
    from microrts_env.maps import packaged_maps

    check(len(packaged_maps()) == 99, f"{len(packaged_maps())} packaged maps installed, expected 99")
    packaged = microrts_env.Scenario.load("maps/16x16/basesWorkers16x16.xml")  # from the package, not the cwd
    check(packaged.width == 16 and len(packaged.units) == 8, f"maps/16x16/basesWorkers16x16.xml loaded as {packaged}")
    env = microrts_env.parallel_env(opponent="rush", max_cycles=3000)
    observations, infos = env.reset(seed=42)
    while env.agents:
        actions = {a: 0 if observations[a]["action_mask"][0] else 1 for a in env.agents}
        observations, _, _, _, infos = env.step(actions)
    info = next(iter(infos.values()))
    game = (info["game_winner"], info["game_cycle"])
    check(game == (1, 314), f"env episode ended {game} (winner, cycle), expected a Blue win at 314")

    gp_only = bt_gp.Config(lam=0.0, rl=bt_gp.GateConfig(enabled=False))
    evaluation = bt_gp.evaluate_tree("Selector2(ACE, ACB)", gp_only, seed=0)
    check(evaluation.f_base == 25.0 and evaluation.wins == 1.0, f"evaluate_tree gave {evaluation}")

    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        out = run("-m", "experiments", "--version", cwd=work)
        check(out == f"microrts-bt-gp {version}\n", f"python -m experiments --version printed {out!r}")
        run("-m", "microrts_env.trace", "default", "--html", "page.html", cwd=work)
        check("window.replay" in (work / "page.html").read_text(), "the replay page lacks its script")
        trace = run("-m", "microrts_env.trace", "maps/8x8/basesWorkers8x8.xml", "--max-cycles", "5", cwd=work)
        header = json.loads(trace.splitlines()[0])
        check(header["scenario"]["map"] == "maps/8x8/basesWorkers8x8.xml", f"the map's trace header is {header}")
        run("-m", "experiments", "reproduce", "--quick", "--no-progress", "--out", "quick", cwd=work)
        check((work / "quick" / "report.md").is_file(), "reproduce --quick wrote no report.md")
    print(f"wheel smoke test passed: microrts-bt-gp {version} on Python {sys.version.split()[0]}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit("usage: python wheel_smoke.py CHECKOUT VERSION")
    main(sys.argv[1], sys.argv[2])
