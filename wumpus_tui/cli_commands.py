"""The CLI's subcommands: `experiment`, `consistency` and `sessions` (DESIGN §11).

Separate from `cli.py` so that parsing (and `--help`) never imports the engine; each command
imports what it needs when it runs. Results go to stdout, progress and errors to stderr.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, TextIO

from wumpus_tui.cli_support import (
    UsageError,
    check_cluster_arguments,
    explainer_settings,
    package_version,
)


class StderrProgress:
    """Experiment progress on stderr: one rewritten line on a terminal, else a line per round.

    Why: runs take seconds to minutes; a silent terminal looks hung, yet logs (not a tty)
    must not fill with carriage returns.
    """

    def __init__(self, total_rounds: int, stream: TextIO | None = None) -> None:
        self.stream = stream or sys.stderr
        self.total = total_rounds
        self.done = 0
        self.started = time.monotonic()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last = 0.0

    def __call__(self, event: Any) -> None:
        """Show an `ExperimentProgress` event."""
        where = f"slip {event.slip:g} seed {event.seed}: round {event.round}/{event.rounds}"
        if event.finished:
            self.done += 1
            text = f"[{self.done}/{self.total}] {where} done ({self._elapsed()})"
            if self.tty:
                self._write(text)
            else:
                print(text, file=self.stream, flush=True)
            return
        if not self.tty or event.event is None:
            return
        now = time.monotonic()
        if now - self._last < 0.1:
            return
        self._last = now
        self._write(f"[{self.done}/{self.total}] {where}: {event.event.message}")

    def _elapsed(self) -> str:
        return f"{time.monotonic() - self.started:.1f} s"

    def _write(self, text: str) -> None:
        self.stream.write("\r\x1b[2K" + text[:119])
        self.stream.flush()

    def close(self) -> None:
        """End the rewritten line."""
        if self.tty:
            self.stream.write("\r\x1b[2K")
            self.stream.flush()


def _json_safe(value: Any) -> Any:
    """NaN and infinities as null (strict JSON), everything else as is."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _usable_explainer(choice: str | None, condition: str = "explained") -> Any:
    """The explainer settings, refusing before any work an LLM that cannot possibly answer
    (Gemini with no key): every round would fall back to the offline text, silently."""
    settings = explainer_settings(choice)
    if condition == "explained" and settings.missing_key is not None:
        raise UsageError(f"{settings.missing_key} (or use --explainer offline)")
    return settings


def _fallback_note(sessions: Any, explainer: str) -> str | None:
    """How many explanations of the run came from the offline fallback, if any did."""
    explanations = [
        record.explanation
        for session in sessions
        for record in session.rounds
        if record.explanation is not None
    ]
    fell_back = sum(e.fallback_from is not None for e in explanations)
    if not fell_back:
        return None
    return (
        f"{fell_back} of {len(explanations)} explanations came from the offline fallback "
        f"because the {explainer} explainer did not answer; those rounds measure the offline "
        "explainer (the session files record each fallback)"
    )


