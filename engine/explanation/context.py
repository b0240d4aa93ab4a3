"""What an explainer is told about a round (`ExplanationContext`) and the prompt built from it.

One frozen record crosses from the round pipeline to every explainer, so that the offline
rules, the LLM prompt and the consistency test all see exactly the same numbers.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from engine.attribution.types import FeatureSummary
from engine.evaluation_result import EvaluationResult
from engine.explanation.catalogue import feature_catalogue
from engine.explanation.prompts import EXPLANATION, MANUAL, load_template
from engine.explanation.standing import AT_BEST_MARGIN, Standing, best_win_rate
from engine.features import FEATURE_NAMES
from engine.world import WorldConfig

OUTCOME_WORDS = {
    "goal": "reached the goal",
    "hole": "fell into a hole",
    "eaten": "were caught by the monster",
    "timeout": "ran out of moves",
}
"""How a game ended, in words (plural: 'of the games, 7 reached the goal')."""


@dataclass(frozen=True)
class TrainingGame:
    """One game a round learned from, as the person knows it.

    `label` is the one number the person sees everywhere ("game 4": the session's fourth
    game, games left out included); `round` the round it was played in; `drawn_again` says it
    was drawn from an earlier round into this one (a person who played it long ago should be
    told it was used again).
    """

    label: str
    round: int
    outcome: str
    drawn_again: bool = False

    def __post_init__(self) -> None:
        """Reject outcomes the words do not know (why: they reach the prompt)."""
        if self.outcome not in OUTCOME_WORDS:
            raise ValueError(f"TrainingGame.outcome must be one of {sorted(OUTCOME_WORDS)}")
        if self.round < 0:
            raise ValueError(f"TrainingGame.round must be >= 0, got {self.round}")


@dataclass(frozen=True)
class ExplanationContext:
    """Everything an explainer is told about one round.

    `summary` holds one `FeatureSummary` per feature in the network's input order;
    `previous` holds the earlier rounds' evaluations, oldest first, so trends can be named.
    `training_outcomes` counts the round's training games by how they ended (goal, hole,
    eaten, timeout); `excluded_games` names the games the person left out of learning
    ("game 4"), so the explanation can say what it did not learn from; `stalled_games` names
    the included training games that ran out of moves (a game left standing teaches the
    agent to stand), so the person can leave one out that they did not mean. `world` is
    kept as a `WorldConfig`; settings with its fields (a session's `WorldSettings`) are
    turned into one, so the prompt describes the map the world itself builds.

    `training_games` names each game the round learned from (label, round, outcome, drawn
    again), so advice can name the games it is about; `training_outcomes` is counted from them
    when not given. `agent_exact` is the agent's exact evaluation when `evaluation` was
    sampled, and `best_win_rate` the optimum's (None: computed from `world`, cached): the
    agent is "at its best" by the exact figures (`standing`). `first_round_games` is how many
    games round 0 had ("game 4, from your first 15").
    """

    world: WorldConfig
    summary: tuple[FeatureSummary, ...]
    evaluation: EvaluationResult
    round_number: int = 0
    previous: tuple[EvaluationResult, ...] = ()
    training_outcomes: Mapping[str, int] = field(default_factory=dict)
    excluded_games: tuple[str, ...] = ()
    stalled_games: tuple[str, ...] = ()
    training_games: tuple[TrainingGame, ...] = ()
    agent_exact: EvaluationResult | None = None
    best_win_rate: float | None = None
    first_round_games: int | None = None

    def __post_init__(self) -> None:
        """Reject contexts that would make a misleading prompt (why: checks key on names)."""
        names = [item.name for item in self.summary]
        if not names:
            raise ValueError("ExplanationContext.summary is empty: it needs one row per feature")
        if len(set(names)) != len(names):
            raise ValueError(f"ExplanationContext.summary names a feature twice: {names}")
        unknown = [name for name in names if name not in FEATURE_NAMES]
        if unknown:  # issue 12: free text from a file must never reach the prompt
            raise ValueError(f"ExplanationContext.summary names unknown features: {unknown!r}")
        if self.round_number < 0:
            raise ValueError(f"round_number must be >= 0, got {self.round_number}")
        unknown = set(self.training_outcomes) - set(OUTCOME_WORDS)
        if unknown:
            raise ValueError(f"training_outcomes has unknown outcomes {sorted(unknown)}")
        if not isinstance(self.world, WorldConfig):  # a session's WorldSettings: .to_config()
            raise TypeError(f"world must be a WorldConfig, got {type(self.world).__name__}")
        object.__setattr__(self, "summary", tuple(self.summary))
        object.__setattr__(self, "previous", tuple(self.previous))
        object.__setattr__(self, "training_outcomes", dict(self.training_outcomes))
        object.__setattr__(self, "excluded_games", tuple(self.excluded_games))
        object.__setattr__(self, "stalled_games", tuple(self.stalled_games))
        object.__setattr__(self, "training_games", tuple(self.training_games))
        if self.training_games and not self.training_outcomes:
            counts: dict[str, int] = {}
            for game in self.training_games:
                counts[game.outcome] = counts.get(game.outcome, 0) + 1
            object.__setattr__(self, "training_outcomes", counts)
        if self.best_win_rate is not None and not 0.0 <= self.best_win_rate <= 1.0:
            raise ValueError(f"best_win_rate must be in [0, 1], got {self.best_win_rate}")

    @property
    def standing(self) -> Standing:
        """The agent's exact results against the best of its world (at its best or how far)."""
        agent = self.agent_exact if self.agent_exact is not None else self.evaluation
        best = best_win_rate(self.world) if self.best_win_rate is None else self.best_win_rate
        return Standing(agent=agent, best=best)

    def games_lost(self, outcome: str) -> tuple[TrainingGame, ...]:
        """The training games that ended with `outcome`, in the order played."""
        return tuple(game for game in self.training_games if game.outcome == outcome)

    def feature(self, name: str) -> FeatureSummary | None:
        """The summary row of feature `name`, or None if the round has none."""
        return next((item for item in self.summary if item.name == name), None)


def _map_rows(world: WorldConfig) -> tuple[list[str], list[tuple[int, int]]]:
    """The map's rows (letters) and its track cells as (row, column)."""
    world_map = world.world_map
    return list(world_map.rows), [world_map.row_col(cell) for cell in world_map.track]


def _cell_words(row: int, col: int) -> str:
    """A cell in words, counted from 1 (people do not count from 0)."""
    return f"row {row + 1}, column {col + 1}"


def slip_sentence(slip: float) -> str:
    """The slip rule in plain words."""
    if slip <= 0:
        return "The ice is not slippery: every move goes where the agent wants."
    return (
        f"The ice is slippery: on every move there is a {slip:.0%} chance that the agent "
        "slips and moves in a random direction instead (by luck it may still be the one "
        "it wanted)."
    )


def monster_start_sentence(world: WorldConfig) -> str:
    """Where the monster starts, in plain words."""
    start = world.monster_start
    if start == "random":
        return "At the start of every game the monster is put on a random cell of its track."
    row, col = world.world_map.row_col(int(start))
    return f"At the start of every game the monster is on {_cell_words(row, col)}."


def build_manual(world: WorldConfig) -> str:
    """The task manual (`prompts/manual.md`) filled in for this world."""
    rows, track = _map_rows(world)
    grid = [list(row) for row in rows]
    for row, col in track:
        grid[row][col] = "M"
    drawn = "\n".join("    " + " ".join(line) for line in grid)
    track_words = "; ".join(_cell_words(row, col) for row, col in track)
    return load_template(MANUAL).substitute(
        map=drawn,
        track=f"the monster only walks on these cells ({track_words}). They are safe ice.",
        monster_start=monster_start_sentence(world),
        slip_sentence=slip_sentence(world.slip),
        max_steps=str(world.max_steps),
    )


def _number(value: float | None) -> str:
    """A statistic for the table: four decimals, or `undefined`."""
    return "undefined" if value is None else f"{value:.4f}"


def summary_table(summary: tuple[FeatureSummary, ...]) -> str:
    """The Shapley summary as a markdown table (mean, std, mean |phi|, rho, effect)."""
    lines = ["| feature | mean | std | mean abs phi | rho | effect |", "|---|---|---|---|---|---|"]
    for item in summary:
        lines.append(
            f"| {item.name} | {_number(item.mean)} | {_number(item.std)} | "
            f"{_number(item.mean_abs)} | {_number(item.direction)} | {item.effect} |"
        )
    return "\n".join(lines)


def metrics_text(evaluation: EvaluationResult) -> str:
    """The round's evaluation as a short list."""
    games = (
        "computed exactly over all possible games"
        if evaluation.episodes == 0
        else f"{evaluation.episodes} test games with the true points"
    )
    return "\n".join(
        [
            f"- tested on: {games}",
            f"- win rate: {evaluation.win_rate:.1%}",
            f"- mean return (points per game): {evaluation.mean_return:.2f}",
            f"- eaten by the monster: {evaluation.eaten_rate:.1%}",
            f"- fell into a hole: {evaluation.hole_rate:.1%}",
            f"- ran out of moves: {evaluation.timeout_rate:.1%}",
        ]
    )


def history_text(context: ExplanationContext) -> str:
    """Earlier rounds' results as a table, or a note that this is the first round."""
    if not context.previous:
        return "This is the first round: there are no earlier results to compare with."
    first = context.round_number - len(context.previous)
    lines = [
        "Earlier rounds:",
        "",
        "| round | win rate | mean return | eaten | hole | out of moves |",
        "|---|---|---|---|---|---|",
    ]
    for offset, ev in enumerate(context.previous):
        lines.append(
            f"| {max(first + offset, 0)} | {ev.win_rate:.1%} | {ev.mean_return:.2f} | "
            f"{ev.eaten_rate:.1%} | {ev.hole_rate:.1%} | {ev.timeout_rate:.1%} |"
        )
    return "\n".join(lines)


def training_games_text(context: ExplanationContext) -> str:
    """How the round's training games ended, and which games the person excluded."""
    counts = context.training_outcomes
    total = sum(counts.values())
    lines = []
    if total:
        lines.append(f"The agent learned from {total} games. Of these:")
        lines += [
            f"- {counts.get(outcome, 0)} ({counts.get(outcome, 0) / total:.0%}) {words}"
            for outcome, words in OUTCOME_WORDS.items()
        ]
    else:
        lines.append("How the training games ended was not recorded.")
    if context.excluded_games:
        lines.append(
            "The person excluded these games from learning (the agent did not learn from "
            f"them): {', '.join(context.excluded_games)}."
        )
    else:
        lines.append("The person excluded no games.")
    if context.stalled_games:
        lines.append(
            "These games the agent learned from ran out of moves: "
            f"{', '.join(context.stalled_games)}."
        )
    if context.training_games:
        lines += ["", "Each game it learned from (the person knows them by these numbers):"]
        for game in context.training_games:
            came = (
                f"drawn again from round {game.round}"
                if game.drawn_again
                else f"played in round {game.round}"
            )
            lines.append(f"- {game.label}: {came}, {_SINGULAR_OUTCOME[game.outcome]}")
        again = [game.label for game in context.training_games if game.drawn_again]
        if again:
            lines.append(
                f"{len(again)} of them were drawn again from earlier rounds ({', '.join(again)}): "
                "when advice is about one of these, say which round it came from and that it "
                'was used again (for example "game 4, from your first 15, was used again").'
            )
    return "\n".join(lines)


_SINGULAR_OUTCOME = {
    "goal": "reached the goal",
    "hole": "fell into a hole",
    "eaten": "was caught by the monster",
    "timeout": "ran out of moves",
}


def standing_text(context: ExplanationContext) -> str:
    """Where the agent stands against the best this map allows, for the prompt."""
    standing = context.standing
    agent = standing.agent
    exact = "computed exactly" if agent.episodes == 0 else f"over {agent.episodes} test games"
    lines = [
        f"- the best win rate any way of playing reaches on this map: {standing.best:.1%} "
        "(computed exactly)",
        f"- the agent's win rate ({exact}): {agent.win_rate:.1%}; it ran out of moves in "
        f"{agent.timeout_rate:.1%}",
        f"- gap to the best: {standing.gap_games} games of 100",
    ]
    if standing.at_best:
        lines.append(
            f"- THE AGENT IS AT ITS BEST (within {100 * AT_BEST_MARGIN:g} points of the best "
            "and never out of moves). "
            'Say so first, in plain words ("it wins as often as anyone can on this map"), '
            "suggest finishing, give an EMPTY list of recommendations and assess no feature "
            "as `wrong`: how the reward is shaped does not change how it plays now."
        )
    else:
        lines.append(
            "- The agent is below its best. Say first, in games out of 100, how far it is from "
            'the best (for example "it wins 62 of 100 games; the best possible here is about '
            '79").'
        )
    return "\n".join(lines)


def world_text(world: WorldConfig) -> str:
    """The world's settings as a short list."""
    start = world.monster_start
    start_words = "a random cell of its track" if start == "random" else f"cell {start}"
    return "\n".join(
        [
            f"- map: {world.map_name}",
            f"- slip chance per move: {world.slip:g}",
            f"- monster starts on: {start_words}",
            f"- move limit per game: {world.max_steps}",
        ]
    )


def build_prompt(context: ExplanationContext) -> str:
    """The full explanation prompt for an LLM (`prompts/explanation.md` filled in).

    Built from the same context the offline explainer reads, so both explain the same numbers.
    """
    catalogue = feature_catalogue()
    names = [item.name for item in context.summary]
    features = "\n".join(f"- `{name}`: {catalogue.description(name)}" for name in names)
    return load_template(EXPLANATION).substitute(
        manual=build_manual(context.world),
        features=features,
        round_number=str(context.round_number),
        summary_table=summary_table(context.summary),
        world=world_text(context.world),
        metrics=metrics_text(context.evaluation),
        history=history_text(context),
        training_games=training_games_text(context),
        standing=standing_text(context),
        effects_example=", ".join(f'"{n}": "rises | falls | negligible"' for n in names),
        assessments_example=", ".join(f'"{n}": "right | wrong | unclear"' for n in names),
        importance_example=", ".join(f'"{n}"' for n in names),
    )
