"""Occurrences aligned to their key motion's trajectory by subsequence DTW (issue 6, item 1).

A keyword's letters say roughly where a key motion was performed, but the
letters of one motion are not spelled the same way every time: a pause inside
the motion adds a letter, a quick repetition drops one, and a motion whose two
halves read alike (a circle drawn in two arcs, a square in two strokes) is
found as its half. So an occurrence read from the letters can cover half of
the repetition, or start in the rest before it (docs/demo.md, "Aligned
occurrences"). The trajectory itself does not have that problem: dynamic time
warping (DTW) matches two repetitions of a motion whatever their pauses and
speed.

:func:`align_spans` therefore takes the key motion's *template*, the medoid of
its occurrences under DTW (:func:`medoid`), and looks for the template along
every session the key motion occurs in with subsequence DTW
(:func:`subsequence_dtw`, Müller 2015, §7.2): the matching function gives, for
every frame, the cheapest alignment of the whole template to a stretch of the
session ending there. The cheapest stretches, none overlapping another
(:func:`best_matches`), are the candidate repetitions. A candidate replaces the
occurrences it is anchored to, those it overlaps by at least half of the
shorter of the two, when it is at least as long as each of them. So:

- the letters still decide *whether* and *roughly where* the motion was
  performed: a candidate that no occurrence anchors is not one;
- the trajectory decides where it starts and stops: a half circle grows to the
  whole circle, an occurrence read out of phase (the end of one repetition and
  the start of the next) moves onto one repetition;
- an occurrence is never shortened (a template read from half motions cannot
  cut the whole ones that joining repeats found, ``join_repeats``), and none is
  lost: one that anchors no candidate stays as it was.

Nothing is thresholded, so nothing depends on the data's units beyond the
distance itself: frames are compared by their Euclidean distance over all
channels, which is right for positions (one unit); standardise channels of
different units first if one kind would dominate. The template is only as good
as the occurrences: where they are runs of several repetitions (positions with
15 mm of sensor noise, where stillness is lost in the noise), so is the
template, and its matches replace single repetitions with runs
(docs/demo.md, "Aligned occurrences", "Where it costs").

References
----------
M. Müller, *Fundamentals of Music Processing*, Springer 2015, §7.2.3
(subsequence DTW, step sizes (1, 1), (2, 1), (1, 2)).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TypeVar

import numpy as np
import numpy.typing as npt
from numba import njit

from ._types import FloatArray, IntArray
from .errors import InvalidInputError
from .evaluation import _as_motion, _dtw_matrix

__all__ = [
    "MAX_TEMPLATE",
    "align_spans",
    "align_to_template",
    "best_matches",
    "key_motion_template",
    "medoid",
    "medoid_occurrence",
    "subsequence_dtw",
]

Span = tuple[int, int, int]  # (session, start, stop), stop exclusive
K = TypeVar("K")

MAX_TEMPLATE = 60
"""At most this many occurrences, evenly spaced in time order, are compared to find
the medoid (the template, and the exemplar a key motion performs; the medoid needs
every pair: 1,770 DTW distances at 60)."""


@njit(cache=True)
def _matching_function(template, series):  # pragma: no cover - compiled
    m, n = template.shape[0], series.shape[0]
    d = template.shape[1]
    older = np.full(n, np.inf)  # row i - 2 of the accumulated cost
    prev = np.full(n, np.inf)  # row i - 1
    cur = np.full(n, np.inf)
    older_start = np.zeros(n, np.int64)
    prev_start = np.zeros(n, np.int64)
    cur_start = np.zeros(n, np.int64)
    for i in range(m):
        for j in range(n):
            c = 0.0
            for k in range(d):
                diff = template[i, k] - series[j, k]
                c += diff * diff
            c = math.sqrt(c)
            if i == 0:  # a match may start at any frame
                cur[j] = c
                cur_start[j] = j
                continue
            best = np.inf
            where = 0
            if j >= 1 and prev[j - 1] < best:
                best = prev[j - 1]
                where = prev_start[j - 1]
            if j >= 1 and i >= 2 and older[j - 1] < best:
                best = older[j - 1]
                where = older_start[j - 1]
            if j >= 2 and prev[j - 2] < best:
                best = prev[j - 2]
                where = prev_start[j - 2]
            cur[j] = best + c
            cur_start[j] = where
        older, prev, cur = prev, cur, older
        older_start, prev_start, cur_start = prev_start, cur_start, older_start
    return prev / m, prev_start


def subsequence_dtw(template: npt.ArrayLike, series: npt.ArrayLike) -> tuple[FloatArray, IntArray]:
    """Matching function of a template along a series (subsequence DTW).

    For every frame ``j`` of the series: the least cost of aligning the whole
    template to a stretch of the series that ends at ``j``, and where that
    stretch starts. Steps (1, 1), (2, 1) and (1, 2) (template, series) bound the
    warping: a match lasts between about half and twice the template's frames.
    The cost sums the Euclidean distance of every aligned pair of frames and
    is divided by the template's length ``m``, so it reads as a distance per
    frame in the data's units.

    Parameters
    ----------
    template : array_like, shape (m, D)
    series : array_like, shape (n, D)

    Returns
    -------
    cost : ndarray, shape (n,)
        ``inf`` where no match can end (the series is too short there).
    start : ndarray of int, shape (n,)
        First frame of the cheapest match ending at each frame.

    Examples
    --------
    >>> cost, start = subsequence_dtw([[1.0], [2.0]], [[0.0], [1.0], [1.0], [2.0], [0.0]])
    >>> int(np.argmin(cost)), int(start[np.argmin(cost)]), float(cost.min())
    (3, 2, 0.0)
    """
    q, x = _as_motion(template, "template"), _as_motion(series, "series")
    if q.shape[1] != x.shape[1]:
        raise InvalidInputError(
            f"template has {q.shape[1]} channels and series has {x.shape[1]}; "
            "DTW needs the same channels."
        )
    cost, start = _matching_function(q, x)
    return cost, start


@njit(cache=True)
def _greedy(cost, start):  # pragma: no cover - compiled
    n = cost.size
    taken = np.zeros(n, np.bool_)
    order = np.argsort(cost, kind="mergesort")
    starts = np.empty(n, np.int64)
    stops = np.empty(n, np.int64)
    k = 0
    for e in order:
        if not cost[e] < np.inf:
            break
        s = start[e]
        free = True
        for t in range(s, e + 1):
            if taken[t]:
                free = False
                break
        if not free:
            continue
        taken[s : e + 1] = True
        starts[k] = s
        stops[k] = e + 1
        k += 1
    return starts[:k], stops[:k]


def best_matches(cost: npt.ArrayLike, start: npt.ArrayLike) -> list[tuple[int, int]]:
    """Non-overlapping matches from a matching function, cheapest first.

    Parameters
    ----------
    cost, start : ndarray, shape (n,)
        From :func:`subsequence_dtw`.

    Returns
    -------
    list of (start, stop)
        Frames ``start .. stop - 1`` of each match, in the order they were
        taken (cheapest first; ties by end frame). Every frame with a finite
        cost ends a match unless that match overlaps a cheaper one.

    Examples
    --------
    >>> best_matches([np.inf, 0.5, 0.1, 0.7], [0, 0, 1, 3])
    [(1, 3), (3, 4)]
    """
    c = np.ascontiguousarray(cost, dtype=np.float64)
    s = np.ascontiguousarray(start, dtype=np.int64)
    if c.ndim != 1 or s.shape != c.shape:
        raise InvalidInputError(
            f"cost and start must be 1-D arrays of one length; got shapes {c.shape} and {s.shape}."
        )
    if np.any((s < 0) | (s > np.arange(c.size))):
        raise InvalidInputError("start[j] must lie in 0 .. j for every frame j.")
    a, b = _greedy(c, s)
    return list(zip(a.tolist(), b.tolist(), strict=True))


def medoid(segments: Sequence[npt.ArrayLike]) -> int:
    """Index of the segment with the least summed DTW distance to all others.

    Parameters
    ----------
    segments : sequence of array_like, each shape (T_i, D)
        At least one.

    Returns
    -------
    int
        Ties go to the first such segment.

    Examples
    --------
    >>> medoid([[[0.0], [1.0]], [[0.0], [1.0], [1.0]], [[5.0]]])  # 4.67 and 4.5 summed
    1
    """
    if len(segments) == 0:
        raise InvalidInputError("segments is empty; give at least one segment.")
    return int(np.argmin(_dtw_matrix(segments).sum(axis=1)))


def key_motion_template(
    sessions: Sequence[npt.ArrayLike], spans: Sequence[Span]
) -> FloatArray | None:
    """The template of one key motion: the medoid of its occurrences under DTW.

    Parameters
    ----------
    sessions : sequence of array_like, each shape (T_s, D)
    spans : sequence of (session, start, stop)
        The key motion's occurrences. Of those at least two frames long, at
        most :data:`MAX_TEMPLATE`, evenly spaced in time order, are compared.

    Returns
    -------
    ndarray, shape (m, D), or None
        A copy of the medoid occurrence's frames; None with fewer than two
        occurrences of two frames or more (nothing to compare).
    """
    frames = _sessions(sessions)
    usable = _usable(spans, frames)
    if len(usable) < 2:
        return None
    d, a, b = _medoid_span(usable, frames)
    return frames[d][a:b].copy()


def medoid_occurrence(
    sessions: Sequence[npt.ArrayLike], spans: Sequence[Span], *, centred: bool = False
) -> Span | None:
    """The occurrence with the least summed DTW distance to the others (:func:`medoid`).

    Parameters
    ----------
    sessions : sequence of array_like, each shape (T_s, D)
    spans : sequence of (session, start, stop)
        Occurrences of one key motion. Of those at least two frames long, at
        most :data:`MAX_TEMPLATE`, evenly spaced in time order, are compared.
    centred : bool, default False
        Compare the occurrences' shapes: each minus its own mean frame, so
        that where the person stood (a recording's offset, a slow drift) does
        not count as a difference of the motion. False compares the frames as
        they are, as the alignment template must (it is searched for along the
        sessions, in their coordinates).

    Returns
    -------
    (session, start, stop) or None
        The medoid (ties: the earliest); the only one with a single occurrence
        of two frames or more; None with none.

    Examples
    --------
    >>> X = np.c_[[0.0, 1, 2, 0, 0, 1, 2, 3, 0, 1, 2, 0]]
    >>> medoid_occurrence([X], [(0, 4, 8), (0, 0, 3), (0, 8, 11)])
    (0, 0, 3)
    """
    frames = _sessions(sessions)
    usable = _usable(spans, frames)
    return _medoid_span(usable, frames, centred) if usable else None


def _usable(spans: Sequence[Span], frames: Sequence[FloatArray]) -> list[Span]:
    """The spans, checked and in time order, of two frames or more."""
    return [s for s in _checked(spans, frames, "spans") if s[2] - s[1] >= 2]


def _medoid_span(
    usable: Sequence[Span], frames: Sequence[FloatArray], centred: bool = False
) -> Span:
    """The medoid of at most :data:`MAX_TEMPLATE` of ``usable``, evenly spaced in time."""
    picks = np.unique(np.linspace(0, len(usable) - 1, min(MAX_TEMPLATE, len(usable))).round())
    chosen = [usable[int(i)] for i in picks]
    segments = [frames[d][a:b] for d, a, b in chosen]
    if centred:
        segments = [x - x.mean(axis=0) for x in segments]
    return chosen[medoid(segments)]


def align_to_template(
    template: npt.ArrayLike, sessions: Sequence[npt.ArrayLike], spans: Sequence[Span]
) -> list[Span]:
    """One key motion's occurrences re-aligned to its template (module docstring).

    Parameters
    ----------
    template : array_like, shape (m, D)
        From :func:`key_motion_template` (or any motion of the sessions' channels).
    sessions : sequence of array_like, each shape (T_s, D)
    spans : sequence of (session, start, stop)
        The key motion's occurrences, ``stop`` exclusive.

    Returns
    -------
    list of (session, start, stop)
        In time order. Every input span lies under an output span or is one
        (none is lost), and an output span that is not an input span is at
        least as long as every input span it replaced.
    """
    frames = _sessions(sessions)
    q = _as_motion(template, "template")
    if q.shape[1] != frames[0].shape[1]:
        raise InvalidInputError(
            f"template has {q.shape[1]} channels and the sessions {frames[0].shape[1]}; "
            "DTW needs the same channels."
        )
    occ = _checked(spans, frames, "spans")
    result: list[Span] = []
    for d in sorted({s[0] for s in occ}):
        mine = [(a, b) for s, a, b in occ if s == d]
        found: list[tuple[int, int]] = []
        replaced: set[int] = set()
        for match in best_matches(*subsequence_dtw(q, frames[d])):
            anchors = _anchored(match, mine)
            if anchors and match[1] - match[0] >= max(mine[i][1] - mine[i][0] for i in anchors):
                found.append(match)
                replaced.update(anchors)
        kept = [
            span
            for i, span in enumerate(mine)
            if i not in replaced and not any(min(span[1], q_) > max(span[0], p) for p, q_ in found)
        ]
        result += [(d, a, b) for a, b in found + kept]
    return sorted(result)


def align_spans(
    sessions: Sequence[npt.ArrayLike], spans: Mapping[K, Sequence[Span]]
) -> dict[K, list[Span]]:
    """Every key motion's occurrences re-aligned to its own template.

    :func:`key_motion_template` then :func:`align_to_template` for each key;
    a key motion without a template (fewer than two occurrences of two frames
    or more) keeps its spans, sorted.

    Parameters
    ----------
    sessions : sequence of array_like, each shape (T_s, D)
    spans : mapping key -> sequence of (session, start, stop)

    Returns
    -------
    dict key -> list of (session, start, stop)
    """
    frames = _sessions(sessions)
    out: dict[K, list[Span]] = {}
    for key, given in spans.items():
        template = key_motion_template(frames, given)
        out[key] = (
            _checked(given, frames, "spans")
            if template is None
            else align_to_template(template, frames, given)
        )
    return out


def _sessions(sessions: Sequence[npt.ArrayLike]) -> list[FloatArray]:
    if isinstance(sessions, np.ndarray) and sessions.ndim == 2:
        raise InvalidInputError(
            f"sessions is one array of shape {sessions.shape}; pass a list of recordings: [X]."
        )
    frames = [_as_motion(x, f"sessions[{i}]") for i, x in enumerate(sessions)]
    if not frames:
        raise InvalidInputError("sessions is empty; give the recordings the spans index.")
    channels = sorted({f.shape[1] for f in frames})
    if len(channels) > 1:
        raise InvalidInputError(
            f"the sessions have different numbers of channels ({channels}); they must share them."
        )
    return frames


def _checked(spans: Sequence[Span], frames: Sequence[FloatArray], what: str) -> list[Span]:
    out = sorted((int(d), int(a), int(b)) for d, a, b in spans)
    for d, a, b in out:
        if not (0 <= d < len(frames) and 0 <= a < b <= len(frames[d])):
            raise InvalidInputError(
                f"{what} holds {(d, a, b)}, which is not inside the {len(frames)} sessions; "
                "expected (session, start, stop) with 0 <= start < stop <= that session's length."
            )
    return out


def _anchored(match: tuple[int, int], spans: Sequence[tuple[int, int]]) -> list[int]:
    """Indices of the spans a match overlaps by at least half of the shorter of the two."""
    a, b = match
    out = []
    for i, (p, q) in enumerate(spans):
        overlap = min(b, q) - max(a, p)
        if overlap > 0 and 2 * overlap >= min(b - a, q - p):
            out.append(i)
    return out
