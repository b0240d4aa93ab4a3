"""Helpers of the loop tests: small sessions of simulated demonstrations."""

from __future__ import annotations

from engine.session import LoopSettings, Session, WorldSettings
from engine.simulation import simulate_demonstrations


def naive_session(slip: float = 0.0, *, condition: str = "explained", seed: int = 0) -> Session:
    """A session with round 0's 15 naive demonstrations given, nothing trained."""
    session = Session(
        id=f"test-{condition}-{seed}",
        name="loop test",
        condition=condition,
        world=WorldSettings(slip=slip),
        loop=LoopSettings(episodes=200, seed=seed),
    )
    demos = simulate_demonstrations(session.world.to_config(), "naive", 15, seed)
    return session.changed(demonstrations=demos)
