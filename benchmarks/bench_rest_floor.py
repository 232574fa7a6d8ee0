"""A floor under the rest chosen from the data (``pipeline.REST_FLOOR_AT_WINDOW``).

    python benchmarks/bench_rest_floor.py --seeds 20                     # default person
    python benchmarks/bench_rest_floor.py --first-seed 100 --seeds 20 \
        --vocabulary held-out --vocabulary fourth --vocabulary fifth
    python benchmarks/bench_rest_floor.py --seeds 20 --dwell-s 0.2 0.8 --rest-s 1 4

For every vocabulary and seed: record the simulated tutor's 21 sessions and fit
``METHODS["keymotion-positions"]`` twice, with rest candidates from 2 frames
(the method before) and with no rest candidate shorter than the speed's
moving-average window (``trim_window``, 5 frames: below it a turning point
without a pause looks as still as a rest; the learner's default since
2026-12-22). Prints the mean motif-set F1 of each (fit only, no interaction)
and the seeds whose chosen rest the floor moved (docs/demo.md, "A rest no
shorter than the speed's window").
"""

from __future__ import annotations

from unittest import mock

import numpy as np

from bench_demo import VOCABULARIES, study_options  # sibling script, on sys.path
from keymotion import pipeline
from keymotion.evaluation import motif_set_score
from keymotion.experiment import true_spans
from keymotion.tutor import SimulatedTutor


def fit_f1(vocabulary: str, seed: int, person: dict, floor: bool) -> tuple[float, int]:
    """Motif-set F1 of one fit and the rest it chose."""
    tutor = SimulatedTutor(vocabulary=VOCABULARIES[vocabulary](), **person)
    recordings = tutor.record_sessions(np.random.default_rng(seed))
    learner = pipeline.KeyMotionLearner.from_method("keymotion-positions", random_state=seed)
    with mock.patch.object(pipeline, "REST_FLOOR_AT_WINDOW", floor):
        learner.fit([r.X for r in recordings])
    spans = {k: [(o.session, o.start, o.stop) for o in v] for k, v in learner.occurrences_.items()}
    return motif_set_score(spans, true_spans(recordings, tutor)).f1, int(learner.split_rest_)


def main(argv: list[str] | None = None) -> int:
    seeds, vocabularies, person, figure = study_options(
        __doc__.splitlines()[0], "nothing (not used)", argv
    )
    if figure is not None:
        raise SystemExit("bench_rest_floor.py draws no figure; leave out --figure.")
    print(f"Seeds {seeds.start}-{seeds.stop - 1}" + (f"; person: {person}" if person else ""))
    print("\n| vocabulary | F1 without the floor | F1 with it | seeds whose rest moved |")
    print("|---|---|---|---|")
    for vocabulary in vocabularies:
        plain = [fit_f1(vocabulary, s, person, floor=False) for s in seeds]
        floored = [fit_f1(vocabulary, s, person, floor=True) for s in seeds]
        moved = sum(a[1] != b[1] for a, b in zip(plain, floored, strict=True))
        f0, f1 = (np.mean([f for f, _ in rows]) for rows in (plain, floored))
        print(f"| {vocabulary} | {f0:.3f} | {f1:.3f} | {moved}/{len(plain)} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
