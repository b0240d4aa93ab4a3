"""The example sessions in `sessions/` are valid session files (DESIGN §2)."""

from __future__ import annotations

from pathlib import Path

from float_tolerance import float_differences

from engine.session import SessionStore

EXAMPLES = Path(__file__).resolve().parents[2] / "sessions"


def test_every_example_session_loads() -> None:
    store = SessionStore(EXAMPLES)
    entries = store.list()
    assert len(entries) >= 4
    assert all(entry.ok for entry in entries), [e.error for e in entries]
    for entry in entries:
        session = store.load(entry.path)
        assert session.id == entry.path.stem


def test_examples_cover_each_slip_level_and_a_two_round_session() -> None:
    store = SessionStore(EXAMPLES)
    sessions = {e.id: store.load(e.path) for e in store.list()}
    untrained = [s for s in sessions.values() if not s.rounds]
    assert sorted(s.world.slip for s in untrained) == [0.0, 0.1, 0.2]
    assert all(len(s.demonstrations) == 15 for s in untrained)
    assert all(d.source == "naive" for s in untrained for d in s.demonstrations)
    two = sessions["example-two-rounds"]
    assert len(two.rounds) == 2
    assert all(r.explanation is not None and r.evaluation is not None for r in two.rounds)


def _without_timings(data: object) -> object:
    """The file's content minus what differs between two identical runs (wall times)."""
    if isinstance(data, dict):
        return {
            k: _without_timings(v)
            for k, v in data.items()
            if k not in ("training_seconds", "stage_seconds")
        }
    if isinstance(data, list):
        return [_without_timings(v) for v in data]
    return data


def test_the_examples_are_what_the_code_makes_today() -> None:
    """Stale examples fail here: every file must equal, wall times aside, what
    `sessions/make_examples.py` writes with today's learner, weights and explainer (an old
    example gave slip advice in a world that never slips, and trained with the old learner)."""
    import json
    import sys

    sys.path.insert(0, str(EXAMPLES))
    try:
        import make_examples
    finally:
        sys.path.remove(str(EXAMPLES))
    made = [make_examples.untrained_example(s) for s in make_examples.SLIPS]
    made.append(make_examples.two_round_example())
    for session in made:
        raw = json.loads((EXAMPLES / f"{session.id}.json").read_bytes())
        fresh = json.loads(session.to_json_bytes())
        assert raw["schema_version"] == fresh["schema_version"]
        # Exact where exact by construction (ids, games, policies, text), floats to 1e-9
        # relative: losses and rewards differ in the last bit between CPUs and builds.
        differences = float_differences(_without_timings(raw), _without_timings(fresh))
        assert not differences, (
            f"sessions/{session.id}.json is stale: run python sessions/make_examples.py; "
            f"first differences: {differences[:5]}"
        )
    assert all(s.loop.learner == "people" for s in made)
