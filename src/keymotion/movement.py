"""Movement onset and offset: trim a key motion's occurrence to the part that moves.

A keyword's letters often begin or end with a rest state (the paper's own
keywords do: ``[7, 9, 0, 5, 3, 0, 7]``), and a letter's run lasts as long as
the state does, so the frames of an occurrence can include the whole rest
before or after the motion, seconds of it. Kinematic analysis marks where a
movement starts and stops by its speed: onset is the first frame whose speed
reaches a fixed fraction of the movement's peak speed (5 or 10 % is usual),
offset the last. :func:`trim_span` does that at the two ends of one
occurrence, after :func:`movement_speed` has smoothed the noise out of the
speed. :func:`split_span` cuts an occurrence where the hand rests inside it,
still for at least a given number of frames: two movements with a rest
between them, not a pause within one. A rest ends only where the speed
reaches twice the still threshold (:data:`STILL_HYSTERESIS`, a Schmitt
trigger), so the tremor and sensor noise of a resting hand, which brush the
threshold of a small movement now and then, do not break one rest into many
short pauses. :func:`movement_bout` goes the other way: it extends an
occurrence outwards to the rests before and after it, the whole movement from
rest to rest that the occurrence is part of (a gesture unit).
:func:`rest_posture` is where the hand rests at every frame, from its long
rests: positions less it are motion relative to the rest posture, wherever the
person stands (``SARM(rest_anchor=...)``).

The channels are compared in their own units (the speed is the Euclidean norm
of the frame-to-frame change over all channels), which is right for
positions; with channels of different units, standardise them first if one
kind would dominate.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from ._types import FloatArray
from .errors import InvalidInputError, InvalidTypeError

__all__ = [
    "POSITION_TRIM",
    "STILL_HYSTERESIS",
    "cut_at_rests",
    "still_noise",
    "inner_stills",
    "movement_bout",
    "movement_speed",
    "rest_posture",
    "split_span",
    "still_frames",
    "trim_span",
]

POSITION_TRIM = 0.05
"""Onset/offset fraction for position data (markers, keypoints): 5 % of the peak
speed, the usual kinematic convention. ``keymotion demo`` uses it; on IMU data
(physio-pted) trimming by this speed lowers motif F1 (docs/benchmarks.md)."""

STILL_HYSTERESIS = 2.0
"""A still run inside an occurrence (:func:`inner_stills`) starts below the still
threshold and lasts until the speed reaches this multiple of it. With the
5 % threshold a resting hand is moving again at 10 % of the peak speed: the
two fractions kinematic studies use for onset. Without it, a small gesture's
rests (the 80 mm beckon's peak is about 17 mm per frame, its threshold under
1 mm) are broken by single frames of tremor and are no longer rests
(docs/demo.md, "Rests that noise breaks")."""


def movement_speed(X: npt.ArrayLike, window: int = 5) -> FloatArray:
    """Speed of a recording per frame, after a centred moving average.

    Parameters
    ----------
    X : array_like, shape (T, D)
        A recording, time first.
    window : int, default 5
        Frames of the centred moving average applied to ``X`` first (odd
        windows are centred exactly; the ends repeat the edge frames). At
        25 Hz, 5 frames are 0.2 s: sensor noise averages out, a gesture's
        speed profile (about 1 s) keeps its shape.

    Returns
    -------
    ndarray, shape (T,)
        ``speed[t] = ||S[t] - S[t-1]||`` for the smoothed ``S``; ``speed[0]``
        repeats ``speed[1]`` (0 for a single frame).

    Examples
    --------
    >>> X = np.c_[np.r_[np.zeros(5), np.arange(5.0), np.full(5, 4.0)]]
    >>> movement_speed(X, window=1).tolist()
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    """
    check_window(window)
    A = np.asarray(X, dtype=np.float64)
    if A.ndim != 2 or A.shape[0] == 0:
        raise InvalidInputError(
            f"X must be a (T, D) array with T >= 1, got shape {A.shape}; pass one recording, "
            "time first."
        )
    T = A.shape[0]
    if window > 1:
        left = (window - 1) // 2
        padded = np.concatenate(
            [np.repeat(A[:1], left, 0), A, np.repeat(A[-1:], window - 1 - left, 0)]
        )
        csum = np.concatenate([np.zeros((1, A.shape[1])), np.cumsum(padded, axis=0)])
        A = (csum[window:] - csum[:-window]) / window
    speed = np.zeros(T)
    if T > 1:
        speed[1:] = np.linalg.norm(np.diff(A, axis=0), axis=1)
        speed[0] = speed[1]
    return speed


def still_noise(sessions: Sequence[npt.ArrayLike], fraction: float, window: int = 5) -> float:
    """The white noise whose frame-to-frame change is as large as a still hand's, per channel.

    A frame is still when its speed is below ``fraction`` of the movement's peak
    speed (:func:`trim_span`; 5 % is the kinematic convention). Taking a
    session's peak as its 99th percentile of :func:`movement_speed` (robust to
    sensor noise, which the moving average removes) and the median over the
    sessions, this returns ``fraction * peak / sqrt(D)``: the standard deviation
    per channel of a white noise whose root-mean-square size over the ``D``
    channels is the still threshold. Used as ``SARM(noise_floor=...)`` it keeps
    the model from resolving changes the method itself calls still
    (``KeyMotionLearner(noise_floor="auto")``).

    Parameters
    ----------
    sessions : list of array_like, each shape (T_i, D)
    fraction : float in (0, 1)
    window : int, default 5
        :func:`movement_speed`'s moving average.

    Returns
    -------
    float
        In the data's units (e.g. mm); 0 if nothing moves.

    Examples
    --------
    >>> t = np.arange(100.0)
    >>> X = np.c_[t, np.zeros(100)]  # 1 unit per frame along x, in 2 channels
    >>> round(still_noise([X], 0.05), 4)  # 5 % of 1, over sqrt(2)
    0.0354
    """
    check_fraction(fraction, "fraction")
    if not len(sessions):
        raise InvalidInputError("sessions is empty; give at least one recording.")
    peaks, channels = [], set()
    for i, X in enumerate(sessions):
        if not np.all(np.isfinite(np.asarray(X, dtype=np.float64))):
            raise InvalidInputError(f"session {i} contains NaN or inf; drop or fill those frames.")
        speed = movement_speed(X, window)
        peaks.append(float(np.percentile(speed, 99)))
        channels.add(np.asarray(X).shape[1])
    if len(channels) != 1:
        raise InvalidInputError(
            f"the sessions have {sorted(channels)} channels; give recordings of the same channels."
        )
    return float(fraction) * float(np.median(peaks)) / math.sqrt(channels.pop())


def trim_span(
    speed: FloatArray,
    start: int,
    stop: int,
    fraction: float,
    *,
    head: int | None = None,
    tail: int | None = None,
    head_floor: float = 0.0,
    tail_floor: float = 0.0,
) -> tuple[int, int]:
    """Frames ``[onset, offset)`` of the occurrence ``[start, stop)`` that move.

    Only the first and the last letter's runs are trimmed: the inner letters
    are the motion, pauses included (an up-down stops at its top). Onset is
    the frame after the last still frame of the head run ``[start, head)``,
    offset the first still frame of the tail run ``[tail, stop)``; a frame is
    still when its speed is below ``fraction`` of the occurrence's peak
    speed. So a rest letter that ends a keyword is cut where the hand comes
    to rest, even when the next movement starts before its run ends.

    Parameters
    ----------
    speed : ndarray, shape (T,)
        From :func:`movement_speed`.
    start, stop : int
        The occurrence, frames ``start .. stop - 1``.
    fraction : float in (0, 1)
        Still means a speed below ``fraction * max(speed[start:stop])``.
    head, tail : int, optional
        End of the first letter's run and start of the last letter's run
        (default: the middle of the span for both).
    head_floor, tail_floor : float >= 0, default 0
        In the first (last) letter's run, still means a speed below
        ``max(fraction * peak, head_floor)`` (``tail_floor``): a resting
        hand's own speed, which sensor noise sets. A rest letter's run is
        trimmed where the speed rises out of the rest's noise
        (:data:`keymotion.occurrences.TRIM_REST_AT_FLOOR`).

    Returns
    -------
    (int, int)
        The trimmed span, never empty and never outside ``[start, stop)``;
        the span itself if it does not move at all.

    Examples
    --------
    >>> v = np.array([0.0, 0.1, 2.0, 4.0, 0.0, 3.0, 0.2, 0.0, 1.0])
    >>> trim_span(v, 0, 9, 0.1, head=3, tail=6)  # the pause at 4 is inside
    (2, 6)
    """
    seg = speed[start:stop]
    if seg.size == 0:
        return start, stop
    peak = float(seg.max())
    if not peak > 0.0:
        return start, stop
    mid = (start + stop) // 2
    head = mid if head is None else min(max(head, start), stop)
    tail = mid if tail is None else min(max(tail, start), stop)
    threshold = fraction * peak
    before = np.flatnonzero(speed[start:head] < max(threshold, head_floor))
    onset = start + int(before[-1]) + 1 if before.size else start
    after = np.flatnonzero(speed[tail:stop] < max(threshold, tail_floor))
    offset = tail + int(after[0]) if after.size else stop
    if offset <= onset:
        return start, stop
    return onset, offset


def split_span(
    speed: FloatArray, start: int, stop: int, fraction: float, rest: int
) -> list[tuple[int, int]]:
    """The movements of the occurrence ``[start, stop)``, cut at the rests inside it.

    A rest is a run of at least ``rest`` still frames (:func:`still_frames`
    at ``fraction`` of the occurrence's peak speed: from below that fraction
    until the speed reaches :data:`STILL_HYSTERESIS` times it) with moving
    frames on both sides. Shorter still runs are pauses within a
    movement and stay inside it; still frames at the ends are left to
    :func:`trim_span`. The rests are dropped and what lies between them is
    returned.

    Parameters
    ----------
    speed : ndarray, shape (T,)
        From :func:`movement_speed`.
    start, stop : int
        The occurrence, frames ``start .. stop - 1``.
    fraction : float in (0, 1)
        Still means a speed below ``fraction * max(speed[start:stop])``.
    rest : int >= 1
        The shortest still run that separates two movements, in frames.

    Returns
    -------
    list of (int, int)
        ``[a, b)`` spans in time order, never empty, covering every frame of
        ``[start, stop)`` but the rests; ``[(start, stop)]`` when there is no
        rest inside.

    Examples
    --------
    >>> v = np.array([1.0, 2.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 2.0, 1.0])
    >>> split_span(v, 0, 10, 0.1, rest=3)  # the pause at 2-3 is inside a movement
    [(0, 5), (8, 10)]
    >>> split_span(v, 0, 10, 0.1, rest=4)
    [(0, 10)]
    """
    return cut_at_rests(start, stop, inner_stills(speed, start, stop, fraction), rest)


def cut_at_rests(
    start: int, stop: int, stills: Sequence[tuple[int, int]], rest: int
) -> list[tuple[int, int]]:
    """``[start, stop)`` without the still runs ``stills`` that last ``rest`` frames or more.

    ``stills`` are in time order and inside the span (:func:`inner_stills`),
    so the pieces are never empty.

    Examples
    --------
    >>> cut_at_rests(0, 10, [(2, 4), (5, 8)], rest=3)
    [(0, 5), (8, 10)]
    """
    rests = [x for a, b in stills if b - a >= rest for x in (a, b)]
    bounds = [start, *rests, stop]
    return list(zip(bounds[::2], bounds[1::2], strict=True))


def still_frames(speed: FloatArray, threshold: float) -> npt.NDArray[np.bool_]:
    """Which frames are still, with hysteresis: a Schmitt trigger on the speed.

    A frame below ``threshold`` is still; a frame at or above
    ``STILL_HYSTERESIS * threshold`` moves; a frame in between keeps the state
    of the frame before it (moving before any frame has decided).

    Parameters
    ----------
    speed : ndarray, shape (T,)
    threshold : float > 0

    Returns
    -------
    ndarray of bool, shape (T,)

    Examples
    --------
    >>> v = np.array([0.5, 3.0, 0.5, 1.5, 0.5, 2.5, 1.5, 0.5])
    >>> still_frames(v, 1.0).astype(int).tolist()  # 1.5 does not end the rest; 2.5 does
    [1, 0, 1, 1, 1, 0, 0, 1]
    """
    low = speed < threshold
    decided = low | (speed >= STILL_HYSTERESIS * threshold)
    last = np.maximum.accumulate(np.where(decided, np.arange(speed.size), -1))
    return np.where(last >= 0, low[np.maximum(last, 0)], False)


def inner_stills(
    speed: FloatArray, start: int, stop: int, fraction: float
) -> list[tuple[int, int]]:
    """The still runs ``[a, b)`` of the occurrence ``[start, stop)``, moving frames on both sides.

    Still as in :func:`split_span` (:func:`still_frames` of the occurrence's
    speed, at ``fraction`` of its peak); in time order; none when nothing moves.

    Examples
    --------
    >>> v = np.array([0.0, 2.0, 0.0, 0.0, 3.0, 0.1, 2.0, 0.0])
    >>> inner_stills(v, 0, 8, 0.1)
    [(2, 4), (5, 6)]
    """
    seg = speed[start:stop]
    peak = float(seg.max()) if seg.size else 0.0
    if not peak > 0.0:
        return []
    edges = _runs(still_frames(seg, fraction * peak))
    inner = edges[(edges[:, 0] > 0) & (edges[:, 1] < seg.size)]
    return [(start + int(a), start + int(b)) for a, b in inner]


def movement_bout(
    speed: FloatArray, start: int, stop: int, fraction: float, rest: int, *, floor: float = 0.0
) -> tuple[int, int]:
    """The occurrence ``[start, stop)`` extended to the movement it is part of, rest to rest.

    Still is as in :func:`split_span` (:func:`still_frames` of the session's
    speed at ``fraction`` of the occurrence's peak speed, with hysteresis) and
    a rest is a still run of at least ``rest`` frames. The bout starts where
    the last rest that begins before ``start`` ends, and stops where the first
    rest that ends after ``stop`` begins; a side with no such rest, or whose
    rest reaches into the occurrence, is left as it is. So an occurrence that
    covers part of a movement (a half circle, one loop of a figure-eight)
    grows to the whole movement between two rests, and one that is the whole
    movement stays as it is, trimmed. Still runs shorter than ``rest`` are
    pauses inside the movement and are crossed.

    Parameters
    ----------
    speed : ndarray, shape (T,)
        The session's speed, from :func:`movement_speed`.
    start, stop : int
        The occurrence, frames ``start .. stop - 1``.
    fraction : float in (0, 1)
        Still means a speed below ``fraction * max(speed[start:stop])``.
    rest : int >= 1
        The shortest still run that is a rest, in frames.
    floor : float >= 0, default 0
        The still threshold is at least this speed: a resting hand's own speed,
        which sensor noise sets (:func:`keymotion.occurrences.bout_occurrences`
        passes :data:`keymotion.occurrences.BOUT_NOISE_FACTOR` times the session's
        10th percentile of speed). Below it a rest in the noise is no rest, and
        the bout would run over several repetitions.

    Returns
    -------
    (int, int)
        The bout ``[a, b)``, with ``a <= start`` and ``b >= stop``.

    Examples
    --------
    >>> v = np.array([0.0, 0, 0, 2, 0, 3, 1, 3, 0, 0, 0, 2, 0])
    >>> movement_bout(v, 5, 8, 0.1, rest=2)  # the pause at 4 is crossed, the rest at 8-10 not
    (3, 8)
    """
    seg = speed[start:stop]
    peak = float(seg.max()) if seg.size else 0.0
    if not peak > 0.0:
        return start, stop
    runs = _runs(still_frames(speed, max(fraction * peak, floor)))
    rests = runs[runs[:, 1] - runs[:, 0] >= rest]
    before = rests[rests[:, 0] < start]
    after = rests[rests[:, 1] > stop]
    a = min(start, int(before[-1, 1])) if before.size else start
    b = max(stop, int(after[0, 0])) if after.size else stop
    return a, b


#: :func:`rest_posture`'s still threshold: at least this many times a session's 10th
#: percentile of speed (a resting hand's own speed), as a bout's rest
#: (:data:`keymotion.occurrences.BOUT_NOISE_FACTOR`).
REST_SPEED_FACTOR = 3.0


def rest_posture(
    X: npt.ArrayLike, anchor: int, fraction: float = POSITION_TRIM, window: int = 5
) -> FloatArray:
    """Where the hand rests at every frame: the mean position of every long rest, interpolated.

    A rest is a still run of at least ``anchor`` frames (:func:`still_frames`
    at ``fraction`` of the session's 99th percentile of :func:`movement_speed`,
    at least :data:`REST_SPEED_FACTOR` times its 10th percentile, as a bout's
    rest). Each one anchors the rest posture at its mean position, at its
    middle frame; between anchors the posture is interpolated linearly, before
    the first and after the last it is the nearest anchor's. A session without
    such a rest rests at its median position. ``X - rest_posture(X, anchor)``
    is motion relative to the rest posture: a rest is near 0 wherever the
    person stands, and a small gesture reads the same at any place.

    Parameters
    ----------
    X : array_like, shape (T, D)
        Positions, time first.
    anchor : int >= 1
        The shortest still run that anchors the posture, in frames: longer than
        the pauses inside a motion (e.g. 25, 1 s at 25 Hz).
    fraction : float in (0, 1), default 0.05
    window : int, default 5
        :func:`movement_speed`'s moving average.

    Returns
    -------
    ndarray, shape (T, D)

    Examples
    --------
    >>> X = np.r_[np.zeros((30, 1)), np.linspace(0, 90, 10)[:, None], np.full((30, 1), 90.0)]
    >>> posture = rest_posture(X, anchor=20)
    >>> posture[[0, 14, 39, 59, 69], 0].round(1).tolist()  # rests at 0, then at 90
    [0.0, 0.0, 54.2, 90.0, 90.0]
    """
    X = np.asarray(X, dtype=np.float64)
    if X.ndim != 2:
        raise InvalidInputError(f"rest_posture needs X of shape (T, D), got shape {X.shape}.")
    if isinstance(anchor, bool) or not isinstance(anchor, numbers.Integral) or anchor < 1:
        raise InvalidInputError(
            f"anchor must be an integer number of frames >= 1, got {anchor!r}; e.g. 25, 1 s at "
            "25 Hz."
        )
    if len(X) < 2:
        return X.copy()
    speed = movement_speed(X, window)
    threshold = max(
        check_fraction(fraction, "fraction") * float(np.percentile(speed, 99)),  # type: ignore[operator]
        REST_SPEED_FACTOR * float(np.percentile(speed, 10)),
    )
    runs = _runs(still_frames(speed, threshold))
    runs = runs[runs[:, 1] - runs[:, 0] >= int(anchor)]
    if not len(runs):
        return np.tile(np.median(X, axis=0), (len(X), 1))
    middles = (runs[:, 0] + runs[:, 1] - 1) / 2.0
    anchors = np.array([X[a:b].mean(axis=0) for a, b in runs])
    t = np.arange(len(X), dtype=np.float64)
    return np.column_stack([np.interp(t, middles, anchors[:, d]) for d in range(X.shape[1])])


def _runs(mask: npt.NDArray[np.bool_]) -> npt.NDArray[np.intp]:
    """The runs of True in ``mask`` as ``[a, b)`` rows, shape (n_runs, 2), in time order."""
    padded = np.r_[False, mask, False].astype(np.int8)
    return np.flatnonzero(np.diff(padded)).reshape(-1, 2)


def check_rest(rest: object, name: str = "split_rest") -> int:
    """Validate a rest length: an integer number of frames >= 0 (0: never cut)."""
    if isinstance(rest, bool) or not isinstance(rest, numbers.Integral) or rest < 0:
        raise InvalidInputError(
            f"{name} must be an integer number of frames >= 0 (0 never cuts) or 'auto' (chosen "
            f"from the data), got {rest!r}; e.g. 12, half a second at 25 Hz."
        )
    return int(rest)


def check_window(window: object) -> int:
    """Validate a moving-average window: an integer number of frames >= 1."""
    if isinstance(window, bool) or not isinstance(window, numbers.Integral):
        raise InvalidTypeError(f"window must be an integer number of frames, got {window!r}.")
    if window < 1:
        raise InvalidInputError(f"window must be at least 1 frame, got {window}; e.g. 5.")
    return int(window)


def check_fraction(value: object, name: str = "trim") -> float | None:
    """Validate an onset fraction: ``None`` or a number in (0, 1)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidTypeError(
            f"{name} must be None or a fraction of the peak speed in (0, 1), got {value!r}."
        )
    v = float(value)
    if not 0.0 < v < 1.0:
        raise InvalidInputError(
            f"{name} must be in (0, 1) (a fraction of the peak speed, e.g. 0.1), got {value!r}; "
            "None keeps whole letter runs."
        )
    return v
