"""What each part of today's default earns: the default with one part taken away at a time.

    python benchmarks/bench_ablation.py --seeds 20 --jobs 2 --aligned         # docs/ablation.md
    python benchmarks/bench_ablation.py --seeds 20 --jobs 2 --aligned --noise-mm 4 \
        --out docs/ablation_4mm
    python benchmarks/bench_ablation.py --seeds 20 --jobs 2 --noise-mm 4 \
        --out docs/ablation_4mm_unaligned                                   # today's default
    python benchmarks/bench_ablation.py --seeds 2 --vocabulary paper --only default "no practice"
    python benchmarks/bench_ablation.py --replot docs/ablation --figure docs/figures/ablation.png

The rows of bench_demo.py's tables each change one thing from the method *as it
was* when that thing was measured (so that each reproduces its own figures). This
one starts every row from the method as ``keymotion demo`` runs it now
(``METHODS["keymotion-positions"]`` and the interaction of bench_demo's main row:
the confirmed contingency filter, the practised robot) and takes one part away.
``--aligned`` starts every row from the method before 2026-12-25 (sixth
session), with every occurrence aligned to its key motion's trajectory:
docs/ablation.md and docs/ablation_4mm.md were measured so, and their row
"occurrences not aligned" is today's default (docs/demo.md, "Alignment off"). Every row runs every
vocabulary (the seven built-in ones and the small quick motions of
docs/vocabularies/small-quick.toml) over the same seeds, so a row's
cells differ from the default's only by that part. Writes ``OUT.md`` (motif-set
F1 per vocabulary, mean over seeds; the counts over all runs of the filter
keeping exactly the meaningful key motions and of both meaningful motions kept;
the runs whose F1 is more than 0.02 higher / lower than the default's, seed by seed;
no timings: each vocabulary's first row pays for the worker processes' start,
and the JSON's seconds show it)
and ``OUT.json`` (every run); ``--figure PATH`` also draws every row's change of
F1 from the default's, per vocabulary; ``--replot OUT`` redraws both from
``OUT.json`` without running anything.
"""

from __future__ import annotations

import argparse
import json
import textwrap
from pathlib import Path

import numpy as np

from bench_demo import (  # sibling scripts, on sys.path
    ALIGNED,
    CONTINGENCY,
    DEMO,
    LOOP,
    NO_BOUTS,
    PRACTICE,
    SETTINGS,
    add_person_options,
    person_options,
    run_all,
    save_figure,
)
from keymotion.pipeline import WITHOUT_EXEMPLAR
from keymotion.tutor import VOCABULARIES
from persons_table import CHANGED  # a run's F1 "moved" by more than this

VOCABULARIES_RUN = [*VOCABULARIES, "docs/vocabularies/small-quick.toml"]

#: The rollout has no exemplar to check shapes against or to average.
ROLLOUT = dict(perform="rollout", **WITHOUT_EXEMPLAR)

#: The last row: not a part taken away, the paper's pipeline, for reference.
REFERENCE = "the paper's pipeline (for reference)"
#: The first row's name with the method before 2026-12-25 (sixth session) as the base.
ALIGNED_DEFAULT = "the default before 2026-12-25 (sixth session): occurrences aligned"


def rows(base: dict, first: str = "default (keymotion demo)") -> dict[str, dict]:
    """Every row: ``base`` (first, named ``first``) with one part taken away.

    Row name -> run_experiment kwargs. ``base`` is a learner's settings
    (:data:`bench_demo.DEMO`: today's default); the interaction is keymotion demo's.
    """
    align = (
        {"occurrences not aligned to the key motion": dict(**{**base, "align": False}, **LOOP)}
        if base["align"]
        else {
            "occurrences aligned to the key motion (align=True, the default before 2026-12-25, "
            "sixth session)": dict(**{**base, "align": True}, **LOOP)
        }
    )
    return {
        first: dict(**base, **LOOP),
        "the recorded medoid performed, not the average of the occurrences": dict(
            **{**base, "average_exemplar": False}, **LOOP
        ),
        "practised with learning gain 1, not 1.5": dict(**base, **{**LOOP, "practice_gain": 1.0}),
        "no practice: each key motion performed as it is": dict(**base, **{**LOOP, "practice": 0}),
        "no confirmation round: one round of demonstrations": dict(
            **base, **CONTINGENCY, **PRACTICE
        ),
        "the paper's filter rule (R3: kept if any key motion is recognised in the reaction)": dict(
            **base, **PRACTICE
        ),
        "no noise floor under the states": dict(**{**base, "noise_floor": None}, **LOOP),
        "key motions of two shapes not split": dict(**{**base, "split_shapes": None}, **LOOP),
        "key motions of one shape not merged": dict(**{**base, "merge_shapes": False}, **LOOP),
        "occurrences read from the letters alone (no shape check)": dict(
            **{**base, "verify_shape": None}, **LOOP
        ),
        "occurrences not extended to their movement (no bouts, no shape merge)": dict(
            **{**base, **NO_BOUTS}, **LOOP
        ),
        **align,
        "spelling variants not grouped": dict(**{**base, "group_variants": False}, **LOOP),
        "motions of the keywords themselves (no joined motions)": dict(
            **{**base, "joined_motions": False}, **LOOP
        ),
        "the AR rollout performed (the paper), no shape checks": dict(
            **{**base, **ROLLOUT}, **LOOP
        ),
        "EM started at random (SPEC 2.7), not from windows": dict(
            **{**base, "init": "random"}, **LOOP
        ),
        REFERENCE: SETTINGS["paper"],
    }


