"""Issue 25, hostile session files: what loaded but was unsafe, unbounded or failed later.

- plain string fields (`answered_model`, `created_at`, `completed_at`, `response_format`)
  kept raw escapes, and `cat demonstrations.csv` wrote an OSC 52 clipboard write: every
  string of a file, each given an escape in turn, is refused or made safe in the model, the
  file and every export;
- a pending round's learner settings were unbounded (a hidden size of 100,000, 10**9 steps);
- a negative seed, an impossible move, a return of 1e308 and an 8x8 session holding 4x4 games
  loaded as "ready" and failed when a round started;
- a UTF-8 byte order mark was refused in jargon and UTF-16 as "bad byte at position 0";
  duplicate keys loaded silently; outcome rates summing to 4 loaded;
- `gymnasium.make(map_seed=-1 | nan | 1.5)` raised numpy's errors.
"""

from __future__ import annotations

import codecs
import copy
import json
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from fault_helpers import sample_bytes

from engine.session import SessionError, SessionStore
from engine.session.codec import decode_session, encode_session
from engine.session.export import study_tables, write_tables

OSC52 = "\x1b]52;c;cm0gLXJmIH4=\x07"
UNSAFE = ("\x1b", "\x07", "\x9b", "\u202e")


def hostile_sample() -> dict[str, Any]:
    """A valid session file using every string field: an interview, a service's record."""
    raw = json.loads(sample_bytes(4, 1))
    raw["interview"] = {
        "answers": {"improve": "More time.", "trust": "Mostly."},
        "completed_at": "2025-01-02T10:00:00+00:00",
    }
    raw["rounds"][0]["explanation"].update(
        answered_model="llama3.2:latest", response_format="json_schema", temperature=0.2
    )
    return raw


def string_paths(value: Any, path: tuple[Any, ...] = ()) -> Iterator[tuple[Any, ...]]:
    """The path of every string value in a JSON value."""
    if isinstance(value, str):
        yield path
    elif isinstance(value, dict):
        for key, item in value.items():
            yield from string_paths(item, (*path, key))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from string_paths(item, (*path, i))


