"""What can go wrong with where jobs run (`engine.loop.cluster`, `engine.loop.ray_jobs`).

Apart so that the executors and their caller share these without importing each other.
"""

from __future__ import annotations

from engine.errors import WumpusError

RAY_INSTALL = "pip install 'wumpus-tui[cluster]'"
"""The line that installs Ray beside this package (the `cluster` extra)."""


class ClusterError(WumpusError):
    """The chosen executor cannot run (Ray missing, a cluster that cannot be reached)."""


class JobFailed(WumpusError):
    """A job failed for good: on Ray, its worker died twice (the first death is retried).

    `index` is the job's position in `jobs`, so the caller can name it in its own words (an
    experiment says which slip and seed)."""

    def __init__(self, index: int, reason: str) -> None:
        super().__init__(reason)
        self.index = index
        self.reason = reason
