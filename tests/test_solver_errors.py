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
    with pytest.raises(
        SolverError,
        match=r"phi0 must have the domain's shape \(20, 30\).*"
        r"\(30, 20\)",
    ):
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
    with pytest.raises(
        SolverError,
        match=r"growth must be a float or an array of the grid's "
        r"shape \(20, 30\), got shape \(3, 3\)",
    ):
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
    with pytest.raises(
        SolverError,
        match=r"drift\(0\) ux must be a float or an array of the "
        r"grid's shape \(20, 30\), got shape \(4, 4\)",
    ):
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
        ({"cfl": 0.0}, r"cfl must be a finite number > 0 and <= 10, got 0.0"),
        ({"cfl": 11.0}, r"cfl must be a finite number > 0 and <= 10"),
        ({"cfl": "0.5"}, r"cfl must be a finite number"),
        ({"cfl": True}, r"cfl must be a finite number"),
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
    with pytest.raises(SolverError, match="width must be a finite number of cells > 0"):
        solver.reinitialize(np.zeros((5, 5)), 1.0, width=0.0)


def test_nearest_point_is_the_point_a_seed_takes():
    domain = solver.Domain(np.zeros((4, 5), dtype=bool), spacing=(10.0, 20.0), origin=(100.0, 0.0))
    assert domain.nearest_point(100.0, 0.0) == (0, 0)
    assert domain.nearest_point(114.9, 29.0) == (1, 1)
    assert domain.nearest_point(140.0, 60.0) == (3, 4)
    assert domain.nearest_point(99.0, 0.0) is None
    assert domain.nearest_point(100.0, 61.0) is None


def test_numpy_scalars_are_numbers(domain, phi0):
    sim = solver.Simulation(
        domain,
        phi0,
        growth=np.float32(0.01),
        cfl=np.float32(0.5),
        max_dt=np.float64(30.0),
        reinit_every=np.int64(2),
    )
    assert sim.cfl == pytest.approx(0.5)
    sim.advance(np.float32(60.0))
    assert sim.time == pytest.approx(60.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"growth": 1e30}, r"growth reaches 1e\+30 m/s, beyond the 1000 m/s"),
        ({"growth": -9999.0}, r"growth reaches 9999 m/s"),
        ({"drift": (1e30, 0.0)}, r"drift ux reaches 1e\+30 m/s"),
        ({"drift": (0.0, np.full((20, 30), 9999.0))}, r"drift uy reaches 9999 m/s"),
    ],
)
def test_speeds_beyond_any_drift_or_front_are_refused(domain, phi0, kwargs, match):
    with pytest.raises(SolverError, match=match):
        solver.Simulation(domain, phi0, **kwargs)


def test_a_drift_callable_that_jumps_mid_run_stops_the_run(domain, phi0):
    sim = solver.Simulation(domain, phi0, drift=lambda t: (1e12 if t > 30 else 0.1, 0.0))
    with pytest.raises(SolverError, match=r"drift\(.*\) ux reaches 1e\+12 m/s"):
        sim.advance(600.0)
    assert sim.time < 600.0


def test_advance_refuses_a_run_of_too_many_steps_before_stepping(domain, phi0):
    sim = solver.Simulation(domain, phi0, growth=0.01)
    before = sim.phi.copy()
    with pytest.raises(
        SolverError,
        match=r"the 1e\+300 s left would take .* steps, more than "
        r"the 1,000,000 one advance\(\) may take",
    ):
        sim.advance(1e300)
    assert sim.time == 0.0 and sim.steps == 0
    np.testing.assert_array_equal(sim.phi, before)
    slow = solver.Simulation(domain, phi0, growth=0.01, max_dt=1e-3)
    with pytest.raises(SolverError, match=r"CFL step is 0.001 s"):
        slow.advance(1e4)


def test_a_drift_callable_of_no_argument(domain, phi0):
    with pytest.raises(SolverError, match=r"called as drift\(t\) -> \(ux, uy\)"):
        solver.Simulation(domain, phi0, drift=lambda: (0.1, 0.0))


def test_a_bad_on_step_is_found_before_the_first_step(domain, phi0):
    sim = solver.Simulation(domain, phi0, growth=0.01)
    before = sim.phi.copy()
    with pytest.raises(SolverError, match="on_step must be a callable or None, got int"):
        sim.advance(60.0, on_step=5)
    assert sim.time == 0.0 and sim.steps == 0
    np.testing.assert_array_equal(sim.phi, before)


@pytest.mark.parametrize("dt", ["1", True, [1.0], 0.0])
def test_step_of_the_wrong_type(domain, phi0, dt):
    sim = solver.Simulation(domain, phi0, growth=0.01)
    with pytest.raises(SolverError, match="dt must be a finite number of seconds > 0"):
        sim.step(dt)
    assert sim.steps == 0


@pytest.mark.parametrize("duration", ["60", True, None, -1.0])
def test_advance_of_the_wrong_type(domain, phi0, duration):
    sim = solver.Simulation(domain, phi0, growth=0.01)
    with pytest.raises(SolverError, match="duration must be a finite number of seconds >= 0"):
        sim.advance(duration)


def test_a_bool_phi0_is_a_mask_not_a_level_set(domain, phi0):
    with pytest.raises(SolverError, match=r"phi0 is a bool array \(a mask\?\).*signed_distance"):
        solver.Simulation(domain, phi0 <= 0)


def test_an_all_solid_domain_is_refused():
    land = solver.Domain(np.ones((10, 10), dtype=bool), 1.0)
    with pytest.raises(SolverError, match="the domain has no water: solid is True everywhere"):
        solver.Simulation(land, np.ones((10, 10)))


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (
            lambda d: solver.seeds_to_phi("d", [(130.0, 20.0, 5.0)]),
            "domain must be a solver.Domain, got str",
        ),
        (lambda d: solver.seeds_to_phi(d, 5), r"seeds must be a non-empty list.*got 5"),
        (lambda d: solver.seeds_to_phi(d, [("x", 20.0, 5.0)]), "seeds must be a non-empty list"),
        (
            lambda d: solver.seeds_to_phi(d, [(130.0, 20.0, 5.0)], dtype="nope"),
            "dtype must be float32 or float64",
        ),
        (lambda d: solver.Domain(np.zeros((4, 4), dtype=bool), "abc"), "spacing must be"),
        (
            lambda d: solver.Domain(np.zeros((4, 4), dtype=bool), 1.0, origin="ab"),
            "origin must be a pair",
        ),
        (
            lambda d: solver.reinitialize(np.array([["a", "b"], ["c", "d"]]), 1.0),
            "phi must be a real array",
        ),
        (
            lambda d: solver.reinitialize(np.zeros((5, 5)), 1.0, width="3"),
            "width must be a finite number of cells",
        ),
    ],
)
def test_wrong_types_raise_solver_errors(domain, call, match):
    with pytest.raises(SolverError, match=match):
        call(domain)
