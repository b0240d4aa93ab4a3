"""The `.npz` for the imitation library (issue 24): the tabular model as the project has it,
and games as state ids padded to the horizon whose visit counts are exactly the project's
empirical visitation (what imitation's MCE IRL computes from trajectories)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from engine import TabularModel, WorldConfig, simulate_demonstrations
from engine.imitation_data import imitation_arrays, save_arrays
from engine.irl import IRLSettings
from engine.irl.trainer import build_problem
from engine.session import SessionStore
from engine.session.export_imitation import imitation_export, write_imitation
from wumpus_tui.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "sessions"


def _games(config: WorldConfig) -> list:
    """Naive and optimal games, some ending early, some timing out (max_steps is short)."""
    return [
        *simulate_demonstrations(config, "naive", 8, seed=1),
        *simulate_demonstrations(config, "optimal", 7, seed=2, first_index=8),
    ]


def _imitation_occupancy(obs: np.ndarray, n_states: int) -> np.ndarray:
    """imitation's `MCEIRL._set_demo_from_trajectories` (undiscounted): visits / games."""
    counts = np.zeros(n_states)
    for row in obs:
        np.add.at(counts, row, 1.0)
    return counts / len(obs)


@pytest.mark.parametrize(
    "config",
    [WorldConfig(slip=0.1, max_steps=12), WorldConfig(slip=0.2), WorldConfig("8x8", slip=0.1)],
    ids=["4x4-timeouts", "4x4", "8x8"],
)
def test_the_padded_games_occupy_the_states_the_project_learns_from(
    config: WorldConfig,
) -> None:
    games = _games(config)
    arrays = imitation_arrays(config, games)
    model = TabularModel.from_config(config)
    problem = build_problem(config, games, IRLSettings())
    horizon = int(arrays["horizon"])
    assert horizon == problem.horizon
    assert arrays["obs"].shape == (len(games), horizon + 1)
    assert arrays["acts"].shape == arrays["rews"].shape == (len(games), horizon)
    occupancy = _imitation_occupancy(arrays["obs"], model.n_states)
    np.testing.assert_allclose(occupancy, problem.counts / problem.n_demonstrations, atol=1e-12)
    assert occupancy.sum() == pytest.approx(horizon + 1)  # imitation's invariant


def test_the_model_arrays_are_the_projects() -> None:
    config = WorldConfig(slip=0.1)
    games = _games(config)
    arrays = imitation_arrays(config, games)
    model = TabularModel.from_config(config)
    np.testing.assert_array_equal(arrays["transition"], model.P)
    np.testing.assert_allclose(arrays["transition"].sum(axis=2), 1.0)
    np.testing.assert_array_equal(arrays["initial_state_dist"], model.start_distribution)
    np.testing.assert_array_equal(arrays["reward"], model.entry_reward)
    assert arrays["goal_state"].sum() == int((model.outcome_of_state == "goal").sum()) > 0
    assert arrays["features"].shape == (model.n_states, 5) and not arrays["features"][-1].any()


def test_each_game_is_its_states_then_the_absorbing_state() -> None:
    config = WorldConfig(slip=0.1, max_steps=12)
    games = _games(config)
    arrays = imitation_arrays(config, games)
    model = TabularModel.from_config(config)
    assert set(arrays["terminal"]) == {True, False}  # both endings are in the sample
    for i, game in enumerate(games):
        length = int(arrays["lengths"][i])
        assert length == game.length
        states = [model.state_index(a, m) for a, m in game.states()]
        assert list(arrays["obs"][i, : length + 1]) == states
        assert (arrays["obs"][i, length + 1 :] == model.absorbing).all()
        assert list(arrays["acts"][i, :length]) == [s.intended_action for s in game.steps]
        assert arrays["rews"][i].sum() == pytest.approx(game.return_)
        assert arrays["terminal"][i] == (game.outcome != "timeout")
        # Every step is possible in the model: the absorbing padding too.
        for t in range(int(arrays["horizon"])):
            s, a, s_next = arrays["obs"][i, t], arrays["acts"][i, t], arrays["obs"][i, t + 1]
            assert arrays["transition"][s, a, s_next] > 0


def test_the_file_loads_without_pickle(tmp_path: Path) -> None:
    config = WorldConfig(slip=0.1)
    arrays = imitation_arrays(config, _games(config))
    save_arrays(tmp_path / "games.npz", arrays)
    with np.load(tmp_path / "games.npz", allow_pickle=False) as loaded:
        assert set(loaded.files) == set(arrays)
        for key, value in arrays.items():
            np.testing.assert_array_equal(loaded[key], value)


def test_the_command_writes_one_file_per_session_without_excluded_games(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    study = tmp_path / "study"
    store = SessionStore(study)
    for path in EXAMPLES.glob("*.json"):
        store.save(store.load(path), path=study / path.name)
    session = store.load(study / "example-two-rounds.json")
    store.save(session.with_excluded(session.demonstrations[0].id, True))
    out = tmp_path / "out"
    assert main(["export", "--sessions-dir", str(study), "--out", str(out), "--format",
                 "imitation"]) == 0  # fmt: skip
    files = sorted(p.name for p in (out / "imitation").iterdir())
    assert files == sorted(f"{p.stem}.npz" for p in EXAMPLES.glob("*.json"))
    with np.load(out / "imitation" / "example-two-rounds.npz", allow_pickle=False) as loaded:
        ids = list(loaded["demonstration_ids"])
        assert session.demonstrations[0].id not in ids
        assert len(ids) == len(session.demonstrations) - 1
    assert "(19 games)" in capsys.readouterr().out
    assert main(["export", "--sessions-dir", str(study), "--out", str(out), "--format",
                 "imitation"]) == 1  # fmt: skip
    assert "--force" in capsys.readouterr().err


def test_a_session_without_games_is_skipped_and_named(tmp_path: Path) -> None:
    store = SessionStore(tmp_path / "study")
    store.create("Ada").close()
    store.save(store.load(EXAMPLES / "example-slip-0.json"), path=tmp_path / "study" / "x.json")
    export = imitation_export(tmp_path / "study")
    assert [reason for _, reason in export.skipped] == ["no games to learn from"]
    assert list(export.arrays) == ["example-slip-0"]
    assert write_imitation(export, tmp_path / "out")[0].name == "example-slip-0.npz"