#: Today's default with one part taken away per row.
ABLATION = rows(DEMO)
#: The same from the method before 2026-12-25 (sixth session), with aligned occurrences
#: (``--aligned``): docs/ablation.md and docs/ablation_4mm.md were measured so, and its
#: "not aligned" row is today's.
ABLATION_ALIGNED = rows(ALIGNED, ALIGNED_DEFAULT)


def _runs(by_vocabulary: dict[str, dict], vocabularies: list[str]) -> list[dict]:
    """A row's runs over ``vocabularies``, in their order (vocabulary, then seed)."""
    return [r for v in vocabularies for r in by_vocabulary[v]["runs"]]


def _mean_f1(by_vocabulary: dict[str, dict], vocabularies: list[str]) -> list[float]:
    """A row's mean motif-set F1 per vocabulary."""
    return [float(np.mean([r["motif_f1"] for r in by_vocabulary[v]["runs"]])) for v in vocabularies]


def table(results: dict[str, dict[str, dict]], vocabularies: list[str]) -> str:
    """Markdown: a row per setting, its mean motif-set F1 per vocabulary, and the counts.

    The last column pairs every run with the default's (the first row) of the same
    vocabulary and seed: in how many the F1 is more than ``CHANGED`` higher / lower.
    """
    stems = [Path(v).stem for v in vocabularies]
    lines = [
        "| without | " + " | ".join(stems) + " | mean F1 | exact | both kept | F1 up / down |",
        "|---|" + "---|" * (len(stems) + 4),
    ]
    default = _runs(next(iter(results.values())), vocabularies)
    for name, by_vocabulary in results.items():
        runs = _runs(by_vocabulary, vocabularies)
        f1 = _mean_f1(by_vocabulary, vocabularies)
        exact = sum(r["exact"] for r in runs)
        both = sum(r["all_motions_kept"] for r in runs)
        change = np.array(
            [r["motif_f1"] - d["motif_f1"] for r, d in zip(runs, default, strict=True)]
        )
        lines.append(
            f"| {name} | "
            + " | ".join(f"{x:.2f}" for x in f1)
            + f" | {np.mean([r['motif_f1'] for r in runs]):.3f} | {exact}/{len(runs)} "
            f"| {both}/{len(runs)} | {(change > CHANGED).sum()} / {(change < -CHANGED).sum()} |"
        )
    return "\n".join(lines)


