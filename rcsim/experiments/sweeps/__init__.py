"""Parameter sweeps: a base config, the keys to vary, many runs, one HDF5 file.

One module per job:

- :mod:`.values`: the value grammar (``start:stop:lin|log:n``, lists) and axis labels;
- :mod:`.plan`: the sweep spec (pydantic) and the :class:`~.plan.Plan`, every run's config
  validated before any run starts (:func:`~.plan.load_spec`, :func:`~.plan.gamma_plan`);
- :mod:`.records`: the per-run record and its columns in the sweep file;
- :mod:`.journal`: the crash-safe journal of finished runs (``--resume``);
- :mod:`.engine`: running a plan on an executor (:func:`~.engine.run_sweep`).

The sweep file itself (format ``rcsim-sweep/1``, :func:`rcsim.io.sweep_file.read_sweep`) is
storage and lives in :mod:`rcsim.io.sweep_file`, below the plots that draw it.
"""
