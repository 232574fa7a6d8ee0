"""Benchmark harness: methods x datasets x seeds -> metrics, wall time, Markdown and JSON.

Two tasks, each with its own protocol and metrics (:mod:`keymotion.evaluation`):

* **segment** -- a method gets the sessions and a number of states and labels
  every frame. Scored by normalised Hamming distance (BP-AR-HMM protocol),
  ARI, NMI, boundary F1 within a tolerance and over-segmentation. Datasets:
  ``mocap6``, ``cmu86`` (per trial) and the simulated tutor.
* **motif** -- a method finds sets of repeated motions. Scored by motif-set
  F1 (TSMD protocol, ``tau = 0.5``, Hungarian occurrence matching), the
  share of keywords inside other keywords and, on the tutor, the DTW
  distance of a keyword's generated motion to the true repetitions. Datasets:
  ``physio`` (per recording) and the simulated tutor.

What every method is told is in its ``info`` and printed with the tables:
the segmentation baselines get exactly keymotion's ``n_states`` (the true
number of behaviours on real data); the change-point row marked *oracle* also
gets the true number of change points; the matrix-profile motif baseline gets
TSMD's oracle parameters (number of motifs, mean length, largest count),
which keymotion does not.

:func:`run_benchmarks` does the work; :func:`to_markdown` / :func:`to_json`
render it; :func:`evaluate` is the ``keymotion evaluate`` command.
"""

from __future__ import annotations

import json
import math
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import date
from pathlib import Path
from typing import Any, Literal

import numba
import numpy as np
import typer

from . import __version__
from ._types import FloatArray, IntArray
from .baselines import (
    MissingDependencyError,
    discover_motifs,
    segment_ar_hmm,
    segment_change_points,
    segment_gaussian_hmm,
    segment_kmeans,
)
from .errors import InvalidInputError, KeymotionError
from .evaluation import (
    Span,
    boundaries,
    boundary_scores,
    dtw_distance,
    frame_scores,
    motif_set_score,
    reproduction_distance,
    substring_share,
)
from .hdp import StickyHDPARHMM
from .movement import POSITION_TRIM
from .pipeline import METHODS as LEARNER_METHODS
from .pipeline import KeyMotionLearner
from .realdata import LabelledDataset, load_cmu86, load_mocap6, load_physio_pted
from .sarm import SARM
from .tutor import SimulatedTutor

__all__ = [
    "BENCHMARKS",
    "METHODS",
    "Benchmark",
    "BenchmarkResult",
    "Method",
    "MotifOutput",
    "MotifUnit",
    "Row",
    "SegmentUnit",
    "evaluate",
    "run_benchmarks",
    "to_json",
    "to_markdown",
    "tutor_dataset",
]

Task = Literal["segment", "motif"]

#: Paper settings of the learner (SPEC §1): 10 states, 5 EM iterations, sticky Z.
PAPER_STATES = 10
HDP_STATES = 20
HDP_SWEEPS = 300
PAPER_ITERATIONS = 5
#: The reference AR-HMM of issue 5 ran 60 EM iterations.
LONG_ITERATIONS = 60
#: Repetitions a generated motion is compared with by DTW (per class, per seed).
MAX_DTW_REPS = 20
#: keymotion's shortest state (seconds), as its rows' labels state it.
_MIN_STATE_S = LEARNER_METHODS["keymotion"]["min_state"]
#: Frames' worth of the shared state that every recording's own version starts from in
#: the ``*-adapted`` rows (``adapt_prior``; docs/demo.md, "Each recording's own version").
ADAPT_PRIOR = 20.0
#: EM restarts of the ``keymotion-learned-person`` row, kept by likelihood: with each
#: person's own version the likelihood tells the restarts apart (docs/demo.md, "Which
#: restart, with each person's own version").
PERSON_RESTARTS = 10
#: Starting inverse temperature of the ``*-annealed`` rows (``SARM(anneal=...)``,
#: deterministic annealing EM; docs/demo.md, "Annealing").
ANNEAL = 0.1


# --------------------------------------------------------------------------- units of work


@dataclass(frozen=True, eq=False)
class SegmentUnit:
    """Sessions fitted and scored together in the segmentation task.

    Attributes
    ----------
    name : str
    sessions : list of ndarray, each (T_i, D)
    labels : list of ndarray of int, each (T_i,)
        True label per frame (any integers; ``-1`` is a label like the others).
    n_states : int
        What every method is told.
    n_change_points : list of int
        True change points per session (only the oracle change-point row uses them).
    rate : float
        Frames per second.
    people : list or None
        Who performed each session, where the data set says (mocap6: the CMU
        subject); None for one person. Only the ``*-person`` rows use it.
    """

    name: str
    sessions: list[FloatArray]
    labels: list[IntArray]
    n_states: int
    n_change_points: list[int]
    rate: float = 25.0
    people: list[Any] | None = None


@dataclass(frozen=True, eq=False)
class MotifUnit:
    """Sessions a motif method sees together; ``series`` are scored one at a time.

    Attributes
    ----------
    name : str
    sessions : list of ndarray, each (T_i, D)
    spans : dict class -> list of (session, start, stop)
        True repetitions, session indices into ``sessions``.
    series : list of list of int
        Groups of sessions scored (and, for baselines, searched) together:
        one per recording for physio-pted, all sessions for the tutor.
    document_frames : int or None
        keymotion cuts sessions into documents of about this many frames
        (the paper's 20 s sessions); None keeps the sessions.
    dtw : bool
        Score the generated motions by DTW (positions in mm only).
    rate : float
        Frames per second (every motif benchmark here is at 25 Hz).
    """

    name: str
    sessions: list[FloatArray]
    spans: dict[str, list[Span]]
    series: list[list[int]]
    document_frames: int | None = None
    dtw: bool = False
    rate: float = 25.0


@dataclass
class MotifOutput:
    """What a motif method found: spans per motif, and optionally motions and keywords."""

    spans: dict[Any, list[Span]]
    motions: dict[Any, FloatArray] = field(default_factory=dict)
    keywords: list[tuple[int, ...]] | None = None


@dataclass(frozen=True)
class Method:
    """One row of the tables.

    Attributes
    ----------
    key : str
        Short name used on the command line.
    label : str
        Row label.
    task : {"segment", "motif"}
    info : str
        What the method is told, in words.
    run : callable
        ``run(unit, seed) -> list of state arrays`` (segment) or ``MotifOutput``.
    deterministic : bool
        Same output for every seed on the same data (then run once per dataset).
    paper : bool
        The keymotion row with the paper's settings (the one compared against).
    """

    key: str
    label: str
    task: Task
    info: str
    run: Callable[[Any, int], Any]
    deterministic: bool = False
    paper: bool = False

    @property
    def ours(self) -> bool:
        """A keymotion row (not a baseline)."""
        return self.key.startswith("keymotion")


