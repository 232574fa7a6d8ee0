"""The paper's experiment with the simulated tutor, over seeds and settings.

    python benchmarks/bench_demo.py --seeds 20            # the committed tables (default 10 seeds)
    python benchmarks/bench_demo.py --seeds 3 --only paper
    python benchmarks/bench_demo.py --vocabulary alternative
    python benchmarks/bench_demo.py --first-seed 100 --seeds 40 --out /tmp/fresh  # unseen seeds
    python benchmarks/bench_demo.py --seeds 20 --merge --only "SETTING"  # rerun one row
    python benchmarks/bench_demo.py --dwell-s 0.2 0.8 --rest-s 1 4 --out /tmp/slow  # slower person
    python benchmarks/bench_demo.py --seeds 20 --jobs 2   # runs in 2 processes, the same results
    python benchmarks/bench_demo.py --vocabulary docs/vocabularies/small-quick.toml --out /tmp/sq

For every setting and seed: record 21 sessions from the simulated tutor, learn,
demonstrate every keyword 5 times, filter (SPEC R3), and score against the
ground truth: the number of keywords, motif-set F1 of keyword occurrences
against the planted meaningful repetitions (Hungarian matching, 50 % overlap),
whether the filter kept exactly the keywords whose motions the tutor itself
deems meaningful, and whether both meaningful motions survive among the kept
keywords. ``--vocabulary`` is a built-in vocabulary's name or a file of
gestures (``keymotion demo --vocabulary FILE``, docs/cli.md), whose ``person``
settings the person options override; its tables are ``demo_<file stem>.*``.
Prints a Markdown table (mean ± sd over seeds) and writes it with the per-seed
JSON to ``--out`` (default ``docs/``).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import contextlib
import inspect
import json
import multiprocessing
import time
from collections.abc import Iterator, Mapping
from pathlib import Path
from unittest import mock

import numpy as np

import keymotion.motion
from keymotion import merging, movement, occurrences, pipeline, variants
from keymotion.experiment import run_experiment
from keymotion.io import VOCABULARY_FILES, read_person
from keymotion.pipeline import method_settings
from keymotion.reactions import ContingencyRule
from keymotion.tutor import VOCABULARIES, SimulatedTutor

# "held-out", "fourth", "fifth" and "sixth" were each written after a change to the method
# (joining and trimming, aligned occurrences, exemplars, the cut's rest bounded) and
# evaluated once as they were.

CONTINGENCY = dict(rule=ContingencyRule(), n_baseline=20)
# keymotion's filter: the contingency rule against 20 idle windows per round, and the
# keywords it keeps demonstrated again with new idle windows (a confirmation round); kept
# only if kept twice.
CONFIRMED = dict(**CONTINGENCY, n_confirm=5)
#: keymotion's robot rehearses each key motion twice before showing it and corrects its
#: command by 1.5 times what its execution missed (iterative learning control, ``practice``).
PRACTICE = dict(practice=2, practice_gain=1.5)
#: The interaction as ``keymotion demo`` runs it: the confirmed filter, the practised robot.
LOOP = dict(**CONFIRMED, **PRACTICE)
# keymotion's learner as ``keymotion demo`` runs it on the tutor's hand positions.
DEMO = method_settings("keymotion-positions")
#: The method before 2026-12-25 (sixth session), when every occurrence was also aligned to
#: its key motion's trajectory (``align``): the row after the main row, and the base of the
#: three rows that undo the change before it (the averaged exemplar and the gain of 1.5).
ALIGNED = {**DEMO, "align": True}
#: The method before 2026-12-25 (fifth session), when the robot performed the recorded
#: medoid of a key motion's occurrences, not their average, and practised with gain 1. The
#: rows below those change one thing each from it: they were measured with it and still
#: run it, so that each reproduces as it was.
BEFORE = {**ALIGNED, "average_exemplar": False}
PRACTICE_BEFORE = dict(practice=2)
LOOP_BEFORE = dict(**CONFIRMED, **PRACTICE_BEFORE)
#: Without bouts there are no whole movements to compare, so no shape merge either.
NO_BOUTS = dict(bouts=False, merge_shapes=False)
#: Rows of the method before a change that is a module constant, not a learner setting:
#: their key -> (module, constant), patched while the row runs.
CONSTANTS = {
    "still_hysteresis": (movement, "STILL_HYSTERESIS"),
    "centred_exemplar": (keymotion.motion, "CENTRED_EXEMPLAR"),
    "average_statistic": (keymotion.motion, "AVERAGE_STATISTIC"),
    "sized_average": (keymotion.motion, "SIZED_AVERAGE"),
    "rest_floor_at_window": (pipeline, "REST_FLOOR_AT_WINDOW"),
    "merge_same_movements": (pipeline, "MERGE_SAME_MOVEMENTS"),
    "chained_variants": (variants, "CHAINED_VARIANTS"),
    "bout_rest_chosen": (pipeline, "BOUT_REST_CHOSEN"),
    "rest_within_se": (pipeline, "REST_WITHIN_SE"),
    "rest_letters_alike": (pipeline, "REST_LETTERS_ALIKE"),
    "spread_over_all": (merging, "SPREAD_OVER_ALL"),
    "trim_rest_at_floor": (occurrences, "TRIM_REST_AT_FLOOR"),
    "rest_from_stills": (pipeline, "REST_FROM_STILLS"),
    "cut_within_gap": (pipeline, "CUT_WITHIN_GAP"),
    "moving_keywords": (pipeline, "MOVING_KEYWORDS"),
}
SETTINGS: dict[str, dict] = {
    "paper": dict(n_states=10, n_iter=5),
    "paper, 50 EM iterations": dict(n_states=10, n_iter=50),
    "paper, 5 restarts": dict(n_states=10, n_iter=5, n_init=5),
    "5 states, 30 it., 3 restarts": dict(n_states=5, n_iter=30, n_init=3),
    "6 states, 50 iterations": dict(n_states=6, n_iter=50),
    "15 states, 50 iterations": dict(n_states=15, n_iter=50),
    "paper, F_max 0.8, score_min -1": dict(n_states=10, n_iter=5, fmax=0.8, score_min=-1.0),
    "10 states, 50 it., F_max 0.8, score_min -1": dict(
        n_states=10, n_iter=50, fmax=0.8, score_min=-1.0
    ),
    "learned Z, 50 iterations": dict(n_states=10, n_iter=50, fit_transitions=True),
    "Viterbi, min. run 3 frames, 30 it.": dict(
        n_states=10, n_iter=30, decode="viterbi", min_duration=3
    ),
    "paper + contingency filter": dict(n_states=10, n_iter=5, **CONTINGENCY),
    "6 states, 50 it., F_max 0.8, score_min -1 + contingency": dict(
        n_states=6, n_iter=50, fmax=0.8, score_min=-1.0, **CONTINGENCY
    ),
    # keymotion's method as ``keymotion demo`` runs it: METHODS["keymotion-positions"]
    # (occurrences trimmed to the movement, repeats without a rest joined, spelling variants
    # grouped, motions learned from what is performed in one go, no prior on Z, occurrences
    # extended to their whole movement, each key motion performed as the DTW average of
    # its occurrences, a noise floor under the states), the contingency filter with a
    # confirmation round, and the robot practising each key motion with gain 1.5 (LOOP). The
    # row after it is the method before 2026-12-25 (sixth session), with aligned occurrences;
    # the three rows after that undo the change of 2026-12-25 (fifth session) and each half of it;
    # the rows below those change one thing each from the method before it (BEFORE,
    # LOOP_BEFORE). "+ contingency" in them is the confirmed filter too (not in the two rows
    # about the filter's rule, which have one round), and their robot practises.
    "keymotion (learned Z, 50 it., 3 restarts, MDL gain, trim, join, variants, joined "
    "motions) + contingency, confirmed": dict(**DEMO, **LOOP),
    "keymotion, occurrences aligned to each key motion's trajectory (align=True: the method "
    "before 2026-12-25, sixth session) + contingency": dict(**ALIGNED, **LOOP),
    "keymotion, the recorded medoid performed and practised with gain 1 (average_exemplar="
    "False, practice_gain=1: the method before 2026-12-25, fifth session) + contingency": dict(
        **BEFORE, **LOOP_BEFORE
    ),
    "keymotion, the recorded medoid performed, not the average (average_exemplar=False, the "
    "method before) + contingency": dict(**BEFORE, **LOOP),
    "keymotion, practised with learning gain 1 (practice_gain=1, the method before) + "
    "contingency": dict(**ALIGNED, **{**LOOP, "practice_gain": 1.0}),
    "keymotion, occurrences as the letters give them (no alignment, align=False, the method "
    "before) + contingency": dict(**{**BEFORE, "align": False}, **LOOP_BEFORE),
    "keymotion, the robot performs each keyword's AR rollout (perform='rollout', the method "
    "before) + contingency": dict(
        **{**BEFORE, "perform": "rollout", "verify_shape": None, "split_shapes": None},
        **LOOP_BEFORE,
    ),
    "keymotion, responses counted only where recognised (ContingencyRule(inside=False), the "
    "filter before) + contingency": dict(
        **BEFORE, **{**LOOP_BEFORE, "rule": ContingencyRule(inside=False)}
    ),
    "keymotion, a rest ended by any frame above the still threshold (no hysteresis, the "
    "method before) + contingency": dict(**BEFORE, **LOOP_BEFORE, still_hysteresis=1.0),
    "keymotion, the exemplar is the medoid of the occurrences as recorded, not of their "
    "shapes (the method before) + contingency": dict(
        **BEFORE, **LOOP_BEFORE, centred_exemplar=False
    ),
    "keymotion, occurrences not extended to their movement, spellings grouped by chains "
    "(bouts=False, chained variants: the method before) + contingency": dict(
        **{**BEFORE, **NO_BOUTS}, **LOOP_BEFORE, chained_variants=True
    ),
    "keymotion, every keyword its own key motion (no merging of keywords of the same "
    "movements, the method before) + contingency": dict(
        **BEFORE, **LOOP_BEFORE, merge_same_movements=False
    ),
    "keymotion, spellings grouped by chains of links (chained variants, the method before) "
    "+ contingency": dict(**BEFORE, **LOOP_BEFORE, chained_variants=True),
    "keymotion, bouts end at rests as long as the cut's (no rest of their own, the method "
    "before) + contingency": dict(**BEFORE, **LOOP_BEFORE, bout_rest_chosen=False),
    "keymotion, key motions of one shape kept apart (merge_shapes=False, the method before) "
    "+ contingency": dict(**{**BEFORE, "merge_shapes": False}, **LOOP_BEFORE),
    "keymotion, occurrences read from the letters alone, in training and in reactions "
    "(verify_shape=None, the method before) + contingency": dict(
        **{**BEFORE, "verify_shape": None}, **LOOP_BEFORE
    ),
    "keymotion, the shape merge's and the training check's spread over the first eight "
    "occurrences (SPREAD_OVER_ALL=False, the method before) + contingency": dict(
        **BEFORE, **LOOP_BEFORE, spread_over_all=False
    ),
    "keymotion, rest letters trimmed at 5 % of the peak whatever the sensor's noise "
    "(TRIM_REST_AT_FLOOR=False, the method before) + contingency": dict(
        **BEFORE, **LOOP_BEFORE, trim_rest_at_floor=False
    ),
    "keymotion, bouts' rest from the cut's up, shorter than the gap between pauses and rests "
    "(REST_FROM_STILLS=False, the method before) + contingency": dict(
        **BEFORE, **LOOP_BEFORE, rest_from_stills=False
    ),
    "keymotion, the cut's rest longer than the gap between pauses and rests if its lengths say "
    "so (CUT_WITHIN_GAP=False, the method before) + contingency": dict(
        **BEFORE, **LOOP_BEFORE, cut_within_gap=False
    ),
    "keymotion, a keyword of rest letters alone a key motion too (MOVING_KEYWORDS=False, the "
    "method before) + contingency": dict(**BEFORE, **LOOP_BEFORE, moving_keywords=False),
    "keymotion + the shortest rest within one standard error of the best (REST_WITHIN_SE, not a "
    "default) + contingency": dict(**BEFORE, **LOOP_BEFORE, rest_within_se=True),
    "keymotion + spellings that differ only in rest letters one key motion (REST_LETTERS_ALIKE, "
    "not a default) + contingency": dict(**BEFORE, **LOOP_BEFORE, rest_letters_alike=True),
    "keymotion, key motions of two shapes kept one (split_shapes=None, the method before) + "
    "contingency": dict(**{**BEFORE, "split_shapes": None}, **LOOP_BEFORE),
    "keymotion, no noise floor under the SARM's states (noise_floor=None, the method before) + "
    "contingency": dict(**{**BEFORE, "noise_floor": None}, **LOOP_BEFORE),
    "keymotion, the robot performs each key motion as it is, without practice (practice=0, the "
    "method before) + contingency": dict(**BEFORE, **CONFIRMED),
    "keymotion, neither the noise floor nor practice (the method before 2026-12-25) + "
    "contingency": dict(**{**BEFORE, "noise_floor": None}, **CONFIRMED),
    "keymotion, 10 idle windows per round (n_baseline=10, the method before) + contingency": dict(
        **BEFORE, **{**LOOP_BEFORE, "n_baseline": 10}
    ),
    "keymotion, a rest chosen from 2 frames up, not from the speed's window (the method "
    "before) + contingency": dict(**BEFORE, **LOOP_BEFORE, rest_floor_at_window=False),
    "keymotion, repeats joined only where they touch (split_rest=0, the method before the "
    "rest was chosen) + contingency": dict(
        **{**BEFORE, "split_rest": 0, **NO_BOUTS}, **LOOP_BEFORE
    ),
    "keymotion, one round of demonstrations (no confirmation) + contingency": dict(
        **BEFORE, **CONTINGENCY, **PRACTICE_BEFORE
    ),
    "keymotion, motions of the keywords themselves (no joined motions) + contingency": dict(
        **{**BEFORE, "joined_motions": False}, **LOOP_BEFORE
    ),
    "keymotion, repeats joined across pauses of up to 5 frames (0.2 s, join_gap=5) + "
    "contingency": dict(
        **{**BEFORE, "join_gap": 5, "split_rest": 0, **NO_BOUTS},
        **LOOP_BEFORE,
    ),
    "keymotion, repeats joined across pauses of up to 10 frames (0.4 s, join_gap=10) + "
    "contingency": dict(
        **{**BEFORE, "join_gap": 10, "split_rest": 0, **NO_BOUTS},
        **LOOP_BEFORE,
    ),
    "keymotion, stills under 12 frames joined across, from 12 frames cut at (0.48 s, "
    "join_gap=11, split_rest=12) + contingency": dict(
        **{**BEFORE, "join_gap": 11, "split_rest": 12}, **LOOP_BEFORE
    ),
    "keymotion, no variant groups + contingency": dict(
        **{**BEFORE, "group_variants": False}, **LOOP_BEFORE
    ),
    "keymotion, trim, no join + contingency": dict(
        **{**BEFORE, "join_repeats": False, "joined_motions": False}, **LOOP_BEFORE
    ),
    "keymotion, no trim + contingency": dict(
        **{
            **BEFORE,
            "trim": None,
            "noise_floor": None,  # measured from what the trim calls still
            "join_repeats": False,
            "joined_motions": False,
            **NO_BOUTS,
        },
        **LOOP_BEFORE,
    ),
    "keymotion, contingency against idle and the other actions": dict(
        **BEFORE, rule=ContingencyRule(against="idle+others"), n_baseline=10, **PRACTICE_BEFORE
    ),  # one round: a confirmation round's "others" would be the few screened keywords
    "keymotion, paper filter (R3)": dict(**BEFORE, **PRACTICE_BEFORE),
    "keymotion, MDL topical + contingency": dict(
        **{**BEFORE, "chunker": {"criterion": "topical"}}, **LOOP_BEFORE
    ),
    "keymotion, 8 states + contingency": dict(**{**BEFORE, "n_states": 8}, **LOOP_BEFORE),
    "keymotion, 12 states + contingency": dict(**{**BEFORE, "n_states": 12}, **LOOP_BEFORE),
    "keymotion, 6 restarts (n_init=6) + contingency": dict(
        **{**BEFORE, "n_init": 6}, **LOOP_BEFORE
    ),
    "keymotion, second-order AR (order=2) + contingency": dict(
        **{**BEFORE, "order": 2}, **LOOP_BEFORE
    ),
    "keymotion, sticky prior on Z (transition_weight 0.5, as METHODS keymotion)": dict(
        **{**BEFORE, "transition_weight": 0.5}, **LOOP_BEFORE
    ),
    "keymotion, random init (SPEC 2.7) + contingency": dict(
        **{**BEFORE, "init": "random"}, **LOOP_BEFORE
    ),
    "keymotion, words shifted along the cycles they repeat in (chunker shift) + contingency": dict(
        **{**BEFORE, "chunker": {"criterion": "gain", "phrases": False, "shift": True}},
        **LOOP_BEFORE,
    ),
    "keymotion, phrases (second MDL search, as METHODS keymotion) + contingency": dict(
        **{**BEFORE, "chunker": {"criterion": "gain", "phrases": True}}, **LOOP_BEFORE
    ),
    "keymotion, annealed EM (anneal=0.1) + contingency": dict(
        **{**BEFORE, "anneal": 0.1}, **LOOP_BEFORE
    ),
    "keymotion + the SARM on positions relative to the rest posture (rest_anchor=25, 1 s; not a "
    "default) + contingency": dict(**{**BEFORE, "rest_anchor": 25}, **LOOP_BEFORE),
    "keymotion + the exemplar averaged over the occurrences: mean, not scaled to the medoid "
    "(average_exemplar=True, AVERAGE_STATISTIC='mean', SIZED_AVERAGE=False: as first "
    "measured) + contingency": dict(
        **{**BEFORE, "average_exemplar": True},
        **LOOP_BEFORE,
        average_statistic="mean",
        sized_average=False,
    ),
    "keymotion + the exemplar averaged over the occurrences: per-frame median, scaled to the "
    "medoid (average_exemplar=True, AVERAGE_STATISTIC='median') + contingency": dict(
        **{**BEFORE, "average_exemplar": True}, **LOOP_BEFORE, average_statistic="median"
    ),
    "keymotion + both: positions relative to the rest posture and the exemplar averaged "
    "(rest_anchor=25, average_exemplar=True; not a default) + contingency": dict(
        **{**BEFORE, "rest_anchor": 25, "average_exemplar": True}, **LOOP_BEFORE
    ),
}


def run(
    name: str, kwargs: dict, seeds: list[int], vocabulary: str, person: dict | None = None
) -> dict:
    rows = []
    kwargs = dict(kwargs)
    # not learner settings: module constants, for the rows of the method before them
    constants = {k: kwargs.pop(k) for k in list(kwargs) if k in CONSTANTS}
    for seed in seeds:
        tutor = simulated_person(vocabulary, person)
        t0 = time.perf_counter()
        with contextlib.ExitStack() as stack:
            for key, value in constants.items():
                stack.enter_context(mock.patch.object(*CONSTANTS[key], value))
            res = run_experiment(seed=seed, tutor=tutor, **kwargs)
        rows.append(
            dict(
                seed=seed,
                n_keywords=len(res.learner.keywords_),
                n_meaningful=len(res.meaningful),
                n_kept=len(res.interaction.kept),
                motif_f1=res.motif.f1,
                exact=res.kept_exactly_meaningful,
                all_motions_kept=set(res.motions_kept) == set(tutor.vocabulary.meaningful_names),
                seconds=time.perf_counter() - t0,
                **({"rest": int(res.learner.split_rest_)} if kwargs.get("split_rest") else {}),
            )
        )
    shown = {k: (type(v).__name__ if k == "rule" else v) for k, v in kwargs.items()} | constants
    return dict(setting=name, kwargs=shown, vocabulary=vocabulary, runs=rows)


def simulated_person(vocabulary: str, person: dict | None = None) -> SimulatedTutor:
    """The tutor of a built-in vocabulary, or of a file of gestures, with ``person``'s options."""
    if vocabulary in VOCABULARIES:
        return SimulatedTutor(vocabulary=VOCABULARIES[vocabulary](), **(person or {}))
    return read_person(vocabulary, **(person or {}))


