"""The cross-machine comparison is loose only where it says: floats, to 1e-9 relative."""

from __future__ import annotations

from float_tolerance import float_differences


def test_last_bit_float_noise_is_accepted() -> None:
    a = float.fromhex("0x1.8a06666666653p+4")
    b = float.fromhex("0x1.8a06666666654p+4")
    assert a != b
    assert float_differences({"mean_return": a}, {"mean_return": b}) == []
    assert float_differences([0.0], [1e-17]) == []


def test_real_differences_are_reported_with_their_place() -> None:
    assert float_differences({"win": 0.70}, {"win": 0.7001}) == ["$.win: 0.7 against 0.7001"]
    assert float_differences({"policy": [1, 2]}, {"policy": [1, 3]}) == ["$.policy[1]: 2 against 3"]
    assert float_differences({"id": "d001"}, {"id": "d002"})
    assert float_differences({"a": 1}, {"b": 1})
    assert float_differences([1, 2], [1])
    assert float_differences(True, 1.0), "a bool is never a number here"
