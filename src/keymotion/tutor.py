"""A simulated person: realistic hand motion for the paper's experiment (§3; SPEC §1, §6).

The person ("tutor") knows a small :class:`Vocabulary` of :class:`Gesture` s,
some meaningful (the paper's up-down and square motions, Fig. 6) and some
meaningless (fidgets). :class:`SimulatedTutor` turns them into what a motion
capture camera sees of the person's hand (mm, 25 Hz, z up):

* every movement between two via-points is a minimum-jerk trajectory (Flash &
  Hogan 1985), consecutive movements may overlap (rounded corners) or be
  separated by a short dwell;
* every repetition differs: amplitude, speed, orientation and via-points are
  jittered;
* between gestures the hand rests near a base position that drifts slowly,
  with postural sway, physiological tremor (8–12 Hz) and white sensor noise.

It records the paper's sessions (:meth:`SimulatedTutor.record_sessions`: one
topic of sessions per meaningful gesture, then mixed sessions with meaningless
gestures) and plays the person's side of the role-reversal test (SPEC §6):
:meth:`SimulatedTutor.judge` decides from the robot's trajectory alone whether
it looks like one of the person's meaningful gestures, and
:meth:`SimulatedTutor.react` answers a meaningful motion with the response
gesture (up-down in the paper) and ignores the rest (while still fidgeting).
Every random choice comes from the ``rng`` passed in.
"""

from __future__ import annotations

import copy
import inspect
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from numba import njit

from ._types import FloatArray, IntArray
from .errors import InvalidInputError, InvalidTypeError

__all__ = [
    "VOCABULARIES",
    "Gesture",
    "Match",
    "Recording",
    "SimulatedTutor",
    "Vocabulary",
    "alternative_vocabulary",
    "fifth_vocabulary",
    "sixth_vocabulary",
    "fourth_vocabulary",
    "held_out_vocabulary",
    "minimum_jerk",
    "paper_vocabulary",
    "person_from_mapping",
    "person_mapping",
    "seventh_vocabulary",
]

BoolArray = npt.NDArray[np.bool_]

# Time constants of the rest behaviour (seconds). Postural sway relaxes within
# about a second; where the person holds the hand (the base) wanders over many.
_SWAY_TAU_S = 0.5
_BASE_TAU_S = 4.0
# Pole radius of the tremor resonator: a band of about (1 - r) * rate / pi Hz.
_TREMOR_POLE = 0.8


# --------------------------------------------------------------------------- math


def _min_jerk_profile(tau: FloatArray) -> FloatArray:
    """Minimum-jerk progress ``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` on ``[0, 1]``."""
    return tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))


def minimum_jerk(start: npt.ArrayLike, end: npt.ArrayLike, n_frames: int) -> FloatArray:
    """Minimum-jerk movement from ``start`` to ``end`` sampled at ``n_frames`` instants.

    ``x(tau) = start + (end - start) s(tau)`` with
    ``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` (Flash & Hogan 1985): the smoothest
    point-to-point movement, with zero velocity and acceleration at both ends and
    a bell-shaped speed profile.

    Parameters
    ----------
    start, end : array_like, shape (D,)
        Positions at ``tau = 0`` and ``tau = 1``.
    n_frames : int, >= 2
        Number of samples, ``tau = 0, 1/(n_frames-1), ..., 1`` (both ends included).

    Returns
    -------
    ndarray, shape (n_frames, D)

    Raises
    ------
    InvalidInputError
        If the positions are not finite 1-D arrays of equal length or
        ``n_frames < 2``.

    Examples
    --------
    >>> minimum_jerk([0.0], [1.0], 3)[:, 0].tolist()
    [0.0, 0.5, 1.0]
    """
    a = np.asarray(start, dtype=np.float64)
    b = np.asarray(end, dtype=np.float64)
    if a.ndim != 1 or a.shape != b.shape or not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise InvalidInputError(
            f"start and end must be finite 1-D arrays of equal length; got shapes {a.shape} "
            f"and {b.shape}."
        )
    if isinstance(n_frames, bool) or not isinstance(n_frames, int | np.integer) or n_frames < 2:
        raise InvalidInputError(f"n_frames must be an integer >= 2; got {n_frames!r}.")
    s = _min_jerk_profile(np.linspace(0.0, 1.0, int(n_frames)))
    return a + s[:, None] * (b - a)


def _superpose(
    increments: FloatArray, onsets: FloatArray, durations: FloatArray, rate: float
) -> FloatArray:
    """Displacement of overlapping minimum-jerk submovements, frames ``t = 1/rate, 2/rate, ...``.

    Submovement ``k`` moves by ``increments[k]`` (3,) between ``onsets[k]`` and
    ``onsets[k] + durations[k]`` (seconds); the displacements add (Flash & Henis
    1991). The last frame is at or after the end of the last submovement.
    """
    total = float(np.max(onsets + durations))
    n = max(1, math.ceil(total * rate - 1e-9))
    t = np.arange(1, n + 1) / rate
    tau = np.clip((t[:, None] - onsets[None, :]) / durations[None, :], 0.0, 1.0)
    return _min_jerk_profile(tau) @ increments


def _lag2(e: FloatArray, a: float) -> FloatArray:
    """Two cascaded first-order lags ``1 / (1 - a z^-1)^2`` along axis 0 (smooth noise)."""
    from scipy.signal import lfilter  # scipy.signal takes ~1.5 s to import; only here

    return np.asarray(lfilter([1.0], [1.0, -2.0 * a, a * a], e, axis=0), dtype=np.float64)


def _smooth_noise(
    rng: np.random.Generator, n: int, tau_s: float, sd: float, rate: float
) -> FloatArray:
    """Smooth zero-mean noise (n, 3) starting from rest: a doubly low-passed random walk.

    Stationary standard deviation ``sd`` per axis; the state starts at zero, so
    the noise grows in over about ``tau_s`` seconds (continuity with what came
    before is the caller's business).
    """
    if sd <= 0.0 or n == 0:
        return np.zeros((n, 3))
    a = math.exp(-1.0 / (rate * tau_s))
    # Variance of 1/(1 - a z^-1)^2 driven by unit white noise: (1 + a^2) / (1 - a^2)^3.
    gain = math.sqrt((1.0 + a * a) / (1.0 - a * a) ** 3)
    return _lag2(rng.normal(0.0, sd / gain, (n, 3)), a)


def _tremor(
    rng: np.random.Generator, n: int, rms: float, freq_hz: float, rate: float
) -> FloatArray:
    """Physiological tremor (n, 3): white noise through a resonator at ``freq_hz``, RMS ``rms``."""
    if rms <= 0.0 or n == 0:
        return np.zeros((n, 3))
    r, w = _TREMOR_POLE, 2.0 * math.pi * freq_hz / rate
    a1, a2 = 2.0 * r * math.cos(w), -r * r
    # Stationary variance of y = a1 y1 + a2 y2 + e for unit var(e).
    var = (1.0 - a2) / ((1.0 + a2) * ((1.0 - a2) ** 2 - a1 * a1))
    burn = 50
    e = rng.normal(0.0, rms / math.sqrt(var), (n + burn, 3))
    from scipy.signal import lfilter

    y = lfilter([1.0], [1.0, -a1, -a2], e, axis=0)
    return np.asarray(y[burn:], dtype=np.float64)


def _rotation(yaw: float, pitch: float, roll: float) -> FloatArray:
    """Rotation matrix ``Rz(yaw) Ry(pitch) Rx(roll)`` (radians)."""
    cz, sz = math.cos(yaw), math.sin(yaw)
    cy, sy = math.cos(pitch), math.sin(pitch)
    cx, sx = math.cos(roll), math.sin(roll)
    Rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
    Ry = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]])
    return Rz @ Ry @ Rx


