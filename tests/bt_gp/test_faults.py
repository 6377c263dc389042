"""Fault injection: a worker killed mid-run (process pool, Ray, campaign), a job that kills its worker every time,
and a campaign with a failing run. Every surviving run must log exactly what an uninterrupted serial run logs.

Faults are injected from the test side only: evaluation functions replaced before the workers start (pool workers
are forked, so they inherit the replacement; Ray pickles a local function by value), and SIGKILL sent from a
watcher thread to a worker's pid.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import bt_gp.runs.backends
import experiments.runs
from bt_gp import Config
from bt_gp.evaluation.fitness import evaluate_job
from bt_gp.evaluation.seeds import derive_seed
from bt_gp.runs.backends import WorkerCrashError
from bt_gp.runs.evolution import run
from bt_gp.trees.nodes import parse
from experiments.runs import RunsFailed, RunSpec, finished, run_all
from tests.bt_gp.test_evolution import rows, small
from tests.helpers import start_command, start_long_campaign, wait_for_lines

forked = pytest.mark.skipif(
    multiprocessing.get_start_method() != "fork", reason="the injected faults reach pool workers by fork"
)


def _serial_rows(tmp_path: Path, config: Config, name: str = "serial") -> list[dict]:
    run(config.replace(backend="serial"), tmp_path / name)
    return rows(tmp_path / name)


def _kill_when_written(pidfile: Path, timeout: float = 120) -> threading.Thread:
    """A watcher thread that SIGKILLs the pid written to ``pidfile`` as soon as it appears."""

    def watch() -> None:
        deadline = time.time() + timeout
        while not pidfile.exists() and time.time() < deadline:
            time.sleep(0.01)
        os.kill(int(pidfile.read_text()), signal.SIGKILL)

    thread = threading.Thread(target=watch, daemon=True)
    thread.start()
    return thread


def _write_pid(pidfile: Path) -> None:
    tmp = pidfile.with_suffix(".tmp")
    tmp.write_text(str(os.getpid()))
    os.replace(tmp, pidfile)


def _square_or_die(x: int) -> int:
    if x == 5:
        os.kill(os.getpid(), signal.SIGKILL)
    if x == 7:
        raise ValueError("seven")
    return x * x


@forked
def test_worker_pool_charges_a_death_to_the_item_in_hand_and_keeps_the_rest():
    pool = bt_gp.runs.backends.WorkerPool(_square_or_die, workers=2, retries=1)
    try:
        out = pool.map(range(10), chunk=4, ahead=2)
        assert pool.map([2, 3]) == [4, 9]  # the pool goes on after a death
    finally:
        pool.close()
    assert out[:5] + out[8:] == [0, 1, 4, 9, 16, 64, 81] and out[6] == 36
    assert isinstance(out[5], WorkerCrashError) and str(out[5]) == "killed its worker 2 times (last: signal SIGKILL)"
    assert isinstance(out[7], ValueError) and "raise ValueError" in out[7].__notes__[0]  # the worker's traceback


# ---- process backend ------------------------------------------------------------------------------------------


def _worker_pids(parent: int) -> list[int]:
    """The pool workers of process ``parent``: its children running its own command line (forked)."""

    def cmdline(pid: int | str) -> bytes:
        return Path(f"/proc/{pid}/cmdline").read_bytes()

    out = []
    for d in Path("/proc").iterdir():
        try:
            if (
                d.name.isdigit()
                and int((d / "stat").read_text().rsplit(")", 1)[1].split()[1]) == parent
                and cmdline(d.name) == cmdline(parent)
            ):
                out.append(int(d.name))
        except (OSError, IndexError):
            continue
    return out


def test_cli_run_survives_a_killed_process_worker(tmp_path):
    """kill -9 one pool worker of ``evolve --backend process`` mid-run: exit 0, the serial run's log."""
    config = small(generations=30, population=16, checkpoint_every=5, env={"max_cycles": 3000})
    (tmp_path / "c.toml").write_text(config.to_toml())
    evolve = ["evolve", "--config", tmp_path / "c.toml", "--backend", "process", "--set", "workers=2"]
    pipes = {"stdout": subprocess.PIPE, "stderr": subprocess.PIPE, "text": True}
    proc = start_command("experiments", *evolve, "--out", tmp_path / "cut", "--no-progress", **pipes)
    log = tmp_path / "cut" / "generations.jsonl"
    wait_for_lines(log, lines=3)
    victims = _worker_pids(proc.pid)
    assert victims and proc.poll() is None
    os.kill(victims[0], signal.SIGKILL)
    killed_at = log.read_text().count("\n")
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert killed_at < 31  # the kill came mid-run
    assert rows(tmp_path / "cut") == _serial_rows(tmp_path, config)


