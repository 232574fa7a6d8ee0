"""Scores against ground truth: segmentations, boundaries, key motions, reproductions.

Four families of metrics, all pure functions over arrays (SPEC has none: the
paper admits it had no quantitative criteria; issue 5 defines these):

* **Frame level** (:func:`frame_scores`): Hungarian-matched accuracy and the
  normalised Hamming distance of the BP-AR-HMM papers (each true label is
  matched to at most one predicted state, maximising total overlap; every other
  frame is an error, so over-segmentation is penalised), the adjusted Rand
  index and normalised mutual information.
* **Boundaries** (:func:`boundary_scores`): precision / recall / F1 of change
  points under one-to-one matching within a tolerance, and the
  over-segmentation ratio.
* **Key motions** (:func:`motif_set_score`): motif-set precision / recall / F1
  after the TSMD benchmark, and :func:`substring_share`, the share of keywords
  that are part of another keyword (a failure the paper reports).
* **Reproduction** (:func:`dtw_distance`, :func:`reproduction_distance`): how far
  a keyword's generated motion is from the true repetitions it stands for.

Motif-set precision / recall / F1 (after the TSMD benchmark):

1. Each discovered keyword ``k`` has occurrences (session, start, stop); each
   true motion class ``c`` has repetitions. ``O[k, c]`` is the number of frames
   where ``k``'s occurrences overlap ``c``'s repetitions.
2. Keywords are matched one-to-one to classes by the Hungarian algorithm on
   ``O`` (maximum total overlap). Classes left without a keyword score 0;
   keywords left without a class are ignored.
3. For a matched pair, occurrences are matched one-to-one to repetitions of the
   same session. A predicted occurrence is a hit for precision when its overlap
   with its match reaches ``tau`` of *its own* length; a true repetition is a
   hit for recall when the overlap reaches ``tau`` of *the repetition's* length.
   ``matching="maximum"`` (default) counts each kind of hit by a maximum
   bipartite matching, so no occurrence is used twice; ``matching="hungarian"``
   is TSMD's exact rule: one Hungarian matching of occurrences on overlap
   length, then both hit tests on its pairs (never more hits than "maximum").
4. F1 per class from that class's precision and recall; the motif-set scores
   are averaged over the true classes (TSMD: macro average, weight 1/K).
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
from numba import njit
from scipy.optimize import linear_sum_assignment
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import maximum_bipartite_matching

from ._types import FloatArray, IntArray
from .errors import InvalidInputError, InvalidTypeError

__all__ = [
    "BoundaryScore",
    "FrameScore",
    "MotifScore",
    "Span",
    "adjusted_rand_index",
    "boundaries",
    "boundary_scores",
    "dtw_distance",
    "frame_scores",
    "hamming_distance",
    "match_states",
    "motif_set_score",
    "normalized_mutual_info",
    "reproduction_distance",
    "spans_from_labels",
    "substring_share",
]

#: (session, start, stop) with stop exclusive.
Span = tuple[int, int, int]

LabelInput = npt.ArrayLike | Sequence[npt.ArrayLike]


# --------------------------------------------------------------------------- inputs


def _sessions(x: LabelInput, what: str) -> list[IntArray]:
    """One label array or a list of them (one per session) as a list of 1-D int arrays."""
    if isinstance(x, np.ndarray) and x.ndim == 1:
        items: list[Any] = [x]
    elif isinstance(x, np.ndarray) and x.ndim == 0:
        raise InvalidInputError(f"{what} is a scalar; give a (T,) array or a list of them.")
    elif isinstance(x, list | tuple) and (len(x) == 0 or np.ndim(x[0]) == 0):
        items = [np.asarray(x)]
    elif isinstance(x, Iterable):
        items = list(x)
    else:
        raise InvalidTypeError(
            f"{what} must be a (T,) array or a list of (T_i,) arrays; got {type(x).__name__}."
        )
    out = []
    for i, a in enumerate(items):
        arr = np.asarray(a)
        if arr.ndim != 1:
            raise InvalidInputError(
                f"{what}[{i}] has shape {arr.shape}; expected a 1-D array of per-frame labels."
            )
        if arr.size and not np.issubdtype(arr.dtype, np.integer):
            if not np.all(np.isfinite(arr)) or not np.all(arr == np.round(arr)):
                raise InvalidInputError(
                    f"{what}[{i}] holds non-integer labels (dtype {arr.dtype}); labels must be "
                    "integers."
                )
        out.append(arr.astype(np.int64))
    return out


def _paired(true: LabelInput, pred: LabelInput) -> tuple[list[IntArray], list[IntArray]]:
    t = _sessions(true, "true")
    p = _sessions(pred, "pred")
    if len(t) != len(p):
        raise InvalidInputError(
            f"true has {len(t)} sessions but pred has {len(p)}; give one label array per "
            "session to both."
        )
    for i, (a, b) in enumerate(zip(t, p, strict=True)):
        if a.shape != b.shape:
            raise InvalidInputError(
                f"Session {i}: true has {a.size} frames but pred has {b.size}; the labels "
                "must cover the same frames."
            )
    return t, p


def _contingency(true: IntArray, pred: IntArray) -> tuple[IntArray, IntArray, IntArray]:
    """Counts ``C[i, j]`` of frames with the i-th true label and the j-th predicted state."""
    tu, ti = np.unique(true, return_inverse=True)
    pu, pi = np.unique(pred, return_inverse=True)
    C = np.zeros((tu.size, pu.size), dtype=np.int64)
    np.add.at(C, (ti, pi), 1)
    return C, tu, pu


# --------------------------------------------------------------------------- frame level


@dataclass(frozen=True)
class FrameScore:
    """Frame-level agreement of a predicted state sequence with the true labels.

    Attributes
    ----------
    accuracy : float
        Share of frames whose predicted state is matched to their true label
        (Hungarian matching, each true label to at most one state).
    hamming : float
        Normalised Hamming distance, ``1 - accuracy`` (BP-AR-HMM protocol).
    ari : float
        Adjusted Rand index (1 perfect, about 0 at chance, may be negative).
    nmi : float
        Normalised mutual information, arithmetic-mean normalisation (0..1).
    n_true, n_pred : int
        Distinct true labels and distinct predicted states among the scored frames.
    n_frames : int
        Frames scored.
    mapping : dict int -> int
        Predicted state -> the true label it was matched to (matched pairs only).
    """

    accuracy: float
    hamming: float
    ari: float
    nmi: float
    n_true: int
    n_pred: int
    n_frames: int
    mapping: dict[int, int]


def match_states(true: LabelInput, pred: LabelInput) -> dict[int, int]:
    """Match predicted states to true labels one-to-one, maximising the frames they share.

    The Hungarian algorithm on the contingency table (true labels x predicted
    states). Each true label gets at most one predicted state and vice versa; a
    pair that shares no frame is not a match.

    Parameters
    ----------
    true, pred : array_like of int, shape (T,), or a list of them (one per session)

    Returns
    -------
    dict predicted state -> true label
    """
    t, p = _paired(true, pred)
    tt, pp = np.concatenate(t), np.concatenate(p)
    if tt.size == 0:
        return {}
    C, tu, pu = _contingency(tt, pp)
    rows, cols = linear_sum_assignment(C, maximize=True)
    return {int(pu[c]): int(tu[r]) for r, c in zip(rows, cols, strict=True) if C[r, c] > 0}


def hamming_distance(true: LabelInput, pred: LabelInput) -> float:
    """Normalised Hamming distance after optimal one-to-one matching (BP-AR-HMM protocol).

    The share of frames whose predicted state is not the one matched to their
    true label (see :func:`match_states`); predicted states left unmatched count
    entirely as errors. Sessions are concatenated, as in Fox et al.'s
    ``calcHammingDistance``.

    Examples
    --------
    >>> hamming_distance([0, 0, 1, 1], [5, 5, 7, 7])
    0.0
    >>> hamming_distance([0, 0, 0, 0], [1, 1, 2, 2])  # the second state is unmatched
    0.5
    """
    return frame_scores(true, pred).hamming


def _comb2(x: npt.NDArray[np.int64] | int) -> Any:
    return np.asarray(x, dtype=np.float64) * (np.asarray(x, dtype=np.float64) - 1.0) / 2.0


def _ari(C: IntArray) -> float:
    n = C.sum()
    sum_ij = float(_comb2(C).sum())
    sum_a = float(_comb2(C.sum(axis=1)).sum())
    sum_b = float(_comb2(C.sum(axis=0)).sum())
    total = float(_comb2(int(n)))
    if total == 0.0:
        return 1.0
    expected = sum_a * sum_b / total
    maximum = 0.5 * (sum_a + sum_b)
    if maximum == expected:
        # Both partitions trivial in the same way (one cluster each, or all singletons).
        return 1.0
    return (sum_ij - expected) / (maximum - expected)


def _entropy(counts: IntArray) -> float:
    p = counts[counts > 0] / counts.sum()
    return float(-(p * np.log(p)).sum())


def _nmi(C: IntArray) -> float:
    n = C.sum()
    a, b = C.sum(axis=1), C.sum(axis=0)
    if a.size == b.size == 1 or n == 0:
        return 1.0
    ha, hb = _entropy(a), _entropy(b)
    nz = C > 0
    outer = np.outer(a, b)[nz].astype(np.float64)
    mi = float((C[nz] / n * np.log(C[nz] * float(n) / outer)).sum())
    denom = 0.5 * (ha + hb)
    if denom == 0.0:
        return 1.0
    return max(0.0, min(1.0, mi / denom))


def adjusted_rand_index(true: LabelInput, pred: LabelInput) -> float:
    """Adjusted Rand index of two labelings (Hubert & Arabie 1985), sessions concatenated.

    Same value as ``sklearn.metrics.adjusted_rand_score``.
    """
    return frame_scores(true, pred).ari


def normalized_mutual_info(true: LabelInput, pred: LabelInput) -> float:
    """Normalised mutual information, ``MI / mean(H(true), H(pred))``, sessions concatenated.

    Same value as ``sklearn.metrics.normalized_mutual_info_score`` (arithmetic mean).
    """
    return frame_scores(true, pred).nmi


def frame_scores(
    true: LabelInput,
    pred: LabelInput,
    *,
    ignore: int | None = None,
    skip_first: int = 0,
) -> FrameScore:
    """All frame-level scores of a predicted state sequence.

    Parameters
    ----------
    true : array_like of int, shape (T,), or a list of them (one per session)
        True label of every frame. Any integers; ``-1`` (e.g. "rest") is a label
        like any other unless ``ignore=-1``.
    pred : same layout as ``true``
        Predicted state of every frame; the ids need not correspond to ``true``'s.
    ignore : int, optional
        Frames whose true label equals this are left out of every score.
    skip_first : int, default 0
        Frames left out at the start of every session (1 for an order-1 AR
        model, whose first frame has no predecessor: BP-AR-HMM protocol).

    Returns
    -------
    FrameScore

    Raises
    ------
    InvalidInputError
        If the two inputs do not cover the same frames, or no frame is left to score.

    Notes
    -----
    Sessions are concatenated before matching, so one predicted state stands
    for one true label across all sessions (as in Fox et al. 2014). Score data
    whose label ids mean different things in different sessions (e.g. CMU
    subject 86) one session at a time.

    Examples
    --------
    >>> s = frame_scores([0, 0, 1, 1, 2, 2], [1, 1, 0, 0, 2, 2])
    >>> s.accuracy, s.ari, s.nmi
    (1.0, 1.0, 1.0)
    """
    t, p = _paired(true, pred)
    if isinstance(skip_first, bool) or not isinstance(skip_first, int) or skip_first < 0:
        raise InvalidInputError(f"skip_first must be an integer >= 0; got {skip_first!r}.")
    tt = np.concatenate([a[skip_first:] for a in t]) if t else np.zeros(0, np.int64)
    pp = np.concatenate([a[skip_first:] for a in p]) if p else np.zeros(0, np.int64)
    if ignore is not None:
        keep = tt != ignore
        tt, pp = tt[keep], pp[keep]
    if tt.size == 0:
        raise InvalidInputError(
            "No frame left to score (empty sessions, or every frame ignored / skipped)."
        )
    C, tu, pu = _contingency(tt, pp)
    rows, cols = linear_sum_assignment(C, maximize=True)
    matched = int(C[rows, cols].sum())
    mapping = {int(pu[c]): int(tu[r]) for r, c in zip(rows, cols, strict=True) if C[r, c] > 0}
    accuracy = matched / tt.size
    return FrameScore(
        accuracy=accuracy,
        hamming=1.0 - accuracy,
        ari=_ari(C),
        nmi=_nmi(C),
        n_true=int(tu.size),
        n_pred=int(pu.size),
        n_frames=int(tt.size),
        mapping=mapping,
    )


# --------------------------------------------------------------------------- boundaries


@dataclass(frozen=True)
class BoundaryScore:
    """Change points of a prediction against the true ones.

    Attributes
    ----------
    precision, recall, f1 : float
        Predicted boundaries matched one-to-one to true ones within the
        tolerance: ``precision = hits / n_pred``, ``recall = hits / n_true``.
        With no predicted (true) boundary, precision (recall) is 1 if there is
        no true (predicted) boundary either and 0 otherwise.
    n_true, n_pred : int
        Boundaries in the truth and in the prediction, over all sessions.
    hits : int
        Matched pairs.
    over_segmentation : float
        Predicted segments / true segments (1 = as many; > 1 over-segmented).
    tolerance : int
        Frames a predicted boundary may be off by and still match.
    """

    precision: float
    recall: float
    f1: float
    n_true: int
    n_pred: int
    hits: int
    over_segmentation: float
    tolerance: int


def boundaries(labels: npt.ArrayLike) -> IntArray:
    """Frames ``t`` where a new segment starts (``labels[t] != labels[t-1]``), ``t >= 1``.

    Examples
    --------
    >>> boundaries([0, 0, 1, 1, 1, 0]).tolist()
    [2, 5]
    """
    lab = _sessions(np.asarray(labels), "labels")[0]
    return (np.flatnonzero(np.diff(lab)) + 1).astype(np.int64)


def _match_points(true_b: IntArray, pred_b: IntArray, tolerance: int) -> int:
    if true_b.size == 0 or pred_b.size == 0:
        return 0
    diff = np.abs(pred_b[:, None] - true_b[None, :])
    rows, cols = np.nonzero(diff <= tolerance)
    if rows.size == 0:
        return 0
    graph = csr_matrix((np.ones(rows.size), (rows, cols)), shape=(pred_b.size, true_b.size))
    return int((maximum_bipartite_matching(graph, perm_type="column") >= 0).sum())


def boundary_scores(
    true: LabelInput, pred: LabelInput, tolerance: int, *, skip_first: int = 0
) -> BoundaryScore:
    """Boundary precision / recall / F1 with one-to-one matching, and over-segmentation.

    A boundary is a frame where the label changes (:func:`boundaries`); session
    starts are not boundaries. In every session, predicted and true boundaries
    are matched one-to-one (a maximum bipartite matching) where they are at
    most ``tolerance`` frames apart; each matched pair is a hit.

    Parameters
    ----------
    true, pred : array_like of int, shape (T,), or a list of them (one per session)
    tolerance : int, >= 0
        In frames.
    skip_first : int, default 0
        Frames left out at the start of every session (see :func:`frame_scores`).

    Returns
    -------
    BoundaryScore

    Examples
    --------
    >>> s = boundary_scores([0, 0, 0, 1, 1, 1], [0, 0, 0, 0, 1, 1], tolerance=1)
    >>> s.precision, s.recall, s.over_segmentation
    (1.0, 1.0, 1.0)
    """
    if isinstance(tolerance, bool) or not isinstance(tolerance, int | np.integer) or tolerance < 0:
        raise InvalidInputError(f"tolerance must be an integer >= 0 (frames); got {tolerance!r}.")
    t, p = _paired(true, pred)
    n_true = n_pred = hits = seg_true = seg_pred = 0
    for a, b in zip(t, p, strict=True):
        a, b = a[skip_first:], b[skip_first:]
        if a.size == 0:
            continue
        tb, pb = boundaries(a), boundaries(b)
        n_true += tb.size
        n_pred += pb.size
        seg_true += tb.size + 1
        seg_pred += pb.size + 1
        hits += _match_points(tb, pb, int(tolerance))
    precision = hits / n_pred if n_pred else float(n_true == 0)
    recall = hits / n_true if n_true else float(n_pred == 0)
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    over = seg_pred / seg_true if seg_true else 0.0
    return BoundaryScore(precision, recall, f1, n_true, n_pred, hits, over, int(tolerance))


# --------------------------------------------------------------------------- key motions


@dataclass(frozen=True)
class MotifScore:
    """Motif-set scores.

    Attributes
    ----------
    precision, recall, f1 : float
        Averaged over the true classes.
    per_class : dict class -> (matched keyword or None, precision, recall, f1)
    """

    precision: float
    recall: float
    f1: float
    per_class: dict[str, tuple[object, float, float, float]]


def spans_from_labels(labels: Sequence[np.ndarray], names: Sequence[str]) -> dict[str, list[Span]]:
    """Runs of equal per-frame labels (``-1`` = none) as spans, per class name."""
    out: dict[str, list[Span]] = {name: [] for name in names}
    for s, lab in enumerate(labels):
        lab = np.asarray(lab)
        if lab.size == 0:
            continue
        change = np.flatnonzero(np.diff(lab)) + 1
        starts = np.concatenate(([0], change))
        stops = np.concatenate((change, [lab.size]))
        for a, b in zip(starts, stops, strict=True):
            k = int(lab[a])
            if k >= 0:
                out[names[k]].append((s, int(a), int(b)))
    return out


def _overlap(a: Span, b: Span) -> int:
    if a[0] != b[0]:
        return 0
    return max(0, min(a[2], b[2]) - max(a[1], b[1]))


def _total_overlap(pred: Sequence[Span], true: Sequence[Span]) -> int:
    by_session: dict[int, list[Span]] = {}
    for t in true:
        by_session.setdefault(t[0], []).append(t)
    return sum(_overlap(p, t) for p in pred for t in by_session.get(p[0], ()))


def _matched_hits(pred: Sequence[Span], true: Sequence[Span], tau: float, of_pred: bool) -> int:
    if not pred or not true:
        return 0
    rows, cols = [], []
    for i, p in enumerate(pred):
        for j, t in enumerate(true):
            ov = _overlap(p, t)
            length = (p[2] - p[1]) if of_pred else (t[2] - t[1])
            if ov > 0 and ov >= tau * length:
                rows.append(i)
                cols.append(j)
    if not rows:
        return 0
    graph = csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(pred), len(true)))
    return int((maximum_bipartite_matching(graph, perm_type="column") >= 0).sum())


def _hungarian_hits(pred: Sequence[Span], true: Sequence[Span], tau: float) -> tuple[int, int]:
    """TSMD: one Hungarian matching on overlap length, then (precision hits, recall hits)."""
    if not pred or not true:
        return 0, 0
    ov = np.array([[_overlap(p, t) for t in true] for p in pred], dtype=np.float64)
    rows, cols = linear_sum_assignment(ov, maximize=True)
    hp = hr = 0
    for r, c in zip(rows, cols, strict=True):
        o = ov[r, c]
        if o <= 0:
            continue
        hp += o >= tau * (pred[r][2] - pred[r][1])
        hr += o >= tau * (true[c][2] - true[c][1])
    return int(hp), int(hr)


def motif_set_score(
    predicted: Mapping[Any, Sequence[Span]],
    true: Mapping[str, Sequence[Span]],
    tau: float = 0.5,
    *,
    matching: Literal["maximum", "hungarian"] = "maximum",
) -> MotifScore:
    """Motif-set precision, recall and F1 of discovered keywords against true motions.

    Parameters
    ----------
    predicted : mapping keyword -> list of (session, start, stop)
    true : mapping class name -> list of (session, start, stop)
        Every class counts, even one with no repetition (it then scores 0).
    tau : float, default 0.5
        Overlap needed for a hit, as a share of the occurrence's length.
    matching : {"maximum", "hungarian"}, default "maximum"
        How occurrences of a matched pair are paired (module docstring, step 3).
        "hungarian" is the TSMD benchmark's rule; "maximum" can only give more hits.

    Returns
    -------
    MotifScore
    """
    if not 0.0 < tau <= 1.0:
        raise InvalidInputError(f"tau must be in (0, 1], got {tau!r}.")
    if matching not in ("maximum", "hungarian"):
        raise InvalidInputError(f"matching must be 'maximum' or 'hungarian', got {matching!r}.")
    if not true:
        raise InvalidInputError("true has no classes; give at least one true motion.")
    keys = list(predicted)
    classes = list(true)
    per_class: dict[str, tuple[object, float, float, float]] = {
        c: (None, 0.0, 0.0, 0.0) for c in classes
    }
    if keys:
        overlap = np.array([[_total_overlap(predicted[k], true[c]) for c in classes] for k in keys])
        rows, cols = linear_sum_assignment(overlap, maximize=True)
        for r, c in zip(rows, cols, strict=True):
            if overlap[r, c] == 0:
                continue
            pred, tr = list(predicted[keys[r]]), list(true[classes[c]])
            if matching == "hungarian":
                hp, hr = _hungarian_hits(pred, tr, tau)
            else:
                hp = _matched_hits(pred, tr, tau, of_pred=True)
                hr = _matched_hits(pred, tr, tau, of_pred=False)
            precision = hp / len(pred) if pred else 0.0
            recall = hr / len(tr) if tr else 0.0
            f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
            per_class[classes[c]] = (keys[r], precision, recall, f1)
    values = np.array([v[1:] for v in per_class.values()])
    p, r, f = values.mean(axis=0)
    return MotifScore(float(p), float(r), float(f), per_class)


def _contains(longer: tuple[Hashable, ...], shorter: tuple[Hashable, ...]) -> bool:
    n = len(shorter)
    return any(longer[i : i + n] == shorter for i in range(len(longer) - n + 1))


def substring_share(keywords: Iterable[Sequence[Hashable]]) -> float:
    """Share of keywords that are a contiguous part of another, longer keyword.

    The paper's 7 keywords include [9,0,5,3] and [9,0,5,3,0,7], both parts of
    [7,9,0,5,3,0,7]: one motion found several times over. Duplicates count once.

    Examples
    --------
    >>> paper = [[7,9,0,5,3,0,7], [9,0,5,3,0,7], [9,0,5,3], [7,9,4,3], [0,7,9,0,5],
    ...          [3,0,7], [9,4,3]]
    >>> round(substring_share(paper), 3)  # 4 of 7
    0.571
    """
    kws = list(dict.fromkeys(tuple(k) for k in keywords))
    if not kws:
        return 0.0
    inside = sum(any(len(o) > len(k) and _contains(o, k) for o in kws) for k in kws)
    return inside / len(kws)


# --------------------------------------------------------------------------- reproduction


@njit(cache=True)
def _dtw(a, b):  # pragma: no cover - compiled
    n, m = a.shape[0], b.shape[0]
    prev = np.full(m + 1, np.inf)
    cur = np.full(m + 1, np.inf)
    prev[0] = 0.0
    for i in range(1, n + 1):
        cur[0] = np.inf
        for j in range(1, m + 1):
            c = 0.0
            for d in range(a.shape[1]):
                diff = a[i - 1, d] - b[j - 1, d]
                c += diff * diff
            c = math.sqrt(c)
            best = prev[j - 1] + 2.0 * c
            up = prev[j] + c
            left = cur[j - 1] + c
            if up < best:
                best = up
            if left < best:
                best = left
            cur[j] = best
        for j in range(m + 1):
            prev[j] = cur[j]
    return prev[m] / (n + m)


def _as_motion(x: npt.ArrayLike, what: str) -> FloatArray:
    arr = np.asarray(x, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[0] == 0:
        raise InvalidInputError(f"{what} has shape {arr.shape}; expected a non-empty (T, D) array.")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{what} contains NaN or inf.")
    return np.ascontiguousarray(arr)


def dtw_distance(a: npt.ArrayLike, b: npt.ArrayLike) -> float:
    """Dynamic-time-warping distance of two motions, per frame, in the data's units.

    Local cost is the Euclidean distance between frames. Steps (1, 1) weigh 2
    and (1, 0), (0, 1) weigh 1, so every warping path from the first to the last
    frames weighs ``n + m``; the result is the smallest path cost divided by
    ``n + m``: a mean distance (e.g. mm) that does not grow with length.

    Parameters
    ----------
    a : array_like, shape (n, D) or (n,)
    b : array_like, shape (m, D) or (m,)

    Returns
    -------
    float

    Examples
    --------
    >>> dtw_distance([[0.0], [1.0], [2.0]], [[0.0], [0.0], [1.0], [1.0], [2.0]])
    0.0
    """
    x, y = _as_motion(a, "a"), _as_motion(b, "b")
    if x.shape[1] != y.shape[1]:
        raise InvalidInputError(
            f"a has {x.shape[1]} channels and b has {y.shape[1]}; DTW needs the same channels."
        )
    return float(_dtw(x, y))


@njit(cache=True)
def _dtw_pairs(X, offsets):  # pragma: no cover - compiled
    n = offsets.size - 1
    D = np.zeros((n, n))
    for i in range(n):
        a = X[offsets[i] : offsets[i + 1]]
        for j in range(i + 1, n):
            d = _dtw(a, X[offsets[j] : offsets[j + 1]])
            D[i, j] = d
            D[j, i] = d
    return D


def _dtw_matrix(segments: Sequence[npt.ArrayLike]) -> FloatArray:
    """Every pair's :func:`dtw_distance`, ``(n, n)``, symmetric, zero on the diagonal.

    Each segment is checked once and the pairs run in one compiled loop (the same
    arithmetic as :func:`dtw_distance`, so the same numbers to the last bit);
    checking every pair in Python cost more than the DTW itself (a fit's pairwise
    DTW 0.07-0.18 s -> 0.04-0.09 s, ``benchmarks/bench_split.py``'s cases).
    """
    arrays = [_as_motion(x, f"segment {i}") for i, x in enumerate(segments)]
    if len(arrays) < 2:
        return np.zeros((len(arrays), len(arrays)))
    channels = {a.shape[1] for a in arrays}
    if len(channels) > 1:
        raise InvalidInputError(
            f"the segments have {sorted(channels)} channels; DTW needs the same channels in all."
        )
    offsets = np.cumsum([0] + [len(a) for a in arrays])
    return _dtw_pairs(np.concatenate(arrays), offsets)


def reproduction_distance(motion: npt.ArrayLike, repetitions: Sequence[npt.ArrayLike]) -> float:
    """Mean DTW distance (:func:`dtw_distance`) of a generated motion to true repetitions.

    Parameters
    ----------
    motion : array_like, shape (n, D)
        A keyword's generated motion (e.g. ``KeyMotion.trajectory``, constant column dropped).
    repetitions : list of array_like, each (m_i, D)
        The recorded repetitions of the true motion the keyword was matched to.

    Returns
    -------
    float
    """
    if len(repetitions) == 0:
        raise InvalidInputError("repetitions is empty; give at least one true repetition.")
    return float(np.mean([dtw_distance(motion, r) for r in repetitions]))
