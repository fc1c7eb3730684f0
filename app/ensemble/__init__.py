"""Ensembles: many runs with perturbed forcing, summed up as probabilities and ranges.

``bloomfront ensemble`` runs the members of a scenario's ``[ensemble]`` section on a
dask.distributed cluster (a LocalCluster by default, or a remote scheduler) and writes the
probability of cover per output time and quantiles of arrival times and areas.

- :mod:`app.ensemble.perturb`: each member's perturbations, from a SeedSequence;
- :mod:`app.ensemble.member`: one member, from a small picklable set-up;
- :mod:`app.ensemble.run`: the members, serially or on dask, with retries;
- :mod:`app.ensemble.outputs`: what the ensemble writes;
- :mod:`app.ensemble.command`: the ``bloomfront ensemble`` command.
"""

from app.ensemble.run import EnsembleResult, build_base, run_ensemble, run_members

__all__ = ["EnsembleResult", "build_base", "run_ensemble", "run_members"]