_FAULT: dict = {}  # set by a test before the pool forks: which evaluation kills its worker, and how often


def _evaluate_or_die(job: tuple) -> dict:
    """``evaluate_job``, except that the evaluation seeded ``_FAULT["seed"]`` SIGKILLs its own worker (once, if
    ``_FAULT["once"]`` is a marker file to create, else every time)."""
    once = _FAULT.get("once")
    if job[2] == _FAULT["seed"] and not (once and once.exists()):
        if once:
            once.touch()
        os.kill(os.getpid(), signal.SIGKILL)
    return evaluate_job(job)


@forked
def test_process_worker_killed_on_a_job_is_replaced_and_the_job_replayed(tmp_path, monkeypatch):
    config = small(backend="process", workers=2, generations=4)
    monkeypatch.setattr(bt_gp.runs.backends, "evaluate_job", _evaluate_or_die)
    monkeypatch.setitem(_FAULT, "seed", derive_seed(config.seed, 2, 5))
    monkeypatch.setitem(_FAULT, "once", tmp_path / "killed")
    run(config, tmp_path / "cut")
    assert (tmp_path / "killed").exists()  # the worker did die in generation 2
    assert rows(tmp_path / "cut") == _serial_rows(tmp_path, config)


@forked
def test_a_job_that_always_kills_its_worker_stops_the_run_naming_tree_and_seed(tmp_path, monkeypatch):
    config = small(backend="process", workers=2, worker_retries=2, checkpoint_every=2)
    seed = derive_seed(config.seed, 2, 4)
    monkeypatch.setattr(bt_gp.runs.backends, "evaluate_job", _evaluate_or_die)
    monkeypatch.setitem(_FAULT, "seed", seed)
    with pytest.raises(WorkerCrashError) as e:
        run(config, tmp_path / "r")
    message = str(e.value)
    assert "\n" not in message and f"with seed {seed} (run seed {config.seed})" in message
    assert message.endswith("killed its worker 3 times (last: signal SIGKILL)")
    parse(message.removeprefix("evaluating ").split(" with seed")[0])  # a whole DEAP tree string
    assert json.loads((tmp_path / "r" / "checkpoint.json").read_text())["generation"] == 1  # the last finished
    assert [r["gen"] for r in rows(tmp_path / "r")] == [0, 1]
    monkeypatch.setattr(bt_gp.runs.backends, "evaluate_job", evaluate_job)  # the crash fixed: resume to the full run
    run(config, tmp_path / "r", resume=True)
    assert rows(tmp_path / "r") == _serial_rows(tmp_path, config)


CRASHING_CLI = """
import os, signal, sys
import bt_gp.runs.backends
from experiments.commands.evolve import main

evaluate_job, seed = bt_gp.runs.backends.evaluate_job, int(os.environ["CRASH_SEED"])

def crash(job):
    if job[2] == seed:
        os.kill(os.getpid(), signal.SIGKILL)
    return evaluate_job(job)

bt_gp.runs.backends.evaluate_job = crash
sys.exit(main(sys.argv[1:]))
"""


