"""The only file I/O of the library: results as JSON/CSV, models as npz + JSON (no pickle).

Result files (:func:`keywords_record`, :func:`documents_record`,
:func:`interaction_record`, :func:`recognition_record`) are plain JSON objects
that carry ``format`` and ``version`` so readers can refuse what they do not
understand. :func:`write_frames_csv` writes the decoded state of every frame.

A saved model is a folder::

    model.json      metadata: format "keymotion.model", version, settings,
                    channels, rate, sessions, and the SHA-256 of model.npz
    model.npz       arrays only (SARM parameters, documents, word list,
                    segmentations, keywords and their motions)
    training.npz    optional: the training sessions as learned from (for reports)

:func:`save_learner` writes it and :func:`load_learner` / :func:`load_model`
read it back into a :class:`~keymotion.KeyMotionLearner` that recognises,
generates and writes documents exactly as the one that was saved. Arrays are
loaded with ``allow_pickle=False``; a file from another format version, a
changed or truncated file, or one with arrays of the wrong kind raises
:class:`ModelFileError`.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import tomllib
import warnings
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, is_dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import __version__
from ._types import FloatArray, IntArray, Letters
from .chunking import ChunkerConfig, ChunkExtraction, extract_keywords_mdl
from .documents import Document
from .errors import InvalidInputError
from .interaction import RoleReversalResult
from .keywords import Extraction, ExtractorConfig, WordEntry, WordList
from .motion import KeyMotion
from .occurrences import Occurrence, training_occurrences
from .pipeline import PERFORM, KeyMotionLearner, method_constants
from .reactions import Evidence
from .sarm import SARM, SarmParams
from .variants import keyword_variants

if TYPE_CHECKING:
    from .tutor import SimulatedTutor

__all__ = [
    "MODEL_FORMAT",
    "MODEL_VERSION",
    "VOCABULARY_FILES",
    "ModelConstantsWarning",
    "ModelFileError",
    "SavedModel",
    "SessionInfo",
    "documents_record",
    "interaction_record",
    "keywords_record",
    "letters_key",
    "load_learner",
    "load_model",
    "parse_letters",
    "read_person",
    "read_table",
    "recognition_record",
    "save_learner",
    "write_frames_csv",
    "write_json",
    "write_trajectory_csv",
]

FORMAT_VERSION = 1
MODEL_FORMAT = "keymotion.model"
#: Version of the model folder layout; a different one is refused on load.
#: 2: the MDL chunker, which loading runs again, numbers the letters by use
#: (version 1 models with ``extractor="mdl"`` may not reproduce their keywords).
MODEL_VERSION = 2
MODEL_JSON = "model.json"
MODEL_NPZ = "model.npz"
TRAINING_NPZ = "training.npz"


class ModelFileError(InvalidInputError):
    """A saved model cannot be used: missing, from another format version, corrupted or forged."""


class ModelConstantsWarning(UserWarning):
    """A saved model was learned with other method constants than this keymotion's
    (:func:`keymotion.pipeline.method_constants`)."""


# --------------------------------------------------------------------------- small helpers


def letters_key(letters: Letters) -> str:
    """JSON object key of a keyword: ``(7, 9, 4, 3)`` -> ``"7,9,4,3"``."""
    return ",".join(str(int(a)) for a in letters)


def parse_letters(text: str) -> Letters:
    """``"7,9,4,3"`` (or ``"[7, 9, 4, 3]"``, ``"7 9 4 3"``) -> ``(7, 9, 4, 3)``.

    Raises
    ------
    InvalidInputError
        If a letter is not a non-negative integer.
    """
    cleaned = text.strip().strip("[]()").replace(",", " ").split()
    if not cleaned:
        raise InvalidInputError(f"keyword {text!r} has no letters; write it like 7,9,4,3.")
    try:
        letters = tuple(int(a) for a in cleaned)
    except ValueError:
        raise InvalidInputError(
            f"keyword {text!r} is not a list of state numbers; write it like 7,9,4,3."
        ) from None
    if any(a < 0 for a in letters):
        raise InvalidInputError(f"keyword {text!r} has a negative letter; letters are states >= 0.")
    return letters


def write_json(path: str | Path, record: dict[str, Any]) -> Path:
    """Write ``record`` as indented UTF-8 JSON; creates the parent folder."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    return path


def _plain(obj: object) -> dict[str, Any]:
    return asdict(obj) if is_dataclass(obj) and not isinstance(obj, type) else {}


def _offsets(frame_offsets: Sequence[int] | None, n: int) -> list[int]:
    if frame_offsets is None:
        return [0] * n
    out = [int(v) for v in frame_offsets]
    if len(out) != n:
        raise InvalidInputError(f"got {len(out)} frame offsets for {n} sessions.")
    return out


# --------------------------------------------------------------------------- result records


def keywords_record(
    learner: KeyMotionLearner,
    session_names: Sequence[str] | None = None,
    kept: Sequence[Letters] | None = None,
    frame_offsets: Sequence[int] | None = None,
) -> dict[str, Any]:
    """Every keyword with DF1, DF2, score, learned durations and occurrences as frame spans.

    ``variants`` lists the other spellings a keyword stands for
    (``group_variants``, and with ``bouts`` those of the keywords merged into
    it; empty otherwise). ``performed`` are the letters of
    the key motion's rollout, one per entry of ``durations``: the keyword
    itself, or with ``joined_motions`` possibly its typical reading. With
    ``perform="exemplar"``, ``exemplar`` is the occurrence the robot performs
    instead (as an occurrence; absent for a keyword that performs its rollout).
    With ``split_shapes``, a key motion split off another by its shapes has
    ``split_from`` (that keyword's letters) and that keyword's DF1, DF2, score
    and spellings: its own letters name it, the other's read it.

    ``occurrences`` are ``{"session", "start", "stop"}`` with 0-based frame rows
    of that session, stop exclusive; ``session`` is its name when
    ``session_names`` is given, else its index. ``frame_offsets[i]`` is added
    to session ``i``'s frames (the file row of its first kept frame, when
    frames were dropped at the start of a file).
    """
    learner._check_fitted()
    names = list(session_names) if session_names is not None else None
    shift = _offsets(frame_offsets, learner.extraction_.n_documents)
    rows = []
    split_from = getattr(learner, "split_from_", {})
    for kw in learner.keywords_:
        entry = learner.extraction_.wordlist[learner.read_as(kw)]
        motion = learner.motions_[kw]
        row: dict[str, Any] = {
            "letters": list(kw),
            "df1": entry.df1,
            "df2": entry.df2,
            "score": entry.score,
            "performed": list(motion.letters),
            "durations": motion.durations.tolist(),
            "variants": [list(v) for v in learner.spellings(kw) if v != kw],
            "occurrences": [
                {
                    "session": names[o.session] if names else o.session,
                    "start": o.start + shift[o.session],
                    "stop": o.stop + shift[o.session],
                }
                for o in learner.occurrences_[kw]
            ],
        }
        if kw in split_from:
            row["split_from"] = list(split_from[kw])
        if motion.exemplar is not None:
            d, a, b = motion.exemplar
            row["exemplar"] = {
                "session": names[d] if names else d,
                "start": a + shift[d],
                "stop": b + shift[d],
            }
        if kept is not None:
            row["kept"] = kw in set(kept)
        rows.append(row)
    cfg = learner.extractor_config
    return {
        "format": "keymotion.keywords",
        "version": FORMAT_VERSION,
        "n_documents": learner.extraction_.n_documents,
        "extractor": _plain(cfg),
        "keywords": rows,
    }


def documents_record(
    learner: KeyMotionLearner,
    session_names: Sequence[str] | None = None,
    frame_offsets: Sequence[int] | None = None,
) -> dict[str, Any]:
    """Each session's document: letters, run durations and start rows, and its segmentation.

    ``starts`` are 0-based frame rows of the session (shifted by
    ``frame_offsets`` like :func:`keywords_record`); ``segments`` is the
    Viterbi segmentation (SPEC K7) and ``score`` its total.
    """
    learner._check_fitted()
    docs = learner.documents_
    ex = learner.extraction_
    shift = _offsets(frame_offsets, len(docs))
    names = list(session_names) if session_names is not None else list(range(len(docs)))
    sessions = []
    for i, doc in enumerate(docs):
        sessions.append(
            {
                "session": names[i],
                "letters": list(doc.letters),
                "durations": doc.durations.tolist(),
                "starts": (doc.starts + shift[i]).tolist(),
                "segments": [list(s) for s in ex.segmentations[i]],
                "score": ex.totals[i],
            }
        )
    return {
        "format": "keymotion.documents",
        "version": FORMAT_VERSION,
        "n_documents": len(docs),
        "n_states": learner.model_.n_states,
        "decode": learner.decode,
        "sessions": sessions,
    }