@dataclass(frozen=True)
class Benchmark:
    """A dataset under one task's protocol.

    Attributes
    ----------
    key, title : str
    task : {"segment", "motif"}
    protocol : str
        How it is run and scored, in words (printed above the table).
    make_units : callable
        ``make_units(seed) -> list of units``; real data ignores the seed.
    seed_dependent : bool
        Whether the data itself changes with the seed (simulated tutor).
    tolerance : int
        Boundary tolerance in frames (segment task).
    """

    key: str
    title: str
    task: Task
    protocol: str
    make_units: Callable[[int], list[Any]]
    seed_dependent: bool = False
    tolerance: int = 0


# --------------------------------------------------------------------------- keymotion adapters


def _fit_sarm(sessions: list[FloatArray], n_states: int, n_iter: int, seed: int) -> SARM:
    """Fit the paper's SARM (fixed sticky Z, one random start)."""
    return SARM(n_states=n_states, n_iter=n_iter, random_state=seed).fit(sessions)


def _keymotion_method_segment(
    unit: SegmentUnit, seed: int, people: Sequence[Any] | None = None, **overrides: Any
) -> list[IntArray]:
    """keymotion's method (``METHODS["keymotion"]``): sticky-prior Z, windowed start, 3 restarts,
    its shortest state (Viterbi with a minimum run); ``overrides`` as in
    :meth:`KeyMotionLearner.from_method` (``min_state=0``: per-frame argmax). With
    ``adapt_prior``, ``people`` gives every session's group (default: each its own)."""
    learner = KeyMotionLearner.from_method(
        "keymotion", rate=unit.rate, n_states=unit.n_states, random_state=seed, **overrides
    )
    model = learner.sarm.fit(unit.sessions, groups=people)
    # With adapt_prior every recording is read with its group's version of the states.
    groups = getattr(model, "session_groups_", None)
    return model.decode(
        unit.sessions, algorithm=learner.decode, min_duration=learner.min_duration, group=groups
    )


def _keymotion_person_segment(unit: SegmentUnit, seed: int, **overrides: Any) -> list[IntArray]:
    """keymotion's method with each person's own version of the states (``adapt_prior``),
    told who performed each session, :data:`PERSON_RESTARTS` restarts kept by likelihood."""
    people = unit.people if unit.people is not None else [0] * len(unit.sessions)
    return _keymotion_method_segment(
        unit, seed, people, adapt_prior=ADAPT_PRIOR, n_init=PERSON_RESTARTS, **overrides
    )


def _hdp_segment(unit: SegmentUnit, seed: int) -> list[IntArray]:
    """Sticky HDP-AR-HMM, weak-limit Gibbs: infers the number of states (at most HDP_STATES)."""
    hdp = StickyHDPARHMM(max_states=HDP_STATES, n_iter=HDP_SWEEPS, random_state=seed)
    hdp.fit(unit.sessions)
    return [hdp.decode(X) for X in unit.sessions]


def _keymotion_segment(n_iter: int) -> Callable[[SegmentUnit, int], list[IntArray]]:
    def run(unit: SegmentUnit, seed: int) -> list[IntArray]:
        model = _fit_sarm(unit.sessions, unit.n_states, n_iter, seed)
        return [model.decode(X) for X in unit.sessions]

    return run


def _documents(
    sessions: list[FloatArray], frames: int | None
) -> tuple[list[FloatArray], list[tuple[int, int]]]:
    """Cut sessions into documents of ``frames`` (a short tail joins the last piece)."""
    if frames is None:
        return list(sessions), [(s, 0) for s in range(len(sessions))]
    docs, where = [], []
    for s, X in enumerate(sessions):
        cuts = list(range(0, len(X), frames))
        if len(cuts) > 1 and len(X) - cuts[-1] < frames // 2:
            cuts.pop()
        cuts.append(len(X))
        for a, b in zip(cuts[:-1], cuts[1:], strict=True):
            docs.append(X[a:b])
            where.append((s, a))
    return docs, where


def _keymotion_motifs(
    unit: MotifUnit, seed: int, method: str = "paper", **overrides: Any
) -> MotifOutput:
    docs, where = _documents(unit.sessions, unit.document_frames)
    learner = KeyMotionLearner.from_method(method, rate=unit.rate, random_state=seed, **overrides)
    # With adapt_prior the documents cut from one recording share its version of the states.
    learner.fit(docs, groups=[s for s, _ in where] if learner.adapt_prior is not None else None)
    spans: dict[Any, list[Span]] = {}
    for kw, occ in learner.occurrences_.items():
        spans[kw] = [
            (where[o.session][0], where[o.session][1] + o.start, where[o.session][1] + o.stop)
            for o in occ
        ]
    motions = {kw: learner.motion(kw).trajectory for kw in learner.keywords_}
    return MotifOutput(spans, motions, list(learner.keywords_))


def _series_oracle(unit: MotifUnit, series: list[int]) -> tuple[int, int, int]:
    """TSMD's oracle: number of motifs, count-weighted mean length, largest count."""
    members = set(series)
    classes = {c: [sp for sp in v if sp[0] in members] for c, v in unit.spans.items()}
    classes = {c: v for c, v in classes.items() if v}
    lengths = [b - a for v in classes.values() for _, a, b in v]
    return len(classes), int(round(float(np.mean(lengths)))), max(len(v) for v in classes.values())


def _matrix_profile_motifs(unit: MotifUnit, seed: int) -> MotifOutput:
    spans: dict[Any, list[Span]] = {}
    motions: dict[Any, FloatArray] = {}
    for g, series in enumerate(unit.series):
        k, window, kmax = _series_oracle(unit, series)
        found = discover_motifs(
            [unit.sessions[s] for s in series], k, window, seed, max_matches=kmax
        )
        for m, occ in found.items():
            spans[(g, m)] = [(series[s], a, b) for s, a, b in occ]
            s0, a0, b0 = spans[(g, m)][0]
            motions[(g, m)] = unit.sessions[s0][a0:b0]
    return MotifOutput(spans, motions, None)


def _baseline(fn: Callable[..., list[IntArray]], **kw: Any) -> Callable[[SegmentUnit, int], Any]:
    def run(unit: SegmentUnit, seed: int) -> list[IntArray]:
        return fn(unit.sessions, unit.n_states, seed, **kw)

    return run


