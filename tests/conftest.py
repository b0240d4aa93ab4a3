"""Suite-wide settings: one torch thread (two shared cores), a fixed hypothesis profile."""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

from collections.abc import Iterator
from typing import Any

import pytest
from hypothesis import settings

settings.register_profile("ci", deadline=None, max_examples=60, derandomize=True)
settings.load_profile("ci")


def pytest_configure(config: object) -> None:
    """Pin torch to one thread when it is importable; lazily, so plain tests stay fast."""
    try:
        import torch
    except ImportError:  # pragma: no cover - torch is a dependency
        return
    torch.set_num_threads(1)


@pytest.fixture(scope="session")
def local_ray() -> Iterator[Any]:
    """One local Ray of 2 CPUs for every test that runs Ray tasks (started once: a start costs
    seconds); skipped, with the reason shown, where Ray is not installed."""
    ray = pytest.importorskip(
        "ray", reason="Ray is not installed (pip install 'wumpus-tui[cluster]')"
    )
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ray.init(
        num_cpus=2,
        include_dashboard=False,
        log_to_driver=False,
        logging_level="ERROR",
        object_store_memory=128 * 1024 * 1024,
    )
    yield ray
    ray.shutdown()