def interaction_record(result: RoleReversalResult) -> dict[str, Any]:
    """Kept and dropped keywords, the evidence and the learned responses.

    With a confirmation round (``role_reversal(..., n_confirm=...)``),
    ``screened`` lists the keywords the first round kept and ``confirmation``
    holds that round's evidence and idle windows; ``evidence`` and
    ``baseline`` are the first round's. With practice (``role_reversal(...,
    practice=...)``), ``practice`` holds the number of updates, the learning
    gain and the command sent for every key motion, ``(T, D)`` as nested
    lists.
    """

    def evidence(items: Mapping[Letters, Evidence]) -> list[dict[str, Any]]:
        return [
            {
                "action": list(a),
                "n_trials": ev.n_trials,
                "n_positive": ev.n_positive,
                "recognized": [{"keyword": list(r), "count": c} for r, c in ev.responses.items()],
            }
            for a, ev in items.items()
        ]

    def windows(items: Sequence[tuple[Occurrence, ...]]) -> list[list[list[int]]]:
        return [[list(o.keyword) for o in window] for window in items]

    record: dict[str, Any] = {
        "format": "keymotion.interaction",
        "version": FORMAT_VERSION,
        "rule": {"name": type(result.rule).__name__, **_plain(result.rule)},
        "kept": [list(k) for k in result.kept],
        "dropped": [list(k) for k in result.dropped],
        "evidence": evidence(result.evidence),
        "responses": {letters_key(a): list(r) for a, r in result.responses.items()},
        "baseline": windows(result.baseline),
    }
    if result.practice:
        record["practice"] = {
            "updates": result.practice,
            "gain": result.practice_gain,
            "commands": {
                letters_key(k): np.round(u, 4).tolist() for k, u in result.commands.items()
            },
        }
    if result.confirmation_evidence:
        record["screened"] = [list(k) for k in result.screened]
        record["confirmation"] = {
            "evidence": evidence(result.confirmation_evidence),
            "baseline": windows(result.confirmation_baseline),
        }
    return record


def recognition_record(
    found: Mapping[str, Sequence[Occurrence]],
    frame_offsets: Mapping[str, int] | None = None,
    rate: float | None = None,
) -> dict[str, Any]:
    """Keywords recognised in new recordings (``keymotion recognize --json``).

    Parameters
    ----------
    found : mapping session name -> occurrences from ``learner.recognize``
    frame_offsets : mapping session name -> file row of the session's first frame
    rate : float, optional
        Adds ``start_s``/``stop_s`` in seconds.
    """
    sessions = []
    for name, occs in found.items():
        shift = 0 if frame_offsets is None else int(frame_offsets.get(name, 0))
        rows = []
        for o in occs:
            row: dict[str, Any] = {
                "keyword": list(o.keyword),
                "start": o.start + shift,
                "stop": o.stop + shift,
            }
            if rate:
                row["start_s"] = (o.start + shift) / rate
                row["stop_s"] = (o.stop + shift) / rate
            rows.append(row)
        sessions.append({"session": name, "occurrences": rows})
    return {"format": "keymotion.recognition", "version": FORMAT_VERSION, "sessions": sessions}


def write_frames_csv(
    path: str | Path,
    documents: Sequence[Document],
    session_names: Sequence[str],
    n_rows: Sequence[int],
    frame_offsets: Sequence[int] | None = None,
) -> Path:
    """``session,frame,state`` for every row of every file; ``-1`` where a frame has no state.

    A frame has no state when it precedes the first modelled frame (the first
    ``order`` frames of a session have no predecessor, SPEC 2.3) or was dropped
    as missing.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    shift = _offsets(frame_offsets, len(documents))
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["session", "frame", "state"])
        for doc, name, n, off in zip(documents, session_names, n_rows, shift, strict=True):
            states = np.full(int(n), -1, dtype=np.int64)
            if len(doc):
                a = int(doc.starts[0]) + off
                states[a : a + doc.n_frames] = doc.states()
            w.writerows((name, t, int(s)) for t, s in enumerate(states.tolist()))
    return path


def write_trajectory_csv(
    path: str | Path,
    trajectory: FloatArray,
    channels: Sequence[str],
    rate: float | None = None,
) -> Path:
    """A trajectory as CSV: ``frame``, ``t`` (seconds, if the rate is known) and the channels.

    The file reads back with :func:`keymotion.readers.read_recording`.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    traj = np.asarray(trajectory, dtype=np.float64)
    if traj.ndim != 2 or traj.shape[1] != len(channels):
        raise InvalidInputError(
            f"trajectory has shape {traj.shape} but {len(channels)} channel names."
        )
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["frame", *(["t"] if rate else []), *channels])
        for t, row in enumerate(traj.tolist()):
            lead: list[Any] = [t] + ([repr(t / rate)] if rate else [])
            w.writerow(lead + [repr(v) for v in row])
    return path


# --------------------------------------------------------------------------- model files


@dataclass(frozen=True)
class SessionInfo:
    """A training session as the model folder remembers it.

    Attributes
    ----------
    name : str
        The file name as given (or any label).
    n_frames : int
        Frames learned from.
    first_row : int
        File row of the first frame learned from (rows before it were dropped).
    n_rows : int
        Rows in the file.
    missing : dict
        What was missing and how it was handled (``MissingReport.as_dict()``).
    """

    name: str
    n_frames: int
    first_row: int = 0
    n_rows: int = -1
    missing: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "n_frames": self.n_frames,
            "first_row": self.first_row,
            "n_rows": self.n_rows if self.n_rows >= 0 else self.first_row + self.n_frames,
            "missing": self.missing,
        }


@dataclass(eq=False)
class SavedModel:
    """A model folder read back by :func:`load_model`.

    Attributes
    ----------
    learner : KeyMotionLearner
        Fitted: ``recognize``, ``motion``, ``document`` and the fitted
        attributes work as on the learner that was saved.
    channels : tuple of str
    rate : float or None
    units : str or None
    sessions : tuple of SessionInfo
    reader : dict
        Options the training files were read with.
    metadata : dict
        The whole ``model.json``.
    path : Path
        The folder.
    """

    learner: KeyMotionLearner
    channels: tuple[str, ...]
    rate: float | None
    units: str | None
    sessions: tuple[SessionInfo, ...]
    reader: dict[str, Any]
    metadata: dict[str, Any]
    path: Path

    @property
    def session_names(self) -> list[str]:
        return [s.name for s in self.sessions]

    @property
    def frame_offsets(self) -> list[int]:
        return [s.first_row for s in self.sessions]

    def training_data(self) -> list[FloatArray] | None:
        """The training sessions stored with the model, or None if they were not saved."""
        name = self.metadata.get("training")
        if not name:
            return None
        path = self.path / TRAINING_NPZ
        digest = self.metadata.get("training_sha256")
        arrays = _load_npz(path, digest, ("X", "offsets"))
        X, offsets = arrays["X"], arrays["offsets"]
        _check_array(path, "X", X, "f", ndim=2)
        _check_array(path, "offsets", offsets, "i", ndim=1)
        n = len(self.sessions)
        if (
            offsets.shape != (n + 1,)
            or offsets[0] != 0
            or offsets[-1] != X.shape[0]
            or np.any(np.diff(offsets) < 1)
            or X.shape[1] != len(self.channels)
        ):
            raise ModelFileError(f"{path}: the stored sessions do not match model.json.")
        return [X[a:b] for a, b in zip(offsets[:-1], offsets[1:], strict=True)]


def _floats_or_none(values: Any) -> list[float] | None:
    return None if values is None else [float(v) for v in values]


def _learner_settings(learner: KeyMotionLearner) -> dict[str, Any]:
    rs = learner.random_state
    return {
        "n_states": int(learner.n_states),
        "n_iter": int(learner.n_iter),
        "order": int(learner.order),
        "constant": None if learner.constant is None else float(learner.constant),
        "self_transition": float(learner.self_transition),
        "transition_prior": float(learner.transition_prior),
        "transition_weight": float(learner.transition_weight),
        "fit_transitions": bool(learner.fit_transitions),
        "fit_pi": bool(learner.fit_pi),
        "reg_covar": float(learner.reg_covar),
        "init": learner.init,
        "init_window": None if learner.init_window is None else int(learner.init_window),
        "n_init": int(learner.n_init),
        "tol": None if learner.tol is None else float(learner.tol),
        "ub": float(learner.ub),
        "ma": int(learner.ma),
        "fmax": float(learner.fmax),
        "score_min": float(learner.score_min),
        "max_n": None if learner.max_n is None else int(learner.max_n),
        "decode": learner.decode,
        "min_duration": int(learner.min_duration),
        "sort_states": bool(learner.sort_states),
        "adapt_prior": None if learner.adapt_prior is None else float(learner.adapt_prior),
        "anneal": None if learner.anneal is None else float(learner.anneal),
        "rest_anchor": None if learner.rest_anchor is None else int(learner.rest_anchor),
        "noise_floor": learner.noise_floor
        if learner.noise_floor in (None, "auto")
        else float(learner.noise_floor),
        "trim": None if learner.trim is None else float(learner.trim),
        "trim_window": int(learner.trim_window),
        "join_repeats": bool(learner.join_repeats),
        "join_gap": int(learner.join_gap),
        "split_rest": "auto" if learner.split_rest == "auto" else int(learner.split_rest),
        "group_variants": bool(learner.group_variants),
        "joined_motions": bool(learner.joined_motions),
        "align": bool(learner.align),
        "bouts": bool(learner.bouts),
        "merge_shapes": bool(learner.merge_shapes),
        "verify_shape": None if learner.verify_shape is None else float(learner.verify_shape),
        "split_shapes": None if learner.split_shapes is None else float(learner.split_shapes),
        "perform": str(learner.perform),
        "average_exemplar": bool(learner.average_exemplar),
        "restart_criterion": learner.restart_criterion,
        "random_state": int(rs) if isinstance(rs, int | np.integer) else None,
        "extractor": learner.extractor,
        "chunker": None if learner.chunker is None else dict(learner.chunker),
    }


