"""Why is a meaningful motion not kept? Discovery against generation (issue 6).

    python benchmarks/diagnose_judged.py                          # held-out vocabulary, seeds 0-9
    python benchmarks/diagnose_judged.py --vocabulary alternative --seeds 20

For every seed: run the experiment as ``keymotion demo`` does
(``METHODS["keymotion-positions"]``, the confirmed contingency filter and the
practised robot, as the main row of ``bench_demo.py``), and for every meaningful motion take the
keyword the motif score matched to it. Two questions tell apart the two ways
the robot can fail to perform the motion:

- ``judged``: does the simulated person deem the keyword's *performed* motion
  (executed by the robot: the preset's exemplar, its most typical occurrence,
  since ``perform="exemplar"``; before, the AR rollout) that motion? If not,
  the robot cannot earn the answer, whatever the filter does.
- ``own``: the share of the keyword's training occurrences whose *recorded*
  movement (the person's own hand over the occurrence's frames, practised and
  executed by the same robot) the person deems that motion. A low share means the
  occurrences themselves cover too little of the motion (discovery); a high
  share with ``judged`` false means the performed motion loses it (generation).

Prints one line per seed and motion, then the mean ``own`` share and how often
``judged`` holds, per motion.
"""

from __future__ import annotations

import argparse

import numpy as np

from bench_demo import DEMO, LOOP, PRACTICE, VOCABULARIES
from keymotion.experiment import run_experiment
from keymotion.interaction import SmoothingRobot, practise
from keymotion.tutor import SimulatedTutor


def diagnose(vocabulary: str, seed: int) -> list[tuple[str, str, float, bool, float]]:
    """``(motion, keyword, motif F1, judged, own share)`` per meaningful motion."""
    tutor = SimulatedTutor(vocabulary=VOCABULARIES[vocabulary]())
    res = run_experiment(seed=seed, tutor=tutor, **DEMO, **LOOP)
    robot = SmoothingRobot(rate=tutor.rate)

    def practised(frames: np.ndarray) -> np.ndarray:  # as the robot performs a key motion
        return (
            practise(robot, frames, PRACTICE["practice"], gain=PRACTICE["practice_gain"])
            if len(frames) >= 2
            else frames
        )

    rows = []
    for name, (kw, _, _, f1) in res.motif.per_class.items():
        if kw is None:
            rows.append((name, "-", f1, False, 0.0))
            continue
        occ = res.learner.occurrences_[kw]
        # an occurrence of one frame (a trimmed stroke) is no motion the robot can perform
        own = [
            o.n_frames >= 2
            and tutor.judge(robot.execute(practised(res.recordings[o.session].X[o.start : o.stop])))
            == name
            for o in occ
        ]
        rows.append((name, " ".join(map(str, kw)), f1, res.judged[kw] == name, float(np.mean(own))))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vocabulary", choices=list(VOCABULARIES), default="held-out")
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0 .. N-1")
    args = parser.parse_args(argv)
    by_motion: dict[str, list[tuple[bool, float]]] = {}
    print("seed | motion | matched keyword | motif F1 | judged | own")
    for seed in range(args.seeds):
        for name, kw, f1, judged, own in diagnose(args.vocabulary, seed):
            print(f"{seed} | {name} | {kw} | {f1:.2f} | {'yes' if judged else 'no'} | {own:.2f}")
            by_motion.setdefault(name, []).append((judged, own))
    for name, rows in by_motion.items():
        own = np.array([o for _, o in rows])
        print(
            f"{name}: judged {sum(j for j, _ in rows)}/{len(rows)}; own share "
            f"{own.mean():.2f} (min {own.min():.2f}, max {own.max():.2f})"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