def _oracle_change_points(unit: SegmentUnit, seed: int) -> list[IntArray]:
    return segment_change_points(
        unit.sessions, unit.n_states, seed, n_change_points=unit.n_change_points
    )


_GIVEN = "n_states"
_TOLD_PEOPLE = "n_states + who performed each session (one person where the data set does not say)"
_ANNEALED = (
    "keymotion's method with deterministic annealing EM (emission likelihoods tempered "
    f"from beta = {ANNEAL:g} to 1 over the first half of the iterations, ``anneal``)"
)

#: Every row of the tables, in table order; look one up by ``(task, key)``.
METHODS: list[Method] = [
    Method(
        "keymotion",
        f"keymotion SARM, paper settings ({PAPER_ITERATIONS} EM it., sticky Z)",
        "segment",
        _GIVEN,
        _keymotion_segment(PAPER_ITERATIONS),
        paper=True,
    ),
    Method(
        "keymotion-60",
        f"keymotion SARM, {LONG_ITERATIONS} EM it. (sticky Z)",
        "segment",
        _GIVEN,
        _keymotion_segment(LONG_ITERATIONS),
    ),
    Method(
        "keymotion-learned",
        "keymotion's method (learned Z with a sticky prior, windowed start, 50 EM it., "
        f"3 restarts, every state at least {_MIN_STATE_S:g} s long: Viterbi with a minimum run)",
        "segment",
        _GIVEN,
        _keymotion_method_segment,
    ),
    Method(
        "keymotion-learned-argmax",
        "keymotion's method as above, decoded per frame (argmax, ``--min-state 0``; "
        f"the default until {_MIN_STATE_S:g} s became one)",
        "segment",
        _GIVEN,
        lambda unit, seed: _keymotion_method_segment(unit, seed, min_state=0),
    ),
    Method(
        "keymotion-learned-adapted",
        "keymotion's method with every recording's own version of every state, tied to the "
        f"shared one by a prior worth {ADAPT_PRIOR:g} frames (``adapt_prior``)",
        "segment",
        _GIVEN,
        lambda unit, seed: _keymotion_method_segment(unit, seed, adapt_prior=ADAPT_PRIOR),
    ),
    Method(
        "keymotion-learned-person",
        "keymotion's method with each person's own version of every state "
        f"(``adapt_prior`` {ADAPT_PRIOR:g} frames, ``groups`` = the person), "
        f"{PERSON_RESTARTS} restarts kept by likelihood",
        "segment",
        _TOLD_PEOPLE,
        _keymotion_person_segment,
    ),
    Method(
        "keymotion-learned-annealed",
        _ANNEALED,
        "segment",
        _GIVEN,
        lambda unit, seed: _keymotion_method_segment(unit, seed, anneal=ANNEAL),
    ),
    Method(
        "keymotion-learned-person-annealed",
        "keymotion's method with each person's own version of every state (``adapt_prior`` "
        f"{ADAPT_PRIOR:g} frames, ``groups`` = the person), {PERSON_RESTARTS} restarts kept by "
        f"likelihood, and deterministic annealing EM (beta from {ANNEAL:g})",
        "segment",
        _TOLD_PEOPLE,
        lambda unit, seed: _keymotion_person_segment(unit, seed, anneal=ANNEAL),
    ),
    Method(
        "keymotion-learned-adapted-annealed",
        "keymotion's method with every recording's own version of every state "
        f"(``adapt_prior`` {ADAPT_PRIOR:g} frames; told nothing about people), "
        f"{PERSON_RESTARTS} restarts kept by likelihood, and deterministic annealing EM "
        f"(beta from {ANNEAL:g})",
        "segment",
        _GIVEN,
        lambda unit, seed: _keymotion_method_segment(
            unit, seed, adapt_prior=ADAPT_PRIOR, n_init=PERSON_RESTARTS, anneal=ANNEAL
        ),
    ),
    Method(
        "keymotion-hdp",
        f"keymotion sticky HDP-AR-HMM (weak-limit Gibbs, L = {HDP_STATES}, {HDP_SWEEPS} sweeps)",
        "segment",
        f"nothing: infers the number of states (at most {HDP_STATES})",
        _hdp_segment,
    ),
    Method(
        "kmeans", "k-means on frames (scikit-learn)", "segment", _GIVEN, _baseline(segment_kmeans)
    ),
    Method(
        "gaussian_hmm",
        "Gaussian HMM, full cov., 60 EM it. (hmmlearn)",
        "segment",
        _GIVEN,
        _baseline(segment_gaussian_hmm),
    ),
    Method(
        "ar_hmm",
        "AR(1)-HMM, learned Z, 60 EM it. (dynamax)",
        "segment",
        _GIVEN,
        _baseline(segment_ar_hmm),
    ),
    Method(
        "change_points",
        "kernel change points, BIC penalty (ruptures)",
        "segment",
        _GIVEN,
        _baseline(segment_change_points),
    ),
    Method(
        "change_points_oracle",
        "kernel change points, *oracle* number of cuts (ruptures)",
        "segment",
        "n_states + true number of change points per session",
        _oracle_change_points,
    ),
    Method(
        "keymotion",
        f"keymotion, paper settings ({PAPER_STATES} states, {PAPER_ITERATIONS} EM it., "
        "UB 0.9, MA 2, F_max 0.4, score_min -0.5)",
        "motif",
        "nothing (unsupervised)",
        _keymotion_motifs,
        paper=True,
    ),
    Method(
        "keymotion-mdl",
        "keymotion's method (learned Z with a sticky prior, windowed start, 50 EM it., "
        f"3 restarts, every state at least {_MIN_STATE_S:g} s long, MDL chunker with phrases)",
        "motif",
        "nothing (unsupervised)",
        lambda unit, seed: _keymotion_motifs(unit, seed, "keymotion"),
    ),
    Method(
        "keymotion-mdl-argmax",
        "keymotion's method as above, decoded per frame (argmax, ``--min-state 0``; "
        f"the default until {_MIN_STATE_S:g} s became one)",
        "motif",
        "nothing (unsupervised)",
        lambda unit, seed: _keymotion_motifs(unit, seed, "keymotion", min_state=0),
    ),
    Method(
        "keymotion-mdl-adapted",
        "keymotion's method with every recording's own version of every state, tied to the "
        f"shared one by a prior worth {ADAPT_PRIOR:g} frames (``adapt_prior``)",
        "motif",
        "nothing (unsupervised)",
        lambda unit, seed: _keymotion_motifs(unit, seed, "keymotion", adapt_prior=ADAPT_PRIOR),
    ),
    Method(
        "keymotion-mdl-annealed",
        _ANNEALED,
        "motif",
        "nothing (unsupervised)",
        lambda unit, seed: _keymotion_motifs(unit, seed, "keymotion", anneal=ANNEAL),
    ),
    Method(
        "keymotion-mdl-adapted-annealed",
        "keymotion's method with every recording's own version of every state (``adapt_prior`` "
        f"{ADAPT_PRIOR:g} frames) and deterministic annealing EM (beta from {ANNEAL:g})",
        "motif",
        "nothing (unsupervised)",
        lambda unit, seed: _keymotion_motifs(
            unit, seed, "keymotion", adapt_prior=ADAPT_PRIOR, anneal=ANNEAL
        ),
    ),
    Method(
        "keymotion-trim",
        f"keymotion's method for positions (``keymotion-positions``, ``keymotion demo``): "
        f"no prior on Z, no phrases, occurrences trimmed to the movement "
        f"(trim {POSITION_TRIM:g}), "
        "repeats without a rest joined, cut at rests (the rest chosen from the data), "
        "spelling variants grouped, occurrences extended to their movement between rests, "
        "keywords of the same movements one key motion (``bouts``), key motions of one shape one "
        "(``merge_shapes``), key motions of two shapes two (``split_shapes``), occurrences "
        "only where they look like their key motion (``verify_shape``), a noise floor under "
        "the states (``noise_floor='auto'``), each key motion's exemplar the average of its "
        "occurrences (``average_exemplar``)",
        "motif",
        "nothing (unsupervised)",
        lambda unit, seed: _keymotion_motifs(unit, seed, "keymotion-positions"),
    ),
    Method(
        "matrix_profile",
        "matrix-profile motifs, STOMP on PC 1 (stumpy)",
        "motif",
        "*oracle*: number of motifs, mean length, largest count (TSMD)",
        _matrix_profile_motifs,
        deterministic=True,
    ),
]


