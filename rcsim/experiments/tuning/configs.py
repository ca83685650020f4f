"""Tuned configs: the base config's own YAML with the chosen gains (and the tuning's ``fixed``
keys) set, a header comment saying how it was tuned, written atomically and checked to resolve
to exactly the config the sweep ran."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from ...base.dotted import split_key
from ...base.errors import ConfigError, RcsimError
from ...base.yamlio import read_yaml
from ...io.config import Config, config_to_yaml, load_config
from ...io.store import atomic_write


def _set(data: dict, key: str, value: Any) -> None:
    """Set dotted ``key`` in the mapping ``data``, creating missing mappings on the way."""
    parts = split_key(key)
    node: Any = data
    for n, part in enumerate(parts):
        last = n == len(parts) - 1
        if last:
            node[part] = value
        elif isinstance(part, int):
            node = node[part]
        else:
            if not isinstance(node.get(part), dict | list):
                node[part] = {}
            node = node[part]


def config_text(base_path: Path, updates: Mapping[str, Any], description: str, header: Sequence[str],
                target_dir: Path | None = None) -> str:
    """The base config's YAML with ``updates`` (dotted key -> value) applied and ``description``,
    below ``header`` as comment lines; a relative ``parameter_file`` is rewritten relative to
    ``target_dir``, where the text will be written (default: beside the base config)."""
    data = read_yaml(base_path, ConfigError)
    pf = data.get("parameter_file") if isinstance(data, dict) else None
    if target_dir is not None and isinstance(pf, str) and not Path(pf).is_absolute():
        resolved = (base_path.parent / pf).resolve()
        data["parameter_file"] = os.path.relpath(resolved, Path(target_dir).resolve())
    for key, value in updates.items():
        _set(data, key, value)
    data["description"] = description
    body = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=4096, allow_unicode=True)
    return "".join(f"# {line}".rstrip() + "\n" for line in header) + body


def outside_package(out_dir: Path, configs_dir: Path) -> None:
    """Refuse (a :class:`~rcsim.experiments.tuning.spec.TuningError` naming the directory) an
    output or configs directory inside the rcsim package, whose ``data/configs`` a checkout's
    ``configs/`` links to: tuning never rewrites the shipped configs; a tuned config is shipped
    by copying it there, a reviewed act."""
    from ...io.store import PACKAGE_DIR, inside_package
    from .spec import TuningError

    for where, option in ((out_dir, "--out"), (configs_dir, "--configs-dir")):
        if inside_package(where):
            raise TuningError(where, None, f"is inside the rcsim package ({PACKAGE_DIR}); tuning never "
                              f"writes there: name another {option} (to ship a tuned config, copy it "
                              "into rcsim/data/configs by hand)")


def _comparable(cfg: Config) -> str:
    return config_to_yaml(cfg.model_copy(update={"name": None, "description": ""}))


def write_config(path: Path, text: str, expected: Config, force: bool = False) -> Path:
    """Write ``text`` to ``path`` atomically, after checking that it loads as ``expected`` (apart
    from its name and description): a tuned config must reproduce the run it was chosen from."""

    def write(tmp: Path) -> None:
        tmp.write_text(text)
        got = load_config(tmp)
        if _comparable(got) != _comparable(expected):
            raise RcsimError(f"{path}: the tuned config does not resolve to the run it was chosen from "
                             "(an rcsim bug)")

    return atomic_write(path, write, force=force)


__all__ = ["config_text", "outside_package", "write_config"]
