"""Issue 11 (items 3, 4, 6, 7, 9, 10, 11, 13): bad input of every kind ends in one line and
exit 2 before any work; outputs are checked before the work and locked while written; exit
codes of sweeps and campaigns; sizes of plans and of runs; provenance; self-describing HDF5."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
from conftest import CONFIGS, write_yaml
from typer.testing import CliRunner

import rcsim
from rcsim.cli import app
from rcsim.experiments.executors import LocalExecutor
from rcsim.io.store import check_writable, read_result

# New in this change (imported where used, so that each test fails on its own before it):
# rcsim.io.lock (lock_path, output_lock), rcsim.io.store.git_state and source_checkout.


def lock_path(out):
    from rcsim.io.lock import lock_path

    return lock_path(out)


def output_lock(out):
    from rcsim.io.lock import output_lock

    return output_lock(out)


def source_checkout(pkg):
    from rcsim.io.store import source_checkout

    return source_checkout(pkg)


def _git_state():
    from rcsim.io.store import git_state

    return git_state

runner = CliRunner()
RCSIM = [sys.executable, "-P", "-c", "from rcsim.cli import main; main()"]
AVSC = (CONFIGS / "fc1_avsc.yaml").read_text()


def _run(*args):
    return runner.invoke(app, [str(a) for a in args])


def _one_line(r, *parts: str) -> str:
    """Exit 2, one line on stderr starting ``error:``, holding every part, no traceback."""
    assert r.exit_code == 2, (r.output, r.exception)
    line = r.output.strip()
    assert len(line.splitlines()) == 1 and line.startswith("error: "), r.output
    assert "Traceback" not in r.output
    for part in parts:
        assert part in line, line
    return line


def _listing(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


@pytest.fixture
def short(tmp_path) -> Path:
    return write_yaml(tmp_path / "short.yaml", AVSC.replace("duration_s: 10.0", "duration_s: 0.2"))


# ------------------------------------------------------------------ item 3: sizes, arguments


@pytest.mark.parametrize("duration, dt, needed", [("1.0e9", None, "200000000001"),
                                                  ("1.0", "1.0e-9", "1000000001")])
@pytest.mark.parametrize("command", ["run", "validate"])
def test_too_many_output_samples_is_a_config_error_before_anything_is_allocated(
        tmp_path, command, duration, dt, needed):
    """On main: numpy's ArrayMemoryError (a traceback) when the sample times are allocated."""
    text = AVSC.replace("duration_s: 10.0", f"duration_s: {duration}")
    if dt:
        text += f"solver:\n  output_dt_s: {dt}\n"
    cfg = write_yaml(tmp_path / "big.yaml", text)
    args = ["run", cfg, "--out", tmp_path / "o.h5"] if command == "run" else ["validate", cfg]
    _one_line(_run(*args), f"{cfg}: solver.output_dt_s:", f"would need {needed} output samples",
              "limit of 10000000")
    assert _listing(tmp_path) == ["big.yaml"]


def test_a_long_run_of_a_wide_state_is_refused_by_the_memory_limit(tmp_path):
    """9.8 million samples of the adaptive law's 61-entry state (~10 GiB) are under the sample
    limit but over the memory limit: one line naming solver.output_dt_s."""
    cfg = write_yaml(tmp_path / "long.yaml", (CONFIGS / "fc1_adaptive.yaml").read_text().replace(
        "duration_s: 10.0", "duration_s: 49000.0"))
    _one_line(_run("validate", cfg), f"{cfg}: solver.output_dt_s:", "GiB, more than the limit")