def _concat_int(seqs: Sequence[Sequence[int]]) -> tuple[IntArray, IntArray]:
    offsets = np.zeros(len(seqs) + 1, dtype=np.int64)
    offsets[1:] = np.cumsum([len(s) for s in seqs])
    flat = np.fromiter((int(a) for s in seqs for a in s), dtype=np.int64, count=int(offsets[-1]))
    return flat, offsets


def _model_arrays(learner: KeyMotionLearner) -> dict[str, Any]:
    model = learner.model_
    params = model.params_
    docs = learner.documents_
    ex = learner.extraction_
    arrays: dict[str, Any] = {
        "A": params.A,
        "Q": params.Q,
        "Z": params.Z,
        "pi": params.pi,
        "loglik_history": np.asarray(model.loglik_history_, dtype=np.float64),
        "restart_logliks": np.asarray(model.restart_logliks_, dtype=np.float64),
    }
    arrays["doc_letters"], arrays["doc_offsets"] = _concat_int([d.letters for d in docs])
    arrays["doc_durations"], _ = _concat_int([d.durations.tolist() for d in docs])
    arrays["doc_starts"], _ = _concat_int([d.starts.tolist() for d in docs])
    grams = list(ex.wordlist)
    arrays["wl_letters"], arrays["wl_offsets"] = _concat_int(grams)
    arrays["wl_df1"] = np.array([ex.wordlist[g].df1 for g in grams], dtype=np.int64)
    arrays["wl_df2"] = np.array([ex.wordlist[g].df2 for g in grams], dtype=np.int64)
    arrays["wl_score"] = np.array([ex.wordlist[g].score for g in grams], dtype=np.float64)
    arrays["seg_lengths"], arrays["seg_offsets"] = _concat_int(
        [[len(s) for s in segs] for segs in ex.segmentations]
    )
    arrays["seg_totals"] = np.array(ex.totals, dtype=np.float64)
    kws = list(learner.keywords_)
    arrays["kw_letters"], arrays["kw_offsets"] = _concat_int(kws)
    # Every keyword the extractor found; with group_variants ``kws`` are their groups'
    # representatives.
    arrays["ex_letters"], arrays["ex_offsets"] = _concat_int(list(ex.keywords))
    motions = [learner.motions_[k] for k in kws]
    # What the robot performs: the keyword's letters, or with joined_motions its typical
    # reading; the durations are per motion letter.
    arrays["mo_letters"], arrays["mo_offsets"] = _concat_int([m.letters for m in motions])
    arrays["kw_durations"], _ = _concat_int([m.durations.tolist() for m in motions])
    p, D = params.order, params.n_channels
    arrays["kw_start"] = (
        np.stack([m.start for m in motions]) if motions else np.zeros((0, p, D))
    ).astype(np.float64)
    trajs = [m.trajectory for m in motions]
    arrays["kw_traj"] = (np.concatenate(trajs) if trajs else np.zeros((0, D))).astype(np.float64)
    arrays["kw_traj_offsets"] = np.concatenate(([0], np.cumsum([len(t) for t in trajs]))).astype(
        np.int64
    )
    arrays["kw_n_occurrences"] = np.array([m.n_occurrences for m in motions], dtype=np.int64)
    occ = [[(o.session, o.start, o.stop) for o in learner.occurrences_[k]] for k in kws]
    flat = [span for spans in occ for span in spans]
    arrays["occ_spans"] = np.array(flat, dtype=np.int64).reshape(len(flat), 3)
    arrays["occ_offsets"] = np.concatenate(([0], np.cumsum([len(o) for o in occ]))).astype(np.int64)
    if learner.perform == "exemplar":
        # The occurrence each keyword performs; (-1, -1, -1): its rollout (no occurrence
        # of two frames).
        arrays["kw_exemplar"] = np.array(
            [m.exemplar if m.exemplar is not None else (-1, -1, -1) for m in motions],
            dtype=np.int64,
        ).reshape(len(motions), 3)
    # The key motion (index into kws) every extracted keyword (group) belongs to; with
    # bouts, keywords whose movements are the same are one key motion.
    motion_of = {
        k: i for i, rep in enumerate(kws) if rep in learner.merged_ for k in learner.merged_[rep]
    }
    arrays["merged_into"] = np.array([motion_of[k] for k in learner.variants_], dtype=np.int64)
    if learner.merge_shapes:
        # With merge_shapes: the key motion before the shape merge (index into the groups)
        # every keyword group belongs to, for reading answers on their own.
        index = {k: i for i, k in enumerate(learner.variants_)}
        movement_of = {k: index[m] for m, groups in learner.movements_.items() for k in groups}
        arrays["movement_of"] = np.array(
            [movement_of[k] for k in learner.variants_], dtype=np.int64
        )
    if learner.verify_shape is not None:
        # Every key motion's spread (shape_spreads_), -1 where it has none (NaN).
        spreads = [learner.shape_spreads_.get(k, float("nan")) for k in kws]
        arrays["kw_shape_spread"] = np.array(
            [-1.0 if math.isnan(v) else v for v in spreads], dtype=np.float64
        )
    split_from = getattr(learner, "split_from_", {})
    misread = getattr(learner, "misread_", {})
    if split_from or misread:
        # With split_shapes: the key motion (index into kws) every key motion was split
        # off, -1 for none; and the key motions whose occurrences held another's
        # movements (misread_of) and that one (misread_by), which holds them.
        index = {k: i for i, k in enumerate(kws)}
        arrays["split_parent"] = np.array(
            [index[split_from[k]] if k in split_from else -1 for k in kws], dtype=np.int64
        )
        arrays["misread_of"] = np.array([index[k] for k in misread], dtype=np.int64)
        arrays["misread_by"] = np.array([index[k] for k in misread.values()], dtype=np.int64)
    if learner.align:  # templates of every extracted keyword (group), merged or not
        tpl = [learner.templates_.get(k, np.zeros((0, D))) for k in learner.variants_]
        arrays["tpl"] = np.concatenate(tpl).astype(np.float64)
        arrays["tpl_offsets"] = np.concatenate(([0], np.cumsum([len(t) for t in tpl]))).astype(
            np.int64
        )
    return arrays


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def save_learner(
    learner: KeyMotionLearner,
    directory: str | Path,
    *,
    channels: Sequence[str] | None = None,
    rate: float | None = None,
    units: str | None = None,
    sessions: Sequence[SessionInfo] | Sequence[str] | None = None,
    data: Sequence[FloatArray] | None = None,
    reader: Mapping[str, Any] | None = None,
) -> Path:
    """Save a fitted learner as a model folder (``model.json`` + ``model.npz``).

    Parameters
    ----------
    learner : fitted KeyMotionLearner
    directory : str or Path
        Created if needed; existing model files in it are replaced.
    channels : sequence of str, optional
        Channel names (default ``ch0, ch1, ...``).
    rate : float, optional
        Frames per second.
    units : str, optional
        Units of the channels, e.g. ``"mm"``.
    sessions : sequence of SessionInfo or of names, optional
        The training sessions (default ``session-0, ...``), one per document.
    data : sequence of ndarray, optional
        The training sessions' arrays; stored in ``training.npz`` so reports
        can be drawn later without the original files.
    reader : mapping, optional
        Options the files were read with (used again by ``keymotion recognize``).

    Returns
    -------
    Path
        The folder.
    """
    learner._check_fitted()
    out = Path(directory)
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"{out} exists and is not a folder; choose another --out.")
    out.mkdir(parents=True, exist_ok=True)
    D = learner.model_.n_features_in_
    n_docs = len(learner.documents_)
    names = tuple(channels) if channels is not None else tuple(f"ch{k}" for k in range(D))
    if len(names) != D:
        raise InvalidInputError(f"{len(names)} channel names for a model of {D} channels.")
    lengths = [
        int(d.starts[-1] + d.durations[-1]) if len(d) else learner.order for d in learner.documents_
    ]
    if sessions is None:
        sessions = [f"session-{i}" for i in range(n_docs)]
    if len(sessions) != n_docs:
        raise InvalidInputError(f"{len(sessions)} sessions for a model of {n_docs} documents.")
    infos = [
        s if isinstance(s, SessionInfo) else SessionInfo(str(s), n)
        for s, n in zip(sessions, lengths, strict=True)
    ]
    arrays = _model_arrays(learner)
    npz = out / MODEL_NPZ
    np.savez(npz, **arrays)
    floor = getattr(learner, "noise_floor_", None)  # None: no floor under the states
    meta: dict[str, Any] = {
        "format": MODEL_FORMAT,
        "version": MODEL_VERSION,
        "keymotion_version": __version__,
        "arrays": MODEL_NPZ,
        "sha256": _sha256(npz),
        "learner": _learner_settings(learner),
        "extractor": _plain(learner.extraction_.config),
        "fit": {
            "n_iter": int(learner.model_.n_iter_),
            "converged": bool(learner.model_.converged_),
            "restart": int(learner.model_.restart_),
            "restart_description_lengths": _floats_or_none(learner.restart_description_lengths_),
            "split_rest": int(learner.split_rest_),
            "join_gap": int(learner.join_gap_),
            "rest_curve": None
            if learner.rest_curve_ is None
            else [[int(n), float(v)] for n, v in learner.rest_curve_],
            "bout_rest": int(learner.bout_rest_),
            "rest_letters": [int(x) for x in learner.rest_letters_],
            "trim_floor": float(learner.trim_floor_),
            "noise_floor": None if floor is None else float(floor),
            "bout_rest_curve": None
            if learner.bout_rest_curve_ is None
            else [[int(n), float(v), int(c)] for n, v, c in learner.bout_rest_curve_],
            "session_groups": _session_groups(learner),
            "constants": method_constants(),
        },
        "n_channels": D,
        "channels": list(names),
        "rate": None if rate is None else float(rate),
        "units": units,
        "sessions": [s.as_dict() for s in infos],
        "reader": dict(reader or {}),
        "training": None,
    }
    train = out / TRAINING_NPZ
    if data is not None:
        arrs = [np.asarray(x, dtype=np.float64) for x in data]
        if len(arrs) != n_docs or any(a.ndim != 2 or a.shape[1] != D for a in arrs):
            raise InvalidInputError(
                f"data must be {n_docs} arrays of shape (T_i, {D}), one per training session."
            )
        offsets = np.concatenate(([0], np.cumsum([len(a) for a in arrs]))).astype(np.int64)
        np.savez(train, X=np.concatenate(arrs), offsets=offsets)
        meta["training"] = TRAINING_NPZ
        meta["training_sha256"] = _sha256(train)
    elif train.exists():
        train.unlink()
    write_json(out / MODEL_JSON, meta)
    return out


