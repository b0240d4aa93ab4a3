"""Issue 7, session files: every hostile file gives a clean `SessionError`, and nothing changes.

Truncations at every offset, random byte damage, JSON values of the wrong type, huge numbers,
NaN, deep nesting and lone surrogates are fed to the decoder and the store. A file that is
accepted must also be usable: saved again, copied, and given a status (a file that loads but
cannot be saved would crash the app at its first save).
"""

from __future__ import annotations

import json
import random
from pathlib import Path
from typing import Any

from fault_helpers import Cases, assert_unchanged, sample_bytes, snapshot
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from engine.session import Session, SessionError, SessionStore, session_status
from engine.session.codec import decode_session, encode_session

HUGE = "9" * 5000
"""An integer literal past Python's 4300-digit conversion limit."""


def accepted_is_usable(session: Session) -> None:
    """A session that loaded must save, load back equal, deep-copy and have a status."""
    data = encode_session(session)
    assert decode_session(data) == session
    session.model_copy(deep=True)
    session_status(session).describe()


def decode_cleanly(data: bytes) -> Session | None:
    """Decode `data`: a Session (then usable) or a SessionError; anything else fails."""
    try:
        session = decode_session(data, "x.json")
    except SessionError as error:
        assert str(error).startswith("Session file x.json"), str(error)
        assert "\n" not in str(error)
        return None
    accepted_is_usable(session)
    return session


def test_every_truncation_is_a_clean_error(cases: Cases) -> None:
    data = sample_bytes(cases(4, 15), cases(1, 2))
    step = 1
    for end in range(0, len(data.rstrip()), step):
        assert decode_cleanly(data[:end]) is None, end


def test_truncated_files_through_the_store(tmp_path: Path, cases: Cases) -> None:
    data = sample_bytes()
    folder = tmp_path / "sessions"
    folder.mkdir()
    rng = random.Random(7)
    offsets = sorted(rng.sample(range(len(data) - 2), cases(25, 300)))
    for end in offsets:
        (folder / f"cut-{end}.json").write_bytes(data[:end])
    before = snapshot(folder)
    store = SessionStore(folder)
    entries = store.list()
    assert len(entries) == len(offsets) and not any(entry.ok for entry in entries)
    for end in offsets[:10]:
        for action in (store.load, store.open):
            try:
                action(folder / f"cut-{end}.json")
            except SessionError as error:
                assert f"cut-{end}.json" in str(error)
            else:
                raise AssertionError(f"cut at {end} was accepted")
    assert_unchanged(before, snapshot(folder))


def test_random_byte_damage(cases: Cases) -> None:
    data = sample_bytes()

    @settings(max_examples=cases(150, 3000), deadline=None)
    @given(
        st.lists(
            st.tuples(st.integers(0, len(data) - 1), st.integers(0, 255)), min_size=1, max_size=8
        )
    )
    def check(damage: list[tuple[int, int]]) -> None:
        broken = bytearray(data)
        for position, value in damage:
            broken[position] = value
        decode_cleanly(bytes(broken))

    check()


def weird_values() -> st.SearchStrategy[Any]:
    """Values of every JSON type and then some: NaN, infinities, huge, unicode, nesting."""
    scalars = st.one_of(
        st.none(),
        st.booleans(),
        st.integers(min_value=-(10**30), max_value=10**30),
        st.sampled_from([2**63, -(2**63) - 1, 10**300, -1, 0, 10**6]),
        st.floats(allow_nan=True, allow_infinity=True),
        st.text(max_size=30),
        st.text(st.characters(categories=["Cs", "Cc", "Cf", "Co"]), min_size=1, max_size=5),
        st.sampled_from(["", "random", "4x4", "16x16", "999x999", "nan", HUGE]),
    )
    return st.recursive(
        scalars,
        lambda inner: st.one_of(
            st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=4)
        ),
        max_leaves=8,
    )


