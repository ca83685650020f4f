"""The repository is self-contained: a fresh clone builds, tests and documents itself, and the
packaged rcsim finds its own data from any working directory."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest
from conftest import ROOT

import rcsim
from rcsim.experiments import reproduce as rp
from rcsim.io.config import load_config, packaged_configs_dir

# A path into a sibling ``shared`` directory, written any of the ways Python or prose would.
_OUTSIDE = re.compile(r"\.\./shared|parent\s*/\s*[\"']shared[\"']|parents\[\d\]\s*/\s*[\"']shared[\"']")


def _tracked_files() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [ROOT / line for line in out.splitlines() if line]


def test_no_tracked_file_reaches_outside_the_repository():
    offenders = []
    for path in _tracked_files():
        if path.is_symlink() or not path.is_file() or path.suffix in (".png", ".h5"):
            continue
        text = path.read_text(errors="replace")
        if path == Path(__file__).resolve():
            continue  # this test names the pattern it looks for
        offenders += [f"{path.relative_to(ROOT)}:{n}" for n, line in enumerate(text.splitlines(), 1)
                      if _OUTSIDE.search(line)]
    assert offenders == []


def test_ci_never_touches_the_developers_venv():
    script = "\n".join(line for line in (ROOT / ".ci" / "run").read_text().splitlines()
                       if not line.lstrip().startswith("#"))
    assert not re.search(r"(^|[\s/\"'])\.venv\b", script), ".ci/run must use a CI-only environment"


def test_reproduce_finds_the_paper_configs_from_any_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    configs = rp.default_configs_dir()
    assert configs == packaged_configs_dir()
    assert Path(rcsim.__file__).resolve().parent in configs.resolve().parents
    for case in rp.CASES.values():
        load_config(configs / case.config)


def test_the_repository_configs_are_the_packaged_ones():
    """``configs/`` is a link to the package's copy: one set of files, two paths."""
    assert (ROOT / "configs").resolve() == (ROOT / "rcsim" / "data" / "configs").resolve()
