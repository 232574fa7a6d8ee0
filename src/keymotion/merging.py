"""Keywords of one motion as one key motion (``bouts``, ``merge_shapes``).

Two keywords may read one motion: a loop of a figure-eight and the whole of
it, or two spellings too far apart to be variants. :func:`same_movements`
merges keywords whose whole movements are the same, :func:`same_shapes` key
motions whose movements look alike (DTW of their shapes against the spread of
each key motion's own occurrences, :func:`shape_spread`). The other way round,
one key motion may hold two motions (two that share a stroke, read with the
same letters): :func:`shape_split` tells them apart by the shapes of its
occurrences (``split_shapes``).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt

from ._types import FloatArray, IntArray, Letters
from .errors import InvalidInputError, InvalidTypeError
from .evaluation import _dtw_matrix, dtw_distance
from .motion import KeyMotion
from .occurrences import Occurrence

__all__ = [
    "MIN_SPLIT_SIDE",
    "SPREAD_OCCURRENCES",
    "SPREAD_OVER_ALL",
    "bouts_held",
    "mean_silhouette",
    "same_movements",
    "same_shapes",
    "shape_split",
    "shape_spread",
    "two_medoids",
]


def _same_bout(a: Occurrence, b: Occurrence) -> bool:
    """One bout: the same session, overlapping by at least half the longer of the two."""
    overlap = min(a.stop, b.stop) - max(a.start, b.start)
    return a.session == b.session and overlap >= 0.5 * max(a.n_frames, b.n_frames)


def bouts_held(bouts: Sequence[Occurrence], others: Sequence[Occurrence]) -> int:
    """How many of ``bouts`` are one of ``others`` (same session, overlapping by half the longer).

    Examples
    --------
    >>> from keymotion.occurrences import Occurrence
    >>> mine = [Occurrence(0, 0, 10, (1, 2)), Occurrence(0, 20, 30, (1, 2))]
    >>> bouts_held(mine, [Occurrence(0, 2, 11, (3, 4)), Occurrence(0, 27, 40, (3, 4))])
    1
    """
    by_session: dict[int, list[Occurrence]] = {}
    for o in others:
        by_session.setdefault(o.session, []).append(o)
    return sum(any(_same_bout(b, o) for o in by_session.get(b.session, ())) for b in bouts)


def _read_better(
    bouts: Sequence[Occurrence],
    reads: Sequence[int],
    others: Sequence[Occurrence],
    other_reads: Sequence[int],
) -> int:
    """How many of ``bouts`` are one of ``others`` that its keyword reads at least as much of.

    The same bout: same session, overlapping by at least half the longer.
    """
    by_session: dict[int, list[tuple[Occurrence, int]]] = {}
    for o, r in zip(others, other_reads, strict=True):
        by_session.setdefault(o.session, []).append((o, r))
    return sum(
        any(r >= own and _same_bout(b, o) for o, r in by_session.get(b.session, ()))
        for b, own in zip(bouts, reads, strict=True)
    )


def same_movements(
    bouts: Mapping[Letters, Sequence[Occurrence]],
    keywords: Sequence[Letters],
    reads: Mapping[Letters, Sequence[int]],
) -> dict[Letters, tuple[Letters, ...]]:
    """Keywords whose bouts are the same movements, as one key motion (``bouts=True``).

    With bouts, a keyword read over part of a motion (one loop of a
    figure-eight, a circle's first strokes) has the whole motion as its
    occurrences, the same movements as the keyword of the whole: performed, it
    is the same motion. A keyword joins the key motion of another when at
    least half of its bouts are bouts of that keyword (same session,
    overlapping by at least half the longer of the two) which that keyword
    reads at least as much of (``reads``, :func:`keymotion.occurrences.bout_reads`): on those
    movements the other is the better reading. Going through the keywords from
    the one that reads the most movement to the least (ties: the earlier in
    ``keywords``), each joins the key motion so far that holds the most of its
    bouts so, if one holds half, else it is a key motion of its own. A keyword
    of the rest and a movement's first stroke has every movement that starts
    from rest as its bouts but reads little of them, so it gathers no motions;
    one that reads a piece across two repetitions of another motion, whose
    bouts hold that motion too, is not its better reading there; and only a key
    motion's own keyword is compared, not everything merged into it, so no
    chain of half-overlaps carries one motion into another.

    Parameters
    ----------
    bouts : mapping keyword -> list of Occurrence
        Every keyword's bouts (:func:`keymotion.occurrences.bout_occurrences`).
    keywords : sequence of tuple of int
        The keywords, in the order the key motions come in.
    reads : mapping keyword -> sequence of int
        How much of each of its bouts every keyword reads itself
        (:func:`keymotion.occurrences.bout_reads`), one per bout.

    Returns
    -------
    dict keyword -> tuple of keywords
        Every key motion's own keyword, first, then those merged into it (in
        ``keywords`` order); in the order of the key motions' own keywords in
        ``keywords``.

    Examples
    --------
    >>> whole = [Occurrence(0, 10, 50, (1, 2, 3)), Occurrence(0, 80, 120, (1, 2, 3))]
    >>> loop = [Occurrence(0, 12, 50, (2, 3))]
    >>> other = [Occurrence(0, 200, 240, (4, 5))]
    >>> same_movements(
    ...     {(1, 2, 3): whole, (2, 3): loop, (4, 5): other},
    ...     [(1, 2, 3), (2, 3), (4, 5)],
    ...     {(1, 2, 3): [40, 38], (2, 3): [20], (4, 5): [35]},
    ... )
    {(1, 2, 3): ((1, 2, 3), (2, 3)), (4, 5): ((4, 5),)}
    """
    keywords = [tuple(k) for k in keywords]
    rank = {kw: i for i, kw in enumerate(keywords)}
    own = {kw: list(bouts.get(kw, ())) for kw in keywords}
    read = {kw: list(reads.get(kw, [0] * len(own[kw]))) for kw in keywords}
    for kw in keywords:
        if len(read[kw]) != len(own[kw]):
            raise InvalidInputError(
                f"same_movements got {len(read[kw])} reads for the {len(own[kw])} bouts of "
                f"{list(kw)}; give one per bout (keymotion.occurrences.bout_reads)."
            )
    heads: list[Letters] = []
    members: dict[Letters, list[Letters]] = {}
    for kw in sorted(keywords, key=lambda k: (-sum(read[k]), rank[k])):
        held = [(_read_better(own[kw], read[kw], own[h], read[h]), -i) for i, h in enumerate(heads)]
        best = max(held, default=(0, 0))
        if own[kw] and 2 * best[0] >= len(own[kw]):
            members[heads[-best[1]]].append(kw)
        else:
            heads.append(kw)
            members[kw] = [kw]
    return {
        h: (h, *sorted(members[h][1:], key=rank.__getitem__))
        for h in sorted(heads, key=rank.__getitem__)
    }


def same_shapes(
    keywords: Sequence[Letters],
    occurrences: Mapping[Letters, Sequence[Occurrence]],
    motions: Mapping[Letters, KeyMotion],
    sessions: Sequence[FloatArray],
) -> dict[Letters, tuple[Letters, ...]]:
    """Key motions of one shape, as one: every key motion kept and those it stands for.

    Two whole readings of one motion that occur in different repetitions have
    different bouts, so :func:`same_movements` keeps them apart, and the
    filter must keep both. Their shapes tell (``benchmarks/diagnose_same_motion.py``):
    a key motion's *spread* is the median DTW distance
    (:func:`keymotion.evaluation.dtw_distance`) from its trajectory (the
    learner gives its exemplar's) to its occurrences, each minus its mean
    frame (:func:`shape_spread`, over all of them since 2026-12-24; the
    first eight before), and two key motions of one motion are about a
    spread apart, two motions several.
    Going from the key motion with the most occurrences to the fewest (ties:
    in ``keywords`` order), one joins the nearest key motion kept so far whose
    trajectory is within the *smaller* of their two spreads of its own (a
    key motion of wide spread does not gather others), else it is kept.

    Parameters
    ----------
    keywords : sequence of keywords
        The key motions (``keywords_``), in their order.
    occurrences : dict keyword -> list of Occurrence
        Their occurrences (bouts).
    motions : dict keyword -> KeyMotion
        The shape of each: the learner passes its exemplar (the most typical
        occurrence, :func:`keymotion.motion.exemplar_motion`), whatever it performs.
    sessions : list of ndarray, each (T_i, D)
        The training sessions.

    Returns
    -------
    dict keyword -> tuple of keywords
        Every kept key motion, in ``keywords`` order, and the key motions it
        stands for, itself first, then in ``keywords`` order.
    """
    rank = {kw: i for i, kw in enumerate(keywords)}
    shape = {kw: _centred(motions[kw].trajectory) for kw in keywords}
    spread = {}
    for kw in keywords:
        value = shape_spread(
            motions[kw].trajectory, occurrences.get(kw, ()), sessions, first=_spread_first()
        )
        spread[kw] = 0.0 if math.isnan(value) else value
    members: dict[Letters, list[Letters]] = {}
    for kw in sorted(keywords, key=lambda k: (-len(occurrences.get(k, ())), rank[k])):
        near = [
            (d, head)
            for head in members
            if (d := dtw_distance(shape[kw], shape[head])) <= min(spread[kw], spread[head])
        ]
        if near:
            members[min(near, key=lambda x: (x[0], rank[x[1]]))[1]].append(kw)
        else:
            members[kw] = [kw]
    return {
        head: (head, *sorted((m for m in members[head] if m != head), key=rank.__getitem__))
        for head in sorted(members, key=rank.__getitem__)
    }


def _centred(frames: npt.ArrayLike) -> FloatArray:
    """``frames`` minus their mean frame: a shape, wherever it was performed."""
    A = np.asarray(frames, dtype=np.float64)
    return A - A.mean(axis=0)


#: How many of a key motion's first occurrences recognition's spread measures
#: (``shape_spreads_``, :func:`shape_spread`'s ``first``).
SPREAD_OCCURRENCES = 8


#: Whether the shape merge (:func:`same_shapes`) and the training check
#: (``verify_shape``) measure a key motion's spread over all its occurrences
#: (since 2026-12-24) rather than over its first :data:`SPREAD_OCCURRENCES` as
#: recognition does (False: the method before, a row of the tables).
SPREAD_OVER_ALL = True


def _spread_first() -> int | None:
    """How many occurrences the merge's and the training check's spread measure (None: all)."""
    return None if SPREAD_OVER_ALL else SPREAD_OCCURRENCES


def shape_spread(
    trajectory: npt.ArrayLike,
    occurrences: Sequence[Occurrence],
    sessions: Sequence[FloatArray],
    first: int | None = None,
) -> float:
    """How far a key motion's occurrences lie from its trajectory: its *spread*.

    The median DTW distance (:func:`keymotion.evaluation.dtw_distance`) from
    ``trajectory`` to its occurrences (or its first ``first``) of three
    frames or more, each minus its mean frame (so where the person stood
    does not count). :func:`same_shapes` merges key motions within it of
    each other and ``verify_shape`` checks the training occurrences within a
    multiple of it, measured over all occurrences; recognition's unit
    (``shape_spreads_``) is measured over the first
    :data:`SPREAD_OCCURRENCES`. NaN with no such occurrence.

    Over all occurrences the spread does not depend on how the sessions are
    ordered: with sessions grouped by topic, a key motion's first eight can
    all be misreadings of another motion (the fourth vocabulary's
    figure-eight, seed 4: its first eight are zigzags at about one spread,
    its true figure-eights at 0.05-0.4), so two of its spreads kept the
    zigzags among its occurrences (docs/demo.md, "The spread over all
    occurrences").

    Parameters
    ----------
    trajectory : array_like, shape (L, D)
        The key motion's shape (the learner passes its exemplar).
    occurrences : sequence of Occurrence
        Its training occurrences.
    sessions : sequence of ndarray, each (T_i, D)
        The training sessions.
    first : int or None, default None
        Measure only the first this many occurrences (before those of two
        frames or fewer are left out); None: all.

    Returns
    -------
    float
    """
    if first is not None:
        if not isinstance(first, numbers.Integral) or isinstance(first, bool):
            raise InvalidTypeError(
                f"shape_spread's first must be a whole number or None, got {first!r} "
                f"({type(first).__name__})."
            )
        if first < 1:
            raise InvalidInputError(
                f"shape_spread's first must be 1 or more (how many occurrences to measure), "
                f"got {first}; pass None to measure all of them."
            )
    return _median_distance(_shape_distances(trajectory, list(occurrences)[:first], sessions))


def _shape_distances(
    trajectory: npt.ArrayLike, occurrences: Sequence[Occurrence], sessions: Sequence[FloatArray]
) -> FloatArray:
    """Each occurrence's DTW distance to ``trajectory``, both minus their mean frame.

    NaN for an occurrence of two frames or fewer, which has no shape to compare.
    """
    shape = _centred(trajectory)
    return np.array(
        [
            dtw_distance(shape, _centred(sessions[o.session][o.start : o.stop]))
            if o.stop - o.start > 2
            else math.nan
            for o in occurrences
        ],
        dtype=np.float64,
    )


def _median_distance(distances: FloatArray) -> float:
    """The median of ``distances`` that are not NaN; NaN when none is."""
    measured = distances[~np.isnan(distances)]
    return float(np.median(measured)) if measured.size else math.nan


#: A side of a :func:`shape_split` holds at least this many occurrences: a key
#: motion is a motion the person repeats, so one or two odd movements are not one.
MIN_SPLIT_SIDE = 3


def two_medoids(D: npt.ArrayLike) -> tuple[int, int, IntArray]:
    """The best split of ``n`` items in two around two medoids, by exhaustive search.

    The pair of items ``(i, j)``, ``i < j``, that minimises the summed distance
    of every item to the nearer of the two (2-medoids, Kaufman & Rousseeuw
    1990, found exactly: ``n (n - 1) / 2`` pairs), and every item's side: 1
    where it is nearer ``j`` than ``i`` (ties: ``i``'s side, 0). Ties between
    pairs go to the first in ``(i, j)`` order.

    Parameters
    ----------
    D : array_like, shape (n, n)
        Symmetric distances, zero on the diagonal; ``n >= 2``.

    Returns
    -------
    i, j : int
        The medoids.
    labels : ndarray of int, shape (n,)

    Examples
    --------
    >>> D = [[0, 1, 9, 9], [1, 0, 9, 9], [9, 9, 0, 2], [9, 9, 2, 0]]
    >>> i, j, labels = two_medoids(D)
    >>> (i, j), labels.tolist()
    ((0, 2), [0, 0, 1, 1])
    """
    A = np.asarray(D, dtype=np.float64)
    if A.ndim != 2 or A.shape[0] != A.shape[1] or A.shape[0] < 2:
        raise InvalidInputError(
            f"two_medoids needs a square matrix of distances of 2 items or more, got shape "
            f"{A.shape}."
        )
    n = len(A)
    i, j = np.triu_indices(n, k=1)
    costs = np.minimum(A[:, i], A[:, j]).sum(axis=0)
    best = int(np.argmin(costs))
    a, b = int(i[best]), int(j[best])
    return a, b, (A[:, b] < A[:, a]).astype(np.int64)


def mean_silhouette(D: npt.ArrayLike, labels: npt.ArrayLike) -> float:
    """The mean silhouette of a split of ``n`` items in two (Rousseeuw 1987).

    For item ``i``, ``a`` is its mean distance to the others on its side,
    ``b`` to those on the other side, and ``s_i = (b - a) / max(a, b)`` (0
    for the only item on its side); the result is the mean of ``s_i``, the
    value of ``sklearn.metrics.silhouette_score(D, labels,
    metric="precomputed")``, which the tests check it against.

    Parameters
    ----------
    D : array_like, shape (n, n)
        Symmetric distances, zero on the diagonal.
    labels : array_like of int, shape (n,)
        Every item's side, 0 or 1; both sides hold an item.

    Returns
    -------
    float
        In [-1, 1]: near 1, two tight groups far apart; near 0, no structure.

    Examples
    --------
    >>> D = [[0, 1, 9, 9], [1, 0, 9, 9], [9, 9, 0, 1], [9, 9, 1, 0]]
    >>> round(mean_silhouette(D, [0, 0, 1, 1]), 3)  # each item: (9 - 1) / 9
    0.889
    """
    A = np.asarray(D, dtype=np.float64)
    side = np.asarray(labels, dtype=np.int64)
    n = len(side)
    if A.shape != (n, n) or not set(side.tolist()) == {0, 1}:
        raise InvalidInputError(
            f"mean_silhouette needs an (n, n) matrix and n labels of both sides 0 and 1; got shape "
            f"{A.shape} and labels {sorted(set(side.tolist()))}."
        )
    values = np.zeros(n)
    for k in (0, 1):
        mine = side == k
        m = int(mine.sum())
        if m < 2:
            continue  # an only item on its side: 0
        a = A[np.ix_(mine, mine)].sum(axis=1) / (m - 1)
        b = A[np.ix_(mine, ~mine)].mean(axis=1)
        top = np.maximum(a, b)
        values[mine] = np.divide(b - a, top, out=np.zeros(m), where=top > 0)
    return float(values.mean())


def shape_split(
    occurrences: Sequence[Occurrence],
    sessions: Sequence[FloatArray],
    silhouette: float = 0.5,
) -> tuple[tuple[int, int], IntArray, float] | None:
    """Whether one key motion's occurrences are two shapes, and which is which.

    Two motions that share a stroke can be read with the same letters (the
    sixth vocabulary's rock is the ell's middle stroke three times over; a
    loop of the fourth's figure-eight is its zigzag), so one key motion's
    occurrences are both. Their shapes tell (``benchmarks/diagnose_mixed.py``):
    at most :data:`keymotion.alignment.MAX_TEMPLATE` of the occurrences of
    three frames or more, evenly spaced in time, each minus its mean frame,
    are split in two around two medoids (:func:`two_medoids`) by their DTW
    distances (:func:`keymotion.evaluation.dtw_distance`), and the split
    stands where its mean silhouette (Rousseeuw 1987) reaches ``silhouette``
    and either side holds at least :data:`MIN_SPLIT_SIDE` of them. 0.5 is
    where Kaufman & Rousseeuw's reading of the silhouette turns from "weak,
    could be artificial" to "a reasonable structure". Every occurrence then
    goes to the side of the nearer medoid (one of two frames or fewer, which
    has no shape, to the side of the more occurrences).

    Parameters
    ----------
    occurrences : sequence of Occurrence
        One key motion's training occurrences.
    sessions : sequence of ndarray, each (T_i, D)
        The training sessions.
    silhouette : float, default 0.5
        The mean silhouette a split needs, in (0, 1).

    Returns
    -------
    None where the occurrences are one shape (or fewer than
    ``2 * MIN_SPLIT_SIDE`` have one), else ``(medoids, labels, value)``:
    the two medoid occurrences (indices into ``occurrences``), every
    occurrence's side (0: the first medoid's) and the split's silhouette.
    """
    from .alignment import MAX_TEMPLATE

    shaped = [k for k, o in enumerate(occurrences) if o.n_frames > 2]
    if len(shaped) < 2 * MIN_SPLIT_SIDE:
        return None
    picks = np.unique(np.linspace(0, len(shaped) - 1, min(MAX_TEMPLATE, len(shaped))).round())
    chosen = [shaped[int(p)] for p in picks]

    def shape(k: int) -> FloatArray:
        o = occurrences[k]
        return _centred(sessions[o.session][o.start : o.stop])

    shapes = {k: shape(k) for k in shaped}
    D = _dtw_matrix([shapes[k] for k in chosen])
    a, b, labels = two_medoids(D)
    sides = np.bincount(labels, minlength=2)
    if sides.min() < MIN_SPLIT_SIDE:
        return None
    value = mean_silhouette(D, labels)
    if value < silhouette:
        return None
    medoids = (chosen[a], chosen[b])
    out = np.full(len(occurrences), int(np.argmax(sides)), dtype=np.int64)  # no shape: larger
    out[chosen] = labels  # compared already: the side of the nearer medoid
    for k in set(shaped) - set(chosen):
        near = [dtw_distance(shapes[k], shapes[m]) for m in medoids]
        out[k] = int(near[1] < near[0])
    return medoids, out, value
