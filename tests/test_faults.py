"""Issue 18, faults in a third round: writes that cannot finish (a full disk, a file-size limit,
a full stdout), output paths (symbolic links, long names, a directory removed during the
work, two writers racing), damaged and foreign files read, absurd numbers, misbehaving law
modules, the API given wrong types, arguments, and the friction a new user meets.

Every test here failed on the code before the change it tests (the section names the group
of the issue)."""

from __future__ import annotations

import errno
import os
import subprocess
import sys
from pathlib import Path

import h5py
import pytest
from conftest import CONFIGS, write_yaml
from typer.testing import CliRunner

import rcsim
from rcsim.cli import app

runner = CliRunner()
AVSC = (CONFIGS / "fc1_avsc.yaml").read_text()
EXIT_WRITE = 4


def _run(*args):
    return runner.invoke(app, [str(a) for a in args])


def _one_line(r, *parts: str, code: int = 2) -> str:
    """Exit ``code``, one line on stderr starting ``error:``, holding every part, no traceback
    (``r`` a CliRunner result, or a finished subprocess whose stderr is read)."""
    if isinstance(r, subprocess.CompletedProcess):
        output, got = r.stderr, r.returncode
    else:
        output, got = r.output, r.exit_code
    assert got == code, (output, getattr(r, "exception", None))
    line = output.strip()
    assert len(line.splitlines()) == 1 and line.startswith("error: "), output
    assert "Traceback" not in output
    for part in parts:
        assert part in line, line
    return line


def _listing(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob("*"))


def _no_temporaries(root: Path) -> None:
    left = [p for p in _listing(root) if p.endswith(".tmp") or ".rcsim-probe." in p]
    assert not left, left


@pytest.fixture
def short(tmp_path) -> Path:
    return write_yaml(tmp_path / "short.yaml", AVSC.replace("duration_s: 10.0", "duration_s: 0.2"))


@pytest.fixture
def stored(short, tmp_path) -> Path:
    return rcsim.write_result(rcsim.run(short), tmp_path / "stored.h5")


# ------------------------------------------------------------ group 1: writes that cannot finish

RCSIM = [sys.executable, "-P", "-c", "from rcsim.cli import main; main()"]
LIMITED = """
import resource, sys
from rcsim.cli import main
limit = int(sys.argv[1])
resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))  # SIGXFSZ left at its default: rcsim ignores it
sys.argv = ["rcsim", *sys.argv[2:]]
main()
"""


