"""HDF5 storage of a steady-roll diagram (format ``rcsim-rolls/1``), written atomically.

Layout::

    /                         attrs: format, kind = "rolls", name, aircraft, flight_condition_label,
                                     provenance, alpha0 (rad), parameter, parameter_units,
                                     parameter_range (2,), rcsim_version, git_commit and
                                     git_dirty (from a source checkout only), created, wall_s, points
    /branches/<k>/            k = 0, 1, ...: one connected branch, ordered by arclength
        p, q, r               (m,) rad/s        steady roll rates
        alpha, beta           (m,) rad
        delta_a, delta_e, delta_r   (m,) rad    controls (the continued one varies)
        parameter             (m,) the continued control or coefficient (its units)
        arclength             (m,) mixed (rad, rad/s)
        stable                (m,) bool         all eigenvalues of the rate model's A in Re < 0
        eigenvalues           (m, 5) complex, 1/s
        point_type            (m,) int8         0 regular, 1 fold, 2 stability change, 3 range end
                              attrs: stops (backward, forward), start (index of the trim point)
    /folds/                   one entry per fold: the same eight datasets, parameter,
                              eigenvalues (n, 5), branch (n,), located (n,) bool
    /stability_changes/       the same, plus kind (n,) "real" or "hopf"

Every dataset carries a ``units`` attribute.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from ..base.clock import utc_now_iso
from ..base.errors import ResultFileError
from ..base.validation import path_argument, type_argument
from ..io.store import attr_value, code_provenance, open_rcsim_file, reading, write_hdf5
from .rolls import Branch, Point, SteadyRolls
from .trim import CONTROLS, RATE_STATES

FORMAT = "rcsim-rolls/1"
KIND = "rolls"
UNITS = {"p": "rad/s", "q": "rad/s", "r": "rad/s", "alpha": "rad", "beta": "rad",
         "delta_a": "rad", "delta_e": "rad", "delta_r": "rad", "stable": "1", "eigenvalues": "1/s",
         "point_type": "0 regular, 1 fold, 2 stability change, 3 range end", "branch": "index",
         "kind": "real or hopf", "arclength": "mixed (rad, rad/s)",
         "located": "1 (False: only interpolated, the location failed)"}
COLUMNS = ("p", "q", "r", "alpha", "beta", "delta_a", "delta_e", "delta_r")


def parameter_units(name: str) -> str:
    """``rad`` for a control or alpha0; coefficients keep the units of Eq. (1)'s terms."""
    return "rad" if name in (*CONTROLS, "alpha0") else "coefficient units (SPEC 3)"


def _put(g: h5py.Group, name: str, data, units: str) -> None:
    ds = g.create_dataset(name, data=np.asarray(data))
    ds.attrs["units"] = units


def _columns(g: h5py.Group, y: np.ndarray, delta: np.ndarray) -> None:
    for name in COLUMNS:
        col = (y[:, RATE_STATES.index(name)] if name in RATE_STATES else delta[:, CONTROLS.index(name)])
        _put(g, name, col, UNITS[name])


def _points(g: h5py.Group, points, param_units: str, with_kind: bool) -> None:
    y = np.array([p.y for p in points]).reshape(-1, 5)
    delta = np.array([p.delta for p in points]).reshape(-1, 3)
    _columns(g, y, delta)
    _put(g, "parameter", [p.mu for p in points], param_units)
    eig = np.array([p.eigenvalues for p in points], complex).reshape(-1, 5)
    _put(g, "eigenvalues", eig, UNITS["eigenvalues"])
    _put(g, "branch", np.array([p.branch for p in points], int), UNITS["branch"])
    _put(g, "located", np.array([p.located for p in points], bool), UNITS["located"])
    if with_kind:
        _put(g, "kind", np.array([p.kind for p in points], dtype=h5py.string_dtype()), UNITS["kind"])