def vocabulary_option(value: str) -> str:
    """``--vocabulary``: a built-in vocabulary's name, or a file of gestures (TOML, JSON, YAML)."""
    if value in VOCABULARIES or (
        Path(value).suffix.lower() in VOCABULARY_FILES and Path(value).is_file()
    ):
        return value
    raise argparse.ArgumentTypeError(
        f"{value!r} is neither a vocabulary ({', '.join(VOCABULARIES)}) nor a file of gestures "
        f"({', '.join(VOCABULARY_FILES)})"
    )


def _single_threaded() -> None:
    """A worker process's numba kernels run on one thread: the processes share the cores."""
    import numba

    numba.set_num_threads(1)


def _one_seed(task: tuple[str, dict, int, str, dict | None]) -> dict:
    name, kwargs, seed, vocabulary, person = task
    return run(name, kwargs, [seed], vocabulary, person)


def run_all(
    names: list[str],
    seeds: list[int],
    vocabulary: str,
    person: dict | None,
    jobs: int = 1,
    settings: Mapping[str, dict] = SETTINGS,
) -> Iterator[dict]:
    """:func:`run` of every setting, yielded in order as each finishes.

    ``names`` are keys of ``settings`` (default :data:`SETTINGS`, the tables' rows).
    With ``jobs > 1`` the runs (one per setting and seed) go to that many processes.
    Every run draws only from its own seed, so the results are the same for any
    ``jobs``; only the ``seconds`` they report depend on how busy the machine is.
    """
    if jobs == 1:
        for name in names:
            yield run(name, settings[name], seeds, vocabulary, person)
        return
    tasks = [(name, settings[name], seed, vocabulary, person) for name in names for seed in seeds]
    # spawned, not forked: numba's OpenMP threads do not survive a fork
    spawn = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(
        jobs, mp_context=spawn, initializer=_single_threaded
    ) as pool:
        done = pool.map(_one_seed, tasks)
        for _ in names:
            parts = [next(done) for _ in seeds]
            yield {**parts[0], "runs": [r for part in parts for r in part["runs"]]}