def paths_of(value: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path (keys and indexes) into a parsed JSON value, the root excluded."""
    out: list[tuple[Any, ...]] = []
    if isinstance(value, dict):
        for key, child in value.items():
            out.append((*prefix, key))
            out += paths_of(child, (*prefix, key))
    elif isinstance(value, list):
        for index, child in enumerate(value[:3]):  # the first rows are enough
            out.append((*prefix, index))
            out += paths_of(child, (*prefix, index))
    return out


def replaced(raw: Any, path: tuple[Any, ...], value: Any) -> Any:
    """A copy of `raw` with the value at `path` replaced."""
    copy = json.loads(json.dumps(raw))
    holder = copy
    for key in path[:-1]:
        holder = holder[key]
    holder[path[-1]] = value
    return copy


def to_text(value: Any) -> str:
    """JSON text of `value`, with HUGE strings turned into a bare 5000-digit number."""
    return json.dumps(value).replace(f'"{HUGE}"', HUGE)


def test_wrong_types_and_values_anywhere(cases: Cases) -> None:
    raw = json.loads(sample_bytes())
    paths = paths_of(raw)

    @settings(max_examples=cases(250, 5000), deadline=None)
    @given(st.sampled_from(paths), weird_values())
    def check(path: tuple[Any, ...], value: Any) -> None:
        decode_cleanly(to_text(replaced(raw, path, value)).encode("utf-8", "surrogatepass"))

    check()


def test_deletions_and_extra_keys(cases: Cases) -> None:
    raw = json.loads(sample_bytes())
    paths = [p for p in paths_of(raw) if isinstance(p[-1], str)]

    @settings(max_examples=cases(80, 1500), deadline=None)
    @given(st.sampled_from(paths), st.booleans(), st.text(min_size=1, max_size=10))
    def check(path: tuple[Any, ...], delete: bool, extra: str) -> None:
        copy = json.loads(json.dumps(raw))
        holder = copy
        for key in path[:-1]:
            holder = holder[key]
        if delete:
            del holder[path[-1]]
        else:
            holder[extra] = holder[path[-1]]
        decode_cleanly(json.dumps(copy).encode())

    check()


def test_huge_number_literal_is_a_clean_error() -> None:
    """Regression, issue 7: a 5000-digit integer raised a bare ValueError (listing crashed)."""
    text = sample_bytes().decode().replace('"seed": 0', f'"seed": {HUGE}', 1)
    assert decode_cleanly(text.encode()) is None


def test_deep_nesting_in_free_values_is_refused() -> None:
    """Regression, issue 7: a 900-deep free-form value loaded, then broke deep copies (it was
    in `hyperparameters`, typed since schema 3; `reward_network` is the free-form one left)."""
    raw = json.loads(sample_bytes())
    raw["rounds"][0]["reward_network"] = {"x": ["@DEEP@"]}
    for depth in (40, 400, 700):  # deeper than the test's own stack allows is caught below
        text = json.dumps(raw).replace('"@DEEP@"', "[" * depth + "]" * depth)
        assert decode_cleanly(text.encode()) is None, depth
    for depth in (1200, 100_000):
        text = "[" * depth + "]" * depth
        assert decode_cleanly(text.encode()) is None
        assert decode_cleanly(('{"a": ' + text + "}").encode()) is None


def test_lone_surrogate_in_free_values_is_refused() -> None:
    """Regression, issue 7: a lone surrogate loaded, then every save raised UnicodeEncodeError."""
    raw = json.loads(sample_bytes())
    raw["rounds"][0]["hyperparameters"] = {"lr": "\ud800"}
    assert decode_cleanly(json.dumps(raw).encode()) is None
    raw["rounds"][0]["hyperparameters"] = {"\udfff": 1}
    assert decode_cleanly(json.dumps(raw).encode()) is None
    raw["rounds"][0]["hyperparameters"] = {}
    # Found by --soak: any plain text field took one too (then no save could write the file).
    raw["rounds"][0]["explanation"]["recommendations"][0]["feature"] = "\ud800"
    assert decode_cleanly(json.dumps(raw).encode()) is None
    raw["rounds"][0]["explanation"]["recommendations"][0]["feature"] = "\U0001f600"
    decode_cleanly(json.dumps(raw).encode())  # an escaped surrogate pair is fine


def test_control_characters_in_unknown_keys_are_escaped() -> None:
    """Regression, issue 7 (found by --soak): a key "\n" or ESC was echoed raw in the error."""
    raw = json.loads(sample_bytes())
    for key in ("\n", "\x1b]0;owned\x07"):
        for holder in (raw, raw["rounds"][0]):
            holder[key] = 1
            try:
                decode_session(json.dumps(raw).encode(), "x.json")
            except SessionError as error:
                assert "\n" not in str(error) and "\x1b" not in str(error), str(error)
            else:
                raise AssertionError("an unknown key was accepted")
            del holder[key]


def test_c1_control_characters_in_names_are_refused() -> None:
    """Regression, issue 7: U+009B (a terminal's CSI) in a name was accepted and printed."""
    raw = json.loads(sample_bytes())
    for bad in ("\x9b31mred", "a\x85b", "\x1b[2J"):
        raw["name"] = bad
        assert decode_cleanly(json.dumps(raw).encode()) is None


def test_unicode_names_round_trip(tmp_path: Path, cases: Cases) -> None:
    store = SessionStore(tmp_path / "sessions")

    @settings(
        max_examples=cases(40, 500),
        deadline=None,
        suppress_health_check=[HealthCheck.function_scoped_fixture],
    )
    @given(st.text(st.characters(exclude_categories=["Cs"]), min_size=1, max_size=200))
    def check(name: str) -> None:
        session = store.new_session(name)
        path = store.save(session)
        assert path.parent == store.folder
        assert store.load(session.id) == session
        path.unlink()

    check()