def run_experiment_command(args: argparse.Namespace) -> int:
    """`wumpus-tui experiment`: run, then print Table 1 (or JSON); plots and files on request.

    Several `--condition`s run one after another on the same seeds, each printed as its own
    table, then the paired difference of the first and each other one with its interval.
    """
    from engine.errors import SettingError
    from engine.loop.experiment import ExperimentSettings, run_experiment
    from engine.loop.report import format_comparison, format_table, write_violin_plots
    from engine.session.errors import printable

    _print_anything()
    check_cluster_arguments(args)

    if args.exact and args.episodes is not None:
        raise UsageError("--exact evaluates every possible game exactly; drop --episodes")
    args.episodes = 1000 if args.episodes is None else args.episodes
    seeds = tuple(dict.fromkeys(args.seeds)) if args.seeds else (args.seed,)
    sessions_dir = getattr(args, "sessions_dir", None)
    try:  # the settings check themselves; a bad one is said with its flag
        base = ExperimentSettings(
            slips=tuple(dict.fromkeys(args.slip)),
            rounds=args.rounds,
            seeds=seeds,
            episodes=args.episodes,
            exact_evaluation=args.exact,
            sessions_dir=sessions_dir,
            workers=args.workers,
            sampling=args.sampling,
            learner=args.learner,
            failure_weight=args.failure_weight,
            recency_weight=args.recency_weight,
            cluster=args.cluster,
            ray_address=args.ray_address,
        )
    except SettingError as error:
        raise UsageError(f"{_flag_of(error.field, args)} {error.problem}") from None
    conditions = tuple(dict.fromkeys(args.condition))
    for flag, folder in (("--plots", args.plots), ("--sessions-dir", sessions_dir)):
        _writable_folder(flag, folder)  # before the run: a long run must not end in a typo
    explained = "explained" in conditions
    explainer = _usable_explainer(args.explainer, "explained" if explained else "none")
    base = replace(base, explainer=explainer.explainer)
    started = time.perf_counter()
    per_run = len(base.slips) * len(seeds) * (args.rounds + 1)
    progress = StderrProgress(per_run * len(conditions))
    results = []
    try:
        for condition in conditions:
            results.append(run_experiment(replace(base, condition=condition), progress))
    finally:
        progress.close()
    seconds = time.perf_counter() - started
    sessions = [s for result in results for s in result.sessions]
    rows = [row for result in results for row in result.rows]
    note = _fallback_note(sessions, explainer.explainer)
    if note is not None:
        print(f"wumpus-tui: warning: {note}", file=sys.stderr)
    if args.json:
        safe = [{k: _json_safe(v) for k, v in row.items()} for row in rows]
        out = {"rows": safe, "seconds": seconds, "version": package_version()}
        print(json.dumps(out, allow_nan=False))
    else:
        games = "exact evaluation" if args.exact else f"{args.episodes} episodes"
        fallback = " (with offline fallbacks)" if note else ""
        tables = []
        for condition, result in zip(conditions, results, strict=True):
            used = explainer.explainer if condition == "explained" else "none"
            title = (
                f"Corrective loop: condition {condition}, explainer {used}{fallback}, learner "
                f"{args.learner}, {args.sampling} draw, naive start, {games}, "
                f"{result.seconds:.1f} s"
            )
            tables.append(format_table(result.rows, title=title))
        tables += [format_comparison(rows, conditions[0], other) for other in conditions[1:]]
        print("\n\n".join(tables))
        if sessions_dir is not None:
            print(f"\nSession files in {printable(str(sessions_dir))}")
    if args.plots is not None:  # after the results: a plot failure must not hide them
        try:
            for path in write_violin_plots(sessions, args.plots):
                print(f"wrote {path}", file=sys.stderr)
        except OSError as error:
            reason = error.strerror or str(error)
            print(
                f"wumpus-tui: error: could not write the plots in {args.plots}: {reason} "
                "(the results above are complete)",
                file=sys.stderr,
            )
            return 1
    return 0


def _flag_of(field: str, args: argparse.Namespace) -> str:
    """The `experiment` flag that sets the `ExperimentSettings` field `field`."""
    if field == "seeds":
        return "--seeds" if args.seeds else "--seed"
    if field == "slips":
        return "--slip"
    return "--" + field.replace("_", "-")


def _writable_folder(flag: str, folder: Path | None) -> None:
    """Create `folder` if needed; a `UsageError` naming `flag` if it cannot be written."""
    if folder is None:
        return
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise UsageError(f"{flag} {folder}: cannot create the folder ({error.strerror})") from None
    if not os.access(folder, os.W_OK):
        raise UsageError(f"{flag} {folder}: the folder is not writable")


