"""Read motion recordings from files: CSV, NumPy, C3D, BVH, DeepLabCut and SLEAP.

Every reader turns one file into one :class:`MotionRecording`: a ``(T, D)``
float array, time first, with channel names, the sampling rate when the file
knows it, and an account of the missing samples that were dealt with. One file
is one session (one document for the keyword extractor).

Formats
-------
``csv``
    A header row, then one row per frame. Channel columns are the numeric
    columns other than ``t``/``time``/``timestamp``, ``frame``/``index`` and
    ``label*`` (case-insensitive) and an unnamed first column (a pandas index).
    A ``t``/``time`` column (seconds) gives the rate. Empty cells, ``nan`` and
    ``NA`` are missing samples. ``,``, ``;`` and tab separators are recognised.
``npy``
    A ``(T, D)`` array (``(T,)`` is one channel; ``(T, K, C)`` keypoints are
    flattened to ``K * C`` channels). Channels are named ``ch0, ch1, ...``.
``npz``
    The array ``X`` (or ``data``, ``positions``, or the only array; choose with
    ``key``), channel names from ``channels``/``channel_names`` and the rate
    from ``rate``/``fs``/``fps`` if present.
``c3d``
    Marker trajectories (needs ``ezc3d``: ``pip install "keymotion[formats]"``).
    Choose markers by label with ``markers``; channels are ``<marker>_x`` etc.
    Occluded samples (NaN or residual < 0) are missing.
``bvh``
    Joint positions by forward kinematics of the skeleton (a small built-in
    parser, no dependency). Choose joints with ``markers`` (an end site is
    ``<parent>_End``); channels are ``<joint>_x`` etc. in the file's units.
``deeplabcut``
    DeepLabCut output, CSV (three or four header rows) or H5 (needs ``h5py``).
    Samples whose likelihood is below ``min_likelihood`` (default 0.6, DLC's
    ``pcutoff``) are missing. Points are body parts (``<individual>_<part>``
    for multi-animal projects).
``sleap``
    A SLEAP analysis HDF5 file (``sleap-convert --format analysis``; needs
    ``h5py``). Points are nodes (``<track>_<node>`` with several tracks).

Missing samples
---------------
Frames at the start or end where any chosen channel is missing are dropped;
interior gaps of at most ``max_gap`` frames are filled by linear
interpolation; a longer gap, or a channel with no valid sample at all, is an
error. What was done is in :attr:`MotionRecording.missing`. Row numbers
(``first_row``, gaps) always refer to the file's rows, 0-based.

Adding a format
---------------
A reader is a function ``read(path, options) -> RawMotion`` that returns the
file's values with NaN where a sample is missing and raises
:class:`RecordingError` with the file name for anything unreadable. Register
it with :func:`register_reader`; the cleaning above is shared::

    def read_tsv_mocap(path, options):
        values, names = ...                    # (T, D) floats with NaN, D names
        return RawMotion(values, names, rate=120.0, units="mm")

    register_reader("mylab", read_tsv_mocap, extensions=(".mocap",),
                    description="My lab's exporter")
"""

from __future__ import annotations

import ast
import csv
import io
import math
import re
import zipfile
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from ._types import FloatArray
from .errors import InvalidInputError

__all__ = [
    "DEFAULT_MAX_GAP",
    "DEFAULT_MIN_LIKELIHOOD",
    "MissingReport",
    "MotionRecording",
    "RawMotion",
    "ReadOptions",
    "ReaderSpec",
    "RecordingError",
    "available_formats",
    "check_compatible",
    "detect_format",
    "read_recording",
    "read_recordings",
    "register_reader",
]

#: Longest interior run of missing frames that is filled by interpolation.
DEFAULT_MAX_GAP = 10
#: DeepLabCut's default ``pcutoff``: points below this likelihood are missing.
DEFAULT_MIN_LIKELIHOOD = 0.6

BoolArray = npt.NDArray[np.bool_]


class RecordingError(InvalidInputError):
    """A recording file cannot be read or has no usable motion; the message names the file."""


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class ReadOptions:
    """Options a reader may use (each reader ignores the ones that do not apply).

    Attributes
    ----------
    markers : tuple of str or None
        Points to keep (C3D markers, BVH joints, DeepLabCut body parts, SLEAP
        nodes), in this order. None keeps all.
    key : str or None
        Array to read from an ``.npz`` file.
    min_likelihood : float or None
        DeepLabCut: samples with a lower likelihood are missing. None keeps all.
    """

    markers: tuple[str, ...] | None = None
    key: str | None = None
    min_likelihood: float | None = DEFAULT_MIN_LIKELIHOOD


