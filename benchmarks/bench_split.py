"""What splitting key motions of two shapes costs (``split_shapes``).

    python benchmarks/bench_split.py
    python benchmarks/bench_split.py --cases sixth:11 fourth:0:slow --repeats 5

For every case (vocabulary, seed and person of the simulated tutor; ``slow``:
pauses 0.2-0.8 s, rests 1-4 s) this records the 21 sessions as ``keymotion
demo`` does, fits ``METHODS["keymotion-positions"]`` without and with
``split_shapes=0.5`` (after one untimed fit that compiles the numba kernels),
and prints the CPU seconds of a fit (best of ``--repeats``; CPU time of this
process, so that other jobs on the machine do not count), the share the split
adds, and how many key motions were split off and how many misread another's
movements. The split compares at most :data:`keymotion.alignment.MAX_TEMPLATE`
occurrences of a key motion pairwise under DTW (up to 1,770 distances) and
every occurrence with the two exemplars, so it grows with the key motions and
their occurrences, not with the sessions' length.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from keymotion import KeyMotionLearner
from keymotion.pipeline import method_settings
from keymotion.tutor import VOCABULARIES, SimulatedTutor

SLOW = dict(dwell_s=(0.2, 0.8), rest_s=(1.0, 4.0))


def sessions(case: str) -> list[np.ndarray]:
    """The 21 sessions of ``vocabulary:seed[:slow]``."""
    vocabulary, seed, *person = case.split(":")
    tutor = SimulatedTutor(vocabulary=VOCABULARIES[vocabulary](), **(SLOW if person else {}))
    rng = np.random.default_rng(int(seed))
    return [r.X for r in tutor.record_sessions(rng, n_per_topic=7, duration_s=20.0)]


def cpu_seconds(data: list[np.ndarray], seed: int, split: float | None, repeats: int):
    """The best CPU time of ``repeats`` fits, and the last fitted learner."""
    best, learner = np.inf, None
    for _ in range(repeats):
        t0 = time.process_time()
        learner = KeyMotionLearner(
            **method_settings("keymotion-positions", split_shapes=split), random_state=seed
        ).fit(data)
        best = min(best, time.process_time() - t0)
    return best, learner


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--cases", nargs="+", default=["paper:0", "sixth:11", "fourth:0:slow", "fifth:7"]
    )
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    import numba

    numba.set_num_threads(1)
    print("| case | fit, s (CPU) | with split_shapes=0.5, s | added | split off | misread |")
    print("|---|---|---|---|---|---|")
    for case in args.cases:
        data = sessions(case)
        seed = int(case.split(":")[1])
        cpu_seconds(data, seed, 0.5, 1)  # compile
        plain, _ = cpu_seconds(data, seed, None, args.repeats)
        split, learner = cpu_seconds(data, seed, 0.5, args.repeats)
        print(
            f"| {case} | {plain:.2f} | {split:.2f} | {100 * (split / plain - 1):+.0f} % | "
            f"{len(learner.split_from_)} | {len(learner.misread_)} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
