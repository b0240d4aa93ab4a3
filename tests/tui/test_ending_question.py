"""A move that would end the game asks first (DESIGN §12): one wrong key should not cost a
game. The same key again makes the move, any other key withdraws the question; the question
is never a step of the demonstration, and the world's slips still happen as before."""

from __future__ import annotations

from pathlib import Path

from engine.session import LoopSettings, SessionStore, WorldSettings
from engine.world.dynamics import move_table
from tests.tui.conftest import build_app
from tests.tui.fakes import FIXED_TIME
from wumpus_tui.app import WumpusApp
from wumpus_tui.screens.demonstration import DemonstrationScreen

KEY_OF_ACTION = ("left", "down", "right", "up")


def _question(app: WumpusApp) -> str:
    ask = app.screen.query_one("#demo-ask")
    return str(ask.render()) if ask.display else ""


def _saved(folder: Path, **loop: object) -> None:
    store = SessionStore(folder)
    session = store.new_session("Alice", loop=LoopSettings(**loop), world=WorldSettings())
    store.save(session.changed(created_at=FIXED_TIME))


async def test_a_step_into_a_hole_asks_and_the_same_key_steps_in(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter")  # a new session: the question is on
        screen = app.screen
        assert isinstance(screen, DemonstrationScreen)
        assert app.session.loop.confirm_endings
        await pilot.press("down")  # S (0,0) → (1,0); a hole lies to the right
        assert _question(app) == ""
        await pilot.press("right")
        assert _question(app).startswith("That is a hole. Press the same key again to step in")
        assert len(screen.episode.steps) == 1 and screen.episode.agent == 4  # no step
        await pilot.press("right")  # the same key again: into the hole
        assert screen.game_over and _question(app) == ""
        await pilot.pause()
    [demo] = app.session.demonstrations
    assert demo.outcome == "hole" and demo.length == 2  # the question is not a step
    assert [step.intended_action for step in demo.steps] == [1, 2]


async def test_another_key_withdraws_the_question_and_is_no_move(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter", "down", "right")
        screen = app.screen
        assert _question(app)
        await pilot.press("down")  # another move key: stays, and does not move down either
        assert _question(app) == "" and screen.episode.agent == 4
        assert len(screen.episode.steps) == 1
        await pilot.press("right")  # asked again, then a key that is no move at all
        assert _question(app)
        await pilot.press("g")  # (the games list is not offered during a game)
        assert _question(app) == "" and isinstance(app.screen, DemonstrationScreen)
        await pilot.press("right", "r")  # restart: a new game, no question left over
        assert _question(app) == "" and not screen.episode.steps
        assert app.session.demonstrations == []


async def test_a_step_onto_the_monster_asks_too(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("n", "enter", "right")  # (0,1): beside the monster's path at (0,2)
        screen = app.screen
        episode = screen.episode
        for _ in range(40):  # wait (into the top edge) until the monster stands at (0,2)
            if episode.monster == 2:
                break
            await pilot.press("up")
        assert episode.monster == 2 and episode.agent == 1
        taken = len(episode.steps)
        await pilot.press("right")
        assert _question(app).startswith("The monster is there. Press the same key again")
        assert len(episode.steps) == taken and episode.monster == 2  # nothing moved
        await pilot.press("right")
        assert screen.game_over
        await pilot.pause()
    [demo] = app.session.demonstrations
    assert demo.outcome == "eaten" and demo.length == taken + 1


async def test_a_researcher_can_switch_the_question_off(sessions_dir: Path) -> None:
    _saved(sessions_dir, confirm_endings=False)
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter", "down", "right")  # resume; the move is made at once
        assert app.screen.game_over and _question(app) == ""
        await pilot.pause()
    assert [d.outcome for d in app.session.demonstrations] == ["hole"]


async def test_on_slippery_ice_the_confirmed_move_still_slips(sessions_dir: Path) -> None:
    """The question is asked from the intended move; the move, once made, draws its slip
    from the world as it would have without the question (the same game, step for step)."""
    store = SessionStore(sessions_dir)
    session = store.new_session("Slippery", world=WorldSettings(slip=0.5))
    store.save(session.changed(created_at=FIXED_TIME))
    app = build_app(sessions_dir)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("enter")
        screen = app.screen
        episode = screen.episode
        asked = 0
        for _ in range(60):
            if screen.game_over:
                break
            holes = episode.config.world_map.holes
            moves = move_table(episode.config.world_map)[episode.agent]
            action = next((a for a in range(4) if moves[a] in holes), 1)
            await pilot.press(KEY_OF_ACTION[action])
            if _question(app):
                asked += 1
                await pilot.press(KEY_OF_ACTION[action])
        assert screen.game_over and asked >= 1
        await pilot.pause()
    [demo] = app.session.demonstrations
    slipped = [s for s in demo.steps if s.executed_action != s.intended_action]
    assert demo.length == len(demo.steps) and slipped  # slips happened, none were questions


async def test_at_60x20_the_question_takes_the_rules_room(sessions_dir: Path) -> None:
    app = build_app(sessions_dir)
    async with app.run_test(size=(60, 20)) as pilot:
        await pilot.press("n", "enter", "down", "right")
        ask, goal = app.screen.query_one("#demo-ask"), app.screen.query_one("#demo-goal")
        assert ask.display and not goal.display
        assert ask.region.bottom <= app.screen.query_one("Footer").region.y
        await pilot.press("left")  # withdrawn: the rules are back
        assert not ask.display and goal.display