def _session_groups(learner: KeyMotionLearner) -> list[Any] | None:
    """With ``adapt_prior``: every training session's group, as JSON (other labels as text).

    A record of how the model was fitted; loading does not use it, because the
    groups' versions of the states are not saved (new data uses the shared ones).
    """
    groups = getattr(learner.model_, "session_groups_", None)
    if groups is None:
        return None
    # SARM.fit has made NumPy scalars plain; other labels (tuples, ...) are kept as text.
    return [g if isinstance(g, str | int | float) else str(g) for g in groups]


def load_learner(directory: str | Path) -> KeyMotionLearner:
    """The fitted learner of a model folder (see :func:`load_model`)."""
    return load_model(directory).learner


def load_model(directory: str | Path) -> SavedModel:
    """Read a model folder written by :func:`save_learner`.

    Raises
    ------
    ModelFileError
        The folder has no model, the model is from another format version,
        or a file was changed, truncated or forged.

    Warns
    -----
    ModelConstantsWarning
        The model was learned with other method constants than this keymotion's
        (``fit.constants``, :func:`keymotion.pipeline.method_constants`).
    """
    root = Path(directory)
    if root.is_file() and root.name in (MODEL_JSON, MODEL_NPZ):
        root = root.parent
    meta_path = root / MODEL_JSON
    if not root.is_dir():
        raise ModelFileError(f"{root}: no such model folder; create one with keymotion learn.")
    if not meta_path.is_file():
        raise ModelFileError(
            f"{root}: is not a keymotion model folder (no {MODEL_JSON}); create one with "
            "keymotion learn FILES --out DIR."
        )
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ModelFileError(
            f"{meta_path}: is not valid JSON ({exc}); the file is corrupted."
        ) from exc
    if not isinstance(meta, dict) or meta.get("format") != MODEL_FORMAT:
        got = meta.get("format") if isinstance(meta, dict) else type(meta).__name__
        raise ModelFileError(f"{meta_path}: is not a keymotion model (format {got!r}).")
    version = meta.get("version")
    if version != MODEL_VERSION:
        raise ModelFileError(
            f"{meta_path}: model format version {version!r} (written by keymotion "
            f"{meta.get('keymotion_version', '?')}); this keymotion {__version__} reads version "
            f"{MODEL_VERSION}. Use a matching keymotion or learn the model again."
        )
    try:
        return _build(root, meta)
    except ModelFileError:
        raise
    except (InvalidInputError, TypeError, ValueError, KeyError, IndexError) as exc:
        raise ModelFileError(f"{root}: the model files are inconsistent or forged: {exc}") from exc


_MODEL_KEYS = (
    "A",
    "Q",
    "Z",
    "pi",
    "loglik_history",
    "restart_logliks",
    "doc_letters",
    "doc_offsets",
    "doc_durations",
    "doc_starts",
    "wl_letters",
    "wl_offsets",
    "wl_df1",
    "wl_df2",
    "wl_score",
    "seg_lengths",
    "seg_offsets",
    "seg_totals",
    "kw_letters",
    "kw_offsets",
    "kw_durations",
    "kw_start",
    "kw_traj",
    "kw_traj_offsets",
    "kw_n_occurrences",
)


def _load_npz(
    path: Path, digest: object, keys: Sequence[str], optional: Sequence[str] = ()
) -> dict[str, np.ndarray]:
    if not path.is_file():
        raise ModelFileError(f"{path}: is missing; the model folder is incomplete.")
    if not isinstance(digest, str) or _sha256(path) != digest:
        raise ModelFileError(
            f"{path}: does not match the checksum in {MODEL_JSON}; the file was changed or "
            "corrupted. Learn the model again."
        )
    try:
        # Read the bytes first so no file is left open when numpy fails half-way.
        loaded = np.load(io.BytesIO(path.read_bytes()), allow_pickle=False)
        if not isinstance(loaded, np.lib.npyio.NpzFile):
            raise ModelFileError(f"{path}: is not an .npz archive; it is corrupted or forged.")
        with loaded as z:
            missing = [k for k in keys if k not in z.files]
            if missing:
                raise ModelFileError(f"{path}: lacks the array(s) {', '.join(missing)}.")
            return {k: z[k] for k in (*keys, *optional) if k in z.files}
    except ModelFileError:
        raise
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as exc:
        raise ModelFileError(
            f"{path}: cannot be read as plain numeric arrays ({exc}); it is corrupted or forged."
        ) from exc


def _occurrences(
    npz: Path,
    a: dict[str, np.ndarray],
    learner: KeyMotionLearner,
    extraction: Extraction | ChunkExtraction,
    documents: Sequence[Document],
    kws: Sequence[Letters],
) -> dict[Letters, list[Occurrence]]:
    """The keywords' training occurrences: recomputed from the documents, then trimmed as stored.

    Stored spans must be the recomputed ones, or lie inside them with ``trim``;
    aligned ones (``align``, ``bouts``) and those checked against the key
    motion's shape (``verify_shape``, which drops some) must overlap them.
    """
    by_group = training_occurrences(
        extraction, documents, [], None, learner.trim_window, False, learner.variants_
    )
    whole = {  # a key motion's: those of the keyword groups merged into it
        kw: sorted((o for g in groups for o in by_group[g]), key=lambda o: (o.session, o.start))
        if len(groups) > 1
        else by_group[kw]
        for kw, groups in learner.merged_.items()
    }
    for child, parent in getattr(learner, "split_from_", {}).items():
        whole[child] = whole[parent]  # split off the parent's occurrences
    for parent, target in getattr(learner, "misread_", {}).items():
        whole[target] = sorted([*whole[target], *whole[parent]], key=lambda o: (o.session, o.start))
    if not all(k in a for k in _OCCURRENCE_KEYS):
        if learner.trim is not None:
            raise ModelFileError(f"{npz}: lacks the trimmed occurrences (occ_spans).")
        return whole
    _check_array(npz, "occ_spans", a["occ_spans"], "i", 2)
    _check_array(npz, "occ_offsets", a["occ_offsets"], "i", 1)
    spans, offsets = a["occ_spans"], a["occ_offsets"]
    if (
        spans.ndim != 2
        or spans.shape[1] != 3
        or offsets.shape != (len(kws) + 1,)
        or offsets[0] != 0
        or offsets[-1] != len(spans)
        or np.any(np.diff(offsets) < 0)
    ):
        raise ModelFileError(f"{npz}: the stored occurrences do not match the keywords.")
    out: dict[Letters, list[Occurrence]] = {}
    ends = [int(d.starts[-1] + d.durations[-1]) if len(d.letters) else 0 for d in documents]
    for k, kw in enumerate(kws):
        rows = [tuple(r) for r in spans[offsets[k] : offsets[k + 1]].tolist()]
        trimmed, join = learner.trim is not None, learner.join_repeats
        # Aligned spans may reach past the letters; with verify_shape some are dropped.
        if learner.align or learner.bouts or learner.verify_shape is not None:
            if not _aligned_fit(rows, whole[kw], ends):
                raise ModelFileError(
                    f"{npz}: an occurrence of {list(kw)} lies outside its session or "
                    "away from the keyword's letters."
                )
        elif not _spans_fit(rows, whole[kw], trimmed, join, bool(learner.split_rest_)):
            raise ModelFileError(f"{npz}: an occurrence of {list(kw)} does not match its letters.")
        out[kw] = [Occurrence(d, start, stop, keyword=kw) for d, start, stop in rows]
    return out


