"""Rules for the rests (``split_rest="auto"``, rest letters) compared on four simulated persons.

    python benchmarks/bench_rest_rules.py --jobs 2                   # seeds 0-19, all rules
    python benchmarks/bench_rest_rules.py --person slower --only default se --seeds 5

For every person, vocabulary and seed: record the simulated tutor's 21
sessions, fit ``METHODS["keymotion-positions"]`` (fitting only: no
interaction, so no filter) with each rule in place of the learner's own, and
score the key motions' occurrences as motif sets (F1, as ``bench_demo.py``'s
main row does). The rules, each patched into :mod:`keymotion.pipeline` while
its fit runs:

- ``default``: the learner as it is: the cut's rest where the occurrences'
  lengths are most alike (``choose_rest``), the bouts' rest where the bouts'
  are, from the cut's up (``choose_bout_rest``);
- ``se``: the cut's rest by the one-standard-error rule (``REST_WITHIN_SE``);
- ``se, longest bouts``: that, and the bouts' rest the *longest* candidate
  within one standard error of the bouts' best, before the search's stop;
- ``mad``: every spread (cut and bouts) a robust one, 1.4826 times the median
  absolute deviation of the log lengths (the sd for two lengths), in place of
  their sd;
- ``mad, cut only``: the same for the cut's curve alone;
- ``persistent bouts``: the bouts' rest at the start of the range of rests,
  longest in log frames, over which the number of bouts stays the same (the
  segmentation that persists longest over scale, after Witkin 1983's
  scale-space filtering);
- ``se, persistent bouts``: that with the cut's one-standard-error rule;
- ``rest letters alike``: not a rule for the rests but for the letters of
  rest: keyword groups whose spellings differ only in which rest letter they
  hold are one key motion (``REST_LETTERS_ALIKE``);
- ``se, rest letters alike``: both ``REST_WITHIN_SE`` and ``REST_LETTERS_ALIKE``.

Persons: ``default`` (pauses 0.1-0.4 s, rests 0.5-2.5 s, 1 mm of noise),
``slower`` (pauses 0.2-0.8 s, rests 1-4 s), ``quicker`` (0.05-0.2 s,
0.3-1.5 s) and ``noisy`` (5 mm of sensor noise). Prints one Markdown row per
person and rule: motif-set F1 per vocabulary (mean over seeds) and their mean;
then every rule paired against ``default`` on the same runs. docs/demo.md,
"Tried on 2026-12-24, not kept".
"""

from __future__ import annotations

import argparse
import concurrent.futures
import contextlib
import json
import multiprocessing
from collections.abc import Iterable, Sequence
from pathlib import Path
from unittest import mock

import numpy as np

from bench_demo import DEMO, VOCABULARIES, _single_threaded
from keymotion import pipeline, rests
from keymotion.evaluation import motif_set_score
from keymotion.experiment import true_spans
from keymotion.pipeline import KeyMotionLearner
from keymotion.tutor import SimulatedTutor

PERSONS: dict[str, dict] = {
    "default": {},
    "slower": dict(dwell_s=(0.2, 0.8), rest_s=(1.0, 4.0)),
    "quicker": dict(dwell_s=(0.05, 0.2), rest_s=(0.3, 1.5)),
    "noisy": dict(noise_mm=5.0),
}
_CHOOSE_BOUT_REST = rests.choose_bout_rest
_LOG_SPREAD_SE = rests._log_spread_se
_LOG_SPREAD = rests._log_spread


def longest_within(curve: np.ndarray, se: float) -> int:
    """The longest rest of a bouts' curve whose spread is within ``se`` of the best."""
    best = float(np.nanmin(curve[:, 1]))
    return int(curve[np.flatnonzero(curve[:, 1] <= best + se)[-1], 0])


def most_persistent(curve: np.ndarray) -> int | None:
    """The rest that starts the longest-lived (in log rest) run of one bout count.

    ``curve`` is a ``choose_bout_rest`` curve (it ends at the search's stop, so no
    row has more bouts than the one before): rests in increasing order, counts
    in its third column. The last run, which no larger rest ends, does not
    count. None with fewer than two runs.
    """
    rest, count = curve[:, 0], curve[:, 2]
    starts = np.flatnonzero(np.r_[True, count[1:] != count[:-1]])
    if starts.size < 2:
        return None
    life = np.log(rest[starts[1:]] / rest[starts[:-1]])
    return int(rest[starts[int(np.argmax(life))]])