# --------------------------------------------------------------------------- datasets


def tutor_dataset(
    seed: int,
    noise_mm: float = 1.0,
    *,
    n_per_topic: int = 7,
    duration_s: float = 20.0,
) -> LabelledDataset:
    """Sessions of the simulated person (paper layout) with their ground truth.

    Parameters
    ----------
    seed : int
        Seeds the recordings (``numpy.random.default_rng(seed)``).
    noise_mm : float, default 1.0
        White sensor noise per axis (``SimulatedTutor(noise_mm=...)``).
    n_per_topic, duration_s : see :meth:`keymotion.tutor.SimulatedTutor.record_sessions`

    Returns
    -------
    LabelledDataset
        Labels index the vocabulary's gestures, ``-1`` at rest; ``spans`` holds the
        repetitions of the *meaningful* gestures only (the key motions).
    """
    tutor = SimulatedTutor(noise_mm=noise_mm)
    recs = tutor.record_sessions(
        np.random.default_rng(seed), n_per_topic=n_per_topic, duration_s=duration_s
    )
    good = tutor.vocabulary.meaningful_names
    spans: dict[str, list[Span]] = {g: [] for g in good}
    for s, rec in enumerate(recs):
        for name, a, b in rec.spans:
            if name in spans:
                spans[name].append((s, int(a), int(b)))
    return LabelledDataset(
        name=f"tutor-{noise_mm:g}mm",
        sessions=[r.X for r in recs],
        labels=[np.asarray(r.labels, dtype=np.int64) for r in recs],
        label_names=tuple(recs[0].names),
        rate=tutor.rate,
        channel_names=("x", "y", "z"),
        session_names=tuple(f"session-{i + 1:02d}" for i in range(len(recs))),
        spans=spans,
        metadata={"seed": seed, "noise_mm": noise_mm, "topics": [r.topic for r in recs]},
    )


def _segment_unit(name: str, data: LabelledDataset, n_states: int) -> SegmentUnit:
    return SegmentUnit(
        name,
        data.sessions,
        data.labels,
        n_states,
        [int(boundaries(y).size) for y in data.labels],
        float(data.rate),
        data.metadata.get("subject"),
    )


def _mocap6_benchmark(root: Path | None) -> Benchmark:
    cache: list[LabelledDataset] = []

    def units(seed: int) -> list[SegmentUnit]:
        if not cache:
            cache.append(load_mocap6(_root(root, "mocap6")))
        d = cache[0]
        return [_segment_unit("mocap6", d, len(d.label_names))]

    return Benchmark(
        "mocap6",
        "mocap6: six CMU exercise routines (10 Hz, 12 channels, 12 behaviours)",
        "segment",
        "All 6 sequences (2,064 frames) fitted together; every method is told n_states = 12 "
        "(the true number of behaviours). Scored as NPBayesHMM's calcHammingDistance: first "
        "frame of each sequence dropped (2,058 frames), sequences concatenated, Hungarian "
        "one-to-one matching of states to behaviours, unmatched states count as errors. "
        "Boundary tolerance 10 frames (1 s).",
        units,
        tolerance=10,
    )


def _cmu86_benchmark(root: Path | None, trials: Sequence[str] | None) -> Benchmark:
    cache: list[LabelledDataset] = []

    def units(seed: int) -> list[SegmentUnit]:
        if not cache:
            cache.append(load_cmu86(_root(root, "cmu86_4d"), trials=trials, downsample=5))
        d = cache[0]
        return [
            _segment_unit(name, d.subset([i]), d.metadata["n_states"][i])
            for i, name in enumerate(d.session_names)
        ]

    return Benchmark(
        "cmu86",
        "cmu86_4d: CMU subject 86, 9 long trials (4 joint angles, 24 Hz)",
        "segment",
        "Block-averaged by 5 (120 -> 24 Hz, majority label; 13,126 frames). Labels are per "
        "trial, so every trial is fitted and scored on its own, each method told that trial's "
        "true number of activities (3-9); scores are averaged over the 9 trials. First frame "
        "dropped. Boundary tolerance 24 frames (1 s).",
        units,
        tolerance=24,
    )


def _tutor_segment_benchmark(noise_mm: float, n_per_topic: int) -> Benchmark:
    def units(seed: int) -> list[SegmentUnit]:
        d = tutor_dataset(seed, noise_mm, n_per_topic=n_per_topic)
        return [_segment_unit(d.name, d, PAPER_STATES)]

    return Benchmark(
        f"tutor-segment-{noise_mm:g}",
        f"simulated tutor, noise {noise_mm:g} mm: per-frame gesture labels",
        "segment",
        f"{3 * n_per_topic} sessions of 20 s at 25 Hz (3-D hand position, mm) from "
        f"SimulatedTutor(noise_mm={noise_mm:g}), new recordings for every seed. Truth: which "
        "of the 6 gestures covers each frame, rest (-1) as a 7th label. Every method is told "
        f"keymotion's n_states = {PAPER_STATES}. A gesture is several strokes, so a method "
        "that finds strokes is penalised here; the motif table is the fairer test. Boundary "
        "tolerance 10 frames (0.4 s).",
        units,
        seed_dependent=True,
        tolerance=10,
    )