@njit(cache=True)
def _open_end_dtw(query, ref):  # pragma: no cover - compiled
    """Open-end DTW of ``query`` (n, 3) against a prefix of ``ref`` (m, 3).

    Symmetric step weights (diagonal 2, horizontal/vertical 1) so every path
    from ``(0, 0)`` to ``(n-1, j)`` has total weight ``n + j``. Returns the
    smallest mean cost ``D[n-1, j] / (n + j)`` over ``j`` and that ``j``: all of
    the query is matched, the reference may stop early.
    """
    n, m = query.shape[0], ref.shape[0]
    D = np.empty((n, m))
    for i in range(n):
        for j in range(m):
            d0 = query[i, 0] - ref[j, 0]
            d1 = query[i, 1] - ref[j, 1]
            d2 = query[i, 2] - ref[j, 2]
            c = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            if i == 0 and j == 0:
                D[i, j] = c
            elif i == 0:
                D[i, j] = D[i, j - 1] + c
            elif j == 0:
                D[i, j] = D[i - 1, j] + c
            else:
                best = D[i - 1, j - 1] + 2.0 * c
                up = D[i - 1, j] + c
                left = D[i, j - 1] + c
                if up < best:
                    best = up
                if left < best:
                    best = left
                D[i, j] = best
    best_cost = np.inf
    best_j = 0
    for j in range(m):
        v = D[n - 1, j] / (n + j)
        if v < best_cost:
            best_cost = v
            best_j = j
    return best_cost, best_j


def _trim(P: FloatArray, frac: float) -> FloatArray:
    """Drop the still lead-in and tail: frames within ``frac`` of the extent of the end points."""
    extent = float(np.linalg.norm(np.ptp(P, axis=0)))
    if extent == 0.0:
        return P
    thr = frac * extent
    moved = np.flatnonzero(np.linalg.norm(P - P[0], axis=1) > thr)
    before_end = np.flatnonzero(np.linalg.norm(P - P[-1], axis=1) > thr)
    if moved.size == 0 or before_end.size == 0:
        return P
    lo = max(int(moved[0]) - 1, 0)
    hi = min(int(before_end[-1]) + 2, len(P))
    return P[lo:hi] if hi - lo >= 2 else P


# ----------------------------------------------------------------- vocabulary


