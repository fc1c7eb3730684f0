"""Bad input: SolverError (a ValueError) naming the argument and the value."""

from __future__ import annotations

import numpy as np
import pytest

import solver
from solver import SolverError


@pytest.fixture
def domain():
    solid = np.zeros((20, 30), dtype=bool)
    solid[:, 25:] = True
    return solver.Domain(solid, 2.0, origin=(100.0, 0.0))


@pytest.fixture
def phi0(domain):
    return solver.seeds_to_phi(domain, [(130.0, 20.0, 5.0)])


def test_solver_error_is_a_value_error():
    assert issubclass(SolverError, ValueError)


@pytest.mark.parametrize(
    "solid",
    [np.zeros((4, 4), dtype=int), np.zeros((4, 4, 2), dtype=bool), np.zeros(8, dtype=bool)],
)
def test_solid_must_be_2d_bool(solid):
    with pytest.raises(SolverError, match="solid must be a 2D bool array"):
        solver.Domain(solid, 1.0)


@pytest.mark.parametrize("spacing", [0.0, -1.0, (1.0, 0.0), np.nan, (1.0, 2.0, 3.0)])
def test_spacing_must_be_positive(spacing):
    with pytest.raises(SolverError, match="spacing must be"):
        solver.Domain(np.zeros((4, 4), dtype=bool), spacing)
    with pytest.raises(SolverError, match="spacing must be"):
        solver.signed_distance(np.zeros((4, 4), dtype=bool), spacing)


def test_phi0_of_the_wrong_shape(domain):
    with pytest.raises(SolverError, match=r"phi0 must have the domain's shape \(20, 30\).*"
                       r"\(30, 20\)"):
        solver.Simulation(domain, np.zeros((30, 20)))


def test_phi0_with_nan(domain, phi0):
    phi0[3, 3] = np.nan
    with pytest.raises(SolverError, match="phi0 must be a real array without NaN"):
        solver.Simulation(domain, phi0)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_growth_must_be_finite(domain, phi0, bad):
    with pytest.raises(SolverError, match="growth must be finite everywhere, found"):
        solver.Simulation(domain, phi0, growth=bad)
    field = np.zeros(domain.shape)
    field[5, 5] = bad
    with pytest.raises(SolverError, match="growth must be finite everywhere"):
        solver.Simulation(domain, phi0, growth=field)


def test_growth_array_of_the_wrong_shape(domain, phi0):
    with pytest.raises(SolverError, match=r"growth must be a float or an array of the grid's "
                       r"shape \(20, 30\), got shape \(3, 3\)"):
        solver.Simulation(domain, phi0, growth=np.zeros((3, 3)))


@pytest.mark.parametrize("drift", [(np.nan, 0.0), (0.0, np.inf)])
def test_drift_must_be_finite(domain, phi0, drift):
    with pytest.raises(SolverError, match=r"drift u[xy] must be finite everywhere, found"):
        solver.Simulation(domain, phi0, drift=drift)


def test_drift_array_with_nan(domain, phi0):
    ux = np.zeros(domain.shape)
    ux[2, 2] = np.nan
    with pytest.raises(SolverError, match="drift ux must be finite everywhere, found nan"):
        solver.Simulation(domain, phi0, drift=(ux, np.zeros(domain.shape)))


@pytest.mark.parametrize("drift", [(1.0, 2.0, 3.0), 5.0, "east"])
def test_drift_must_be_a_pair(domain, phi0, drift):
    with pytest.raises(SolverError, match="drift"):
        solver.Simulation(domain, phi0, drift=drift)


def test_drift_callable_returning_the_wrong_shape(domain, phi0):
    sim = solver.Simulation(domain, phi0, drift=lambda t: (np.zeros((4, 4)), np.zeros((4, 4))))
    with pytest.raises(SolverError, match=r"drift\(0\) ux must be a float or an array of the "
                       r"grid's shape \(20, 30\), got shape \(4, 4\)"):
        sim.step()


def test_drift_callable_returning_three_values(domain, phi0):
    sim = solver.Simulation(domain, phi0, drift=lambda t: (1.0, 2.0, 3.0))
    with pytest.raises(SolverError, match=r"drift\(0\) must be a pair \(ux, uy\)"):
        sim.advance(10.0)


def test_drift_callable_returning_nan(domain, phi0):
    sim = solver.Simulation(domain, phi0, drift=lambda t: (0.1, np.nan if t > 5 else 0.0))
    with pytest.raises(SolverError, match=r"drift\(.*\) uy must be finite"):
        sim.advance(60.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"cfl": 0.0}, "cfl must be in"),
        ({"cfl": 11.0}, "cfl must be in"),
        ({"reinit_every": -1}, "reinit_every must be an int >= 0"),
        ({"reinit_every": 2.5}, "reinit_every must be an int >= 0"),
        ({"scheme": "quintic"}, "scheme must be one of"),
        ({"max_dt": 0.0}, "max_dt must be"),
    ],
)
def test_bad_numerical_settings(domain, phi0, kwargs, match):
    with pytest.raises(SolverError, match=match):
        solver.Simulation(domain, phi0, **kwargs)


def test_bad_step_and_duration(domain, phi0):
    sim = solver.Simulation(domain, phi0, growth=0.1)
    with pytest.raises(SolverError, match="dt must be a finite number of seconds > 0, got -1"):
        sim.step(-1.0)
    with pytest.raises(SolverError, match="duration must be a finite number of seconds >= 0"):
        sim.advance(np.inf)


@pytest.mark.parametrize(
    ("seed", "match"),
    [
        ((50.0, 20.0, 5.0), r"seed \(50.0, 20.0\) is outside the domain"),
        ((130.0, 45.0, 5.0), r"seed \(130.0, 45.0\) is outside the domain"),
        ((156.0, 20.0, 5.0), r"seed \(156.0, 20.0\) is on land"),
        ((130.0, 20.0, 0.0), "seed radius must be > 0"),
    ],
)
def test_bad_seeds(domain, seed, match):
    with pytest.raises(SolverError, match=match):
        solver.seeds_to_phi(domain, [seed])


def test_seeds_must_be_triples(domain):
    with pytest.raises(SolverError, match=r"seeds must be a non-empty list of \(x, y, radius\)"):
        solver.seeds_to_phi(domain, [(1.0, 2.0)])
    with pytest.raises(SolverError, match="seeds must be a non-empty list"):
        solver.seeds_to_phi(domain, [])


def test_domain_must_be_a_domain(phi0):
    with pytest.raises(SolverError, match="domain must be a solver.Domain"):
        solver.Simulation(np.zeros((20, 30), dtype=bool), phi0)


def test_reinitialize_bad_input():
    with pytest.raises(SolverError, match="phi must be a 2D array"):
        solver.reinitialize(np.zeros(5), 1.0)
    with pytest.raises(SolverError, match="width must be > 0 cells"):
        solver.reinitialize(np.zeros((5, 5)), 1.0, width=0.0)


def test_nearest_point_is_the_point_a_seed_takes():
    domain = solver.Domain(np.zeros((4, 5), dtype=bool), spacing=(10.0, 20.0), origin=(100.0, 0.0))
    assert domain.nearest_point(100.0, 0.0) == (0, 0)
    assert domain.nearest_point(114.9, 29.0) == (1, 1)
    assert domain.nearest_point(140.0, 60.0) == (3, 4)
    assert domain.nearest_point(99.0, 0.0) is None
    assert domain.nearest_point(100.0, 61.0) is None
