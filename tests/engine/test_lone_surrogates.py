"""One walker finds lone surrogates in JSON (issue 15): session files and free-form fields.

`engine.text_safety.holds_lone_surrogate` replaced two copies (the codec's and
`check_plain_json`'s); both callers still refuse what they refused.
"""

from __future__ import annotations

import pytest

from engine.session.codec import decode_session
from engine.session.errors import SessionError
from engine.session.models import MAX_FREE_DEPTH, check_plain_json
from engine.text_safety import holds_lone_surrogate


@pytest.mark.parametrize(
    "value",
    ["\ud800", ["ok", {"k": "\udfff"}], {"\udc00": 1}, ("a", ["b", ["\ud834"]])],
)
def test_a_lone_surrogate_anywhere_is_found(value: object) -> None:
    assert holds_lone_surrogate(value)
    with pytest.raises(ValueError, match="lone surrogate"):
        check_plain_json(value)


@pytest.mark.parametrize("value", ["plain", "\U0001d11e", [1, 2.5, None, True], {"k": ["v"]}])
def test_valid_text_is_not(value: object) -> None:
    assert not holds_lone_surrogate(value)
    check_plain_json(value)


def test_depth_is_limited_only_when_asked() -> None:
    deep: object = "x"
    for _ in range(MAX_FREE_DEPTH + 1):
        deep = [deep]
    assert not holds_lone_surrogate(deep)
    with pytest.raises(ValueError, match=f"nested more than {MAX_FREE_DEPTH} levels"):
        check_plain_json(deep)
    very_deep: object = "\ud800"
    for _ in range(100_000):  # iterative: no RecursionError
        very_deep = [very_deep]
    assert holds_lone_surrogate(very_deep)


def test_a_session_file_with_a_lone_surrogate_escape_is_one_session_error() -> None:
    with pytest.raises(SessionError, match="lone surrogate"):
        decode_session(b'{"id": "s-1", "name": "\\ud800"}', "x.json")