@dataclass(frozen=True, eq=False, init=False)
class Gesture:
    """One motion of the person's repertoire, as via-points.

    Attributes
    ----------
    name : str
        Unique within a :class:`Vocabulary`.
    via_points : ndarray, shape (K, 3)
        Displacements in mm from the hand's position at the start of the
        gesture (x right, y forward, z up). Segment ``k`` moves from via-point
        ``k-1`` (the start for ``k = 0``) to via-point ``k``. A gesture whose last
        via-point is ``(0, 0, 0)`` returns to where it started.
    segment_durations : ndarray, shape (K,)
        Mean duration of every segment in seconds; a single number is used for
        every segment.
    meaningful : bool
        Whether the person means something by it (and answers it, SPEC §6).
    """

    name: str
    via_points: FloatArray
    segment_durations: FloatArray
    meaningful: bool

    def __init__(
        self,
        name: str,
        via_points: npt.ArrayLike,
        segment_durations: npt.ArrayLike | float,
        meaningful: bool = False,
    ) -> None:
        # A hand-written __init__ so that lists and plain numbers are accepted (and typed
        # as such) while the stored attributes are always read-only float arrays.
        if not isinstance(name, str) or not name:
            raise InvalidInputError(f"Gesture name must be a non-empty string; got {name!r}.")
        try:
            vp = np.array(via_points, dtype=np.float64)
            dur = np.array(segment_durations, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InvalidTypeError(
                f"Gesture {name!r}: via_points and segment_durations must be numeric; {exc}"
            ) from None
        if vp.ndim != 2 or vp.shape[1] != 3 or vp.shape[0] < 1:
            raise InvalidInputError(
                f"Gesture {name!r}: via_points has shape {vp.shape}; expected (K, 3) "
                "with K >= 1 displacements (x, y, z) in mm."
            )
        if not np.all(np.isfinite(vp)):
            raise InvalidInputError(f"Gesture {name!r}: via_points contains NaN or inf.")
        K = vp.shape[0]
        if dur.ndim == 0:
            dur = np.full(K, float(dur))
        if dur.shape != (K,):
            raise InvalidInputError(
                f"Gesture {name!r}: segment_durations has shape {dur.shape}; expected "
                f"({K},), one per via-point, or a single number."
            )
        if not np.all(np.isfinite(dur)) or np.any(dur <= 0.0):
            raise InvalidInputError(
                f"Gesture {name!r}: segment_durations must be positive seconds; got {dur.tolist()}."
            )
        if not isinstance(meaningful, bool | np.bool_):
            raise InvalidTypeError(
                f"Gesture {name!r}: meaningful must be a bool; got {meaningful!r}."
            )
        vp.setflags(write=False)
        dur.setflags(write=False)
        object.__setattr__(self, "via_points", vp)
        object.__setattr__(self, "segment_durations", dur)
        object.__setattr__(self, "name", name)
        object.__setattr__(self, "meaningful", bool(meaningful))

    @property
    def n_segments(self) -> int:
        """Number of segments ``K``."""
        return int(self.via_points.shape[0])

    @property
    def duration_s(self) -> float:
        """Mean duration in seconds (no dwells, no overlap)."""
        return float(self.segment_durations.sum())

    @property
    def returns_to_start(self) -> bool:
        """Whether the last via-point is (within 1 mm) the start."""
        return bool(np.linalg.norm(self.via_points[-1]) <= 1.0)

    def template(self, rate: float = 25.0) -> FloatArray:
        """Noise-free displacement path at the mean durations, starting at 0.

        Segments follow each other without dwell or overlap.

        Parameters
        ----------
        rate : float, > 0
            Frames per second.

        Returns
        -------
        ndarray, shape (1 + T, 3)
            Frame 0 is the start ``(0, 0, 0)``; then frames every ``1 / rate`` s.
        """
        rate = _positive("rate", rate)
        onsets = np.concatenate([[0.0], np.cumsum(self.segment_durations)[:-1]])
        inc = np.diff(self.via_points, axis=0, prepend=np.zeros((1, 3)))
        path = _superpose(inc, onsets, self.segment_durations, rate)
        return np.vstack([np.zeros((1, 3)), path])


@dataclass(frozen=True)
class Vocabulary:
    """The person's gestures, looked up by name.

    Attributes
    ----------
    gestures : tuple of Gesture
        Distinct names; order fixes the label indices of a :class:`Recording`.

    Examples
    --------
    >>> vocab = paper_vocabulary()
    >>> vocab.meaningful_names
    ('up-down', 'square')
    >>> vocab["up-down"].via_points[0].tolist()
    [0.0, 0.0, 250.0]
    """

    gestures: tuple[Gesture, ...]

    def __post_init__(self) -> None:
        gestures = tuple(self.gestures)
        bad = [g for g in gestures if not isinstance(g, Gesture)]
        if bad:
            raise InvalidTypeError(f"Vocabulary takes Gesture objects; got {bad[0]!r}.")
        if not gestures:
            raise InvalidInputError("Vocabulary is empty; give at least one Gesture.")
        names = [g.name for g in gestures]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise InvalidInputError(f"Vocabulary has duplicate gesture names {dup}; rename them.")
        object.__setattr__(self, "gestures", gestures)

    @property
    def names(self) -> tuple[str, ...]:
        """All gesture names, in order."""
        return tuple(g.name for g in self.gestures)

    @property
    def meaningful_names(self) -> tuple[str, ...]:
        """Names of the meaningful gestures, in order."""
        return tuple(g.name for g in self.gestures if g.meaningful)

    @property
    def meaningless_names(self) -> tuple[str, ...]:
        """Names of the meaningless gestures, in order."""
        return tuple(g.name for g in self.gestures if not g.meaningful)

    def index(self, name: str) -> int:
        """Position of gesture ``name`` (its label in a :class:`Recording`)."""
        for i, g in enumerate(self.gestures):
            if g.name == name:
                return i
        raise InvalidInputError(f"Unknown gesture {name!r}; choose one of {list(self.names)}.")

    def __getitem__(self, name: str) -> Gesture:
        return self.gestures[self.index(name)]

    def __contains__(self, name: object) -> bool:
        return any(g.name == name for g in self.gestures)

    def __iter__(self) -> Iterator[Gesture]:
        return iter(self.gestures)

    def __len__(self) -> int:
        return len(self.gestures)


def paper_vocabulary() -> Vocabulary:
    """The paper's two key motions (Fig. 6) and four meaningless fidgets.

    Meaningful: ``"up-down"`` (raise the hand 250 mm and lower it back) and
    ``"square"`` (a 200 mm vertical square in the x–z plane: right, up, left,
    down). Meaningless: ``"small-right"`` (60 mm right and back, cf. the paper's
    keyword [3, 0, 7]), ``"diagonal-wave"`` (up-right, down-left past the
    start, back), ``"scratch"`` (three quick 30 mm rubs towards the body) and
    ``"push"`` (100 mm forward and back).

    Returns
    -------
    Vocabulary
    """
    return Vocabulary(
        (
            Gesture("up-down", [[0, 0, 250], [0, 0, 0]], 0.8, meaningful=True),
            Gesture(
                "square",
                [[200, 0, 0], [200, 0, 200], [0, 0, 200], [0, 0, 0]],
                0.65,
                meaningful=True,
            ),
            Gesture("small-right", [[60, 0, 0], [0, 0, 0]], 0.45),
            Gesture("diagonal-wave", [[70, 20, 70], [-40, -10, -40], [0, 0, 0]], [0.5, 0.7, 0.4]),
            Gesture(
                "scratch",
                [[0, -30, -10], [0, 0, 0], [0, -30, -10], [0, 0, 0], [0, -30, -10], [0, 0, 0]],
                0.18,
            ),
            Gesture("push", [[0, 100, 10], [0, 0, 0]], 0.5),
        )
    )


def alternative_vocabulary() -> Vocabulary:
    """A second repertoire, to check that nothing is tuned to the paper's.

    Meaningful: ``"wave"`` (side to side twice, 100 mm each way, in x) and
    ``"triangle"`` (a vertical triangle in the x–z plane: up-right to a 170 mm
    apex, down-right, back left). Meaningless: ``"tap"`` (two quick 40 mm taps
    down), ``"reach-left"`` (50 mm left and forward, and back) and
    ``"shrug"`` (a small 40 mm lift). The person answers with ``"wave"``.

    Returns
    -------
    Vocabulary
    """
    return Vocabulary(
        (
            Gesture(
                "wave",
                [[100, 0, 0], [-100, 0, 0], [100, 0, 0], [-100, 0, 0], [0, 0, 0]],
                [0.4, 0.55, 0.55, 0.55, 0.4],
                meaningful=True,
            ),
            Gesture(
                "triangle",
                [[100, 0, 170], [200, 0, 0], [0, 0, 0]],
                [0.7, 0.7, 0.8],
                meaningful=True,
            ),
            Gesture("tap", [[0, 0, -40], [0, 0, 0], [0, 0, -40], [0, 0, 0]], 0.2),
            Gesture("reach-left", [[-50, 50, 0], [0, 0, 0]], 0.5),
            Gesture("shrug", [[0, 0, 40], [0, 0, 0]], 0.35),
        )
    )


def held_out_vocabulary() -> Vocabulary:
    """A third repertoire, written after the paper's and the alternative one had shaped the method.

    Meant for one check of choices made while looking at the other two
    (occurrence trimming, joining repeats): it was evaluated once, as it is.
    Meaningful: ``"beckon"`` ("come here": the hand towards the body and back,
    twice, 80 mm) and ``"circle"`` (a vertical circle of 120 mm radius in the
    x-z plane, drawn through eight via-points, back to the start).
    Meaningless: ``"brush"`` (two quick 40 mm strokes to the right),
    ``"lift"`` (60 mm up and back) and ``"reach-right"`` (70 mm right and
    forward, and back). The person answers with ``"beckon"``.

    Returns
    -------
    Vocabulary
    """
    angles = -np.pi / 2 + 2 * np.pi * np.arange(1, 9) / 8
    circle = np.c_[120 * np.cos(angles), np.zeros(8), 120 + 120 * np.sin(angles)]
    circle[-1] = 0.0
    return Vocabulary(
        (
            Gesture("beckon", [[0, -80, 20], [0, 0, 0], [0, -80, 20], [0, 0, 0]], 0.3, True),
            Gesture("circle", np.round(circle, 6), 0.22, meaningful=True),
            Gesture("brush", [[40, 0, 0], [0, 0, 0], [40, 0, 0], [0, 0, 0]], 0.15),
            Gesture("lift", [[0, 0, 60], [0, 0, 0]], 0.4),
            Gesture("reach-right", [[70, 60, 0], [0, 0, 0]], 0.5),
        )
    )


def fourth_vocabulary() -> Vocabulary:
    """A fourth repertoire, written after aligned occurrences (``align``) were designed.

    Like :func:`held_out_vocabulary`, a check of choices made on the other
    vocabularies, evaluated once as it is (docs/demo.md, "Aligned
    occurrences"). Meaningful: ``"zigzag"`` (up-right, down-right, up-right by
    60 mm steps, then straight back, in the x-z plane) and ``"figure-eight"``
    (two 50 mm loops, above and below the start, through eight via-points).
    Meaningless: ``"poke"`` (60 mm forward and back), ``"sweep"`` (80 mm to
    the left and back) and ``"nod"`` (two quick 30 mm lifts). The person
    answers with ``"zigzag"``.

    Returns
    -------
    Vocabulary
    """
    eight = [[50, 0, 50], [0, 0, 100], [-50, 0, 50], [0, 0, 0]]
    eight += [[50, 0, -50], [0, 0, -100], [-50, 0, -50], [0, 0, 0]]
    return Vocabulary(
        (
            Gesture(
                "zigzag",
                [[60, 0, 60], [120, 0, 0], [180, 0, 60], [0, 0, 0]],
                [0.3, 0.3, 0.3, 0.7],
                meaningful=True,
            ),
            Gesture("figure-eight", eight, 0.22, meaningful=True),
            Gesture("poke", [[0, 60, 0], [0, 0, 0]], 0.3),
            Gesture("sweep", [[-80, 0, 0], [0, 0, 0]], 0.4),
            Gesture("nod", [[0, 0, 30], [0, 0, 0], [0, 0, 30], [0, 0, 0]], 0.15),
        )
    )


def fifth_vocabulary() -> Vocabulary:
    """A fifth repertoire, written after exemplar performance (``perform``) was designed.

    A check of that choice and of everything before it, evaluated once as it
    is; the filter change that followed (``ContingencyRule(inside=True)``) was
    checked on it unchanged (docs/demo.md, "Performed as an exemplar"). Meaningful: ``"chop"`` (a
    quick 140 mm stroke down, 0.25 s, and a slow return, 0.6 s) and ``"stir"``
    (a horizontal circle of 70 mm radius in the x-y plane through six
    via-points). Meaningless: ``"knock"`` (three quick 40 mm pokes forward),
    ``"raise"`` (90 mm up and back, the chop's opposite) and ``"sway"`` (60 mm
    to the right, to the left, and back). The person answers with ``"chop"``.

    Returns
    -------
    Vocabulary
    """
    angles = 2 * np.pi * np.arange(1, 7) / 6
    stir = np.c_[70 * np.sin(angles), 70 - 70 * np.cos(angles), np.zeros(6)]
    stir[-1] = 0.0
    knock = [[0, 40, 0], [0, 0, 0]] * 3
    return Vocabulary(
        (
            Gesture("chop", [[0, 0, -140], [0, 0, 0]], [0.25, 0.6], meaningful=True),
            Gesture("stir", np.round(stir, 6), 0.25, meaningful=True),
            Gesture("knock", knock, 0.15),
            Gesture("raise", [[0, 0, 90], [0, 0, 0]], 0.5),
            Gesture("sway", [[60, 0, 0], [-60, 0, 0], [0, 0, 0]], 0.4),
        )
    )


def sixth_vocabulary() -> Vocabulary:
    """A sixth repertoire, written after the cut's rest was bounded and rest-only keywords dropped.

    Written after ``CUT_WITHIN_GAP`` (the cut's rest no longer than the gap
    between pauses and rests) and ``MOVING_KEYWORDS``: a check of everything
    before it, evaluated once as it is (docs/demo.md, "A sixth vocabulary").
    It poses what the others do not together: a meaningful motion whose first
    stroke is a whole meaningless one, and a small quick one. Meaningful:
    ``"ell"`` (an L drawn in the x-z plane: 150 mm up, 150 mm right, then
    straight back to the start) and ``"rock"`` (three quick 40 mm rocks to the
    right and left, 0.2 s a stroke). Meaningless: ``"reach-up"`` (150 mm up and
    back: the ell's first stroke), ``"drift"`` (a slow 50 mm move to the left
    and back, 1 s each way) and ``"flick"`` (a quick 50 mm flick forward and
    up, and back). The person answers with ``"ell"``.

    Returns
    -------
    Vocabulary
    """
    rock = [[40, 0, 0], [-40, 0, 0]] * 3 + [[0, 0, 0]]
    return Vocabulary(
        (
            Gesture("ell", [[0, 0, 150], [150, 0, 150], [0, 0, 0]], [0.5, 0.5, 0.7], True),
            Gesture("rock", rock, 0.2, meaningful=True),
            Gesture("reach-up", [[0, 0, 150], [0, 0, 0]], 0.5),
            Gesture("drift", [[-50, 0, 0], [0, 0, 0]], 1.0),
            Gesture("flick", [[0, 40, 30], [0, 0, 0]], 0.15),
        )
    )


def seventh_vocabulary() -> Vocabulary:
    """A seventh repertoire, written after the noise floor and the robot's practice (2026-12-25).

    A check of everything before it, evaluated once as it is (docs/demo.md,
    "A seventh vocabulary"). It poses what the others do not: a meaningful
    motion along the depth axis whose opposite is a meaningless one, and a
    meaningful motion whose first stroke is a whole meaningless one, beside a
    small quick meaningless shake. Meaningful: ``"push"`` (150 mm forward,
    0.3 s, and a slow return, 0.6 s) and ``"zed"`` (a Z of 120 mm in the x-z
    plane: right, diagonally down and left, right, then straight back to the
    start). Meaningless: ``"pull"`` (80 mm back towards the body and out
    again), ``"bar"`` (120 mm right and back: the zed's first stroke) and
    ``"shake"`` (two quick 25 mm shakes up and down). The person answers with
    ``"push"``.

    Returns
    -------
    Vocabulary
    """
    zed = [[120, 0, 0], [0, 0, -120], [120, 0, -120], [0, 0, 0]]
    shake = [[0, 0, 25], [0, 0, -25]] * 2 + [[0, 0, 0]]
    return Vocabulary(
        (
            Gesture("push", [[0, 150, 0], [0, 0, 0]], [0.3, 0.6], meaningful=True),
            Gesture("zed", zed, [0.35, 0.45, 0.35, 0.8], meaningful=True),
            Gesture("pull", [[0, -80, 0], [0, 0, 0]], 0.4),
            Gesture("bar", [[120, 0, 0], [0, 0, 0]], 0.35),
            Gesture("shake", shake, 0.15),
        )
    )


#: Every repertoire by the name ``keymotion demo --vocabulary`` and the benchmarks use.
VOCABULARIES: Mapping[str, Callable[[], Vocabulary]] = {
    "paper": paper_vocabulary,
    "alternative": alternative_vocabulary,
    "held-out": held_out_vocabulary,
    "fourth": fourth_vocabulary,
    "fifth": fifth_vocabulary,
    "sixth": sixth_vocabulary,
    "seventh": seventh_vocabulary,
}


# ------------------------------------------------------------------ recordings


@dataclass(frozen=True, eq=False)
class Recording:
    """What the camera saw of the hand, with the truth the learner never sees.

    Attributes
    ----------
    X : ndarray, shape (T, 3)
        Hand position in mm, one row per frame.
    labels : ndarray of int, shape (T,)
        Index into ``names`` of the gesture covering each frame; -1 at rest.
    names : tuple of str
        The vocabulary's gesture names (the same for every recording of a tutor).
    spans : tuple of (str, int, int)
        ``(name, start, stop)`` frames of every repetition, ``stop`` exclusive,
        in time order.
    meaningful : ndarray of bool, shape (T,)
        Whether the frame belongs to a meaningful gesture.
    rate : float
        Frames per second.
    topic : str
        What the recording is: a gesture name (a topic session), ``"mixed"``,
        ``"reaction"`` or ``"idle"``.
    """

    X: FloatArray
    labels: IntArray
    names: tuple[str, ...]
    spans: tuple[tuple[str, int, int], ...]
    meaningful: BoolArray
    rate: float = 25.0
    topic: str = ""

    def __post_init__(self) -> None:
        X = np.asarray(self.X, dtype=np.float64)
        labels = np.asarray(self.labels, dtype=np.int64)
        meaningful = np.asarray(self.meaningful, dtype=bool)
        if X.ndim != 2 or X.shape[1] != 3:
            raise InvalidInputError(f"Recording X has shape {X.shape}; expected (T, 3).")
        T = X.shape[0]
        if labels.shape != (T,) or meaningful.shape != (T,):
            raise InvalidInputError(
                f"Recording labels {labels.shape} and meaningful {meaningful.shape} must both "
                f"have shape ({T},), one entry per frame of X."
            )
        if labels.size and (labels.min() < -1 or labels.max() >= len(self.names)):
            raise InvalidInputError(
                f"Recording labels must lie in [-1, {len(self.names)}); got "
                f"[{labels.min()}, {labels.max()}]."
            )
        object.__setattr__(self, "X", X)
        object.__setattr__(self, "labels", labels)
        object.__setattr__(self, "meaningful", meaningful)
        object.__setattr__(self, "names", tuple(self.names))
        object.__setattr__(self, "spans", tuple(tuple(s) for s in self.spans))

    @property
    def n_frames(self) -> int:
        """Number of frames ``T``."""
        return int(self.X.shape[0])

    @property
    def duration_s(self) -> float:
        """Length in seconds, ``T / rate``."""
        return self.n_frames / self.rate

    def count(self, name: str) -> int:
        """Number of repetitions of gesture ``name`` (complete or cut off by the end)."""
        return sum(1 for s in self.spans if s[0] == name)


@dataclass(frozen=True)
class Match:
    """How well a motion matches one meaningful gesture (see :meth:`SimulatedTutor.judge`).

    Attributes
    ----------
    name : str
        The gesture.
    distance : float
        Mean open-end DTW distance between the motion, rescaled to the
        template's extent, and the template, divided by that extent (0 = same
        shape).
    coverage : float
        Fraction of the template's path length that the motion went through.
    extent_ratio : float
        Size of the motion (diagonal of its bounding box) over the template's.
    accepted : bool
        Whether all three pass the tutor's thresholds.
    """

    name: str
    distance: float
    coverage: float
    extent_ratio: float
    accepted: bool


@dataclass(frozen=True, eq=False)
class _Template:
    path: FloatArray  # (m, 3), starts at 0
    extent: float
    arc: FloatArray  # (m,) cumulative path length, arc[-1] = total


class _Composer:
    """Writes one noise-free recording: rests near a drifting base, and gestures."""

    def __init__(
        self, tutor: SimulatedTutor, rng: np.random.Generator, n: int, start: FloatArray | None
    ) -> None:
        self.tutor, self.rng, self.n = tutor, rng, n
        rate = tutor.rate
        offset = rng.normal(0.0, tutor.base_offset_mm, 3)
        self.base = (
            tutor.base + offset + _stationary(rng, n, _BASE_TAU_S, tutor.base_drift_mm, rate)
        )
        self.X = np.empty((n, 3))
        self.labels = np.full(n, -1, dtype=np.int64)
        self.spans: list[tuple[str, int, int]] = []
        self.t = 0
        if start is None:
            self.pos = self.base[0] + rng.normal(0.0, tutor.sway_mm, 3)
        else:
            self.pos = start

    @property
    def left(self) -> int:
        return self.n - self.t

    def rest(self, k: int) -> None:
        """Hold the hand near the base for ``k`` frames (sway relaxes from where it is)."""
        k = min(k, self.left)
        if k <= 0:
            return
        tut, t = self.tutor, self.t
        y0 = self.pos - self.base[t]
        tt = np.arange(1, k + 1) / (tut.rate * _SWAY_TAU_S)
        # Critically damped return: continuous position and velocity at the hand-over.
        decay = (1.0 + tt) * np.exp(-tt)
        sway = _smooth_noise(self.rng, k, _SWAY_TAU_S, tut.sway_mm, tut.rate)
        self.X[t : t + k] = self.base[t : t + k] + decay[:, None] * y0 + sway
        self.t += k
        self.pos = self.X[self.t - 1].copy()

    def gesture(self, name: str, truncate: bool) -> bool:
        """Perform ``name`` from here; False if it does not fit (and ``truncate`` is off)."""
        disp = self.tutor._displacement(name, self.rng)
        k = len(disp)
        if k > self.left:
            if not truncate:
                return False
            k = self.left
        t = self.t
        self.X[t : t + k] = self.pos + disp[:k]
        self.labels[t : t + k] = self.tutor.vocabulary.index(name)
        self.spans.append((name, t, t + k))
        self.t += k
        self.pos = self.X[self.t - 1].copy()
        return True

    def finish(self, topic: str) -> Recording:
        tut = self.tutor
        freq = self.rng.uniform(*tut.tremor_hz)
        X = self.X + _tremor(self.rng, self.n, tut.tremor_mm, freq, tut.rate)
        X = X + self.rng.normal(0.0, tut.noise_mm, X.shape) if tut.noise_mm > 0 else X
        flags = np.array([g.meaningful for g in tut.vocabulary] + [False])
        return Recording(
            X=X,
            labels=self.labels,
            names=tut.vocabulary.names,
            spans=tuple(self.spans),
            meaningful=flags[self.labels],  # label -1 picks the trailing False
            rate=tut.rate,
            topic=topic,
        )


def _stationary(
    rng: np.random.Generator, n: int, tau_s: float, sd: float, rate: float
) -> FloatArray:
    """Stationary smooth noise (n, 3): :func:`_smooth_noise` after a burn-in of ``5 tau``."""
    burn = int(5 * tau_s * rate) + 1
    return _smooth_noise(rng, n + burn, tau_s, sd, rate)[burn:]


# --------------------------------------------------------------------- checks


def _positive(what: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise InvalidTypeError(f"{what} must be a number; got {value!r}.")
    v = float(value)
    if not math.isfinite(v) or v <= 0.0:
        raise InvalidInputError(f"{what} must be a positive finite number; got {value!r}.")
    return v


def _nonnegative(what: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise InvalidTypeError(f"{what} must be a number; got {value!r}.")
    v = float(value)
    if not math.isfinite(v) or v < 0.0:
        raise InvalidInputError(f"{what} must be a finite number >= 0; got {value!r}.")
    return v


def _fraction(what: str, value: object, upper: float = 1.0) -> float:
    v = _nonnegative(what, value)
    if v >= upper:
        raise InvalidInputError(f"{what} must lie in [0, {upper}); got {value!r}.")
    return v


def _interval(what: str, value: object, positive: bool = False) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise InvalidInputError(f"{what} must be a pair (low, high); got {value!r}.") from None
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi or lo < 0 or (positive and lo <= 0):
        bound = "0 < low" if positive else "0 <= low"
        raise InvalidInputError(f"{what} must satisfy {bound} <= high; got {value!r}.")
    return lo, hi


def _check_rng(rng: object) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise InvalidTypeError(
            f"rng must be a numpy.random.Generator; got {type(rng).__name__}. "
            "Pass numpy.random.default_rng(seed)."
        )
    return rng


def _check_motion(motion: object) -> FloatArray:
    try:
        P = np.asarray(motion, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidTypeError(
            f"robot_motion must be a numeric (T, 3) array; got {type(motion).__name__}."
        ) from None
    if P.ndim != 2 or P.shape[1] != 3 or P.shape[0] < 2:
        raise InvalidInputError(
            f"robot_motion has shape {P.shape}; expected (T, 3) with T >= 2: the hand "
            "position (x, y, z) in mm per frame (drop a constant column if present)."
        )
    bad = np.flatnonzero(~np.all(np.isfinite(P), axis=1))
    if bad.size:
        raise InvalidInputError(
            f"robot_motion contains NaN or inf at frame(s) {bad[:5].tolist()}; "
            "give finite positions."
        )
    return P


# ----------------------------------------------------------------------- tutor


class SimulatedTutor:
    """A simulated person who demonstrates gestures and reacts to a robot's motions.

    Parameters
    ----------
    vocabulary : Vocabulary, optional
        The person's gestures; :func:`paper_vocabulary` by default. Needs at
        least one meaningful gesture.
    rate : float, default 25.0
        Frames per second (the paper's camera: 25 Hz).
    base : (float, float, float), default (300, 0, 100)
        Mean rest position of the hand (mm).
    noise_mm : float, default 1.0
        Standard deviation of white sensor noise per axis (mm).
    tremor_mm : float, default 0.7
        RMS of physiological tremor per axis (mm), always present.
    tremor_hz : (float, float), default (8, 12)
        Range of the tremor's centre frequency, drawn per recording.
    sway_mm : float, default 2.0
        Standard deviation of the hand's slow postural sway around the base at
        rest (mm; smooth, correlation time about 0.5 s).
    base_drift_mm : float, default 4.0
        Standard deviation of the slow wandering of the base within a recording
        (mm; correlation time about 4 s).
    base_offset_mm : float, default 8.0
        Standard deviation of where the base lies in each recording (the person
        stands a little differently every time).
    amplitude_jitter : float, default 0.15
        Each repetition scales the gesture by a factor in ``1 +- amplitude_jitter``.
    speed_jitter : float, default 0.2
        Each repetition scales its durations by a factor in ``1 +- speed_jitter``
        (and each segment by another ``1 +- 0.1``).
    via_jitter_mm : float, default 5.0
        Standard deviation of the per-repetition displacement of every via-point.
    rotation_jitter_deg : float, default 8.0
        Each repetition is turned about the vertical by up to this angle and
        tilted by up to half of it.
    dwell_prob : float, default 0.25
        Chance of a short pause at each inner via-point; otherwise the next
        segment starts before the previous ends (rounded corners).
    dwell_s : (float, float), default (0.1, 0.4)
        Range of a pause's duration.
    max_overlap : float, default 0.25
        Largest overlap of consecutive segments, as a fraction of the shorter one.
    rest_s : (float, float), default (0.5, 2.5)
        Range of rest durations between gestures in a session.
    response : str, optional
        The gesture the person answers a meaningful robot motion with; the
        vocabulary's first meaningful gesture (``"up-down"``) by default.
    reaction_s : float, default 5.0
        Length of a reaction window (the paper: about 5 s).
    latency_s : (float, float), default (0.3, 1.0)
        Range of the delay before the person answers.
    fidget_prob : float, default 0.5
        Chance that the person makes one meaningless gesture in a window where
        they do not answer (the paper: the robot still saw meaningless motion).
    max_distance : float, default 0.15
        :meth:`judge` threshold on :attr:`Match.distance`.
    min_coverage : float, default 0.6
        :meth:`judge` threshold on :attr:`Match.coverage`.
    extent_range : (float, float), default (0.5, 2.0)
        :meth:`judge` range of :attr:`Match.extent_ratio`.

    Examples
    --------
    >>> import numpy as np
    >>> tutor = SimulatedTutor()
    >>> rng = np.random.default_rng(0)
    >>> sessions = tutor.record_sessions(rng)
    >>> len(sessions), sessions[0].X.shape
    (21, (500, 3))
    >>> tutor.judge(tutor.perform("up-down", rng))
    'up-down'
    """

    def __init__(
        self,
        vocabulary: Vocabulary | None = None,
        *,
        rate: float = 25.0,
        base: Sequence[float] = (300.0, 0.0, 100.0),
        noise_mm: float = 1.0,
        tremor_mm: float = 0.7,
        tremor_hz: tuple[float, float] = (8.0, 12.0),
        sway_mm: float = 2.0,
        base_drift_mm: float = 4.0,
        base_offset_mm: float = 8.0,
        amplitude_jitter: float = 0.15,
        speed_jitter: float = 0.2,
        via_jitter_mm: float = 5.0,
        rotation_jitter_deg: float = 8.0,
        dwell_prob: float = 0.25,
        dwell_s: tuple[float, float] = (0.1, 0.4),
        max_overlap: float = 0.25,
        rest_s: tuple[float, float] = (0.5, 2.5),
        response: str | None = None,
        reaction_s: float = 5.0,
        latency_s: tuple[float, float] = (0.3, 1.0),
        fidget_prob: float = 0.5,
        max_distance: float = 0.15,
        min_coverage: float = 0.6,
        extent_range: tuple[float, float] = (0.5, 2.0),
    ) -> None:
        vocab = paper_vocabulary() if vocabulary is None else vocabulary
        if not isinstance(vocab, Vocabulary):
            raise InvalidTypeError(
                f"vocabulary must be a Vocabulary; got {type(vocab).__name__}. "
                "Build one with Vocabulary((Gesture(...), ...))."
            )
        if not vocab.meaningful_names:
            raise InvalidInputError(
                f"vocabulary has no meaningful gesture (names {list(vocab.names)}); mark at "
                "least one Gesture meaningful=True."
            )
        self.vocabulary = vocab
        self.rate = _positive("rate", rate)
        b = np.asarray(base, dtype=np.float64)
        if b.shape != (3,) or not np.all(np.isfinite(b)):
            raise InvalidInputError(f"base must be 3 finite numbers (mm); got {base!r}.")
        self.base = b
        self.noise_mm = _nonnegative("noise_mm", noise_mm)
        self.tremor_mm = _nonnegative("tremor_mm", tremor_mm)
        self.tremor_hz = _interval("tremor_hz", tremor_hz, positive=True)
        self.sway_mm = _nonnegative("sway_mm", sway_mm)
        self.base_drift_mm = _nonnegative("base_drift_mm", base_drift_mm)
        self.base_offset_mm = _nonnegative("base_offset_mm", base_offset_mm)
        self.amplitude_jitter = _fraction("amplitude_jitter", amplitude_jitter)
        self.speed_jitter = _fraction("speed_jitter", speed_jitter, upper=0.9)
        self.via_jitter_mm = _nonnegative("via_jitter_mm", via_jitter_mm)
        self.rotation_jitter_deg = _nonnegative("rotation_jitter_deg", rotation_jitter_deg)
        self.dwell_prob = _nonnegative("dwell_prob", dwell_prob)
        if self.dwell_prob > 1.0:
            raise InvalidInputError(f"dwell_prob must lie in [0, 1]; got {dwell_prob!r}.")
        self.dwell_s = _interval("dwell_s", dwell_s)
        self.max_overlap = _fraction("max_overlap", max_overlap)
        self.rest_s = _interval("rest_s", rest_s, positive=True)
        if response is None:
            response = vocab.meaningful_names[0]
        vocab.index(response)
        self.response = response
        self.reaction_s = _positive("reaction_s", reaction_s)
        if round(self.reaction_s * self.rate) < 1:
            raise InvalidInputError(
                f"reaction_s * rate = {self.reaction_s * self.rate:g} frames; need at least 1."
            )
        self.latency_s = _interval("latency_s", latency_s)
        self.fidget_prob = _nonnegative("fidget_prob", fidget_prob)
        if self.fidget_prob > 1.0:
            raise InvalidInputError(f"fidget_prob must lie in [0, 1]; got {fidget_prob!r}.")
        self.max_distance = _positive("max_distance", max_distance)
        self.min_coverage = _nonnegative("min_coverage", min_coverage)
        if self.min_coverage > 1.0:
            raise InvalidInputError(f"min_coverage must lie in [0, 1]; got {min_coverage!r}.")
        self.extent_range = _interval("extent_range", extent_range, positive=True)
        self._templates = {g.name: self._make_template(g) for g in vocab if g.meaningful}

    # ------------------------------------------------------------ generation

    def _displacement(self, name: str, rng: np.random.Generator) -> FloatArray:
        """One noise-free repetition of ``name`` as displacements (T, 3) from its start."""
        g = self.vocabulary[name]
        K = g.n_segments
        amp = 1.0 + rng.uniform(-self.amplitude_jitter, self.amplitude_jitter)
        rot = math.radians(self.rotation_jitter_deg)
        R = _rotation(
            rng.uniform(-rot, rot), rng.uniform(-rot / 2, rot / 2), rng.uniform(-rot / 2, rot / 2)
        )
        via = (amp * g.via_points) @ R.T + rng.normal(0.0, self.via_jitter_mm, (K, 3))
        speed = 1.0 + rng.uniform(-self.speed_jitter, self.speed_jitter)
        durs = g.segment_durations * speed * rng.uniform(0.9, 1.1, K)
        durs = np.maximum(durs, 2.0 / self.rate)
        onsets = np.zeros(K)
        dwell = rng.random(K) < self.dwell_prob
        pause = rng.uniform(*self.dwell_s, K)
        overlap = rng.uniform(0.0, self.max_overlap, K)
        for k in range(1, K):
            prev_end = onsets[k - 1] + durs[k - 1]
            if dwell[k]:
                onsets[k] = prev_end + pause[k]
            else:
                onsets[k] = prev_end - overlap[k] * min(durs[k - 1], durs[k])
        if not g.returns_to_start:
            # The hand does not stay out: a relaxed movement back ends the gesture.
            back = float(np.linalg.norm(via[-1]))
            d = max(0.4, 0.004 * back) * rng.uniform(0.8, 1.2)
            onsets = np.append(onsets, onsets[-1] + durs[-1] + rng.uniform(*self.dwell_s))
            durs = np.append(durs, d)
            via = np.vstack([via, rng.normal(0.0, self.via_jitter_mm, (1, 3))])
        inc = np.diff(via, axis=0, prepend=np.zeros((1, 3)))
        return _superpose(inc, onsets, durs, self.rate)

    def perform(
        self, name: str, rng: np.random.Generator, start: npt.ArrayLike | None = None
    ) -> FloatArray:
        """One repetition of a gesture, as the camera sees it.

        Parameters
        ----------
        name : str
            A gesture of the vocabulary.
        rng : numpy.random.Generator
        start : array_like, shape (3,), optional
            Where the hand is just before the first frame (mm); the base by default.

        Returns
        -------
        ndarray, shape (T, 3)
            Frames every ``1 / rate`` s after the start, with tremor and sensor
            noise; ``T`` varies with the repetition's speed, dwells and overlaps.

        Raises
        ------
        InvalidInputError
            Unknown ``name`` or a bad ``start``.
        """
        rng = _check_rng(rng)
        self.vocabulary.index(name)
        if start is None:
            p0 = self.base
        else:
            p0 = np.asarray(start, dtype=np.float64)
            if p0.shape != (3,) or not np.all(np.isfinite(p0)):
                raise InvalidInputError(f"start must be 3 finite numbers (mm); got {start!r}.")
        disp = self._displacement(name, rng)
        n = len(disp)
        freq = rng.uniform(*self.tremor_hz)
        X = p0 + disp + _tremor(rng, n, self.tremor_mm, freq, self.rate)
        if self.noise_mm > 0:
            X = X + rng.normal(0.0, self.noise_mm, X.shape)
        return X

    def _topic_weights(self, topic: object) -> tuple[list[str], FloatArray]:
        if isinstance(topic, str):
            self.vocabulary.index(topic)
            return [topic], np.ones(1)
        if isinstance(topic, Mapping):
            names = [str(k) for k in topic]
            try:
                w = np.array([float(topic[k]) for k in topic])
            except (TypeError, ValueError):
                raise InvalidInputError(
                    f"topic weights must be numbers; got {dict(topic)}."
                ) from None
        elif isinstance(topic, Sequence):
            names = [str(k) for k in topic]
            w = np.ones(len(names))
        else:
            raise InvalidTypeError(
                "topic must be a gesture name, a list of names or a mapping name -> weight; "
                f"got {type(topic).__name__}."
            )
        if not names:
            raise InvalidInputError("topic is empty; give at least one gesture name.")
        for n in names:
            self.vocabulary.index(n)
        if not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
            raise InvalidInputError(
                f"topic weights must be >= 0 with a positive sum; got {w.tolist()}."
            )
        return names, w / w.sum()

    def _rest_frames(self, rng: np.random.Generator) -> int:
        return max(1, int(round(rng.uniform(*self.rest_s) * self.rate)))

    def record_session(
        self,
        topic: str | Sequence[str] | Mapping[str, float],
        rng: np.random.Generator,
        duration_s: float = 20.0,
        *,
        label: str | None = None,
    ) -> Recording:
        """One unsegmented session: rests and gestures alternate for ``duration_s``.

        The session opens with a rest; then the person picks a gesture from
        ``topic``, performs it from where the hand is, rests, and so on. A
        gesture that would not end before the recording stops is not started;
        the hand rests instead.

        Parameters
        ----------
        topic : str, sequence of str, or mapping str -> float
            One gesture repeated, gestures drawn uniformly, or drawn with these
            weights.
        rng : numpy.random.Generator
        duration_s : float, default 20.0
            Length; the recording has ``round(duration_s * rate)`` frames.
        label : str, optional
            :attr:`Recording.topic`; the gesture name for a single-name topic,
            else ``"mixed"``.

        Returns
        -------
        Recording

        Raises
        ------
        InvalidInputError
            Unknown gesture names, bad weights or a non-positive duration.
        """
        rng = _check_rng(rng)
        names, p = self._topic_weights(topic)
        duration_s = _positive("duration_s", duration_s)
        n = int(round(duration_s * self.rate))
        if n < 1:
            raise InvalidInputError(f"duration_s * rate = {duration_s * self.rate:g} < 1 frame.")
        comp = _Composer(self, rng, n, None)
        comp.rest(self._rest_frames(rng))
        while comp.left > 0:
            name = names[int(rng.choice(len(names), p=p))]
            if not comp.gesture(name, truncate=False):
                comp.rest(comp.left)
                break
            comp.rest(self._rest_frames(rng))
        if label is None:
            label = names[0] if isinstance(topic, str) else "mixed"
        return comp.finish(label)

    def record_sessions(
        self,
        rng: np.random.Generator,
        n_per_topic: int = 7,
        duration_s: float = 20.0,
        *,
        meaningless_share: float = 0.5,
    ) -> list[Recording]:
        """The paper's training sessions (§3.1; SPEC §1).

        For each meaningful gesture in vocabulary order, ``n_per_topic``
        sessions repeating it; then ``n_per_topic`` mixed sessions drawing every
        gesture at random. With :func:`paper_vocabulary`: sessions 1–7 up-down,
        8–14 square, 15–21 mixed (21 in all).

        Parameters
        ----------
        rng : numpy.random.Generator
        n_per_topic : int, default 7
        duration_s : float, default 20.0
        meaningless_share : float, default 0.5
            Chance that a gesture of a mixed session is a meaningless one (shared
            equally among them; the meaningful gestures share the rest). Ignored
            if the vocabulary has no meaningless gesture.

        Returns
        -------
        list of Recording
            ``(n_meaningful + 1) * n_per_topic`` sessions.
        """
        rng = _check_rng(rng)
        if isinstance(n_per_topic, bool) or not isinstance(n_per_topic, int | np.integer):
            raise InvalidTypeError(f"n_per_topic must be an integer; got {n_per_topic!r}.")
        if n_per_topic < 1:
            raise InvalidInputError(f"n_per_topic must be >= 1; got {n_per_topic}.")
        share = _nonnegative("meaningless_share", meaningless_share)
        if share > 1.0:
            raise InvalidInputError(f"meaningless_share must lie in [0, 1]; got {share}.")
        good, bad = self.vocabulary.meaningful_names, self.vocabulary.meaningless_names
        if not bad:
            share = 0.0
        mixed = {g: (1.0 - share) / len(good) for g in good}
        mixed.update({g: share / len(bad) for g in bad})
        out = [self.record_session(g, rng, duration_s) for g in good for _ in range(n_per_topic)]
        out += [
            self.record_session(mixed, rng, duration_s, label="mixed") for _ in range(n_per_topic)
        ]
        return out

    # ---------------------------------------------------------------- judging

    def _make_template(self, g: Gesture) -> _Template:
        path = _trim(g.template(self.rate), 0.05)
        path = path - path[0]
        extent = float(np.linalg.norm(np.ptp(path, axis=0)))
        seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
        arc = np.concatenate([[0.0], np.cumsum(seg)])
        return _Template(path, extent, arc)

    def similarity(self, robot_motion: npt.ArrayLike) -> dict[str, Match]:
        """How much the motion looks like each meaningful gesture.

        Judged on the trajectory alone. The motion's still lead-in and tail
        (frames within 5 % of its size of its first/last frame) are dropped and
        its start is moved to the origin, like each gesture's noise-free
        :meth:`Gesture.template` (mean durations). Then, per gesture:

        * ``extent_ratio``: the diagonal of the motion's bounding box over the
          template's;
        * the motion is rescaled to the template's size and aligned to it by
          open-end dynamic time warping (all of the motion against a prefix of
          the template, so slower, faster and unfinished motions align);
          ``distance`` is the mean distance of aligned frames over the
          template's size, and ``coverage`` the fraction of the template's path
          length up to the last aligned frame.

        Parameters
        ----------
        robot_motion : array_like, shape (T, 3)
            Hand positions in mm at the tutor's rate, T >= 2.

        Returns
        -------
        dict of str -> Match
            One entry per meaningful gesture, in vocabulary order.

        Raises
        ------
        InvalidInputError
            Wrong shape, fewer than 2 frames, NaN or inf.
        """
        P = _check_motion(robot_motion)
        P = _trim(P, 0.05)
        P = P - P[0]
        ext = float(np.linalg.norm(np.ptp(P, axis=0)))
        lo, hi = self.extent_range
        out: dict[str, Match] = {}
        for name, tpl in self._templates.items():
            ratio = ext / tpl.extent
            if ext > 0.0:
                q = np.ascontiguousarray(P * (tpl.extent / ext))
                cost, j = _open_end_dtw(q, tpl.path)
                distance = float(cost) / tpl.extent
                coverage = float(tpl.arc[int(j)] / tpl.arc[-1])
            else:
                distance, coverage = math.inf, 0.0
            ok = (
                distance <= self.max_distance
                and coverage >= self.min_coverage
                and lo <= ratio <= hi
            )
            out[name] = Match(name, distance, coverage, ratio, bool(ok))
        return out

    def self_recognition(self, rng: np.random.Generator, n: int = 50) -> dict[str, float]:
        """How often the person deems their own performance of each meaningful gesture that one.

        The share of ``n`` performances (:meth:`perform`, without the
        sensor's noise: the person judges what they see, not what the camera
        records) of every meaningful gesture that :meth:`judge` takes for it.
        Near 1 for the built-in vocabularies (``tests/test_tutor.py`` asks 95
        of 100). Much lower means the judge is too strict for the gesture: a
        small gesture against the person's own variability (``via_jitter_mm``,
        tremor), judged within ``max_distance`` of its size. The robot cannot then earn
        an answer to it, however well it performs it, so the filter's ground
        truth means little (``keymotion demo`` warns below 0.9).

        Parameters
        ----------
        rng : numpy.random.Generator
        n : int, default 50
            Performances per gesture.

        Returns
        -------
        dict of str to float
            Per meaningful gesture, in vocabulary order.
        """
        rng = _check_rng(rng)
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise InvalidInputError(f"n must be an integer >= 1 (performances); got {n!r}.")
        seen = copy.copy(self)
        seen.noise_mm = 0.0
        return {
            name: sum(self.judge(seen.perform(name, rng)) == name for _ in range(int(n))) / n
            for name in self.vocabulary.meaningful_names
        }

    def judge(self, robot_motion: npt.ArrayLike) -> str | None:
        """Does the robot's motion look like one of the person's meaningful gestures?

        Accepted when, for that gesture (see :meth:`similarity`), ``distance <=
        max_distance`` (0.15: aligned frames are on average within 15 % of the
        gesture's size of the template), ``coverage >= min_coverage`` (0.6: most
        of the gesture's path was gone through; going up without coming down is
        only half an up-down) and the size ratio lies in ``extent_range``
        ((0.5, 2): a motion that barely moves is no up-down).

        Parameters
        ----------
        robot_motion : array_like, shape (T, 3)
            Hand positions in mm at the tutor's rate.

        Returns
        -------
        str or None
            The accepted gesture with the smallest distance, or None.
        """
        matches = [m for m in self.similarity(robot_motion).values() if m.accepted]
        if not matches:
            return None
        return min(matches, key=lambda m: m.distance).name

    # --------------------------------------------------------------- reacting

    @property
    def reaction_frames(self) -> int:
        """Frames in a reaction (or idle) window, ``round(reaction_s * rate)``."""
        return int(round(self.reaction_s * self.rate))

    def _idle_window(
        self, rng: np.random.Generator, start: FloatArray | None, topic: str
    ) -> Recording:
        n = self.reaction_frames
        comp = _Composer(self, rng, n, start)
        fidgets = self.vocabulary.meaningless_names
        if fidgets and rng.random() < self.fidget_prob:
            name = fidgets[int(rng.integers(len(fidgets)))]
            comp.rest(int(rng.integers(0, max(1, n // 2))))
            comp.gesture(name, truncate=True)
        comp.rest(comp.left)
        return comp.finish(topic)

    def _start(self, start: npt.ArrayLike | None) -> FloatArray | None:
        if start is None:
            return None
        p0 = np.asarray(start, dtype=np.float64)
        if p0.shape != (3,) or not np.all(np.isfinite(p0)):
            raise InvalidInputError(f"start must be 3 finite numbers (mm); got {start!r}.")
        return p0

    def react_recording(
        self,
        robot_motion: npt.ArrayLike,
        rng: np.random.Generator,
        start: npt.ArrayLike | None = None,
    ) -> Recording:
        """The person's behaviour in the window after watching the robot (SPEC §6).

        If :meth:`judge` finds the motion meaningful, the person rests for a
        latency drawn from ``latency_s``, performs ``response`` (cut off if it
        does not fit) and rests until the window ends. Otherwise they ignore
        it: rest, with one meaningless fidget at a random time with chance
        ``fidget_prob`` (as :meth:`idle`).

        Parameters
        ----------
        robot_motion : array_like, shape (T, 3)
        rng : numpy.random.Generator
        start : array_like, shape (3,), optional
            Where the hand is when the window opens; near the base by default.

        Returns
        -------
        Recording
            Exactly :attr:`reaction_frames` frames; topic ``"reaction"``.
        """
        rng = _check_rng(rng)
        p0 = self._start(start)
        if self.judge(robot_motion) is None:
            return self._idle_window(rng, p0, "reaction")
        comp = _Composer(self, rng, self.reaction_frames, p0)
        comp.rest(max(1, int(round(rng.uniform(*self.latency_s) * self.rate))))
        comp.gesture(self.response, truncate=True)
        comp.rest(comp.left)
        return comp.finish("reaction")

    def react(
        self,
        robot_motion: npt.ArrayLike,
        rng: np.random.Generator,
        start: npt.ArrayLike | None = None,
    ) -> FloatArray:
        """The hand motion of :meth:`react_recording`, shape ``(reaction_frames, 3)``."""
        return self.react_recording(robot_motion, rng, start).X

    def idle_recording(
        self, rng: np.random.Generator, start: npt.ArrayLike | None = None
    ) -> Recording:
        """A window in which the robot showed nothing: rest, maybe one meaningless fidget.

        The baseline for contingency tests; same length and fidget chance as an
        ignored reaction. Topic ``"idle"``.
        """
        rng = _check_rng(rng)
        return self._idle_window(rng, self._start(start), "idle")

    def idle(self, rng: np.random.Generator, start: npt.ArrayLike | None = None) -> FloatArray:
        """The hand motion of :meth:`idle_recording`, shape ``(reaction_frames, 3)``."""
        return self.idle_recording(rng, start).X


# ------------------------------------------------------------- a person from plain data

#: The keys of one gesture in :func:`person_from_mapping`'s ``gestures``.
_GESTURE_KEYS = ("name", "via_points", "durations", "meaningful")


def _person_settings() -> dict[str, Any]:
    """:class:`SimulatedTutor`'s settings besides the vocabulary and response, with defaults."""
    parameters = inspect.signature(SimulatedTutor).parameters
    return {k: p.default for k, p in parameters.items() if k not in ("vocabulary", "response")}


def person_from_mapping(mapping: Mapping[str, Any], where: str = "person") -> SimulatedTutor:
    """A simulated person from plain data: a study's own gestures, and how the person moves.

    What ``keymotion demo --vocabulary FILE`` reads from a TOML or JSON file,
    so the paper's experiment can be run on motions like one's own before
    recording them (docs/cli.md, "A simulated person of your own").

    Parameters
    ----------
    mapping : mapping
        ``gestures``: a list of gestures, each with ``name``, ``via_points``
        (displacements in mm from where the gesture starts, x right, y forward,
        z up, as :class:`Gesture`), ``durations`` (seconds per segment, or one
        number for all) and ``meaningful`` (default false; at least one must be
        true). Optional ``response``: the gesture the person answers a
        meaningful motion with (default: the first meaningful one). Optional
        ``person``: :class:`SimulatedTutor` settings by name (``noise_mm``,
        ``rest_s``, ``dwell_s``, ...).
    where : str
        Names the source (e.g. the file) in error messages.

    Returns
    -------
    SimulatedTutor

    Examples
    --------
    >>> tutor = person_from_mapping({
    ...     "gestures": [
    ...         {"name": "nod", "via_points": [[0, 0, -40], [0, 0, 0]], "durations": 0.3,
    ...          "meaningful": True},
    ...         {"name": "reach", "via_points": [[80, 60, 0], [0, 0, 0]], "durations": 0.5},
    ...     ],
    ...     "person": {"noise_mm": 3.0},
    ... })
    >>> tutor.vocabulary.meaningful_names, tutor.response, tutor.noise_mm
    (('nod',), 'nod', 3.0)
    """
    if not isinstance(mapping, Mapping):
        raise InvalidInputError(
            f"{where}: expected a table with 'gestures' (and optionally 'response' and "
            f"'person'); got {type(mapping).__name__}."
        )
    unknown = sorted(set(map(str, mapping)) - {"gestures", "response", "person"})
    if unknown:
        raise InvalidInputError(
            f"{where}: unknown key {unknown[0]!r}; the keys are 'gestures', 'response' and "
            "'person'."
        )
    gestures = mapping.get("gestures")
    if not isinstance(gestures, Sequence) or isinstance(gestures, str) or not gestures:
        raise InvalidInputError(
            f"{where}: 'gestures' must be a non-empty list of gestures (name, via_points, "
            f"durations, meaningful); got {gestures!r}."
        )
    try:  # a gesture's or the vocabulary's own checks, said of the source
        vocabulary = Vocabulary(
            tuple(_gesture(g, f"gesture {i + 1}") for i, g in enumerate(gestures))
        )
    except (InvalidInputError, InvalidTypeError) as exc:
        raise type(exc)(f"{where}: {exc}") from None
    settings = mapping.get("person", {})
    if not isinstance(settings, Mapping):
        raise InvalidInputError(
            f"{where}: 'person' must be a table of SimulatedTutor settings (e.g. noise_mm = 3); "
            f"got {settings!r}."
        )
    known = _person_settings()
    for key in settings:
        if key not in known:
            raise InvalidInputError(
                f"{where}: unknown person setting {key!r}; the settings are "
                f"{', '.join(sorted(known))}."
            )
    response = mapping.get("response")
    if response is not None and (not isinstance(response, str) or response not in
                                 vocabulary.names):  # fmt: skip
        raise InvalidInputError(
            f"{where}: response {response!r} is none of the gestures {list(vocabulary.names)}."
        )
    values: dict[str, Any] = {
        str(k): tuple(v) if isinstance(v, list) else v for k, v in settings.items()
    }
    try:
        return SimulatedTutor(vocabulary=vocabulary, response=response, **values)
    except (InvalidInputError, InvalidTypeError) as exc:
        raise type(exc)(f"{where}: {exc}") from None


def _gesture(item: object, where: str) -> Gesture:
    if not isinstance(item, Mapping):
        raise InvalidInputError(
            f"{where} must be a table with {', '.join(_GESTURE_KEYS)}; got {item!r}."
        )
    unknown = sorted(set(map(str, item)) - set(_GESTURE_KEYS))
    missing = [k for k in _GESTURE_KEYS[:3] if k not in item]
    if unknown or missing:
        bad = f"unknown key {unknown[0]!r}" if unknown else f"no {missing[0]!r}"
        raise InvalidInputError(
            f"{where}: {bad}; a gesture has name, via_points, durations and meaningful "
            "(default false)."
        )
    return Gesture(item["name"], item["via_points"], item["durations"],
                   item.get("meaningful", False))  # fmt: skip


def person_mapping(tutor: SimulatedTutor) -> dict[str, Any]:
    """The plain data :func:`person_from_mapping` reads, of ``tutor``: its gestures and response.

    Settings of the person that differ from :class:`SimulatedTutor`'s defaults
    go under ``person``, so ``person_from_mapping(person_mapping(t))`` moves as
    ``t`` does.
    """
    changed: dict[str, Any] = {}
    for key, default in _person_settings().items():
        value = getattr(tutor, key)
        plain = np.asarray(value, dtype=np.float64).tolist()
        if plain != np.asarray(default, dtype=np.float64).tolist():
            changed[key] = plain
    record: dict[str, Any] = {
        "gestures": [
            {
                "name": g.name,
                "via_points": g.via_points.tolist(),
                "durations": g.segment_durations.tolist(),
                "meaningful": g.meaningful,
            }
            for g in tutor.vocabulary.gestures
        ],
        "response": tutor.response,
    }
    if changed:
        record["person"] = changed
    return record
