"""Where the agent stands against the best this world allows (DESIGN §8, "Advice a person can
act on"): the exact optimum's win rate, whether the agent is at its best, the gap in games.

Why: an agent that already wins as often as anyone can on a map gains nothing from changed
demonstrations, and telling its teacher that a feature is "wrong for the task" asks them to
correct a perfect agent. How the reward is shaped no longer changes how the agent plays then,
so every explainer says so first and recommends nothing. Below the best, the distance in games
out of 100 lets a person see progress across rounds in their own terms.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from engine.evaluation_result import EvaluationResult
from engine.world import WorldConfig

AT_BEST_MARGIN = 0.02
"""An agent whose exact win rate is at most this far below the optimum's is at its best."""

NEVER_RATE = 0.005
"""A rate below this (under half a game in 100) is a way of losing that never happens: it
rounds to 0 of 100 games, and exact evaluations leave ~1e-9 where a game cannot end so."""


@lru_cache(maxsize=64)
def best_win_rate(world: WorldConfig) -> float:
    """The win rate of the optimal policy on the true reward, computed exactly (cached per
    world: dynamic programming on the tabular model, milliseconds on the 4x4 map)."""
    from engine.planning import exact_evaluation, optimal_policy

    return float(exact_evaluation(world, optimal_policy(world)).win_rate)


def happened(rate: float) -> bool:
    """A way of losing happened in the agent's games (at least about 1 game in 200)."""
    return rate >= NEVER_RATE


def of_100(rate: float) -> int:
    """A rate as games out of 100 (people count games, not percentages)."""
    return round(100 * rate)


@dataclass(frozen=True)
class Standing:
    """The agent's exact results set against the best win rate of its world.

    `agent` is the agent's exact evaluation where one is known (else the round's sampled
    one); `best` the optimum's win rate.
    """

    agent: EvaluationResult
    best: float

    @property
    def at_best(self) -> bool:
        """Within `AT_BEST_MARGIN` of the best and never out of moves."""
        return self.agent.win_rate >= self.best - AT_BEST_MARGIN and not happened(
            self.agent.timeout_rate
        )

    @property
    def gap_games(self) -> int:
        """How many games of 100 the agent wins fewer than the best could (0 or more)."""
        return max(0, of_100(self.best) - of_100(self.agent.win_rate))

    def headline(self) -> str:
        """The standing in a few words, for a screen's heading."""
        if self.at_best:
            return "the agent is at its best: it wins as often as anyone can here"
        return (
            f"the agent wins {of_100(self.agent.win_rate)} of 100 games; the best possible "
            f"here is about {of_100(self.best)}"
        )

    def sentence(self) -> str:
        """The standing in plain words, said first in every explanation."""
        wins, best = of_100(self.agent.win_rate), of_100(self.best)
        if self.at_best:
            if best >= 100:
                luck = "every game"
            else:
                luck = (
                    f"about {wins} of 100 games; on this slippery ice no way of playing wins more"
                )
            return (
                "The agent is at its best: it wins as often as anyone can on this map "
                f"({luck}). You can finish now: more games will not make it play better, and "
                "nothing in your games needs to change."
            )
        if self.gap_games == 0:
            return (
                f"The agent wins {wins} of 100 games, about as many as the best possible here "
                f"({best}), but it still runs out of moves in some of them."
            )
        return (
            f"The agent wins {wins} of 100 games; the best possible here is about {best}, so "
            f"it is {self.gap_games} game{'s' if self.gap_games != 1 else ''} of 100 short of "
            "its best."
        )


def standing_of(world: WorldConfig, agent: EvaluationResult) -> Standing:
    """The standing of an agent evaluated as `agent` in `world`."""
    return Standing(agent=agent, best=best_win_rate(world))
