"""`ResultsScreen`: what the agent learned — explanation, checks, Shapley chart, metrics, history.

Keys lead on: watch the agent (replay), give corrective demonstrations, or finish. The rating
is asked before either choice, so every round carries the demonstrator's judgement.
"""

from __future__ import annotations

from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Horizontal, VerticalScroll
from textual.widgets import Footer, Static

from engine.session import RoundRecord
from engine.stages import Stage
from wumpus_tui.games import learned_from_line
from wumpus_tui.markdown_budget import MARKDOWN_CHARS
from wumpus_tui.screens.base import WumpusScreen
from wumpus_tui.session_edits import RoundChanged
from wumpus_tui.widgets.budgeted_markdown import BudgetedMarkdown
from wumpus_tui.widgets.round_history import RoundHistory
from wumpus_tui.widgets.shap_chart import AT_BEST_LEGEND, FEATURE_LABELS, ShapChart
from wumpus_tui.widgets.shap_chart import LEGEND as CHART_LEGEND

CHECK_TITLES = {
    "contradiction": "⚠ Contradiction",
    "failure_advice": "⚠ Bad advice",
    "malformed": "⚠ Unusable reply",
    "error": "⚠ Explainer failed",
    "information": "ℹ Note",
    "needless_change": "⚠ Not needed",
    "against_figures": "⚠ Against the figures",
    "self_contradiction": "⚠ Advice that pulls both ways",
}


PANEL_HINTS = {
    False: "Tab: the chart, the rounds and the games learned from",
    True: "Tab: back to the explanation",
}
"""Below 80x24 one column shows at a time; this line says how to reach the other."""


def metrics_line(record: RoundRecord) -> str:
    """The round's evaluation in one line."""
    ev = record.evaluation
    if ev is None:
        return "Not evaluated yet."
    games = f"{ev.episodes} games" if ev.episodes else "exact"
    return (
        f"Won {ev.win_rate:.0%}  Eaten {ev.eaten_rate:.0%}  Hole {ev.hole_rate:.0%}  "
        f"Timed out {ev.timeout_rate:.0%}  Mean score {ev.mean_return:.1f} ({games})"
    )


SHOWN_MARKDOWN_CHARS = MARKDOWN_CHARS
"""Longest explanation shown as markdown (its cost is bounded too: `markdown_budget`)."""


SHOWN_ADVICE_CHARS = 500
"""Longest piece of advice shown in the "Next time" list (the rest stays in the file)."""


def shown_advice(advice: str) -> str:
    """One piece of advice as listed: on one line, cut at `SHOWN_ADVICE_CHARS`."""
    line = " ".join(advice.split())
    return line if len(line) <= SHOWN_ADVICE_CHARS else line[: SHOWN_ADVICE_CHARS - 1] + "…"


def author_line(record: RoundRecord) -> str:
    """Who wrote the explanation (the UI always says which explainer and model)."""
    explanation = record.explanation
    if explanation is None:
        return ""
    line = f"Written by the {explanation.backend} explainer ({explanation.model})"
    if explanation.fallback_from:
        line += f", in place of {explanation.fallback_from}, which failed"
    return line