@pytest.mark.parametrize("command", ["sweep", "campaign"])
@pytest.mark.parametrize("address", ["notanaddress", "tcp://host", "tcp://host:port"])
def test_a_malformed_scheduler_address_is_one_line(short, tmp_path, command, address):
    """On main: distributed's ValueError ("missing port number") as a traceback."""
    camp = write_yaml(tmp_path / "camp.yaml", f"seed: 1\ndraws: 2\ncontrollers: {{a: {short}}}\n")
    args = (["sweep", "gamma", short, "--gamma1", "1", "--out", tmp_path / "s.h5"] if command == "sweep"
            else ["campaign", camp, "--out", tmp_path / "c"])
    _one_line(_run(*args, "--executor", "dask", "--scheduler", address), "--scheduler: malformed address")
    assert not (tmp_path / "s.h5").exists() and not (tmp_path / "c").exists()


def test_a_huge_list_of_elevator_settings_is_one_line(tmp_path):
    """On main ``0:1:lin:10000000000`` allocated 75 GiB (ArrayMemoryError, a traceback)."""
    _one_line(_run("rolls", "fc1", "--delta-e-deg", "0:1:lin:10000000000", "--out", tmp_path / "r.h5"),
              "--delta-e-deg: 10000000000 values, more than the limit of 1000")


def test_reproduce_check_refuses_a_bad_expected_file_before_the_runs(tmp_path, monkeypatch):
    """On main a malformed expected-values file was found after the 13 cases had run and
    their files had been written."""
    import rcsim.experiments.reproduce as rp

    monkeypatch.setattr(rp, "run_cases", _must_not_run)
    bad = tmp_path / "expected.json"
    bad.write_text("not json")
    out = tmp_path / "rep"
    _one_line(_run("reproduce", "--check", "--expected", bad, "--out", out), f"{bad}: malformed JSON")
    bad.write_text("[1, 2]")
    _one_line(_run("reproduce", "--check", "--expected", bad, "--out", out), f"{bad}: cases:")
    assert not out.exists()


def test_reproduce_refuses_any_file_it_would_overwrite_before_the_runs(tmp_path, monkeypatch):
    """Without --force a reproduction only checked for report.json: a figure or a run file of
    the user's in --out was replaced (exit 0). Now every file it writes is checked first."""
    import rcsim.experiments.reproduce as rp

    monkeypatch.setattr(rp, "compile_ahead", _must_not_run)
    monkeypatch.setattr(rp, "simulate", _must_not_run)
    out = tmp_path / "paper"
    for name, what in (("fig2.png", b"my own figure"), ("results/fig2.h5", b"my run")):
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        (out / name).write_bytes(what)
        _one_line(_run("reproduce", "--out", out), f"{out / name}: exists; pass --force to overwrite")
        assert (out / name).read_bytes() == what
        (out / name).unlink()
    assert sorted(p.name for p in out.rglob("*")) == ["results"]


# ---------------------------------------------------- item 4: outputs checked before the work
# ---------------------------------------------------- item 4: outputs checked before the work


def _must_not_run(*args, **kwargs):
    raise AssertionError("the work started before the output was checked")


@pytest.fixture
def no_work(monkeypatch):
    """Every command's work fails the test: the output must be refused before it starts."""
    import importlib

    import rcsim.analysis.rolls
    import rcsim.experiments.reproduce
    import rcsim.experiments.sweeps.engine as engine

    monkeypatch.setattr(importlib.import_module("rcsim.sim.simulate"), "simulate", _must_not_run)
    monkeypatch.setattr(engine, "warm_up", _must_not_run)
    monkeypatch.setattr(engine, "run_chunk", _must_not_run)
    monkeypatch.setattr(rcsim.experiments.reproduce, "run_cases", _must_not_run)
    monkeypatch.setattr(rcsim.analysis.rolls, "roll_diagrams", _must_not_run)


FILE_OUTPUTS = ["run", "sweep", "rolls"]
DIR_OUTPUTS = ["campaign", "plot", "reproduce"]


