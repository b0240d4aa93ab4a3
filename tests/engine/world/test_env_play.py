"""`gymnasium.utils.play` on the environment (issue 24): the world has no "stay" action, so
`play`'s default no-op (0) walks left on every frame without a key; with the documented
`wait_on_player=True` nothing moves until a key is pressed."""

from __future__ import annotations

import gymnasium
import pytest

import engine  # noqa: F401 - registers WumpusWorld-v0
from engine.world.env import WumpusWorldEnv

LEFT, DOWN = 0, 1


class _Script(gymnasium.Wrapper):
    """Posts pygame events on chosen frames: press "s" on frame 3, let go on 4, quit on 8."""

    def __init__(self, env: gymnasium.Env) -> None:
        super().__init__(env)
        self.frames = 0

    def render(self):  # type: ignore[no-untyped-def]
        import pygame

        self.frames += 1
        if self.frames == 3:
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=ord("s")))
        elif self.frames == 4:
            pygame.event.post(pygame.event.Event(pygame.KEYUP, key=ord("s")))
        elif self.frames == 8:
            pygame.event.post(pygame.event.Event(pygame.QUIT))
        return self.env.render()


def _played(monkeypatch: pytest.MonkeyPatch, **options) -> list[int]:
    pytest.importorskip("pygame")
    from gymnasium.utils.play import play

    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = _Script(gymnasium.make("WumpusWorld-v0", render_mode="rgb_array", monster_start=2))
    actions: list[int] = []
    play(env, fps=1000, seed=0, callback=lambda *step: actions.append(int(step[2])), **options)
    return actions


def test_waiting_on_the_player_moves_only_on_a_key(monkeypatch: pytest.MonkeyPatch) -> None:
    assert _played(monkeypatch, wait_on_player=True) == [DOWN]


def test_without_it_the_default_no_op_walks_left(monkeypatch: pytest.MonkeyPatch) -> None:
    actions = _played(monkeypatch)
    assert LEFT in actions and DOWN in actions  # why the docstring says wait_on_player


def test_the_docstrings_say_how_to_play() -> None:
    assert "wait_on_player=True" in (WumpusWorldEnv.__doc__ or "")
    assert "wait_on_player=True" in (WumpusWorldEnv.get_keys_to_action.__doc__ or "")
    keys = WumpusWorldEnv().get_keys_to_action()
    assert sorted(keys.values()) == [0, 1, 2, 3]
