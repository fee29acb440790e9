"""Tests of antiswing.planning.config_values (the readers' helpers not reached through a
scenario's tests)."""

from __future__ import annotations

from antiswing.errors import apart


def test_apart_prints_values_that_differ_differently() -> None:
    """Issue 17 part 3.15 ("would need 12 deg/s, above its limit 12 deg/s"): a value just past
    its limit gets the digits that show it; equal values and plain ones keep ``digits``."""
    assert apart(12.0004, 12.0) == ["12.0004", "12"]
    assert apart(12.0, 12.0) == ["12", "12"]
    assert apart(0.001, 12.0) == ["0.001", "12"]
    assert apart(1.0 + 2**-52, 1.0) == ["1.0000000000000002", "1"]
    assert apart(123.456789, 7.0, digits=3) == ["123", "7"]