def _command(kind: str, out: Path, short: Path, tmp_path: Path) -> list:
    camp = write_yaml(tmp_path / "camp.yaml", f"seed: 1\ndraws: 2\ncontrollers: {{a: {short}}}\n")
    stored = tmp_path / "stored.h5"
    if not stored.exists():
        rcsim.write_result(rcsim.run(rcsim.load_config(short).with_updates({"duration_s": 0.05})), stored)
    return {"run": ["run", short, "--out", out],
            "sweep": ["sweep", "gamma", short, "--gamma1", "1,2", "--out", out],
            "rolls": ["rolls", "fc1", "--delta-e-deg", "-3", "--out", out],
            "campaign": ["campaign", camp, "--out", out],
            "plot": ["plot", stored, "--out", out],
            "reproduce": ["reproduce", "--out", out]}[kind]


def _unwritable(tmp_path: Path) -> Path:
    """A directory this process cannot create files in: /proc refuses even root."""
    return Path("/proc")


@pytest.mark.parametrize("kind", FILE_OUTPUTS + DIR_OUTPUTS)
@pytest.mark.parametrize("where", ["under_a_file", "unwritable", "missing_unwritable"])
def test_an_output_that_cannot_be_written_is_refused_before_the_work(short, tmp_path, no_work, kind, where):
    """On main these failed after the run (or the sweep, the campaign, the reproduction) with
    a traceback (FileExistsError, NotADirectoryError, PermissionError), losing the work."""
    (tmp_path / "file.txt").write_text("a regular file")
    name = "x.h5" if kind in FILE_OUTPUTS else "outdir"
    out = {"under_a_file": tmp_path / "file.txt" / name, "unwritable": _unwritable(tmp_path) / name,
           "missing_unwritable": _unwritable(tmp_path) / "rcsim-missing" / name}[where]
    args = _command(kind, out, short, tmp_path)
    before = _listing(tmp_path)
    reason = "file.txt is a file, not a directory" if where == "under_a_file" else "is not writable"
    _one_line(_run(*args, *(["--force"] if kind in ("run", "sweep", "rolls") else [])),
              f"{out}: ", reason)
    assert _listing(tmp_path) == before


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into a read-only directory")
def test_a_read_only_directory_is_refused(short, tmp_path, no_work):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        _one_line(_run("run", short, "--out", ro / "x.h5"), f"{ro / 'x.h5'}: {ro} is not writable")
    finally:
        ro.chmod(0o755)


@pytest.mark.parametrize("kind", FILE_OUTPUTS)
def test_a_file_output_naming_a_directory_is_refused_even_with_force(short, tmp_path, no_work, kind):
    """On main ``--out DIR --force`` ran everything, then failed to rename onto the directory."""
    d = tmp_path / "adir"
    d.mkdir()
    _one_line(_run(*_command(kind, d, short, tmp_path), "--force"), f"{d}: is a directory")
    assert list(d.iterdir()) == []


@pytest.mark.parametrize("kind", DIR_OUTPUTS)
def test_a_directory_output_naming_a_file_is_refused(short, tmp_path, no_work, kind):
    f = tmp_path / "file.txt"
    f.write_text("x")
    _one_line(_run(*_command(kind, f, short, tmp_path)), f"{f}: exists and is not a directory")
    assert f.read_text() == "x"


def test_check_writable_creates_nothing(tmp_path):
    target = tmp_path / "a" / "b" / "c.h5"
    check_writable(target)
    check_writable(tmp_path / "d", kind="directory")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="kind"):
        check_writable(target, kind="dir")


# ---------------------------------------------------------------------- item 6: exit codes


def test_a_sweep_with_failed_runs_exits_0_or_3_with_strict(short, tmp_path):
    """On main ``--strict`` did not exist (exit 2, "No such option")."""
    spec = write_yaml(tmp_path / "s.yaml", f"base: {short}\nvary:\n  solver.max_steps: [10, 1000000]\n")
    r = _run("sweep", spec, "--out", tmp_path / "a.h5", "-j", "1")
    assert r.exit_code == 0 and "1 failed" in r.output, r.output
    r = _run("sweep", spec, "--out", tmp_path / "b.h5", "-j", "1", "--strict")
    assert r.exit_code == 3 and "1 failed" in r.output, r.output
    assert (tmp_path / "b.h5").exists()  # the sweep's file is kept
    ok = write_yaml(tmp_path / "ok.yaml", f"base: {short}\nvary:\n  controller.C1: [10]\n")
    assert _run("sweep", ok, "--out", tmp_path / "c.h5", "-j", "1", "--strict").exit_code == 0


