"""Interrupted runs (issue 12): Ctrl-C ends a GS synthesis within 2 s; a run killed in the scenario
stage leaves nothing a rerun would use, and the rerun gives the numbers of an uninterrupted run.

These run the installed ``gantry`` command in a subprocess (its own session, so the kill reaches
every process of the run) on real designs: the GS2 experiment for the interrupt, one LTI design
and four short scenarios for the kill.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from small_experiments import small_lti

ROOT = Path(__file__).resolve().parent.parent
GANTRY = [sys.executable, "-c", "from cli.main import main; main()"]

SMALL = small_lti("small", (10, 25, 50, 100), extra='tables: ["gamma", "4.3"]\n')


def _children(pid: int) -> list[int]:
    """Processes whose parent is ``pid`` (from /proc)."""
    kids = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                kids.append(int(entry))
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _default_sigint() -> None:
    """SIGINT as a terminal gives it to a program: a shell that started this test run in the background sets
    it to SIG_IGN, which every child inherits, and Ctrl-C would then never reach gantry."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(args: list[str], cwd: Path) -> subprocess.Popen:
    return subprocess.Popen(GANTRY + args, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            start_new_session=True, env={**os.environ, "MPLBACKEND": "Agg"},
                            preexec_fn=_default_sigint)


def _wait_for(cond, timeout: float, what: str) -> None:
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.02)


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc to find the worker process")
def test_sigint_during_gs_synthesis_exits_130_within_2_s(tmp_path):
    results = tmp_path / "results"
    proc = _start(["design", str(ROOT / "experiments" / "gs2.yaml"), "--results", str(results)], tmp_path)
    try:
        # the GS design runs in a worker process; give it time to be inside the LMI build/solve
        # (the GS2 design takes 10-90 s, so it is still running)
        _wait_for(lambda: any(_alive(k) for k in _children(proc.pid)), 60, "the design worker")
        workers = _children(proc.pid)
        time.sleep(4.0)
        assert proc.poll() is None, "the design finished before the interrupt"
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=30)
        elapsed = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    text = out.decode(errors="replace")
    assert proc.returncode == 130, text
    assert elapsed < 2.0, f"Ctrl-C took {elapsed:.2f} s"
    assert "interrupted" in text and "Traceback" not in text
    time.sleep(0.2)
    assert not [w for w in workers if _alive(w)], "a worker process survived the interrupt"
    # nothing a rerun would use: no stored GS2 design, no index
    designs = results / "cache" / "designs"
    assert not designs.exists() or not [p for p in designs.iterdir() if not p.name.startswith(".")]
    assert not (results / "gs2" / "designs" / "index.json").exists()


def _tables(path: Path) -> dict:
    return json.loads(path.read_text())["tables"]


def test_sigkill_in_scenario_stage_then_rerun_gives_the_uninterrupted_numbers(tmp_path):
    (tmp_path / "small.yaml").write_text(SMALL)
    # uninterrupted reference
    ref = subprocess.run(GANTRY + ["run", "small.yaml", "--results", "ref"], cwd=tmp_path, capture_output=True,
                         text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert ref.returncode == 0, ref.stdout + ref.stderr
    # killed in the middle of the scenario stage: after the first scenario is written, before the index
    scen = tmp_path / "killed" / "small" / "scenarios"
    proc = _start(["run", "small.yaml", "--results", "killed"], tmp_path)
    try:
        _wait_for(lambda: scen.is_dir() and any(p.suffix == ".json" for p in scen.iterdir()), 120,
                  "the first scenario")
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL
    assert not (scen / "index.json").exists(), "the index was written although the stage did not complete"
    assert not (tmp_path / "killed" / "small" / "tables.json").exists()
    done = {p.name for p in scen.iterdir() if p.suffix == ".json"}
    assert 1 <= len(done) < 4, done
    # a temporary left by a killed writer (pid no longer running) is cleaned by the rerun
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stray = scen / f".LTI-10mm-smooth-moving.json.gantry-tmp-{dead.pid}-k1ll"
    stray.write_text('{"partial": ')
    again = subprocess.run(GANTRY + ["run", "small.yaml", "--results", "killed"], cwd=tmp_path, capture_output=True,
                           text=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert again.returncode == 0, again.stdout + again.stderr
    assert "[cached]" in again.stdout            # the design finished before the kill and is reused
    assert not stray.exists()
    got, want = _tables(tmp_path / "killed" / "small" / "tables.json"), _tables(tmp_path / "ref" / "small" / "tables.json")
    assert got == want
    assert len(want["4.3"]) == 4 and all(r["joint_ms"] is not None for r in want["4.3"])


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc to find the worker process")
def test_worker_exits_when_its_parent_is_killed(tmp_path):
    # a SIGKILLed (or SIGTERMed) run runs no `finally`: its design workers must still end on their own
    # (found on a 2-core machine: killed runs' GS workers kept solving for an hour)
    from gantry.executor import PARENT_POLL_S

    code = "import time\nfrom gantry.executor import map_in_processes\nmap_in_processes(time.sleep, [120.0], processes=1)\n"
    parent = subprocess.Popen([sys.executable, "-c", code], cwd=tmp_path)
    try:
        _wait_for(lambda: any(_alive(k) for k in _children(parent.pid)), 60, "the worker")
        time.sleep(0.5)
        workers = [k for k in _children(parent.pid) if _alive(k)]
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait(timeout=10)
        t0 = time.monotonic()
        _wait_for(lambda: not [w for w in workers if _alive(w)], 10 * PARENT_POLL_S + 5, "the orphaned worker to exit")
        assert time.monotonic() - t0 < 4 * PARENT_POLL_S + 2.0
    finally:
        if parent.poll() is None:
            parent.kill()


def test_the_first_worker_starts_with_sigint_blocked(tmp_path):
    # issue 25: multiprocessing's first proc.start() starts the resource tracker and unblocks SIGINT after it,
    # so the first worker began its imports with SIGINT unblocked; the mask a spawned child starts with is the
    # one its target sees first (nothing changes it in between)
    (tmp_path / "maskprobe.py").write_text(
        "import signal\n\ndef report(c):\n    c.send(signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, []))\n")
    code = ("import multiprocessing as mp, maskprobe\n"
            "from gantry.executor import _start_without_sigint\n"
            "if __name__ == '__main__':\n"
            "    ctx = mp.get_context('spawn'); a, b = ctx.Pipe()   # a pipe: no semaphore starts the tracker early\n"
            "    p = ctx.Process(target=maskprobe.report, args=(b,)); _start_without_sigint(p)\n"
            "    print('BLOCKED', a.recv()); p.join()\n")
    (tmp_path / "probe_main.py").write_text(code)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), str(ROOT)]))
    out = subprocess.run([sys.executable, str(tmp_path / "probe_main.py")], env=env, capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "BLOCKED True" in out.stdout
