"""Keyword -> motion: turn a letter n-gram back into a trajectory (paper footnote 6, SPEC §5).

A keyword's letters fix which AR regime runs in which order. What the letters
do not fix, how long each regime runs and where the motion starts, is learned
from the keyword's occurrences in the training documents (SPEC M1–M2); a
noise-free AR rollout then produces the motion (SPEC M3).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._types import FloatArray, IntArray, Letters
from .documents import Document
from .errors import InvalidInputError
from .sarm import SarmParams

__all__ = ["KeyMotion", "keyword_motion", "rollout"]


@dataclass(frozen=True, eq=False)
class KeyMotion:
    """A keyword made into a motion the robot can perform.

    Attributes
    ----------
    letters : tuple of int
        The letters performed: the keyword, or with
        ``KeyMotionLearner(joined_motions=True)`` possibly its typical joined
        reading (:func:`keymotion.pipeline.typical_reading`).
    durations : ndarray of int, shape (n,)
        Frames each letter's regime runs: ``d_k``, the mean run length of
        position ``k`` over the keyword's occurrences, rounded half up, at least 1.
    start : ndarray, shape (p, D)
        Starting point ``x_0``: the mean over occurrences of the ``p`` frames just
        before the first run (the AR input of that run).
    trajectory : ndarray, shape (p + sum(durations), D)
        ``start`` followed by the noise-free rollout; ``(1 + sum d_k, D)`` for
        the paper's order-1 model.
    n_occurrences : int
        Occurrences the durations and start were averaged over.
    """

    letters: Letters
    durations: IntArray
    start: FloatArray
    trajectory: FloatArray
    n_occurrences: int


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
