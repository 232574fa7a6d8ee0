"""What the robot performs: each keyword's AR rollout against its exemplar (``perform``).

    python benchmarks/bench_perform.py                                 # seeds 0-19
    python benchmarks/bench_perform.py --first-seed 100 --seeds 40     # unseen seeds
    python benchmarks/bench_perform.py --vocabulary held-out --seeds 20 \
        --figure docs/figures/exemplar_motions.png

For every vocabulary and seed: record the simulated tutor's 21 sessions, fit
``METHODS["keymotion-positions"]`` with ``perform="rollout"``, and make every
keyword's motion twice: its rollout (SPEC M1-M3, ``learner.motion(k)``) and its
exemplar, the medoid of its occurrences' shapes (:func:`keymotion.motion.exemplar_motion`,
exactly as ``perform="exemplar"`` does in ``fit``), and, as the method before
2026-12-22 chose it, the medoid of its occurrences as recorded
(``CENTRED_EXEMPLAR`` off: where the person stood counts). Both go through the
simulated robot, and the tutor judges what it sees (``SimulatedTutor.judge``,
the ground truth of bench_demo.py's filter columns). Without the interaction
it prints, per vocabulary and motion source: in how many seeds every
meaningful motion is performed recognisably by some keyword (what the filter
needs to keep both), how many seeds each meaningful motion is, the keywords
judged meaningful per seed, and the seconds choosing the exemplars took
against the fit's. ``--figure`` draws, for the held-out seed (of those run)
where the exemplars are recognised as the most motions that the rollouts are
not, each meaningful motion's keyword: the person's gesture, the rollout and
the exemplar as the robot performs them.
"""

from __future__ import annotations

import time
from pathlib import Path
from unittest import mock

import numpy as np

import keymotion.motion
from bench_demo import (  # sibling scripts: Python puts this folder on sys.path
    VOCABULARIES,
    save_figure,
    study_options,
)
from keymotion.interaction import SmoothingRobot
from keymotion.motion import exemplar_motion
from keymotion.pipeline import KeyMotionLearner, method_settings
from keymotion.tutor import SimulatedTutor

SOURCES = ("rollout", "exemplar", "exemplar as recorded")


def run_seed(vocabulary: str, seed: int, person: dict) -> dict:
    tutor = SimulatedTutor(vocabulary=VOCABULARIES[vocabulary](), **person)
    robot = SmoothingRobot(rate=tutor.rate)
    recordings = tutor.record_sessions(np.random.default_rng(seed), n_per_topic=7, duration_s=20.0)
    sessions = [r.X for r in recordings]
    t0 = time.perf_counter()
    learner = KeyMotionLearner(
        random_state=seed, **method_settings("keymotion-positions", perform="rollout")
    ).fit(sessions)
    t1 = time.perf_counter()

    def exemplars() -> dict:
        return {
            kw: exemplar_motion(
                learner.motion(kw), sessions, [(o.session, o.start, o.stop) for o in occ]
            )
            for kw, occ in learner.occurrences_.items()
        }

    shapes = exemplars()
    t2 = time.perf_counter()
    with mock.patch.object(keymotion.motion, "CENTRED_EXEMPLAR", False):
        recorded = exemplars()
    motions = {
        "rollout": {kw: learner.motion(kw) for kw in learner.keywords_},
        "exemplar": shapes,
        "exemplar as recorded": recorded,
    }
    executed = {
        src: {kw: robot.execute(m.trajectory) for kw, m in motions[src].items()} for src in SOURCES
    }
    judged = {src: {kw: tutor.judge(p) for kw, p in executed[src].items()} for src in SOURCES}
    return dict(
        seed=seed,
        tutor=tutor,
        judged=judged,
        executed=executed,
        fit_s=t1 - t0,
        exemplar_s=t2 - t1,
    )


def ms(values: list[float], fmt: str = ".2f") -> str:
    v = np.asarray(values, dtype=np.float64)
    return f"{v.mean():{fmt}} ± {v.std(ddof=1) if v.size > 1 else 0.0:{fmt}}"


def recognised(row: dict, src: str) -> set[str]:
    return {name for name in row["judged"][src].values() if name is not None}


def figure(rows: list[dict], out: Path) -> None:
    """Each meaningful motion of one held-out seed: gesture, rollout and exemplar."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def gain(row: dict) -> int:
        return len(recognised(row, "exemplar") - recognised(row, "rollout"))

    i = max(range(len(rows)), key=lambda i: (gain(rows[i]), -i))
    row = rows[i]
    tutor = row["tutor"]
    names = tutor.vocabulary.meaningful_names
    fig, axes = plt.subplots(1, len(names), figsize=(5.2 * len(names), 4.6))
    for ax, name in zip(np.atleast_1d(axes), names, strict=True):
        kw = next((k for k, v in row["judged"]["exemplar"].items() if v == name), None)
        kw = kw or next(iter(row["judged"]["exemplar"]))
        template = tutor.vocabulary[name].template(tutor.rate)
        axis = np.argsort(np.ptp(template, axis=0))[::-1][:2]  # the gesture's own plane
        axis.sort()
        ax.plot(*template[:, axis].T, "--", color="0.5", lw=1.5, label=f"the person's {name}")
        for src, color in (("exemplar", "#4c72b0"), ("rollout", "#dd8452")):  # rollout on top
            P = row["executed"][src][kw]
            P = P - P[0]
            verdict = row["judged"][src][kw] or "not answered"
            ax.plot(*P[:, axis].T, color=color, lw=2, label=f"{src}: {verdict}")
        ax.plot(0, 0, "ko", ms=4)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"{'xyz'[axis[0]]} (mm)")
        ax.set_ylabel(f"{'xyz'[axis[1]]} (mm)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small", loc="best")
        ax.set_title(f"keyword {list(kw)}", fontsize="small")
    fig.suptitle(
        f"Held-out vocabulary, seed {row['seed']}: each motion's keyword as the robot performs "
        "it,\nas its rollout and as its exemplar, and what the person makes of it"
    )
    save_figure(fig, out)


def main(argv: list[str] | None = None) -> int:
    seeds, vocabularies, person, figure_path = study_options(
        __doc__.splitlines()[0], "the held-out figure", argv
    )
    print(f"Seeds {seeds.start}-{seeds.stop - 1}; the tutor judges what the robot performs")
    if person:
        print(f"person: {person}")
    print(
        "\n| vocabulary | performed | every motion recognised | seeds per motion | "
        "keywords judged meaningful | seconds (fit / exemplars) |"
    )
    print("|---|---|---|---|---|---|")
    for vocabulary in vocabularies:
        rows = [run_seed(vocabulary, s, person) for s in seeds]
        names = rows[0]["tutor"].vocabulary.meaningful_names
        for src in SOURCES:
            every = sum(recognised(row, src) == set(names) for row in rows)
            each = ", ".join(
                f"{name} {sum(name in recognised(row, src) for row in rows)}" for name in names
            )
            n = ms([sum(v is not None for v in row["judged"][src].values()) for row in rows])
            secs = ms([row["fit_s" if src == "rollout" else "exemplar_s"] for row in rows], ".3f")
            print(
                f"| {vocabulary} | {src} | {every}/{len(rows)} | {each} | {n} | {secs} |",
                flush=True,
            )
        if figure_path is not None and vocabulary == "held-out":
            figure(rows, figure_path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
