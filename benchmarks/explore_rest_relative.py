"""Exploratory: the SARM fed hand positions relative to the rest posture (issue 6, item 1).

    python benchmarks/explore_rest_relative.py --vocabulary docs/vocabularies/small-quick.toml \\
        --noise-mm 3 --seeds 10
    python benchmarks/explore_rest_relative.py --vocabulary sixth fourth --noise-mm 5

Not a learner setting yet: this script patches :class:`keymotion.SARM` in its
worker processes so that every session it fits, decodes or scores is first
made relative to where the hand rests. The rest posture is anchored at every
still run of at least ``--rest-s`` seconds (still as a bout's rest: speed
below 5 % of the session's 99th percentile and below 3 times its 10th
percentile, with hysteresis), each run's mean position, linearly interpolated
in between and held constant before the first and after the last; a session
with no such run is taken relative to its median. Speeds, trims, bouts,
exemplars and the shape checks keep the positions as recorded.

Why: an AR state of absolute positions with ``A`` below the identity pulls the
hand to one place, so a rest splits into one state per place the hand rests
at, and a small quick motion (three 40 mm taps) becomes one letter of jitter
between whichever rest states the hand was in (``diagnose_noise.py``;
docs/demo.md, "Small quick motions"). Relative to the rest posture the rest is
one state wherever the person stands, and the taps are spelled stroke by
stroke. Prints the main row of ``bench_demo.py`` (``keymotion demo``'s method)
with and without, per vocabulary: motif-set F1, the filter exact, both motions
kept.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import multiprocessing

import numpy as np

from bench_demo import SETTINGS, run, vocabulary_option  # sibling script, on sys.path
from keymotion.movement import _runs, movement_speed, still_frames

MAIN = next(name for name in SETTINGS if name.startswith("keymotion (learned Z"))
#: A still run at least this long anchors the rest posture (longer than any pause at a
#: via-point of the simulated person, 0.4 s; 0.8 s for the slower one).
REST_S = 1.0


def rest_posture(X: np.ndarray, rate: float = 25.0, rest_s: float = REST_S) -> np.ndarray:
    """Where the hand rests at every frame, ``(T, D)``: the still runs' means, interpolated."""
    X = np.asarray(X, dtype=np.float64)
    if len(X) < 3:
        return np.zeros_like(X)
    speed = movement_speed(X, 5)
    threshold = max(0.05 * float(np.percentile(speed, 99)), 3.0 * float(np.percentile(speed, 10)))
    runs = _runs(still_frames(speed, threshold))
    runs = runs[runs[:, 1] - runs[:, 0] >= int(round(rest_s * rate))]
    if not len(runs):
        return np.tile(np.median(X, axis=0), (len(X), 1))
    centres = (runs[:, 0] + runs[:, 1] - 1) / 2.0
    anchors = np.array([X[a:b].mean(axis=0) for a, b in runs])
    t = np.arange(len(X))
    return np.column_stack([np.interp(t, centres, anchors[:, d]) for d in range(X.shape[1])])


def _relative(sessions):
    if isinstance(sessions, np.ndarray) and sessions.ndim == 2:
        return sessions - rest_posture(sessions)
    return [np.asarray(X, dtype=np.float64) - rest_posture(X) for X in sessions]


def patch_sarm() -> None:
    """Every public SARM method that takes sessions sees them relative to the rest posture.

    The methods call each other (``documents`` calls ``decode``, which calls
    ``posterior``), so only the outermost call transforms.
    """
    from keymotion import sarm

    for name in ("fit", "decode", "posterior", "score", "frame_loglik", "documents"):
        original = getattr(sarm.SARM, name)

        def relative(self, X, *args, _original=original, **kwargs):
            if getattr(self, "_relative_inside", False):
                return _original(self, X, *args, **kwargs)
            self._relative_inside = True
            try:
                return _original(self, _relative(X), *args, **kwargs)
            finally:
                self._relative_inside = False

        setattr(sarm.SARM, name, relative)


def _worker(relative: bool) -> None:
    import numba

    numba.set_num_threads(1)
    if relative:
        patch_sarm()


def _one(task: tuple[int, str, dict]) -> dict:
    seed, vocabulary, person = task
    return run(MAIN, SETTINGS[MAIN], [seed], vocabulary, person)["runs"][0]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vocabulary", type=vocabulary_option, nargs="+", default=["sixth"])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--noise-mm", type=float, default=1.0)
    parser.add_argument("--dwell-s", type=float, nargs=2, metavar=("MIN", "MAX"))
    parser.add_argument("--rest-s", type=float, nargs=2, metavar=("MIN", "MAX"))
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    person: dict = {"noise_mm": args.noise_mm}
    person.update(
        {k: tuple(v) for k, v in (("dwell_s", args.dwell_s), ("rest_s", args.rest_s)) if v}
    )
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    tasks = [(s, v, person) for v in args.vocabulary for s in seeds]
    print("| vocabulary | as recorded: F1, exact, both | relative to the rest: F1, exact, both |")
    print("|---|---|---|")
    results = {}
    for relative in (False, True):
        spawn = multiprocessing.get_context("spawn")  # numba's threads do not survive a fork
        with concurrent.futures.ProcessPoolExecutor(
            args.jobs, mp_context=spawn, initializer=_worker, initargs=(relative,)
        ) as pool:
            results[relative] = list(pool.map(_one, tasks))
    for i, vocabulary in enumerate(args.vocabulary):
        cells = []
        for relative in (False, True):
            rows = results[relative][i * len(seeds) : (i + 1) * len(seeds)]
            f1 = np.mean([r["motif_f1"] for r in rows])
            exact = sum(r["exact"] for r in rows)
            both = sum(r["all_motions_kept"] for r in rows)
            cells.append(f"{f1:.3f}, {exact}/{len(rows)}, {both}/{len(rows)}")
        print(f"| {vocabulary} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
