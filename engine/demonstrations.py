"""Demonstration records: what a demonstrator (a person or a simulator) did, step by step.

These types cross every boundary (TUI, sessions, simulators, reward learning), so they
are frozen pydantic models that serialise to the session file's documented keys.
"""

from __future__ import annotations

from datetime import UTC, datetime
from typing import Annotated, Literal

from pydantic import AfterValidator, BaseModel, ConfigDict, Field

Outcome = Literal["goal", "hole", "eaten", "timeout"]
"""How an episode ended (DESIGN §3)."""

DemonstrationSource = Literal["human", "naive", "optimal", "corrective"]


def _iso_time(value: str) -> str:
    """`value` if it is an ISO 8601 time (or date), else ValueError in plain words."""
    try:
        datetime.fromisoformat(value)
    except ValueError:
        shown = repr(value) if len(value) <= 40 else repr(value[:37]) + "..."
        raise ValueError(
            f"{shown} is not an ISO 8601 time such as 2025-01-31T09:00:00+00:00"
        ) from None
    return value


IsoTime = Annotated[str, AfterValidator(_iso_time)]
"""A time as ISO 8601 text (`now_iso`'s form), nothing else.

Why: times come from files and are exported to study tables; a free string there carried
terminal escapes (an OSC 52 clipboard write printed by `cat`) and spreadsheet formulas. A
time that parses as a time can carry neither."""


class Step(BaseModel):
    """One step of a demonstration: the joint state *before* the step, the actions, the reward.

    `intended_action` is the key the demonstrator pressed; `executed_action` is what the
    world did (they differ only when the ice slipped).
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    agent: int = Field(ge=0, description="agent cell before the step (row * ncol + col)")
    monster: int = Field(ge=0, description="monster cell before the step")
    intended_action: int = Field(ge=0, le=3, description="0 left, 1 down, 2 right, 3 up")
    executed_action: int = Field(ge=0, le=3, description="the action the world executed")
    reward: float = Field(
        allow_inf_nan=False, description="ground-truth reward received for this step"
    )


class Demonstration(BaseModel):
    """One finished episode given by a demonstrator.

    `final_agent` / `final_monster` are the joint state after the last step; with the
    steps they give every state the episode visited (s_0 ... s_T).
    """

    model_config = ConfigDict(frozen=True, extra="forbid", populate_by_name=True)

    id: str = Field(
        pattern=r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$",  # issue 12: ids are shown and told
        description="unique within the session, e.g. 'd007' (letters, digits, _ . -)",
    )
    round: int = Field(ge=0, description="the round this demonstration was given for")
    steps: tuple[Step, ...] = Field(description="the steps, in order")
    final_agent: int = Field(ge=0, description="agent cell after the last step")
    final_monster: int = Field(ge=0, description="monster cell after the last step")
    outcome: Outcome
    return_: float = Field(
        alias="return", allow_inf_nan=False, description="sum of the steps' rewards"
    )
    source: DemonstrationSource = "human"
    created_at: IsoTime | None = Field(default=None, description="ISO 8601 time it was finished")
    excluded: bool = Field(
        default=False,
        description="the demonstrator excluded this game from learning: it is kept in the "
        "file but never drawn into a training set and weighs 0 (DESIGN §9)",
    )

    @property
    def length(self) -> int:
        """Number of steps T of this demonstration."""
        return len(self.steps)

    def states(self) -> list[tuple[int, int]]:
        """Joint states visited, s_0 ... s_T, as (agent_cell, monster_cell)."""
        visited = [(s.agent, s.monster) for s in self.steps]
        visited.append((self.final_agent, self.final_monster))
        return visited


def now_iso() -> str:
    """The current UTC time as ISO 8601 (seconds), for `created_at`."""
    return datetime.now(UTC).replace(microsecond=0).isoformat()
