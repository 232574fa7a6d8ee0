"""How long a still must last to be a rest, chosen from the data (``split_rest="auto"``).

A person pauses inside a motion (a turning point, a via point) and rests
between motions; only the rests end an occurrence. The cut's rest
(:func:`choose_rest`) is the one at which every keyword's occurrences are most
alike in length, the bouts' (:func:`choose_bout_rest`) the one at which every
key motion's whole movements are, and :func:`still_gap` is the gap between
the person's pauses and rests that bounds both.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from . import movement as _movement
from ._types import FloatArray, Letters
from .chunking import ChunkExtraction
from .documents import Document
from .errors import InvalidInputError
from .keywords import Extraction
from .movement import cut_at_rests, inner_stills, movement_speed
from .occurrences import Occurrence, Token, _rest_floors, _spelling_tokens

__all__ = ["choose_bout_rest", "choose_rest", "duration_spread", "still_gap"]


def choose_rest(
    extraction: Extraction | ChunkExtraction,
    documents: Sequence[Document],
    sessions: Sequence[FloatArray],
    trim: float,
    trim_window: int,
    variants: Mapping[Letters, Sequence[Letters]] | None = None,
    *,
    shortest: int = 2,
    within_se: bool = False,
    longest: int | None = None,
) -> tuple[int, FloatArray]:
    """The shortest rest, in frames, that makes each keyword's occurrences most alike in length.

    Repetitions of a key motion take about as long as each other. A rest
    threshold ``N`` below the person's pauses cuts motions into strokes at
    their turning points; one above their rests joins repetitions into runs of
    two or three. Each of the candidates ``N >= shortest`` is tried (occurrences cut
    at still runs of ``N`` frames or more and joined across ``N - 1`` or fewer,
    as ``split_rest=N, join_gap=N - 1``), and the one with the smallest
    :func:`duration_spread` is kept (ties: the shortest; with ``within_se``, the
    shortest whose spread is within one standard error of the smallest). The candidates are
    ``shortest`` and the values at which the occurrences can change: one more than the
    length of a still run inside a trimmed occurrence (from there on it is not
    cut) and one more than the gap between a keyword's consecutive occurrences
    (from there on they are joined). No time scale is assumed.

    Parameters
    ----------
    extraction, documents :
        A fitted learner's ``extraction_`` and ``documents_``.
    sessions : list of ndarray, each (T_i, D)
        The training sessions.
    trim : float in (0, 1)
        Still means slower than ``trim`` times the occurrence's peak speed.
    trim_window : int
        Frames of the moving average before the speed is taken.
    variants : dict keyword -> spellings, optional
        As :func:`keymotion.variants.keyword_variants` gives (``variants_``); None: every
        keyword alone.
    shortest : int >= 2, default 2
        The shortest candidate. The learner passes ``trim_window`` (at least 2;
        :data:`keymotion.pipeline.REST_FLOOR_AT_WINDOW`): shorter stills are turning points
        smoothed by the window. ``benchmarks/bench_rest_floor.py`` compares both.
    within_se : bool, default False
        The one-standard-error rule (Breiman et al. 1984, *Classification and
        Regression Trees*; Hastie et al., *The Elements of Statistical Learning*,
        7.10): the shortest candidate whose spread is at most the smallest plus that
        spread's standard error (:func:`_log_spread_se`, the keywords' sds taken as
        independent), so that a minimum no deeper than the curve's noise does not
        move the rest (:data:`keymotion.pipeline.REST_WITHIN_SE`).
    longest : int >= shortest, optional
        The longest candidate. The learner passes the gap between the person's
        pauses and rests (:func:`still_gap`, :data:`keymotion.pipeline.CUT_WITHIN_GAP`): a still
        that long is a rest, and a longer rest would join repetitions across it.

    Returns
    -------
    rest : int
        The chosen ``split_rest`` (0 when no keyword has two occurrences).
    curve : ndarray, shape (n_candidates, 2)
        Every candidate and its spread, in increasing order of the candidate.
    """
    speeds = [movement_speed(X, trim_window) for X in sessions]
    spelled = _spelling_tokens(extraction, documents, speeds, trim)
    # The spread needs only frame spans: each keyword's tokens, grouped and in time order
    # as _assemble puts them, with their still runs; each candidate then cuts and joins
    # them as _split_tokens and _join_tokens would (a test checks it against them).
    groups = {kw: (kw,) for kw in spelled} if variants is None else variants
    base = [
        sorted(
            (
                (o.session, o.start, o.stop, inner_stills(speeds[o.session], o.start, o.stop, trim))
                for kw in spellings
                for o in (t.occurrence for t in spelled[kw])
            ),
            key=lambda item: item[:3],
        )
        for spellings in groups.values()
    ]
    # the occurrences change where a still run stops being cut (its length + 1) or a gap
    # starts being joined (the gap + 1)
    if isinstance(shortest, bool) or not isinstance(shortest, int | np.integer) or shortest < 2:
        raise InvalidInputError(
            f"shortest must be an integer number of frames >= 2, got {shortest!r}."
        )
    if longest is not None and (
        isinstance(longest, bool) or not isinstance(longest, int | np.integer) or longest < shortest
    ):
        raise InvalidInputError(
            f"longest must be None or an integer number of frames >= shortest ({shortest}), "
            f"got {longest!r}."
        )
    top = math.inf if longest is None else int(longest)
    candidates = {int(shortest)}
    candidates |= {q - p + 1 for items in base for *_, runs in items for p, q in runs}
    for items in base:
        for (d, _, stop, _), (e, start, _, _) in zip(items, items[1:], strict=False):
            if d == e:
                candidates.add(start - stop + 1)
    grid = sorted(c for c in candidates if shortest <= c <= top)

    def joined_lengths(
        items: list[tuple[int, int, int, list[tuple[int, int]]]], n: int
    ) -> list[int]:
        pieces = sorted(
            (d, a, b) for d, s, e, runs in items for a, b in cut_at_rests(s, e, runs, n)
        )
        lengths, last = [], None
        for d, a, b in pieces:
            if last is not None and d == last[0] and a <= last[2] + n - 1:
                last[2] = max(last[2], b)
                continue
            if last is not None:
                lengths.append(last[2] - last[1])
            last = [d, a, b]
        return lengths if last is None else [*lengths, last[2] - last[1]]

    def spread_at(n: int) -> tuple[float, float]:
        return _log_spread_se(joined_lengths(items, n) for items in base)

    spread, se = np.array([spread_at(n) for n in grid], dtype=np.float64).reshape(-1, 2).T
    curve = np.array([grid, spread], dtype=np.float64).T.reshape(-1, 2)
    if not np.isfinite(spread).any():
        return 0, curve
    tolerance = float(se[int(np.nanargmin(spread))]) if within_se else 0.0
    return _shortest_within(curve, tolerance), curve


def _shortest_within(curve: FloatArray, tolerance: float) -> int:
    """The first candidate of ``curve`` whose value is at most the smallest plus ``tolerance``.

    ``curve`` is (n, 2): candidates in increasing order and their values (NaN:
    none). With ``tolerance`` 0 this is the smallest value's candidate, the
    shortest on ties. Raises ``ValueError`` when no value is finite.
    """
    values = curve[:, 1]
    finite = np.isfinite(values)
    if not finite.any():
        raise ValueError("the curve has no finite value")
    best = float(values[finite].min())
    return int(curve[int(np.flatnonzero(finite & (values <= best + tolerance))[0]), 0])


def duration_spread(tokens: Mapping[Letters, Sequence[Token | Occurrence]]) -> float:
    """How unlike in length each keyword's occurrences are: the criterion of ``split_rest="auto"``.

    The mean over keywords with at least two occurrences of the standard
    deviation of their occurrences' log lengths (frames). NaN with no such
    keyword.
    """
    return _log_spread(
        [(t.occurrence if isinstance(t, Token) else t).n_frames for t in toks]
        for toks in tokens.values()
    )


def _log_spread(lengths: Iterable[Sequence[int]]) -> float:
    """Mean over the length lists with two or more entries of their log lengths' sd."""
    return _log_spread_se(lengths)[0]


