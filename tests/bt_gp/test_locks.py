"""One writer per folder, with real processes: two ``evolve`` into one run directory, a campaign, a report and a
campaign worker meeting a folder another process writes, ``kill -9`` then ``--resume``, a lock left by a machine
that went down, and a report killed halfway (or failing while it writes) leaving the previous report intact."""

from __future__ import annotations

import contextlib
import json
import logging
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bt_gp import Config
from bt_gp.runs import rundir
from bt_gp.runs.dirlock import LOCK_FILE, DirLock, DirLockedError, Holder, holder_of
from bt_gp.runs.evolution import run

QUICK = "experiments/configs/quick.toml"
HOLD = """
import sys
from bt_gp.runs.dirlock import DirLock
with DirLock(sys.argv[1]):
    print("locked", flush=True)
    sys.stdin.readline()
"""


@contextlib.contextmanager
def held_by_another_process(folder: Path):
    """A process that holds ``folder``'s lock until the block ends (then releases it); yields its pid."""
    p = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(folder)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    try:
        assert p.stdout.readline().strip() == "locked"
        yield p.pid
    finally:
        p.communicate("\n", timeout=60)


def _wait_for_rows(folder: Path, n: int, proc: subprocess.Popen, timeout: float = 300) -> None:
    log = folder / rundir.ROWS
    deadline = time.time() + timeout
    while not (log.exists() and log.read_text().count("\n") >= n):
        assert proc.poll() is None and time.time() < deadline, "the run ended or stalled before it was caught"
        time.sleep(0.05)


def _rows(folder: Path) -> list[dict]:
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rundir.read_rows(folder)]


def _the_one_line(stderr: str) -> str:
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


def _evolve(*args: str, **kw) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "experiments", "evolve", *args, "--no-progress"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kw,
    )


def test_two_evolve_commands_started_together_one_writes_the_other_exits_2_naming_it(tmp_path):
    out = tmp_path / "run"
    long = [
        "--config",
        QUICK,
        "--set",
        "generations=5000",
        "--set",
        "population=10",
        "--set",
        "elites=1",
        "--backend",
        "serial",
        "--out",
        str(out),
    ]
    procs = {seed: _evolve(*long, "--seed", str(seed), start_new_session=True) for seed in (1, 2)}
    deadline = time.time() + 300
    while all(p.poll() is None for p in procs.values()):
        assert time.time() < deadline
        time.sleep(0.05)
    loser_seed = next(s for s, p in procs.items() if p.poll() is not None)
    winner_seed, winner = 3 - loser_seed, procs[3 - loser_seed]
    _, err = procs[loser_seed].communicate()
    line = _the_one_line(err)
    assert procs[loser_seed].returncode == 2
    assert line.startswith(
        f"error: run directory {out} is being written by pid {winner.pid} on host {socket.gethostname()} since "
    )
    assert f"--seed {winner_seed}" in line and line.endswith("; wait for it to end, or write elsewhere")
    _wait_for_rows(out, 3, winner)
    os.killpg(winner.pid, signal.SIGINT)  # Ctrl-C: the winner checkpoints and stops
    _, err = winner.communicate(timeout=120)
    assert winner.returncode == 130, err
    # the folder holds the winner's run alone, whole, and resumable
    assert rundir.read_config(out).seed == winner_seed
    rows = rundir.read_rows(out)
    assert [r["gen"] for r in rows] == list(range(len(rows))) and len(rows) >= 3
    assert rundir.read_checkpoint(out)["generation"] == rows[-1]["gen"]
    assert not (out / LOCK_FILE).exists()