@forked
def test_cli_names_the_crashing_job_in_one_line_and_exits_1(tmp_path):
    config = small(worker_retries=1)
    (tmp_path / "c.toml").write_text(config.to_toml())
    seed = derive_seed(config.seed, 1, 3)
    r = subprocess.run(
        [
            sys.executable,
            "-c",
            CRASHING_CLI,
            "--config",
            str(tmp_path / "c.toml"),
            "--backend",
            "process",
            "--out",
            str(tmp_path / "r"),
            "--no-progress",
        ],
        capture_output=True,
        text=True,
        env=dict(os.environ, CRASH_SEED=str(seed)),
        timeout=300,
    )
    assert r.returncode == 1 and "Traceback" not in r.stderr
    line = r.stderr.strip()
    assert "\n" not in line and line.startswith("error: evaluating ") and f"with seed {seed} " in line
    assert "killed its worker 2 times (last: signal SIGKILL)" in line and f"--resume {tmp_path / 'r'}" in line
    assert json.loads((tmp_path / "r" / "checkpoint.json").read_text())["generation"] == 0


def test_worker_retries_is_validated():
    with pytest.raises(ValueError, match="worker_retries must be >= 0, got -1"):
        small(worker_retries=-1)
    assert small(worker_retries=0).same_run(small())  # how robustly a run is evaluated is not part of it


# ---- Ray -------------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def local_ray():
    ray = pytest.importorskip("ray")
    if not ray.is_initialized():
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


@pytest.mark.slow
def test_ray_run_survives_a_killed_ray_worker(tmp_path, monkeypatch, local_ray):
    """The Ray worker running one batch of generation 2 is SIGKILLed from outside; Ray retries the task."""
    config = small(backend="ray")
    pidfile, seed = tmp_path / "pid", derive_seed(config.seed, 2, 5)

    def stall_once(jobs):  # a local function: Ray sends it by value
        if any(job[2] == seed for job in jobs) and not pidfile.exists():
            pidfile.with_suffix(".tmp").write_text(str(os.getpid()))
            os.replace(pidfile.with_suffix(".tmp"), pidfile)
            time.sleep(120)  # until the watcher kills this worker
        return [evaluate_job(job) for job in jobs]

    monkeypatch.setattr(bt_gp.runs.backends, "evaluate_jobs", stall_once)
    watcher = _kill_when_written(pidfile)
    run(config, tmp_path / "cut")
    watcher.join()
    assert rows(tmp_path / "cut") == _serial_rows(tmp_path, config)


@pytest.mark.slow
def test_ray_job_that_always_kills_its_worker_is_named(tmp_path, monkeypatch, local_ray):
    config = small(backend="ray", worker_retries=1)
    seed = derive_seed(config.seed, 1, 6)

    def crash(jobs):
        if any(job[2] == seed for job in jobs):
            os.kill(os.getpid(), signal.SIGKILL)
        return [evaluate_job(job) for job in jobs]

    monkeypatch.setattr(bt_gp.runs.backends, "evaluate_jobs", crash)
    with pytest.raises(
        WorkerCrashError,
        match=rf"^evaluating \S.* with seed {seed} \(run seed 3\) killed its Ray "
        r"worker 3 times \(WorkerCrashedError\)$",
    ):
        run(config, tmp_path / "r")
    assert json.loads((tmp_path / "r" / "checkpoint.json").read_text())["generation"] == 0


# ---- campaigns -------------------------------------------------------------------------------------------------


def _specs(tmp_path: Path, names=("a", "b", "c"), **over) -> list[RunSpec]:
    return [RunSpec(n, small(seed=s, backend="process", **over), tmp_path / n) for s, n in enumerate(names, 1)]


_CAMPAIGN_FAULT: dict = {}


