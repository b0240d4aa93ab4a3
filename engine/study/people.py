"""Simulated participants (DESIGN §13's human-like play, §15's pilot): how they play, rate
and answer.

A simulated participant plays like a person (`engine.simulated_people`: waits while the
monster passes, wrong keys, careless games, a stall), in one of three temperaments or a mix.
After a round they read the feedback their condition shows as the corrective demonstrator
does (`engine.loop.corrective`): when it asks for a change they give careful corrective
games that plan with their changed belief (still with their wrong keys and waits); when it
asks for nothing (always under `none`) they go on playing as before. They rate the agent by
what they saw it do and answer the closing questions in a few words.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal, get_args

import numpy as np

from engine.demonstrations import Demonstration
from engine.loop.corrective import CorrectiveDemonstrator
from engine.planning import NAIVE, optimal_policy
from engine.session.models import RoundRecord
from engine.simulated_people import Person, play_like_a_person, simulate_people
from engine.simulation import demonstration_id
from engine.world.config import WorldConfig

PeopleKind = Literal["hesitant", "clumsy", "careless", "mixed"]
"""The simulated people of `study simulate --people`: one temperament for all, or a mix."""

TEMPERAMENTS: dict[str, Person] = {
    # Waits a lot while the monster passes, leaves the first game standing (a stall).
    "hesitant": Person(wrong_key_rate=0.06, careless_share=0.1, hesitation=0.8, stalled_games=1),
    # Presses a wrong key often (DESIGN §13: 10-15%).
    "clumsy": Person(wrong_key_rate=0.15, careless_share=0.2, hesitation=0.3),
    # Plays half the games straight for the goal, ignoring the monster.
    "careless": Person(wrong_key_rate=0.1, careless_share=0.5, hesitation=0.2),
}
"""How each temperament plays its first games."""

EXPLANATION_LEANING = {"explained": 5.5, "shap-only": 4.0, "none": 2.5}
"""Mean of a simulated participant's 1-7 answers on the explanation questions, by condition
(a pilot's assumption: it is what the report's explanation ratings then show)."""

MAX_EXTRA_GAMES = 60
"""Most extra games a simulated participant gives for a round that still lacks a win."""


def temperament(kind: PeopleKind, rng: np.random.Generator) -> str:
    """The temperament of one participant: `kind` itself, or drawn for 'mixed'."""
    if kind not in get_args(PeopleKind):
        raise ValueError(f"people must be one of {', '.join(get_args(PeopleKind))}, got {kind!r}")
    if kind != "mixed":
        return kind
    return str(rng.choice(sorted(TEMPERAMENTS)))


@dataclass(frozen=True)
class SimulatedParticipant:
    """One simulated participant: temperament, their reading of the feedback, their seed."""

    temperament: str
    condition: str
    seed: int
    reader: CorrectiveDemonstrator = field(default_factory=CorrectiveDemonstrator)

    @property
    def person(self) -> Person:
        """How they play."""
        return TEMPERAMENTS[self.temperament]

    def after_round(self, record: RoundRecord) -> SimulatedParticipant:
        """The participant after reading round `record`'s feedback under their condition."""
        return replace(self, reader=self.reader.after_round(self.condition, record))  # type: ignore[arg-type]

    def games(
        self, config: WorldConfig, n: int, *, round_index: int, first_index: int
    ) -> list[Demonstration]:
        """`n` games for round `round_index`, ids from `first_index` (deterministic).

        Round 0, and rounds whose feedback asked for nothing: their own play
        (`simulate_people`; the stall only in their first game). Otherwise careful
        corrective games planned with the changed belief, with their wrong keys and waits.
        """
        seed = int(
            np.random.SeedSequence([self.seed, round_index, first_index]).generate_state(1)[0]
        )
        belief = self.reader.belief
        if round_index == 0 or belief == NAIVE:
            person = self.person if first_index == 0 else replace(self.person, stalled_games=0)
            return simulate_people(
                config, n, seed, person=person, round=round_index, first_index=first_index
            )
        careful = Person(
            wrong_key_rate=max(self.person.wrong_key_rate * 0.7, belief.random_action_rate),
            careless_share=0.0,
            hesitation=self.person.hesitation,
        )
        rng = np.random.default_rng(seed)
        policy = optimal_policy(config, belief)
        return [
            play_like_a_person(
                config,
                careful,
                rng,
                stalled=False,
                policy=policy,
                demo_id=demonstration_id(first_index + i),
                round_index=round_index,
            )
            for i in range(n)
        ]

    def changes_play(self) -> bool:
        """Whether the feedback read so far changed how they play (careful corrective games)."""
        return self.reader.belief != NAIVE

    def rating(self, win_rate: float, round_index: int) -> int:
        """Their 1-7 rating of how well the agent did (what they saw, with some noise)."""
        rng = np.random.default_rng([self.seed, round_index, 7])
        return int(np.clip(round(1 + 6 * win_rate + rng.normal(0.0, 0.7)), 1, 7))

    def interview(self, last_rating: int) -> dict[str, str]:
        """Their answers to the closing questions: explanation questions start with a 1-7
        number (what the report reads as a rating), the rest in words."""
        rng = np.random.default_rng([self.seed, 99])
        lean = EXPLANATION_LEANING.get(self.condition, 3.0)

        def likert() -> int:
            return int(np.clip(round(lean + rng.normal(0.0, 1.0)), 1, 7))

        shown = {
            "explained": "the advice in words",
            "shap-only": "the chart",
            "none": "the numbers",
        }[self.condition]
        return {
            "understood": f"{likert()} - mostly, from {shown}",
            "helpful": f"{likert()} - {shown} helped me choose my next games",
            "trust": f"{likert()} - I believed {shown} more or less",
            "effort": "Some effort: I had to slow down near the monster.",
            "success": f"{last_rating} of 7",
            "improve": "Bigger letters and fewer games per round.",
        }
