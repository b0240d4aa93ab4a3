"""The loop by keys with the engine's real round pipeline (it trains in about a second):
15 games, training with progress, results written by the offline explainer, round 1."""

from __future__ import annotations

from pathlib import Path

from engine.session import SessionStore
from engine.stages import Stage
from tests.tui.conftest import build_app, play_round, wait_until
from wumpus_tui.messages import RoundProgressed
from wumpus_tui.pipeline import default_round_runner
from wumpus_tui.screens.demonstration import DemonstrationScreen
from wumpus_tui.screens.results import ResultsScreen


async def test_round_with_the_real_pipeline(sessions_dir: Path) -> None:
    stages: list[Stage] = []

    def hook(message: object) -> None:
        if isinstance(message, RoundProgressed):
            stages.append(message.info.stage)

    app = build_app(sessions_dir, round_runner=default_round_runner)
    async with app.run_test(size=(80, 24), message_hook=hook) as pilot:
        await pilot.press("n", "enter")
        await play_round(pilot, app, 15)
        # The results screen is on the stack before it is composed: wait for its author line.
        await wait_until(
            pilot,
            lambda: isinstance(app.screen, ResultsScreen) and bool(app.screen.query("#author")),
            timeout=120,
        )
        author = str(app.screen.query_one("#author").render())
        assert "offline" in author
        await pilot.press("c", "4")
        assert isinstance(app.screen, DemonstrationScreen)
        await play_round(pilot, app, 5)
        await wait_until(pilot, lambda: isinstance(app.screen, ResultsScreen), timeout=120)
        assert app.screen.round_index == 1
    assert {Stage.TRAIN, Stage.EVALUATE, Stage.ATTRIBUTE, Stage.EXPLAIN} <= set(stages)
    [entry] = SessionStore(sessions_dir).list()
    session = SessionStore(sessions_dir).load(entry.id)
    assert len(session.rounds) == 2 and session.rounds[1].evaluation is not None
    assert len(session.rounds[1].sampled_ids) == 10
