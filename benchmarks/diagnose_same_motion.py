"""Are two key motions one motion? Their exemplars' DTW distance against their own spread.

    python benchmarks/diagnose_same_motion.py --vocabulary fourth --seeds 10
    python benchmarks/diagnose_same_motion.py --vocabulary held-out --seeds 10

With bouts, keywords whose bouts are the same movements are one key motion
(:func:`keymotion.merging.same_movements`), but two whole readings of one
motion that occur in different repetitions have different bouts and stay two
(docs/demo.md, "One key motion per movement"). This asks whether their shapes
would tell: for every seed, fit ``METHODS["keymotion-positions"]`` on the
simulated tutor's sessions, let the tutor judge every key motion's exemplar as
the robot performs it (the ground truth, used only to label the pairs), and
for every pair of key motions judged meaningful print the ratio of the DTW
distance between their exemplars (each minus its mean frame,
:func:`keymotion.evaluation.dtw_distance`) to the larger of their spreads (the
median DTW distance of a key motion's first eight occurrences, centred the same
way, to its exemplar). It ends with the 10th, 50th and 90th percentiles of
the ratio over the pairs the tutor judges the same motion and over those it
judges different motions: a rule that merges key motions whose ratio is under
a threshold is worth building where the two do not overlap.
"""

from __future__ import annotations

import argparse

import numpy as np

from bench_demo import VOCABULARIES  # sibling script: Python puts this folder on sys.path
from keymotion import KeyMotionLearner
from keymotion.evaluation import dtw_distance
from keymotion.interaction import SmoothingRobot
from keymotion.pipeline import method_settings
from keymotion.tutor import SimulatedTutor


def _centred(frames: np.ndarray) -> np.ndarray:
    return frames - frames.mean(axis=0)


def pair_ratios(seed: int, vocabulary: str) -> tuple[list[float], list[float], list[str]]:
    """The ratios of one seed's meaningful key-motion pairs: same motion, different, labels."""
    tutor = SimulatedTutor(vocabulary=VOCABULARIES[vocabulary]())
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(seed))]
    learner = KeyMotionLearner(random_state=seed, **method_settings("keymotion-positions")).fit(
        sessions
    )
    robot = SmoothingRobot(rate=tutor.rate)
    shapes = {}
    for kw in learner.keywords_:
        trajectory = learner.motions_[kw].trajectory
        label = tutor.judge(robot.execute(trajectory))
        if label is None:
            continue
        exemplar = _centred(trajectory)
        spread = [
            dtw_distance(exemplar, _centred(sessions[o.session][o.start : o.stop]))
            for o in learner.occurrences_[kw][:8]
            if o.stop - o.start > 2
        ]
        shapes[kw] = (label, exemplar, float(np.median(spread)) if spread else np.inf)
    same: list[float] = []
    different: list[float] = []
    keys = list(shapes)
    for i, a in enumerate(keys):
        for b in keys[i + 1 :]:
            ratio = dtw_distance(shapes[a][1], shapes[b][1]) / max(shapes[a][2], shapes[b][2])
            (same if shapes[a][0] == shapes[b][0] else different).append(ratio)
    return same, different, [shapes[k][0] for k in keys]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vocabulary", choices=list(VOCABULARIES), default="fourth")
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0 .. N - 1")
    args = parser.parse_args(argv)
    same: list[float] = []
    different: list[float] = []
    for seed in range(args.seeds):
        s, d, labels = pair_ratios(seed, args.vocabulary)
        same += s
        different += d
        print(f"seed {seed}: {len(labels)} meaningful key motions ({', '.join(labels)})")
    for name, values in (("the same motion", same), ("different motions", different)):
        if values:
            p10, p50, p90 = np.percentile(values, [10, 50, 90])
            ratios = f"{p10:.2f} / {p50:.2f} / {p90:.2f}"
            print(f"{name}: {len(values)} pairs, ratio at 10 / 50 / 90 %: {ratios}")
        else:
            print(f"{name}: no pairs")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
