"""``rcsim tune --check``: the shipped tuned configs reproduce the metrics their tuning recorded
(``rcsim/data/tuned.json``), within ``rcsim reproduce --check``'s tolerance."""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path
from typing import Any

from ...base.errors import InputError
from ...io.config import load_config, packaged_configs_dir
from ...io.store import write_bytes
from ..sweeps.engine import run_point
from .select import STIFFNESS

EXPECTED_RTOL, EXPECTED_ATOL = 1e-4, 1e-5
"""The tolerance a tuned config's rerun must meet, as ``rcsim reproduce --check``'s:
|now - expected| <= atol + rtol |expected|."""


def expected_tuned_path() -> Path:
    """``rcsim/data/tuned.json``: what the shipped tuned configs must reproduce."""
    return Path(str(resources.files("rcsim").joinpath("data", "tuned.json")))


def read_expected(path: str | Path) -> dict[str, Any]:
    p = Path(path)
    try:
        data = json.loads(p.read_text())
    except FileNotFoundError:
        raise InputError(p, None, "expected-values file not found") from None
    except json.JSONDecodeError as exc:
        raise InputError(p, None, f"malformed JSON: {exc.msg}") from None
    if not isinstance(data, dict) or not isinstance(data.get("configs"), dict):
        raise InputError(p, "configs", "expected a mapping of config files to their metrics")
    return data


def measure(config: Path) -> dict[str, float]:
    """Run ``config`` as a sweep runs it: every metric and the stiffness."""
    cfg = load_config(config)
    r = run_point(0, cfg)
    return {**r.metrics, STIFFNESS: r.stiffness_per_s, "completed": float(r.status.value == "completed")}


def drifts(expected: dict[str, Any], configs_dir: Path) -> list[str]:
    """One line per figure of ``expected`` that a rerun of its config misses (empty: none)."""
    rtol, atol = float(expected.get("rtol", EXPECTED_RTOL)), float(expected.get("atol", EXPECTED_ATOL))
    out = []
    for name, entry in expected["configs"].items():
        path = configs_dir / name
        if not path.is_file():
            out.append(f"{name}: config not found in {configs_dir}")
            continue
        now = measure(path)
        if not now["completed"]:
            out.append(f"{name}: the run did not complete")
        for k, v in entry.get("metrics", {}).items():
            got = now.get(k)
            if v is None or got is None:
                if not (v is None and (got is None or not math.isfinite(got))):
                    out.append(f"{name}.{k}: expected {v}, got {got}")
                continue
            if not abs(got - v) <= atol + rtol * abs(v):
                out.append(f"{name}.{k}: expected {v:.6g}, got {got:.6g}")
    return out


def check_tuned(expected_path: Path | None = None, configs_dir: Path | None = None) -> list[str]:
    """Rerun every config ``expected_path`` (default :func:`expected_tuned_path`) lists, from
    ``configs_dir`` (default the packaged configs), and return the drifts."""
    expected = read_expected(expected_path or expected_tuned_path())
    if configs_dir is not None and not Path(configs_dir).is_dir():
        raise InputError(configs_dir, None, "the configs directory is not a directory"
                         if Path(configs_dir).exists() else "the configs directory does not exist")
    return drifts(expected, configs_dir or packaged_configs_dir())


def update_expected(tuned_json: Path, path: Path | None = None) -> Path:
    """Merge a tuning's (or a protocol's) ``tuned.json`` into the expected-values file (a
    reviewed act): its configs' entries replace those of the same name, the others are kept
    (the shipped file holds the grid procedure's and the protocol's configs)."""
    keys = ("command", "created", "git_commit")

    def stamped(file: dict[str, Any], new: bool) -> dict[str, Any]:
        """Each entry with its provenance: a new file's own, or what an older entry kept."""
        own = {k: file[k] for k in keys if file.get(k) is not None}
        return {name: ({**entry, **own} if new else {**own, **entry}) for name, entry in
                file["configs"].items()}

    data = read_expected(tuned_json)
    target = path or expected_tuned_path()
    configs = stamped(read_expected(target), new=False) if target.is_file() else {}
    configs.update(stamped(data, new=True))
    merged = {"rtol": data.get("rtol", EXPECTED_RTOL), "atol": data.get("atol", EXPECTED_ATOL),
              "configs": configs}
    return write_bytes(target, json.dumps(merged, indent=1) + "\n", force=True)


__all__ = ["check_tuned", "drifts", "expected_tuned_path", "measure", "read_expected", "update_expected"]