def run_consistency_command(args: argparse.Namespace) -> int:
    """`wumpus-tui consistency SESSION`: ask the explainer N times about one saved round."""
    from engine.explanation import make_explainer, measure_consistency
    from engine.loop.pipeline import explanation_context
    from engine.session import SessionStore

    _print_anything()
    if args.runs < 2:
        raise UsageError(f"--runs must be 2 or more (agreement needs a pair), got {args.runs}")
    store = SessionStore(getattr(args, "sessions_dir", None))
    path = store.resolve(args.session)
    session = store.load(path)
    ready = [r.index for r in session.rounds if r.shap is not None and r.evaluation is not None]
    if not ready:
        raise ValueError(f"session {session.id} ({path}) has no round with Shapley values yet")
    index = ready[-1] if args.round is None else args.round
    if index not in ready:
        raise UsageError(
            f"--round {index}: session {session.id} has Shapley values for rounds {ready}"
        )
    settings = _usable_explainer(args.explainer)
    explainer = make_explainer(settings)
    context = explanation_context(session, index)

    def on_run(done: int, runs: int) -> None:
        if sys.stderr.isatty():
            sys.stderr.write(f"\r\x1b[2Krun {done} of {runs}")
            sys.stderr.flush()

    result = measure_consistency(explainer, context, runs=args.runs, progress=on_run)
    if sys.stderr.isatty():
        sys.stderr.write("\r\x1b[2K")
    data = {"session": session.id, "round": index, **result.to_dict()}
    never = result.fallbacks == result.runs and settings.explainer != "offline"
    if never:
        print(
            f"wumpus-tui: error: the {settings.explainer} explainer never answered: all "
            f"{result.runs} runs fell back to the offline explanation, so these figures "
            "measure nothing (check the key, the address and the network)",
            file=sys.stderr,
        )
    elif result.fallbacks:
        print(
            f"wumpus-tui: warning: {result.fallbacks} of {result.runs} runs fell back to the "
            "offline explanation; they make the agreement look higher",
            file=sys.stderr,
        )
    if args.json:
        print(json.dumps(data))
        return 1 if never else 0
    print(
        f"Consistency of {result.backend} ({result.model}) on session {session.id}, "
        f"round {index}: {result.runs} runs"
    )
    modal = ", ".join(result.modal_set) or "no change needed"
    print(
        f"  mean pairwise agreement (Jaccard) of the features to change: "
        f"{result.mean_pairwise_jaccard:.2f}"
    )
    print(f"  runs recommending the most common set ({modal}): {result.modal_set_share:.0%}")
    print(f"  runs answering that no change is needed: {result.no_change_share:.0%}")
    print(f"  {'feature':<22}{'recommended in':>16}{'wanted change':>16}{'agreement':>12}")
    for change in result.changes:
        print(
            f"  {change.feature:<22}{change.recommended_share:>16.0%}"
            f"{change.modal_change or '-':>16}{change.agreement:>12.0%}"
        )
    print(
        f"  offline fallbacks: {result.fallbacks}; runs with contradictions: "
        f"{result.contradiction_runs}"
    )
    return 1 if never else 0


def run_sessions_command(args: argparse.Namespace) -> int:
    """`wumpus-tui sessions`: every session file and where it stands, bad files with why."""
    from engine.session import SessionStore
    from engine.session.errors import printable

    store = SessionStore(getattr(args, "sessions_dir", None))
    if store.folder.exists() and not store.folder.is_dir():
        raise ValueError(f"--sessions-dir {store.folder}: this is a file, not a folder")
    _print_anything()
    entries = store.list()
    if args.json:
        print(
            json.dumps(
                {
                    "folder": str(store.folder),
                    "sessions": [
                        {
                            "file": entry.path.name,
                            "id": entry.id,
                            "name": entry.name,
                            "status": entry.status.describe() if entry.status else None,
                            "phase": entry.status.phase if entry.status else None,
                            "error": entry.error,
                        }
                        for entry in entries
                    ],
                }
            )
        )
        return 0
    if not entries:
        print(f"No sessions in {printable(str(store.folder))}")
        return 0
    print(f"Sessions in {printable(str(store.folder))}:")
    for entry in entries:
        # What opens the file (--session, consistency): its stem when that is a valid id
        # (the id inside only when the file is named after it), else its full path. Two
        # lines each, so 80 columns never cut a status.
        handle = printable(_handle(entry.path))
        if entry.ok and entry.status is not None:
            print(f"  {handle}  ({printable(entry.name)})")
            print(_indented(entry.status.describe()))
        else:
            print(f"  {printable(entry.path.name)}")
            print(_indented(f"unreadable: {entry.error}"))
    return 0


def _print_anything() -> None:
    """Let stdout print every character, in any encoding (issue 12).

    Why: a file name that is not UTF-8 (kept by Python as a lone surrogate) or a name a
    Latin-1 terminal cannot show stopped the listing part-way with UnicodeEncodeError; such
    characters now print as backslash escapes instead.
    """
    reconfigure = getattr(sys.stdout, "reconfigure", None)
    if reconfigure is not None:
        with contextlib.suppress(ValueError, OSError):
            reconfigure(errors="backslashreplace")


def _handle(path: Path) -> str:
    """The shortest reference `SessionStore.resolve` turns back into `path`."""
    from engine.session import SessionError
    from engine.session.ids import check_session_id

    try:
        check_session_id(path.stem)
    except SessionError:
        return str(path)
    return path.stem


def _indented(text: str) -> str:
    """A listing's second line, wrapped under its first at 80 columns."""
    import textwrap

    return textwrap.fill(text, width=80, initial_indent=" " * 6, subsequent_indent=" " * 6)