def write_rolls(rolls: SteadyRolls, path: Path | str, force: bool = False, name: str | None = None) -> Path:
    """Write ``rolls`` to ``path`` atomically (refuses to overwrite unless ``force``)."""
    type_argument(rolls, SteadyRolls, "rolls", "write_rolls", "SteadyRolls (from rcsim.steady_rolls)")
    path = path_argument(path, "path", "write_rolls")
    units = parameter_units(rolls.parameter)

    def write(f: h5py.File) -> None:
        f.attrs.update({
            "format": FORMAT, "kind": KIND, "name": name or Path(path).stem,
            "aircraft": rolls.aircraft, "flight_condition_label": rolls.label,
            "provenance": rolls.provenance, "alpha0": rolls.alpha0, "parameter": rolls.parameter,
            "parameter_units": units, "parameter_range": np.array(rolls.mu_range),
            **code_provenance(),
            "created": utc_now_iso(),
            "wall_s": float(rolls.stats.get("wall_s", 0.0)), "points": int(rolls.stats.get("points", 0)),
        })
        branches = f.create_group("branches")
        for k, b in enumerate(rolls.branches):
            g = branches.create_group(str(k))
            _columns(g, b.y, b.delta)
            _put(g, "parameter", b.mu, units)
            _put(g, "arclength", b.s, UNITS["arclength"])
            _put(g, "stable", b.stable.astype(bool), UNITS["stable"])
            _put(g, "eigenvalues", b.eigenvalues.astype(complex), UNITS["eigenvalues"])
            _put(g, "point_type", b.point_type.astype(np.int8), UNITS["point_type"])
            g.attrs["stops"] = np.array(list(b.stops), dtype=h5py.string_dtype())
            g.attrs["start"] = int(b.start)
        _points(f.create_group("folds"), rolls.folds, units, with_kind=False)
        _points(f.create_group("stability_changes"), rolls.changes, units, with_kind=True)

    return write_hdf5(path, write, force)


def is_rolls_file(path: Path | str) -> bool:
    """Whether ``path`` is an HDF5 file in the ``rcsim-rolls`` format (False if missing)."""
    try:
        with h5py.File(path, "r") as f:
            found = attr_value(f.attrs.get("format", ""))
            return isinstance(found, str) and found == FORMAT
    except (OSError, ValueError):
        return False


def _read_points(g: h5py.Group, kinds: list[str] | None) -> tuple[Point, ...]:
    y = np.column_stack([g[k][()] for k in RATE_STATES]) if len(g["p"]) else np.zeros((0, 5))
    delta = np.column_stack([g[k][()] for k in CONTROLS]) if len(g["p"]) else np.zeros((0, 3))
    mu, eig, br = g["parameter"][()], g["eigenvalues"][()], g["branch"][()]
    located = g["located"][()] if "located" in g else np.ones(len(mu), bool)
    return tuple(Point(kinds[i] if kinds else "fold", int(br[i]), y[i], delta[i], float(mu[i]), eig[i],
                       bool(located[i])) for i in range(len(mu)))


def read_rolls(path: Path | str) -> SteadyRolls:
    """Read a file written by :func:`write_rolls`; a missing or foreign file is a
    :class:`~rcsim.base.errors.ResultFileError`."""
    path = path_argument(path, "path", "read_rolls")
    with open_rcsim_file(path, FORMAT, "rolls") as f, reading(path):
        return _read(f, path)


def _read(f: h5py.File, path: Path) -> SteadyRolls:
    for group in ("branches", "folds", "stability_changes"):
        if group not in f:
            raise ResultFileError(path, group, "missing")
    branches = []
    for k in sorted(f["branches"], key=int):
        g = f["branches"][k]
        branches.append(Branch(
            y=np.column_stack([g[n][()] for n in RATE_STATES]),
            delta=np.column_stack([g[n][()] for n in CONTROLS]),
            mu=g["parameter"][()], s=g["arclength"][()], eigenvalues=g["eigenvalues"][()],
            stable=g["stable"][()].astype(bool), point_type=g["point_type"][()],
            stops=tuple(attr_value(g.attrs["stops"])), start=int(g.attrs.get("start", 0))))
    kinds = [attr_value(k) for k in f["stability_changes"]["kind"][()]]
    a = {k: attr_value(v) for k, v in f.attrs.items()}
    return SteadyRolls(
        aircraft=a["aircraft"], label=a["flight_condition_label"], provenance=a["provenance"],
        alpha0=float(a["alpha0"]), parameter=a["parameter"],
        mu_range=tuple(float(v) for v in np.asarray(a["parameter_range"])),
        branches=tuple(branches), folds=_read_points(f["folds"], None),
        changes=_read_points(f["stability_changes"], kinds),
        stats={"wall_s": a.get("wall_s", 0.0), "points": a.get("points", 0),
               "name": a.get("name", path.stem), "created": a.get("created", "")})
