"""Keywords of one motion as one key motion (keymotion.merging): same movements, same shape."""

from __future__ import annotations

import numpy as np
import pytest

from keymotion.errors import InvalidInputError


def test_a_keyword_joins_the_key_motion_whose_movements_hold_half_of_its_own():
    from keymotion.merging import same_movements
    from keymotion.occurrences import Occurrence, merged_occurrences

    def occ(kw, *spans):
        return [Occurrence(d, a, b, kw) for d, a, b in spans]

    whole, loop, stroke, rest, other = (1, 2, 3, 4), (2, 3), (3, 4), (0, 1), (5, 6, 7)
    bouts = {
        whole: occ(whole, (0, 10, 50), (0, 80, 120), (1, 0, 40), (1, 60, 90)),
        other: occ(other, (0, 200, 240), (1, 100, 140)),
        loop: occ(loop, (0, 12, 50), (1, 0, 38), (1, 100, 140)),  # 2 of 3 are whole's
        stroke: occ(stroke, (0, 200, 240), (0, 300, 330)),  # 1 of 2 is other's
        # the rest's bouts hold every movement, fewer than half of them whole's or other's
        rest: occ(rest, (0, 10, 50), (0, 200, 240), (1, 0, 40), (1, 100, 140), (1, 200, 220)),
    }
    order = [whole, other, loop, stroke, rest]
    reads = {  # frames of movement each keyword reads of each of its bouts
        whole: [40, 40, 40, 30],
        other: [40, 40],
        loop: [20, 19, 20],
        stroke: [15, 30],
        rest: [4, 4, 4, 4, 4],
    }
    groups = same_movements(bouts, order, reads)
    assert groups == {whole: (whole, loop), other: (other, stroke), rest: (rest,)}
    # were the rest the better reading of every movement, it would gather them all
    gather = same_movements(bouts, order, {**reads, rest: [50] * 5})
    assert gather == {rest: (rest, whole, other, loop, stroke)}
    # a movement counts only where the other keyword reads at least as much of it
    worse = {**reads, whole: [40, 40, 10, 10]}  # the loop reads more of session 1
    split = same_movements(bouts, order, worse)
    assert loop in split and loop not in split[whole]
    # a keyword with half its bouts in two key motions joins the one holding more
    a, b, x = (1, 1), (2, 2), (3, 3)
    s1, s2, s3, s4 = (0, 0, 10), (0, 20, 30), (0, 40, 50), (0, 60, 70)
    two = {a: occ(a, s1, s2), b: occ(b, s2, s3, s4), x: occ(x, s1, s2, s3, s4)}
    two_reads = {a: [9, 9], b: [5, 5, 5], x: [1, 1, 1, 1]}
    assert same_movements(two, [a, b, x], two_reads) == {a: (a,), b: (b, x)}
    # overlapping by less than half the longer is not the same movement
    short = {whole: occ(whole, (0, 0, 100)), loop: occ(loop, (0, 0, 49))}
    got = same_movements(short, [whole, loop], {whole: [90], loop: [40]})
    assert got == {whole: (whole,), loop: (loop,)}
    assert same_movements({}, [], {}) == {}
    merged = merged_occurrences(bouts, groups)
    assert list(merged) == [whole, other, rest]
    assert merged[whole] == occ(
        whole, (0, 10, 50), (0, 80, 120), (1, 0, 40), (1, 60, 90), (1, 100, 140)
    )
    assert merged[other] == occ(other, (0, 200, 240), (0, 300, 330), (1, 100, 140))
    assert merged[rest] == bouts[rest]


def test_merging_never_chains_one_movement_into_another():
    """A keyword is compared with a key motion's own keyword, not with all merged into it."""
    from keymotion.merging import same_movements
    from keymotion.occurrences import Occurrence

    rng = np.random.default_rng(3)
    for _ in range(200):
        n = int(rng.integers(1, 7))
        kws = [tuple(int(x) for x in rng.integers(0, 4, int(rng.integers(2, 6)))) for _ in range(n)]
        kws = list(dict.fromkeys(kws))
        bouts = {
            k: sorted(
                {Occurrence(0, 50 * int(s), 50 * int(s) + 40, k) for s in rng.integers(0, 8, 4)},
                key=lambda o: o.start,
            )
            for k in kws
        }
        reads = {k: [int(r) for r in rng.integers(0, 5, len(bouts[k]))] for k in kws}
        groups = same_movements(bouts, kws, reads)
        assert sorted(m for g in groups.values() for m in g) == sorted(kws)
        assert list(groups) == [k for k in kws if k in groups]
        for head, group in groups.items():
            assert group[0] == head
            read = dict(zip(((o.start, o.stop) for o in bouts[head]), reads[head], strict=True))
            for kw in group[1:]:  # half its bouts are the head's, read at least as much there
                assert sum(reads[kw]) <= sum(reads[head])
                better = [
                    (o.start, o.stop) in read and read[o.start, o.stop] >= r
                    for o, r in zip(bouts[kw], reads[kw], strict=True)
                ]
                assert 2 * sum(better) >= len(better)


def test_same_movements_wants_one_read_per_bout():
    from keymotion.merging import same_movements
    from keymotion.occurrences import Occurrence

    bouts = {(1, 2): [Occurrence(0, 0, 10, (1, 2)), Occurrence(0, 20, 30, (1, 2))]}
    with pytest.raises(InvalidInputError, match=r"got 1 reads for the 2 bouts of \[1, 2\]"):
        same_movements(bouts, [(1, 2)], {(1, 2): [5]})


