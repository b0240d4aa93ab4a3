"""The environment as outside clients use it (issue 14): TimeLimit and TimeAwareObservation,
rgb_array and human rendering, `gymnasium.utils.play` driven headless, video frames, and a
spec that survives JSON."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.envs.registration import EnvSpec
from gymnasium.utils.env_checker import check_env
from gymnasium.wrappers import RenderCollection, TimeAwareObservation, TimeLimit

import engine  # noqa: F401 - registers WumpusWorld-v0
from engine.world.config import WorldConfig
from engine.world.env import WumpusWorldEnv
from engine.world.render import CELL_PIXELS, COLOURS
from engine.world.wrappers import TimeoutOutcome

LEFT, DOWN = 0, 1


def test_the_registration_carries_the_episode_limit() -> None:
    spec = gymnasium.spec("WumpusWorld-v0")
    assert spec.max_episode_steps == 100
    env = gymnasium.make("WumpusWorld-v0")
    assert env.spec.max_episode_steps == 100
    assert env.get_wrapper_attr("_max_episode_steps") == 100


def _run_until_cut(env: gymnasium.Env) -> tuple[int, bool, bool, dict]:
    env.reset(seed=0)
    steps = 0
    while True:
        # Walking left at the start cell never moves: only the monster can end it early.
        _, _, terminated, truncated, info = env.step(LEFT)
        steps += 1
        if terminated or truncated:
            return steps, terminated, truncated, info


def test_a_shorter_time_limit_from_make_still_reports_timeout() -> None:
    env = gymnasium.make("WumpusWorld-v0", max_episode_steps=5, monster_start=8)
    steps, terminated, truncated, info = _run_until_cut(env)
    if terminated:  # the monster came to the start cell
        pytest.skip("the monster ended the episode first")
    assert (steps, truncated, info["outcome"]) == (5, True, "timeout")


def test_a_time_limit_of_ones_own_reports_timeout_inside_timeout_outcome() -> None:
    env = TimeoutOutcome(TimeLimit(WumpusWorldEnv(monster_start=8), max_episode_steps=3))
    for seed in range(20):
        env.reset(seed=seed)
        results = [env.step(LEFT) for _ in range(3)]
        if not any(result[2] for result in results):
            assert results[-1][3] is True
            assert results[-1][4]["outcome"] == "timeout"
            assert [result[4]["outcome"] for result in results[:-1]] == [None, None]
            return
    pytest.fail("the monster reached the start cell in every seed")


def test_time_aware_observation_reads_the_limit() -> None:
    env = TimeAwareObservation(gymnasium.make("WumpusWorld-v0"), flatten=False)
    observation, _ = env.reset(seed=0)
    assert env.observation_space["time"].high[0] == 100
    assert observation["time"] == 0
    observation, *_ = env.step(LEFT)
    assert observation["time"] == 1


def test_the_spec_round_trips_through_json_with_a_config() -> None:
    env = gymnasium.make(
        "WumpusWorld-v0", config=WorldConfig(slip=0.1, monster_start=2), render_mode="rgb_array"
    )
    spec = EnvSpec.from_json(env.spec.to_json())
    assert spec.max_episode_steps == 100
    again = gymnasium.make(spec)
    assert again.unwrapped.config == WorldConfig(slip=0.1, monster_start=2)
    assert again.render_mode == "rgb_array"
    first, _ = env.reset(seed=3)
    second, _ = again.reset(seed=3)
    assert np.array_equal(first, second)


@pytest.mark.parametrize("mode", ["rgb_array", "ansi", None])
def test_check_env_passes_in_every_render_mode(mode: str | None) -> None:
    env = gymnasium.make("WumpusWorld-v0", slip=0.1, render_mode=mode)
    check_env(env.unwrapped, skip_render_check=False)


def test_rgb_array_draws_the_agent_and_the_monster_where_they_are() -> None:
    env = WumpusWorldEnv(render_mode="rgb_array", monster_start=8)
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8
    assert frame.shape == (4 * CELL_PIXELS, 4 * CELL_PIXELS, 3)
    middle = CELL_PIXELS // 2

    def centre(row: int, col: int) -> tuple[int, ...]:
        return tuple(frame[row * CELL_PIXELS + middle, col * CELL_PIXELS + middle])

    assert centre(0, 0) == COLOURS["agent"]
    assert centre(2, 0) == COLOURS["monster"]  # cell 8
    assert centre(1, 1) == COLOURS["hole"]
    assert centre(3, 3) == COLOURS["goal"]
    env.step(DOWN)
    assert tuple(env.render()[CELL_PIXELS + middle, middle]) == COLOURS["agent"]


def test_the_vector_env_and_video_frames_render_rgb() -> None:
    vector = gymnasium.make_vec("WumpusWorld-v0", num_envs=2, render_mode="rgb_array")
    vector.reset(seed=0)
    frames = vector.render()
    assert len(frames) == 2 and frames[0].shape == (128, 128, 3)
    vector.close()
    # RenderCollection keeps the frames a video writer (RecordVideo, save_video) is given.
    env = RenderCollection(gymnasium.make("WumpusWorld-v0", render_mode="rgb_array"))
    env.reset(seed=0)
    env.step(DOWN)
    collected = env.render()
    assert len(collected) == 2 and all(frame.shape == (128, 128, 3) for frame in collected)


def test_record_video_writes_a_file(tmp_path) -> None:
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    inner = gymnasium.make("WumpusWorld-v0", render_mode="rgb_array")
    env = RecordVideo(inner, str(tmp_path), disable_logger=True)
    env.reset(seed=0)
    for _ in range(3):
        env.step(DOWN)
    env.close()
    assert list(tmp_path.glob("*.mp4"))


def test_human_mode_without_a_display_warns_and_prints_the_grid(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    env = WumpusWorldEnv(render_mode="human", monster_start=2)
    with pytest.warns(UserWarning, match="no display"):
        env.reset(seed=0)
    assert capsys.readouterr().out.splitlines()[0] == "A . M ."
    env.step(DOWN)  # no second warning, the grid again
    assert capsys.readouterr().out.splitlines()[1].startswith("A H")  # the agent moved down
    env.close()


def test_human_mode_opens_a_pygame_window(monkeypatch: pytest.MonkeyPatch) -> None:
    pygame = pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = WumpusWorldEnv(render_mode="human")
    env.metadata = {**env.metadata, "render_fps": 1000}
    env.reset(seed=0)
    env.step(DOWN)
    assert pygame.display.get_surface().get_size() == (128, 128)
    env.close()
    assert not pygame.display.get_init()


def test_gymnasium_play_drives_the_env_headless(monkeypatch: pytest.MonkeyPatch) -> None:
    pygame = pytest.importorskip("pygame")
    from gymnasium.utils.play import play

    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    env = gymnasium.make("WumpusWorld-v0", render_mode="rgb_array", monster_start=2)
    seen: list[tuple[int, dict]] = []

    def callback(obs_t, obs_tp1, action, reward, terminated, truncated, info) -> None:
        seen.append((int(action), info))
        if len(seen) == 1:  # hold "s" (down) from the second frame on
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=ord("s")))
        if len(seen) == 6:
            pygame.event.post(pygame.event.Event(pygame.QUIT))

    play(env, fps=1000, callback=callback, seed=0, noop=LEFT)
    actions = [action for action, _ in seen]
    assert actions[0] == LEFT  # nothing pressed yet: the no-op
    assert DOWN in actions[1:]
    assert all("outcome" in info for _, info in seen)
