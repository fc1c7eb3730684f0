"""The level-set model of floating patches on a pyvista.ImageData (paper section V).

A patch is the region phi <= 0 of a signed distance phi; its edge grows along its normal and
drifts, with land and islands as solid walls.
"""

from __future__ import annotations

from ._distance import reinitialize, seeds_to_phi, signed_distance
from ._domain import Domain
from ._errors import SolverError
from ._simulation import Scheme, Simulation

__all__ = [
    "Domain",
    "Scheme",
    "Simulation",
    "SolverError",
    "reinitialize",
    "seeds_to_phi",
    "signed_distance",
]
