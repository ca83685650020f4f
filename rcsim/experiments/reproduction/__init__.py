"""The reproduction of the paper as data and pure functions (``rcsim reproduce`` orchestrates
them in :mod:`rcsim.experiments.reproduce`):

- :mod:`.tables`: ``rcsim/data/reproduction.yaml`` (cases, figures, reported quantities, prose
  templates), validated by pydantic with one-line errors;
- :mod:`.templates`: references, templates and expressions, and the stray-number check that
  keeps the prose tied to measurements;
- :mod:`.scoring`: results -> rows with verdicts, the gamma readings, the notes and their
  premises (:func:`.scoring.score` for any set of results);
- :mod:`.render`: the figure tasks and the worker processes that draw them; :mod:`.png` writes
  their files;
- :mod:`.fig1_rolls` and :mod:`.fig1_threshold`: Fig. 1 read through its steady rolls, and near
  the open loop's jump threshold (they run simulations);
- :mod:`.readings_search` and :mod:`.readings_report`: the readings search's table, analysis
  (including the chance of an explanation) and report, pure.

The measurements themselves are :func:`rcsim.sim.metrics.measurements`.
"""