def summarise(result: dict) -> str:
    runs = result["runs"]

    def ms(key: str, fmt: str = ".2f") -> str:
        v = np.array([r[key] for r in runs], dtype=float)
        return f"{v.mean():{fmt}} ± {v.std(ddof=1) if len(v) > 1 else 0:{fmt}}"

    def count(key: str) -> str:
        return f"{sum(r[key] for r in runs)}/{len(runs)}"

    return (
        f"| {result['setting']} | {ms('n_keywords', '.1f')} | {ms('n_meaningful', '.1f')} | "
        f"{ms('n_kept', '.1f')} | {ms('motif_f1')} | {count('exact')} | "
        f"{count('all_motions_kept')} | {ms('seconds', '.1f')} |"
    )


HEADER = (
    "| setting | keywords | meaningful | kept | motif-set F1 | kept = meaningful "
    "| both motions kept | s / run |\n|---|---|---|---|---|---|---|---|"
)


def add_person_options(parser: argparse.ArgumentParser) -> None:
    """``--dwell-s``, ``--rest-s``, ``--noise-mm``: a person who pauses and rests otherwise,
    seen through a noisier sensor."""
    person_defaults = inspect.signature(SimulatedTutor).parameters
    parser.add_argument(
        "--noise-mm",
        type=float,
        help="white sensor noise on the hand's position, in mm "
        f"(default {person_defaults['noise_mm'].default:g})",
    )
    for name, what in (("dwell_s", "pauses at via points"), ("rest_s", "rests between gestures")):
        low, high = person_defaults[name].default
        parser.add_argument(
            f"--{name.replace('_', '-')}",
            type=float,
            nargs=2,
            metavar=("MIN", "MAX"),
            help=f"the simulated person's {what}, in seconds (default {low:g} {high:g})",
        )