def _run_or_die(task: tuple[int, RunSpec]) -> None:
    """The campaign worker's run, except that run ``_CAMPAIGN_FAULT["name"]`` SIGKILLs its worker (every time, or
    once after its pid is written to ``_CAMPAIGN_FAULT["pidfile"]`` for a watcher to kill it)."""
    spec = task[1]
    pidfile = _CAMPAIGN_FAULT.get("pidfile")

    def stall_at_2(row: dict, total: int) -> None:
        if row["gen"] == 2:
            _write_pid(pidfile)
            time.sleep(120)  # until the watcher kills this worker

    if spec.name == _CAMPAIGN_FAULT["name"]:
        if pidfile is None:
            os.kill(os.getpid(), signal.SIGKILL)
        if not pidfile.exists():
            run(spec.config.replace(backend="serial"), spec.out, progress=stall_at_2)
    _real_run_in_worker(task)


_real_run_in_worker = experiments.runs._run_in_worker


@forked
def test_campaign_worker_killed_mid_run_is_replaced_and_the_run_resumed(tmp_path, monkeypatch):
    specs = _specs(tmp_path, generations=6, checkpoint_every=1)
    monkeypatch.setattr(experiments.runs, "_run_in_worker", _run_or_die)
    monkeypatch.setitem(_CAMPAIGN_FAULT, "name", "b")
    monkeypatch.setitem(_CAMPAIGN_FAULT, "pidfile", tmp_path / "pid")
    watcher = _kill_when_written(tmp_path / "pid")
    run_all(specs, progress=False, jobs=2)
    watcher.join()
    for spec in specs:
        assert finished(spec) and rows(spec.out) == _serial_rows(tmp_path, spec.config, f"serial_{spec.name}")


@forked
def test_campaign_finishes_the_other_runs_when_one_kills_its_worker_every_time(tmp_path, monkeypatch):
    specs = _specs(tmp_path, worker_retries=1)
    monkeypatch.setattr(experiments.runs, "_run_in_worker", _run_or_die)
    monkeypatch.setitem(_CAMPAIGN_FAULT, "name", "b")
    with pytest.raises(RunsFailed) as e:
        run_all(specs, progress=False, jobs=2)
    assert [s.name for s, _ in e.value.failures] == ["b"]
    assert "b (" in str(e.value) and "killed its worker 2 times (last: signal SIGKILL)" in str(e.value)
    assert "no checkpoint yet: the campaign starts it again" in str(e.value)  # b died before its generation 0
    assert finished(specs[0]) and finished(specs[2]) and not finished(specs[1])


def test_campaign_cli_with_a_failing_run_finishes_the_others_and_lists_it(tmp_path, run_command):
    base = tmp_path / "base.toml"
    base.write_text(small().to_toml())
    run(small(seed=2, lam=0.5), tmp_path / "rep" / "base_s2")  # seed 2's folder already holds another run
    replicate = ["replicate", "--config", base, "--seeds", "1..3", "--out", tmp_path / "rep", "--no-progress"]
    r = run_command("experiments", *replicate, timeout=300)
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert "1 run(s) failed:" in r.stderr and "base seed 2" in r.stderr and "differs from the given config" in r.stderr
    assert f"python -m experiments evolve --resume {tmp_path / 'rep' / 'base_s2'}" in r.stderr
    assert "re-run the same command to resume the failed runs" in r.stderr
    assert all((tmp_path / "rep" / f"base_s{s}" / "best.json").exists() for s in (1, 3))
    assert not (tmp_path / "rep" / "report.md").exists()


