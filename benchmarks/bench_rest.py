"""What choosing the rest between movements costs (``split_rest="auto"``).

    python benchmarks/bench_rest.py            # 21 and 84 tutor sessions
    python benchmarks/bench_rest.py --sizes 7 14 28 56
    python benchmarks/bench_rest.py --figure docs/figures/rest_choice_demo.png

For every size (sessions per topic of the simulated tutor, held-out vocabulary,
seed 0; three topics, so 3 x N sessions of 20 s at 25 Hz): fit
``METHODS["keymotion-positions"]`` once without the choice, then time
:func:`keymotion.pipeline.choose_rest` on its keywords (best of 3), and print
the number of occurrences, the number of candidate rests and the seconds.
The choice recomputes every keyword's occurrences once per candidate, so it
grows with occurrences times candidates; the candidates are bounded by the
distinct still-run lengths and gaps, so by the sessions' length.

``--figure PATH`` also draws the curve ``keymotion demo`` (seed 0) chooses its
rest from, as its report.html does (needs the ``plot`` extra).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from keymotion.pipeline import KeyMotionLearner, choose_rest
from keymotion.tutor import SimulatedTutor, held_out_vocabulary


def demo_figure(path: Path) -> None:
    """The rest-choice curve of ``keymotion demo``'s learner (seed 0, paper vocabulary)."""
    from keymotion import plotting

    tutor = SimulatedTutor()  # the demo records its sessions first, with the seed's generator
    sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(0))]
    learner = KeyMotionLearner.from_method("keymotion-positions", random_state=0).fit(sessions)
    fig = plotting.plot_rest_choice(learner.rest_curve_, learner.split_rest_, rate=tutor.rate)
    path.write_bytes(plotting.figure_png(fig))
    n = len(learner.rest_curve_)
    print(f"wrote {path}: rest {learner.split_rest_} frames, the best of {n} candidates")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[7, 28])
    parser.add_argument("--figure", type=Path, help="also draw the demo's rest-choice curve")
    args = parser.parse_args(argv)
    if args.figure is not None:
        demo_figure(args.figure)
    tutor = SimulatedTutor(held_out_vocabulary())
    print("| sessions | occurrences | candidates | choose_rest (s) | fit without it (s) |")
    print("|---|---|---|---|---|")
    for n in args.sizes:
        sessions = [r.X for r in tutor.record_sessions(np.random.default_rng(0), n_per_topic=n)]
        t0 = time.perf_counter()
        learner = KeyMotionLearner.from_method("keymotion-positions", random_state=0, split_rest=0)
        learner.fit(sessions)
        fit_s = time.perf_counter() - t0
        times = []
        for _ in range(3):
            t0 = time.perf_counter()
            _, curve = choose_rest(
                learner.extraction_, learner.documents_, sessions, float(learner.trim),
                learner.trim_window, learner.variants_,
            )  # fmt: skip
            times.append(time.perf_counter() - t0)
        n_occ = sum(len(v) for v in learner.occurrences_.values())
        print(f"| {len(sessions)} | {n_occ} | {len(curve)} | {min(times):.2f} | {fit_s:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