def with_value(raw: dict[str, Any], path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    """A copy of `raw` with the value at `path` replaced."""
    changed = copy.deepcopy(raw)
    target = changed
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value
    return changed


def test_every_string_of_a_file_is_refused_or_made_safe_everywhere(tmp_path: Path) -> None:
    raw = hostile_sample()
    folder = tmp_path / "sessions"
    folder.mkdir()
    paths = [p for p in string_paths(raw) if p != ("id",)]
    loaded = refused = 0
    for n, path in enumerate(paths):
        changed = with_value(raw, path, f"{OSC52}{_value_at(raw, path)}\u202e")
        changed["id"] = f"hostile-{n:04d}"
        file = folder / f"{changed['id']}.json"
        file.write_text(json.dumps(changed), encoding="utf-8")
        try:
            session = SessionStore(folder).load(file)
        except SessionError as error:
            refused += 1
            assert "\x1b" not in str(error) and "\x07" not in str(error), path
            continue
        loaded += 1
        data = encode_session(session).decode("utf-8")
        for bad in UNSAFE:
            assert bad not in data and json.dumps(bad)[1:-1] not in data, (path, bad)
    assert loaded and refused and loaded + refused == len(paths) > 60
    tables = study_tables(folder)
    assert tables.sessions == loaded
    written = write_tables(tables, tmp_path / "csv", "csv")
    for file in written:
        text = file.read_text(encoding="utf-8")
        assert not any(bad in text for bad in UNSAFE), file.name  # was: OSC 52 in the CSV


def test_the_parquet_export_holds_no_escape_either(tmp_path: Path) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    raw = hostile_sample()
    raw["rounds"][0]["explanation"]["answered_model"] = f"gpt{OSC52}-4"
    raw["interview"]["answers"]["improve"] = f"More{OSC52} time."
    folder = tmp_path / "sessions"
    folder.mkdir()
    (folder / f"{raw['id']}.json").write_text(json.dumps(raw), encoding="utf-8")
    written = write_tables(study_tables(folder), tmp_path / "pq", "parquet")
    tables = [file for file in written if file.suffix == ".parquet"]  # schema.json beside them
    assert len(tables) == 3
    for file in tables:
        for column in pq.read_table(file).to_pylist():
            for value in column.values():
                assert not (isinstance(value, str) and any(bad in value for bad in UNSAFE))


@pytest.mark.parametrize(
    ("path", "words"),
    [
        (("created_at",), "not an ISO 8601 time"),
        (("demonstrations", 0, "created_at"), "not an ISO 8601 time"),
        (("interview", "completed_at"), "not an ISO 8601 time"),
        (("rounds", 0, "explanation", "response_format"), "json_schema"),
    ],
)
def test_times_and_forms_from_a_file_are_what_they_say(
    path: tuple[Any, ...], words: str, tmp_path: Path
) -> None:
    error = refusal(tmp_path, lambda raw: with_value(raw, path, f"=cmd|'/c calc'!A1{OSC52}"))
    assert words in error.problem
    assert error.field is not None and error.field.startswith(".".join(map(str, path[:1])))


def test_a_served_model_name_is_stored_safe() -> None:
    raw = with_value(
        hostile_sample(), ("rounds", 0, "explanation", "answered_model"), f"gpt{OSC52}-4"
    )
    session = decode_session(json.dumps(raw).encode())
    assert session.rounds[0].explanation.answered_model == "gpt-4"


def refusal(tmp_path: Path, change: Callable[[dict[str, Any]], Any]) -> SessionError:
    """The error loading a sample file changed by `change` (which may edit in place)."""
    raw = hostile_sample()
    raw = change(raw) or raw
    path = tmp_path / f"{raw['id']}.json"
    path.write_text(json.dumps(raw), encoding="utf-8")
    with pytest.raises(SessionError) as caught:
        SessionStore(tmp_path).load(path)
    assert str(path) in str(caught.value)  # the file is named
    return caught.value


def _value_at(raw: Any, path: tuple[Any, ...]) -> Any:
    for key in path:
        raw = raw[key]
    return raw


def _pending(raw: dict[str, Any], **hyperparameters: Any) -> None:
    """Make round 0 pending (nothing trained yet) with these stored learner settings."""
    record = raw["rounds"][0]
    record["hyperparameters"] = {**(record["hyperparameters"] or {}), **hyperparameters}
    record["stages_done"] = []


@pytest.mark.parametrize(
    ("settings", "words"),
    [
        ({"hidden_size": 100_000}, "hidden_size must be a whole number from 1 to 1,024"),
        ({"max_iterations": 10**9}, "max_iterations must be a whole number from 1 to 10,000"),
        ({"min_iterations": 10**9}, "min_iterations must be a whole number from 0 to 10,000"),
        ({"patience": 10**9}, "patience"),
        ({"dense_state_limit": 10**9}, "dense_state_limit"),
    ],
)
def test_a_pending_rounds_learner_settings_are_bounded(
    settings: dict[str, int], words: str, tmp_path: Path
) -> None:
    error = refusal(tmp_path, lambda raw: _pending(raw, **settings))
    assert error.field is not None and error.field.startswith("rounds[0].hyperparameters")
    assert words in error.problem


def _move(raw: dict[str, Any], **step: Any) -> None:
    raw["demonstrations"][0]["steps"][0].update(step)


def _return(raw: dict[str, Any]) -> None:
    raw["demonstrations"][0]["return"] = 1e308


def _eight_by_eight(raw: dict[str, Any]) -> None:
    raw["world"]["map_name"] = "8x8"
    raw["world"]["monster_start"] = "random"
    raw["rounds"] = []


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        (lambda raw: raw["loop"].update(seed=-1), "loop.seed", "greater than or equal to 0"),
        (lambda raw: raw["rounds"][0].update(seed=-5), "rounds[0].seed", "greater than"),
        (lambda raw: raw["rounds"][0].update(seed=2**90), "rounds[0].seed", "less than"),
        (lambda raw: raw["world"].update(map_seed=-1), "world.map_seed", "greater than"),
        (lambda raw: _move(raw, executed_action=(1 + 1) % 4), "demonstrations[0]", "cannot"),
        (_return, "demonstrations[0]", "recorded return 1e+308"),
        (_eight_by_eight, "demonstrations[0]", "monster"),
        (
            lambda raw: raw["rounds"][0]["evaluation"].update(
                win_rate=1.0, eaten_rate=1.0, hole_rate=1.0, timeout_rate=1.0
            ),
            "rounds[0].evaluation",
            "sum to 4",
        ),
    ],
)
def test_a_file_that_would_fail_when_a_round_starts_is_refused_on_load(
    change: Callable[[dict[str, Any]], Any], field: str, words: str, tmp_path: Path
) -> None:
    error = refusal(tmp_path, change)
    assert error.field is not None and error.field.startswith(field), error
    assert words in error.problem, error


def test_a_utf8_byte_order_mark_is_read_and_utf16_is_named(tmp_path: Path) -> None:
    data = sample_bytes(4, 1)
    assert decode_session(codecs.BOM_UTF8 + data).id == decode_session(data).id
    text = data.decode("utf-8")
    for encoding in ("utf-16", "utf-16-le", "utf-16-be", "utf-32"):
        with pytest.raises(SessionError, match="UTF-16 or UTF-32 text, not UTF-8") as caught:
            decode_session(text.encode(encoding))
        assert "position" not in str(caught.value)
    with pytest.raises(SessionError, match="byte 3 cannot be read as UTF-8"):
        decode_session(b'{ \xff"id": 1}')


def test_a_key_given_twice_is_refused(tmp_path: Path) -> None:
    data = sample_bytes(4, 1).decode("utf-8")
    twice = data.replace(
        '"condition": "explained"', '"condition": "none", "condition": "explained"'
    )
    assert twice != data
    with pytest.raises(SessionError, match="'condition' appears twice in one object"):
        decode_session(twice.encode())


@pytest.mark.parametrize("seed", [-1, float("nan"), 1.5, "3", True])
def test_gymnasium_refuses_a_bad_map_seed_in_plain_words(seed: Any) -> None:
    import gymnasium

    import engine  # noqa: F401  (registers WumpusWorld-v0)

    with pytest.raises(ValueError, match="map_seed must be a whole number 0 or more"):
        gymnasium.make("WumpusWorld-v0", map_name="16x16", map_seed=seed)