def _check_constants(root: Path, saved: object) -> None:
    """Warn when ``fit.constants`` differ from this keymotion's (:func:`method_constants`).

    Files written before the constants were recorded have none, and load as they are;
    a constant added since is not in older files and is not checked.
    """
    if saved is None:
        return
    now = method_constants()
    if not isinstance(saved, dict) or not set(saved) <= set(now):
        raise ModelFileError(
            f"{root}: fit.constants in {MODEL_JSON} must be an object with keys among "
            f"{sorted(now)}, got {saved!r}; the file was edited."
        )
    for key, got in saved.items():  # a bool where a bool is, a number where a number is
        if isinstance(got, bool) is not isinstance(now[key], bool) or not isinstance(
            got, int | float
        ):
            raise ModelFileError(
                f"{root}: fit.constants.{key} in {MODEL_JSON} is {got!r}, not a "
                f"{type(now[key]).__name__}; the file was edited."
            )
    changed = {k: (got, now[k]) for k, got in saved.items() if got != now[k]}
    if changed:
        which = ", ".join(f"{k}={a!r} (now {b!r})" for k, (a, b) in changed.items())
        warnings.warn(
            f"{root}: this model was learned with {which}. Its keywords, occurrences and "
            "motions are loaded as they were learned; recognition with it uses this "
            "keymotion's values. Learn it again to have both agree.",
            ModelConstantsWarning,
            stacklevel=3,
        )


def _fitted_rest(root: Path, learner: KeyMotionLearner, fit: dict[str, Any]) -> None:
    """``split_rest_``, ``join_gap_`` and ``rest_curve_`` from the fit record (or the settings)."""
    auto = learner.split_rest == "auto"
    rest: Any = fit.get("split_rest")
    gap: Any = fit.get("join_gap")
    if rest is None and gap is None and not auto:  # written before split_rest_ was stored
        rest, gap = learner.split_rest, learner.join_gap
    counts = all(isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in (rest, gap))
    if not counts or (
        (gap != max(rest - 1, 0))
        if auto
        else ((rest, gap) != (learner.split_rest, learner.join_gap))
    ):
        raise ModelFileError(
            f"{root}: fit.split_rest and fit.join_gap in {MODEL_JSON} ({rest!r}, {gap!r}) do not "
            "fit the learner's settings; the file was edited."
        )
    arr = _fitted_curve(root, fit, "rest_curve", 2)
    if (arr is None) == learner._chooses_rest():  # a curve exactly when fit made one
        raise ModelFileError(f"{root}: fit.rest_curve in {MODEL_JSON} is invalid.")
    learner.split_rest_, learner.join_gap_, learner.rest_curve_ = int(rest), int(gap), arr
    _fitted_bout_rest(root, learner, fit)


def _fitted_bout_rest(root: Path, learner: KeyMotionLearner, fit: dict[str, Any]) -> None:
    """``bout_rest_`` and ``bout_rest_curve_`` from the fit record.

    A model saved before the bouts chose their own rest has neither; its bouts
    ended at ``split_rest_``.
    """
    has_bouts = bool(learner.bouts and learner.split_rest_ and learner.trim is not None)
    rest: Any = fit.get("bout_rest", learner.split_rest_ if has_bouts else 0)
    if (
        isinstance(rest, bool)
        or not isinstance(rest, int)
        or (rest < learner.split_rest_ if has_bouts else rest != 0)
    ):
        raise ModelFileError(
            f"{root}: fit.bout_rest in {MODEL_JSON} is {rest!r}; with the learner's settings it "
            f"must be {'an integer >= fit.split_rest' if has_bouts else '0 (no bouts)'}; the "
            "file was edited."
        )
    arr = _fitted_curve(root, fit, "bout_rest_curve", 3)
    if arr is not None and not has_bouts:
        raise ModelFileError(f"{root}: fit.bout_rest_curve in {MODEL_JSON} is invalid.")
    learner.bout_rest_, learner.bout_rest_curve_ = int(rest), arr


def _fitted_rest_letters(root: Path, fit: dict[str, Any], n_states: int) -> tuple[int, ...]:
    """``rest_letters_`` from the fit record (none in a file saved before they were recorded)."""
    letters = fit.get("rest_letters", [])
    if not (
        isinstance(letters, list)
        and all(isinstance(x, int) and not isinstance(x, bool) for x in letters)
        and letters == sorted(set(letters))
        and all(0 <= x < n_states for x in letters)
    ):
        raise ModelFileError(
            f"{root}: fit.rest_letters in {MODEL_JSON} is {letters!r}; it must list distinct "
            f"states 0..{n_states - 1} in increasing order; the file was edited."
        )
    return tuple(letters)


def _letters_if(
    fit: dict[str, Any], constant: str, letters: tuple[int, ...], before: bool
) -> tuple[int, ...]:
    """``letters`` where ``fit.constants[constant]`` says the model was learned with them.

    The variants are rebuilt as the model was learned, not as keymotion is now:
    ``rest_letters_alike`` (rest letters grouped the variants) and
    ``moving_keywords`` (keywords of rest letters alone left out). ``before``
    is what a file saved before the constant was recorded did.
    """
    constants = fit.get("constants") or {}
    return letters if constants.get(constant, before) else ()


def _fitted_trim_floor(root: Path, fit: dict[str, Any]) -> float:
    """``trim_floor_`` from the fit record (0, no floor, in a file saved before it was recorded)."""
    floor = fit.get("trim_floor", 0.0)
    if isinstance(floor, bool) or not isinstance(floor, int | float) or not 0.0 <= floor < math.inf:
        raise ModelFileError(
            f"{root}: fit.trim_floor in {MODEL_JSON} is {floor!r}; it must be a speed >= 0 (0: "
            "rest letters are trimmed like the others); the file was edited."
        )
    return float(floor)


def _fitted_noise_floor(root: Path, fit: dict[str, Any]) -> float | None:
    """``noise_floor_`` from the fit record (None, no floor, in a file saved before it was)."""
    floor = fit.get("noise_floor")
    if floor is None:
        return None
    if isinstance(floor, bool) or not isinstance(floor, int | float) or not 0.0 <= floor < math.inf:
        raise ModelFileError(
            f"{root}: fit.noise_floor in {MODEL_JSON} is {floor!r}; it must be None or a noise "
            "level >= 0 in the data's units; the file was edited."
        )
    return float(floor)


def _fitted_curve(root: Path, fit: dict[str, Any], key: str, columns: int) -> FloatArray | None:
    """``fit[key]``, a table of ``columns`` numbers per candidate, as an array (None: absent)."""
    curve = fit.get(key)
    if curve is None:
        return None
    bad = ModelFileError(f"{root}: fit.{key} in {MODEL_JSON} is invalid.")
    try:
        arr = np.asarray(curve, dtype=np.float64)
    except (TypeError, ValueError):
        raise bad from None
    arr = arr.reshape(0, columns) if arr.size == 0 else arr  # [] is no candidate
    if arr.ndim != 2 or arr.shape[1] != columns:
        raise bad
    return arr


def _merged(
    npz: Path,
    a: dict[str, np.ndarray],
    groups: Sequence[Letters],
    kws: Sequence[Letters],
    split_from: Mapping[Letters, Letters] | None = None,
) -> dict[Letters, tuple[Letters, ...]] | None:
    """Every key motion's keyword groups (``merged_``), or None where they do not fit ``kws``.

    ``merged_into[i]`` is the key motion (index into ``kws``) of ``groups[i]``;
    a key motion is its own group's, first. Files without it merge nothing. A
    key motion split off another (``split_from``) has no groups of its own.
    """
    split_from = split_from or {}
    own = [k for k, kw in enumerate(kws) if kw not in split_from]
    heads = [kws[k] for k in own]
    if not all(k in a for k in _MERGED_KEYS):
        return {kw: (kw,) for kw in groups} if tuple(groups) == tuple(heads) else None
    into = a["merged_into"].tolist()
    if len(into) != len(groups) or not all(0 <= k < len(kws) for k in into):
        return None
    members: dict[int, list[Letters]] = {}
    for group, k in zip(groups, into, strict=True):
        members.setdefault(k, []).append(group)
    if sorted(members) != own:
        return None
    out = {}
    for k in own:
        kw = kws[k]
        if kw not in members[k]:
            return None
        out[kw] = (kw, *(g for g in members[k] if g != kw))
    if [g for g in groups if g in out] != heads:  # key motions in the groups' order
        return None
    return out


