"""Faults end cleanly (issue 11, items 5 and 6): Ctrl-C and SIGTERM stop a long run within
half a second of CPU with one line, exit 130 / 143 and no partial file; a temporary file a killed
write left behind is removed by the next write to the same target; a failed run exits 3."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest import CONFIGS
from typer.testing import CliRunner

import rcsim
from rcsim.cli import app
from rcsim.io.store import atomic_write

# A long run: CVODES held to 4 us steps on the 10 s AVSC run (2.5 million steps, 1,250 an output
# interval), far longer than the 2 s of CPU at which the tests signal it: about 7 s of CPU on a
# fast machine (before solver.max_step_s was applied in seconds its 1 us took 2.9 s there, and
# the signal came 0.9 s before the end)
LONG = (CONFIGS / "fc1_avsc.yaml").read_text() + "solver: {method: cvodes, max_step_s: 4.0e-6}\n"


# The child starts as a shell's foreground command does, with Python's own SIGINT handler and
# neither signal blocked, whatever this process has: a child inherits an ignored or blocked
# signal, and under the full suite this test's child once behaved as if it had inherited SIGINT
# ignored (what ignored it in the worker was not found; such a run now ignores Ctrl-C, as
# test_an_ignored_sigint_stays_ignored_inside_a_run checks).
AS_FROM_A_SHELL = ("import signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
                   "signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM}); "
                   "from rcsim.cli import main; main()")


def _start(tmp_path: Path) -> tuple[subprocess.Popen, Path]:
    cfg, out = tmp_path / "long.yaml", tmp_path / "long.h5"
    cfg.write_text(LONG)
    cmd = [sys.executable, "-P", "-c", AS_FROM_A_SHELL, "run", str(cfg), "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return proc, out


def _cpu_s(pid: int) -> float:
    """CPU time (user + system) a live process has used so far."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _wait_for_cpu(pid: int, seconds: float, proc: subprocess.Popen | None = None) -> None:
    """Until ``pid`` has used ``seconds`` of CPU (a process doing what it was started for: its
    imports and cache loads take less), checked every 0.1 s. No wall-clock deadline: a loaded
    machine only makes this take longer; an ended process fails the test."""
    while _cpu_s(pid) < seconds:
        if proc is not None and proc.poll() is not None:
            pytest.fail(f"the process ended early: {proc.stderr.read() if proc.stderr else ''}")
        time.sleep(0.1)


@pytest.mark.parametrize("sig,code,word", [(signal.SIGINT, 130, "interrupted"),
                                           (signal.SIGTERM, 143, "terminated")])
def test_a_signal_stops_a_long_run_quickly_and_writes_nothing(tmp_path, sig, code, word):
    """The run would take 7 s of CPU or more (LONG); after the signal at 2 s it may use at most
    0.5 s more (CPU time, so a loaded machine does not fail it). The child's whole-life usage comes from
    ``os.wait4`` on its own pid: ``RUSAGE_CHILDREN`` would also count any earlier test's child
    that happens to be reaped meanwhile (it once did: 0.79 s under the full suite, 0.11 s alone)."""
    proc, out = _start(tmp_path)
    _wait_for_cpu(proc.pid, 2.0, proc)
    at_signal = _cpu_s(proc.pid)
    proc.send_signal(sig)
    err = proc.stderr.read()  # until the child exits (it writes one line)
    proc.stdout.read()
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    used = usage.ru_utime + usage.ru_stime  # the child's whole life
    assert used - at_signal < 0.5, f"{used - at_signal:.2f} s of CPU after the signal"
    assert proc.returncode == code, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"{word}:") and "Traceback" not in err
    assert not out.exists()
    assert not list(tmp_path.glob(".long.h5.*.tmp"))


@pytest.fixture
def sigint_ignored():
    """SIGINT ignored for the test, as a pool worker or a job a shell started in the background
    has it (and as a child inherits it); the previous handler restored after."""
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    yield
    signal.signal(signal.SIGINT, previous)


