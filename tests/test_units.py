from __future__ import annotations

import pytest

from app.errors import ScenarioError
from app.units import format_duration, parse


@pytest.mark.parametrize(
    ("text", "dimension", "expected"),
    [
        ("2 m/h", "speed", 2 / 3600),
        ("0.5 km/day", "speed", 500 / 86400),
        ("0.3 m/s", "speed", 0.3),
        ("-0.3 m/h", "speed", -0.3 / 3600),
        ("10 km/h", "speed", 10 / 3.6),
        ("2 knots", "speed", 2 * 1852 / 3600),
        ("5 cm/s", "speed", 0.05),
        ("3 days", "time", 3 * 86400),
        ("1 day", "time", 86400),
        ("12 h", "time", 12 * 3600),
        ("90 min", "time", 5400),
        ("45s", "time", 45),
        ("1e3 s", "time", 1000),
        ("5 km", "length", 5000),
        ("250 m", "length", 250),
        ("1.5 KM", "length", 1500),
        ("12", "time", 12),
        (7, "length", 7.0),
        (0.25, "speed", 0.25),
    ],
)
def test_parse(text, dimension, expected):
    assert parse(text, dimension) == pytest.approx(expected)


@pytest.mark.parametrize(
    ("text", "dimension", "match"),
    [
        ("2 furlongs/h", "speed", r"'2 furlongs/h'.*unknown speed unit 'furlongs/h'.*m/s"),
        ("3 fortnights", "time", r"unknown time unit 'fortnights'.*accepted units: s, min, h"),
        ("5 km", "time", r"unknown time unit 'km'"),
        ("fast", "speed", r"'fast' is not a speed.*\"2 m/h\""),
        ("", "length", r"is not a length"),
        (True, "time", r"is not a time"),
        ([1, 2], "time", r"is not a time"),
    ],
)
def test_parse_rejects(text, dimension, match):
    with pytest.raises(ScenarioError, match=match):
        parse(text, dimension)


def test_parse_names_the_value():
    with pytest.raises(ScenarioError, match=r"^growth\.speed = '1 m/fortnight'"):
        parse("1 m/fortnight", "speed", name="growth.speed")


def test_parse_unknown_dimension_is_a_programming_error():
    with pytest.raises(ValueError, match="dimension"):
        parse("1 m", "mass")


@pytest.mark.parametrize(
    ("seconds", "text"),
    [(172800, "2 days"), (86400 + 6 * 3600, "1 day 6 h"), (2700, "45 min"), (12.5, "12.5 s")],
)
def test_format_duration(seconds, text):
    assert format_duration(seconds) == text


@pytest.mark.parametrize("value", [float("nan"), float("inf"), "1e999 m", "nan"])
def test_non_finite_quantities_are_not_numbers(value):
    with pytest.raises(ScenarioError, match=r"^x = .* is not (a number here|a length)"):
        parse(value, "length", name="x")


def test_unit_factor_and_bare_numbers():
    from app.units import is_bare_number, unit_factor

    assert unit_factor("m/h", "speed") == pytest.approx(1 / 3600)
    with pytest.raises(ScenarioError, match=r"^growth.unit = 'm' is not a speed unit"):
        unit_factor("m", "speed", name="growth.unit")
    assert is_bare_number(2) and is_bare_number("2.5") and is_bare_number(" 1e3 ")
    assert not is_bare_number("2 m/h") and not is_bare_number(True) and not is_bare_number(None)