def _bouts_longest_within(occurrences, speeds, trim, shortest):
    rest, curve = _CHOOSE_BOUT_REST(occurrences, speeds, trim, shortest)
    if not curve.size or not np.isfinite(curve[:, 1]).any():
        return rest, curve
    best = int(curve[int(np.nanargmin(curve[:, 1])), 0])
    bouts = occurrences.bout_occurrences(occurrences, speeds, trim, best)
    _, se = _LOG_SPREAD_SE([o.n_frames for o in occ] for occ in bouts.values())
    return longest_within(curve, se), curve


def _bouts_persistent(occurrences, speeds, trim, shortest):
    rest, curve = _CHOOSE_BOUT_REST(occurrences, speeds, trim, shortest)
    chosen = most_persistent(curve) if len(curve) else None
    return (rest if chosen is None else chosen), curve


def robust_spread_se(lengths: Iterable[Sequence[int]]) -> tuple[float, float]:
    """``_log_spread_se`` with each keyword's sd replaced by 1.4826 x the MAD (sd for two).

    The standard error is the sd's scaled by the MAD's asymptotic efficiency
    against the sd for normal data (1 / 0.37 in variance).
    """
    logs = [np.log(np.asarray(n, dtype=np.float64)) for n in lengths if len(n) >= 2]
    if not logs:
        return float("nan"), float("nan")
    scale = np.array(
        [1.4826 * np.median(np.abs(x - np.median(x))) if x.size >= 3 else x.std() for x in logs]
    )
    sizes = np.array([x.size for x in logs], dtype=np.float64)
    se = float(np.sqrt(np.sum(scale**2 / 0.37 / (2.0 * (sizes - 1.0))))) / len(logs)
    return float(scale.mean()), se


def _sd_spread(lengths: Iterable[Sequence[int]]) -> float:
    return _LOG_SPREAD_SE(lengths)[0]


#: rule -> the patches of :mod:`keymotion.pipeline` (attribute -> value) while it fits.
RULES: dict[str, dict[str, object]] = {
    "default": {},
    "se": {"REST_WITHIN_SE": True},
    "se, longest bouts": {"REST_WITHIN_SE": True, "choose_bout_rest": _bouts_longest_within},
    "mad": {"_log_spread_se": robust_spread_se},
    "mad, cut only": {"_log_spread_se": robust_spread_se, "_log_spread": _sd_spread},
    "persistent bouts": {"choose_bout_rest": _bouts_persistent},
    "se, persistent bouts": {"REST_WITHIN_SE": True, "choose_bout_rest": _bouts_persistent},
    "rest letters alike": {"REST_LETTERS_ALIKE": True},
    "se, rest letters alike": {"REST_WITHIN_SE": True, "REST_LETTERS_ALIKE": True},
}


def run_one(task: tuple[str, str, str, int]) -> dict:
    """Motif-set F1 and the chosen rests of one (rule, person, vocabulary, seed)."""
    rule, person, vocabulary, seed = task
    tutor = SimulatedTutor(vocabulary=VOCABULARIES[vocabulary](), **PERSONS[person])
    recordings = tutor.record_sessions(np.random.default_rng(seed), n_per_topic=7, duration_s=20.0)
    with contextlib.ExitStack() as stack:
        for name, value in RULES[rule].items():
            stack.enter_context(mock.patch.object(pipeline, name, value))
        learner = KeyMotionLearner(**{**DEMO, "random_state": seed})
        learner.fit([r.X for r in recordings])
    predicted = {
        k: [(o.session, o.start, o.stop) for o in occ] for k, occ in learner.occurrences_.items()
    }
    f1 = motif_set_score(predicted, true_spans(recordings, tutor)).f1
    return dict(
        rule=rule, person=person, vocabulary=vocabulary, seed=seed, motif_f1=f1,
        rest=int(learner.split_rest_), bout_rest=int(learner.bout_rest_),
    )  # fmt: skip


