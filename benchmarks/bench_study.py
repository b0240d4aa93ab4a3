"""Studies (DESIGN §15): the door's engine calls, `study status` and `report` at 200
participants, and `study simulate` against the experiment running the same rounds.

Targets (issue 22): `study join` to the first game <= 1 s warm (here its engine part: the
code checked against 200 participants' hashes, consent, the session opened; the app's first
frame is `bench_tui`'s); `study status` and `study report` on 200 participants <= 5 s each,
beside the export's `study_tables` alone (the floor: every session file read and
validated once); `study simulate --participants 24` <= 2x the same rounds run by
`experiment` (24 sessions, 3 rounds each: 8 seeds per condition), both writing their
session files, both on 2 workers, timed in the same run (wall and CPU time; the verdict on
CPU time, which the machine's changing load does not move).
"""

from __future__ import annotations

import resource
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.timing import best_of, print_table, verdict

SLIP = 0.1
ROUNDS = 2  # corrective rounds after round 0: 3 rounds per participant


def timed(work: object) -> tuple[float, float]:
    """Wall seconds and CPU seconds (this process and its finished workers) of `work()`.

    The verdict is on CPU time: two shared cores under other people's load make wall times
    of two runs minutes apart incomparable, while the work each one does is not.
    """

    def cpu() -> float:
        own = resource.getrusage(resource.RUSAGE_SELF)
        children = resource.getrusage(resource.RUSAGE_CHILDREN)
        return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime

    start, start_cpu = time.perf_counter(), cpu()
    work()  # type: ignore[operator]
    return time.perf_counter() - start, cpu() - start_cpu


def synthesise(folder: Path, base: Path, total: int) -> None:
    """A study of `total` participants whose sessions copy the simulated ones of `base`
    (consent agreed, the session renamed to its participant)."""
    from engine.session import SessionStore
    from engine.study import Study

    source = Study.open(base)
    study = Study.create(folder, source.settings)
    added = study.add_participants(total)
    sessions = [
        SessionStore(source.sessions_dir).load(p)
        for p in sorted(source.sessions_dir.glob("*.json"))
    ]
    store = study.store
    for i, new in enumerate(added):
        pid = new.participant.id
        study.record_consent(pid, agreed=True)
        template = sessions[i % len(sessions)]
        copy = template.changed(id=pid, name=pid, condition=new.participant.condition)
        store.save(copy, path=store.path_for(pid))


def time_door(folder: Path) -> float:
    """One participant's engine part of `study join` at this study's size (best of 3)."""
    from engine.study import Study

    study = Study.open(folder)
    extra = study.add_participants(3)

    def door(new=iter(extra)) -> None:  # noqa: B008 - one fresh participant per run
        participant = next(new)
        check = Study.open(folder).check_code(participant.code)
        agreed = study.record_consent(check.participant.id, agreed=True)
        study.open_participant_session(agreed).close()

    return best_of(door, repeat=3)


def main() -> None:
    """Print the three tables."""
    from engine.loop.experiment import ExperimentSettings, run_experiment
    from engine.loop.parallel import warm_up
    from engine.session import WorldSettings
    from engine.session.export import study_tables
    from engine.study import Study, StudySettings
    from engine.study.report import write_report
    from engine.study.simulate import simulate_study

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        settings = StudySettings(world=WorldSettings(slip=SLIP), max_rounds=ROUNDS)

        Study.create(root / "pilot", settings)
        warm_up(SLIP)  # torch imported before either is timed (both fork from this process)
        simulated = timed(lambda: simulate_study(root / "pilot", 24, seed=0, workers=2))

        def experiment_run() -> None:
            for condition in settings.conditions:
                run_experiment(
                    ExperimentSettings(
                        slips=(SLIP,),
                        rounds=ROUNDS,
                        seeds=tuple(range(8)),
                        condition=condition,  # type: ignore[arg-type]
                        sessions_dir=root / f"experiment-{condition}",
                        workers=2,
                    )
                )

        experiment = timed(experiment_run)
        wall, cpu = simulated[0] / experiment[0], simulated[1] / experiment[1]
        print_table(
            "study simulate --participants 24, 3 rounds each, vs experiment (same rounds)",
            ["", "simulate s", "experiment s", "ratio", "target", "verdict"],
            [
                ["wall", simulated[0], experiment[0], wall, "-", "-"],
                ["cpu", simulated[1], experiment[1], cpu, "<= 2x", verdict(cpu <= 2.0)],
            ],
        )

        synthesise(root / "big", root / "pilot", 200)
        big = Study.open(root / "big")
        floor = best_of(lambda: study_tables(big.sessions_dir), repeat=2)
        serial = best_of(lambda: Study.open(root / "big").status(workers=1), repeat=2)
        status = best_of(lambda: Study.open(root / "big").status(), repeat=2)
        report = best_of(lambda: write_report(Study.open(root / "big"), root / "report"), repeat=2)
        print_table(
            "200 participants, 3 rounds each (sessions copied from the pilot)",
            ["what", "s", "/ study_tables", "target s", "verdict"],
            [
                ["export study_tables (the floor: every file read once)", floor, 1.0, "-", "-"],
                ["study status, 1 process", serial, serial / floor, "-", "-"],
                ["study status (2 workers)", status, status / floor, 5.0, verdict(status <= 5.0)],
                ["study report", report, report / floor, 5.0, verdict(report <= 5.0)],
            ],
        )
        print(f"one session file read and validated: {floor / 200 * 1000:.0f} ms")
        door = time_door(root / "big")
        print_table(
            "study join's engine part at 200 participants (check_code, consent, open session)",
            ["s", "target s", "verdict"],
            [[door, "<= 1 with the app's first frame", verdict(door <= 0.75)]],
        )


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    main()
