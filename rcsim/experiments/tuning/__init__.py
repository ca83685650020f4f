"""Tuning every law by one procedure (``rcsim tune``, docs/tuning.md): a tuning file (data) ->
sweep plans -> the sweep engine -> a pure selection -> tuned configs and a report.

- :mod:`.spec`: the tuning file (pydantic): the laws, their free gains, the procedure, matches;
- :mod:`.select`: the procedure (objective, constraints, the rule among equals), the
  :class:`~.select.Landscape` of a sweep and :func:`~.select.select` (pure);
- :mod:`.plan`: a tuning file (or one config and ``--over``) -> one sweep plan per law;
- :mod:`.engine`: :func:`~.engine.tune` runs the sweeps, selects, writes;
- :mod:`.outcome`, :mod:`.report`, :mod:`.configs`: the results, their words, the tuned configs;
- :mod:`.check`: ``--check``, the shipped tuned configs against ``rcsim/data/tuned.json``.
"""