def _physio_benchmark(root: Path | None, exercises: Sequence[int] | None) -> Benchmark:
    cache: list[list[MotifUnit]] = []

    def units(seed: int) -> list[MotifUnit]:
        if not cache:
            d = load_physio_pted(_root(root, "physio-pted"))
            out = []
            for e in sorted(set(d.metadata["exercise"])):
                if exercises is not None and e not in exercises:
                    continue
                idx = [i for i, x in enumerate(d.metadata["exercise"]) if x == e]
                sub = d.subset(idx)
                out.append(
                    MotifUnit(
                        f"exercise {e}",
                        sub.sessions,
                        sub.spans,
                        [[i] for i in range(len(idx))],
                        document_frames=int(20 * d.rate),
                        rate=float(d.rate),
                    )
                )
            cache.append(out)
        return cache[0]

    return Benchmark(
        "physio",
        "physio-pted: physiotherapy exercises, IMU (25 Hz, 9 channels), 3 motif sets per recording",
        "motif",
        "TSMD protocol per recording (40 recordings; each: 10 correct, 10 too-fast, 10 "
        "low-amplitude repetitions), tau = 0.5, Hungarian matching of motif sets and of "
        "occurrences, F1 averaged over the 3 true motifs, then over the 40 recordings. "
        "Repetitions are scored from the annotated intervals, so back-to-back repetitions stay "
        "separate. keymotion learns from the 5 recordings of one exercise at a time, cut into "
        "20 s documents (the paper's session length; a document per recording would give "
        "DN = 5, for which F_max 0.4 and MA 2 admit no keyword). The matrix profile runs on "
        "each recording with TSMD's oracle parameters.",
        units,
    )


def _tutor_motif_benchmark(noise_mm: float, n_per_topic: int) -> Benchmark:
    def units(seed: int) -> list[MotifUnit]:
        d = tutor_dataset(seed, noise_mm, n_per_topic=n_per_topic)
        series = [list(range(len(d.sessions)))]
        return [MotifUnit(d.name, d.sessions, d.spans, series, dtw=True, rate=float(d.rate))]

    return Benchmark(
        f"tutor-motif-{noise_mm:g}",
        f"simulated tutor, noise {noise_mm:g} mm: key motions (up-down, square)",
        "motif",
        f"{3 * n_per_topic} sessions of 20 s at 25 Hz from SimulatedTutor(noise_mm="
        f"{noise_mm:g}), new recordings for every seed (the paper's layout: up-down, square, "
        "mixed with 4 meaningless gestures). True motifs: the repetitions of the 2 meaningful "
        "gestures. TSMD protocol over all sessions, tau = 0.5. DTW: mean per-frame distance (mm) "
        f"between a motif's motion (keymotion: its generated motion; matrix profile: its first "
        f"occurrence, a recorded repetition) and up to {MAX_DTW_REPS} true repetitions of the "
        "gesture it was matched to, averaged over the matched gestures.",
        units,
        seed_dependent=True,
    )


def _root(root: Path | None, name: str) -> Path | None:
    return None if root is None else Path(root)


#: Dataset names accepted by :func:`run_benchmarks` / ``keymotion evaluate --dataset``.
BENCHMARKS: tuple[str, ...] = ("mocap6", "cmu86", "physio", "tutor")


def _benchmarks(
    datasets: Sequence[str],
    root: Path | None,
    noise_levels: Sequence[float],
    quick: bool,
) -> list[Benchmark]:
    unknown = [d for d in datasets if d not in BENCHMARKS]
    if unknown:
        raise InvalidInputError(
            f"Unknown dataset(s) {unknown}; choose from {', '.join(BENCHMARKS)}."
        )
    n_per_topic = 2 if quick else 7
    out: list[Benchmark] = []
    for d in datasets:
        if d == "mocap6":
            out.append(_mocap6_benchmark(root))
        elif d == "cmu86":
            out.append(_cmu86_benchmark(root, ["86_01", "86_14"] if quick else None))
        elif d == "physio":
            out.append(_physio_benchmark(root, [1] if quick else None))
        else:
            out.extend(_tutor_segment_benchmark(n, n_per_topic) for n in noise_levels)
            out.extend(_tutor_motif_benchmark(n, n_per_topic) for n in noise_levels)
    return out


# --------------------------------------------------------------------------- scoring


SEGMENT_METRICS = (
    "hamming",
    "accuracy",
    "ari",
    "nmi",
    "boundary_precision",
    "boundary_recall",
    "boundary_f1",
    "over_segmentation",
    "n_states_used",
)
MOTIF_METRICS = ("f1", "precision", "recall", "n_motifs", "substring_share", "dtw")


def _score_segment(unit: SegmentUnit, pred: list[IntArray], tolerance: int) -> dict[str, float]:
    fs = frame_scores(unit.labels, pred, skip_first=1)
    bs = boundary_scores(unit.labels, pred, tolerance, skip_first=1)
    return {
        "hamming": fs.hamming,
        "accuracy": fs.accuracy,
        "ari": fs.ari,
        "nmi": fs.nmi,
        "boundary_precision": bs.precision,
        "boundary_recall": bs.recall,
        "boundary_f1": bs.f1,
        "over_segmentation": bs.over_segmentation,
        "n_states_used": float(fs.n_pred),
    }


def _score_motif(unit: MotifUnit, out: MotifOutput) -> list[dict[str, float]]:
    """One score dict per series."""
    scores = []
    share = substring_share(out.keywords) if out.keywords is not None else math.nan
    for series in unit.series:
        members = set(series)
        pred = {k: [sp for sp in v if sp[0] in members] for k, v in out.spans.items()}
        pred = {k: v for k, v in pred.items() if v}
        true = {c: [sp for sp in v if sp[0] in members] for c, v in unit.spans.items()}
        true = {c: v for c, v in true.items() if v}
        ms = motif_set_score(pred, true, matching="hungarian")
        dtw = math.nan
        if unit.dtw:
            dists = []
            for c, (k, *_rest) in ms.per_class.items():
                if k is None or k not in out.motions:
                    continue
                reps = [unit.sessions[s][a:b] for s, a, b in true[c][:MAX_DTW_REPS]]
                dists.append(reproduction_distance(out.motions[k], reps))
            dtw = float(np.mean(dists)) if dists else math.nan
        scores.append(
            {
                "f1": ms.f1,
                "precision": ms.precision,
                "recall": ms.recall,
                "n_motifs": float(len(pred)),
                "substring_share": share,
                "dtw": dtw,
            }
        )
    return scores