def _movements(
    npz: Path,
    a: dict[str, np.ndarray],
    groups: Sequence[Letters],
    merged: Mapping[Letters, tuple[Letters, ...]],
) -> dict[Letters, tuple[Letters, ...]]:
    """The key motions before the shape merge (``movements_``), checked against ``merged``.

    ``movement_of[i]`` is the group (index into ``groups``) whose key motion
    ``groups[i]`` belonged to before ``merge_shapes``; a model saved without it
    (before 2026-12-24, or without ``merge_shapes``) has them as ``merged``.
    """
    if "movement_of" not in a:
        return dict(merged)
    of = a["movement_of"].tolist()
    bad = ModelFileError(
        f"{npz}: movement_of does not group the keyword groups within their key motions; "
        "the file was edited or written by an incompatible keymotion version."
    )
    if len(of) != len(groups) or not all(0 <= k < len(groups) and of[k] == k for k in of):
        raise bad
    head = {g: kw for kw, gs in merged.items() for g in gs}
    out: dict[Letters, tuple[Letters, ...]] = {}
    for group, k in zip(groups, of, strict=True):
        if head[group] != head[groups[k]]:
            raise bad
        out[groups[k]] = (*out.get(groups[k], ()), group)
    if any(kw not in out for kw in merged):
        raise bad
    return out


def _split_parents(
    npz: Path, a: dict[str, np.ndarray], kws: Sequence[Letters]
) -> dict[Letters, Letters]:
    """Every key motion split off another by its shapes (``split_from_``); empty without.

    ``split_parent[i]`` is the key motion (index into ``kws``) that ``kws[i]``
    was split off, -1 for none; a parent is not itself split off another.
    """
    if "split_parent" not in a:
        return {}
    _check_array(npz, "split_parent", a["split_parent"], "i", 1)
    parent = a["split_parent"].tolist()
    if len(parent) != len(kws) or not all(
        k == -1 or (0 <= k < len(kws) and parent[k] == -1) for k in parent
    ):
        raise ModelFileError(
            f"{npz}: split_parent does not name a key motion for every keyword; the file "
            "was edited or written by an incompatible keymotion version."
        )
    return {kws[i]: kws[k] for i, k in enumerate(parent) if k >= 0}


def _misread(
    npz: Path,
    a: dict[str, np.ndarray],
    kws: Sequence[Letters],
    split_from: Mapping[Letters, Letters],
) -> dict[Letters, Letters]:
    """Every key motion whose occurrences held another's movements, and that one (``misread_``).

    ``misread_of[i]`` misread the movements of ``misread_by[i]`` (indices into
    ``kws``): neither split off another, each key motion misreads at most one
    and is not itself misread. Empty without.
    """
    keys = ("misread_of", "misread_by")
    if not any(k in a for k in keys):
        return {}
    bad = ModelFileError(
        f"{npz}: misread_of and misread_by do not pair key motions; the file was edited or "
        "written by an incompatible keymotion version."
    )
    if not all(k in a for k in keys):
        raise bad
    for key in keys:
        _check_array(npz, key, a[key], "i", 1)
    of, by = a["misread_of"].tolist(), a["misread_by"].tolist()
    heads = {k for k, kw in enumerate(kws) if kw not in split_from}
    if (
        len(of) != len(by)
        or len(set(of)) != len(of)
        or not all(k in heads for k in (*of, *by))
        or set(of) & set(by)
        or any(i == j for i, j in zip(of, by, strict=True))
    ):
        raise bad
    return {kws[i]: kws[j] for i, j in zip(of, by, strict=True)}


def _shape_spreads(
    npz: Path, a: dict[str, np.ndarray], learner: KeyMotionLearner, kws: Sequence[Letters]
) -> dict[Letters, float]:
    """Every key motion's spread (``verify_shape``), NaN where it has none; empty without."""
    if learner.verify_shape is None:
        return {}
    if "kw_shape_spread" not in a:
        raise ModelFileError(
            f"{npz}: verify_shape is on but the key motions' spreads (kw_shape_spread) are missing."
        )
    spreads = a["kw_shape_spread"]  # dtype, shape and finiteness checked with the others
    if spreads.shape != (len(kws),) or np.any((spreads < 0) & (spreads != -1.0)):
        raise ModelFileError(f"{npz}: the stored spreads do not match the keywords.")
    return {
        kw: float("nan") if v == -1.0 else float(v)
        for kw, v in zip(kws, spreads.tolist(), strict=True)
    }


def _templates(
    npz: Path, a: dict[str, np.ndarray], learner: KeyMotionLearner, kws: Sequence[Letters], D: int
) -> dict[Letters, FloatArray]:
    """The templates (``align=True``), one run of frames or none per keyword group of ``kws``.

    ``kws`` are the extracted keyword groups (``variants_``), before ``bouts``
    merges them into key motions: recognition aligns with the group's own.
    """
    if not learner.align:
        return {}
    if not all(k in a for k in _TEMPLATE_KEYS):
        raise ModelFileError(f"{npz}: align is on but the templates (tpl) are missing.")
    tpl, offsets = a["tpl"], a["tpl_offsets"]  # dtype and shape checked with the others
    if (
        tpl.shape[1:] != (D,)
        or offsets.shape != (len(kws) + 1,)
        or offsets[0] != 0
        or offsets[-1] != len(tpl)
        or np.any(np.diff(offsets) < 0)
    ):
        raise ModelFileError(f"{npz}: the stored templates do not match the keywords.")
    return {
        kw: tpl[offsets[k] : offsets[k + 1]].copy()
        for k, kw in enumerate(kws)
        if offsets[k + 1] > offsets[k]
    }


def _exemplars(
    npz: Path, a: dict[str, np.ndarray], learner: KeyMotionLearner, n_kw: int
) -> list[tuple[int, int, int] | None]:
    """The occurrence each key motion performs (``perform="exemplar"``), None for a rollout."""
    if learner.perform not in PERFORM:
        raise ModelFileError(f"{npz}: perform={learner.perform!r} is not one of {PERFORM}.")
    if learner.perform == "rollout":
        return [None] * n_kw
    if not all(k in a for k in _EXEMPLAR_KEYS):
        raise ModelFileError(f"{npz}: perform is 'exemplar' but kw_exemplar is missing.")
    rows = a["kw_exemplar"]
    if rows.shape != (n_kw, 3):
        raise ModelFileError(f"{npz}: kw_exemplar has shape {rows.shape}, not ({n_kw}, 3).")
    out: list[tuple[int, int, int] | None] = []
    for d, start, stop in rows.tolist():
        if (d, start, stop) == (-1, -1, -1):
            out.append(None)
        elif d < 0 or not 0 <= start < stop:
            raise ModelFileError(f"{npz}: kw_exemplar holds {[d, start, stop]}, not a span.")
        else:
            out.append((d, start, stop))
    return out


def _aligned_fit(
    rows: Sequence[tuple[int, int, int]], whole: Sequence[Occurrence], ends: Sequence[int]
) -> bool:
    """Whether aligned spans are time-ordered, inside their sessions and on the letters' spans.

    An aligned span (``align=True``) may reach past the letters, but it always
    overlaps a span of the keyword's letters.
    """
    if rows != sorted(rows):
        return False
    return all(
        0 <= d < len(ends)
        and 0 <= a < b <= ends[d]
        and any(o.session == d and min(b, o.stop) > max(a, o.start) for o in whole)
        for d, a, b in rows
    )


def _spans_fit(
    rows: Sequence[tuple[int, int, int]],
    whole: Sequence[Occurrence],
    trim: bool,
    join: bool,
    split: bool = False,
) -> bool:
    """Whether stored spans fit the letters' spans: equal, trimmed inside, or joined runs.

    With ``split`` a letters' span may hold several stored spans (cut at rests).
    """
    if not trim:
        return rows == [(o.session, o.start, o.stop) for o in whole]
    if split:
        return _pieces_fit(rows, whole, join)
    if not join:
        return len(rows) == len(whole) and all(
            d == o.session and o.start <= a < b <= o.stop
            for (d, a, b), o in zip(rows, whole, strict=True)
        )
    i = 0  # each row: a run whole[i..j] of one session, trimmed at both ends
    for d, a, b in rows:
        if i >= len(whole) or whole[i].session != d or not whole[i].start <= a < whole[i].stop:
            return False
        j = i
        while j + 1 < len(whole) and whole[j + 1].session == d and whole[j + 1].start < b:
            j += 1
        if not (a < b <= whole[j].stop):
            return False
        i = j + 1
    return i == len(whole)


def _pieces_fit(
    rows: Sequence[tuple[int, int, int]], whole: Sequence[Occurrence], join: bool
) -> bool:
    """Whether rows, in time order, lie in the letters' spans and touch every one of them.

    A row lies in one span, or (``join``) in a run of one session's spans from
    the one it starts in; a span may hold several rows.
    """
    covered = np.zeros(len(whole), dtype=bool)
    i, last = 0, (-1, -1)
    for d, a, b in rows:
        if (d, a) < last or not a < b:
            return False
        last = (d, b)
        while i < len(whole) and covered[i] and (whole[i].session, whole[i].stop) <= (d, a):
            i += 1
        if i >= len(whole) or whole[i].session != d or not whole[i].start <= a < whole[i].stop:
            return False
        j = i
        while join and j + 1 < len(whole) and whole[j + 1].session == d and whole[j + 1].start < b:
            j += 1
        if b > whole[j].stop:
            return False
        covered[i : j + 1] = True
        i = j
    return bool(covered.all())


