"""Which keywords are spellings of one motion? Grouping rules compared (issue 6, item 1).

    python benchmarks/bench_variants.py                          # seeds 0-19, every vocabulary
    python benchmarks/bench_variants.py --first-seed 100 --seeds 40
    python benchmarks/bench_variants.py --vocabulary held-out --seeds 3

For every vocabulary and seed: record the simulated tutor's 21 sessions, fit
``METHODS["keymotion-positions"]`` without grouping (and without its cut at
rests, ``split_rest=0``), then score the keyword
occurrences (trimmed to the movement) as motif sets, grouped by each rule: a
group's occurrences are those of all its keywords, joined where they touch
(as ``join_repeats`` does), and the Hungarian matching picks one group per
planted motion. Rules:

- ``none``: every keyword alone (``group_variants=False``);
- ``one edit or inside``: :func:`keymotion.variants.variant_groups` (through
  ``keyword_variants``), what ``group_variants=True`` does: chains of pairs
  among keywords of three or more letters that are one edit apart, or of which
  the shorter, of four or more letters, lies inside the longer;
- ``one edit, 3+ letters``: the same without ``inside`` (``group_variants``
  until 2026-12-17);
- ``one edit or inside, 3+ letters``: ``inside`` for three-letter keywords too;
- ``one edit``: the same chains, two-letter keywords included;
- ``one edit to the most frequent``: a keyword joins the most frequent
  spelling one edit from it (no chains), three or more letters;
- ``two edits``: chains of pairs at Levenshtein distance <= 2;
- ``40 % of the length``: chains of pairs at distance <= 0.4 x the longer;
- ``oracle``: each keyword to the planted motion most of its occurrences lie
  in (an upper bound that knows the truth).

Prints motif-set F1, mean over seeds, one row per rule and a column per
vocabulary.
"""

from __future__ import annotations

import argparse
import itertools
from collections.abc import Callable

import numpy as np

from bench_demo import VOCABULARIES  # sibling scripts: Python puts this folder on sys.path
from diagnose_letters import levenshtein
from keymotion.evaluation import Span, motif_set_score
from keymotion.experiment import true_spans
from keymotion.occurrences import Occurrence, training_occurrences
from keymotion.pipeline import KeyMotionLearner, inside, method_settings
from keymotion.tutor import SimulatedTutor
from keymotion.variants import keyword_variants

Keyword = tuple[int, ...]
Groups = list[list[Keyword]]


def chains(keywords: list[Keyword], linked: Callable[[Keyword, Keyword], bool]) -> Groups:
    """Connected components of the graph whose edges are the ``linked`` pairs."""
    root = {k: k for k in keywords}

    def find(k: Keyword) -> Keyword:
        while root[k] != k:
            k = root[k]
        return k

    for a, b in itertools.combinations(keywords, 2):
        if linked(a, b):
            root[find(a)] = find(b)
    groups: dict[Keyword, list[Keyword]] = {}
    for k in keywords:
        groups.setdefault(find(k), []).append(k)
    return list(groups.values())


def to_most_frequent(keywords: list[Keyword], counts: dict[Keyword, int]) -> Groups:
    """Each keyword joins the most frequent spelling one edit from it, else starts a group."""
    groups: dict[Keyword, list[Keyword]] = {}
    for k in sorted(keywords, key=lambda k: (-counts[k], keywords.index(k))):
        heads = [h for h in groups if len(h) >= 3 and len(k) >= 3 and levenshtein(h, k) == 1]
        groups.setdefault(heads[0] if heads else k, []).append(k)
    return list(groups.values())


