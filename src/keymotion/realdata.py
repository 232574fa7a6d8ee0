"""Loaders for the real, labelled motion datasets used in the benchmarks (issue 5).

Every loader returns a :class:`LabelledDataset`: sessions as ``(T, D)`` float
arrays, per-frame integer labels (``-1`` = no label) indexing ``label_names``,
the frame rate, the true repetitions / segments as spans, and metadata. Nobody
on this project recorded or labelled these sets; each folder's ``README.md``
gives the provenance, licence and how the files were made.

==============  ===========================================================
``mocap6``      6 CMU exercise routines, 10 Hz, 12 channels, 12 behaviours:
                the BP-AR-HMM benchmark (Fox et al. 2009, 2014).
``physio-pted`` 40 IMU recordings (5 subjects x 8 physiotherapy exercises),
                25 Hz, 9 channels, every repetition annotated (Yurtman &
                Barshan 2014): a key-motion (motif-set) benchmark.
``cmu86_4d``    9 long CMU subject-86 trials, 4 joint angles, ~120 Hz,
                per-trial activity labels (Time2State "MoCap" set).
==============  ===========================================================

Where the files are: ``root`` if given, else ``$KEYMOTION_DATA/<name>``, else
``../shared/data/<name>`` relative to the current working directory (the
layout of this project's workplace, where the tests run from the repository
root).
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._types import FloatArray, IntArray
from .errors import InvalidInputError
from .evaluation import spans_from_labels

__all__ = [
    "DATA_ENV",
    "DATASETS",
    "LabelledDataset",
    "data_path",
    "load_cmu86",
    "load_dataset",
    "load_mocap6",
    "load_physio_pted",
]

#: Environment variable naming the folder that holds the dataset folders.
DATA_ENV = "KEYMOTION_DATA"

#: Dataset folder name -> (file that must be there, where the data comes from).
_SOURCES: dict[str, tuple[str, str]] = {
    "mocap6": (
        "mocap6_10hz.npz",
        "the 10 Hz features and labels of GitHub michaelchughes/mocap6dataset (mocap6.mat, "
        "truelabels/), converted as described in the project's shared/data/mocap6/README.md",
    ),
    "physio-pted": (
        "annotations.json",
        "the UCI 'Physical Therapy Exercises Dataset' (id 730) test sessions with the repetition "
        "annotations of GitHub patrickzib/leitmotifs datasets/physiodata/, converted as "
        "described in shared/data/physio-pted/README.md",
    ),
    "cmu86_4d": (
        "sequences.csv",
        "the 86_xx 4-D CMU subject-86 files with the Time2State labels (GitHub "
        "Lab-ANT/Time2State), converted as described in shared/data/cmu86_4d/README.md",
    ),
}

#: The dataset folder names the loaders know.
DATASETS: tuple[str, ...] = tuple(_SOURCES)


@dataclass(frozen=True, eq=False)
class LabelledDataset:
    """Labelled multichannel motion: sessions, per-frame labels and true spans.

    Attributes
    ----------
    name : str
        Dataset name (e.g. ``"mocap6"``).
    sessions : list of ndarray, each (T_i, D)
        Float64, time first.
    labels : list of ndarray of int, each (T_i,)
        Index into ``label_names`` per frame; ``-1`` where nothing is labelled.
    label_names : tuple of str
    rate : float
        Frames per second.
    channel_names : tuple of str, length D
    session_names : tuple of str
    spans : dict label name -> list of (session, start, stop)
        The true repetitions (physio-pted: as annotated, so back-to-back
        repetitions stay separate) or segments (runs of a label), stop exclusive.
    metadata : dict
        Units, provenance and per-dataset details (see each loader).
    """

    name: str
    sessions: list[FloatArray]
    labels: list[IntArray]
    label_names: tuple[str, ...]
    rate: float
    channel_names: tuple[str, ...]
    session_names: tuple[str, ...]
    spans: dict[str, list[tuple[int, int, int]]]
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if len(self.sessions) != len(self.labels) or len(self.sessions) != len(self.session_names):
            raise InvalidInputError(
                f"{self.name}: {len(self.sessions)} sessions, {len(self.labels)} label arrays "
                f"and {len(self.session_names)} names; expected one of each per session."
            )
        for i, (X, y) in enumerate(zip(self.sessions, self.labels, strict=True)):
            if X.ndim != 2 or X.shape[1] != len(self.channel_names) or y.shape != (len(X),):
                raise InvalidInputError(
                    f"{self.name} session {i}: X {X.shape}, labels {y.shape}, "
                    f"{len(self.channel_names)} channel names; expected (T, D) and (T,)."
                )

    @property
    def n_frames(self) -> int:
        """Total frames over all sessions."""
        return int(sum(len(X) for X in self.sessions))

    def subset(self, indices: Sequence[int]) -> LabelledDataset:
        """The same dataset restricted to some sessions, spans renumbered to match."""
        idx = [int(i) for i in indices]
        bad = [i for i in idx if not 0 <= i < len(self.sessions)]
        if bad:
            raise InvalidInputError(
                f"{self.name}: session indices {bad} out of range 0..{len(self.sessions) - 1}."
            )
        new = {old: k for k, old in enumerate(idx)}
        spans = {
            name: [(new[s], a, b) for s, a, b in sp if s in new] for name, sp in self.spans.items()
        }
        meta = dict(self.metadata)
        for key, value in self.metadata.items():
            if isinstance(value, list) and len(value) == len(self.sessions):
                meta[key] = [value[i] for i in idx]
        return LabelledDataset(
            self.name,
            [self.sessions[i] for i in idx],
            [self.labels[i] for i in idx],
            self.label_names,
            self.rate,
            self.channel_names,
            tuple(self.session_names[i] for i in idx),
            spans,
            meta,
        )


def data_path(name: str, root: str | os.PathLike[str] | None = None) -> Path:
    """The folder a dataset is read from, checked to hold its files.

    Parameters
    ----------
    name : {"mocap6", "physio-pted", "cmu86_4d"}
    root : path, optional
        The dataset's folder, or the folder holding it. Default:
        ``$KEYMOTION_DATA/<name>``, else ``../shared/data/<name>`` relative to
        the current working directory.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InvalidInputError
        Unknown name, or the data is not there (the message says where it looked
        and how to get the data).
    """
    if name not in _SOURCES:
        raise InvalidInputError(f"Unknown dataset {name!r}; known: {', '.join(DATASETS)}.")
    marker, source = _SOURCES[name]
    if root is not None:
        base = Path(root)
        tried = [base, base / name]
    elif os.environ.get(DATA_ENV):
        tried = [Path(os.environ[DATA_ENV]) / name]
    else:
        tried = [Path.cwd() / ".." / "shared" / "data" / name]
    for path in tried:
        if (path / marker).is_file():
            return path.resolve()
    where = " or ".join(str(p.resolve() / marker) for p in tried)
    raise InvalidInputError(
        f"{name} data not found: no {where}. Pass root=<folder of {name}>, or set "
        f"{DATA_ENV} to the folder that holds {name}/. The data is {source}."
    )


def _majority(labels: IntArray, block: int) -> IntArray:
    n = len(labels)
    out = np.empty((n + block - 1) // block, dtype=np.int64)
    for k in range(out.size):
        vals, counts = np.unique(labels[k * block : (k + 1) * block], return_counts=True)
        out[k] = vals[int(np.argmax(counts))]  # ties: the smallest label
    return out


def _block_mean(X: FloatArray, block: int) -> FloatArray:
    n = len(X)
    starts = np.arange(0, n, block)
    sums = np.add.reduceat(X, starts, axis=0)
    sizes = np.minimum(starts + block, n) - starts
    return np.asarray(sums / sizes[:, None], dtype=np.float64)


def _select(names: Sequence[str], wanted: Sequence[str] | None, what: str) -> list[int]:
    if wanted is None:
        return list(range(len(names)))
    index = {n: i for i, n in enumerate(names)}
    missing = [w for w in wanted if w not in index]
    if missing:
        raise InvalidInputError(f"Unknown {what} {missing}; available: {list(names)}.")
    return [index[w] for w in wanted]


def load_mocap6(
    root: str | os.PathLike[str] | None = None, *, sequences: Sequence[str] | None = None
) -> LabelledDataset:
    """The six CMU exercise routines of the BP-AR-HMM papers, 10 Hz, with behaviour labels.

    Parameters
    ----------
    root : path, optional
        See :func:`data_path`.
    sequences : list of str, optional
        Sequence names to keep (``"13_29"``, ``"13_30"``, ``"13_31"``, ``"14_06"``,
        ``"14_14"``, ``"14_20"``); all six by default.

    Returns
    -------
    LabelledDataset
        2,064 frames in all (383, 206, 252, 447, 388, 388), 12 channels (root
        height in ASF units, 11 joint angles in degrees; zero-mean per sequence,
        block-averaged from 120 Hz), 12 behaviour labels, every frame labelled.
        ``spans`` holds each behaviour's segments; ``metadata["subject"]`` the
        CMU subject who performed each sequence (13 or 14).

    Notes
    -----
    Scoring protocol of the papers (NPBayesHMM ``calcHammingDistance``): drop the
    first frame of every sequence (AR order 1), concatenate, match states to
    behaviours one-to-one, count mismatched frames (:func:`keymotion.evaluation.
    frame_scores` with ``skip_first=1``).
    """
    path = data_path("mocap6", root)
    with np.load(path / "mocap6_10hz.npz") as d:
        X, Z, offsets = d["X"], d["Z"], d["doc_range"]
        seq_names = [str(s) for s in d["seq_names"]]
        channels = tuple(str(c) for c in d["channel_names"])
        actions = tuple(str(a) for a in d["action_names"])
    if X.shape != (int(offsets[-1]), len(channels)) or Z.shape != (len(X),):
        raise InvalidInputError(
            f"{path / 'mocap6_10hz.npz'} is inconsistent: X {X.shape}, Z {Z.shape}, "
            f"doc_range ending at {offsets[-1]}. Re-copy the file."
        )
    keep = _select(seq_names, sequences, "mocap6 sequences")
    sessions = [np.asarray(X[offsets[i] : offsets[i + 1]], dtype=np.float64) for i in keep]
    labels = [np.asarray(Z[offsets[i] : offsets[i + 1]], dtype=np.int64) - 1 for i in keep]
    return LabelledDataset(
        name="mocap6",
        sessions=sessions,
        labels=labels,
        label_names=actions,
        rate=10.0,
        channel_names=channels,
        session_names=tuple(seq_names[i] for i in keep),
        spans=spans_from_labels(labels, actions),
        metadata={
            "path": str(path),
            "units": "root_ty in ASF length units (56.44 mm), other channels joint angles in "
            "degrees; zero-mean per sequence at 120 Hz, then 12-frame block means",
            "source": "michaelchughes/mocap6dataset (Fox, Hughes, Sudderth & Jordan, AoAS 2014)",
            "protocol": "drop the first frame of each sequence, concatenate, Hungarian "
            "one-to-one matching, normalised Hamming distance",
            "subject": [int(seq_names[i].split("_")[0]) for i in keep],
        },
    )


def load_physio_pted(
    root: str | os.PathLike[str] | None = None, *, recordings: Sequence[str] | None = None
) -> LabelledDataset:
    """Physiotherapy exercises (IMU, 25 Hz) with every repetition annotated.

    Parameters
    ----------
    root : path, optional
        See :func:`data_path`.
    recordings : list of str, optional
        Recording names ``"s{subject}_e{exercise}"`` to keep; all 40 by default,
        ordered by subject then exercise.

    Returns
    -------
    LabelledDataset
        40 recordings of 5,053-6,067 frames (about 230,000 in all), 9 channels of
        one XSens unit (acceleration m/s^2, angular rate rad/s, magnetic field in
        normalised units), labels ``correct`` / ``too_fast`` / ``low_amplitude``
        (``-1`` between them). ``spans`` holds every annotated repetition
        (1,202 in all) as annotated: back-to-back repetitions stay separate,
        which per-frame labels cannot show. ``metadata["subject"]`` and
        ``metadata["exercise"]`` give each recording's subject and exercise.

    Notes
    -----
    Each recording is 10 correct, 10 too-fast, then 10 low-amplitude repetitions
    of one exercise: three motif sets per recording (TSMD protocol: score each
    recording, average).
    """
    path = data_path("physio-pted", root)
    with open(path / "annotations.json", encoding="utf-8") as f:
        ann = json.load(f)
    order = sorted(ann, key=lambda k: (int(ann[k]["subject"]), int(ann[k]["exercise"])))
    keep = [order[i] for i in _select(order, recordings, "physio-pted recordings")]
    names = ("correct", "too_fast", "low_amplitude")
    sessions, labels = [], []
    spans: dict[str, list[tuple[int, int, int]]] = {n: [] for n in names}
    channels: tuple[str, ...] = ()
    for s, rec in enumerate(keep):
        file = path / f"{rec}.npz"
        if not file.is_file():
            raise InvalidInputError(
                f"{file} is missing although annotations.json lists {rec}; re-copy the "
                "physio-pted folder."
            )
        with np.load(file) as d:
            X = np.asarray(d["X"], dtype=np.float64)
            y = np.asarray(d["label"], dtype=np.int64)
            channels = tuple(str(c) for c in d["channels"])
            fs = float(d["fs"])
        if fs != 25.0 or len(X) != int(ann[rec]["n_samples"]) or y.shape != (len(X),):
            raise InvalidInputError(
                f"{file}: fs {fs}, {len(X)} frames, labels {y.shape}; annotations.json says "
                f"25 Hz and {ann[rec]['n_samples']} frames. Re-copy the file."
            )
        sessions.append(X)
        labels.append(y)
        for n in names:
            spans[n].extend((s, int(a), int(b)) for a, b in ann[rec]["motifs"].get(n, []))
    return LabelledDataset(
        name="physio-pted",
        sessions=sessions,
        labels=labels,
        label_names=names,
        rate=25.0,
        # One unit per exercise (u2, u4 for exercise 2): generic names, units in metadata.
        channel_names=tuple(c.split("_", 1)[1] for c in channels) if channels else (),
        session_names=tuple(keep),
        spans=spans,
        metadata={
            "path": str(path),
            "subject": [int(ann[r]["subject"]) for r in keep],
            "exercise": [int(ann[r]["exercise"]) for r in keep],
            "unit": [int(ann[r]["units"][0]) for r in keep],
            "units": "acc m/s^2, gyr rad/s, mag normalised",
            "source": "UCI Physical Therapy Exercises Dataset (Yurtman & Barshan 2014), "
            "annotations from patrickzib/leitmotifs",
        },
    )


def load_cmu86(
    root: str | os.PathLike[str] | None = None,
    *,
    trials: Sequence[str] | None = None,
    downsample: int = 1,
) -> LabelledDataset:
    """CMU subject 86: long unsegmented activity trials, 4 joint angles, per-trial labels.

    Parameters
    ----------
    root : path, optional
        See :func:`data_path`.
    trials : list of str, optional
        Trial names (``"86_01"``, ``"86_02"``, ``"86_03"``, ``"86_07"``,
        ``"86_08"``, ``"86_09"``, ``"86_10"``, ``"86_11"``, ``"86_14"``); all 9
        by default.
    downsample : int, default 1
        Block-average this many frames (last block partial) and give each block
        its majority label (ties: the smaller id). 5 gives 24 Hz, near the
        paper's 25 Hz.

    Returns
    -------
    LabelledDataset
        65,611 raw frames in all (4,579-10,617 per trial), 4 channels (joint
        angles in degrees: arms x0, x1, legs x2, x3, side uncertain), rate
        ``120 / downsample`` (120 Hz is inferred, not documented).

    Notes
    -----
    Labels are **per trial**: id 0 in one trial and id 0 in another are not
    the same activity (``metadata["labels_shared"]`` is False). Score each
    trial separately. ``label_names`` are the ids as strings.
    """
    if isinstance(downsample, bool) or not isinstance(downsample, int) or downsample < 1:
        raise InvalidInputError(f"downsample must be an integer >= 1; got {downsample!r}.")
    path = data_path("cmu86_4d", root)
    with open(path / "sequences.csv", encoding="utf-8", newline="") as f:
        all_trials = [row["sequence"] for row in csv.DictReader(f)]
    keep = [all_trials[i] for i in _select(all_trials, trials, "cmu86_4d trials")]
    sessions, labels, raw_lengths = [], [], []
    for trial in keep:
        file = path / f"{trial}.csv"
        if not file.is_file():
            raise InvalidInputError(f"{file} is missing; re-copy the cmu86_4d folder.")
        data = np.loadtxt(file, delimiter=",", skiprows=1)
        if data.ndim != 2 or data.shape[1] != 6:
            raise InvalidInputError(
                f"{file} has shape {data.shape}; expected columns frame,x0,x1,x2,x3,label."
            )
        X = np.ascontiguousarray(data[:, 1:5], dtype=np.float64)
        y = data[:, 5].astype(np.int64)
        raw_lengths.append(len(X))
        if downsample > 1:
            X, y = _block_mean(X, downsample), _majority(y, downsample)
        sessions.append(X)
        labels.append(y)
    n_labels = max(int(y.max()) for y in labels) + 1
    names = tuple(str(k) for k in range(n_labels))
    return LabelledDataset(
        name="cmu86_4d",
        sessions=sessions,
        labels=labels,
        label_names=names,
        rate=120.0 / downsample,
        channel_names=("x0", "x1", "x2", "x3"),
        session_names=tuple(keep),
        spans=spans_from_labels(labels, names),
        metadata={
            "path": str(path),
            "labels_shared": False,
            "downsample": downsample,
            "raw_lengths": raw_lengths,
            "n_states": [int(np.unique(y).size) for y in labels],
            "units": "joint angles in degrees (first rotation DOF of upper arms and legs)",
            "rate_note": "120 Hz is inferred from CMU's native rate, not documented",
            "names_86_03": "0 walk, 1 run, 2 jump, 3 kick, 4 hop-left, 5 hop-right, 6 stretch",
            "source": "CMU MoCap subject 86 (AutoPlait 4-D extraction), Time2State labels",
        },
    )


_LOADERS = {"mocap6": load_mocap6, "physio-pted": load_physio_pted, "cmu86_4d": load_cmu86}


def load_dataset(
    name: str, root: str | os.PathLike[str] | None = None, **kwargs: Any
) -> LabelledDataset:
    """Load a dataset by folder name (``"mocap6"``, ``"physio-pted"``, ``"cmu86_4d"``)."""
    if name not in _LOADERS:
        raise InvalidInputError(f"Unknown dataset {name!r}; known: {', '.join(DATASETS)}.")
    loader: Any = _LOADERS[name]
    return loader(root, **kwargs)  # type: ignore[no-any-return]