def test_a_campaign_with_failed_runs_exits_3_with_strict(short, tmp_path):
    camp = write_yaml(tmp_path / "camp.yaml", f"seed: 1\ndraws: 2\ncontrollers: {{a: {short}}}\n"
                      "fixed: {solver.max_steps: 10}\n")
    r = _run("campaign", camp, "--out", tmp_path / "c1", "-j", "1")
    assert r.exit_code == 0, r.output
    r = _run("campaign", camp, "--out", tmp_path / "c2", "-j", "1", "--strict")
    assert r.exit_code == 3, r.output
    assert (tmp_path / "c2" / "report.json").exists()


@pytest.mark.parametrize("command", ["run", "sweep", "campaign", "reproduce", "rolls", "plot", "validate"])
def test_every_help_documents_the_exit_codes(command):
    r = runner.invoke(app, [command, "--help"], env={"COLUMNS": "200"})
    assert r.exit_code == 0
    text = " ".join(r.output.split())
    assert "Exit codes: 0 completed" in text and "2 bad input" in text and "130 interrupted" in text


# ------------------------------------------------------------------- item 7: output locks


def _wait_for(predicate, seconds: float, proc: subprocess.Popen | None = None) -> None:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if predicate():
            return
        if proc is not None and proc.poll() is not None:
            pytest.fail(f"the first sweep ended early: {proc.stderr.read()}")
        time.sleep(0.1)
    pytest.fail("timed out")