def oracle(occ: dict[Keyword, list[Occurrence]], truth: dict[str, list[Span]]) -> Groups:
    """Each keyword to the planted motion that holds most of its occurrences (if most)."""
    groups: dict[object, list[Keyword]] = {}
    for k, found in occ.items():
        inside = {
            name: sum(
                any(
                    d == o.session and min(b, o.stop) - max(a, o.start) >= (o.stop - o.start) / 2
                    for d, a, b in spans
                )
                for o in found
            )
            for name, spans in truth.items()
        }
        best = max(inside, key=inside.__getitem__)
        groups.setdefault(best if 2 * inside[best] >= len(found) else k, []).append(k)
    return list(groups.values())


def score(learner: KeyMotionLearner, sessions: list, groups: Groups, truth: dict) -> float:
    """Motif-set F1 of the groups' occurrences, touching ones joined (as the learner does)."""
    variants = {members[0]: tuple(members) for members in groups}
    occ = training_occurrences(
        learner.extraction_, learner.documents_, sessions, learner.trim, learner.trim_window,
        True, variants,
    )  # fmt: skip
    return motif_set_score(
        {g: [(o.session, o.start, o.stop) for o in v] for g, v in occ.items()}, truth
    ).f1


def run_seed(vocabulary: str, seed: int) -> dict[str, float]:
    tutor = SimulatedTutor(vocabulary=VOCABULARIES[vocabulary]())
    recordings = tutor.record_sessions(np.random.default_rng(seed), n_per_topic=7, duration_s=20.0)
    sessions = [r.X for r in recordings]
    # the rules are scored with touching occurrences joined, so the fit cuts nothing at rests
    settings = method_settings("keymotion-positions", group_variants=False, split_rest=0)
    learner = KeyMotionLearner(random_state=seed, **settings).fit(sessions)
    truth = true_spans(recordings, tutor)
    occ = learner.occurrences_
    keywords = list(occ)
    counts = {k: len(learner.extraction_.occurrence_spans(k)) for k in keywords}
    library = keyword_variants(learner.extraction_, True)
    rules: dict[str, Groups] = {
        "none": [[k] for k in keywords],
        "one edit or 4+ letters inside, 3+ letters (group_variants)": [
            list(v) for v in library.values()
        ],
        "one edit, 3+ letters (group_variants until 2026-12-17)": chains(
            keywords, lambda a, b: min(len(a), len(b)) >= 3 and levenshtein(a, b) == 1
        ),
        "one edit or inside, 3+ letters": chains(
            keywords,
            lambda a, b: (
                min(len(a), len(b)) >= 3
                and (levenshtein(a, b) == 1 or inside(a, b) or inside(b, a))
            ),
        ),
        "one edit": chains(keywords, lambda a, b: levenshtein(a, b) == 1),
        "one edit to the most frequent": to_most_frequent(keywords, counts),
        "two edits": chains(keywords, lambda a, b: levenshtein(a, b) <= 2),
        "40 % of the length": chains(
            keywords, lambda a, b: levenshtein(a, b) <= 0.4 * max(len(a), len(b))
        ),
        "oracle (knows the truth)": oracle(occ, truth),
    }
    return {name: score(learner, sessions, groups, truth) for name, groups in rules.items()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20, help="number of seeds")
    parser.add_argument("--first-seed", type=int, default=0, help="seeds first .. first + N - 1")
    parser.add_argument("--vocabulary", choices=list(VOCABULARIES), action="append")
    args = parser.parse_args(argv)
    vocabularies = args.vocabulary or list(VOCABULARIES)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    results = {v: [run_seed(v, s) for s in seeds] for v in vocabularies}
    rules = list(next(iter(results.values()))[0])
    print(f"Motif-set F1, mean ± sd over seeds {seeds.start}-{seeds.stop - 1}\n")
    print("| grouping | " + " | ".join(vocabularies) + " |")
    print("|---|" + "---|" * len(vocabularies))
    for rule in rules:
        cells = []
        for v in vocabularies:
            f = np.array([r[rule] for r in results[v]])
            cells.append(f"{f.mean():.3f} ± {f.std(ddof=1) if f.size > 1 else 0.0:.2f}")
        print(f"| {rule} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
