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
movements, and how much of the split fit's CPU time went into pairwise DTW
matrices (:func:`keymotion.evaluation._dtw_matrix`, for the exemplars' medoids
and the split). The split compares at most :data:`keymotion.alignment.MAX_TEMPLATE`
occurrences of a key motion pairwise under DTW (up to 1,770 distances) and
every occurrence with the two exemplars, so it grows with the key motions and
their occurrences, not with the sessions' length.
"""

from __future__ import annotations

import argparse
import contextlib
import time
from unittest import mock

import numpy as np

from keymotion import KeyMotionLearner, alignment, merging
from keymotion.pipeline import method_settings
from keymotion.tutor import VOCABULARIES, SimulatedTutor

SLOW = dict(dwell_s=(0.2, 0.8), rest_s=(1.0, 4.0))


def sessions(case: str) -> list[np.ndarray]:
    """The 21 sessions of ``vocabulary:seed[:slow]``."""
    vocabulary, seed, *person = case.split(":")
    tutor = SimulatedTutor(vocabulary=VOCABULARIES[vocabulary](), **(SLOW if person else {}))
    rng = np.random.default_rng(int(seed))
    return [r.X for r in tutor.record_sessions(rng, n_per_topic=7, duration_s=20.0)]


@contextlib.contextmanager
def dtw_clock():
    """Patch the pairwise DTW matrix with a copy that adds its CPU seconds to ``spent[0]``."""
    spent, matrix = [0.0], alignment._dtw_matrix

    def timed(segments):
        t0 = time.process_time()
        try:
            return matrix(segments)
        finally:
            spent[0] += time.process_time() - t0

    with (
        mock.patch.object(alignment, "_dtw_matrix", timed),
        mock.patch.object(merging, "_dtw_matrix", timed),
    ):
        yield spent


def cpu_seconds(data: list[np.ndarray], seed: int, split: float | None, repeats: int):
    """The best CPU time of ``repeats`` fits, its pairwise DTW's share, and the last learner."""
    best, dtw, learner = np.inf, np.inf, None
    for _ in range(repeats):
        with dtw_clock() as spent:
            t0 = time.process_time()
            learner = KeyMotionLearner(
                **method_settings("keymotion-positions", split_shapes=split), random_state=seed
            ).fit(data)
            seconds = time.process_time() - t0
        if seconds < best:
            best, dtw = seconds, spent[0]
    return best, dtw, learner


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--cases", nargs="+", default=["paper:0", "sixth:11", "fourth:0:slow", "fifth:7"]
    )
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    import numba

    numba.set_num_threads(1)
    print(
        "| case | fit, s (CPU) | with split_shapes=0.5, s | added | of it pairwise DTW, s "
        "| split off | misread |"
    )
    print("|---|---|---|---|---|---|---|")
    for case in args.cases:
        data = sessions(case)
        seed = int(case.split(":")[1])
        cpu_seconds(data, seed, 0.5, 1)  # compile
        plain, _, _ = cpu_seconds(data, seed, None, args.repeats)
        split, dtw, learner = cpu_seconds(data, seed, 0.5, args.repeats)
        print(
            f"| {case} | {plain:.2f} | {split:.2f} | {100 * (split / plain - 1):+.0f} % | "
            f"{dtw:.3f} | {len(learner.split_from_)} | {len(learner.misread_)} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
