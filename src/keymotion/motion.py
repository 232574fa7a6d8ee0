"""Keyword -> motion: turn a letter n-gram back into a trajectory (paper footnote 6, SPEC §5).

A keyword's letters fix which AR regime runs in which order. What the letters
do not fix, how long each regime runs and where the motion starts, is learned
from the keyword's occurrences in the training documents (SPEC M1–M2); a
noise-free AR rollout then produces the motion (SPEC M3).

A rollout of linear regimes with mean durations is the paper's motion, but not
always one the person would recognise: a regime that covers a whole stroke
rolls out to wherever its matrix leads, and mean durations of letters that the
person spells differently each time do not add up to one repetition. So a key
motion can also be performed as an *exemplar* (:func:`exemplar_motion`): the
recorded frames of its most typical occurrence, the one whose shape (its
frames minus their mean) has the least summed DTW distance to the others'
(:func:`keymotion.alignment.medoid_occurrence`), as programming by
demonstration replays a demonstration. On the simulated tutor
the person answers the exemplar of both meaningful motions far more often than
their rollouts (docs/demo.md, "Performed as an exemplar"). Through a noisy
sensor one recorded occurrence carries the sensor's noise; ``average=True``
performs instead the DTW barycentre of the occurrences (:func:`dtw_average`,
Petitjean et al. 2011), the medoid's timing with the noise averaged out
(docs/demo.md, "The exemplar averaged").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt
from numba import njit

from ._types import FloatArray, IntArray, Letters
from .alignment import MAX_TEMPLATE, Span, medoid_occurrence
from .documents import Document
from .errors import InvalidInputError
from .sarm import SarmParams

__all__ = [
    "AVERAGE_STATISTIC",
    "CENTRED_EXEMPLAR",
    "DTW_AVERAGE_ITERATIONS",
    "SIZED_AVERAGE",
    "KeyMotion",
    "dtw_average",
    "exemplar_motion",
    "keyword_motion",
    "rollout",
]

#: Refinements of :func:`dtw_average` (DBA converges in a few; Petitjean et al. 2011).
DTW_AVERAGE_ITERATIONS = 5

AVERAGE_STATISTIC = "mean"
"""How :func:`exemplar_motion` with ``average`` combines the occurrences per frame.

