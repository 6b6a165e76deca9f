"""Parameter sweeps over scenario keys, run by the compiled batch engine.

* :mod:`.spec` -- the sweep file: grids, random / Latin-hypercube / Sobol
  samples, Monte-Carlo tolerances;
* :mod:`.plan` -- swept SI values to kernel parameter rows;
* :mod:`.chunks` -- one chunk of runs to a table of rows;
* :mod:`.store` -- chunk files, resume and ``results.parquet``;
* :mod:`.runner` / :mod:`.dask_exec` -- in-process, LocalCluster or a Dask cluster.
"""

from .spec import SweepSpec, load_sweep

__all__ = ["SweepSpec", "load_sweep", "run_sweep"]


def run_sweep(*args, **kwargs):
    """See :func:`reliefsim.sweep.runner.run_sweep`."""
    from .runner import run_sweep as _run

    return _run(*args, **kwargs)