@dataclass(frozen=True, eq=False)
class RawMotion:
    """What a reader returns: the file's values, NaN where a sample is missing.

    Attributes
    ----------
    values : ndarray, shape (T, D)
    channels : tuple of str, length D
    rate : float or None
        Frames per second, if the file says.
    units : str or None
        Units of the values, if the file says (e.g. ``"mm"``).
    notes : tuple of str
        Things the reader did that the user should know (e.g. ignored columns).
    """

    values: FloatArray
    channels: tuple[str, ...]
    rate: float | None = None
    units: str | None = None
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class MissingReport:
    """How missing samples of one file were handled (rows are the file's, 0-based).

    Attributes
    ----------
    n_missing : int
        Missing samples (frame x channel) among the chosen channels.
    dropped_start, dropped_end : int
        Frames dropped at the start and at the end because a channel was missing.
    gaps : tuple of (str, int, int)
        ``(channel, start, stop)`` of every interior gap filled by linear
        interpolation, ``stop`` exclusive.
    """

    n_missing: int = 0
    dropped_start: int = 0
    dropped_end: int = 0
    gaps: tuple[tuple[str, int, int], ...] = ()

    @property
    def any(self) -> bool:
        """Whether anything was missing."""
        return self.n_missing > 0

    def summary(self) -> str:
        """One line for people, e.g. ``"12 missing samples: 2 gaps (<= 4 frames) interpolated"``."""
        if not self.any:
            return "no missing samples"
        parts = []
        if self.gaps:
            longest = max(b - a for _, a, b in self.gaps)
            parts.append(
                f"{len(self.gaps)} gap(s) of up to {longest} frame(s) interpolated linearly"
            )
        if self.dropped_start:
            parts.append(f"{self.dropped_start} frame(s) dropped at the start")
        if self.dropped_end:
            parts.append(f"{self.dropped_end} frame(s) dropped at the end")
        return f"{self.n_missing} missing sample(s): " + "; ".join(parts)

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-ready form."""
        return {
            "n_missing": self.n_missing,
            "dropped_start": self.dropped_start,
            "dropped_end": self.dropped_end,
            "gaps": [{"channel": c, "start": a, "stop": b} for c, a, b in self.gaps],
        }


@dataclass(frozen=True, eq=False)
class MotionRecording:
    """One recording read from a file, ready for :class:`keymotion.KeyMotionLearner`.

    Attributes
    ----------
    X : ndarray, shape (T, D)
        Finite values, time first.
    channels : tuple of str, length D
    rate : float or None
        Frames per second (None if neither the file nor the caller said).
    source : str
        The path as given.
    format : str
        The reader that read it.
    units : str or None
    first_row : int
        File row (0-based) of ``X[0]``; rows before it were dropped as missing.
    n_rows : int
        Frames in the file.
    interpolated : ndarray of bool, shape (T,)
        Frames where at least one channel was interpolated.
    missing : MissingReport
    notes : tuple of str
    """

    X: FloatArray
    channels: tuple[str, ...]
    rate: float | None
    source: str
    format: str
    units: str | None = None
    first_row: int = 0
    n_rows: int = -1
    interpolated: BoolArray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    missing: MissingReport = field(default_factory=MissingReport)
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        X = np.asarray(self.X, dtype=np.float64)
        if X.ndim != 2 or len(self.channels) != X.shape[1]:
            raise InvalidInputError(
                f"MotionRecording X has shape {X.shape} but {len(self.channels)} channel "
                "names; expected (T, D) with one name per channel."
            )
        interp = np.asarray(self.interpolated, dtype=bool)
        if interp.size == 0:
            interp = np.zeros(X.shape[0], dtype=bool)
        if interp.shape != (X.shape[0],):
            raise InvalidInputError(
                f"MotionRecording interpolated has shape {interp.shape}; expected ({X.shape[0]},)."
            )
        object.__setattr__(self, "X", X)
        object.__setattr__(self, "interpolated", interp)
        object.__setattr__(self, "channels", tuple(str(c) for c in self.channels))
        if self.n_rows < 0:
            object.__setattr__(self, "n_rows", self.first_row + X.shape[0])

    @property
    def n_frames(self) -> int:
        """Frames kept, ``T``."""
        return int(self.X.shape[0])

    @property
    def name(self) -> str:
        """The session name used in result files: the path as given."""
        return self.source


# --------------------------------------------------------------------------- registry


Reader = Callable[[Path, ReadOptions], RawMotion]


@dataclass(frozen=True)
class ReaderSpec:
    """A registered input format.

    Attributes
    ----------
    name : str
        Format name, as given to ``read_recording(format=...)`` and ``--format``.
    read : callable ``(path, options) -> RawMotion``
    extensions : tuple of str
        Lower-case file suffixes (with the dot) it claims.
    sniff : callable ``(path) -> bool`` or None
        Decides between formats that share a suffix; None accepts every file.
    description : str
    extra : str or None
        The ``keymotion`` extra that installs its dependency.
    points : bool
        Whether the format has named points that ``markers`` chooses (C3D
        markers, BVH joints, body parts, nodes). Giving ``markers`` for a
        format without points is an error rather than silently ignored.
    """

    name: str
    read: Reader
    extensions: tuple[str, ...]
    sniff: Callable[[Path], bool] | None = None
    description: str = ""
    extra: str | None = None
    points: bool = True


_READERS: dict[str, ReaderSpec] = {}


def register_reader(
    name: str,
    read: Reader,
    *,
    extensions: Sequence[str],
    sniff: Callable[[Path], bool] | None = None,
    description: str = "",
    extra: str | None = None,
    points: bool = True,
    replace: bool = False,
) -> ReaderSpec:
    """Register a reader for a file format (see the module docstring).

    Parameters
    ----------
    name : str
        Format name (lower case, no spaces).
    read : callable ``(path, options) -> RawMotion``
    extensions : sequence of str
        File suffixes it handles, e.g. ``(".csv",)``.
    sniff : callable ``(path) -> bool``, optional
        For suffixes shared with other formats: True if the file is this
        format. Formats with a sniffer are tried first, in registration order.
    description : str
    extra : str, optional
        The extra that installs the reader's dependency, named in errors.
    points : bool, default True
        Whether ``markers`` applies (the format has named points).
    replace : bool, default False
        Allow replacing a registered format of the same name.

    Returns
    -------
    ReaderSpec
    """
    if not re.fullmatch(r"[a-z0-9][a-z0-9_-]*", name):
        raise InvalidInputError(
            f"format name must be lower-case letters, digits, '-' or '_', got {name!r}."
        )
    if name in _READERS and not replace:
        raise InvalidInputError(
            f"a reader named {name!r} is already registered; pass replace=True to replace it."
        )
    exts = tuple(e.lower() if e.startswith(".") else "." + e.lower() for e in extensions)
    spec = ReaderSpec(name, read, exts, sniff, description, extra, points)
    _READERS[name] = spec
    return spec


def available_formats() -> tuple[ReaderSpec, ...]:
    """The registered formats, in registration order."""
    return tuple(_READERS.values())


def detect_format(path: str | Path) -> str:
    """Name of the format that reads ``path``, from its suffix and, if shared, its content."""
    p = Path(path)
    suffix = p.suffix.lower()
    candidates = [s for s in _READERS.values() if suffix in s.extensions]
    if not candidates:
        known = sorted({e for s in _READERS.values() for e in s.extensions})
        raise RecordingError(
            f"{path}: unknown file type {suffix or '(no suffix)'!r}; known suffixes are "
            f"{', '.join(known)}. Pass the format explicitly (--format NAME, one of "
            f"{', '.join(_READERS)})."
        )
    for spec in sorted(candidates, key=lambda s: s.sniff is None):
        if spec.sniff is None or spec.sniff(p):
            return spec.name
    raise RecordingError(
        f"{path}: is not a {' or '.join(s.name for s in candidates)} file "
        f"({_describe_h5(p) if suffix in ('.h5', '.hdf5') else 'unrecognised content'})."
    )


# --------------------------------------------------------------------------- reading


def read_recording(
    path: str | Path,
    *,
    format: str | None = None,
    markers: Sequence[str] | None = None,
    channels: Sequence[str] | None = None,
    rate: float | None = None,
    max_gap: int | None = DEFAULT_MAX_GAP,
    min_likelihood: float | None = DEFAULT_MIN_LIKELIHOOD,
    key: str | None = None,
) -> MotionRecording:
    """Read one motion recording and deal with its missing samples.

    Parameters
    ----------
    path : str or Path
    format : str, optional
        One of :func:`available_formats`; guessed from the suffix by default.
    markers : sequence of str, optional
        Points to keep (C3D markers, BVH joints, DeepLabCut body parts, SLEAP nodes).
    channels : sequence of str, optional
        Channels to keep, by name, in this order (after ``markers``).
    rate : float, optional
        Frames per second; overrides what the file says.
    max_gap : int or None, default 10
        Longest interior run of missing frames (per channel) that is filled by
        linear interpolation. None fills gaps of any length.
    min_likelihood : float or None, default 0.6
        DeepLabCut likelihood below which a sample is missing.
    key : str, optional
        Array to read from an ``.npz`` file.

    Returns
    -------
    MotionRecording

    Raises
    ------
    RecordingError
        The file is missing, unreadable, empty, of the wrong shape, has text
        in a numeric column, a channel without any valid sample, or a gap
        longer than ``max_gap``. The message names the file.
    """
    p = Path(path)
    source = str(path)
    if not p.exists():
        raise RecordingError(f"{source}: no such file.")
    if p.is_dir():
        raise RecordingError(f"{source}: is a folder, not a recording file.")
    if rate is not None and not (math.isfinite(rate) and rate > 0):
        raise InvalidInputError(f"rate must be a positive number of frames per second, got {rate}.")
    if max_gap is not None and max_gap < 0:
        raise InvalidInputError(f"max_gap must be >= 0 frames or None, got {max_gap}.")
    name = detect_format(p) if format is None else format
    if name not in _READERS:
        raise InvalidInputError(f"unknown format {name!r}; choose one of {', '.join(_READERS)}.")
    if markers is not None and not _READERS[name].points:
        raise InvalidInputError(
            f"{source}: {name} files have no markers or joints to choose with --markers; "
            "choose columns with --channels instead."
        )
    options = ReadOptions(
        markers=None if markers is None else tuple(markers),
        key=key,
        min_likelihood=min_likelihood,
    )
    try:
        raw = _READERS[name].read(p, options)
    except InvalidInputError:
        raise
    except (OSError, ValueError, TypeError, KeyError, IndexError, RuntimeError) as exc:
        raise RecordingError(f"{source}: cannot be read as {name}: {exc}") from exc
    notes = list(raw.notes)
    file_rate = raw.rate
    if rate is not None and file_rate is not None and abs(file_rate - rate) > 1e-6 * rate:
        notes.append(f"the file says {file_rate:g} Hz; using {rate:g} Hz as asked")
    return _clean(
        raw,
        source=source,
        fmt=name,
        channels=None if channels is None else tuple(channels),
        rate=rate if rate is not None else file_rate,
        max_gap=max_gap,
        notes=tuple(notes),
    )


def read_recordings(paths: Iterable[str | Path], **options: Any) -> list[MotionRecording]:
    """Read several recordings with the same options and check they fit together.

    See :func:`read_recording` for the options and :func:`check_compatible`
    for the checks.
    """
    recs = [read_recording(p, **options) for p in paths]
    if not recs:
        raise InvalidInputError("no recording files given; pass at least one.")
    check_compatible(recs)
    return recs


def check_compatible(recordings: Sequence[MotionRecording]) -> None:
    """Raise if the recordings do not share channel names and sampling rate.

    One model is fitted to all sessions, so every file must give the same
    channels (in the same order) at the same rate.
    """
    first = recordings[0]
    for rec in recordings[1:]:
        if rec.channels != first.channels:
            missing = [c for c in first.channels if c not in rec.channels]
            extra = [c for c in rec.channels if c not in first.channels]
            detail = (
                f"missing {missing}, extra {extra}"
                if missing or extra
                else "the same names in another order"
            )
            raise RecordingError(
                f"{rec.source} has channels {list(rec.channels)} but {first.source} has "
                f"{list(first.channels)} ({detail}); choose the same ones with --channels "
                "or --markers."
            )
        if (rec.rate is None) != (first.rate is None) or (
            rec.rate is not None
            and first.rate is not None
            and abs(rec.rate - first.rate) > 1e-6 * first.rate
        ):
            raise RecordingError(
                f"{rec.source} is sampled at {_hz(rec.rate)} but {first.source} at "
                f"{_hz(first.rate)}; one model needs one rate. Resample the files, or give "
                "--rate if a file's rate is wrong or unknown."
            )


def _hz(rate: float | None) -> str:
    return "an unknown rate" if rate is None else f"{rate:g} Hz"


def _clean(
    raw: RawMotion,
    *,
    source: str,
    fmt: str,
    channels: tuple[str, ...] | None,
    rate: float | None,
    max_gap: int | None,
    notes: tuple[str, ...],
) -> MotionRecording:
    values = np.asarray(raw.values, dtype=np.float64)
    names = tuple(raw.channels)
    if values.ndim != 2 or values.shape[1] != len(names):
        raise RecordingError(
            f"{source}: the reader returned values of shape {values.shape} for "
            f"{len(names)} channel names."
        )
    if channels is not None:
        unknown = [c for c in channels if c not in names]
        if unknown:
            raise RecordingError(
                f"{source}: no channel named {', '.join(map(repr, unknown))}; its channels are "
                f"{', '.join(names)}."
            )
        idx = [names.index(c) for c in channels]
        values, names = values[:, idx], tuple(channels)
    T, D = values.shape
    if D == 0:
        raise RecordingError(f"{source}: has no channels to learn from.")
    if T == 0:
        raise RecordingError(f"{source}: has no frames (no data rows).")
    if np.isinf(values).any():
        t, k = (int(v) for v in np.argwhere(np.isinf(values))[0])
        raise RecordingError(
            f"{source}: channel {names[k]!r} is infinite at row {t}; mark missing samples "
            "as empty or NaN instead."
        )
    ok: BoolArray = np.isfinite(values)
    empty = [names[k] for k in np.flatnonzero(~ok.any(axis=0))]
    if empty:
        raise RecordingError(
            f"{source}: channel(s) {', '.join(empty)} have no valid sample in all {T} frames "
            "(every value is missing); leave them out with --channels or --markers."
        )
    complete: BoolArray = np.all(ok, axis=1)
    if not complete.any():
        raise RecordingError(
            f"{source}: no frame has every channel present; choose fewer channels or markers."
        )
    first = int(np.argmax(complete))
    last = T - 1 - int(np.argmax(complete[::-1]))
    kept = values[first : last + 1].copy()
    kept_ok: BoolArray = ok[first : last + 1]
    gaps: list[tuple[str, int, int]] = []
    for k in range(D):
        miss = ~kept_ok[:, k]
        if not miss.any():
            continue
        for a, b in _runs(miss):
            if max_gap is not None and b - a > max_gap:
                raise RecordingError(
                    f"{source}: channel {names[k]!r} is missing for {b - a} frames in a row "
                    f"(rows {first + a}-{first + b - 1}), more than --max-gap {max_gap}. Raise "
                    "--max-gap to interpolate it, leave the channel out, or cut the recording "
                    "there."
                )
            gaps.append((names[k], first + a, first + b))
        rows = np.arange(kept.shape[0])
        kept[miss, k] = np.interp(rows[miss], rows[~miss], kept[~miss, k])
    if kept.shape[0] < 2:
        raise RecordingError(
            f"{source}: only {kept.shape[0]} complete frame(s) left; at least 2 are needed."
        )
    if channels is None:  # channels the user chose are kept without comment
        counters = [names[k] for k in range(D) if _is_counter(kept[:, k])]
        if counters:
            notes = (
                *notes,
                f"channel(s) {', '.join(map(repr, counters))} rise by the same step every "
                "frame, like a frame counter or a clock, not like motion; they are used as "
                "channels all the same: choose the channels with --channels to leave them out",
            )
    report = MissingReport(
        n_missing=int((~ok).sum()),
        dropped_start=first,
        dropped_end=T - 1 - last,
        gaps=tuple(sorted(gaps, key=lambda g: (g[1], g[0]))),
    )
    return MotionRecording(
        X=kept,
        channels=names,
        rate=rate,
        source=source,
        format=fmt,
        units=raw.units,
        first_row=first,
        n_rows=T,
        interpolated=~np.all(kept_ok, axis=1),
        missing=report,
        notes=notes,
    )


def _is_counter(x: FloatArray) -> bool:
    """Whether ``x`` (3 or more frames) rises by one positive step every frame, to rounding."""
    if x.size < 3:
        return False
    d = np.diff(x)
    step = float(np.median(d))
    return step > 0 and bool(np.all(np.abs(d - step) <= 1e-6 * step))


def _runs(mask: BoolArray) -> list[tuple[int, int]]:
    """``[start, stop)`` of every run of True."""
    m = np.concatenate(([False], mask, [False])).astype(np.int8)
    d = np.diff(m)
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist(), strict=True))


def _select_points(
    points: Sequence[str], wanted: tuple[str, ...] | None, source: Path, what: str
) -> list[int]:
    """Indices of the wanted points, in the wanted order."""
    if wanted is None:
        return list(range(len(points)))
    unknown = [m for m in wanted if m not in points]
    if unknown:
        raise RecordingError(
            f"{source}: no {what} named {', '.join(map(repr, unknown))}; its {what}s are "
            f"{', '.join(points)}."
        )
    return [list(points).index(m) for m in wanted]


# --------------------------------------------------------------------------- CSV

_MISSING_TEXT = {"", "nan", "na", "n/a", "null", "none", "-"}
_TIME_COLUMNS = {"t", "time", "times", "timestamp", "time_s"}
_FRAME_COLUMNS = {"frame", "frames", "frame_idx", "frame_index", "index"}


def _read_text(path: Path) -> str:
    data = path.read_bytes()
    if b"\x00" in data[:4096]:
        raise RecordingError(f"{path}: is a binary file, not text; check the file and --format.")
    return data.decode("utf-8-sig")


def _sniff_delimiter(header: str, path: Path) -> str:
    if path.suffix.lower() == ".tsv":
        return "\t"
    counts = {d: header.count(d) for d in (",", ";", "\t")}
    best = max(counts, key=lambda d: counts[d])
    return best if counts[best] else ","


def _to_float(text: str) -> float | None:
    """A float, NaN for a missing marker, None if it is not a number."""
    s = text.strip()
    if s.lower() in _MISSING_TEXT:
        return math.nan
    try:
        return float(s)
    except ValueError:
        return None


def read_csv(path: Path, options: ReadOptions) -> RawMotion:
    """CSV with a header row (see the module docstring for which columns are channels)."""
    text = _read_text(path)
    if not text.strip():
        raise RecordingError(f"{path}: is empty; expected a header row and one row per frame.")
    first_line = text.splitlines()[0]
    delim = _sniff_delimiter(first_line, path)
    rows = list(csv.reader(io.StringIO(text), delimiter=delim))
    rows = [r for r in rows if any(c.strip() for c in r)]
    header = [h.strip() for h in rows[0]]
    body = rows[1:]
    if not body:
        raise RecordingError(f"{path}: has a header ({', '.join(header)}) but no data rows.")
    if all(_to_float(h) is not None and h for h in header):
        raise RecordingError(
            f"{path}: the first row ({first_line[:60]}) is numbers, not column names; add a "
            "header row (e.g. x,y,z), or save the array as .npy."
        )
    n = len(header)
    for i, r in enumerate(body):
        if len(r) != n:
            raise RecordingError(
                f"{path}: line {i + 2} has {len(r)} fields but the header has {n} "
                f"({', '.join(header)})."
            )
    dupes = sorted({h for h in header if header.count(h) > 1 and h})
    if dupes:
        raise RecordingError(f"{path}: column name(s) {', '.join(dupes)} appear twice.")
    notes = []
    channels, cols = [], []
    time_col = frame_col = None
    ignored_text = []
    for j, h in enumerate(header):
        low = h.lower()
        if low in _TIME_COLUMNS and time_col is None:
            time_col = j
            continue
        if low in _FRAME_COLUMNS or (not h and j == 0):
            frame_col = j if frame_col is None else frame_col
            continue
        if low.startswith("label"):
            continue
        parsed = [_to_float(r[j]) for r in body]
        bad = [i for i, v in enumerate(parsed) if v is None]
        if len(bad) == len(parsed):
            ignored_text.append(h or f"column {j + 1}")
            continue
        if bad:
            i = bad[0]
            raise RecordingError(
                f"{path}: line {i + 2}, column {h!r}: {body[i][j].strip()!r} is not a number "
                f"({len(bad)} such value(s) in that column). Fix the value or leave it empty "
                "for a missing sample."
            )
        if not h:
            raise RecordingError(f"{path}: column {j + 1} holds numbers but has no name.")
        channels.append(h)
        cols.append(np.array(parsed, dtype=np.float64))
    if ignored_text:
        notes.append(f"ignored text column(s) {', '.join(ignored_text)}")
    if not channels:
        raise RecordingError(
            f"{path}: no numeric channel columns among {', '.join(header)} (t/time, frame and "
            "label* columns are not channels)."
        )
    rate = None
    if time_col is not None:
        rate, times = _rate_from_times(path, header[time_col], [r[time_col] for r in body])
        if rate == 1.0 and np.all(times == np.round(times)):
            notes.append(
                f"column {header[time_col]!r} counts 0, 1, 2, ...: read as seconds, so the rate "
                "is 1 Hz; if it counts frames, pass the rate (--rate)"
            )
    if frame_col is not None and header[frame_col]:
        _check_frame_column(path, header[frame_col], [r[frame_col] for r in body])
    return RawMotion(np.column_stack(cols), tuple(channels), rate=rate, notes=tuple(notes))


def _rate_from_times(path: Path, name: str, cells: list[str]) -> tuple[float | None, FloatArray]:
    """The rate a time column gives (None for one row), and the times."""
    t = np.array([_to_float(c) for c in cells], dtype=object)
    if any(v is None for v in t):
        i = next(i for i, v in enumerate(t) if v is None)
        raise RecordingError(
            f"{path}: line {i + 2}, column {name!r}: {cells[i].strip()!r} is not a time in seconds."
        )
    times = t.astype(np.float64)
    if np.isnan(times).any():
        i = int(np.flatnonzero(np.isnan(times))[0])
        raise RecordingError(f"{path}: line {i + 2}: the {name!r} column is empty.")
    if times.size < 2:
        return None, times
    dt = np.diff(times)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise RecordingError(
            f"{path}: column {name!r} does not increase at line {i + 3} ({times[i]:g} then "
            f"{times[i + 1]:g}); rows must be in time order."
        )
    step = float(np.median(dt))
    jump = np.flatnonzero(dt > 1.5 * step)
    if jump.size:
        i = int(jump[0])
        raise RecordingError(
            f"{path}: column {name!r} jumps from {times[i]:g} to {times[i + 1]:g} s at line "
            f"{i + 3} (the usual step is {step:g} s): frames are missing. Insert rows with "
            "empty values for them so they can be handled as missing samples."
        )
    return 1.0 / step, times


def _check_frame_column(path: Path, name: str, cells: list[str]) -> None:
    vals = [_to_float(c) for c in cells]
    if any(v is None or math.isnan(v) for v in vals):
        return  # not a numeric frame counter; nothing to check
    f = np.asarray(vals, dtype=np.float64)
    d = np.diff(f)
    if d.size and np.any(d != 1):
        i = int(np.flatnonzero(d != 1)[0])
        raise RecordingError(
            f"{path}: column {name!r} goes from {f[i]:g} to {f[i + 1]:g} at line {i + 3}; frames "
            "must be consecutive. Insert rows with empty values for missing frames."
        )


# --------------------------------------------------------------------------- NumPy


def _array_channels(arr: np.ndarray, path: Path) -> tuple[FloatArray, tuple[str, ...]]:
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise RecordingError(f"{path}: holds an array of dtype {arr.dtype}; expected numbers.")
    if arr.ndim == 1:
        return arr.astype(np.float64).reshape(-1, 1), ("ch0",)
    if arr.ndim == 2:
        return arr.astype(np.float64), tuple(f"ch{k}" for k in range(arr.shape[1]))
    if arr.ndim == 3:
        T, K, C = arr.shape
        coords = "xyz"[:C] if C <= 3 else [str(c) for c in range(C)]
        names = tuple(f"p{k}_{c}" for k in range(K) for c in coords)
        return arr.astype(np.float64).reshape(T, K * C), names
    raise RecordingError(
        f"{path}: holds an array of shape {arr.shape}; expected (T, D) frames x channels "
        "(or (T,) for one channel, (T, K, C) for K keypoints)."
    )


def _np_load(path: Path) -> Any:
    """``np.load`` without pickle, and without leaking the file when it is corrupted."""
    data = path.read_bytes()
    try:
        return np.load(io.BytesIO(data), allow_pickle=False)
    except ValueError as exc:
        what = "object arrays are not read (no pickle)" if "pickle" in str(exc) else "corrupted?"
        raise RecordingError(f"{path}: is not a plain numeric NumPy file ({exc}); {what}.") from exc
    except (OSError, EOFError, zipfile.BadZipFile) as exc:
        raise RecordingError(f"{path}: is not a readable NumPy file ({exc}).") from exc


def read_npy(path: Path, options: ReadOptions) -> RawMotion:
    """A ``.npy`` array, time first."""
    arr = _np_load(path)
    if not isinstance(arr, np.ndarray):
        arr.close()
        raise RecordingError(f"{path}: is an .npz archive, not an .npy array; rename it to .npz.")
    X, names = _array_channels(arr, path)
    return RawMotion(X, names)


_NPZ_DATA_KEYS = ("X", "data", "positions", "x")
_NPZ_CHANNEL_KEYS = ("channels", "channel_names", "names")
_NPZ_RATE_KEYS = ("rate", "fs", "fps", "sampling_rate")


def read_npz(path: Path, options: ReadOptions) -> RawMotion:
    """An ``.npz`` archive: data array, optional channel names and rate."""
    archive = _np_load(path)
    if isinstance(archive, np.ndarray):
        raise RecordingError(f"{path}: is an .npy array, not an .npz archive; rename it to .npy.")
    with archive as z:
        keys = list(z.files)
        if options.key is not None:
            if options.key not in keys:
                raise RecordingError(
                    f"{path}: has no array {options.key!r}; its arrays are {', '.join(keys)}."
                )
            key = options.key
        else:
            found = [k for k in _NPZ_DATA_KEYS if k in keys]
            meta = set(_NPZ_CHANNEL_KEYS) | set(_NPZ_RATE_KEYS)
            if found:
                key = found[0]
            else:
                data = [k for k in keys if k not in meta]
                if len(data) != 1:
                    raise RecordingError(
                        f"{path}: holds the arrays {', '.join(keys) or '(none)'}; say which one "
                        "is the motion with --key NAME (or name it X)."
                    )
                key = data[0]
        try:
            X, names = _array_channels(z[key], path)
            channel_key = next((k for k in _NPZ_CHANNEL_KEYS if k in keys), None)
            if channel_key is not None:
                given = [str(c) for c in np.asarray(z[channel_key]).reshape(-1)]
                if len(given) != X.shape[1]:
                    raise RecordingError(
                        f"{path}: {channel_key!r} names {len(given)} channels but {key!r} has "
                        f"{X.shape[1]}."
                    )
                names = tuple(given)
            rate = None
            rate_key = next((k for k in _NPZ_RATE_KEYS if k in keys), None)
            if rate_key is not None:
                r = np.asarray(z[rate_key])
                if r.size != 1 or not np.issubdtype(r.dtype, np.number) or not float(r) > 0:
                    raise RecordingError(
                        f"{path}: {rate_key!r} should be one positive number, got {r!r}."
                    )
                rate = float(r)
        except ValueError as exc:
            raise RecordingError(
                f"{path}: holds an object array ({exc}); only plain arrays are read (no pickle)."
            ) from exc
    return RawMotion(X, names, rate=rate)


# --------------------------------------------------------------------------- C3D


def _import_ezc3d() -> Any:
    try:
        import ezc3d
    except ImportError as exc:
        raise RecordingError(
            'reading C3D files needs ezc3d: pip install "keymotion[formats]".'
        ) from exc
    return ezc3d


def read_c3d(path: Path, options: ReadOptions) -> RawMotion:
    """C3D marker trajectories via ezc3d; occluded samples are missing."""
    ezc3d = _import_ezc3d()
    try:
        c3d = ezc3d.c3d(str(path))
    except Exception as exc:  # noqa: BLE001 - ezc3d raises plain RuntimeError/IOError
        raise RecordingError(f"{path}: is not a readable C3D file ({exc}).") from exc
    point = c3d["parameters"]["POINT"]
    labels = [str(s).strip() for s in point["LABELS"]["value"]]
    pts = np.asarray(c3d["data"]["points"], dtype=np.float64)  # (4, n_markers, T)
    if pts.ndim != 3 or pts.shape[1] == 0:
        raise RecordingError(f"{path}: holds no marker trajectories.")
    labels = labels[: pts.shape[1]] + [f"marker{k}" for k in range(len(labels), pts.shape[1])]
    idx = _select_points(labels, options.markers, path, "marker")
    xyz = pts[:3][:, idx, :].copy()
    residuals = c3d["data"]["meta_points"].get("residuals")
    if residuals is not None and np.size(residuals):
        res = np.asarray(residuals, dtype=np.float64)[0][idx, :]
        xyz[:, res < 0] = np.nan
    T = xyz.shape[2]
    values = np.transpose(xyz, (2, 1, 0)).reshape(T, -1)
    names = tuple(f"{labels[i]}_{c}" for i in idx for c in "xyz")
    rate_v = np.asarray(point["RATE"]["value"], dtype=np.float64).reshape(-1)
    rate = float(rate_v[0]) if rate_v.size and rate_v[0] > 0 else None
    units_v = point["UNITS"]["value"] if "UNITS" in point else []
    units = str(units_v[0]).strip() if len(units_v) else None
    return RawMotion(values, names, rate=rate, units=units or None)


# --------------------------------------------------------------------------- BVH


@dataclass
class _BvhJoint:
    name: str
    parent: int
    offset: FloatArray
    channels: list[str]
    end_site: bool = False


_AXIS = {"x": 0, "y": 1, "z": 2}
_BVH_CHANNELS = {f"{a}{kind}" for a in "xyz" for kind in ("position", "rotation")}


def _rotation(axis: str, degrees: FloatArray) -> FloatArray:
    """(F, 3, 3) rotations about one axis (right-handed, angles in degrees)."""
    a = np.deg2rad(degrees)
    c, s = np.cos(a), np.sin(a)
    R = np.zeros((a.size, 3, 3))
    i = _AXIS[axis]
    j, k = (i + 1) % 3, (i + 2) % 3
    R[:, i, i] = 1.0
    R[:, j, j] = c
    R[:, k, k] = c
    R[:, j, k] = -s
    R[:, k, j] = s
    return R


def _parse_bvh(path: Path) -> tuple[list[_BvhJoint], FloatArray, float | None]:
    tokens = _read_text(path).split()
    if not tokens:
        raise RecordingError(f"{path}: is empty; expected a BVH HIERARCHY and MOTION section.")
    if tokens[0].upper() != "HIERARCHY":
        raise RecordingError(f"{path}: does not start with HIERARCHY; not a BVH file.")
    joints: list[_BvhJoint] = []
    stack: list[int] = []
    i = 1

    def need(n: int) -> list[str]:
        nonlocal i
        if i + n > len(tokens):
            raise RecordingError(f"{path}: ends inside the HIERARCHY section.")
        out = tokens[i : i + n]
        i += n
        return out

    def floats(items: list[str], what: str) -> FloatArray:
        try:
            return np.array([float(v) for v in items])
        except ValueError as exc:
            raise RecordingError(f"{path}: bad {what} {' '.join(items)!r}.") from exc

    while i < len(tokens):
        tok = tokens[i]
        up = tok.upper()
        if up in ("ROOT", "JOINT"):
            i += 1
            (name,) = need(1)
            if up == "ROOT" and stack:
                raise RecordingError(f"{path}: ROOT {name} inside another joint.")
            joints.append(_BvhJoint(name, stack[-1] if stack else -1, np.zeros(3), []))
        elif up == "END":
            i += 1
            need(1)  # "Site"
            if not stack:
                raise RecordingError(f"{path}: End Site outside a joint.")
            parent = stack[-1]
            joints.append(_BvhJoint(f"{joints[parent].name}_End", parent, np.zeros(3), [], True))
        elif tok == "{":
            i += 1
            if not joints:
                raise RecordingError(f"{path}: '{{' before any joint.")
            stack.append(len(joints) - 1)
        elif tok == "}":
            i += 1
            if not stack:
                raise RecordingError(f"{path}: unbalanced '}}' in HIERARCHY.")
            stack.pop()
        elif up == "OFFSET":
            i += 1
            joints[stack[-1]].offset = floats(need(3), "OFFSET")
        elif up == "CHANNELS":
            i += 1
            (count,) = need(1)
            if not count.isdigit():
                raise RecordingError(f"{path}: bad CHANNELS count {count!r}.")
            names = need(int(count))
            for c in names:
                if c.lower() not in _BVH_CHANNELS:
                    raise RecordingError(f"{path}: unknown channel {c!r} in CHANNELS.")
            joints[stack[-1]].channels = [c.lower() for c in names]
        elif up == "MOTION":
            i += 1
            break
        else:
            raise RecordingError(f"{path}: unexpected {tok!r} in the HIERARCHY section.")
    else:
        raise RecordingError(f"{path}: has no MOTION section.")
    if stack:
        raise RecordingError(f"{path}: unbalanced braces in HIERARCHY.")
    if not joints:
        raise RecordingError(f"{path}: has no joints.")
    # MOTION header: "Frames: N" "Frame Time: dt".
    if tokens[i : i + 1] != ["Frames:"] or i + 1 >= len(tokens):
        raise RecordingError(f"{path}: expected 'Frames: N' after MOTION.")
    try:
        n_frames = int(tokens[i + 1])
    except ValueError as exc:
        raise RecordingError(f"{path}: bad frame count {tokens[i + 1]!r}.") from exc
    i += 2
    if [t.lower() for t in tokens[i : i + 2]] != ["frame", "time:"] or i + 2 >= len(tokens):
        raise RecordingError(f"{path}: expected 'Frame Time: seconds' after the frame count.")
    frame_time = float(tokens[i + 2])
    i += 3
    n_channels = sum(len(j.channels) for j in joints)
    numbers = tokens[i:]
    if n_frames == 0 or not numbers:
        raise RecordingError(f"{path}: has no motion frames.")
    if len(numbers) != n_frames * n_channels:
        raise RecordingError(
            f"{path}: the MOTION section has {len(numbers)} values; expected Frames "
            f"{n_frames} x {n_channels} channels = {n_frames * n_channels}."
        )
    try:
        motion = np.array(numbers, dtype=np.float64).reshape(n_frames, n_channels)
    except ValueError as exc:
        raise RecordingError(
            f"{path}: the MOTION section holds text that is not a number."
        ) from exc
    rate = 1.0 / frame_time if frame_time > 0 else None
    return joints, motion, rate


def bvh_positions(joints: Sequence[_BvhJoint], motion: FloatArray) -> FloatArray:
    """World positions ``(F, J, 3)`` of every joint and end site by forward kinematics.

    A joint's local transform is the translation ``offset + position channels``
    followed by its rotation channels multiplied in the listed order (the BVH
    convention: ``Zrotation Xrotation Yrotation`` is ``Rz @ Rx @ Ry``).
    """
    F = motion.shape[0]
    pos = np.zeros((F, len(joints), 3))
    rot = np.zeros((F, len(joints), 3, 3))
    col = 0
    for j, joint in enumerate(joints):
        t = np.broadcast_to(joint.offset, (F, 3)).copy()
        R = np.broadcast_to(np.eye(3), (F, 3, 3)).copy()
        for c in joint.channels:
            v = motion[:, col]
            col += 1
            if c.endswith("position"):
                t[:, _AXIS[c[0]]] += v
            else:
                R = R @ _rotation(c[0], v)
        if joint.parent < 0:
            pos[:, j] = t
            rot[:, j] = R
        else:
            Rp = rot[:, joint.parent]
            pos[:, j] = pos[:, joint.parent] + np.einsum("fij,fj->fi", Rp, t)
            rot[:, j] = Rp @ R
    return pos


def read_bvh(path: Path, options: ReadOptions) -> RawMotion:
    """BVH joint positions by forward kinematics (joints by default, end sites on request)."""
    joints, motion, rate = _parse_bvh(path)
    names = [j.name for j in joints]
    if options.markers is None:
        idx = [k for k, j in enumerate(joints) if not j.end_site]
    else:
        idx = _select_points(names, options.markers, path, "joint")
    pos = bvh_positions(joints, motion)[:, idx, :]
    values = pos.reshape(pos.shape[0], -1)
    channels = tuple(f"{names[k]}_{c}" for k in idx for c in "xyz")
    return RawMotion(values, channels, rate=rate)


# --------------------------------------------------------------------------- DeepLabCut


def _sniff_dlc_csv(path: Path) -> bool:
    try:
        with path.open("r", encoding="utf-8-sig", errors="replace") as f:
            first = f.readline()
    except OSError:
        return False
    return first.split(",", 1)[0].strip().lower() == "scorer"


def _dlc_points(
    columns: list[tuple[str, ...]],
    data: FloatArray,
    path: Path,
    options: ReadOptions,
) -> RawMotion:
    """Columns ``(scorer, [individual,] bodypart, coord)`` -> points x coords, likelihood cut."""
    if not columns or any(len(c) not in (3, 4) for c in columns):
        raise RecordingError(
            f"{path}: DeepLabCut columns should be (scorer, [individuals,] bodyparts, coords)."
        )
    multi = len(columns[0]) == 4 and len({c[1] for c in columns}) > 1
    points: list[str] = []
    coords: dict[str, dict[str, int]] = {}
    for j, c in enumerate(columns):
        point = f"{c[1]}_{c[2]}" if multi else c[-2]
        if point not in coords:
            coords[point] = {}
            points.append(point)
        coords[point][c[-1].lower()] = j
    idx = _select_points(points, options.markers, path, "body part")
    cols, names = [], []
    n_cut = 0
    for k in idx:
        point = points[k]
        have = coords[point]
        axes = [a for a in ("x", "y", "z") if a in have]
        if not axes:
            raise RecordingError(f"{path}: body part {point!r} has no x/y coordinate columns.")
        block = data[:, [have[a] for a in axes]].copy()
        if "likelihood" in have and options.min_likelihood is not None:
            low = data[:, have["likelihood"]] < options.min_likelihood
            n_cut += int(low.sum())
            block[low] = np.nan
        cols.append(block)
        names += [f"{point}_{a}" for a in axes]
    notes: tuple[str, ...] = ()
    if n_cut:
        notes = (
            f"{n_cut} point sample(s) with likelihood < {options.min_likelihood:g} treated as "
            "missing",
        )
    return RawMotion(np.hstack(cols), tuple(names), units="px", notes=notes)


def read_dlc_csv(path: Path, options: ReadOptions) -> RawMotion:
    """DeepLabCut CSV: header rows scorer, [individuals,] bodyparts, coords."""
    rows = list(csv.reader(io.StringIO(_read_text(path))))
    rows = [r for r in rows if any(c.strip() for c in r)]
    head = []
    while (
        rows
        and rows[0]
        and rows[0][0].strip().lower()
        in (
            "scorer",
            "individuals",
            "bodyparts",
            "coords",
        )
    ):
        head.append(rows.pop(0))
    kinds = [h[0].strip().lower() for h in head]
    if kinds[-1:] != ["coords"] or "bodyparts" not in kinds:
        raise RecordingError(
            f"{path}: DeepLabCut CSV needs header rows scorer, bodyparts, coords; found {kinds}."
        )
    width = len(head[0])
    if any(len(h) != width for h in head):
        raise RecordingError(f"{path}: DeepLabCut header rows have different lengths.")
    if not rows:
        raise RecordingError(f"{path}: has DeepLabCut headers but no data rows.")
    columns = [tuple(h[j].strip() for h in head) for j in range(1, width)]
    data = np.empty((len(rows), width - 1))
    for i, r in enumerate(rows):
        if len(r) != width:
            raise RecordingError(
                f"{path}: line {i + len(head) + 1} has {len(r)} fields; expected {width}."
            )
        for j in range(1, width):
            v = _to_float(r[j])
            if v is None:
                raise RecordingError(
                    f"{path}: line {i + len(head) + 1}, column {j + 1} "
                    f"({'/'.join(columns[j - 1][1:])}): {r[j].strip()!r} is not a number."
                )
            data[i, j - 1] = v
    return _dlc_points(columns, data, path, options)


def _import_h5py() -> Any:
    try:
        import h5py
    except ImportError as exc:
        raise RecordingError(
            "reading HDF5 files (DeepLabCut .h5, SLEAP analysis) needs h5py: "
            'pip install "keymotion[formats]".'
        ) from exc
    return h5py


def _h5_text(value: object) -> str:
    if isinstance(value, bytes | np.bytes_):
        return bytes(value).decode("utf-8", errors="replace")
    return str(value)


def _dlc_group(f: Any) -> Any:
    for name in f:
        obj = f[name]
        kind = _h5_text(obj.attrs.get("pandas_type", b"")) if hasattr(obj, "attrs") else ""
        if kind in ("frame_table", "frame"):
            return obj
    return None


def _sniff_dlc_h5(path: Path) -> bool:
    try:
        h5py = _import_h5py()
        with h5py.File(path, "r") as f:
            return _dlc_group(f) is not None
    except (OSError, RecordingError):
        return False


def read_dlc_h5(path: Path, options: ReadOptions) -> RawMotion:
    """DeepLabCut H5 (a pandas DataFrame in PyTables "table" or "fixed" layout)."""
    h5py = _import_h5py()
    with h5py.File(path, "r") as f:
        g = _dlc_group(f)
        if g is None:
            raise RecordingError(f"{path}: holds no DeepLabCut (pandas) table.")
        if _h5_text(g.attrs["pandas_type"]) == "frame_table":
            table = g["table"]
            names = [n for n in table.dtype.names if n.startswith("values_block_")]
            if not names:
                raise RecordingError(f"{path}: the DeepLabCut table has no value columns.")
            blocks, columns = [], []
            for n in sorted(names, key=lambda s: int(s.rsplit("_", 1)[1])):
                kind = table.attrs.get(f"{n}_kind")
                if kind is None:
                    raise RecordingError(f"{path}: the table lacks the column names of {n}.")
                labels = _protocol0(bytes(kind), path)
                block = np.asarray(table[n], dtype=np.float64)
                if block.ndim == 1:
                    block = block[:, None]
                if not isinstance(labels, list) or len(labels) != block.shape[1]:
                    raise RecordingError(f"{path}: column names of {n} do not match its data.")
                blocks.append(block)
                columns += [tuple(str(x) for x in lab) for lab in labels]
            data = np.hstack(blocks)
        else:
            if int(g.attrs.get("nblocks", 0)) != 1 or "block0_values" not in g:
                raise RecordingError(f"{path}: unsupported DeepLabCut H5 layout.")
            data = np.asarray(g["block0_values"], dtype=np.float64)
            n_levels = int(g.attrs.get("block0_items_nlevels", 0))
            levels = [
                [_h5_text(v) for v in g[f"block0_items_level{k}"][()]] for k in range(n_levels)
            ]
            codes = [g[f"block0_items_label{k}"][()] for k in range(n_levels)]
            columns = [
                tuple(levels[k][int(codes[k][j])] for k in range(n_levels))
                for j in range(data.shape[1])
            ]
    return _dlc_points(columns, data, path, options)


def _protocol0(data: bytes, path: Path) -> Any:
    """Decode a protocol-0 pickle of plain lists/tuples/strings/numbers, nothing else.

    PyTables stores a DataFrame's column labels this way. Only the opcodes
    that build built-in containers and scalars are understood; there is no
    way to name a class or call anything, so this is safe on untrusted files.
    """
    stack: list[Any] = []
    marks: list[int] = []
    memo: dict[str, Any] = {}
    buf = data
    pos = 0

    def fail(what: str) -> RecordingError:
        return RecordingError(
            f"{path}: cannot decode the DeepLabCut column names ({what}); export a CSV with "
            "deeplabcut.analyze_videos(..., save_as_csv=True) and read that."
        )

    while pos < len(buf):
        op = chr(buf[pos])
        pos += 1
        if op in "VSIFLpg":
            end = buf.find(b"\n", pos)
            if end < 0:
                raise fail("truncated")
            arg = buf[pos:end]
            pos = end + 1
            if op == "V":
                stack.append(arg.decode("raw-unicode-escape"))
            elif op == "S":
                try:
                    val = ast.literal_eval(arg.decode("ascii"))
                except (ValueError, SyntaxError) as exc:
                    raise fail("bad string") from exc
                stack.append(val.decode() if isinstance(val, bytes) else val)
            elif op == "I":
                s = arg.decode("ascii")
                stack.append(s == "01" if s in ("00", "01") else int(s))
            elif op == "L":
                stack.append(int(arg.decode("ascii").rstrip("L")))
            elif op == "F":
                stack.append(float(arg.decode("ascii")))
            elif op == "p":
                if not stack:
                    raise fail("empty stack")
                memo[arg.decode("ascii")] = stack[-1]
            else:
                key = arg.decode("ascii")
                if key not in memo:
                    raise fail("bad memo")
                stack.append(memo[key])
        elif op == "(":
            marks.append(len(stack))
        elif op in "ltd":
            if not marks:
                raise fail("no mark")
            m = marks.pop()
            items = stack[m:]
            del stack[m:]
            if op == "l":
                stack.append(list(items))
            elif op == "t":
                stack.append(tuple(items))
            else:
                stack.append(dict(zip(items[::2], items[1::2], strict=True)))
        elif op == "a":
            v = stack.pop()
            stack[-1].append(v)
        elif op == "s":
            v = stack.pop()
            k = stack.pop()
            stack[-1][k] = v
        elif op == "N":
            stack.append(None)
        elif op == "0":
            stack.pop()
        elif op == ".":
            if len(stack) != 1:
                raise fail("bad stack")
            return stack[0]
        else:
            raise fail(f"opcode {op!r}")
    raise fail("no STOP")


def _is_h5(path: Path) -> bool:
    return path.suffix.lower() in (".h5", ".hdf5")


def _sniff_deeplabcut(path: Path) -> bool:
    return _sniff_dlc_h5(path) if _is_h5(path) else _sniff_dlc_csv(path)


def read_deeplabcut(path: Path, options: ReadOptions) -> RawMotion:
    """DeepLabCut output: H5 for ``.h5``/``.hdf5`` files, CSV otherwise."""
    return read_dlc_h5(path, options) if _is_h5(path) else read_dlc_csv(path, options)


# --------------------------------------------------------------------------- SLEAP


def _sniff_sleap(path: Path) -> bool:
    try:
        h5py = _import_h5py()
        with h5py.File(path, "r") as f:
            return "tracks" in f and "node_names" in f
    except (OSError, RecordingError):
        return False


def _describe_h5(path: Path) -> str:
    try:
        h5py = _import_h5py()
        with h5py.File(path, "r") as f:
            names = list(f)
    except RecordingError as exc:
        return str(exc)
    except OSError:
        return "not an HDF5 file"
    return (
        f"it holds {', '.join(names[:8]) or 'nothing'}; expected a DeepLabCut table or "
        "SLEAP 'tracks' and 'node_names'"
    )


def read_sleap(path: Path, options: ReadOptions) -> RawMotion:
    """SLEAP analysis HDF5: ``tracks`` (tracks, 2, nodes, frames) and ``node_names``."""
    h5py = _import_h5py()
    with h5py.File(path, "r") as f:
        tracks = np.asarray(f["tracks"][()], dtype=np.float64)
        nodes = [_h5_text(n) for n in f["node_names"][()]]
        track_names = [_h5_text(n) for n in f["track_names"][()]] if "track_names" in f else []
    n = len(nodes)
    if tracks.ndim != 4:
        raise RecordingError(
            f"{path}: 'tracks' has shape {tracks.shape}; expected (tracks, 2, nodes, frames)."
        )
    if tracks.shape[1] == 2 and tracks.shape[2] == n:
        locs = np.transpose(tracks, (3, 0, 2, 1))  # -> (frames, tracks, nodes, 2)
    elif tracks.shape[2] == 2 and tracks.shape[1] == n:
        locs = np.transpose(tracks, (0, 3, 1, 2))  # (frames, nodes, 2, tracks) -> ...
    else:
        raise RecordingError(
            f"{path}: 'tracks' has shape {tracks.shape}, which does not fit {n} node names."
        )
    F, K = locs.shape[0], locs.shape[1]
    if K > 1:
        tn = track_names if len(track_names) == K else [f"track{k}" for k in range(K)]
        points = [f"{tn[k]}_{nodes[j]}" for k in range(K) for j in range(n)]
    else:
        points = list(nodes)
    flat = locs.reshape(F, K * n, 2)
    idx = _select_points(points, options.markers, path, "node")
    values = flat[:, idx, :].reshape(F, -1)
    names = tuple(f"{points[k]}_{c}" for k in idx for c in "xy")
    return RawMotion(values, names, units="px")


# --------------------------------------------------------------------------- registration

register_reader(
    "deeplabcut",
    read_deeplabcut,
    extensions=(".csv", ".h5", ".hdf5"),
    sniff=_sniff_deeplabcut,
    description="DeepLabCut output, CSV or H5 (H5 needs h5py)",
)
register_reader(
    "csv",
    read_csv,
    extensions=(".csv", ".tsv", ".txt"),
    description="CSV with a header row; a t/time column gives the rate",
    points=False,
)
register_reader(
    "npy", read_npy, extensions=(".npy",), description="NumPy (T, D) array", points=False
)
register_reader(
    "npz",
    read_npz,
    extensions=(".npz",),
    description="NumPy archive: X, channels, rate",
    points=False,
)
register_reader(
    "c3d", read_c3d, extensions=(".c3d",), description="C3D marker trajectories", extra="formats"
)
register_reader(
    "bvh", read_bvh, extensions=(".bvh",), description="BVH joint positions (forward kinematics)"
)
register_reader(
    "sleap",
    read_sleap,
    extensions=(".h5", ".hdf5"),
    sniff=_sniff_sleap,
    description="SLEAP analysis HDF5",
    extra="formats",
)