def person_options(args: argparse.Namespace) -> dict:
    """The SimulatedTutor arguments given by :func:`add_person_options` (empty: the default)."""
    out: dict = {k: tuple(v) for k, v in (("dwell_s", args.dwell_s), ("rest_s", args.rest_s)) if v}
    if args.noise_mm is not None:
        out["noise_mm"] = args.noise_mm
    return out


def study_options(
    description: str, figure: str, argv: list[str] | None
) -> tuple[range, list[str], dict, Path | None]:
    """The options of the studies over seeds and vocabularies (bench_align.py, bench_perform.py).

    ``--seeds``, ``--first-seed``, ``--vocabulary`` (repeatable; default all),
    the person's options and ``--figure PATH`` (``figure`` says what it draws,
    always of the held-out vocabulary). Returns the seeds, the vocabularies,
    the person's options and the figure's path (None without ``--figure``).
    """
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--seeds", type=int, default=20, help="number of seeds")
    parser.add_argument("--first-seed", type=int, default=0, help="seeds first .. first + N - 1")
    parser.add_argument("--vocabulary", choices=list(VOCABULARIES), action="append")
    parser.add_argument("--figure", type=Path, help=f"also draw {figure} here")
    add_person_options(parser)
    args = parser.parse_args(argv)
    vocabularies = args.vocabulary or list(VOCABULARIES)
    if args.figure is not None and "held-out" not in vocabularies:
        parser.error(f"--figure draws {figure}; include the held-out vocabulary")
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    return seeds, vocabularies, person_options(args), args.figure