def run_all(tasks: list[tuple[str, str, str, int]], jobs: int) -> list[dict]:
    """:func:`run_one` of every task, in ``jobs`` spawned processes (the same results)."""
    if jobs == 1:
        return [run_one(t) for t in tasks]
    spawn = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(
        jobs, mp_context=spawn, initializer=_single_threaded
    ) as pool:
        return list(pool.map(run_one, tasks, chunksize=2))


def table(results: list[dict], vocabularies: Sequence[str]) -> str:
    """One Markdown row per person and rule: mean F1 per vocabulary and over them."""
    lines = [
        "| person | rule | " + " | ".join(vocabularies) + " | mean |",
        "|---|---|" + "---|" * (len(vocabularies) + 1),
    ]
    people = list(dict.fromkeys(r["person"] for r in results))
    rules = list(dict.fromkeys(r["rule"] for r in results))
    for person in people:
        for rule in rules:
            means = [
                float(np.mean([r["motif_f1"] for r in results
                               if (r["person"], r["rule"], r["vocabulary"]) == (person, rule, v)]))
                for v in vocabularies
            ]  # fmt: skip
            cells = " | ".join(f"{m:.3f}" for m in means)
            lines.append(f"| {person} | {rule} | {cells} | {np.mean(means):.3f} |")
    return "\n".join(lines)


def paired(results: list[dict]) -> str:
    """Every rule's F1 against ``default``'s on the same runs, per person and over all.

    Mean difference ± its standard error, and the runs more than 0.005 higher / lower.
    """
    base = {
        (r["person"], r["vocabulary"], r["seed"]): r["motif_f1"]
        for r in results
        if r["rule"] == "default"
    }
    people = list(dict.fromkeys(r["person"] for r in results))
    rules = [r for r in dict.fromkeys(x["rule"] for x in results) if r != "default"]

    def cell(d: np.ndarray) -> str:
        se = d.std(ddof=1) / np.sqrt(d.size) if d.size > 1 else 0.0
        return f"{d.mean():+.3f} ± {se:.3f} ({int((d > 0.005).sum())} / {int((d < -0.005).sum())})"

    lines = [
        "| rule | " + " | ".join(people) + " | all |",
        "|---|" + "---|" * (len(people) + 1),
    ]
    for rule in rules:
        diffs = {p: [] for p in people}
        for r in results:
            key = (r["person"], r["vocabulary"], r["seed"])
            if r["rule"] == rule and key in base:
                diffs[r["person"]].append(r["motif_f1"] - base[key])
        cells = [cell(np.array(diffs[p])) for p in people]
        lines.append(
            f"| {rule} | " + " | ".join(cells) + f" | {cell(np.array(sum(diffs.values(), [])))} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20, help="number of seeds")
    parser.add_argument("--first-seed", type=int, default=0, help="seeds first .. first + N - 1")
    parser.add_argument("--person", choices=list(PERSONS), action="append")
    parser.add_argument("--vocabulary", choices=list(VOCABULARIES), action="append")
    parser.add_argument("--only", nargs="+", metavar="RULE", help="rules (default: all)")
    parser.add_argument("--jobs", type=int, default=1, help="processes to run in")
    parser.add_argument("--out", type=Path, help="also write every run to this JSON file")
    args = parser.parse_args(argv)
    rules = args.only or list(RULES)
    unknown = [r for r in rules if r not in RULES]
    if unknown:
        parser.error(f"--only: no rule {unknown[0]!r}; the rules are {', '.join(RULES)}")
    if args.jobs < 1 or args.seeds < 1:
        parser.error(f"--jobs and --seeds must be 1 or more, got {args.jobs} and {args.seeds}")
    people = args.person or list(PERSONS)
    vocabularies = args.vocabulary or list(VOCABULARIES)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    tasks = [(r, p, v, s) for r in rules for p in people for v in vocabularies for s in seeds]
    results = run_all(tasks, args.jobs)
    if args.out is not None:
        args.out.write_text(json.dumps(results, indent=1) + "\n")
    print(table(results, vocabularies))
    if "default" in rules and len(rules) > 1:
        print()
        print(paired(results))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
