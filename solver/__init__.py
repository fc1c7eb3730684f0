"""The level-set model of floating patches on a pyvista.ImageData (paper section V).

A patch is the region phi <= 0 of a signed distance phi; its edge grows along its normal and
drifts, with land and islands as solid walls.

>>> import numpy as np, solver
>>> domain = solver.Domain(np.zeros((64, 64), dtype=bool), spacing=10.0)
>>> sim = solver.Simulation(domain, solver.seeds_to_phi(domain, [(320.0, 320.0, 50.0)]),
...                         growth=0.01, drift=(0.005, 0.0))
>>> sim.advance(3600.0)  # doctest: +SKIP

Choices, and why (docs/model.md has the model, its numbers and its limits):

- Each step is split (Strang): half the growth, the drift, the other half. Growth is the
  Godunov upwind scheme with ENO slopes (the Eikonal front's own discretisation: no
  interpolation, so no diffusion, and fronts run through channels one cell wide).
- The drift is semi-Lagrangian (equation 5), midpoint backtrace, interpolated by a cubic
  B-spline on prefiltered coefficients: Catmull-Rom's leading error is odd in the foot's
  cell fraction, a phase error that steps add up; the B-spline has none. The paper's
  bilinear scheme stays available (``scheme="bilinear"``).
- A patch is the intersection of ``phi <= 0`` with the water: phi is kept at least the
  signed distance to the shore, so land is never covered, and a patch covering the water
  up to the shore ends on the wall face; land holds clear water as far as it is.
- Walls: the paper's rule (``walls="paper"``), or by default the congestion model on top
  of it: a patch touching land is a mat that the drift cannot push into the land (the
  drift projected on it, p >= 0, no flux through the wall faces), guarded by an area
  record, so scum driven onto a shore piles up along it and leaves it whole.
- The outer band is redistanced when it drifts from a distance; values within three cells
  of the front are never moved (redistancing rounds thin filaments).
- The step is CFL-limited by the drift in the band only, and ``advance`` keeps its steps
  equal, so how a run is cut into calls does not change it.
- Kernels are numba ``@njit(cache=True)``, run on every core over the band's tiles.
"""

from __future__ import annotations

from ._distance import reinitialize, seeds_to_phi, signed_distance
from ._domain import Domain
from ._errors import SolverError
from ._simulation import Scheme, Simulation, Walls

__all__ = [
    "Domain",
    "Scheme",
    "Simulation",
    "SolverError",
    "Walls",
    "reinitialize",
    "seeds_to_phi",
    "signed_distance",
]