def _check_array(path: Path, name: str, arr: np.ndarray, kind: str, ndim: int) -> None:
    if arr.dtype.kind not in kind or arr.ndim != ndim:
        raise ModelFileError(
            f"{path}: array {name!r} has dtype {arr.dtype} and shape {arr.shape}; expected a "
            f"{ndim}-D {'integer' if kind == 'i' else 'float'} array."
        )
    if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        raise ModelFileError(f"{path}: array {name!r} holds NaN or inf.")


# Written since keymotion 0.2 (trimmed occurrences); a model without them gets
# its occurrences recomputed from the documents, as before.
_OCCURRENCE_KEYS = ("occ_spans", "occ_offsets")
_EXTRACTED_KEYS = ("ex_letters", "ex_offsets")
_MOTION_KEYS = ("mo_letters", "mo_offsets")
# With align=True: every keyword's template (tpl_offsets[k] == tpl_offsets[k + 1]: none).
_TEMPLATE_KEYS = ("tpl", "tpl_offsets")
# With perform="exemplar": the occurrence every keyword performs, (-1, -1, -1) for none.
_EXEMPLAR_KEYS = ("kw_exemplar",)
# Since bouts merge keywords (2026-12-23): the key motion every keyword group belongs to.
_MERGED_KEYS = ("merged_into",)
# With merge_shapes (since 2026-12-24): the key motion before the shape merge of every group.
_MOVEMENT_KEYS = ("movement_of",)
# With verify_shape (since 2026-12-24): every key motion's spread, -1 for none.
_SPREAD_KEYS = ("kw_shape_spread",)
# With split_shapes (since 2026-12-24): the key motion every one was split off, and the
# key motions whose occurrences held another's movements, with that one.
_SPLIT_KEYS = ("split_parent", "misread_of", "misread_by")

_KINDS = {
    "occ_spans": ("i", 2),
    "kw_exemplar": ("i", 2),
    "A": ("f", 3),
    "Q": ("f", 3),
    "Z": ("f", 2),
    "pi": ("f", 1),
    "loglik_history": ("f", 1),
    "restart_logliks": ("f", 1),
    "wl_score": ("f", 1),
    "seg_totals": ("f", 1),
    "kw_start": ("f", 3),
    "kw_traj": ("f", 2),
    "tpl": ("f", 2),
    "kw_shape_spread": ("f", 1),
}


def _split(flat: np.ndarray, offsets: np.ndarray, name: str) -> list[list[int]]:
    if (
        offsets.size < 1
        or offsets[0] != 0
        or offsets[-1] != flat.size
        or np.any(np.diff(offsets) < 0)
    ):
        raise ModelFileError(f"{name} offsets do not fit the data ({offsets.size} offsets).")
    lst = flat.tolist()
    return [lst[a:b] for a, b in zip(offsets[:-1].tolist(), offsets[1:].tolist(), strict=True)]


#: SARM settings that :meth:`SARM.from_params` takes from the saved parameters themselves.
_FROM_PARAMS = ("n_states", "order", "constant")