def test_a_second_sweep_to_a_running_sweeps_output_is_refused_and_a_stale_lock_taken_over(tmp_path):
    """On main the second sweep called the running one's journal "interrupted", and
    ``--resume`` / ``--force`` while it ran crashed with FileNotFoundError when it finished.
    Slow (about 4 s): the first sweep must still be running while the others are tried, so its
    8 runs take about 0.25 s each (the comment below)."""
    base = write_yaml(tmp_path / "base.yaml", AVSC.replace("duration_s: 10.0", "duration_s: 0.5")
                      + "solver: {method: cvodes, max_step_s: 1.0e-5}\n")  # 50,000 steps: 0.1-0.25 s a run
    # 8 runs: the first sweep is still running for several seconds after its first journal line,
    # and the resumed sweep has at most 7 runs left (the test's cost, about 5 s)
    spec = write_yaml(tmp_path / "s.yaml", f"base: {base}\nvary:\n  controller.C1: 5:15:lin:8\n")
    out = tmp_path / "s.h5"
    journal = tmp_path / "s.h5.partial" / "journal.jsonl"
    first = subprocess.Popen([*RCSIM, "sweep", str(spec), "--out", str(out), "-j", "1"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for(lambda: journal.exists() and len(journal.read_text().splitlines()) >= 2, 180, first)
        assert json.loads(lock_path(out).read_text())["pid"] == first.pid
        for extra in ([], ["--resume"], ["--force"]):
            _one_line(_run("sweep", spec, "--out", out, "-j", "1", *extra),
                      f"{out}: in use by pid {first.pid}", socket.gethostname())
        assert first.poll() is None, "the first sweep must still be running"
    finally:
        first.send_signal(signal.SIGKILL)
        first.wait()
    assert lock_path(out).exists() and not out.exists()  # SIGKILL: a stale lock, the journal kept
    r = _run("sweep", spec, "--out", out, "-j", "1", "--resume")
    assert r.exit_code == 0 and "from the journal" in r.output, r.output
    assert rcsim.read_sweep(out).n_runs == 8
    assert not lock_path(out).exists() and not journal.parent.exists()


def test_a_terminated_sweep_keeps_its_journal_and_releases_its_lock(tmp_path):
    """SIGTERM ends a sweep like Ctrl-C: one line, exit 143, the journal kept for --resume, the
    lock removed. On main SIGTERM killed the process (no message, the lock code absent). Slow
    (about 5 s on the 2-core machine): a sweep process with two workers whose runs are slowed
    to about 0.25 s each, so that the signal comes mid-sweep, then the resumed sweep's rest."""
    base = write_yaml(tmp_path / "base.yaml", AVSC.replace("duration_s: 10.0", "duration_s: 0.5")
                      + "solver: {method: cvodes, max_step_s: 1.0e-5}\n")  # 50,000 steps, as above
    spec = write_yaml(tmp_path / "s.yaml", f"base: {base}\nvary:\n  controller.C1: 5:15:lin:8\n")
    out = tmp_path / "s.h5"
    journal = tmp_path / "s.h5.partial" / "journal.jsonl"
    proc = subprocess.Popen([*RCSIM, "sweep", str(spec), "--out", str(out), "-j", "2"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        _wait_for(lambda: journal.exists() and len(journal.read_text().splitlines()) >= 2, 180, proc)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == 143, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert lines == [f"terminated: the finished runs are in {journal.parent}; rerun with --resume to "
                     "continue"]
    assert journal.exists() and not lock_path(out).exists() and not out.exists()
    r = _run("sweep", spec, "--out", out, "-j", "1", "--resume")
    assert r.exit_code == 0 and "from the journal" in r.output, r.output


@pytest.fixture
def live_pid():
    """A live process of this host, not this one."""
    proc = subprocess.Popen([sys.executable, "-P", "-c", "import time; time.sleep(60)"])
    yield proc.pid
    proc.kill()
    proc.wait()


def _fake_lock(out: Path, pid: int, host: str | None = None) -> Path:
    lock = lock_path(out)
    lock.parent.mkdir(parents=True, exist_ok=True)
    lock.write_text(json.dumps({"format": "rcsim-lock/1", "pid": pid, "host": host or socket.gethostname(),
                                "start": None, "created": "2026-01-01T00:00:00+00:00"}))
    return lock


@pytest.mark.parametrize("kind", ["campaign", "reproduce", "sweep"])
def test_campaigns_and_reproductions_are_locked_too(short, tmp_path, no_work, live_pid, kind):
    out = tmp_path / ("x.h5" if kind == "sweep" else "outdir")
    _fake_lock(out, live_pid)
    _one_line(_run(*_command(kind, out, short, tmp_path)), f"{out}: in use by pid {live_pid}")
    assert not out.exists()


def test_lock_owners_alive_dead_and_on_other_hosts(tmp_path, live_pid):
    out = tmp_path / "o.h5"
    with output_lock(out) as lock:  # free: taken, holding this process's pid
        assert json.loads(lock.read_text())["pid"] == os.getpid()
        with pytest.raises(rcsim.OutputLockedError, match=f"in use by pid {os.getpid()}"), output_lock(out):
            pass
    assert not lock.exists()
    _fake_lock(out, live_pid)
    with pytest.raises(rcsim.OutputLockedError, match=f"in use by pid {live_pid}"), output_lock(out):
        pass
    dead = subprocess.Popen([sys.executable, "-P", "-c", "pass"])
    dead.wait()
    _fake_lock(out, dead.pid)
    with output_lock(out) as lock:  # stale: taken over
        assert json.loads(lock.read_text())["pid"] == os.getpid()
    _fake_lock(out, dead.pid, host="elsewhere.example")
    with pytest.raises(rcsim.OutputLockedError, match="on elsewhere.example.*remove the lock file"), \
            output_lock(out):
        pass


def test_a_lock_is_released_on_errors_and_interrupts(tmp_path):
    out = tmp_path / "sub" / "o.h5"
    with pytest.raises(KeyboardInterrupt), output_lock(out):
        raise KeyboardInterrupt
    assert not lock_path(out).exists() and not (tmp_path / "sub").exists()  # nor the directory it made


# -------------------------------------------------------------- item 9: validation and size


def test_a_non_finite_gamma_is_refused_before_the_first_run(short, tmp_path, no_work):
    _one_line(_run("sweep", "gamma", short, "--gamma1", "1,inf", "--out", tmp_path / "s.h5"),
              "--gamma1: controller.gamma[0]: value inf: not a finite number")
    assert _listing(tmp_path) == ["short.yaml"]


def test_a_million_run_sweep_is_refused_at_once_with_its_count(short, tmp_path):
    """On main it planned for minutes (50 us a run), printing nothing, then ran a million runs;
    run in a subprocess so that a regression times out (60 s) instead of hanging the suite. The
    count is refused from the axes' sizes, before any run is planned."""
    proc = subprocess.run([*RCSIM, "sweep", "gamma", str(short), "--gamma1", "0.1:10:log:1000", "--gamma2",
                           "0.1:10:log:1000", "--out", str(tmp_path / "s.h5")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "1000000 runs (grid of 1000 x 1000), more than the limit of 100000" in lines[0]
    assert "--max-runs" in lines[0]
    assert _listing(tmp_path) == ["short.yaml"]


def test_max_runs_sets_the_limit(short, tmp_path, no_work):
    spec = write_yaml(tmp_path / "s.yaml", f"base: {short}\nvary:\n  controller.C1: [1, 2]\n"
                      "  controller.C2: 10:20:lin:3\n")
    _one_line(_run("sweep", spec, "--max-runs", "5", "--out", tmp_path / "s.h5"),
              f"{spec}: vary: 6 runs (grid of 2 x 3), more than the limit of 5 runs; "
              "raise it with --max-runs 6")
    _one_line(_run("sweep", "gamma", short, "--gamma1", "1:2:lin:1000000000000", "--out", tmp_path / "s.h5"),
              "--gamma1: controller.gamma[0]: 1000000000000 values, more than the limit of 100000")
    _one_line(_run("sweep", spec, "--max-runs", "0"), "--max-runs: must be at least 1")
    camp = write_yaml(tmp_path / "camp.yaml", f"seed: 1\ndraws: 3\ncontrollers: {{a: {short}, b: {short}}}\n")
    _one_line(_run("campaign", camp, "--max-runs", "5", "--out", tmp_path / "c"),
              f"{camp}: draws: 6 runs (2 controllers x 3 draws), more than the limit of 5")
    plan = rcsim.load_spec(spec, max_runs=6)
    assert plan.n_runs == 6


def test_slow_planning_shows_progress(short, tmp_path, monkeypatch):
    """Past a second of planning the CLI says what it is doing (here the delay is 0); the
    last runs' combination is invalid, so nothing runs."""
    from rcsim.cli.sweep import PlanningProgress

    monkeypatch.setattr(PlanningProgress, "DELAY_S", 0.0)
    spec = write_yaml(tmp_path / "s.yaml", f"base: {short}\nvary:\n  solver.output_dt_s: [0.001, 0.1]\n"
                      "  duration_s: 0.05:0.2:lin:2500\n")  # run 2500: output_dt_s 0.1 > duration_s 0.05
    r = _run("sweep", spec, "--out", tmp_path / "s.h5")
    assert r.exit_code == 2
    assert "planning 5000 runs ..." in r.output and "run 2500 (" in r.output, r.output
    calls = []
    with pytest.raises(rcsim.SweepError):
        rcsim.load_spec(spec, progress=lambda done, total: calls.append((done, total)))
    assert calls == [(1000, 5000), (2000, 5000)]


# ----------------------------------------------------------------------- item 10: no <bool>


def _commands(group) -> list[list[str]]:
    import typer.main

    cmd = typer.main.get_command(group)
    return [[]] + [[name] for name in sorted(cmd.commands)]


def test_no_help_shows_a_bool_metavar():
    """On main every flag showed as ``--force <bool>`` (and ``--help <bool>``)."""
    seen = 0
    for args in _commands(app):
        r = runner.invoke(app, [*args, "--help"], env={"COLUMNS": "200"})
        assert r.exit_code == 0, (args, r.output)
        assert "<bool>" not in r.output, (args, r.output)
        seen += "--help" in r.output
    assert seen >= 9  # rcsim and its eight commands


# ---------------------------------------------------------------------- item 11: provenance


def _fake_package(root: Path, git: str | None, project: str | None) -> Path:
    pkg = root / "rcsim"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    if git == "dir":
        (root / ".git").mkdir()
    elif git == "file":  # a git worktree
        (root / ".git").write_text("gitdir: /elsewhere\n")
    if project is not None:
        (root / "pyproject.toml").write_text(f'[project]\nname = "{project}"\nversion = "1"\n')
    return pkg


@pytest.mark.parametrize("git, project, checkout", [("dir", "rcsim", True), ("file", "rcsim", True),
                                                    (None, "rcsim", False), ("dir", "other", False),
                                                    ("dir", None, False)])
def test_a_source_checkout_is_the_package_parent_with_git_and_rcsims_pyproject(tmp_path, git, project,
                                                                                checkout):
    pkg = _fake_package(tmp_path / "src", git, project)
    assert source_checkout(pkg) == ((tmp_path / "src").resolve() if checkout else None)


def _git(cwd: Path, *args: str) -> str:
    return subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=cwd, check=True,
                          capture_output=True, text=True).stdout.strip()


def test_an_installed_copy_inside_another_repository_records_no_commit(tmp_path):
    """On main ``git_commit`` ran ``git rev-parse HEAD`` in the package's directory, which in a
    site-packages inside any repository is that repository's HEAD."""
    repo = tmp_path / "project"
    repo.mkdir()
    _git(repo, "init", "-q")
    (repo / "README").write_text("x")
    _git(repo, "add", ".")
    _git(repo, "commit", "-q", "-m", "x")
    pkg = _fake_package(repo / ".venv" / "lib" / "site-packages", None, None)
    assert source_checkout(pkg) is None and _git_state()(pkg) is None


def test_a_checkouts_commit_and_dirty_flag(tmp_path):
    pkg = _fake_package(tmp_path / "src", None, "rcsim")
    root = pkg.parent
    _git(root, "init", "-q")
    _git(root, "add", ".")
    _git(root, "commit", "-q", "-m", "x")
    head = _git(root, "rev-parse", "HEAD")
    git_state = _git_state()
    git_state.cache_clear()
    assert git_state(pkg) == (head, False)
    (root / "notes.txt").write_text("outside the package: not dirty")
    git_state.cache_clear()
    assert git_state(pkg) == (head, False)
    (pkg / "__init__.py").write_text("# edited\n")
    git_state.cache_clear()
    assert git_state(pkg) == (head, True)
    git_state.cache_clear()


def _expected_commit() -> str | None:
    """HEAD of the checkout rcsim runs from; None for an installed copy (CI's ``pip install .``)."""
    root = source_checkout(Path(rcsim.__file__).parent)
    return _git(root, "rev-parse", "HEAD") if root is not None else None


def test_every_file_rcsim_writes_records_version_commit_and_dirty_flag(short, tmp_path):
    """From an editable checkout (a developer's ``pip install -e .``), every file records the
    checkout's HEAD and a boolean dirty flag; from an installed copy, neither."""
    expected_commit = _expected_commit()
    run = rcsim.write_result(rcsim.run(short), tmp_path / "r.h5")
    sweep = rcsim.run_sweep(rcsim.gamma_plan(short, {1: "1"}), tmp_path / "s.h5",
                            executor=LocalExecutor(1))
    rolls = rcsim.write_rolls(rcsim.steady_rolls(rcsim.flight_condition("fc1"), delta_e=-0.05,
                                                 parameter_range=(-0.1, 0.1)), tmp_path / "rolls.h5")
    for path in (run, sweep.path, rolls):
        with h5py.File(path) as f:
            assert f.attrs["rcsim_version"] == rcsim.io.store.rcsim_version()
            if expected_commit is None:
                assert "git_commit" not in f.attrs and "git_dirty" not in f.attrs
            else:
                assert f.attrs["git_commit"] == expected_commit
                assert isinstance(f.attrs["git_dirty"], np.bool_ | bool)
    if expected_commit is not None:
        assert isinstance(read_result(run).attrs["git_dirty"], bool)


def test_a_campaign_report_records_the_provenance(short, tmp_path):
    camp = write_yaml(tmp_path / "camp.yaml", f"seed: 1\ndraws: 1\ncontrollers: {{a: {short}}}\n")
    assert _run("campaign", camp, "--out", tmp_path / "c", "-j", "1").exit_code == 0
    report = json.loads((tmp_path / "c" / "report.json").read_text())
    assert report["rcsim_version"] == rcsim.io.store.rcsim_version()
    assert report.get("git_commit") == _expected_commit()
    assert isinstance(report["git_dirty"], bool) if _expected_commit() else "git_dirty" not in report
    with h5py.File(tmp_path / "c" / "campaign.h5") as f:
        assert ("git_dirty" in f.attrs) == (_expected_commit() is not None)


# --------------------------------------------------------- item 13: self-describing HDF5


def _check_signals(signals: h5py.Group) -> None:
    t = signals["t"]
    assert h5py.h5ds.is_scale(t.id)
    for name, ds in signals.items():
        if name != "t":
            assert ds.dims[0].label == "t" and len(ds.dims[0]) == 1, name
            assert ds.dims[0][0] == t, name


def test_run_files_attach_t_as_dimension_scale_and_label_columns(tmp_path):
    """On main no dimension scales and no column labels."""
    cfg = rcsim.load_config(CONFIGS / "fc1_adaptive.yaml").with_updates(
        {"duration_s": 0.2, "actuators.position_limit_deg": [30.0, 30.0, 30.0]})
    result = rcsim.run(cfg)
    path = rcsim.write_result(result, tmp_path / "r.h5")
    with h5py.File(path) as f:
        s = f["signals"]
        _check_signals(s)
        cols = {name: [c.decode() if isinstance(c, bytes) else c for c in ds.attrs["columns"]]
                for name, ds in s.items() if "columns" in ds.attrs}
    assert cols["delta_cmd"] == ["delta_a", "delta_r", "delta_e"]
    assert cols["z1"] == ["phi", "alpha", "beta"]
    assert cols["z2"] == cols["x2d"] == ["p", "r", "q"]
    assert cols["xs"] == ["xs_phi", "xs_alpha", "xs_beta"]
    from rcsim.model.regressor import W_A_NAMES

    # the products' names (s11*l_beta, ...)
    assert cols["w_a_hat"] == list(W_A_NAMES) and len(W_A_NAMES) == 42
    for name, arr in result.signals.items():  # every (N, k) signal is labelled, none of the (N,) ones
        assert (name in cols) == (np.ndim(arr) == 2), name
    assert read_result(path).columns == result.columns


def test_sweep_histories_keep_their_dimension_scales_and_metrics_their_units(short, tmp_path):
    plan = rcsim.gamma_plan(short, {1: "1,2"}, save_histories="all")
    out = rcsim.run_sweep(plan, tmp_path / "s.h5", executor=LocalExecutor(1)).path
    with h5py.File(out) as f:
        for i in ("0", "1"):
            _check_signals(f["histories"][i]["signals"])
            assert list(f["histories"][i]["signals"]["z1"].attrs["columns"]) == ["phi", "alpha", "beta"]
        assert f["metrics"]["switch_rate_hz"].attrs["units"] == "Hz"
        assert f["metrics"]["effort_deg2s"].attrs["units"] == "deg^2 s"
