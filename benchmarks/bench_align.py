"""Occurrences from the letters against occurrences aligned by subsequence DTW (``align``).

    python benchmarks/bench_align.py                                   # seeds 0-19
    python benchmarks/bench_align.py --first-seed 100 --seeds 40       # unseen seeds
    python benchmarks/bench_align.py --dwell-s 0.2 0.8 --rest-s 1 4 --seeds 10  # slower person
    python benchmarks/bench_align.py --vocabulary held-out --seeds 10 \
        --figure docs/figures/aligned_occurrences.png

For every vocabulary and seed: record the simulated tutor's 21 sessions, fit
``METHODS["keymotion-positions"]`` with ``align=False``, and score the
keyword occurrences as motif sets (:func:`keymotion.evaluation.motif_set_score`,
the motif F1 of bench_demo.py, without the interaction) twice: as the letters
give them, and aligned to every key motion's template exactly as
``align=True`` does in ``fit`` (:func:`keymotion.occurrences.key_motion_templates`,
then :func:`keymotion.occurrences.aligned_occurrences`). Prints motif-set F1,
precision and recall (mean ± sd over seeds) per vocabulary, and the seconds the
alignment took against the fit's. ``--figure`` draws one circle session of the
held-out vocabulary, the one (of the seeds run) where the aligned occurrences
find the most planted circles more than the letters' do: the hand's path, the
planted circles, the letters' occurrences of the circle's key motion and the
aligned ones.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from bench_demo import (  # sibling scripts: Python puts this folder on sys.path
    VOCABULARIES,
    save_figure,
    study_options,
)
from keymotion.evaluation import motif_set_score
from keymotion.experiment import true_spans
from keymotion.occurrences import aligned_occurrences, key_motion_templates
from keymotion.pipeline import KeyMotionLearner, method_settings
from keymotion.tutor import SimulatedTutor


def spans(occurrences: dict) -> dict:
    return {k: [(o.session, o.start, o.stop) for o in occ] for k, occ in occurrences.items()}


def run_seed(vocabulary: str, seed: int, person: dict) -> dict:
    tutor = SimulatedTutor(vocabulary=VOCABULARIES[vocabulary](), **person)
    recordings = tutor.record_sessions(np.random.default_rng(seed), n_per_topic=7, duration_s=20.0)
    sessions = [r.X for r in recordings]
    t0 = time.perf_counter()
    learner = KeyMotionLearner(
        random_state=seed, **method_settings("keymotion-positions", align=False)
    ).fit(sessions)
    t1 = time.perf_counter()
    templates = key_motion_templates(learner.occurrences_, sessions)
    aligned = aligned_occurrences(learner.occurrences_, sessions, templates)
    t2 = time.perf_counter()
    truth = true_spans(recordings, tutor)
    letters = motif_set_score(spans(learner.occurrences_), truth)
    dtw = motif_set_score(spans(aligned), truth)
    return dict(
        seed=seed,
        letters=(letters.precision, letters.recall, letters.f1),
        aligned=(dtw.precision, dtw.recall, dtw.f1),
        fit_s=t1 - t0,
        align_s=t2 - t1,
        learner=learner,
        aligned_occ=aligned,
        recordings=recordings,
        truth=truth,
        circle=dtw.per_class.get("circle", (None,))[0],
    )


def ms(values: list[float]) -> str:
    v = np.asarray(values, dtype=np.float64)
    return f"{v.mean():.3f} ± {v.std(ddof=1) if v.size > 1 else 0.0:.3f}"


def hits(found: list[tuple[int, int]], planted: list[tuple[int, int]]) -> int:
    """Planted repetitions that one found span covers by half or more."""
    return sum(any(2 * (min(b, q) - max(a, p)) >= b - a for p, q in found) for a, b in planted)


def circle_gain(row: dict, s: int) -> int:
    """How many more planted circles of session ``s`` the aligned occurrences find."""
    kw = row["circle"]
    planted = [(a, b) for d, a, b in row["truth"]["circle"] if d == s]
    letters = [(o.start, o.stop) for o in row["learner"].occurrences_[kw] if o.session == s]
    aligned = [(o.start, o.stop) for o in row["aligned_occ"][kw] if o.session == s]
    return hits(aligned, planted) - hits(letters, planted)


def figure(rows: list[dict], out: Path) -> None:
    """The circle session (of the seeds run) where alignment finds the most more circles."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    candidates = [
        (circle_gain(row, s), -i, -s, i, s)
        for i, row in enumerate(rows)
        if row["circle"] is not None
        for s, r in enumerate(row["recordings"])
        if r.topic == "circle"
    ]
    *_, i, s = max(candidates)
    row = rows[i]
    kw = row["circle"]
    learner, recordings = row["learner"], row["recordings"]
    X = recordings[s].X
    t = np.arange(len(X)) / recordings[s].rate
    rows = [
        ("planted circles", [(a, b) for d, a, b in row["truth"]["circle"] if d == s], "0.3"),
        (
            "letters' occurrences",
            [(o.start, o.stop) for o in learner.occurrences_[kw] if o.session == s],
            "#dd8452",
        ),
        (
            "aligned (align=True)",
            [(o.start, o.stop) for o in row["aligned_occ"][kw] if o.session == s],
            "#4c72b0",
        ),
    ]
    fig, axes = plt.subplots(
        5, 1, figsize=(11, 5.2), sharex=True, gridspec_kw={"height_ratios": [1, 1, 0.3, 0.3, 0.3]}
    )
    for ax, k, name in ((axes[0], 0, "x (mm)"), (axes[1], 2, "z (mm)")):
        ax.plot(t, X[:, k], color="0.2", lw=1.0)
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    for ax, (label, found, color) in zip(axes[2:], rows, strict=True):
        for a, b in found:
            ax.axvspan(t[a], t[min(b, len(t)) - 1], ymin=0.15, ymax=0.85, color=color, lw=0)
        ax.set_yticks([])
        ax.set_ylabel(label, rotation=0, ha="right", va="center", fontsize="small")
    axes[-1].set_xlabel("time (s)")
    axes[-1].set_xlim(t[0], t[-1])
    fig.suptitle(
        f"Held-out vocabulary, seed {row['seed']}, session {s}: the circle's key motion "
        f"{list(kw)}, as the letters read it and aligned to its template"
    )
    save_figure(fig, out)


def main(argv: list[str] | None = None) -> int:
    seeds, vocabularies, person, figure_path = study_options(
        __doc__.splitlines()[0], "the held-out vocabulary's circle", argv
    )
    print(f"Motif-set F1 (precision, recall), mean ± sd over seeds {seeds.start}-{seeds.stop - 1}")
    if person:
        print(f"person: {person}")
    print("\n| vocabulary | occurrences | F1 | precision | recall | seconds (fit / alignment) |")
    print("|---|---|---|---|---|---|")
    for vocabulary in vocabularies:
        rows = [run_seed(vocabulary, s, person) for s in seeds]
        for which in ("letters", "aligned"):
            p, r, f = (list(x) for x in zip(*(row[which] for row in rows), strict=True))
            secs = (
                ms([row["fit_s"] for row in rows])
                if which == "letters"
                else ms([row["align_s"] for row in rows])
            )
            print(f"| {vocabulary} | {which} | {ms(f)} | {ms(p)} | {ms(r)} | {secs} |", flush=True)
        if figure_path is not None and vocabulary == "held-out":
            figure(rows, figure_path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