def _build(root: Path, meta: dict[str, Any]) -> SavedModel:
    npz = root / str(meta.get("arrays", MODEL_NPZ))
    a = _load_npz(
        npz,
        meta.get("sha256"),
        _MODEL_KEYS,
        optional=(
            *_OCCURRENCE_KEYS,
            *_EXTRACTED_KEYS,
            *_MOTION_KEYS,
            *_TEMPLATE_KEYS,
            *_EXEMPLAR_KEYS,
            *_MERGED_KEYS,
            *_MOVEMENT_KEYS,
            *_SPREAD_KEYS,
            *_SPLIT_KEYS,
        ),
    )
    optional = (
        *_EXTRACTED_KEYS, *_MOTION_KEYS, *_TEMPLATE_KEYS, *_EXEMPLAR_KEYS, *_MERGED_KEYS,
        *_MOVEMENT_KEYS, *_SPREAD_KEYS,
    )  # fmt: skip
    for key in (*_MODEL_KEYS, *(k for k in optional if k in a)):
        kind, ndim = _KINDS.get(key, ("i", 1))
        _check_array(npz, key, a[key], kind, ndim)
    settings = dict(meta["learner"])
    mdl = settings.get("extractor", "umemura") == "mdl"
    try:
        extractor: ExtractorConfig | ChunkerConfig = (
            ChunkerConfig(**meta["extractor"]) if mdl else ExtractorConfig(**meta["extractor"])
        )
    except (TypeError, InvalidInputError) as exc:
        raise ModelFileError(f"{root}: invalid extractor settings in {MODEL_JSON}: {exc}") from None
    params = SarmParams(
        A=a["A"],
        Q=a["Q"],
        Z=a["Z"],
        pi=a["pi"],
        order=int(settings["order"]),
        constant=settings["constant"],
    )
    if settings.get("n_states") != params.n_states or settings.get("decode") not in (
        "map",
        "viterbi",
    ):
        raise ModelFileError(
            f"{root}: the settings in {MODEL_JSON} do not fit the arrays in {npz.name}."
        )
    learner = KeyMotionLearner(**settings)
    learner.noise_floor_ = _fitted_noise_floor(root, meta.get("fit", {}))
    # The learner's own SARM settings (KeyMotionLearner.sarm), less what the arrays fix.
    hyper = {k: v for k, v in vars(learner.sarm).items() if k not in _FROM_PARAMS}
    model = SARM.from_params(params, **hyper)
    model._check_hyperparameters()
    model.loglik_history_ = a["loglik_history"]
    model.restart_logliks_ = a["restart_logliks"]
    fit = meta.get("fit", {})
    model.n_iter_ = int(fit.get("n_iter", len(a["loglik_history"]) - 1))
    model.converged_ = bool(fit.get("converged", False))
    logliks = a["restart_logliks"]
    restart = fit.get("restart", int(np.argmax(logliks)) if logliks.size else 0)
    if (
        isinstance(restart, bool)
        or not isinstance(restart, int)
        or not 0 <= restart < max(1, logliks.size)
    ):
        raise ModelFileError(f"{root}: fit.restart = {restart!r} in {MODEL_JSON} is no restart.")
    model.restart_ = restart
    _check_constants(root, fit.get("constants"))

    letters = _split(a["doc_letters"], a["doc_offsets"], "document")
    durations = _split(a["doc_durations"], a["doc_offsets"], "document")
    starts = _split(a["doc_starts"], a["doc_offsets"], "document")
    documents = [
        Document(tuple(lt), np.asarray(du, np.int64), np.asarray(st, np.int64))
        for lt, du, st in zip(letters, durations, starts, strict=True)
    ]
    if any(x < 0 or x >= params.n_states for d in documents for x in d.letters):
        raise ModelFileError(f"{npz}: a document holds a letter that is not a model state.")
    grams = _split(a["wl_letters"], a["wl_offsets"], "word list")
    if not (len(grams) == a["wl_df1"].size == a["wl_df2"].size == a["wl_score"].size):
        raise ModelFileError(f"{npz}: word list arrays have different lengths.")
    entries = {
        tuple(g): WordEntry(int(d1), int(d2), float(sc))
        for g, d1, d2, sc in zip(grams, a["wl_df1"], a["wl_df2"], a["wl_score"], strict=True)
    }
    wordlist = WordList(entries, len(documents))
    seg_lengths = _split(a["seg_lengths"], a["seg_offsets"], "segmentation")
    if len(seg_lengths) != len(documents) or a["seg_totals"].size != len(documents):
        raise ModelFileError(f"{npz}: {len(seg_lengths)} segmentations for {len(documents)} docs.")
    segmentations: list[list[Letters]] = []
    for doc, lens in zip(documents, seg_lengths, strict=True):
        if any(n < 1 for n in lens) or sum(lens) != len(doc):
            raise ModelFileError(f"{npz}: a segmentation does not tile its document.")
        cut = np.concatenate(([0], np.cumsum(lens))).tolist()
        segmentations.append([doc.letters[i:j] for i, j in zip(cut[:-1], cut[1:], strict=True)])
    kws = [tuple(k) for k in _split(a["kw_letters"], a["kw_offsets"], "keyword")]
    extracted = (  # files before group_variants store only the keywords
        [tuple(k) for k in _split(a["ex_letters"], a["ex_offsets"], "extracted keyword")]
        if all(k in a for k in _EXTRACTED_KEYS)
        else kws
    )
    # Files before joined_motions store no motion letters: every motion spells its keyword.
    stored = all(k in a for k in _MOTION_KEYS)
    flat, offsets = (
        (a["mo_letters"], a["mo_offsets"]) if stored else (a["kw_letters"], a["kw_offsets"])
    )
    motion_letters = [tuple(m) for m in _split(flat, offsets, "motion letters")]
    if len(motion_letters) != len(kws):
        raise ModelFileError(f"{npz}: {len(motion_letters)} motions for {len(kws)} keywords.")
    if any(not 0 <= x < params.n_states for m in motion_letters for x in m):
        raise ModelFileError(f"{npz}: a key motion holds a letter that is not a model state.")
    kw_durs = _split(a["kw_durations"], offsets, "key motion durations")
    trajs = a["kw_traj"]
    traj_off = a["kw_traj_offsets"]
    n_kw = len(kws)
    p, D = params.order, params.n_channels
    if (
        a["kw_start"].shape != (n_kw, p, D)
        or traj_off.shape != (n_kw + 1,)
        or a["kw_n_occurrences"].shape != (n_kw,)
        or trajs.shape[1:] != (D,)
        or traj_off[0] != 0
        or traj_off[-1] != trajs.shape[0]
    ):
        raise ModelFileError(f"{npz}: key motion arrays do not fit {n_kw} keywords.")
    exemplars = _exemplars(npz, a, learner, n_kw)
    extraction: Extraction | ChunkExtraction
    if isinstance(extractor, ChunkerConfig):
        # The MDL search is deterministic: run it again on the stored documents (well
        # under a second for typical corpora) instead of storing its private code model,
        # and check that it reproduces the stored result.
        extraction = extract_keywords_mdl(documents, config=extractor)
        if extraction.keywords != tuple(extracted) or set(extraction.wordlist) != set(entries):
            raise ModelFileError(
                f"{npz}: the MDL chunker does not reproduce the stored keywords from the stored "
                "documents; the file was edited or written by an incompatible keymotion version."
            )
    else:
        extraction = Extraction(
            config=extractor,
            wordlist=wordlist,
            segmentations=segmentations,
            totals=tuple(float(t) for t in a["seg_totals"]),
            keywords=tuple(extracted),
        )
    learner.rest_letters_ = _fitted_rest_letters(root, fit, params.n_states)
    learner.trim_floor_ = _fitted_trim_floor(root, fit)
    variants = keyword_variants(
        extraction,
        learner.group_variants,
        # before rest_letters_alike was recorded, rest letters were stored only where
        # they grouped the variants; before moving_keywords, every keyword was kept
        _letters_if(fit, "rest_letters_alike", learner.rest_letters_, bool(learner.rest_letters_)),
        _letters_if(fit, "moving_keywords", learner.rest_letters_, False),
    )
    split_from = _split_parents(npz, a, kws)
    merged = _merged(npz, a, list(variants), kws, split_from)
    if merged is None or not all(k in entries for k in extracted):
        raise ModelFileError(
            f"{npz}: the stored keywords are not the extracted keywords"
            f"{' grouped by their spellings' if learner.group_variants else ''}"
            f"{' and movements' if learner.bouts else ''}; the file was "
            "edited or written by an incompatible keymotion version."
        )
    if not learner.bouts and any(len(m) > 1 for m in merged.values()):
        raise ModelFileError(f"{npz}: keywords are merged into one key motion, but bouts is off.")
    motions = {}
    for k, kw in enumerate(kws):
        own = split_from.get(kw, kw)  # a key motion split off another spells that one
        if own not in wordlist:
            raise ModelFileError(f"{npz}: keyword {list(kw)} is not in the word list.")
        traj = trajs[traj_off[k] : traj_off[k + 1]]
        span = exemplars[k]
        if len(traj) != (p + sum(kw_durs[k]) if span is None else span[2] - span[1]):
            raise ModelFileError(f"{npz}: the motion of {list(kw)} has the wrong length.")
        if not learner.joined_motions and motion_letters[k] != own:
            raise ModelFileError(
                f"{npz}: the motion of {list(kw)} spells {list(motion_letters[k])}, but "
                "joined_motions is off; the file was edited."
            )
        motions[kw] = KeyMotion(
            letters=motion_letters[k],
            durations=np.asarray(kw_durs[k], dtype=np.int64),
            start=a["kw_start"][k],
            trajectory=traj,
            n_occurrences=int(a["kw_n_occurrences"][k]),
            source="rollout" if span is None else "exemplar",
            exemplar=span,
        )
    learner.model_ = model
    learner.documents_ = documents
    learner.extraction_ = extraction
    lengths = fit.get("restart_description_lengths")
    if lengths is not None and (
        not isinstance(lengths, list)
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in lengths)
    ):
        raise ModelFileError(
            f"{root}: fit.restart_description_lengths in {MODEL_JSON} is not a list of numbers."
        )
    learner.restart_description_lengths_ = None if lengths is None else np.asarray(lengths, float)
    _fitted_rest(root, learner, fit)
    learner.keywords_ = tuple(kws)
    learner.variants_ = variants
    learner.merged_ = merged
    learner.movements_ = _movements(npz, a, list(variants), merged)
    learner.motions_ = motions
    learner.split_from_ = split_from
    learner.misread_ = _misread(npz, a, kws, split_from)
    learner.shape_spreads_ = _shape_spreads(npz, a, learner, kws)
    learner.templates_ = _templates(npz, a, learner, list(variants), D)
    learner.occurrences_ = _occurrences(npz, a, learner, extraction, documents, kws)
    for kw, motion in motions.items():  # with merge_shapes, inside one of them
        if motion.exemplar is not None and not any(
            o.holds(motion.exemplar) for o in learner.occurrences_[kw]
        ):
            raise ModelFileError(
                f"{npz}: the motion of {list(kw)} performs frames {list(motion.exemplar)}, "
                "which are not in one of its occurrences; the file was edited."
            )
    channels = tuple(str(c) for c in meta["channels"])
    if len(channels) != D:
        raise ModelFileError(f"{root}: {len(channels)} channel names for {D} channels.")
    rate = meta.get("rate")
    if rate is not None and not (
        isinstance(rate, int | float) and math.isfinite(rate) and rate > 0
    ):
        raise ModelFileError(f"{root}: invalid rate {rate!r}.")
    sessions = tuple(
        SessionInfo(
            name=str(s["name"]),
            n_frames=int(s["n_frames"]),
            first_row=int(s.get("first_row", 0)),
            n_rows=int(s.get("n_rows", -1)),
            missing=dict(s.get("missing") or {}),
        )
        for s in meta["sessions"]
    )
    if len(sessions) != len(documents):
        raise ModelFileError(f"{root}: {len(sessions)} sessions for {len(documents)} documents.")
    return SavedModel(
        learner=learner,
        channels=channels,
        rate=None if rate is None else float(rate),
        units=meta.get("units"),
        sessions=sessions,
        reader=dict(meta.get("reader") or {}),
        metadata=meta,
        path=root,
    )


# --------------------------------------------------------------------------- tables


def read_table(path: str | Path, what: str, suffixes: tuple[str, ...]) -> Any:
    """The contents of a TOML, YAML or JSON file (whichever of ``suffixes`` it ends in).

    ``what`` names the file in errors ("config file", "vocabulary file"); YAML
    needs PyYAML. A missing file, another suffix or a file that does not parse
    is an :class:`~keymotion.errors.InvalidInputError` naming the path.
    """
    path = Path(path)
    if not path.is_file():
        raise InvalidInputError(f"{path}: no such {what}.")
    suffix = path.suffix.lower()
    if suffix not in suffixes:
        raise InvalidInputError(
            f"{path}: {what}s must end in {', '.join(suffixes[:-1])} or {suffixes[-1]}, not "
            f"{suffix or '(none)'}."
        )
    text = path.read_text(encoding="utf-8")
    if suffix == ".toml":
        try:
            return tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise InvalidInputError(f"{path}: is not valid TOML ({exc}).") from exc
    if suffix == ".json":
        try:
            return json.loads(text)
        except json.JSONDecodeError as exc:
            raise InvalidInputError(f"{path}: is not valid JSON ({exc}).") from exc
    try:
        import yaml
    except ImportError as exc:
        raise InvalidInputError(
            f"{path}: reading YAML needs PyYAML (pip install pyyaml); or use TOML."
        ) from exc
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise InvalidInputError(f"{path}: is not valid YAML ({exc}).") from exc
    return {} if raw is None else raw


#: The suffixes of a vocabulary file (``keymotion demo --vocabulary FILE``).
VOCABULARY_FILES = (".toml", ".json", ".yaml", ".yml")


def read_person(path: str | Path, **settings: Any) -> SimulatedTutor:
    """The simulated person of a vocabulary file (:func:`keymotion.tutor.person_from_mapping`).

    ``settings`` (``SimulatedTutor``'s, e.g. ``noise_mm=3``) override the
    file's ``person`` table.
    """
    from .tutor import person_from_mapping

    mapping = read_table(path, "vocabulary file", VOCABULARY_FILES)
    if settings and isinstance(mapping, Mapping):
        given = mapping.get("person", {})
        if isinstance(given, Mapping):  # otherwise person_from_mapping says what is wrong
            mapping = {**mapping, "person": {**given, **settings}}
    return person_from_mapping(mapping, str(path))