def save_figure(fig, out: Path) -> None:
    """Write a study's figure (100 dpi, the folder made if needed) and say so."""
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100)
    print(f"wrote {out}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="number of seeds")
    parser.add_argument("--first-seed", type=int, default=0, help="seeds first .. first + N - 1")
    parser.add_argument("--only", nargs="*", help="setting names (default: all)")
    parser.add_argument("--vocabulary", type=vocabulary_option, default="paper")
    parser.add_argument("--out", type=Path, default=Path("docs"))
    add_person_options(parser)
    parser.add_argument(
        "--jobs", type=int, default=1, help="processes to run in (the results are the same)"
    )
    parser.add_argument(
        "--merge",
        action="store_true",
        help="replace only the settings run in --out's existing JSON, keep the others",
    )
    args = parser.parse_args(argv)
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    names = args.only or list(SETTINGS)
    person = person_options(args)
    if person and args.out == Path("docs"):
        parser.error(
            "--dwell-s/--rest-s/--noise-mm: give --out, the committed tables use the default person"
        )
    if args.jobs < 1:
        parser.error(f"--jobs must be 1 or more, got {args.jobs}")
    unknown = [name for name in names if name not in SETTINGS]
    if unknown:
        parser.error(f"--only: no setting {unknown[0]!r}; the settings are bench_demo.SETTINGS")
    results = []
    print(HEADER)
    for result in run_all(names, seeds, args.vocabulary, person, args.jobs):
        results.append(result)
        print(summarise(result), flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    stem = f"demo_{Path(args.vocabulary).stem}"
    if args.merge and (args.out / f"{stem}.json").exists():
        new = {r["setting"]: r for r in results}
        old = json.loads((args.out / f"{stem}.json").read_text())
        if any([x["seed"] for x in r["runs"]] != seeds for r in old):
            parser.error(f"--merge: {stem}.json holds runs over other seeds than {seeds}")
        kept = [new.pop(r["setting"], r) for r in old]
        results = [r for r in kept + list(new.values()) if r["setting"] in SETTINGS]
        results.sort(key=lambda r: list(SETTINGS).index(r["setting"]))
    (args.out / f"{stem}.json").write_text(json.dumps(results, indent=1) + "\n")
    table = "\n".join([HEADER] + [summarise(r) for r in results])
    (args.out / f"{stem}.md").write_text(table + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
