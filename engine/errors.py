"""Errors the engine raises, so that callers (the TUI, the CLI, notebooks) can tell them apart."""

from __future__ import annotations


class WumpusError(Exception):
    """Base class of every error the engine raises on purpose."""


class Cancelled(WumpusError):
    """Long work (training, attribution, an LLM call) was cancelled by its caller."""


class DemonstrationError(WumpusError, ValueError):
    """A demonstration does not fit the world (wrong map, impossible step, ...).

    The message names the demonstration and, where there is one, the step.
    """


class SettingError(WumpusError, ValueError):
    """A setting is out of its range; `field` names it, `problem` says what is wrong.

    Why two parts: the type that validates itself names its own field ("rounds must be 0 or
    more, got -1"), and a caller that knows the setting by another name (the CLI's
    `--rounds`) can say the same problem in its own words.
    """

    def __init__(self, field: str, problem: str) -> None:
        """The error of `field`: the message is the field's name, then `problem`."""
        super().__init__(f"{field} {problem}")
        self.field = field
        self.problem = problem
