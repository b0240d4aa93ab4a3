"""`--cluster ray` runs the same jobs as the process pool, with the same results (DESIGN §16).

Ray is started by the test (a local Ray of 2 CPUs) once per module; the pool and Ray run the
same sessions and their files must agree in every field but wall times and the random id.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
from float_tolerance import float_differences

from engine.loop.cluster import ClusterError, run_jobs
from engine.loop.experiment import ExperimentSettings, run_experiment

ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'wumpus-tui[cluster]')")

WALL_TIMES = {"training_seconds", "stage_seconds", "seconds", "created_at", "updated_at", "time"}
"""Fields that differ between two identical runs: wall times and clock readings."""


def _comparable(data: Any) -> Any:
    """A session file's content minus wall times, clock readings and its random id."""
    if isinstance(data, dict):
        return {k: _comparable(v) for k, v in data.items() if k not in WALL_TIMES and k != "id"}
    if isinstance(data, list):
        return [_comparable(v) for v in data]
    return data


def _files(folder: Path) -> dict[str, Any]:
    """The session files of a folder by session name (ids carry a random suffix)."""
    out = {}
    for path in folder.glob("*.json"):
        data = json.loads(path.read_bytes())
        out[data["name"]] = _comparable(data)
    return out


def test_ray_writes_the_same_session_files_as_the_pool(tmp_path: Path, local_ray: Any) -> None:
    """Seeds 0-3 at slips 0 and 0.1: the files agree, exact parts exactly, floats to 1e-9."""
    base = ExperimentSettings(
        slips=(0.0, 0.1), seeds=(0, 1, 2, 3), rounds=1, exact_evaluation=True, workers=2
    )
    pool = run_experiment(replace(base, sessions_dir=tmp_path / "pool"))
    on_ray = run_experiment(replace(base, sessions_dir=tmp_path / "ray", cluster="ray"))
    pool_files, ray_files = _files(tmp_path / "pool"), _files(tmp_path / "ray")
    assert len(pool_files) == 8
    assert pool_files.keys() == ray_files.keys()
    for name in pool_files:
        assert not float_differences(pool_files[name], ray_files[name]), name
    strip = ("train_seconds",)
    rows = [
        [{k: v for k, v in r.items() if k not in strip} for r in x.rows] for x in (pool, on_ray)
    ]
    assert not float_differences(rows[0], rows[1])


def _dies_once(marker: str, value: int, progress: Any = None, should_stop: Any = None) -> int:
    """A job whose first attempt kills its own worker process (as the OOM killer would)."""
    path = Path(marker)
    if not path.exists():
        path.write_text("died once")
        os._exit(1)
    if progress is not None:
        progress(("done", value))
    return value * value


def _always_dies(marker: str, progress: Any = None, should_stop: Any = None) -> int:
    os._exit(1)


def test_a_task_whose_worker_dies_is_retried_once(tmp_path: Path, local_ray: Any) -> None:
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers can't import tests
    events: list[Any] = []
    jobs = [(str(tmp_path / f"m{i}"), i) for i in range(3)]
    results = run_jobs(_dies_once, jobs, 2, events.append, cluster="ray")
    assert results == [0, 1, 4]
    assert sorted(events) == [("done", 0), ("done", 1), ("done", 2)]


def test_a_task_that_dies_twice_is_reported_by_its_index(tmp_path: Path, local_ray: Any) -> None:
    from engine.loop.cluster import JobFailed

    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    with pytest.raises(JobFailed) as failed:
        run_jobs(_always_dies, [(str(tmp_path),)], 1, None, cluster="ray")
    assert failed.value.index == 0
    assert "died twice" in str(failed.value)


def test_without_ray_the_cluster_option_says_how_to_install_it(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from wumpus_tui.cli import main

    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` now fails, as uninstalled
    with pytest.raises(ClusterError, match=r"pip install 'wumpus-tui\[cluster\]'"):
        run_jobs(_dies_once, [("x", 1)], 1, None, cluster="ray")
    code = main(["experiment", "--slip", "0", "--rounds", "0", "--exact", "--cluster", "ray"])
    assert code == 1
    assert "pip install 'wumpus-tui[cluster]'" in capsys.readouterr().err


def test_ray_address_goes_with_the_ray_cluster(capsys: pytest.CaptureFixture[str]) -> None:
    from wumpus_tui.cli import main

    assert main(["experiment", "--ray-address", "127.0.0.1:1", "--rounds", "0"]) == 2
    assert "--ray-address goes with --cluster ray" in capsys.readouterr().err