def _true_repetition_dtw(unit: MotifUnit) -> float:
    """Mean DTW between consecutive true repetitions of each class (a floor for the DTW column)."""
    dists = []
    for reps in unit.spans.values():
        arrays = [unit.sessions[s][a:b] for s, a, b in reps[: MAX_DTW_REPS + 1]]
        dists += [dtw_distance(x, y) for x, y in zip(arrays[:-1], arrays[1:], strict=True)]
    return float(np.mean(dists)) if dists else math.nan


# --------------------------------------------------------------------------- results


@dataclass
class Row:
    """One method on one benchmark: per-seed metrics and wall time.

    Attributes
    ----------
    benchmark, method, label, info : str
    paper : bool
    seeds : list of int
    values : dict metric -> list of float (one per seed; NaN where undefined)
    wall_s : list of float
        Seconds per seed for fitting and predicting (not scoring), all units.
    status : {"ok", "skipped", "failed"}
    message : str
        Why a row was skipped or failed.
    deterministic : bool
        Run once and repeated for every seed.
    """

    benchmark: str
    method: str
    label: str
    info: str
    paper: bool
    seeds: list[int]
    values: dict[str, list[float]] = field(default_factory=dict)
    wall_s: list[float] = field(default_factory=list)
    status: str = "ok"
    message: str = ""
    deterministic: bool = False

    def mean(self, metric: str) -> float:
        v = np.asarray(self.values.get(metric, []), dtype=np.float64)
        v = v[np.isfinite(v)]
        return float(v.mean()) if v.size else math.nan

    def sd(self, metric: str) -> float:
        v = np.asarray(self.values.get(metric, []), dtype=np.float64)
        v = v[np.isfinite(v)]
        return float(v.std(ddof=1)) if v.size > 1 else (0.0 if v.size else math.nan)


@dataclass
class BenchmarkResult:
    """Everything :func:`run_benchmarks` measured."""

    benchmarks: list[Benchmark]
    rows: list[Row]
    seeds: list[int]
    notes: dict[str, list[str]]
    references: dict[str, tuple[float, float]]
    environment: dict[str, str]
    total_s: float


def _environment() -> dict[str, str]:
    env = {
        "date": date.today().isoformat(),
        "python": platform.python_version(),
        "machine": f"{platform.machine()}, {_cpu_count()} CPUs",
        "keymotion": __version__,
        "numpy": np.__version__,
    }
    for mod in ("numba", "sklearn", "hmmlearn", "ruptures", "stumpy", "dynamax", "jax"):
        try:
            env[mod] = str(__import__(mod).__version__)
        except Exception:  # noqa: BLE001 - any import failure means "not installed"
            env[mod] = "not installed"
    # Wall times depend on these (benchmarks/README.md, "Threads").
    policy = os.environ.get("OMP_WAIT_POLICY", "unset")
    env["threads"] = f"{numba.get_num_threads()} numba threads and OMP_WAIT_POLICY={policy}"
    return env


def _cpu_count() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def run_benchmarks(
    datasets: Sequence[str] = BENCHMARKS,
    methods: Sequence[str] | None = None,
    seeds: Sequence[int] = range(5),
    *,
    data_root: str | Path | None = None,
    noise_levels: Sequence[float] = (1.0, 5.0, 15.0),
    quick: bool = False,
    skip_missing_data: bool = True,
    log: Callable[[str], None] | None = None,
) -> BenchmarkResult:
    """Run methods x datasets x seeds and collect metrics and wall time.

    Parameters
    ----------
    datasets : list of {"mocap6", "cmu86", "physio", "tutor"}
        ``"tutor"`` adds a segmentation and a key-motion benchmark at every
        noise level.
    methods : list of str, optional
        Method keys (:data:`METHODS`); all by default. A key names the method in
        every task that has it (``"keymotion"`` is in both).
    seeds : list of int, default 0..4
        Every seed seeds the methods and, for the tutor, the recordings.
    data_root : path, optional
        Folder holding ``mocap6/``, ``physio-pted/``, ``cmu86_4d/``; default as in
        :func:`keymotion.realdata.data_path`.
    noise_levels : list of float, default (1, 5, 15)
        Tutor sensor noise in mm.
    quick : bool, default False
        Small subsets (2 cmu86 trials, 1 physio exercise, 6 tutor sessions) for a
        smoke run; the numbers are not the benchmark's.
    skip_missing_data : bool, default True
        Leave out a real dataset whose files are absent (with a note) instead of
        raising.
    log : callable, optional
        Called with a progress line per method and benchmark.

    Returns
    -------
    BenchmarkResult
    """
    t_start = time.perf_counter()
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise InvalidInputError("seeds is empty; give at least one seed (>= 5 for the tables).")
    known = {m.key for m in METHODS}
    if methods is not None:
        bad = [m for m in methods if m not in known]
        if bad:
            raise InvalidInputError(f"Unknown method(s) {bad}; choose from {sorted(known)}.")
    chosen = [m for m in METHODS if methods is None or m.key in methods]
    root = None if data_root is None else Path(data_root)
    say = log or (lambda _msg: None)
    benches = _benchmarks(list(datasets), root, list(noise_levels), quick)
    rows: list[Row] = []
    notes: dict[str, list[str]] = {}
    references: dict[str, tuple[float, float]] = {}
    kept: list[Benchmark] = []
    for bench in benches:
        try:
            bench.make_units(seeds[0])
        except InvalidInputError as exc:
            if not skip_missing_data or "not found" not in str(exc):
                raise
            notes.setdefault(bench.key, []).append(f"skipped: {exc}")
            say(f"{bench.key}: skipped (data not found)")
            continue
        kept.append(bench)
        if bench.task == "motif":
            refs = [_true_repetition_dtw(u) for s in seeds for u in bench.make_units(s) if u.dtw]
            if refs:
                sd = float(np.std(refs, ddof=1)) if len(refs) > 1 else 0.0
                references[bench.key] = (float(np.mean(refs)), sd)
        for method in (m for m in chosen if m.task == bench.task):
            rows.append(_run_row(bench, method, seeds, notes, say))
    return BenchmarkResult(
        kept, rows, seeds, notes, references, _environment(), time.perf_counter() - t_start
    )


_WARM: set[tuple[str, str]] = set()