def test_an_ignored_sigint_stays_ignored_inside_a_run(sigint_ignored, tmp_path):
    """rcsim takes over SIGINT and SIGTERM while CasADi runs (so that they end the call);
    an ignored SIGINT it must leave alone. Before, it took it over, abandoned the integration on
    it and then ran the ignored handler: the run ended as 'failed' by CV_RHSFUNC_FAIL and its
    file was written (seen: exit 3 under the full suite, whose child had inherited SIG_IGN)."""
    import threading

    from rcsim.base.buffers import signals_through_casadi

    with signals_through_casadi():
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        assert signal.getsignal(signal.SIGTERM) is not signal.SIG_IGN  # taken over
    cfg = tmp_path / "slow.yaml"  # 200,000 CVODES steps of 10 us: 0.5 s on a fast machine; signal at 0.1 s
    cfg.write_text((CONFIGS / "fc1_avsc.yaml").read_text().replace("duration_s: 10.0", "duration_s: 2.0")
                   + "solver: {method: cvodes, max_step_s: 1.0e-5}\n")
    case = rcsim.load_case(cfg)
    sent: list[float] = []

    def send() -> None:
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.1, send)
    timer.start()
    result = rcsim.simulate(case)
    ended = time.monotonic()
    timer.join()
    assert sent and sent[0] < ended, "the signal came after the run: the test proves nothing"
    assert result.status.value == "completed", result.status_detail


def test_a_killed_writers_temporary_file_is_removed_by_the_next_write(tmp_path):
    target = tmp_path / "r.h5"
    dead = subprocess.Popen([sys.executable, "-P", "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".r.h5.{dead.pid}.abcd1234.tmp"
    stale.write_bytes(b"x" * 1000)
    mine = tmp_path / f".r.h5.{os.getpid()}.abcd1234.tmp"  # a live writer's: kept
    mine.write_bytes(b"y")
    atomic_write(target, lambda p: p.write_bytes(b"data"))
    assert target.read_bytes() == b"data"
    assert not stale.exists() and mine.exists()


def test_a_failed_run_exits_3(tmp_path):
    cfg = tmp_path / "fails.yaml"
    cfg.write_text((CONFIGS / "fc1_avsc.yaml").read_text().replace("duration_s: 10.0", "duration_s: 1.0")
                   + "solver: {method: cvodes, max_steps: 5}\n")
    r = CliRunner().invoke(app, ["run", str(cfg), "--out", str(tmp_path / "f.h5")])
    assert r.exit_code == 3, r.output
    assert "failed" in r.output and (tmp_path / "f.h5").exists()  # the failed run's data is kept


def test_a_run_that_left_the_region_exits_0(tmp_path):
    cfg = tmp_path / "pullup.yaml"
    cfg.write_text("flight_condition: fc1\nduration_s: 10.0\n"
                   "controller: {law: open_loop, delta_e_deg: -10.0}\n")
    r = CliRunner().invoke(app, ["run", str(cfg), "--out", str(tmp_path / "p.h5")])
    assert r.exit_code == 0, r.output
    assert "left_region" in r.output


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


def test_sweep_workers_exit_when_their_parent_is_killed(tmp_path):
    """SIGKILL runs no cleanup in the parent: the workers must notice on their own. Slow (about
    4 s): the sweep process and its two workers start, and each worker integrates for 0.5 s of
    CPU before the kill (a worker that is working, not one still starting)."""
    cfg = tmp_path / "long.yaml"
    cfg.write_text(LONG)
    cmd = [sys.executable, "-P", "-c", "from rcsim.cli import main; main()", "sweep", "gamma", str(cfg),
           "--gamma1", "0.5,0.6,0.7,0.8", "-j", "2", "--out", str(tmp_path / "s.h5")]
    parent = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    workers: list[int] = []
    while len(workers) < 2:  # the pool starts; then each worker integrates (uses CPU)
        assert parent.poll() is None, "the sweep ended before its pool started"
        time.sleep(0.1)
        workers = _children(parent.pid)
    for w in workers:  # a forked worker's start-up takes milliseconds of CPU: past 0.5 s it is integrating
        _wait_for_cpu(w, 0.5)
    parent.kill()
    parent.wait()
    # A worker's parent-death signal (prctl) is delivered at once; allow its SIGTERM handling
    # up to 5 s (a generous bound: the test fails only if a worker is still alive then).
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline and any(Path(f"/proc/{w}").exists() for w in workers):
        time.sleep(0.1)
    alive = [w for w in workers if Path(f"/proc/{w}").exists()
             and (Path(f"/proc/{w}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z")]
    assert alive == []
