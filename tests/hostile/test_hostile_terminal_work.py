"""Issue 25, values inside the documented limits that never finish, and names cut silently.

A session asking for 1,000,000 evaluation episodes of 10,000 steps (each within its own
limit) ran the evaluate stage for hours; "cancel" and `q` did not stop it (the process lived
on, blank); the training screen said "1000 games". Now the product is bounded on load, the
evaluation asks `should_stop` at every step, the round's thread never keeps the process alive,
and the screen says the session's own number. A name pasted a megabyte long says it was cut.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from textual.widgets import Input, Static

from engine.errors import Cancelled
from engine.evaluation import evaluate_policy
from engine.evaluation_result import MAX_EVALUATION_STEPS
from engine.loop import round_stages
from engine.loop.pipeline import RoundOptions
from engine.session import LoopSettings, SessionError, SessionStore, WorldSettings
from engine.session.ids import SESSION_NAME_CHARS
from engine.session.round_record import RoundRecord
from engine.stages import RoundProgress, Stage
from engine.world.config import WorldConfig
from tests.tui.conftest import build_app, saved_session
from tests.tui.fakes import fake_round_runner
from wumpus_tui.screens.new_session import NewSessionScreen
from wumpus_tui.screens.training import TrainingScreen


@pytest.fixture
def sessions_dir(tmp_path: Path) -> Path:
    """An empty sessions folder of this test."""
    path = tmp_path / "sessions"
    path.mkdir()
    return path


STUCK = 3
"""Action `up` everywhere: on the top row the agent bumps into the edge until time runs out."""


def stuck_policy(config: WorldConfig) -> np.ndarray:
    """A policy that ends no game by itself (the worst case for sampling)."""
    cells = config.world_map.ncells
    return np.full((cells, cells), STUCK, dtype=np.int64)


def test_a_file_asking_for_too_much_evaluation_is_refused_naming_the_field(
    tmp_path: Path,
) -> None:
    session = SessionStore(tmp_path).new_session("greedy")
    raw = json.loads(session.model_dump_json())
    raw["loop"]["episodes"] = 1_000_000  # each within its own limit...
    raw["world"]["max_steps"] = 10_000  # ...together 10**10 episode-steps
    (tmp_path / f"{session.id}.json").write_text(json.dumps(raw), encoding="utf-8")
    with pytest.raises(SessionError) as caught:
        SessionStore(tmp_path).load(session.id)
    message = str(caught.value)
    assert "loop.episodes" in message
    assert "1,000,000 evaluation episodes of up to 10,000 steps" in message
    assert "\n" not in message


def test_the_largest_evaluations_a_file_may_ask_for_still_load(tmp_path: Path) -> None:
    store = SessionStore(tmp_path)
    for episodes, max_steps in ((1_000_000, 100), (10_000, 10_000)):
        assert episodes * max_steps <= MAX_EVALUATION_STEPS
        session = store.new_session(
            "big", world=WorldSettings(max_steps=max_steps), loop=LoopSettings(episodes=episodes)
        )
        store.save(session)
        assert store.load(session.id).loop.episodes == episodes


def test_evaluate_policy_refuses_more_than_the_bound() -> None:
    config = WorldConfig(max_steps=10_000)
    with pytest.raises(ValueError, match="1,000,000 evaluation episodes"):
        evaluate_policy(config, stuck_policy(config), episodes=1_000_000)


def test_the_evaluation_stops_at_the_next_step_when_asked() -> None:
    config = WorldConfig(max_steps=100)
    asked: list[int] = []

    def should_stop() -> bool:
        asked.append(1)
        return len(asked) > 3

    with pytest.raises(Cancelled):
        evaluate_policy(config, stuck_policy(config), episodes=200_000, should_stop=should_stop)
    assert len(asked) == 4  # three steps of every episode, then the stop: not 100 steps


def test_the_same_seed_gives_the_same_result_with_checks_and_progress() -> None:
    config = WorldConfig(map_name="4x4", slip=0.1)
    from engine.planning import optimal_policy

    policy = optimal_policy(config)
    plain = evaluate_policy(config, policy, episodes=3000, seed=5)
    fractions: list[float] = []
    checked = evaluate_policy(
        config, policy, episodes=3000, seed=5, should_stop=lambda: False, progress=fractions.append
    )
    assert checked == plain
    assert fractions and fractions == sorted(fractions) and 0.0 <= fractions[-1] < 1.0


def untrained_evaluation(folder: Path, episodes: int, max_steps: int):  # type: ignore[no-untyped-def]
    """A session whose round 0 is trained (a stuck policy) and not yet evaluated."""
    from engine.loop.weights import demonstration_weights

    session = saved_session(folder, demonstrations=15)
    session = session.changed(
        world=session.world.model_copy(update={"max_steps": max_steps}),
        loop=session.loop.model_copy(update={"episodes": episodes}),
    )
    ids = [demo.id for demo in session.demonstrations]
    record = RoundRecord(
        index=0,
        training_set=ids,
        training_weights=demonstration_weights(session.demonstrations, round_index=0),
        seed=0,
        policy=stuck_policy(session.world.to_config()).tolist(),
        stages_done=[Stage.TRAIN],
    )
    return session.changed(rounds=[record])


def test_a_round_evaluating_a_million_games_stops_when_cancelled(tmp_path: Path) -> None:
    session = untrained_evaluation(tmp_path, 1_000_000, 100)  # 10**8 steps: allowed
    seen: list[RoundProgress] = []
    steps: list[int] = []

    def should_stop() -> bool:
        steps.append(1)
        return any(event.stage is Stage.EVALUATE and event.fraction > 0 for event in seen)

    stages = round_stages(
        session,
        options=RoundOptions(progress_interval=0.0),
        progress=seen.append,
        should_stop=should_stop,
    )
    with pytest.raises(Cancelled):
        list(stages)
    evaluating = [event for event in seen if event.stage is Stage.EVALUATE]
    assert evaluating[0].message == "Testing the agent in 1,000,000 games"
    assert max(event.fraction for event in evaluating) < 0.05  # stopped at once, not at 100%


async def test_the_training_screen_says_the_sessions_own_number_of_games(
    sessions_dir: Path,
) -> None:
    session = saved_session(sessions_dir, demonstrations=15)
    store = SessionStore(sessions_dir)
    store.save(session.changed(loop=session.loop.model_copy(update={"episodes": 1_000_000})))
    import threading

    gate = threading.Event()
    app = build_app(sessions_dir, round_runner=fake_round_runner(gate=gate))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")  # resume: trains
        assert isinstance(app.screen, TrainingScreen)
        stages = str(app.screen.query_one("#stages", Static).render())
        gate.set()
        await pilot.press("q")
    assert "Testing the agent in 1,000,000 games" in stages
    assert "1000 games" not in stages


async def test_a_megabyte_pasted_into_the_name_says_it_was_cut(sessions_dir: Path) -> None:
    from textual import events

    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n")
        assert isinstance(app.screen, NewSessionScreen)
        field = app.screen.query_one("#name", Input)
        field.focus()
        await pilot.pause()
        field.post_message(events.Paste("x" * 1_000_000))
        await pilot.pause()
        await pilot.pause()
        assert len(field.value) == SESSION_NAME_CHARS
        note = str(app.screen.query_one("#name-cut", Static).render())
        assert f"Names keep their first {SESSION_NAME_CHARS} characters" in note
        await pilot.press("enter")
        assert app.session is not None
        assert app.session.name == "x" * SESSION_NAME_CHARS
        await pilot.press("q")


async def test_a_round_that_will_not_stop_never_keeps_the_process_alive(
    sessions_dir: Path,
) -> None:
    import threading

    saved_session(sessions_dir, demonstrations=15)
    gate = threading.Event()
    app = build_app(sessions_dir, round_runner=fake_round_runner(gate=gate))
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")  # resume: trains, held at the gate
        assert app.round_running
        rounds = [thread for thread in threading.enumerate() if thread.name == "wumpus-round"]
        # Not in asyncio's executor, which the interpreter would wait for at exit.
        assert rounds and all(thread.daemon for thread in rounds)
        assert app.rounds.thread_alive
        await pilot.press("q")
    gate.set()
