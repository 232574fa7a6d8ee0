"""Frame, boundary, motif-set and DTW metrics against hand-made values and brute force."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from sklearn.metrics import adjusted_rand_score, normalized_mutual_info_score

from keymotion.errors import InvalidInputError
from keymotion.evaluation import (
    boundaries,
    boundary_scores,
    dtw_distance,
    frame_scores,
    hamming_distance,
    match_states,
    motif_set_score,
    reproduction_distance,
    spans_from_labels,
    substring_share,
)

# --------------------------------------------------------------------------- references


def brute_accuracy(true: np.ndarray, pred: np.ndarray) -> float:
    """Best one-to-one matching of true labels to predicted states, by enumeration."""
    tl, pl = sorted(set(true.tolist())), sorted(set(pred.tolist()))
    best = 0
    # Each true label gets a distinct predicted state or none (None may repeat).
    options = pl + [None] * len(tl)
    for perm in itertools.permutations(options, len(tl)):
        hits = sum(
            int(np.sum((true == t) & (pred == p)))
            for t, p in zip(tl, perm, strict=True)
            if p is not None
        )
        best = max(best, hits)
    return best / true.size


def brute_point_matching(a: list[int], b: list[int], tol: int) -> int:
    """Largest one-to-one matching of points within ``tol``, by enumeration."""
    if len(a) > len(b):
        a, b = b, a
    best = 0
    for perm in itertools.permutations(list(range(len(b))) + [None] * len(a), len(a)):
        used = [j for j in perm if j is not None]
        if len(used) != len(set(used)):
            continue
        ok = all(j is None or abs(a[i] - b[j]) <= tol for i, j in enumerate(perm))
        if ok:
            best = max(best, len(used))
    return best


def reference_dtw(a: np.ndarray, b: np.ndarray) -> float:
    """Full-matrix symmetric DTW: diagonal step weighs 2, others 1, divided by n + m."""
    a, b = np.atleast_2d(a.T).T, np.atleast_2d(b.T).T
    n, m = len(a), len(b)
    D = np.full((n + 1, m + 1), np.inf)
    D[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            c = float(np.linalg.norm(a[i - 1] - b[j - 1]))
            D[i, j] = min(D[i - 1, j - 1] + 2 * c, D[i - 1, j] + c, D[i, j - 1] + c)
    return float(D[n, m] / (n + m))


# --------------------------------------------------------------------------- frame level


def test_perfect_and_permuted_labels_score_perfectly():
    true = np.array([0, 0, 1, 1, 1, 2, 2])
    for pred in (true, np.array([5, 5, 9, 9, 9, 3, 3])):
        s = frame_scores(true, pred)
        assert (s.accuracy, s.hamming, s.ari, s.nmi) == (1.0, 0.0, 1.0, 1.0)
    assert match_states(true, [5, 5, 9, 9, 9, 3, 3]) == {5: 0, 9: 1, 3: 2}


def test_shifted_prediction():
    true = np.array([0] * 10 + [1] * 10)
    pred = np.array([0] * 12 + [1] * 8)  # boundary two frames late
    assert hamming_distance(true, pred) == pytest.approx(0.1)
    assert boundary_scores(true, pred, tolerance=2).f1 == 1.0
    assert boundary_scores(true, pred, tolerance=1).f1 == 0.0


def test_over_segmented_prediction_counts_unmatched_state_as_error():
    true = np.array([0] * 10 + [1] * 10)
    pred = np.array([0] * 5 + [2] * 5 + [1] * 10)  # state 2 has no label left to match
    s = frame_scores(true, pred)
    assert s.hamming == pytest.approx(0.25)
    assert (s.n_true, s.n_pred) == (2, 3)
    assert 2 not in s.mapping
    # One state for everything: half the frames match at best.
    assert hamming_distance(true, np.zeros(20, int)) == pytest.approx(0.5)


def test_hamming_equals_brute_force_over_permutations():
    rng = np.random.default_rng(0)
    for _ in range(60):
        n = int(rng.integers(1, 12))
        true = rng.integers(0, rng.integers(1, 4), n)
        pred = rng.integers(0, rng.integers(1, 5), n)
        assert frame_scores(true, pred).accuracy == pytest.approx(brute_accuracy(true, pred))


def test_sessions_are_concatenated_and_skip_first_drops_a_frame_each():
    t = [np.array([0, 0, 1, 1]), np.array([1, 1, 0, 0])]
    p = [np.array([7, 3, 3, 3]), np.array([9, 3, 3, 4])]
    s = frame_scores(t, p, skip_first=1)
    assert s.n_frames == 6
    # Kept: true 0 1 1 | 1 0 0, pred 3 3 3 | 3 3 4 -> 3 -> label 1 (3 frames), 4 -> 0 (1).
    assert s.accuracy == pytest.approx(4 / 6)
    assert frame_scores([0, -1, 1], [4, 4, 5], ignore=-1).accuracy == 1.0


def test_ari_and_nmi_equal_sklearn():
    rng = np.random.default_rng(1)
    cases = [
        (np.zeros(5, int), np.zeros(5, int)),
        (np.zeros(5, int), np.arange(5)),
        (np.arange(6), np.arange(6)),
        (np.array([0]), np.array([3])),
    ]
    for _ in range(40):
        n = int(rng.integers(2, 40))
        cases.append((rng.integers(0, 4, n), rng.integers(0, 6, n)))
    for true, pred in cases:
        s = frame_scores(true, pred)
        assert s.ari == pytest.approx(adjusted_rand_score(true, pred), abs=1e-12)
        assert s.nmi == pytest.approx(normalized_mutual_info_score(true, pred), abs=1e-12)


def test_frame_scores_reject_bad_input():
    with pytest.raises(InvalidInputError, match="No frame left"):
        frame_scores([], [])
    with pytest.raises(InvalidInputError, match="3 frames but pred has 2"):
        frame_scores([0, 1, 1], [0, 1])
    with pytest.raises(InvalidInputError, match="2 sessions but pred has 1"):
        frame_scores([[0, 1], [1, 0]], [[0, 1]])
    with pytest.raises(InvalidInputError, match="non-integer"):
        frame_scores([0.5, 1.0], [0, 1])


# --------------------------------------------------------------------------- boundaries


def test_boundaries_and_over_segmentation():
    assert boundaries([0, 0, 1, 1, 1, 0]).tolist() == [2, 5]
    true = [0] * 10 + [1] * 10
    pred = [0] * 5 + [2] * 5 + [1] * 10
    s = boundary_scores(true, pred, tolerance=0)
    assert (s.n_true, s.n_pred, s.hits) == (1, 2, 1)
    assert (s.precision, s.recall) == (0.5, 1.0)
    assert s.f1 == pytest.approx(2 / 3)
    assert s.over_segmentation == pytest.approx(1.5)


def test_boundary_matching_is_one_to_one():
    true = [0] * 10 + [1] * 10
    pred = [0] * 9 + [1] * 2 + [0] * 9  # two predicted boundaries (9, 11) near one true (10)
    s = boundary_scores(true, pred, tolerance=1)
    assert s.hits == 1
    assert (s.precision, s.recall) == (0.5, 1.0)


def test_boundary_empty_predictions():
    true = [0] * 5 + [1] * 5
    none = boundary_scores(true, [3] * 10, tolerance=2)
    assert (none.precision, none.recall, none.f1, none.n_pred) == (0.0, 0.0, 0.0, 0)
    assert none.over_segmentation == pytest.approx(0.5)
    both = boundary_scores([1] * 10, [3] * 10, tolerance=2)
    assert (both.precision, both.recall, both.f1) == (1.0, 1.0, 1.0)


def test_boundary_hits_equal_brute_force():
    rng = np.random.default_rng(2)
    for _ in range(80):
        T = 16
        tb = sorted(rng.choice(np.arange(1, T), size=int(rng.integers(0, 5)), replace=False))
        pb = sorted(rng.choice(np.arange(1, T), size=int(rng.integers(0, 5)), replace=False))
        tol = int(rng.integers(0, 3))
        true = np.cumsum(np.isin(np.arange(T), tb))
        pred = np.cumsum(np.isin(np.arange(T), pb))
        s = boundary_scores(true, pred, tol)
        assert s.hits == brute_point_matching(list(tb), list(pb), tol)
        if pb:
            assert s.precision == pytest.approx(s.hits / len(pb))
        if tb:
            assert s.recall == pytest.approx(s.hits / len(tb))


def test_boundary_tolerance_must_be_a_nonnegative_int():
    with pytest.raises(InvalidInputError, match="tolerance must be an integer >= 0"):
        boundary_scores([0, 1], [0, 1], tolerance=-1)


# --------------------------------------------------------------------------- motif sets


TRUE = {"up": [(0, 0, 10), (0, 20, 30), (1, 0, 10)], "sq": [(1, 40, 60)]}


def test_motif_tau_is_of_predicted_length_for_precision_and_true_length_for_recall():
    # A long occurrence (0..30) covering the whole repetition 0..10 (and beyond).
    long = {"a": [(0, 0, 30)]}
    _, p, r, _ = motif_set_score(long, {"up": [(0, 0, 10)]}).per_class["up"]
    # overlap 10 < 0.5 * 30 -> no precision hit; 10 >= 0.5 * 10 -> recall hit.
    assert (p, r) == (0.0, 1.0)
    # A short occurrence inside a long repetition: the other way round.
    short = {"a": [(0, 0, 4)]}
    _, p, r, _ = motif_set_score(short, {"up": [(0, 0, 10)]}).per_class["up"]
    assert (p, r) == (1.0, 0.0)
    # Exactly tau of the length is a hit.
    _, p, r, _ = motif_set_score({"a": [(0, 5, 15)]}, {"up": [(0, 0, 10)]}).per_class["up"]
    assert (p, r) == (1.0, 1.0)


def test_motif_f1_is_averaged_over_true_motions():
    pred = {"k1": TRUE["up"][:2], "k2": [(1, 45, 65)], "extra": [(0, 70, 80)]}
    s = motif_set_score(pred, TRUE)
    assert s.per_class["up"] == ("k1", 1.0, pytest.approx(2 / 3), pytest.approx(0.8))
    assert s.per_class["sq"] == ("k2", 1.0, 1.0, 1.0)  # overlap 15 of 20 and of 20
    assert s.f1 == pytest.approx((0.8 + 1.0) / 2)
    assert s.precision == 1.0  # the unmatched keyword "extra" is not a class: ignored
    assert s.recall == pytest.approx((2 / 3 + 1) / 2)


def test_motif_empty_prediction_and_hungarian_variant():
    s = motif_set_score({}, TRUE)
    assert (s.precision, s.recall, s.f1) == (0.0, 0.0, 0.0)
    halves = {"a": [(0, 0, 5), (0, 5, 10)]}
    for matching in ("maximum", "hungarian"):
        _, p, r, _ = motif_set_score(halves, TRUE, matching=matching).per_class["up"]
        assert (p, r) == (0.5, pytest.approx(1 / 3))
    with pytest.raises(InvalidInputError, match="tau must be in"):
        motif_set_score({}, TRUE, tau=0.0)
    with pytest.raises(InvalidInputError, match="no classes"):
        motif_set_score({"a": [(0, 0, 1)]}, {})


def _brute_motif_f1(pred: dict, true: dict, tau: float) -> list[float]:
    """Motif-set F1 by enumeration, for every keyword-class assignment of maximum overlap."""

    def ov(a, b):
        return max(0, min(a[2], b[2]) - max(a[1], b[1])) if a[0] == b[0] else 0

    def hits(P, T, of_pred):
        best = 0
        for perm in itertools.permutations(list(range(len(T))) + [None] * len(P), len(P)):
            used = [j for j in perm if j is not None]
            if len(used) != len(set(used)):
                continue
            ok = True
            for i, j in enumerate(perm):
                if j is None:
                    continue
                o = ov(P[i], T[j])
                length = (P[i][2] - P[i][1]) if of_pred else (T[j][2] - T[j][1])
                ok &= o > 0 and o >= tau * length
            if ok:
                best = max(best, len(used))
        return best

    keys, classes = list(pred), list(true)
    overlap = np.array(
        [[sum(ov(p, t) for p in pred[k] for t in true[c]) for c in classes] for k in keys]
    )
    assignments: dict[int, list[tuple]] = {}
    for perm in itertools.permutations(
        list(range(len(keys))) + [None] * len(classes), len(classes)
    ):
        used = [k for k in perm if k is not None]
        if len(used) != len(set(used)):
            continue
        total = int(sum(overlap[k, c] for c, k in enumerate(perm) if k is not None))
        assignments.setdefault(total, []).append(perm)
    out = []
    for perm in assignments[max(assignments)]:
        f1s = []
        for c, k in enumerate(perm):
            if k is None or overlap[k, c] == 0:
                f1s.append(0.0)
                continue
            P, T = pred[keys[k]], true[classes[c]]
            p = hits(P, T, True) / len(P)
            r = hits(P, T, False) / len(T)
            f1s.append(2 * p * r / (p + r) if p + r else 0.0)
        out.append(float(np.mean(f1s)))
    return out


def test_motif_f1_equals_brute_force_on_tiny_cases():
    rng = np.random.default_rng(3)

    def spans(n):
        out = []
        for _ in range(n):
            a = int(rng.integers(0, 30))
            out.append((int(rng.integers(0, 2)), a, a + int(rng.integers(2, 10))))
        return out

    for _ in range(40):
        true = {"x": spans(int(rng.integers(1, 4))), "y": spans(int(rng.integers(1, 3)))}
        pred = {k: spans(int(rng.integers(1, 4))) for k in range(int(rng.integers(0, 3)))}
        got = motif_set_score(pred, true).f1
        # Ties in the keyword-class assignment: any assignment of maximum overlap is right.
        assert any(got == pytest.approx(w) for w in _brute_motif_f1(pred, true, 0.5))


def test_spans_from_labels():
    labels = [np.array([-1, 0, 0, -1, 1, 1, 1]), np.array([0, 0])]
    assert spans_from_labels(labels, ["up", "sq"]) == {
        "up": [(0, 1, 3), (1, 0, 2)],
        "sq": [(0, 4, 7)],
    }


def test_substring_share():
    paper = [[7, 9, 0, 5, 3, 0, 7], [9, 0, 5, 3, 0, 7], [9, 0, 5, 3], [7, 9, 4, 3]]
    paper += [[0, 7, 9, 0, 5], [3, 0, 7], [9, 4, 3]]
    assert substring_share(paper) == pytest.approx(4 / 7)
    assert substring_share([]) == 0.0
    assert substring_share([[1, 2], [1, 2], [2, 1]]) == 0.0  # duplicates count once
    assert substring_share([[1, 3], [1, 2, 3]]) == 0.0  # not contiguous
    assert substring_share([[2, 3], [1, 2, 3]]) == 0.5


# --------------------------------------------------------------------------- reproduction


def test_dtw_equals_reference_implementation():
    rng = np.random.default_rng(4)
    for _ in range(25):
        a = rng.normal(size=(int(rng.integers(1, 9)), 2))
        b = rng.normal(size=(int(rng.integers(1, 9)), 2))
        assert dtw_distance(a, b) == pytest.approx(reference_dtw(a, b), rel=1e-12)
        assert dtw_distance(a, b) == pytest.approx(dtw_distance(b, a), rel=1e-12)


def test_dtw_matrix_is_every_pairs_dtw_distance_to_the_bit():
    from keymotion.evaluation import _dtw_matrix

    rng = np.random.default_rng(5)
    segments = [rng.normal(size=(int(rng.integers(1, 30)), 3)) for _ in range(12)]
    D = _dtw_matrix(segments)
    for i, a in enumerate(segments):
        for j, b in enumerate(segments):
            assert D[i, j] == (0.0 if i == j else dtw_distance(a, b))  # exactly, not approx
    # One-channel motions may be given as 1-D arrays, as to dtw_distance.
    assert _dtw_matrix([[0.0, 1.0], [0.0, 0.0, 1.0]]).tolist() == [[0.0, 0.0], [0.0, 0.0]]
    assert _dtw_matrix([np.zeros((3, 2))]).shape == (1, 1)
    assert _dtw_matrix([]).shape == (0, 0)
    with pytest.raises(InvalidInputError, match="same channels"):
        _dtw_matrix([np.zeros((3, 2)), np.zeros((3, 3))])
    with pytest.raises(InvalidInputError, match="segment 1 contains NaN"):
        _dtw_matrix([np.zeros((3, 2)), np.full((3, 2), np.nan)])


def test_dtw_known_values():
    x = np.array([0.0, 1.0, 2.0])
    assert dtw_distance(x, x) == 0.0
    assert dtw_distance(x, [0.0, 0.0, 1.0, 1.0, 2.0]) == 0.0  # a slowed copy
    # Two constant motions 3 apart: every pair costs 3, the path weight n + m is divided out.
    assert dtw_distance(np.zeros(4), np.full(7, 3.0)) == pytest.approx(3.0)
    # In 2-D the local cost is the Euclidean distance (3-4-5).
    assert dtw_distance(np.zeros((2, 2)), np.tile([3.0, 4.0], (5, 1))) == pytest.approx(5.0)
    assert reproduction_distance(np.zeros(3), [np.zeros(3), np.full(3, 3.0)]) == 1.5
    with pytest.raises(InvalidInputError, match="same channels"):
        dtw_distance(np.zeros((3, 2)), np.zeros((3, 3)))
    with pytest.raises(InvalidInputError, match="repetitions is empty"):
        reproduction_distance(x, [])