def _log_spread_se(lengths: Iterable[Sequence[int]]) -> tuple[float, float]:
    """:func:`_log_spread` and its standard error (NaN, NaN with no list of two or more).

    The sd ``s`` of ``n`` log lengths has the large-sample standard error
    ``s / sqrt(2 (n - 1))`` of a normal sample's sd, and a mean of ``K``
    independent ones ``sqrt(sum of their squares) / K``.
    """
    logs = [np.log(np.asarray(n, dtype=np.float64)) for n in lengths if len(n) >= 2]
    if not logs:
        return float("nan"), float("nan")
    sds = np.array([x.std() for x in logs])
    sizes = np.array([x.size for x in logs], dtype=np.float64)
    se = float(np.sqrt(np.sum(sds**2 / (2.0 * (sizes - 1.0))))) / len(logs)
    return float(sds.mean()), se


def still_gap(
    speeds: Sequence[FloatArray], trim: float, floor: float = 0.0, shortest: int = 1
) -> int:
    """The still that separates a person's pauses from their rests, in frames.

    Every still run of the sessions with moving frames on both sides
    (:func:`keymotion.movement.still_frames` at ``trim`` times the session's
    99th percentile of speed, at least ``floor``) is a pause inside a motion or
    a rest between motions, and the two kinds are two modes of the runs'
    durations. The gap is Otsu's (1979) threshold on the log durations: the
    split that maximises the between-class variance, returned as the shortest
    duration above it. A person who pauses long inside a motion (0.2-0.8 s on
    the simulated tutor's slower person, rests of 1-4 s) has a gap of about
    20-25 frames at 25 Hz; the default person's (pauses 0.1-0.4 s, rests
    0.5-2.5 s) is about 11-13.

    Parameters
    ----------
    speeds : list of ndarray, each (T_i,)
        Every session's speed (:func:`keymotion.movement.movement_speed`).
    trim : float in (0, 1)
        Still means slower than this fraction of the session's fast movements.
    floor : float >= 0, default 0
        And slower than this speed (``trim_floor_`` where the sensor is noisy).
    shortest : int >= 1, default 1
        Runs shorter than this are left out. Stills of a few frames are also
        where a motion turns (a third kind, shorter than pauses, common in
        up-down and wave motions), and where they outnumber the pauses the split
        falls between them and everything else (5-8 frames on the slower person's
        paper and alternative vocabularies). :data:`keymotion.pipeline.CUT_WITHIN_GAP` passes the
        cut's shortest rest, the speed's window, below which a still is a
        turning point smoothed by the window (:data:`keymotion.pipeline.REST_FLOOR_AT_WINDOW`).

    Returns
    -------
    int
        Frames; 0 where the runs have fewer than two distinct durations.

    Examples
    --------
    >>> v = np.ones(200)
    >>> for a, n in [(10, 3), (20, 4), (30, 5), (40, 4), (60, 30), (100, 40), (150, 35)]:
    ...     v[a : a + n] = 0.0
    >>> still_gap([v], 0.05)
    30

    Six one-frame turning points, three pauses, three rests: over all the runs
    the split falls between the turning points and the rest; without them,
    between the pauses and the rests.

    >>> v = np.ones(400)
    >>> for a in range(10, 70, 10):
    ...     v[a] = 0.0
    >>> for a, n in [(70, 5), (90, 6), (110, 5), (130, 30), (200, 40), (300, 35)]:
    ...     v[a : a + n] = 0.0
    >>> still_gap([v], 0.05), still_gap([v], 0.05, shortest=3)
    (5, 30)
    """
    if isinstance(shortest, bool) or not isinstance(shortest, int | np.integer) or shortest < 1:
        raise InvalidInputError(
            f"shortest must be an integer number of frames >= 1, got {shortest!r}."
        )
    durations = [np.zeros(0, np.intp)]
    for v in speeds:
        if v.size == 0:
            continue
        threshold = max(trim * float(np.percentile(v, 99)), floor)
        runs = _movement._runs(_movement.still_frames(v, threshold))
        inner = runs[(runs[:, 0] > 0) & (runs[:, 1] < v.size)]
        lengths = inner[:, 1] - inner[:, 0]
        durations.append(lengths[lengths >= shortest])
    d = np.sort(np.log(np.concatenate(durations)))
    if np.unique(d).size < 2:
        return 0
    n = d.size
    k = np.arange(1, n)  # the first k durations below the split
    csum = np.cumsum(d)
    below, above = csum[:-1] / k, (csum[-1] - csum[:-1]) / (n - k)
    between = k * (n - k) * (below - above) ** 2
    between[d[1:] == d[:-1]] = -1.0  # split only between distinct durations
    return int(round(np.exp(d[int(np.argmax(between)) + 1])))