``"mean"`` is DBA's own. ``"median"`` (:func:`dtw_average` with
``statistic="median"``) is not moved by a minority of occurrences that cover
more or less of the motion than the medoid, but it is noisier (a median of
Gaussian noise has about 1.25 times the mean's spread) and jerkier (each frame
may take another occurrence's value); on the simulated person it is level with
the mean (``benchmarks/bench_demo.py``, the rows of the exemplar averaged;
docs/demo.md, "The exemplar averaged").
"""

SIZED_AVERAGE = True
"""Whether :func:`exemplar_motion` with ``average`` scales the average to the medoid.

Occurrences that cover more or less of the motion than the medoid (one tap of
three, two repetitions joined) warp onto it where their content differs, and
their frames there pull the average towards the motion's centre. For a slower
person (pauses of 0.2-0.8 s at the via points) a 40 mm tap's mean came out at
half its size, and the person no longer took the robot's performance for a
tap. The average is scaled by the least-squares factor that fits it to the
medoid whose timing it shares, ``<medoid, average> / <average, average>``
(both centred): the sensor's noise, uncorrelated with the shape, does not
inflate it, and an average that kept its size stays as it is. It gives the
size back, not the shape (``tests/test_exemplar.py``). False performs the
average unscaled (as first measured, 2026-12-25).
"""

CENTRED_EXEMPLAR = True
"""Whether :func:`exemplar_motion` compares the occurrences' shapes (each minus its
mean frame) rather than their frames as recorded. Where the person stood differs
from one recording to the next (the simulated person: 8 mm, and a slow drift),
and a medoid of absolute positions can then favour the occurrences recorded nearest
the average stance over the most typical movement (docs/demo.md, "Performed as
an exemplar")."""


@dataclass(frozen=True, eq=False)
class KeyMotion:
    """A keyword made into a motion the robot can perform.

    Attributes
    ----------
    letters : tuple of int
        The letters performed: the keyword, or with
        ``KeyMotionLearner(joined_motions=True)`` possibly its typical joined
        reading (:func:`keymotion.occurrences.typical_reading`).
    durations : ndarray of int, shape (n,)
        Frames each letter's regime runs: ``d_k``, the mean run length of
        position ``k`` over the keyword's occurrences, rounded half up, at least 1.
    start : ndarray, shape (p, D)
        Starting point ``x_0``: the mean over occurrences of the ``p`` frames just
        before the first run (the AR input of that run).
    trajectory : ndarray, shape (n, D)
        What the robot performs. With ``source="rollout"``: ``start`` followed by
        the noise-free rollout, ``n = p + sum(durations)`` (``1 + sum d_k`` for
        the paper's order-1 model). With ``source="exemplar"``: the recorded
        frames of the occurrence ``exemplar``, ``n = stop - start``.
    n_occurrences : int
        Occurrences the durations and start were averaged over.
    source : {"rollout", "exemplar"}, default "rollout"
        How ``trajectory`` was made: the AR rollout of ``letters`` (SPEC M3),
        or a recorded occurrence (:func:`exemplar_motion`). ``letters``,
        ``durations`` and ``start`` are the rollout's either way, so
        :func:`rollout` gives the paper's motion back.
    exemplar : (session, start, stop) or None, default None
        With ``source="exemplar"``: the occurrence performed, frames
        ``start:stop`` of a training session.
    """

    letters: Letters
    durations: IntArray
    start: FloatArray
    trajectory: FloatArray
    n_occurrences: int
    source: str = "rollout"
    exemplar: Span | None = None


def rollout(
    params: SarmParams, letters: Sequence[int], durations: Sequence[int], start: FloatArray
) -> FloatArray:
    """Noise-free AR rollout: ``x <- A_{l_k} phi`` for ``d_k`` steps per letter (SPEC M3).

    Parameters
    ----------
    params : SarmParams
    letters : sequence of int, length n
    durations : sequence of int, length n, each >= 1
    start : ndarray, shape (p, D) or (D,) for order 1
        The ``p`` frames the first step regresses on, oldest first.

    Returns
    -------
    ndarray, shape (p + sum(durations), D)
    """
    p, D = params.order, params.n_channels
    start = np.atleast_2d(np.asarray(start, dtype=np.float64))
    if start.shape != (p, D):
        raise InvalidInputError(
            f"start has shape {start.shape}; expected ({p}, {D}) for an order-{p} model "
            f"with {D} channels."
        )
    if len(letters) != len(durations):
        raise InvalidInputError(
            f"{len(letters)} letters but {len(durations)} durations; give one per letter."
        )
    bad = [a for a in letters if not 0 <= int(a) < params.n_states]
    if bad:
        raise InvalidInputError(
            f"letter {bad[0]} is not a state of this {params.n_states}-state model "
            f"(valid: 0..{params.n_states - 1})."
        )
    if any(int(d) < 1 for d in durations):
        raise InvalidInputError(f"durations must be >= 1, got {list(durations)}.")
    total = int(np.sum(durations))
    out = np.empty((p + total, D))
    out[:p] = start
    t = p
    for letter, d in zip(letters, durations, strict=True):
        A = params.A[int(letter)]
        for _ in range(int(d)):
            phi = out[t - p : t][::-1].reshape(-1)  # (x_{t-1}, ..., x_{t-p})
            if params.constant is not None:
                phi = np.append(phi, params.constant)
            out[t] = A @ phi
            t += 1
    return out


def keyword_motion(
    params: SarmParams,
    keyword: Sequence[int],
    documents: Sequence[Document],
    occurrences: Sequence[tuple[int, int]],
    sessions: Sequence[FloatArray],
) -> KeyMotion:
    """Durations, start point and trajectory of a keyword (SPEC M1–M3).

    Parameters
    ----------
    params : SarmParams
        The fitted model.
    keyword : sequence of int
        The keyword's letters.
    documents : list of Document
        Training documents (one per session), with run durations and start frames.
    occurrences : list of (document index, letter index)
        Where the keyword stands as a segment in the training segmentations
        (SPEC M1), e.g. ``Extraction.occurrences(keyword)``.
    sessions : list of ndarray, each (T_i, D)
        The training sessions, for the starting point.

    Returns
    -------
    KeyMotion
    """
    letters = tuple(int(a) for a in keyword)
    n = len(letters)
    if n == 0:
        raise InvalidInputError("keyword is empty; give at least one letter.")
    if not occurrences:
        raise InvalidInputError(
            f"keyword {list(letters)} has no occurrences; a keyword's durations and start "
            "point are learned from where it appears in the training documents."
        )
    p = params.order
    durations = np.zeros((len(occurrences), n))
    starts = np.zeros((len(occurrences), p, params.n_channels))
    for k, (d, i) in enumerate(occurrences):
        doc = documents[d]
        if doc.letters[i : i + n] != letters:
            raise InvalidInputError(
                f"occurrence {k} (document {d}, letter {i}) reads "
                f"{list(doc.letters[i : i + n])}, not the keyword {list(letters)}."
            )
        durations[k] = doc.durations[i : i + n]
        first = int(doc.starts[i])
        if first < p:
            raise InvalidInputError(
                f"occurrence {k} starts at frame {first}; an order-{p} model needs {p} "
                "frame(s) before it. Documents from SARM.documents() always have them."
            )
        starts[k] = sessions[d][first - p : first]
    # Round half up (SPEC M2), not numpy's round-half-to-even.
    mean_d = np.maximum(np.floor(durations.mean(axis=0) + 0.5), 1).astype(np.int64)
    start = starts.mean(axis=0)
    return KeyMotion(
        letters=letters,
        durations=mean_d,
        start=start,
        trajectory=rollout(params, letters, mean_d, start),
        n_occurrences=len(occurrences),
    )


def exemplar_motion(
    motion: KeyMotion,
    sessions: Sequence[FloatArray],
    occurrences: Sequence[Span],
    average: bool = False,
) -> KeyMotion:
    """The key motion performed as its most typical recorded occurrence.

    The occurrence whose shape has the least summed DTW distance to the
    others' (:func:`keymotion.alignment.medoid_occurrence` with ``centred``:
    each occurrence minus its mean frame, so that where the person stood does
    not decide; of at most :data:`keymotion.alignment.MAX_TEMPLATE`, evenly
    spaced in time) becomes the trajectory, its frames copied as recorded;
    letters, durations and start stay the rollout's. The robot then performs
    what the person performed, at the person's speed and size, instead of
    where linear regimes with mean durations lead (module docstring).

    Parameters
    ----------
    motion : KeyMotion
        The keyword's motion from :func:`keyword_motion`.
    sessions : sequence of ndarray, each (T_i, D)
        The training sessions.
    occurrences : sequence of (session, start, stop)
        The key motion's occurrences in them, ``stop`` exclusive.
    average : bool, default False
        Perform the DTW barycentre (:func:`dtw_average`) of the occurrences'
        shapes (each minus its mean frame; at most
        :data:`keymotion.alignment.MAX_TEMPLATE`, evenly spaced, of three frames
        or more; per frame the mean over them, :data:`AVERAGE_STATISTIC`),
        started from the medoid, scaled to its size (the least-squares factor
        onto the medoid, :data:`SIZED_AVERAGE`) and placed where the medoid
        was: the medoid's timing and size, the sensor's noise averaged out.
        ``exemplar`` stays the medoid's span.

    Returns
    -------
    KeyMotion
        With ``source="exemplar"``; ``motion`` itself when no occurrence is
        two frames or longer (nothing to perform but the rollout).

    Examples
    --------
    >>> import numpy as np
    >>> from keymotion.motion import KeyMotion, exemplar_motion
    >>> X = np.c_[np.r_[0.0, 1, 2, 0, 0, 1, 2, 3, 0, 1, 2, 0]]
    >>> m = KeyMotion((0,), np.array([2]), np.zeros((1, 1)), np.zeros((3, 1)), 3)
    >>> e = exemplar_motion(m, [X], [(0, 0, 3), (0, 4, 8), (0, 8, 11)])
    >>> e.source, e.exemplar, e.trajectory.ravel().tolist()
    ('exemplar', (0, 0, 3), [0.0, 1.0, 2.0])
    """
    span = medoid_occurrence(sessions, occurrences, centred=CENTRED_EXEMPLAR)
    if span is None:
        return motion
    d, a, b = span
    frames = np.array(np.asarray(sessions[d], dtype=np.float64)[a:b])
    usable = [o for o in occurrences if o[2] - o[1] > 2] if average else []
    if usable:  # an occurrence of two frames or fewer has no shape to average
        step = max(1, -(-len(usable) // MAX_TEMPLATE))  # at most MAX_TEMPLATE, evenly spaced
        shapes = [np.asarray(sessions[o[0]], dtype=np.float64)[o[1] : o[2]] for o in usable[::step]]
        centre = frames.mean(axis=0)
        shape = dtw_average(
            frames - centre, [x - x.mean(axis=0) for x in shapes], statistic=AVERAGE_STATISTIC
        )
        shape = shape - shape.mean(axis=0)
        if SIZED_AVERAGE:
            shape = shape * _size_onto(shape, frames - centre)
        frames = shape + centre  # where the medoid was performed
    return replace(motion, trajectory=frames, source="exemplar", exemplar=span)


def _size_onto(shape: FloatArray, target: FloatArray) -> float:
    """The factor ``a`` minimising ``||target - a * shape||`` (1 when that is not positive)."""
    power = float(np.sum(shape * shape))
    factor = float(np.sum(shape * target)) / power if power > 0.0 else 1.0
    return factor if factor > 0.0 else 1.0


def dtw_average(
    initial: npt.ArrayLike,
    series: Sequence[npt.ArrayLike],
    n_iter: int = DTW_AVERAGE_ITERATIONS,
    statistic: str = "mean",
) -> FloatArray:
    """The DTW barycentre of ``series`` (DBA; Petitjean, Ketterlin and Gancarski 2011).

    Starting from ``initial``, each iteration aligns every series to the
    current average (DTW, Euclidean frame distance, steps (1, 1), (1, 0),
    (0, 1)) and moves each average frame to the mean over the series of each
    series' mean frame aligned to it. Each series counts once per frame, so a
    long one (a movement joined with the next) whose many frames warp onto a
    few does not pull those few its way, as it does when every aligned frame
    counts once (the original DBA). The length and timing stay ``initial``'s;
    what is averaged out is what differs between the series, such as a
    sensor's white noise (its standard deviation falls about as
    ``1 / sqrt(len(series))``).

    Parameters
    ----------
    initial : array_like, shape (n, D)
        The starting average (e.g. the medoid).
    series : sequence of array_like, each shape (m_i, D)
    n_iter : int, default :data:`DTW_AVERAGE_ITERATIONS`
    statistic : {"mean", "median"}, default "mean"
        Over the series, per average frame and channel: the mean (DBA), or the
        median, which a minority of series that cover more or less of the
        shape than the others (and so warp onto frames they do not match)
        does not move.

    Returns
    -------
    ndarray, shape (n, D)

    Examples
    --------
    >>> ramp = np.linspace(0.0, 1.0, 5)[:, None]
    >>> dtw_average(ramp, [ramp + 0.1, ramp - 0.1]).ravel().round(6).tolist()
    [0.0, 0.25, 0.5, 0.75, 1.0]
    """
    avg = np.array(initial, dtype=np.float64)
    if avg.ndim != 2 or not len(avg):
        raise InvalidInputError(f"initial must have shape (n, D), n >= 1; got {avg.shape}.")
    arrays = [np.ascontiguousarray(x, dtype=np.float64) for x in series]
    if not arrays or any(x.ndim != 2 or x.shape[1] != avg.shape[1] or not len(x) for x in arrays):
        raise InvalidInputError(
            f"series must be one or more arrays of shape (m, {avg.shape[1]}), m >= 1."
        )
    if statistic not in ("mean", "median"):
        raise InvalidInputError(f"statistic must be 'mean' or 'median'; got {statistic!r}.")
    combine = np.mean if statistic == "mean" else np.median
    for _ in range(int(n_iter)):
        own = np.zeros((len(arrays), *avg.shape))
        for k, x in enumerate(arrays):
            i, j = _dtw_path(avg, x)
            count = np.zeros(len(avg))
            np.add.at(own[k], i, x[j])
            np.add.at(count, i, 1.0)
            own[k] /= count[:, None]  # every average frame is on every path
        avg = combine(own, axis=0)
    return avg


@njit(cache=True)
def _dtw_path(a, b):  # pragma: no cover - compiled
    """The least-cost DTW path between ``a`` (n, D) and ``b`` (m, D): index arrays."""
    n, m = a.shape[0], b.shape[0]
    C = np.full((n + 1, m + 1), np.inf)
    C[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            d = 0.0
            for k in range(a.shape[1]):
                d += (a[i - 1, k] - b[j - 1, k]) ** 2
            C[i, j] = np.sqrt(d) + min(C[i - 1, j - 1], C[i - 1, j], C[i, j - 1])
    pi = np.empty(n + m, np.int64)
    pj = np.empty(n + m, np.int64)
    i, j, k = n, m, 0
    while i > 0 and j > 0:
        pi[k] = i - 1
        pj[k] = j - 1
        k += 1
        best = min(C[i - 1, j - 1], C[i - 1, j], C[i, j - 1])
        if best == C[i - 1, j - 1]:
            i -= 1
            j -= 1
        elif best == C[i - 1, j]:
            i -= 1
        else:
            j -= 1
    return pi[:k][::-1], pj[:k][::-1]