def _limited(limit: int, *args, cwd: Path) -> subprocess.CompletedProcess:
    """``rcsim ARGS`` in a process whose files may not grow beyond ``limit`` bytes (stdout and
    stderr are pipes, which the limit does not touch)."""
    return subprocess.run([sys.executable, "-P", "-c", LIMITED, str(limit), *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=600)


def test_a_full_disk_while_writing_a_run_is_one_line_exit_4_and_leaves_no_file(short, tmp_path, monkeypatch):
    """On main a full disk ended in a traceback inside h5py (and a segfault on closing the file)."""
    import rcsim.io.store as store

    def full(fd, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(store.os, "write", full)
    out = tmp_path / "res" / "x.h5"
    _one_line(_run("run", short, "--out", out), f"{out}: cannot write: no space left on the device",
              code=EXIT_WRITE)
    assert not out.exists()
    _no_temporaries(tmp_path)


@pytest.mark.parametrize("command", ["run", "sweep", "rolls", "plot", "reproduce"])
def test_a_file_size_limit_is_one_line_exit_4_no_partial_file_no_crash(command, short, stored, tmp_path):
    """On main: a traceback, then a segfault (exit -11) in h5py, or SIGXFSZ killing the process.
    Slow (up to about 3 s, reproduce and plot): the limit is a process's, so each command runs
    in a fresh process of its own."""
    def args(out: Path) -> list:
        return {"run": ["run", short, "--out", out / "x.h5"],
                "sweep": ["sweep", "gamma", short, "--gamma1", "1,2", "-j", "1", "--out", out / "s.h5"],
                "rolls": ["rolls", "fc1", "--delta-e-deg", "-3", "--out", out / "r.h5"],
                "plot": ["plot", stored, "--out", out],
                "reproduce": ["reproduce", "--out", out]}[command]

    # The closed loops the command runs are built first, in this process: their compiled code is
    # then in the on-disk cache the command loads (caches are not what this test is about).
    from rcsim.experiments.reproduce import load_cases
    from rcsim.sim.simulate import compiled_loop

    cases = load_cases().values() if command == "reproduce" else [rcsim.load_case(rcsim.load_config(short))]
    for case in cases:
        compiled_loop(case)
    out = tmp_path / "out"
    r = _limited(10_000, *args(out), cwd=tmp_path)
    _one_line(r, "cannot write: file too large (a file-size limit, ulimit -f)", code=EXIT_WRITE)
    _no_temporaries(tmp_path)
    assert not list(tmp_path.rglob("*.lock"))
    finished = {"run": ["x.h5"], "sweep": ["s.h5"], "rolls": ["r.h5"], "plot": ["stored_response.png"],
                "reproduce": ["report.json", "report.md"]}[command]
    for name in finished:
        assert not (out / name).exists()
    if command == "sweep":  # the journal is kept and --resume finishes the sweep from it
        assert "rerun with --resume to continue" in r.stderr
        assert (out / "s.h5.partial" / "journal.jsonl").is_file()
        again = _run(*args(out), "--resume")
        assert again.exit_code == 0, again.output
        assert "2 from the journal" in again.output
        assert rcsim.read_sweep(out / "s.h5").n_runs == 2


def test_a_reproduction_that_cannot_finish_leaves_nothing_behind(tmp_path):
    """A file-size limit of 200 kB lets the first case's run through (results/fig1.h5, 131 kB)
    and stops the second's (fig2.h5, 408 kB): the reproduction left fig1.h5 (and a figure a
    worker had drawn meanwhile) under an error line saying nothing was written. Now every file
    it wrote is removed, and the directories it made. Slow (about 3 s): a fresh process."""
    from rcsim.experiments.reproduce import load_cases
    from rcsim.sim.simulate import compiled_loop

    for case in load_cases().values():  # compiled code in the on-disk cache, as in the test above
        compiled_loop(case)
    out = tmp_path / "out"
    r = _limited(200_000, "reproduce", "--out", out, cwd=tmp_path)
    _one_line(r, "results/fig2.h5: cannot write: file too large", code=EXIT_WRITE)
    assert not out.exists(), sorted(p.relative_to(out) for p in out.rglob("*"))
    _no_temporaries(tmp_path)


def test_a_full_stdout_is_one_line_exit_4_and_the_result_is_written(short, stored, tmp_path):
    """On main ``rcsim run ... > /dev/full`` ended in a traceback (OSError from rich)."""
    out = tmp_path / "x.h5"
    with open("/dev/full", "w") as full:
        r = subprocess.run([*RCSIM, "run", str(short), "--out", str(out)], stdout=full,
                           stderr=subprocess.PIPE, text=True, timeout=600)
    _one_line(r, "error: standard output: cannot write: no space left on the device", code=EXIT_WRITE)
    assert rcsim.read_result(out).status is rcsim.Status.COMPLETED


# ------------------------------------------------------------------------ group 2: output paths


@pytest.fixture
def no_run(monkeypatch):
    import importlib

    def must_not_run(*args, **kwargs):
        raise AssertionError("the work started before the output was checked")

    monkeypatch.setattr(importlib.import_module("rcsim.sim.simulate"), "simulate", must_not_run)


@pytest.mark.parametrize("kind", ["dangling", "loop"])
def test_a_symbolic_link_leading_nowhere_counts_as_an_existing_output(short, tmp_path, no_run, kind):
    """On main ``Path.exists()`` said no and the run replaced the link by its result."""
    link = tmp_path / "x.h5"
    if kind == "dangling":
        link.symlink_to(tmp_path / "nowhere" / "y.h5")
        what = f"a dangling symbolic link to {tmp_path / 'nowhere' / 'y.h5'}"
    else:
        (tmp_path / "y.h5").symlink_to(link)
        link.symlink_to(tmp_path / "y.h5")
        what = "a symbolic link loop"
    _one_line(_run("run", short, "--out", link), f"{link}: exists ({what}); pass --force to overwrite")
    assert link.is_symlink()
    with pytest.raises(rcsim.OutputExistsError):
        rcsim.io.store.check_writable(link)


def test_a_directory_through_a_dangling_link_is_refused(short, stored, tmp_path, no_run):
    (tmp_path / "gone").symlink_to(tmp_path / "nowhere")
    _one_line(_run("run", short, "--out", tmp_path / "gone" / "x.h5"),
              f"cannot create it: {tmp_path / 'gone'} is a dangling symbolic link to {tmp_path / 'nowhere'}")
    _one_line(_run("plot", stored, "--out", tmp_path / "gone"), "is a dangling symbolic link")
    assert not (tmp_path / "nowhere").exists()


@pytest.mark.parametrize("length", [300, 240])
def test_a_name_too_long_for_the_file_system_is_refused_before_the_work(short, stored, tmp_path, no_run,
                                                                        length):
    """On main: ``OSError: File name too long`` after the run (a traceback). 240 bytes fit the
    file system (255) but not rcsim's temporary name, which is 32 bytes longer."""
    name = "a" * length
    _one_line(_run("run", short, "--out", tmp_path / f"{name}.h5"), "name too long for the file system")
    _one_line(_run("plot", stored, "--out", tmp_path / name), "name too long for the file system")
    if length > 255:  # a directory name needs no room for temporary names
        _one_line(_run("run", short, "--out", tmp_path / name / "x.h5"), "directory name aaaa")


def test_the_output_directory_replaced_by_a_file_during_a_run_is_one_line(short, tmp_path, monkeypatch):
    """On main: a traceback (FileExistsError from mkdir) and the run lost without a word."""
    import importlib
    import shutil

    cli_main = importlib.import_module("rcsim.sim.simulate")  # rcsim run imports simulate from here

    out = tmp_path / "res" / "x.h5"
    out.parent.mkdir()
    real = cli_main.simulate

    def simulate_then_replace(*args, **kwargs):
        result = real(*args, **kwargs)
        shutil.rmtree(out.parent)
        out.parent.write_text("a file now")
        return result

    monkeypatch.setattr(cli_main, "simulate", simulate_then_replace)
    _one_line(_run("run", short, "--out", out), f"{out}: cannot write: cannot create it: {out.parent} is a "
              "file, not a directory; nothing was written", code=EXIT_WRITE)
    assert out.parent.read_text() == "a file now"


def test_the_journal_removed_during_a_sweep_is_one_line(short, tmp_path):
    """On main the next journal write re-created the directory, or failed with a traceback."""
    import shutil

    from rcsim.experiments.executors import LocalExecutor
    from rcsim.experiments.sweeps.journal import partial_dir

    out = tmp_path / "s.h5"
    plan = rcsim.gamma_plan(short, {1: "1,2,3", 2: None, 3: None})

    def remove_journal(p):
        if p.done == 1:
            shutil.rmtree(partial_dir(out))

    with pytest.raises(rcsim.RcsimError, match="journal.jsonl: removed while the sweep ran"):
        rcsim.run_sweep(plan, out, executor=LocalExecutor(workers=1), progress=remove_journal)
    assert not partial_dir(out).exists() and not out.exists()


@pytest.mark.parametrize("named", [True, False])
def test_two_runs_racing_for_one_output_never_overwrite_each_other(short, tmp_path, monkeypatch, named):
    """On main the loser's rename raised an uncaught OutputExistsError (a traceback) after the
    check, or, in the window between check and rename, silently replaced the winner's file."""
    import importlib

    cli_main = importlib.import_module("rcsim.sim.simulate")  # rcsim run imports simulate from here

    out = tmp_path / "x.h5" if named else Path("results") / "short.h5"
    real = cli_main.simulate

    def the_other_finishes_first(*args, **kwargs):
        result = real(*args, **kwargs)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(b"the other run's file")
        return result

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(cli_main, "simulate", the_other_finishes_first)
    if named:
        _one_line(_run("run", short, "--out", out), f"{out}: exists; pass --force to overwrite")
        assert _listing(tmp_path) == ["short.yaml", "x.h5"]
    else:
        r = _run("run", short)
        assert r.exit_code == 0, r.output
        assert "wrote results/short-2.h5" in r.output
        assert rcsim.read_result(tmp_path / "results" / "short-2.h5").name == "short"
    assert (tmp_path / out).read_bytes() == b"the other run's file"


def test_the_readme_command_runs_twice_and_keeps_both_results(short, tmp_path, monkeypatch):
    """Group 9. On main the second ``rcsim run CONFIG`` was ``exists; pass --force``."""
    monkeypatch.chdir(tmp_path)
    first, second = _run("run", short), _run("run", short)
    assert first.exit_code == 0 and second.exit_code == 0, second.output
    assert "wrote results/short.h5" in first.output
    assert "wrote results/short-2.h5" in second.output
    assert "results/short.h5 exists and was kept" in second.output
    results = tmp_path / "results"
    with h5py.File(results / "short.h5") as a, h5py.File(results / "short-2.h5") as b:
        assert a.attrs["created"] <= b.attrs["created"]
    _one_line(_run("run", short, "--out", "results/short.h5"), "results/short.h5: exists; pass --force")
    assert _run("run", short, "--out", "results/short.h5", "--force").exit_code == 0
    assert sorted(os.listdir(tmp_path / "results")) == ["short-2.h5", "short.h5"]


def test_the_readme_api_snippet_runs_twice(short, tmp_path):
    """Group 9: ``write_result(..., number=True)`` keeps an existing file and says where it wrote."""
    res = rcsim.run(short)
    first = rcsim.write_result(res, tmp_path / "variant.h5", number=True)
    second = rcsim.write_result(res, tmp_path / "variant.h5", number=True)
    assert (first, second) == (tmp_path / "variant.h5", tmp_path / "variant-2.h5")
    with pytest.raises(rcsim.OutputExistsError):
        rcsim.write_result(res, tmp_path / "variant.h5")


# ------------------------------------------------------------------------------ group 3: reading


def _damage_chunk(path: Path, dataset: str) -> None:
    """Overwrite the start of the first (gzip) chunk of ``dataset``: it no longer inflates."""
    with h5py.File(path, "r") as f:
        info = f[dataset].id.get_chunk_info(0)
    with open(path, "r+b") as raw:
        raw.seek(info.byte_offset)
        raw.write(b"\xff" * 16)


def _rewrite(src: Path, dst: Path, change) -> Path:
    """A copy of the run file ``src`` with ``change(f)`` applied (h5py, mode r+)."""
    dst.write_bytes(src.read_bytes())
    with h5py.File(dst, "r+") as f:
        change(f)
    return dst


def test_a_damaged_data_chunk_is_one_line_naming_the_dataset(stored, tmp_path):
    """On main: a traceback from h5py (``OSError: Can't synchronously read data``)."""
    _damage_chunk(stored, "signals/phi")
    _one_line(_run("plot", stored, "--out", tmp_path / "figs"),
              f"{stored}: signals/phi: damaged: cannot be read")
    with pytest.raises(rcsim.ResultFileError, match="signals/phi: damaged"):
        rcsim.read_result(stored)
    assert not (tmp_path / "figs").exists()


def test_a_directory_given_for_a_file_is_one_line(stored, tmp_path):
    """On main ``rcsim plot results/`` was a traceback (IsADirectoryError)."""
    _one_line(_run("plot", tmp_path, "--out", tmp_path / "figs"), f"{tmp_path}: is a directory, not a file")
    with pytest.raises(rcsim.ResultFileError, match="is a directory"):
        rcsim.read_sweep(tmp_path)


def _signal_as_group(f):
    del f["signals/phi"]
    f["signals"].create_group("phi")


def _only_t(f):
    for name in list(f["signals"]):
        if name != "t":
            del f["signals"][name]


@pytest.mark.parametrize("change, key, reason", [
    (_signal_as_group, "signals/phi", "a group, not a dataset"),
    (_only_t, "signals/phi", "missing (the run holds t: not a complete rcsim run)"),
    (lambda f: f.attrs.__setitem__("format", [1, 2]), "format",  # another tool's 'format'
     "not an rcsim run file (an unreadable or non-text 'format' attribute"),
])
def test_misshapen_and_foreign_run_files_are_one_line(stored, tmp_path, change, key, reason):
    """On main: a TypeError or ValueError traceback (a group or an array where rcsim reads a
    dataset or a string), or, for a run without signals, exit 0 and an empty figure."""
    bad = _rewrite(stored, tmp_path / "bad.h5", change)
    _one_line(_run("plot", bad, "--out", tmp_path / "figs"), f"{bad}: {key}: {reason}")
    assert not (tmp_path / "figs").exists()


def test_a_file_another_process_writes_is_in_use_not_damaged(stored, tmp_path):
    """On main: 'a truncated or damaged HDF5 file' (HDF5's lock refused the open)."""
    holder = subprocess.Popen([sys.executable, "-c", "import sys, h5py; f = h5py.File(sys.argv[1], 'a'); "
                               "print('open', flush=True); sys.stdin.read()", str(stored)],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "open"
        _one_line(_run("plot", stored, "--out", tmp_path / "figs"),
                  f"{stored}: in use: another process has it open for writing")
    finally:
        holder.stdin.close()
        holder.wait(timeout=60)
    assert _run("plot", stored, "--out", tmp_path / "figs").exit_code == 0


def test_the_name_of_an_overlay_does_not_grow_with_its_runs(tmp_path):
    """On main 12 runs of 30-character names made a 371-character file name (ENAMETOOLONG)."""
    from figure_helpers import synthetic_result

    from rcsim.plotting.runs import plot_results

    names = [f"a_rather_long_descriptive_name_{i:02d}" for i in range(12)]
    first = plot_results([synthetic_result(n) for n in names], tmp_path)
    second = plot_results([synthetic_result(n) for n in [*names[:-1], "another_one"]], tmp_path)
    assert len({p.name for p in first + second}) == 2
    assert all(len(p.name) <= 100 and p.name.startswith(names[0]) for p in first + second)
    few = plot_results([synthetic_result(n) for n in ("a", "b")], tmp_path)
    assert [p.name for p in few] == ["a+b_response.png"]


# ----------------------------------------------------------------------------- group 7: arguments


@pytest.fixture
def no_rolls(monkeypatch):
    import rcsim.analysis.rolls

    def must_not_run(*args, **kwargs):
        raise AssertionError("the work started before the arguments were checked")

    monkeypatch.setattr(rcsim.analysis.rolls, "roll_diagrams", must_not_run)


def test_rolls_refuses_a_negative_worker_count(tmp_path, no_rolls):
    """On main ``--workers -3`` ran the diagrams inline, as if it were 1."""
    _one_line(_run("rolls", "fc1", "--delta-e-deg", "-3", "--workers", "-3", "--out", tmp_path / "r.h5"),
              "--workers: must be at least 1, got -3")


@pytest.mark.parametrize("value, reason", [("-1", "run indices start at 0, got -1"),
                                           ("9", "run index 9 out of range (0..1)")])
def test_save_histories_is_blamed_on_the_option_not_the_config(short, tmp_path, value, reason):
    """On main ``--save-histories -1`` was ``short.yaml: save_histories: run index -1 out of range``."""
    r = _run("sweep", "gamma", short, "--gamma1", "1,2", "--save-histories", value,
             "--out", tmp_path / "s.h5")
    line = _one_line(r, f"error: --save-histories: {reason}")
    assert "short.yaml" not in line


@pytest.mark.parametrize("kind", ["run", "sweep", "rolls"])
def test_plot_format_is_one_rule_for_every_kind_of_file(kind, stored, tmp_path):
    """On main a sweep file took any format matplotlib knows (``--format jpg`` wrote a JPEG) while
    runs and rolls files refused all but png, pdf and svg."""
    from figure_helpers import synthetic_sweep

    from rcsim.analysis import roll_diagrams, write_rolls

    def rolls() -> Path:
        diagrams = roll_diagrams(rcsim.flight_condition("fc1"), [-0.05], parameter_range=(-0.2, 0.2))
        return write_rolls(diagrams, tmp_path / "r.h5")

    source = {"run": lambda: stored, "sweep": lambda: synthetic_sweep(tmp_path / "s.h5", 2, 2),
              "rolls": rolls}[kind]()
    _one_line(_run("plot", source, "--format", "jpg", "--out", tmp_path / "figs"),
              "error: --format: unknown format 'jpg' (png, pdf, svg)")
    assert not (tmp_path / "figs").exists()
    one_panel = ["--panels", "beta_peak_abs_deg"] if kind == "sweep" else []  # 1 heatmap, not 18: 4 s less
    assert _run("plot", source, *one_panel, "--format", "svg", "--out", tmp_path / "figs").exit_code == 0
    drawn = list((tmp_path / "figs").iterdir())
    assert drawn and all(f.suffix == ".svg" for f in drawn)


# ------------------------------------------------------------- group 9: a new user's friction


def test_kept_sweep_histories_are_read_and_drawn(short, tmp_path):
    """On main a sweep's kept histories could be read by neither read_sweep nor rcsim plot."""
    out = tmp_path / "s.h5"
    r = _run("sweep", "gamma", short, "--gamma1", "1,2,3", "--save-histories", "0,2", "-j", "1", "--out", out)
    assert r.exit_code == 0, r.output
    sf = rcsim.read_sweep(out)
    run2 = sf.history(2)
    alone = rcsim.run(rcsim.load_config(short).with_updates({"controller.gamma[0]": 3.0}))
    assert run2.status is rcsim.Status.COMPLETED and run2.signals.keys() == alone.signals.keys()
    assert abs(run2["beta"] - alone["beta"]).max() == 0.0
    with pytest.raises(rcsim.InputError, match=r"histories/1: run 1 has no kept histories \(kept: 0, 2\)"):
        sf.history(1)
    r = _run("plot", out, "--histories", "all", "--out", tmp_path / "figs")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "figs" / "s_run0+s_run2_response.png").is_file()
    _one_line(_run("plot", out, "--histories", "1", "--out", tmp_path / "figs"),
              "run 1 has no kept histories")
    _one_line(_run("plot", tmp_path / "figs" / "s_run0+s_run2_response.png", "--histories", "0"),
              "--histories: only with one sweep file")


# ------------------------------------------------------------------------------ group 4: numbers


def test_deeply_nested_yaml_is_one_line(tmp_path):
    """On main: RecursionError in PyYAML's composer (a traceback)."""
    deep = write_yaml(tmp_path / "deep.yaml", "controller: " + "[" * 5000 + "]" * 5000 + "\n")
    _one_line(_run("validate", deep), f"{deep}: nested more than 50 levels deep at line 1")


def test_a_deeply_nested_set_value_is_one_line(short, tmp_path):
    """On main: RecursionError in the JSON decoder (a traceback)."""
    value = "[" * 100_000 + "]" * 100_000
    _one_line(_run("sweep", "gamma", short, "--gamma1", "1", "--set", f"controller.C1={value}",
                   "--out", tmp_path / "s.h5"),
              "--set: controller.C1: the value is nested more than 50 levels")
    assert not (tmp_path / "s.h5").exists()


@pytest.mark.parametrize("key, value, reason", [
    ("rtol", "1.0e-300", "must be within [1e-13, 0.01], got 1e-300"),
    ("rtol", "0.5", "must be within [1e-13, 0.01], got 0.5"),
    ("atol", "1.0e10", "must be within [2.2e-308 (the smallest normal double), 1], got 1e+10"),
    ("atol", "5.0e-324", "must be within [2.2e-308 (the smallest normal double), 1], got 4.94066e-324 "
                         "(subnormal)"),
])
def test_tolerances_out_of_any_sensible_range_are_refused_with_the_range(tmp_path, key, value, reason):
    """On main these ran and reported 'completed' (atol 1e10: a meaningless trajectory)."""
    cfg = write_yaml(tmp_path / "tol.yaml", AVSC + f"solver: {{{key}: {value}}}\n")
    _one_line(_run("validate", cfg), f"{cfg}: solver.{key}: {reason}")
    with pytest.raises(rcsim.ConfigError, match=f"solver.{key}: must be within"):
        rcsim.load_config(CONFIGS / "fc1_avsc.yaml").with_updates({f"solver.{key}": float(value)})


# ------------------------------------------------------------------------- group 5: law modules

LAW = '''\
from typing import Literal

from rcsim.laws import Built, Law, LawOutput, register, step1


class Config_{name}(step1.AdaptiveStep1):
    law: Literal["{name}"]


def control(inp):
    f = step1.front(inp)
    return LawOutput(0 * f.s.z2, f.rates, f.signals)


def build(ctx):
    {build}
    return Built(params=step1.step1_params(ctx))


register(Law(name="{name}", label="{name}", config=Config_{name}, control=control, build=build,
             params=step1.PARAMS, blocks=step1.BLOCKS, signals=step1.SIGNALS))
'''


def _law_module(tmp_path: Path, name: str, build: str = "pass", head: str = "") -> Path:
    """A law module ``<name>.py`` whose ``build`` runs ``build`` first, with ``head`` before it."""
    return write_yaml(tmp_path / f"{name}.py", head + LAW.format(name=name, build=build))


def _law_config(tmp_path: Path, name: str) -> Path:
    return write_yaml(tmp_path / f"{name}.yaml", f"flight_condition: fc1\nduration_s: 1.0\n"
                      f"controller: {{law: {name}, C1: 4.0, C2: 4.0}}\n")


@pytest.mark.parametrize("head, line, reason", [
    ("import sys\nsys.exit(0)\n", 2, "the law module called sys.exit(0) while it was loaded"),
    ("x = 1\ny = 1 / 0\n", 2, "cannot load the law module: ZeroDivisionError: division by zero"),
    ("def broken(:\n", 1, "cannot load the law module: SyntaxError"),
])
def test_a_law_module_that_exits_or_fails_to_load_is_one_line_naming_file_and_line(tmp_path, head, line,
                                                                                     reason):
    """On main ``sys.exit`` in a law module ended rcsim silently with the module's code (0 here);
    a failing module was named without the line."""
    name = f"law_{tmp_path.name[-12:].replace('-', '_')}"
    module = _law_module(tmp_path, name, head=head)
    _one_line(_run("--law-module", module, "validate", _law_config(tmp_path, name)),
              f"{module}: line {line}: {reason}")


@pytest.mark.parametrize("build, reason", [
    ("raise ValueError('no gains given')", "the law module failed: ValueError: no gains given"),
    ("import sys; sys.exit(3)", "the law module failed: called sys.exit(3)"),
])
def test_a_law_that_fails_to_build_is_one_line_naming_file_and_line(tmp_path, build, reason):
    """On main: a traceback from inside the user's build (or, for sys.exit, a silent exit 3)."""
    name = f"law_{tmp_path.name[-12:].replace('-', '_')}"
    module = _law_module(tmp_path, name, build)
    line = module.read_text().splitlines().index(f"    {build}") + 1
    out = tmp_path / "x.h5"
    for command in (["validate"], ["run", "--out", out]):
        r = _run("--law-module", module, *command[:1], _law_config(tmp_path, name), *command[1:])
        _one_line(r, f"{module}: line {line}: {reason}")
    assert not out.exists()


# -------------------------------------------------------------- group 6: the API given wrong types


def _api_calls(tmp_path: Path):
    cfg = rcsim.load_config(CONFIGS / "fc1_avsc.yaml").with_updates({"duration_s": 0.05})
    return {
        "Config.with_updates(): updates must be a mapping": lambda: cfg.with_updates([("duration_s", 1.0)]),
        "Config.with_updates(): updates must be keyed by dotted-key": lambda: cfg.with_updates({1: 2.0}),
        "load_config(): path must be a path": lambda: rcsim.load_config(3),
        "load_case(): config must be a path": lambda: rcsim.load_case(3),
        "run(): config must be a path": lambda: rcsim.run(None),
        "run(): out must be a path": lambda: rcsim.run(cfg, out=3),
        "write_result(): result must be a Result": lambda: rcsim.write_result(cfg, tmp_path / "x.h5"),
        "write_result(): path must be a path": lambda: rcsim.write_result(rcsim.run(cfg), 3),
        "read_result(): path must be a path": lambda: rcsim.read_result(None),
        "read_sweep(): path must be a path": lambda: rcsim.read_sweep(3),
        "read_rolls(): path must be a path": lambda: rcsim.read_rolls(3),
        "write_rolls(): rolls must be SteadyRolls": lambda: rcsim.write_rolls(3, tmp_path / "r.h5"),
        "load_spec(): path must be a path": lambda: rcsim.load_spec(3),
        "gamma_plan(): base_config must be a path": lambda: rcsim.gamma_plan(3, {1: "1"}),
        "gamma_plan(): gammas must be a mapping": lambda: rcsim.gamma_plan(CONFIGS / "fc1_avsc.yaml", [1, 2]),
        "run_sweep(): plan must be a Plan": lambda: rcsim.run_sweep(3, tmp_path / "s.h5"),
        "load_campaign(): path must be a path": lambda: rcsim.load_campaign(3),
        "run_campaign(): plan must be a CampaignPlan": lambda: rcsim.run_campaign(3, tmp_path / "c"),
        "trim(): c must be an Aircraft": lambda: rcsim.trim("fc1", [0.0, 0.0, 0.0]),
        "steady_rolls(): aircraft must be an Aircraft": lambda: rcsim.steady_rolls("fc1", delta_e=-0.05),
        "roll_diagrams(): delta_e_values must be a sequence": lambda: rcsim.roll_diagrams(
            rcsim.flight_condition("fc1"), -0.05),
        "flight_condition(): name must be a flight condition's name": lambda: rcsim.flight_condition(3),
        "load_parameter_file(): path must be a path": lambda: rcsim.load_parameter_file(3),
        "build_case(): cfg must be a validated Config": lambda: rcsim.build_case(3),
        "simulate(): case must be a Case": lambda: rcsim.simulate(cfg),
        "load_law_module(): path must be a path": lambda: rcsim.load_law_module(3),
        "sdu(): B and gamma must be arrays of numbers": lambda: rcsim.sdu("B", [1, 1, 1]),
    }


def test_the_api_given_wrong_types_names_the_parameter(tmp_path):
    """On main: AttributeError ('list' object has no attribute 'items', 'Config' object has no
    attribute 'config_yaml', ...) or pathlib's TypeError, which names no parameter."""
    for message, call in _api_calls(tmp_path).items():
        with pytest.raises(TypeError, match=message.replace("(", r"\(").replace(")", r"\)")):
            call()
    assert list(tmp_path.iterdir()) == []


def test_a_missing_signal_names_the_signals_there_are(stored):
    """On main: ``KeyError: 'nope'``."""
    with pytest.raises(KeyError, match=r"short has no signal 'nope' \(signals: .*phi"):
        rcsim.read_result(stored)["nope"]


def _package_files() -> dict[str, int]:
    from rcsim.io.store import PACKAGE_DIR

    return {str(p.relative_to(PACKAGE_DIR)): p.stat().st_mtime_ns for p in (PACKAGE_DIR / "data").rglob("*")}


def test_tuning_a_packaged_config_never_writes_into_the_package(tmp_path):
    """On main the documented ``rcsim tune configs/fc1_vsc_nominal.yaml --over ...`` wrote (or,
    as the shipped ``fc1_vsc_nominal_tuned.yaml`` exists, refused to write without --force) beside
    the base config: into ``rcsim/data/configs``, which ``configs/`` links to."""
    before = _package_files()
    out = tmp_path / "o"
    base = CONFIGS / "fc1_vsc_nominal.yaml"
    r = _run("tune", base, "--grid", "--over", "controller.K=2,200", "--set", "duration_s=0.5", "--out", out,
             "-j", "1")
    assert r.exit_code == 0, r.output
    assert f"wrote {out / 'fc1_vsc_nominal_tuned.yaml'}" in r.output
    assert rcsim.load_config(out / "fc1_vsc_nominal_tuned.yaml").controller.K == [200.0] * 3
    from rcsim.io.config import packaged_configs_dir

    for where in (["--configs-dir", CONFIGS], ["--configs-dir", packaged_configs_dir()],
                  ["--configs-dir", tmp_path / "c", "--out", CONFIGS / "tuning"]):
        r = _run("tune", base, "--grid", "--over", "controller.K=2,200", "--out", out, *where, "--force")
        _one_line(r, "is inside the rcsim package", "tuning never writes there")
        r = _run("tune", base, "--over", "controller.K=2:200", "--out", out, *where, "--force")  # protocol
        _one_line(r, "is inside the rcsim package", "tuning never writes there")
    assert _package_files() == before


def test_a_tuned_config_elsewhere_keeps_its_parameter_file(tmp_path):
    """A base config's relative ``parameter_file`` still names the same file from the output."""
    (tmp_path / "base").mkdir()
    (tmp_path / "base" / "ac.yaml").write_text((CONFIGS.parent / "rcsim" / "data" / "fc1.yaml").read_text())
    base = write_yaml(tmp_path / "base" / "vsc.yaml", (CONFIGS / "fc1_vsc_nominal.yaml").read_text().replace(
        "\nflight_condition: fc1", "\nparameter_file: ac.yaml", 1))
    r = _run("tune", base, "--grid", "--over", "controller.K=2,200", "--set", "duration_s=0.5", "--out",
             tmp_path / "o", "-j", "1")
    assert r.exit_code == 0, r.output
    tuned = rcsim.load_config(tmp_path / "o" / "vsc_tuned.yaml")
    assert Path(tuned.parameter_file) == (tmp_path / "base" / "ac.yaml").resolve()
