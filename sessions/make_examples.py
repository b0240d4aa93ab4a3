"""Make the example sessions in this folder (DESIGN §2): valid session files for newcomers,
demos and tests, written by the simulated demonstrators.

    python sessions/make_examples.py            # rewrites the examples beside this script
    python sessions/make_examples.py --out DIR  # somewhere else

One session per slip level with the 15 naive demonstrations given and no round trained yet
(open one and the app goes straight to training), and one with two finished rounds (round 0
and a corrective round 1 with its explanation), waiting for the user's rating.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from engine.loop.corrective import CorrectiveDemonstrator
from engine.loop.pipeline import run_round
from engine.loop.sampling import derive_seed
from engine.session import LoopSettings, Session, SessionStore, WorldSettings
from engine.simulation import simulate_demonstrations
from engine.stages import Stage

CREATED_AT = "2025-01-01T00:00:00+00:00"
"""A fixed creation time, so regenerated files differ only where results differ."""

SLIPS = (0.0, 0.1, 0.2)
TWO_ROUNDS_ID = "example-two-rounds"


def example_id(slip: float) -> str:
    """The id of the untrained example at `slip`: 'example-slip-0', 'example-slip-0-1', ..."""
    return "example-slip-" + f"{slip:g}".replace(".", "-")


def untrained_example(slip: float, seed: int = 0) -> Session:
    """15 naive demonstrations at `slip`, no round yet."""
    session = Session(
        id=example_id(slip),
        name=f"Example: naive demonstrations, slip {slip:g}",
        created_at=CREATED_AT,
        world=WorldSettings(slip=slip),
        loop=LoopSettings(seed=seed),
    )
    demonstrations = simulate_demonstrations(
        session.world.to_config(), "naive", 15, derive_seed(seed, 0, "demonstrate")
    )
    return session.changed(demonstrations=demonstrations)


def two_round_example(slip: float = 0.0, seed: int = 1) -> Session:
    """Round 0 on naive demonstrations, then a corrective round 1; both explained.

    Seed 1: its round 0 is below its best (caught by the monster), so the explanation has
    advice to follow, and round 1 is at its best. Seed 0's round 0 is already at its best,
    where the explanation asks for nothing and suggests finishing."""
    session = untrained_example(slip, seed).model_copy(
        update={"id": TWO_ROUNDS_ID, "name": f"Example: two rounds, slip {slip:g}"}
    )
    config = session.world.to_config()
    session = run_round(session, save=lambda _s: None)
    stages = [*session.rounds[0].stages_done, Stage.REVIEW, Stage.RATE]
    session = session.with_round_changes(0, stages_done=stages, rating=2, choice="correct")
    demonstrator = CorrectiveDemonstrator().after_round(session.condition, session.rounds[0])
    corrective = demonstrator.demonstrate(
        config,
        session.loop.corrective_demonstrations,
        derive_seed(seed, 1, "demonstrate"),
        round_index=1,
        first_index=len(session.demonstrations),
    )
    session = session.changed(demonstrations=[*session.demonstrations, *corrective])
    return run_round(session, save=lambda _s: None)


def make_examples(folder: Path) -> list[Path]:
    """Write every example session into `folder`; returns the files written."""
    store = SessionStore(folder)
    sessions = [untrained_example(slip) for slip in SLIPS] + [two_round_example()]
    return [store.save(session, path=folder / f"{session.id}.json") for session in sessions]


def main() -> None:
    """Command-line entry: write the examples (beside this script by default)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent)
    args = parser.parse_args()
    for path in make_examples(args.out):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