def _warm_up(method: Method) -> None:
    """Run a method once on tiny data so one-time JIT compilation is not timed.

    numba (keymotion, stumpy) caches or compiles once per process; JAX traces
    again for every new shape, which stays in the timings (dynamax's cost).
    """
    if (method.task, method.key) in _WARM:
        return
    _WARM.add((method.task, method.key))
    from .datasets import make_switching_ar

    data = make_switching_ar(n_sessions=3, n_frames=150, n_regimes=2, random_state=0)
    try:
        if method.task == "segment":
            unit = SegmentUnit("warm-up", data.sessions, data.states, 2, [1, 1, 1])
            method.run(unit, 0)
        else:
            d = tutor_dataset(0, n_per_topic=1)
            method.run(MotifUnit("warm-up", d.sessions, d.spans, [[0, 1, 2]]), 0)
    except (KeymotionError, ValueError, RuntimeError):
        pass


def _run_row(
    bench: Benchmark,
    method: Method,
    seeds: list[int],
    notes: dict[str, list[str]],
    say: Callable[[str], None],
) -> Row:
    row = Row(bench.key, method.key, method.label, method.info, method.paper, list(seeds))
    once = method.deterministic and not bench.seed_dependent
    row.deterministic = once
    metrics = SEGMENT_METRICS if bench.task == "segment" else MOTIF_METRICS
    row.values = {k: [] for k in metrics}
    cached: tuple[dict[str, float], float] | None = None
    try:
        _warm_up(method)
    except MissingDependencyError as exc:
        row.status, row.message = "skipped", str(exc)
        say(f"{bench.key} / {method.key}: skipped ({exc})")
        return row
    for seed in seeds:
        if once and cached is not None:
            per, wall = cached
        else:
            try:
                per, wall = _run_seed(bench, method, seed)
            except MissingDependencyError as exc:
                row.status, row.message = "skipped", str(exc)
                say(f"{bench.key} / {method.key}: skipped ({exc})")
                return row
            except KeymotionError as exc:
                row.status, row.message = "failed", f"{type(exc).__name__}: {exc}"
                say(f"{bench.key} / {method.key}: failed ({exc})")
                return row
            cached = (per, wall)
        for k in metrics:
            row.values[k].append(per[k])
        row.wall_s.append(wall)
        say(
            f"{bench.key} / {method.key} / seed {seed}: "
            + ", ".join(f"{k} {per[k]:.3f}" for k in metrics[:4])
            + f" ({wall:.2f} s)"
        )
    return row


def _run_seed(bench: Benchmark, method: Method, seed: int) -> tuple[dict[str, float], float]:
    units = bench.make_units(seed)
    per_unit: list[dict[str, float]] = []
    wall = 0.0
    for unit in units:
        t0 = time.perf_counter()
        out = method.run(unit, seed)
        wall += time.perf_counter() - t0
        if bench.task == "segment":
            per_unit.append(_score_segment(unit, out, bench.tolerance))
        else:
            per_unit.extend(_score_motif(unit, out))
    keys = per_unit[0].keys()
    mean = {}
    for k in keys:
        v = np.array([p[k] for p in per_unit], dtype=np.float64)
        mean[k] = float(np.nanmean(v)) if np.any(np.isfinite(v)) else math.nan
    return mean, wall


# --------------------------------------------------------------------------- rendering

_COLUMNS: dict[str, list[tuple[str, str, int]]] = {
    # (metric, header, direction: -1 lower is better, +1 higher, 0 neither)
    "segment": [
        ("hamming", "norm. Hamming ↓", -1),
        ("ari", "ARI ↑", 1),
        ("nmi", "NMI ↑", 1),
        ("boundary_f1", "boundary F1 ↑", 1),
        ("over_segmentation", "segments / true", 0),
        ("n_states_used", "states used", 0),
    ],
    "motif": [
        ("f1", "motif F1 ↑", 1),
        ("precision", "precision ↑", 1),
        ("recall", "recall ↑", 1),
        ("n_motifs", "motifs found", 0),
        ("substring_share", "inside another keyword", 0),
        ("dtw", "DTW to truth (mm) ↓", -1),
    ],
}
_PRIMARY = {"segment": ("hamming", -1), "motif": ("f1", 1)}


def _fmt(mean: float, sd: float, digits: int = 3) -> str:
    if not math.isfinite(mean):
        return "–"
    return f"{mean:.{digits}f} ± {sd:.{digits}f}"


def _verdicts(bench: Benchmark, rows: list[Row]) -> list[str]:
    """One sentence: the metrics on which a baseline beats keymotion with the paper's settings."""
    paper = next((r for r in rows if r.paper and r.status == "ok"), None)
    if paper is None:
        return []
    losses, wins = [], []
    for metric, header, direction in _COLUMNS[bench.task]:
        if direction == 0:
            continue
        name = header.rstrip(" ↑↓")
        ours = paper.mean(metric)
        if not math.isfinite(ours):
            continue
        better = [
            r
            for r in rows
            if r is not paper
            and not r.method.startswith("keymotion")
            and r.status == "ok"
            and math.isfinite(r.mean(metric))
            and direction * (r.mean(metric) - ours) > 0
        ]
        if better:
            who = "; ".join(f"{r.label} {r.mean(metric):.3f}" for r in better)
            losses.append(f"{name} ({ours:.3f} against {who})")
        else:
            wins.append(name)
    if not losses:
        return [
            "keymotion with the paper's settings beats every baseline here on "
            + ", ".join(wins)
            + "."
        ]
    text = "**Where keymotion with the paper's settings loses to a baseline:** " + "; ".join(losses)
    if wins:
        text += ". It beats every baseline on " + ", ".join(wins)
    return [text + "."]


