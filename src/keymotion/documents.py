"""Documents: per-frame hidden states run-length compressed into letters (SPEC §3).

The most likely state per frame, ``s_t* = argmax_j W_t^j`` (paper Eq. 11),
is compressed by dropping repeats (paper Fig. 3): ``0 0 0 3 3 1`` becomes the
document ``(0, 3, 1)`` with durations ``(3, 2, 1)`` and start frames
``(0, 3, 5)``. Durations and start frames are kept so every letter maps back to
the frames it covers (needed to turn a keyword back into a motion, SPEC §5).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from ._types import IntArray, Letters
from .errors import InvalidInputError, InvalidTypeError

__all__ = ["Document", "as_letters", "compress", "inside"]


@dataclass(frozen=True, eq=False)
class Document:
    """One session written as letters with repeats collapsed.

    Attributes
    ----------
    letters : tuple of int, length N
        Hidden-state indices; no two neighbours are equal.
    durations : ndarray of int, shape (N,)
        Number of frames each letter's run lasts (``>= 1``).
    starts : ndarray of int, shape (N,)
        Frame index (into the session array) where each run starts.

    Notes
    -----
    ``starts[k] + durations[k] == starts[k + 1]``; the runs tile the frames
    ``starts[0] .. starts[0] + durations.sum()``. For a SARM the first frame of a
    session has no predecessor and carries no state (SPEC §2.3), so documents
    made by :meth:`keymotion.SARM.documents` start at frame 1.
    """

    letters: Letters
    durations: IntArray
    starts: IntArray

    def __post_init__(self) -> None:
        n = len(self.letters)
        durations = np.asarray(self.durations, dtype=np.int64)
        starts = np.asarray(self.starts, dtype=np.int64)
        if durations.shape != (n,) or starts.shape != (n,):
            raise InvalidInputError(
                f"Document has {n} letters but durations of shape {durations.shape} and "
                f"starts of shape {starts.shape}; expected both ({n},)."
            )
        if n and durations.min() < 1:
            raise InvalidInputError(f"Document durations must be >= 1, got min {durations.min()}.")
        if n > 1 and not np.array_equal(starts[1:], starts[:-1] + durations[:-1]):
            raise InvalidInputError(
                "Document runs must be contiguous: starts[k+1] == starts[k] + durations[k]."
            )
        letters = tuple(int(a) for a in self.letters)
        if any(a == b for a, b in zip(letters, letters[1:], strict=False)):
            raise InvalidInputError(
                "Document letters must have no two equal neighbours; use compress() to "
                "run-length encode a state sequence."
            )
        durations.setflags(write=False)
        starts.setflags(write=False)
        object.__setattr__(self, "letters", letters)
        object.__setattr__(self, "durations", durations)
        object.__setattr__(self, "starts", starts)

    def __len__(self) -> int:
        return len(self.letters)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Document):
            return NotImplemented
        return (
            self.letters == other.letters
            and np.array_equal(self.durations, other.durations)
            and np.array_equal(self.starts, other.starts)
        )

    __hash__ = None  # type: ignore[assignment]

    @property
    def n_frames(self) -> int:
        """Total number of frames covered, ``durations.sum()``."""
        return int(self.durations.sum())

    def span(self, i: int, n: int) -> tuple[int, int]:
        """Frames ``[start, stop)`` covered by letters ``i .. i + n - 1``."""
        if not (0 <= i and n >= 1 and i + n <= len(self.letters)):
            raise InvalidInputError(
                f"span({i}, {n}) is outside a document of {len(self.letters)} letters."
            )
        return int(self.starts[i]), int(self.starts[i + n - 1] + self.durations[i + n - 1])

    def states(self) -> IntArray:
        """Expand back to one state per frame, shape ``(n_frames,)``."""
        return np.repeat(np.asarray(self.letters, dtype=np.int64), self.durations)


def compress(states: Sequence[int] | IntArray, offset: int = 0) -> Document:
    """Run-length compress a state sequence into a :class:`Document` (SPEC §3).

    Parameters
    ----------
    states : array-like of int, shape (T,)
        One hidden-state index per frame.
    offset : int, default 0
        Frame index of ``states[0]`` in the session (``1`` for SARM states,
        which start at the second frame).

    Returns
    -------
    Document

    Examples
    --------
    >>> d = compress([0, 0, 0, 3, 3, 1])
    >>> d.letters, d.durations.tolist(), d.starts.tolist()
    ((0, 3, 1), [3, 2, 1], [0, 3, 5])
    """
    s = _as_int_array(states, "states")
    if s.size == 0:
        empty = np.zeros(0, dtype=np.int64)
        return Document((), empty, empty)
    change = np.flatnonzero(s[1:] != s[:-1]) + 1
    starts = np.concatenate(([0], change))
    durations = np.diff(np.concatenate((starts, [s.size])))
    return Document(tuple(s[starts].tolist()), durations, starts + int(offset))


def as_letters(document: Document | Iterable[int], name: str = "document") -> Letters:
    """Letters of a :class:`Document` or of any sequence of integers, as a tuple."""
    if isinstance(document, Document):
        return document.letters
    if isinstance(document, str | bytes):
        raise InvalidTypeError(
            f"{name} is a {type(document).__name__} ({document!r:.40}); expected a sequence "
            "of integer letters, e.g. [1, 2, 3] (for '123' use [int(c) for c in '123'])."
        )
    try:
        return tuple(_as_int_array(list(document), name).tolist())
    except TypeError as exc:
        raise InvalidTypeError(
            f"{name} is a {type(document).__name__}; expected a Document or a sequence of "
            "integer letters."
        ) from exc


def _as_int_array(values: Sequence[int] | IntArray, name: str) -> IntArray:
    arr = np.asarray(values)
    if arr.ndim != 1:
        raise InvalidInputError(f"{name} must be one-dimensional, got shape {arr.shape}.")
    if arr.size == 0:
        return np.zeros(0, dtype=np.int64)
    if arr.dtype == bool or not (
        np.issubdtype(arr.dtype, np.integer)
        or (
            np.issubdtype(arr.dtype, np.floating)
            and np.all(np.isfinite(arr))
            and np.all(arr == np.round(arr))
        )
    ):
        bad = next((v for v in arr.tolist() if not _is_integral(v)), arr.dtype)
        raise InvalidTypeError(
            f"{name} must hold integer letters (hidden-state indices); got {bad!r} "
            f"(dtype {arr.dtype}). Convert with np.asarray(x).astype(int) if the values are whole."
        )
    return arr.astype(np.int64)


def _is_integral(v: object) -> bool:
    if isinstance(v, bool):
        return False
    if isinstance(v, int | np.integer):
        return True
    return isinstance(v, float) and v.is_integer()


def inside(short: Sequence[int], long: Sequence[int]) -> bool:
    """Whether ``short`` is a contiguous part of the longer keyword ``long``.

    Examples
    --------
    >>> inside((5, 7, 8, 6), (5, 7, 8, 6, 7, 0)), inside((5, 8), (5, 7, 8)), inside((1,), (1,))
    (True, False, False)
    """
    a, b = tuple(short), tuple(long)
    n = len(a)
    return 0 < n < len(b) and any(b[i : i + n] == a for i in range(len(b) - n + 1))
