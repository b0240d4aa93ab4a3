"""`study simulate --cluster ray`: the door's steps here, the visits as Ray tasks, and each
participant's session saved here; the files agree with the pool's (issue 23)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from float_tolerance import float_differences
from study_helpers import small_settings

from engine.study import Study
from engine.study.simulate import simulate_study

CLOCK = {"training_seconds", "stage_seconds", "created_at", "updated_at", "time", "completed_at"}


def _comparable(data: Any) -> Any:
    if isinstance(data, dict):
        return {k: _comparable(v) for k, v in data.items() if k not in CLOCK}
    if isinstance(data, list):
        return [_comparable(v) for v in data]
    return data


def test_simulating_on_ray_writes_what_the_pool_writes(tmp_path: Path, local_ray: Any) -> None:
    settings = small_settings(conditions=("explained", "none"))
    folders = {}
    for cluster in ("local", "ray"):
        folder = tmp_path / cluster
        Study.create(folder, settings)
        result = simulate_study(folder, 2, seed=5, workers=2, cluster=cluster)  # type: ignore[arg-type]
        assert all(run.done for run in result.participants)
        folders[cluster] = folder
    for name in ("P001.json", "P002.json"):
        pool, ray = (json.loads((folders[c] / "sessions" / name).read_bytes()) for c in folders)
        assert not float_differences(_comparable(pool), _comparable(ray)), name
    consents = [p.consent for p in Study.open(folders["ray"]).participants()]
    assert consents == ["agreed", "agreed"]