def test_key_motions_of_one_shape_are_one():
    from keymotion.merging import same_shapes
    from keymotion.motion import KeyMotion
    from keymotion.occurrences import Occurrence

    t = np.linspace(0, 2 * np.pi, 40)
    circle = np.c_[np.cos(t), np.sin(t)] * 50
    line = np.c_[np.linspace(-50, 50, 40), np.zeros(40)]
    # each key motion performs its shape; its occurrences are that shape 15 % smaller to
    # 15 % larger (a person's variability), so its spread is a few mm
    kws = {(1, 2): circle, (3, 4): circle + 200, (5, 6): line, (7, 8): line * 0.5}
    pieces, spans, start = [], {}, 0
    for kw, shape in kws.items():
        spans[kw] = []
        scales = (0.85, 0.95, 1.05, 1.15) + ((0.9, 1.1) if kw == (1, 2) else ())
        for scale in scales:  # (1, 2) has the most occurrences
            centre = shape.mean(axis=0)
            pieces.append(centre + (shape - centre) * scale)
            spans[kw].append(Occurrence(0, start, start + 40, kw))
            start += 40
    X = np.concatenate(pieces)
    motions = {kw: KeyMotion(kw, np.array([20, 20]), shape[0], shape, len(spans[kw]))
               for kw, shape in kws.items()}  # fmt: skip
    # a circle where the person stood elsewhere is the same shape; a line and a line half
    # as long are not, though each is within its spread of nothing else
    groups = same_shapes(list(kws), spans, motions, [X])
    assert groups == {(1, 2): ((1, 2), (3, 4)), (5, 6): ((5, 6),), (7, 8): ((7, 8),)}
    # the order decides which stands for the others: the one with the most occurrences
    fewer = {**spans, (1, 2): spans[(1, 2)][:3]}
    assert same_shapes(list(kws), fewer, motions, [X])[(3, 4)] == ((3, 4), (1, 2))


def test_two_medoids_is_the_exhaustive_best_pair():
    import itertools

    from keymotion.merging import two_medoids

    rng = np.random.default_rng(0)
    for _ in range(50):
        n = int(rng.integers(2, 9))
        P = rng.normal(size=(n, 2))
        D = np.linalg.norm(P[:, None] - P[None], axis=-1)
        i, j, labels = two_medoids(D)
        costs = {
            (a, b): np.minimum(D[:, a], D[:, b]).sum()
            for a, b in itertools.combinations(range(n), 2)
        }
        assert np.isclose(costs[(i, j)], min(costs.values()))
        assert labels.tolist() == [int(D[k, j] < D[k, i]) for k in range(n)]
        assert labels[i] == 0 and labels[j] == 1
    with pytest.raises(InvalidInputError, match=r"square matrix .* got shape \(1, 1\)"):
        two_medoids([[0.0]])


def _strokes(shapes, rng):
    """One session of the given shapes in turn, each (frames, 2) with noise, and their spans."""
    from keymotion.occurrences import Occurrence

    frames, occurrences, t = [], [], 0
    for shape in shapes:
        x = shape + rng.normal(0, 0.02, shape.shape)
        frames.append(x)
        occurrences.append(Occurrence(0, t, t + len(x), (1, 2)))
        t += len(x)
    return [np.concatenate(frames)], occurrences


def test_a_key_motion_of_two_shapes_splits_and_one_of_one_shape_does_not():
    from keymotion.merging import MIN_SPLIT_SIDE, shape_split

    rng = np.random.default_rng(1)
    s = np.linspace(0, 1, 20)[:, None]
    ell = np.hstack([np.minimum(s, 0.5) * 2, np.maximum(s - 0.5, 0) * 2])  # up, then right
    rock = np.hstack([np.sin(6 * np.pi * s) * 0.3, 0 * s])  # three strokes back and forth
    truth = rng.permutation([0] * 7 + [1] * 5)
    sessions, occurrences = _strokes([(ell, rock)[k] for k in truth], rng)
    medoids, labels, value = shape_split(occurrences, sessions)
    assert value >= 0.5
    # the two sides are the two shapes, the first medoid's side labelled 0
    same = labels == truth
    assert same.all() or (~same).all()
    assert labels[medoids[0]] == 0 and labels[medoids[1]] == 1
    # one shape: the split is weak and does not stand
    sessions1, occurrences1 = _strokes([ell] * 12, rng)
    assert shape_split(occurrences1, sessions1) is None
    # too few on a side, or too few with a shape at all
    few = truth.copy()
    few[:] = 0
    few[: MIN_SPLIT_SIDE - 1] = 1
    sessions2, occurrences2 = _strokes([(ell, rock)[k] for k in few], rng)
    assert shape_split(occurrences2, sessions2) is None
    assert shape_split(occurrences[: 2 * MIN_SPLIT_SIDE - 1], sessions) is None
    # a threshold above the split's own silhouette refuses it
    assert shape_split(occurrences, sessions, silhouette=min(0.999, value + 1e-6)) is None


def test_silhouette_is_scikit_learns_on_precomputed_distances():
    metrics = pytest.importorskip("sklearn.metrics")
    from keymotion.merging import mean_silhouette

    rng = np.random.default_rng(2)
    for _ in range(40):
        n = int(rng.integers(3, 12))
        P = rng.normal(size=(n, 3))
        D = np.linalg.norm(P[:, None] - P[None], axis=-1)
        labels = rng.integers(0, 2, n)
        labels[:2] = [0, 1]
        expected = metrics.silhouette_score(D, labels, metric="precomputed")
        assert np.isclose(mean_silhouette(D, labels), expected)
    with pytest.raises(InvalidInputError, match="labels of both sides"):
        mean_silhouette(np.zeros((3, 3)), [0, 0, 0])