@pytest.mark.slow
def test_campaign_workers_stop_checkpointed_when_the_driver_is_killed(tmp_path):
    """kill -9 the campaign's driver: its workers end their runs at the next generation instead of running on."""
    proc, logs = start_long_campaign(tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    workers = _worker_pids(proc.pid)
    assert len(workers) == 2
    proc.kill()
    proc.wait()
    deadline = time.time() + 60
    while any(Path(f"/proc/{pid}").exists() for pid in workers) and time.time() < deadline:
        time.sleep(0.05)
    assert not any(Path(f"/proc/{pid}").exists() for pid in workers)
    for log in logs:
        logged = log.read_text().count("\n")
        assert logged < 2001 and json.loads((log.parent / "checkpoint.json").read_text())["generation"] == logged - 1


_STALLED_DRIVER = """
import sys
from pathlib import Path

import experiments.runs as runs
from bt_gp import Config

runs.PROGRESS_INTERVAL_S = 0.0  # a row every generation (the workers are forked: they see this)
runs._drain = lambda *args: None  # a driver that never reads its progress queue: the pipe fills
config = Config.from_toml("experiments/configs/quick.toml", ["generations=100000", "population=10", "elites=1"])
specs = [runs.RunSpec(f"q{s}", config.replace(seed=s), Path(sys.argv[1]) / f"q{s}") for s in (1, 2)]
runs.run_all(specs, progress=False, jobs=2)
"""


@pytest.mark.slow
def test_campaign_workers_blocked_on_a_full_progress_queue_stop_when_the_driver_is_killed(tmp_path):
    """A driver that stalls (its progress queue full, both workers blocked sending a row) and is then killed: the
    workers still stop, their runs checkpointed at their last logged generation."""
    proc = subprocess.Popen([sys.executable, "-c", _STALLED_DRIVER, str(tmp_path)], stderr=subprocess.DEVNULL)
    logs = [tmp_path / f"q{s}" / "generations.jsonl" for s in (1, 2)]

    def lines() -> list[int]:
        return [log.read_text().count("\n") if log.exists() else 0 for log in logs]

    deadline, seen = time.time() + 180, [-1, -1]
    while time.time() < deadline:  # until both logs stop growing: both workers are blocked on the full queue
        time.sleep(1.0)
        now = lines()
        if now == seen and min(now) > 0:
            break
        seen = now
    assert now == seen and min(now) > 0, f"the workers never blocked: {now} lines logged"
    workers = _worker_pids(proc.pid)
    assert len(workers) == 2
    proc.kill()
    proc.wait()
    try:
        deadline = time.time() + 30
        while any(Path(f"/proc/{pid}").exists() for pid in workers) and time.time() < deadline:
            time.sleep(0.05)
        assert not any(Path(f"/proc/{pid}").exists() for pid in workers)
    finally:
        for pid in workers:
            if Path(f"/proc/{pid}").exists():
                os.kill(pid, signal.SIGKILL)
    for log in logs:
        assert json.loads((log.parent / "checkpoint.json").read_text())["generation"] == log.read_text().count("\n") - 1


def test_a_campaign_worker_sends_progress_rows_sparingly_and_counts_every_generation(tmp_path, monkeypatch):
    """A worker sends at most one row per PROGRESS_INTERVAL_S (a full queue would block it past its driver's death)
    and always the last generation; the counts it sends add up to every generation logged."""
    sent = []

    class Queue:
        def put(self, item):
            sent.append(item)

    monkeypatch.setattr(experiments.runs, "PROGRESS_INTERVAL_S", 3600.0)  # nothing but the last generation
    monkeypatch.setattr(experiments.runs, "_EVENTS", Queue())
    config = Config.from_toml("experiments/configs/quick.toml", ["generations=30", "population=10", "elites=1"])
    experiments.runs._run_in_worker((5, RunSpec("q", config, tmp_path / "q")))
    assert [(i, row["gen"], total, n) for i, row, total, n in sent] == [(5, 30, 30, 31)]
    monkeypatch.setattr(experiments.runs, "PROGRESS_INTERVAL_S", 0.0)  # every generation
    sent.clear()
    experiments.runs._run_in_worker((2, RunSpec("q", config, tmp_path / "r")))
    assert [(row["gen"], n) for _, row, _, n in sent] == [(g, 1) for g in range(31)]


def test_a_crash_message_names_the_job_of_a_lamarckian_run_too():
    """Lamarckian jobs carry a fourth element (the start Q-table); the message still names tree and seeds."""
    from bt_gp.runs.backends import _job_text

    config = Config(seed=4)
    assert _job_text(([0], config, 9)) == "ACE with seed 9 (run seed 4)"
    assert _job_text(("Selector2(ACE, ACB)", config, 9, (0.0,) * 504)) == "Selector2(ACE, ACB) with seed 9 (run seed 4)"
