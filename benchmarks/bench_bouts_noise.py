"""Bouts under sensor noise: a still threshold no lower than the resting hand's speed (a lead).

    python benchmarks/bench_bouts_noise.py --vocabulary paper --noise-mm 5 --seeds 6
    python benchmarks/bench_bouts_noise.py --vocabulary fourth --noise-mm 1 --seeds 6 --factor 2

For every seed: record the simulated tutor's 21 sessions, fit
``METHODS["keymotion-positions"]`` (no bouts) and score three sets of
occurrences by motif-set F1: the learner's; each extended to its movement bout
(:func:`keymotion.occurrences.bout_occurrences`, as ``bouts=True`` does) with no
noise floor (``BOUT_NOISE_FACTOR`` patched to 0: still below ``trim`` times the
occurrence's peak speed); and the same with the still threshold at least
``--factor`` times the session's 10th percentile of speed (the resting hand's
own speed, which sensor noise sets). With 5 mm of
noise the plain bouts run over several repetitions; the floor stops that.
The learner's ``bouts=True`` has the floor since (``BOUT_NOISE_FACTOR = 3``);
this script keeps the comparison (docs/demo.md, "Whole movements, rest to rest").
"""

from __future__ import annotations

import argparse
from unittest import mock

import numpy as np

from bench_demo import VOCABULARIES  # sibling script, on sys.path
from keymotion import occurrences, pipeline
from keymotion.evaluation import motif_set_score
from keymotion.experiment import true_spans
from keymotion.movement import movement_speed
from keymotion.tutor import SimulatedTutor


def spans(occurrences: dict) -> dict:
    """keyword -> (session, start, stop) of each occurrence, as motif_set_score takes them."""
    return {k: [(o.session, o.start, o.stop) for o in v] for k, v in occurrences.items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vocabulary", default="paper", choices=sorted(VOCABULARIES))
    parser.add_argument("--noise-mm", type=float, default=5.0)
    parser.add_argument("--factor", type=float, default=3.0)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--seeds", type=int, default=6)
    args = parser.parse_args(argv)
    rows = []
    print("| seed | no bouts | bouts | bouts, noise floor |\n|---|---|---|---|")
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        tutor = SimulatedTutor(vocabulary=VOCABULARIES[args.vocabulary](), noise_mm=args.noise_mm)
        recs = tutor.record_sessions(np.random.default_rng(seed))
        X = [r.X for r in recs]
        truth = true_spans(recs, tutor)
        learner = pipeline.KeyMotionLearner.from_method(
            "keymotion-positions", random_state=seed, bouts=False
        )
        learner.fit(X)
        speeds = [movement_speed(x, learner.trim_window) for x in X]
        sets = [spans(learner.occurrences_)]
        for factor in (0.0, args.factor):  # no noise floor, then the floor
            with mock.patch.object(occurrences, "BOUT_NOISE_FACTOR", factor):
                bouts = occurrences.bout_occurrences(
                    learner.occurrences_, speeds, float(learner.trim), learner.split_rest_
                )
            sets.append(spans(bouts))
        f1 = [motif_set_score(x, truth).f1 for x in sets]
        rows.append(f1)
        print(f"| {seed} | " + " | ".join(f"{x:.3f}" for x in f1) + " |", flush=True)
    mean = np.mean(rows, axis=0)
    print("| mean | " + " | ".join(f"{x:.3f}" for x in mean) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