def _table(bench: Benchmark, rows: list[Row]) -> list[str]:
    cols = _COLUMNS[bench.task]
    primary, direction = _PRIMARY[bench.task]
    paper = next((r for r in rows if r.paper and r.status == "ok"), None)
    header = ["method", "told"] + [c[1] for c in cols] + ["wall s / seed"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        if r.status != "ok":
            cells = [r.label, r.info, f"{r.status}: {r.message}"] + [""] * len(cols)
            lines.append("| " + " | ".join(cells) + " |")
            continue
        label = r.label
        if (
            paper is not None
            and r is not paper
            and direction * (r.mean(primary) - paper.mean(primary)) > 0
        ):
            label += " †"
        if r.paper:
            label = f"**{label}**"
        cells = [label, r.info]
        for metric, _, _ in cols:
            digits = 1 if metric in ("n_states_used", "n_motifs", "dtw") else 3
            if metric == "over_segmentation":
                digits = 2
            cells.append(_fmt(r.mean(metric), r.sd(metric), digits))
        wall = _fmt(
            float(np.mean(r.wall_s)),
            float(np.std(r.wall_s, ddof=1)) if len(r.wall_s) > 1 else 0.0,
            2,
        )
        if r.deterministic:
            wall += " (deterministic: run once)"
        cells.append(wall)
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def to_markdown(result: BenchmarkResult, *, heading_level: int = 2) -> str:
    """The tables as Markdown: one section per benchmark, protocol, table, verdicts, notes."""
    h = "#" * heading_level
    out: list[str] = []
    for bench in result.benchmarks:
        rows = [r for r in result.rows if r.benchmark == bench.key]
        primary = _PRIMARY[bench.task][0]
        out += [f"{h} {bench.title}", "", bench.protocol, ""]
        out += _table(bench, rows)
        out.append("")
        out.append(
            f"Mean ± sd over seeds {result.seeds[0]}–{result.seeds[-1]} "
            f"({len(result.seeds)} seeds; sample sd). **Bold**: keymotion with the paper's "
            f"settings. †: better than it on {primary.replace('_', ' ')}."
        )
        if bench.key in result.references:
            m, s = result.references[bench.key]
            out.append(
                f"Reference for the DTW column: two consecutive true repetitions of the same "
                f"gesture are {m:.1f} ± {s:.1f} mm apart."
            )
        verdicts = _verdicts(bench, rows)
        if verdicts:
            out.append("")
            out += [f"- {v}" for v in verdicts]
        for note in result.notes.get(bench.key, []):
            out += ["", f"Note: {note}"]
        out.append("")
    for key, msgs in result.notes.items():
        if key not in {b.key for b in result.benchmarks}:
            out += [f"{h} {key}", "", *msgs, ""]
    return "\n".join(out)


def to_json(result: BenchmarkResult) -> dict[str, Any]:
    """The results as a JSON-serialisable dict (per-seed values included; NaN -> None)."""

    def clean(v: float) -> float | None:
        return None if not math.isfinite(v) else float(v)

    return {
        "environment": result.environment,
        "seeds": result.seeds,
        "total_s": result.total_s,
        "benchmarks": [
            {
                "key": b.key,
                "title": b.title,
                "task": b.task,
                "protocol": b.protocol,
                "boundary_tolerance_frames": b.tolerance if b.task == "segment" else None,
                "notes": result.notes.get(b.key, []),
                "true_repetition_dtw": result.references.get(b.key),
            }
            for b in result.benchmarks
        ],
        "rows": [
            {
                "benchmark": r.benchmark,
                "method": r.method,
                "label": r.label,
                "told": r.info,
                "paper_settings": r.paper,
                "status": r.status,
                "message": r.message,
                "deterministic": r.deterministic,
                "seeds": r.seeds,
                "per_seed": {k: [clean(x) for x in v] for k, v in r.values.items()},
                "mean": {k: clean(r.mean(k)) for k in r.values},
                "sd": {k: clean(r.sd(k)) for k in r.values},
                "wall_s": r.wall_s,
            }
            for r in result.rows
        ],
    }


# --------------------------------------------------------------------------- command


def evaluate(
    dataset: list[str] | None = typer.Option(
        None,
        "--dataset",
        "-d",
        help="Benchmark to run (repeat for several): mocap6, cmu86, physio, tutor. "
        "Default: all, leaving out real data that is not there.",
    ),
    method: list[str] | None = typer.Option(
        None,
        "--method",
        "-m",
        help="Method to run (repeat for several): keymotion (the paper's settings), "
        "keymotion-60, keymotion-learned and keymotion-mdl (keymotion's method), "
        "keymotion-learned-argmax and keymotion-mdl-argmax (the same, decoded per frame), "
        "keymotion-learned-adapted and keymotion-mdl-adapted (every recording's own version "
        "of the states), keymotion-learned-person (each person's own version, told who is who, "
        f"{PERSON_RESTARTS} restarts), keymotion-learned-annealed, "
        "keymotion-learned-person-annealed and keymotion-mdl-annealed (the same with "
        "deterministic annealing EM), keymotion-learned-adapted-annealed (every recording's "
        f"own version, {PERSON_RESTARTS} restarts, annealed), keymotion-mdl-adapted-annealed "
        "(every recording's own version, annealed, the method's restarts), "
        "keymotion-trim (for positions: trimmed, joined, cut at rests), keymotion-hdp (sticky "
        "HDP-AR-HMM, infers the number of states), kmeans, gaussian_hmm, ar_hmm, "
        "change_points, change_points_oracle, matrix_profile. "
        "Default: all (baselines whose library is missing are skipped).",
    ),
    seeds: int = typer.Option(5, help="Seeds 0..N-1 (>= 5 for the published tables)."),
    noise: list[float] | None = typer.Option(
        None, "--noise", help="Tutor sensor noise in mm (repeat). Default: 1, 5, 15."
    ),
    data_root: Path | None = typer.Option(
        None,
        "--data-root",
        help="Folder holding mocap6/, physio-pted/, cmu86_4d/ (default: $KEYMOTION_DATA, "
        "else ../shared/data).",
    ),
    out: Path | None = typer.Option(
        None, "--out", help="Write OUT/evaluation.md and OUT/evaluation.json."
    ),
    quick: bool = typer.Option(
        False, "--quick", help="Small subsets: a smoke run, not the benchmark."
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress lines."),
) -> None:
    """Score keymotion and baselines on real and simulated ground truth; print the tables.

    For every dataset and method: normalised Hamming distance, ARI, NMI and
    boundary F1 (segmentation), or motif-set F1, keyword overlap and DTW
    (key motions), as mean ± sd over the seeds, with wall time. Baselines need
    ``pip install 'keymotion\\[baselines]'`` (and ``\\[bench]`` for dynamax).
    """
    explicit = bool(dataset)
    result = run_benchmarks(
        dataset or BENCHMARKS,
        method or None,
        range(seeds),
        data_root=data_root,
        noise_levels=noise or (1.0, 5.0, 15.0),
        quick=quick,
        skip_missing_data=not explicit,
        log=None if quiet else (lambda msg: print(msg, file=sys.stderr, flush=True)),
    )
    text = to_markdown(result)
    typer.echo(text)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "evaluation.md").write_text(text + "\n", encoding="utf-8")
        (out / "evaluation.json").write_text(
            json.dumps(to_json(result), indent=1) + "\n", encoding="utf-8"
        )
        typer.echo(f"Wrote {out / 'evaluation.md'} and {out / 'evaluation.json'}.")
