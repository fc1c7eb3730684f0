"""The numba kernels are cached on disk: a new process does not compile them again."""

from __future__ import annotations

import json
import subprocess
import sys

from numba.core.dispatcher import Dispatcher

from solver import _kernels, _reinit

RUN = """
import json, numpy as np, solver
from numba.core.dispatcher import Dispatcher
from solver import _kernels, _reinit
domain = solver.Domain(np.zeros((40, 40), dtype=bool), 1.0)
sim = solver.Simulation(domain, solver.seeds_to_phi(domain, [(20.0, 20.0, 5.0)]),
                        growth=0.1, drift=(0.2, 0.0))
sim.advance(5.0)
sim.reinitialize()
sim.covered_area()
stats = {}
for mod in (_kernels, _reinit):
    for name, f in vars(mod).items():
        if isinstance(f, Dispatcher) and f.signatures:
            stats[name] = (sum(f.stats.cache_hits.values()), sum(f.stats.cache_misses.values()))
print(json.dumps(stats))
"""


def _dispatchers():
    for mod in (_kernels, _reinit):
        for name, f in vars(mod).items():
            if isinstance(f, Dispatcher):
                yield name, f


def test_every_kernel_asks_for_the_disk_cache():
    kernels = dict(_dispatchers())
    assert len(kernels) > 10
    for name, f in kernels.items():
        assert f._cache.__class__.__name__ == "FunctionCache", name


def test_a_second_process_loads_the_kernels_instead_of_compiling():
    exec(RUN, {})  # here: compile what is not cached yet, and write it to the cache
    out = subprocess.run([sys.executable, "-c", RUN], capture_output=True, text=True,
                         check=True, timeout=120)
    stats = json.loads(out.stdout.strip().splitlines()[-1])
    assert {"advect", "grow", "drift_velocity", "reinit_tiles", "covered_area"} <= stats.keys()
    missed = {name: s for name, s in stats.items() if s[1]}
    assert not missed, f"compiled again in a new process: {missed}"
    assert all(hits > 0 for hits, _ in stats.values())

