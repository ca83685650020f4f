"""Start-up: ``import rcsim`` and ``rcsim --help`` load none of the numerical core, plotting or
scipy's optimisers (each command imports what it needs when it runs). Checked in a fresh
process by the modules it has loaded, not by wall time."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from conftest import CONFIGS

HEAVY = ("casadi", "matplotlib", "scipy", "scipy.optimize", "h5py", "rcsim.laws", "rcsim.sim.closedloop",
         "rcsim.sim.codegen", "yaml", "rich.progress", "rich.table", "rich.markdown")
"""Not needed to start or to print help: the numerical core, plotting, scipy, HDF5, YAML and
the progress bars (about 55 ms of the help's import, read only where a file is read or a sweep
shows its progress), rich's tables (14 ms; a command imports them when it prints one), and
rich's markdown (about 0.1 s, which typer's rich help would import; rcsim's help is plain
text)."""

PROBE = ("import json, sys\n{code}\n"
         "print(json.dumps(sorted(m for m in {heavy!r} if m in sys.modules)))\n")


def _loaded(code: str) -> list[str]:
    out = subprocess.run([sys.executable, "-P", "-c", PROBE.format(code=code, heavy=HEAVY)],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("code", [
    "import rcsim",
    "from rcsim.cli import app",
    "import contextlib, io\nfrom rcsim.cli import app\nwith contextlib.suppress(SystemExit), "
    "contextlib.redirect_stdout(io.StringIO()):\n    app(['--help'])",
    "import contextlib, io\nfrom rcsim.cli import app\nwith contextlib.suppress(SystemExit), "
    "contextlib.redirect_stdout(io.StringIO()):\n    app(['sweep', '--help'])",
])
def test_import_and_help_load_nothing_heavy(code):
    assert _loaded(code) == []


def test_a_name_of_the_api_loads_its_module_on_first_use():
    loaded = _loaded("import rcsim\nrcsim.validate_config")
    assert "casadi" in loaded and "rcsim.laws" in loaded  # the config schema is the registered laws'
    assert "matplotlib" not in loaded and "scipy.optimize" not in loaded


def test_every_public_name_resolves():
    import rcsim

    for name in rcsim.__all__:
        assert getattr(rcsim, name) is not None, name
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        rcsim.nope  # noqa: B018


def test_the_console_script_leaves_its_objects_to_the_operating_system():
    """``main`` freezes what is alive when the command ends (the interpreter's final
    collections then skip it: 0.16-0.22 s of a warm run, 0.03 s frozen): the frozen count is
    the objects the imports made, not zero. A run through ``main`` still writes its whole
    result (the signal and file-size tests run the console script)."""
    code = ("import contextlib, gc, io, sys\nsys.argv = ['rcsim', '--help']\nfrom rcsim.cli import main\n"
            "with contextlib.suppress(SystemExit), contextlib.redirect_stdout(io.StringIO()):\n    main()\n"
            "print(gc.get_freeze_count())\n")
    out = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert int(out.stdout.strip().splitlines()[-1]) > 10_000


def test_plotting_a_run_leaves_pyplot_and_the_backend_alone(tmp_path):
    """``plot_results`` (``rcsim plot RUN.h5``) draws on the object API: it imports no
    pyplot and leaves the backend the process had, a notebook's included (importing
    rcsim.plotting.runs once called ``matplotlib.use("Agg")``, hidden global state)."""
    code = ("import json, sys, matplotlib\nmatplotlib.use('svg')\nimport rcsim\n"
            "from rcsim.plotting.runs import plot_results\n"
            f"r = rcsim.run({str(CONFIGS / 'fc1_avsc.yaml')!r})\n"
            f"files = plot_results([r], {str(tmp_path)!r})\n"
            "print(json.dumps([len(files), 'matplotlib.pyplot' in sys.modules, matplotlib.get_backend()]))\n")
    out = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    n, pyplot, backend = json.loads(out.stdout.strip().splitlines()[-1])
    assert n >= 1 and not pyplot and backend == "svg"
