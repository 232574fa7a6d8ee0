"""What the robot's practice does: each key motion as performed, with 0 .. N updates.

    python benchmarks/bench_practice.py                       # seeds 0-9, the paper's robot
    python benchmarks/bench_practice.py --robot stiffer --robot lighter --robot speed-limited
    python benchmarks/bench_practice.py --noise-floor none     # the learner before 2026-12-25
    python benchmarks/bench_practice.py --medoid --gain 1      # the method before 2026-12-25 (5th)
    python benchmarks/bench_practice.py --vocabulary sixth --seeds 10 \\
        --figure docs/figures/practised_rock.png
    python benchmarks/bench_practice.py --updates 2 --gain 1 1.5 1.9 --dwell-s 0.2 0.8 --rest-s 1 4

For every vocabulary and seed: record the simulated tutor's 21 sessions, fit
``METHODS["keymotion-positions"]`` (with ``--noise-floor``; with ``--medoid``
performing each key motion's recorded medoid, not the average of its
occurrences: the figures of docs/demo.md measured before 2026-12-25's fifth
session are ``--medoid --gain 1``'s), and match each
meaningful motion to a key motion as the motif score does. Every key motion's
trajectory is then practised with each number of updates of ``--updates``
(:func:`keymotion.interaction.practise`, iterative learning control) and
executed by each robot of ``--robot`` (with each learning gain of ``--gain``;
1.5, the demo's, by default), and the simulated person judges what it sees
(``SimulatedTutor.judge``, the ground truth of bench_demo.py's filter
columns). Without the interaction it prints, per robot and vocabulary: how
many matched key motions are judged the motion they match, and how many of the
other key motions are judged some meaningful motion (a practised command can
make a partial motion look whole). Robots: ``paper`` (:class:`SmoothingRobot`,
a 5-frame median and a 0.08 s Gaussian: the demo's), ``stiffer`` (a 7-frame
median, 0.12 s), ``lighter`` (3 frames, 0.04 s) and ``speed-limited`` (the
paper's with at most 500 mm/s); only ``paper`` was looked at when practice
was designed (docs/demo.md, "The robot practises").

``--figure`` (with one vocabulary) draws, for the seed where practice (the
demo's 2 updates) mends the most key motions of the first robot, each
meaningful motion's key motion: the person's gesture, the trajectory as the
robot executes it and the practised command as the robot executes it, in the
gesture's plane and along its main axis over time (with the first gain).

``--vocabulary`` takes a file of gestures too, and ``--noise-mm``, ``--dwell-s``
and ``--rest-s`` make another person (as in bench_demo.py).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from bench_demo import (  # sibling scripts, on sys.path
    PRACTICE,
    VOCABULARIES,
    add_person_options,
    person_options,
    save_figure,
    simulated_person,
    vocabulary_option,
)
from keymotion.evaluation import motif_set_score
from keymotion.experiment import true_spans
from keymotion.interaction import SmoothingRobot, practise
from keymotion.pipeline import KeyMotionLearner, method_settings

#: The updates ``keymotion demo``'s robot makes (drawn by ``--figure`` when run).
DEMO_UPDATES = PRACTICE["practice"]
#: Robots the practice is tried on: SmoothingRobot settings.
ROBOTS = {
    "paper": {},
    "stiffer": dict(median_frames=7, smoothing_s=0.12),
    "lighter": dict(median_frames=3, smoothing_s=0.04),
    "speed-limited": dict(max_speed=500.0),
}


def run_seed(
    vocabulary: str,
    seed: int,
    robots: list[str],
    updates: list[int],
    noise_floor,
    gains: Sequence[float] = (1.0,),
    person: dict | None = None,
    medoid: bool = False,
) -> dict:
    """Judgements of every key motion, per robot, gain and number of updates.

    ``medoid``: the learner performs each key motion's recorded medoid, not the
    average of its occurrences (``average_exemplar=False``).
    """
    tutor = simulated_person(vocabulary, person)
    recordings = tutor.record_sessions(np.random.default_rng(seed), n_per_topic=7, duration_s=20.0)
    settings = method_settings(
        "keymotion-positions", noise_floor=noise_floor, average_exemplar=not medoid
    )
    learner = KeyMotionLearner(random_state=seed, **settings).fit([r.X for r in recordings])
    predicted = {
        k: [(o.session, o.start, o.stop) for o in occ] for k, occ in learner.occurrences_.items()
    }
    motif = motif_set_score(predicted, true_spans(recordings, tutor))
    matched = {kw: name for name, (kw, *_) in motif.per_class.items() if kw is not None}
    judged: dict[str, dict[int, dict]] = {}
    executed: dict[str, dict[int, dict]] = {}
    for name in robots:
        robot = SmoothingRobot(rate=tutor.rate, **ROBOTS[name])
        judged[name], executed[name] = {}, {}
        for g in gains:
            for n in updates:
                paths = {
                    kw: robot.execute(practise(robot, learner.motion(kw).trajectory, n, gain=g))
                    for kw in learner.keywords_
                }
                executed[name][g, n] = paths
                judged[name][g, n] = {kw: tutor.judge(p) for kw, p in paths.items()}
    return dict(seed=seed, tutor=tutor, matched=matched, judged=judged, executed=executed)


def report(
    rows: list[dict], vocabulary: str, robots: list[str], cells: list[tuple[float, int]]
) -> list[str]:
    """One table line per robot: judged right and other key motions judged, per (gain, updates)."""
    lines = []
    for name in robots:
        right, other = [], []
        for n in cells:
            right.append(
                sum(r["judged"][name][n][kw] == m for r in rows for kw, m in r["matched"].items())
            )
            other.append(
                sum(
                    v is not None
                    for r in rows
                    for kw, v in r["judged"][name][n].items()
                    if kw not in r["matched"]
                )
            )
        n_matched = sum(len(r["matched"]) for r in rows)
        n_other = sum(len(r["judged"][name][cells[0]]) - len(r["matched"]) for r in rows)
        lines.append(
            f"| {name} | {Path(vocabulary).stem} | "
            + " | ".join(f"{a}/{n_matched}" for a in right)
            + " | "
            + " / ".join(str(o) for o in other)
            + f" of {n_other} |"
        )
    return lines


def figure(
    rows: list[dict], robot: str, updates: list[int], vocabulary: str, out: Path, gain: float = 1.0
) -> None:
    """One seed's meaningful motions: path in the gesture's plane, and its main axis over time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    first = updates[0]
    shown = DEMO_UPDATES if DEMO_UPDATES in updates else updates[-1]

    def mended(row: dict) -> int:
        j = row["judged"][robot]
        return sum(
            j[gain, shown][kw] == m and j[gain, first][kw] != m for kw, m in row["matched"].items()
        )

    row = max(rows, key=lambda r: (mended(r), -r["seed"]))
    tutor = row["tutor"]
    names = [m for m in tutor.vocabulary.meaningful_names if m in row["matched"].values()]
    fig, axes = plt.subplots(2, len(names), figsize=(5.2 * len(names), 8.0), squeeze=False)
    for col, name in enumerate(names):
        kw = next(k for k, m in row["matched"].items() if m == name)
        template = tutor.vocabulary[name].template(tutor.rate)
        axis = np.sort(np.argsort(np.ptp(template, axis=0))[::-1][:2])  # the gesture's plane
        main_axis = int(np.argmax(np.ptp(template, axis=0)))
        plane, time = axes[0, col], axes[1, col]
        lines = [(template - template[0], "--", "0.5", f"the person's {name}")]
        for n, color in ((first, "#dd8452"), (shown, "#4c72b0")):
            P = row["executed"][robot][gain, n][kw]
            verdict = row["judged"][robot][gain, n][kw] or "not answered"
            label = "as it is" if n == 0 else f"practised ({n} updates)"
            lines.append((P - P[0], "-", color, f"{label}: {verdict}"))
        for P, style, color, label in lines:
            plane.plot(*P[:, axis].T, style, color=color, lw=1.8, label=label)
            t = np.arange(len(P)) / tutor.rate
            time.plot(t, P[:, main_axis], style, color=color, lw=1.8, label=label)
        plane.set_aspect("equal", adjustable="datalim")
        plane.set_xlabel(f"{'xyz'[axis[0]]} (mm)")
        plane.set_ylabel(f"{'xyz'[axis[1]]} (mm)")
        plane.set_title(f"{name}: key motion {list(kw)}", fontsize="small")
        plane.legend(fontsize="small", loc="best")
        time.set_xlabel("time (s)")
        time.set_ylabel(f"{'xyz'[main_axis]} (mm)")
        for ax in (plane, time):
            ax.grid(alpha=0.3)
    fig.suptitle(
        f"{vocabulary} vocabulary, seed {row['seed']}: each meaningful motion's key motion as the "
        f"{robot} robot executes it,\nas it is and practised, and what the person makes of it"
    )
    save_figure(fig, out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0 .. N-1 (default 10)")
    parser.add_argument("--vocabulary", type=vocabulary_option, action="append")
    parser.add_argument("--robot", choices=list(ROBOTS), action="append")
    parser.add_argument("--updates", type=int, nargs="+", default=[0, 2, 5, 10])
    parser.add_argument(
        "--gain",
        type=float,
        nargs="+",
        default=[PRACTICE["practice_gain"]],
        help=f"learning gains, in (0, 2) (default {PRACTICE['practice_gain']:g}, the demo's)",
    )
    parser.add_argument("--noise-floor", choices=("auto", "none"), default="auto")
    parser.add_argument(
        "--medoid",
        action="store_true",
        help="the key motions' recorded medoids, not their averages (average_exemplar=False: "
        "the learner before 2026-12-25, fifth session; with --gain 1, the practice before)",
    )
    add_person_options(parser)
    parser.add_argument("--figure", type=Path, help="draw one seed's motions here")
    args = parser.parse_args(argv)
    vocabularies = args.vocabulary or list(VOCABULARIES)
    robots = args.robot or ["paper"]
    if args.figure and len(vocabularies) != 1:
        parser.error("--figure draws one vocabulary's seed: give one --vocabulary")
    if any(n < 0 for n in args.updates):
        parser.error(f"--updates must be 0 or more, got {args.updates}")
    if any(not 0.0 < g < 2.0 for g in args.gain):
        parser.error(f"--gain must lie in (0, 2), got {args.gain}")
    cells = [(g, n) for g in args.gain for n in args.updates]
    person = person_options(args)
    floor = None if args.noise_floor == "none" else "auto"
    print(
        "| robot | vocabulary | "
        + " | ".join(f"judged right, {n} updates, gain {g:g}" for g, n in cells)
        + " | other key motions judged meaningful |"
    )
    print("|---" * (len(cells) + 3) + "|")
    for vocabulary in vocabularies:
        rows = [
            run_seed(vocabulary, seed, robots, args.updates, floor, args.gain, person, args.medoid)
            for seed in range(args.seeds)
        ]
        for line in report(rows, vocabulary, robots, cells):
            print(line, flush=True)
        if args.figure:
            figure(rows, robots[0], args.updates, vocabulary, args.figure, args.gain[0])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
