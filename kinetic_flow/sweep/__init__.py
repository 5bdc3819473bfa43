"""Parameter sweeps: many scenes, run in parallel, aggregated into the paper's table and figures.

* :mod:`.spec`: the sweep file (base scene + groups of overrides), its
  validation and expansion into :class:`SweepEntry` objects keyed by a
  content hash (:func:`scene_key`);
* :mod:`.runner`: :func:`run_sweep` on local worker processes, in this
  process, or on a dask.distributed cluster (:mod:`.backends`); skip
  finished scenes, record failures, optional warm starts; :mod:`.worker`:
  what runs one scene;
* :mod:`.aggregate` and :mod:`.plots`: the table (CSV, netCDF) and the
  summary figures (Figs. 3b-c, 4a-c): ``kinetic_flow.sweep.aggregate.aggregate``.

Example
-------
>>> from kinetic_flow.sweep import default_sweep, run_sweep          # doctest: +SKIP
>>> spec = default_sweep().with_set(**{"numerics.resolution": "coarse"})   # doctest: +SKIP
>>> report = run_sweep(spec, "results/sweep-paper", workers=4)         # doctest: +SKIP
>>> report.counts, report.table_csv                                    # doctest: +SKIP
"""
from .runner import Outcome, SweepReport, is_finished, run_sweep, warm_key
from .spec import SweepEntry, SweepGroup, SweepSpec, default_sweep, load_sweep, parse_sweep, scene_key
from .worker import run_entry, transfer_state

__all__ = ["SweepSpec", "SweepGroup", "SweepEntry", "load_sweep", "parse_sweep", "default_sweep", "scene_key",
           "run_sweep", "run_entry", "SweepReport", "Outcome", "is_finished", "transfer_state", "warm_key"]