def test_kill_9_then_resume_takes_the_stale_lock_over_and_finishes_the_same_run(tmp_path):
    cfg = Config.from_toml(
        QUICK,
        [
            "generations=40",
            "population=12",
            "elites=2",
            "checkpoint_every=1",
            "seed=5",
            'backend="process"',
            "workers=2",
        ],
    )
    (tmp_path / "c.toml").write_text(cfg.to_toml())
    out = tmp_path / "run"
    victim = _evolve("--config", str(tmp_path / "c.toml"), "--out", str(out))
    _wait_for_rows(out, 3, victim)
    victim.kill()  # SIGKILL the driver alone; its evaluation workers notice and end on their own
    victim.wait()
    assert (out / LOCK_FILE).exists() and Holder.parse((out / LOCK_FILE).read_text()).pid == victim.pid
    r = subprocess.run(
        [sys.executable, "-m", "experiments", "evolve", "--resume", str(out), "--no-progress"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    assert _the_one_line(r.stderr).startswith(
        f"warning: taking over the lock of run directory {out}: its holder, "
        f"pid {victim.pid} on host {socket.gethostname()} since "
    )
    assert r.stderr.strip().endswith(", is gone")
    run(cfg.replace(backend="serial"), tmp_path / "reference")
    assert _rows(out) == _rows(tmp_path / "reference")
    assert not (out / LOCK_FILE).exists()


def test_a_lock_left_by_a_machine_that_went_down_is_taken_over_with_a_warning(tmp_path, caplog):
    out = tmp_path / "run"
    out.mkdir()
    (out / LOCK_FILE).write_text(Holder(4242, "node-that-rebooted", 1.7e9, "python -m experiments evolve").to_json())
    cfg = Config.from_dict({"population": 4, "generations": 1, "elites": 1, "backend": "serial"})
    with caplog.at_level(logging.WARNING, logger="bt_gp.runs.dirlock"):
        run(cfg, out)
    [message] = [r.getMessage() for r in caplog.records if r.name == "bt_gp.runs.dirlock"]
    assert message.startswith(
        f"taking over the lock of run directory {out}: its holder, pid 4242 on host node-that-rebooted since "
    )
    assert message.endswith("(python -m experiments evolve), is gone")
    assert len(rundir.read_rows(out)) == 2 and not (out / LOCK_FILE).exists()


def test_a_lock_is_reentrant_in_its_process_and_not_inherited_by_forked_children(tmp_path):
    with DirLock(tmp_path, "f") as outer:
        with DirLock(tmp_path, "f"):
            pass
        assert (tmp_path / LOCK_FILE).exists()  # still held by the outer block
        assert holder_of(tmp_path) is None  # our own lock does not count as another writer
        pid = os.fork()
        if pid == 0:  # the child: it neither holds nor can take the parent's lock
            try:
                DirLock(tmp_path).acquire()
                os._exit(1)
            except DirLockedError as e:
                os._exit(0 if f"pid {os.getppid()}" in str(e) else 3)
        assert os.waitpid(pid, 0)[1] == 0
        assert outer.folder == tmp_path
    assert not (tmp_path / LOCK_FILE).exists()


def test_a_campaign_refuses_a_folder_another_process_writes_and_its_workers_lock_their_runs(tmp_path, run_command):
    base = tmp_path / "base.toml"
    base.write_text(Config.from_dict({"population": 4, "generations": 1, "elites": 1}).to_toml())
    replicate = ["replicate", "--config", base, "--seeds", "1..3", "--jobs", "2", "--no-progress"]
    replicate += ["--test-episodes", "2", "--behaviour-episodes", "2"]
    with held_by_another_process(tmp_path / "rep") as pid:
        r = run_command("experiments", *replicate, "--out", tmp_path / "rep", timeout=300)
        assert r.returncode == 2
        assert _the_one_line(r.stderr).startswith(
            f"error: campaign folder {tmp_path / 'rep'} is being written by pid {pid} on host "
        )
    assert [p.name for p in (tmp_path / "rep").iterdir()] == []  # untouched (the holder's lock file went with it)
    with held_by_another_process(tmp_path / "rep2" / "base_s2") as pid:  # one run of the campaign is taken
        r = run_command("experiments", *replicate, "--out", tmp_path / "rep2", timeout=300)
    assert r.returncode == 1 and "1 run(s) failed:" in r.stderr and "Traceback" not in r.stderr
    assert f"base seed 2 ({tmp_path / 'rep2' / 'base_s2'}): DirLockedError: run directory" in r.stderr
    assert f"is being written by pid {pid}" in r.stderr
    assert all((tmp_path / "rep2" / f"base_s{s}" / "best.json").exists() for s in (1, 3))
    assert not (tmp_path / "rep2" / "base_s2" / "config.toml").exists()


def _fake_campaign(folder: Path, seeds=(1, 2, 3)) -> None:
    from tests.experiments.test_experiments import _fake_run

    for s in seeds:
        _fake_run(folder / f"gp_only_s{s}", 0.0, False, s, [10.0 + s] * 30)
        _fake_run(folder / f"gp_rl_s{s}", 0.3, True, s, [12.0 + s] * 30)


REPORT_FILES = (
    "heldout.json",
    "behaviour.json",
    "transfer.json",
    "table4.md",
    "stats.json",
    "fig2_best.png",
    "fig5_heldout_f_base.png",
    "fig3_mean.png",
    "fig4_rl.png",
    "report.md",
)


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}


def test_a_report_refuses_a_run_or_an_output_folder_another_process_writes(tmp_path):
    from experiments.commands.report import write_report

    _fake_campaign(tmp_path / "c", seeds=(1,))
    with (
        held_by_another_process(tmp_path / "c" / "gp_rl_s1") as pid,
        pytest.raises(
            rundir.RunDirError,
            match=rf"gp_rl_s1 is being written by pid {pid} on host .*; report "
            "it once that run has ended$",
        ),
    ):
        write_report([tmp_path / "c"], test_episodes=2, curve_points=1, behaviour_episodes=1, transfer_episodes=2)
    with (
        held_by_another_process(tmp_path / "out") as pid,
        pytest.raises(DirLockedError, match=rf"^report folder {tmp_path / 'out'} is being written by pid {pid}"),
    ):
        write_report(
            [tmp_path / "c"],
            tmp_path / "out",
            test_episodes=2,
            curve_points=1,
            behaviour_episodes=1,
            transfer_episodes=2,
        )
    assert not any(p.name in REPORT_FILES for p in tmp_path.glob("**/*"))


def test_a_report_failing_while_it_writes_leaves_the_previous_report_intact(tmp_path, monkeypatch):
    from experiments.commands.report import write_report

    _fake_campaign(tmp_path)
    kw = {"curve_points": 3, "behaviour_episodes": 1, "transfer_episodes": 2}
    write_report([tmp_path], test_episodes=2, **kw)
    before = _snapshot(tmp_path)
    assert set(REPORT_FILES) <= set(before)
    real_fsync, calls = os.fsync, []

    def full_disk(fd: int) -> None:  # the fourth staged file cannot be written
        calls.append(fd)
        if len(calls) == 4:
            raise OSError(28, "No space left on device")
        real_fsync(fd)

    monkeypatch.setattr(rundir.os, "fsync", full_disk)
    with pytest.raises(OSError, match="No space left"):
        write_report([tmp_path], test_episodes=3, **kw)  # other numbers than the report on disk
    assert _snapshot(tmp_path) == before  # every previous file as it was, no temporary file left
    monkeypatch.undo()
    write_report([tmp_path], test_episodes=3, **kw)
    after = _snapshot(tmp_path)
    assert set(after) == set(before) and after["heldout.json"] != before["heldout.json"]


def test_a_report_killed_halfway_leaves_the_previous_report_intact(tmp_path):
    _fake_campaign(tmp_path, seeds=(1, 2))
    cmd = [
        sys.executable,
        "-m",
        "experiments",
        "report",
        str(tmp_path),
        "--behaviour-episodes",
        "1",
        "--transfer-episodes",
        "2",
    ]
    r = subprocess.run(
        cmd + ["--test-episodes", "2", "--curve-points", "1"], capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stderr
    before = _snapshot(tmp_path)
    p = subprocess.Popen(
        cmd + ["--test-episodes", "400", "--curve-points", "20"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    deadline = time.time() + 300
    while not (tmp_path / LOCK_FILE).exists():  # it has loaded the runs and started computing
        assert p.poll() is None and time.time() < deadline
        time.sleep(0.02)
    time.sleep(1.0)
    os.killpg(p.pid, signal.SIGKILL)  # the report and its scoring workers
    p.wait()
    after = _snapshot(tmp_path)
    assert after.pop(LOCK_FILE) and after == before
    r = subprocess.run(
        cmd + ["--test-episodes", "3", "--curve-points", "1"], capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0 and f"pid {p.pid}" in r.stderr and "is gone" in r.stderr, r.stderr
    assert _snapshot(tmp_path)["heldout.json"] != before["heldout.json"]
    assert json.loads((tmp_path / "heldout.json").read_text())[0]["episodes"] == 3


def test_ray_backend_run_holds_its_lock_and_is_resumed_after_kill_9(tmp_path):
    """A long Ray run: a second writer is refused while it lives; killed with -9 (the driver and its local Ray), it
    is resumed (serially, which changes no result) and continues exactly as an uninterrupted run would have."""
    pytest.importorskip("ray")
    out = tmp_path / "run"
    cfg = Config.from_toml(
        QUICK, ["generations=100000", "population=12", "elites=2", "checkpoint_every=10", "seed=7", 'backend="ray"']
    )
    (tmp_path / "c.toml").write_text(cfg.to_toml())
    victim = _evolve("--config", str(tmp_path / "c.toml"), "--out", str(out), start_new_session=True)
    _wait_for_rows(out, 12, victim, timeout=600)  # a checkpoint (generation 10) is written
    second = subprocess.run(
        [sys.executable, "-m", "experiments", "evolve", "--resume", str(out), "--no-progress"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert second.returncode == 2 and f"is being written by pid {victim.pid}" in _the_one_line(second.stderr)
    os.killpg(victim.pid, signal.SIGKILL)  # the driver and the local Ray it started
    victim.wait()
    resumed = subprocess.Popen(
        [sys.executable, "-m", "experiments", "evolve", "--resume", str(out), "--backend", "serial", "--no-progress"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    logged = len(rundir.read_rows(out))
    _wait_for_rows(out, logged + 20, resumed)
    os.killpg(resumed.pid, signal.SIGINT)
    _, err = resumed.communicate(timeout=120)
    assert resumed.returncode == 130 and f"pid {victim.pid}" in err and "is gone" in err, err
    rows = _rows(out)
    run(cfg.replace(generations=len(rows) - 1, backend="serial"), tmp_path / "reference")  # the same generations
    assert rows == _rows(tmp_path / "reference")