def choose_bout_rest(
    occurrences: Mapping[Letters, Sequence[Occurrence]],
    speeds: Sequence[FloatArray],
    trim: float,
    shortest: int,
) -> tuple[int, FloatArray]:
    """The rest that makes each keyword's bouts, its whole movements, most alike in length.

    :func:`choose_rest` picks the rest that cuts the keywords' occurrences, on
    the occurrences themselves. Where a person pauses long inside a motion a
    keyword often reads one stroke, its occurrences are alike in length at any
    rest, and the curve is flat. Here every rest ``N >= shortest`` is tried on
    the bouts instead (:func:`keymotion.occurrences.bout_occurrences` at ``N``): the whole movements
    are alike in length when ``N`` is above the pauses and below the rests,
    and vary when ``N`` cuts movements into strokes or joins repetitions into
    runs. The one with the smallest spread (:func:`duration_spread`; ties: the
    shortest) is kept. As ``N`` grows, bouts join and become fewer; once a
    longer ``N`` makes them more numerous again, stills that long are too rare
    to bound them and a bout falls back to its occurrence where it finds none
    (:func:`keymotion.movement.movement_bout`), so the search stops at the
    first candidate with more bouts than the one before. The candidates are
    ``shortest`` and the values at which a bout can change: one more than the
    length of a rest that bounds it at some ``N``.

    Parameters
    ----------
    occurrences : dict keyword -> list of Occurrence
        The keywords' occurrences before they become bouts (cut, joined and
        aligned).
    speeds : list of ndarray, each (T_i,)
        Every session's speed (:func:`keymotion.movement.movement_speed`).
    trim : float in (0, 1)
        Still means slower than ``trim`` times the occurrence's peak speed.
    shortest : int >= 1
        The shortest candidate: the rest that cut the occurrences
        (``split_rest_``), since a bout that ended at a shorter still would
        end inside a cut piece's pause.

    Returns
    -------
    rest : int
        The bouts' rest (``bout_rest_``).
    curve : ndarray, shape (n_candidates, 3)
        Every candidate searched, its spread and its number of bouts, in
        increasing order of the candidate.
    """
    if isinstance(shortest, bool) or not isinstance(shortest, int | np.integer) or shortest < 1:
        raise InvalidInputError(
            f"shortest must be an integer number of frames >= 1, got {shortest!r}."
        )
    floors = _rest_floors(speeds)
    items = [(kw, o) for kw, occ in occurrences.items() for o in occ]
    if not items:
        return int(shortest), np.zeros((0, 3))
    # every occurrence's candidate rests on each side, nearest first, as the running
    # maximum of their lengths: at rest N the bout's side is the first with length >= N
    sides: list[tuple[np.ndarray, ...] | None] = []
    for _, o in items:
        seg = speeds[o.session][o.start : o.stop]
        peak = float(seg.max()) if seg.size else 0.0
        if not peak > 0.0:
            sides.append(None)
            continue
        still = _movement.still_frames(speeds[o.session], max(trim * peak, floors[o.session]))
        runs = _movement._runs(still)
        before, after = runs[runs[:, 0] < o.start][::-1], runs[runs[:, 1] > o.stop]
        sides.append(
            (np.maximum.accumulate(before[:, 1] - before[:, 0]), before[:, 1],
             np.maximum.accumulate(after[:, 1] - after[:, 0]), after[:, 0])
        )  # fmt: skip
    changes = {int(shortest)}
    for side in sides:
        if side is not None:
            changes |= {int(n) + 1 for n in np.concatenate([side[0], side[2]])}
    grid = sorted(n for n in changes if n >= shortest)

    # all occurrences at once: each side's candidates padded to one width (lengths with
    # +inf, so that the number of lengths below N is the index of the first >= N)
    width = max((max(sd[0].size, sd[2].size) for sd in sides if sd is not None), default=0)
    shape = (len(items), width + 1)
    lb, la = np.full(shape, np.inf), np.full(shape, np.inf)
    eb, sa = np.zeros(shape, np.int64), np.zeros(shape, np.int64)
    for i, sd in enumerate(sides):
        if sd is not None:
            lb[i, : sd[0].size], eb[i, : sd[1].size] = sd[0], sd[1]
            la[i, : sd[2].size], sa[i, : sd[3].size] = sd[2], sd[3]
    keyword = {kw: i for i, kw in enumerate(occurrences)}
    kw_id = np.array([keyword[kw] for kw, _ in items])
    session = np.array([o.session for _, o in items])
    start = np.array([o.start for _, o in items])
    stop = np.array([o.stop for _, o in items])
    index = np.arange(len(items))

    def bouts_at(n: int) -> tuple[int, list[list[int]]]:
        """The number of bouts at rest ``n`` and every keyword's bout lengths (as _union)."""
        i, j = (lb < n).sum(axis=1), (la < n).sum(axis=1)
        a = np.where(lb[index, i] < np.inf, np.minimum(start, eb[index, i]), start)
        b = np.where(la[index, j] < np.inf, np.maximum(stop, sa[index, j]), stop)
        order = np.lexsort((b, a, session, kw_id))
        k, d, a, b = kw_id[order], session[order], a[order], b[order]
        segment = np.concatenate([[0], np.cumsum((k[1:] != k[:-1]) | (d[1:] != d[:-1]))])
        offset = segment * (int(b.max()) + 1)  # a running maximum of b within each segment
        reach = np.maximum.accumulate(b + offset) - offset
        new = np.ones(len(a), bool)
        new[1:] = (segment[1:] != segment[:-1]) | (a[1:] >= reach[:-1])
        first = np.flatnonzero(new)
        last = np.append(first[1:], len(a)) - 1
        lengths: list[list[int]] = [[] for _ in occurrences]
        for kw, length in zip(k[first], reach[last] - a[first], strict=True):
            lengths[kw].append(int(length))
        return int(first.size), lengths

    rows: list[tuple[int, float, int]] = []
    for n in grid:
        count, lengths = bouts_at(n)
        if rows and count > rows[-1][2]:
            break
        rows.append((n, _log_spread(lengths), count))
    curve = np.array(rows, dtype=np.float64).reshape(-1, 3)
    finite = np.isfinite(curve[:, 1])
    if not finite.any():
        return int(shortest), curve
    return int(curve[int(np.argmin(np.where(finite, curve[:, 1], np.inf))), 0]), curve