def figure(results: dict[str, dict[str, dict]], vocabularies: list[str], title: str):
    """Each row less the default (the first row): mean F1 per vocabulary, and the filter's counts.

    Left, a heatmap of the change of mean motif-set F1; right, the change in the
    number of runs (of all vocabularies) where the filter kept exactly the
    meaningful key motions and where it kept both meaningful motions.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [n for n in results if n != REFERENCE]  # the paper's far off every scale
    f1 = np.array([_mean_f1(results[n], vocabularies) for n in names])
    counts = np.array(
        [
            [
                sum(r[k] for r in _runs(results[n], vocabularies))
                for k in ("exact", "all_motions_kept")
            ]
            for n in names
        ]
    )
    panels = [(f1[1:] - f1[0], "{:+.2f}", 0.05), (counts[1:] - counts[0], "{:+d}", 5)]
    fig, axes = plt.subplots(
        1,
        2,
        figsize=(0.8 * len(vocabularies) + 7.5, 0.45 * len(names) + 1.6),
        gridspec_kw={"width_ratios": [len(vocabularies), 2.6]},
    )
    for ax, (change, fmt, least) in zip(axes, panels, strict=True):
        limit = max(least, float(np.abs(change).max()))
        ax.imshow(change, cmap="RdBu", vmin=-limit, vmax=limit, aspect="auto")
        for (i, j), value in np.ndenumerate(change):
            ax.text(
                j,
                i,
                fmt.format(value),
                ha="center",
                va="center",
                fontsize=8,
                color="white" if abs(value) > 0.6 * limit else "black",
            )
        ax.set_yticks([])
    ax_f1, ax_counts = axes
    ax_f1.set_xticks(range(len(vocabularies)), [Path(v).stem for v in vocabularies], rotation=30)
    ax_f1.set_yticks(range(len(names) - 1), [textwrap.fill(n, 48) for n in names[1:]], fontsize=8)
    ax_f1.set_title(f"{title}\nmean motif-set F1, less the default's", fontsize=10)
    n_runs = len(_runs(results[names[0]], vocabularies))
    ax_counts.set_xticks([0, 1], ["exact", "both kept"], rotation=30)
    ax_counts.set_title(f"runs of {n_runs},\nless the default's", fontsize=10)
    return fig


def person_words(person: dict) -> str:
    """The person's options in words: '4 mm of sensor noise', 'rests of 1-4 s', ..."""
    words = {
        "noise_mm": lambda v: f"{v:g} mm of sensor noise",
        "dwell_s": lambda v: f"pauses of {v[0]:g}-{v[1]:g} s",
        "rest_s": lambda v: f"rests of {v[0]:g}-{v[1]:g} s",
    }
    return ", ".join(words[k](v) for k, v in person.items()) or "the default person"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20, help="number of seeds")
    parser.add_argument("--first-seed", type=int, default=0, help="seeds first .. first + N - 1")
    parser.add_argument("--only", nargs="*", help="row names or their first words (default: all)")
    parser.add_argument(
        "--vocabulary", action="append", help="built-in name or file (default: all eight)"
    )
    parser.add_argument("--out", type=Path, default=Path("docs/ablation"), help="OUT.md, OUT.json")
    parser.add_argument(
        "--aligned",
        action="store_true",
        help="every row from the method before 2026-12-25 (sixth session), with aligned "
        "occurrences: how docs/ablation*.md were measured",
    )
    parser.add_argument("--jobs", type=int, default=1, help="processes (the same results)")
    parser.add_argument("--figure", type=Path, help="also draw each row's F1 change here (PNG)")
    parser.add_argument(
        "--replot",
        type=Path,
        metavar="OUT",
        help="redraw OUT.md (and --figure) from OUT.json, running nothing",
    )
    add_person_options(parser)
    args = parser.parse_args(argv)
    if args.replot is not None:
        record = json.loads(args.replot.with_suffix(".json").read_text())
        return write(record, args.replot, args.figure)
    if args.jobs < 1:
        parser.error(f"--jobs must be 1 or more, got {args.jobs}")
    settings = ABLATION_ALIGNED if args.aligned else ABLATION
    names = list(settings)
    if args.only:
        names = [n for n in names if any(n.startswith(o) for o in args.only)]
        if not names:
            parser.error(f"--only {args.only}: no row starts so; the rows are {list(settings)}")
    vocabularies = args.vocabulary or VOCABULARIES_RUN
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    person = person_options(args)
    results: dict[str, dict[str, dict]] = {name: {} for name in names}
    for vocabulary in vocabularies:
        for result in run_all(names, seeds, vocabulary, person, args.jobs, settings=settings):
            results[result["setting"]][vocabulary] = result
            f1 = np.mean([r["motif_f1"] for r in result["runs"]])
            print(f"{Path(vocabulary).stem:>12}  F1 {f1:.3f}  {result['setting']}", flush=True)
    record = dict(seeds=seeds, person=person, vocabularies=vocabularies, rows=results)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".json").write_text(json.dumps(record, indent=1) + "\n")
    return write(record, args.out, args.figure)


def write(record: dict, out: Path, figure_path: Path | None) -> int:
    """OUT.md from a run's record (and the figure, if asked for)."""
    results = record["rows"]
    vocabularies = record.get("vocabularies") or list(next(iter(results.values())))
    text = table(results, vocabularies)
    print(text)
    out.with_suffix(".md").write_text(text + "\n")
    print(f"wrote {out.with_suffix('.md')} ({out.with_suffix('.json')})")
    if figure_path is not None:
        seeds = record["seeds"]
        who = person_words(record["person"])
        title = f"Without one part of the default: {who}, seeds {seeds[0]}-{seeds[-1]}"
        save_figure(figure(results, vocabularies, title), figure_path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