class ResultsScreen(WumpusScreen[None]):
    """Results of one round; keys w watch, c correct, f finish (b home once finished)."""

    BINDINGS: ClassVar[list[BindingType]] = [
        # Short words: the footer must fit 60 columns (issue 13); help says more.
        Binding("w", "watch", "Watch", tooltip="Watch the agent play"),
        Binding("c", "correct", "Correct", tooltip="Correct it: rate it, then 5 more games"),
        Binding("f", "finish", "Finish"),
        Binding("b", "home", "Home"),
        Binding("g", "games", "Games"),
        # Tab between the explanation and the side panel; below 80x24 only one shows at a
        # time, and Tab switches which.
        Binding(
            "tab,shift+tab",
            "switch_panel",
            "Chart & rounds",
            show=False,
            tooltip="Switch between the explanation and the chart and rounds",
        ),
    ]

    def __init__(self, round_index: int, *, finished: bool = False) -> None:
        super().__init__()
        self.round_index = round_index
        self.finished = finished

    @property
    def record(self) -> RoundRecord:
        """This screen's round."""
        return self.session.rounds[self.round_index]

    def compose(self) -> ComposeResult:
        """Heading and metrics; explanation on the left; checks, chart and history right."""
        from engine.loop.explanation_context import round_standing  # engine.loop: not at start

        record = self.record
        condition = self.session.condition
        # Where the agent stands against the best this map allows, from its exact results:
        # the heading says it first, and an agent at its best has no pull called wrong. The
        # `none` condition shows the results only, as it always did.
        standing = round_standing(self.session, self.round_index)
        at_best = standing is not None and standing.at_best
        ev = record.evaluation
        if standing is not None and condition != "none":
            heading = f"Round {self.round_index} · {standing.headline()}"
        else:
            wins = f": the agent won {ev.win_rate:.0%} of its games" if ev else ""
            heading = f"Round {self.round_index} results{wins}"
        yield Static(heading, classes="heading")
        yield Static(metrics_line(record), id="metrics")
        yield Static(PANEL_HINTS[False], id="panel-hint")
        with Horizontal(id="results-body"):
            with VerticalScroll(id="explanation-box"):
                if condition == "explained" and record.explanation is not None:
                    yield Static(author_line(record), id="author", markup=False)
                    advice = [
                        shown_advice(rec.advice) for rec in record.explanation.recommendations
                    ]
                    if advice:  # what to do first: the text below says why
                        lines = "\n".join(f"• {text}" for text in advice)
                        yield Static(f"Next time:\n{lines}", id="advice", markup=False)
                    yield BudgetedMarkdown(  # cut by what it costs to draw, drawn in pages
                        record.explanation.markdown,
                        id="explanation",
                        open_links=False,  # issue 12: links in replies are not followed
                    )
                elif condition == "shap-only":
                    yield Static("This session shows the numbers only (no written text).")
                else:
                    yield Static("This session shows the results only.")
            with VerticalScroll(id="results-side"):
                checks = record.explanation.checks if record.explanation else ()
                for check in checks:
                    title = CHECK_TITLES.get(check.kind, check.kind)
                    label = FEATURE_LABELS.get(check.feature or "", check.feature)
                    feature = f" ({label})" if check.feature else ""
                    yield Static(
                        f"{title}{feature}\n{check.message}",
                        classes=f"check check-{check.kind}",
                        markup=False,
                    )
                if condition != "none":
                    yield Static("What the agent's reward depends on", classes="section")
                    yield ShapChart(record.shap, at_best=at_best, id="shap")
                    legend = AT_BEST_LEGEND if at_best else CHART_LEGEND
                    yield Static(legend, classes="chart-note", markup=False)
                yield Static("Rounds so far", classes="section")
                yield RoundHistory(self.session.rounds[: self.round_index + 1], id="history")
                learned = learned_from_line(self.session, record)
                if learned:
                    yield Static(learned, id="learned-from", markup=False)
        yield Footer(compact=True)

    def on_mount(self) -> None:
        """Record that the results were seen (a resume then asks for the rating)."""
        self.query_one("#explanation-box").focus()
        record = self.record
        if not self.finished and Stage.REVIEW not in record.stages_done:
            self.wumpus.post_message(RoundChanged(self, self.round_index, stages=(Stage.REVIEW,)))

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """Correct and finish while the session goes on; home once it is finished."""
        if action in ("correct", "finish"):
            return not self.finished
        if action == "home":
            return self.finished
        if action == "watch":
            return self.record.policy is not None
        return True

    def action_watch(self) -> None:
        """Watch the learned policy play."""
        from wumpus_tui.screens.replay import ReplayScreen

        self.wumpus.push_screen(ReplayScreen(self.round_index))

    def _rate_then(self, choice: str) -> None:
        from wumpus_tui.screens.rating import RatingScreen

        def rated(rating: int | None) -> None:
            if rating is None:
                return  # Escape: nothing changes
            # The next screen follows once the rating is in the session (kept even if the
            # save failed: the error is shown over it, and the next save writes it).
            self.wumpus.post_message(
                RoundChanged(
                    self,
                    self.round_index,
                    stages=(Stage.RATE,),
                    then=lambda error: self.wumpus.show_phase(),
                    rating=rating,
                    choice=choice,
                )
            )

        self.wumpus.push_screen(RatingScreen(self.round_index, choice), rated)

    def action_correct(self) -> None:
        """Rate the agent, then give corrective demonstrations."""
        self._rate_then("correct")

    def action_finish(self) -> None:
        """Rate the agent, then the closing interview."""
        self._rate_then("finish")

    def action_switch_panel(self) -> None:
        """The other column: explanation, or the checks, chart and rounds beside it."""
        to_side = self.focused is None or self.focused.id != "results-side"
        self.set_class(to_side, "-side")
        self.query_one("#panel-hint", Static).update(PANEL_HINTS[to_side])
        self.query_one("#results-side" if to_side else "#explanation-box").focus()

    def action_games(self) -> None:
        """The list of the session's games (leave games out of later rounds)."""
        from wumpus_tui.screens.games import GamesScreen

        self.wumpus.push_screen(GamesScreen())

    def action_home(self) -> None:
        """Back to the home screen (everything is saved)."""
        self.wumpus.go_home()
