"""Can a key motion's shapes tell that its movements are two motions? (issue 6)

    python benchmarks/diagnose_mixed.py --vocabulary sixth --seeds 20
    python benchmarks/diagnose_mixed.py --vocabulary fourth --dwell-s 0.2 0.8 --rest-s 1 4

Where two motions share a stroke (the sixth vocabulary's rock cycle is the
ell's middle; the fourth's zigzag keyword is a loop of the figure-eight), one
key motion's occurrences can be both motions. For every seed this runs the
experiment as ``keymotion demo`` does (the main row of ``bench_demo.py``) and,
for every key motion with at least 6 occurrences (its first 60), labels each
occurrence with the planted gesture it overlaps most (``None``: none), splits
the occurrences in two by 2-medoids on the DTW distances of their shapes (each
minus its mean frame, as the shape merge compares them) and reports the
silhouette of that split (Rousseeuw 1987). A key motion of two motions should
split cleanly (a high silhouette) and one of one motion not. Printed: the
silhouettes of the key motions judged meaningful, as *mixed* (the second most
common meaningful gesture holds at least a fifth of the occurrences) or *pure*
(one gesture holds at least 90 %), and the share of each that a threshold on
the silhouette would split.
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

from bench_demo import DEMO, LOOP, VOCABULARIES
from keymotion.evaluation import _dtw_matrix
from keymotion.experiment import run_experiment
from keymotion.merging import _centred, mean_silhouette, two_medoids
from keymotion.tutor import SimulatedTutor

MIN_OCCURRENCES = 6
MAX_OCCURRENCES = 60


def key_motions(vocabulary: str, seed: int, person: dict) -> list[dict]:
    """One row per key motion of one seed: its gestures, silhouette and verdict."""
    tutor = SimulatedTutor(vocabulary=VOCABULARIES[vocabulary](), **person)
    res = run_experiment(seed=seed, tutor=tutor, **DEMO, **LOOP)
    rows = []
    for kw, occurrences in res.learner.occurrences_.items():
        if len(occurrences) < MIN_OCCURRENCES:
            continue
        occurrences = occurrences[:MAX_OCCURRENCES]
        gestures = []
        for o in occurrences:
            spans = res.recordings[o.session].spans
            overlap = [(min(b, o.stop) - max(a, o.start), name) for name, a, b in spans]
            best = max(overlap, default=(0, None))
            gestures.append(best[1] if best[0] > 0 else None)
        shapes = [_centred(res.recordings[o.session].X[o.start : o.stop]) for o in occurrences]
        n = len(shapes)
        D = _dtw_matrix(shapes)
        _, _, labels = two_medoids(D)
        split = 0 < labels.sum() < n
        silhouette = mean_silhouette(D, labels) if split else np.nan
        rows.append(
            dict(seed=seed, keyword=kw, gestures=Counter(gestures), silhouette=silhouette,
                 judged=res.judged.get(kw))
        )  # fmt: skip
    return rows


def kind(row: dict, meaningful: tuple[str, ...]) -> str | None:
    """``"mixed"``, ``"pure"`` or None (neither) for a key motion judged meaningful."""
    if row["judged"] is None:
        return None
    counts = row["gestures"]
    total = sum(counts.values())
    shares = sorted((counts[g] / total for g in meaningful), reverse=True)
    if len(shares) > 1 and shares[1] >= 0.2:
        return "mixed"
    if max(counts.values()) / total >= 0.9:
        return "pure"
    return None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vocabulary", choices=list(VOCABULARIES), default="sixth")
    parser.add_argument("--seeds", type=int, default=20, help="seeds 0 .. N-1")
    parser.add_argument("--dwell-s", type=float, nargs=2, default=(0.1, 0.4))
    parser.add_argument("--rest-s", type=float, nargs=2, default=(0.5, 2.5))
    args = parser.parse_args(argv)
    person = dict(dwell_s=tuple(args.dwell_s), rest_s=tuple(args.rest_s))
    meaningful = VOCABULARIES[args.vocabulary]().meaningful_names
    by_kind: dict[str, list[float]] = {"mixed": [], "pure": []}
    print("seed | keyword | occurrences by gesture | silhouette | judged | kind")
    for seed in range(args.seeds):
        for row in key_motions(args.vocabulary, seed, person):
            k = kind(row, meaningful)
            gestures = ", ".join(f"{g}: {c}" for g, c in row["gestures"].most_common())
            keyword = " ".join(map(str, row["keyword"]))
            sil = row["silhouette"]
            print(f"{seed} | {keyword} | {gestures} | {sil:.2f} | {row['judged']} | {k}")
            if k is not None and np.isfinite(row["silhouette"]):
                by_kind[k].append(row["silhouette"])
    for k, values in by_kind.items():
        v = np.array(values)
        if v.size:
            print(f"{k}: {v.size} key motions, silhouette {np.median(v):.2f} median "
                  f"({v.min():.2f}-{v.max():.2f})")  # fmt: skip
    mixed, pure = np.array(by_kind["mixed"]), np.array(by_kind["pure"])
    for t in (0.4, 0.5, 0.55, 0.6):
        print(f"split at silhouette >= {t}: mixed {np.mean(mixed >= t) if mixed.size else 0:.2f}, "
              f"pure {np.mean(pure >= t) if pure.size else 0:.2f}")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
