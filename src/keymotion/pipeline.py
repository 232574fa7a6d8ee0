"""The learning pipeline in one estimator: SARM -> documents -> keywords -> key motions.

:class:`KeyMotionLearner` runs the paper's phases 1–2 (Fig. 2): fit a SARM on
the sessions (§2.2), write each session as a document (§3), extract keywords
without a dictionary (§2.3; Umemura's extractor, or the MDL chunker of
:mod:`keymotion.chunking`), and turn every keyword back into a motion
(footnote 6). It also recognises keywords in new motion (Fig. 4, SPEC R1).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections import Counter
from collections.abc import Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from . import motion as _motion
from . import movement as _movement
from ._types import FloatArray, Letters
from .alignment import align_to_template, key_motion_template
from .chunking import ChunkerConfig, ChunkExtraction, extract_keywords_mdl
from .documents import Document, as_letters, compress, inside
from .errors import InvalidInputError, InvalidTypeError, NotFittedError
from .evaluation import dtw_distance
from .keywords import Extraction, ExtractorConfig, extract_keywords
from .motion import KeyMotion, exemplar_motion, keyword_motion
from .movement import (
    POSITION_TRIM,
    check_fraction,
    check_rest,
    check_window,
    cut_at_rests,
    inner_stills,
    movement_bout,
    movement_speed,
    split_span,
    trim_span,
)
from .sarm import PAPER_CONSTANT, PAPER_SELF_TRANSITION, SARM, min_duration_for

__all__ = [
    "METHODS",
    "KeyMotionLearner",
    "bout_occurrences",
    "choose_bout_rest",
    "same_shapes",
    "shape_spread",
    "method_constants",
    "Occurrence",
    "choose_rest",
    "duration_spread",
    "one_edit_apart",
    "variant_groups",
    "rest_letters",
    "trim_floor",
    "still_gap",
    "alike_at_rest",
    "same_movements",
    "merged_occurrences",
    "bout_reads",
]

#: Values of ``KeyMotionLearner(restart_criterion=...)``.
RESTART_CRITERIA = ("likelihood", "description_length")
#: Values of ``KeyMotionLearner(perform=...)``: what the robot performs for a keyword.
PERFORM = ("rollout", "exemplar")
#: With ``split_rest="auto"``: no rest shorter than the speed's moving-average
#: window (``trim_window``) is chosen. Below it a turning point without a pause,
#: smoothed over the window, looks as still as a rest, and cutting there splits
#: one motion into strokes. False: candidates from 2 frames, the method before
#: (2026-12-22; held-out vocabulary F1 0.87 -> 0.88 on seeds 0-19 and
#: 0.77 -> 0.80 on 100-119, a slower person's 0.49 -> 0.52, never lower in twelve
#: conditions; docs/demo.md, "A rest no shorter than the speed's window").
REST_FLOOR_AT_WINDOW = True
#: With ``bouts``: a rest's still threshold is at least this many times the
#: session's 10th percentile of speed, the resting hand's own speed. With 5 mm of
#: sensor noise the resting hand is faster than 5 % of a motion's peak, so without
#: it the rests between repetitions are not still and a bout runs over several;
#: 2 and 5 gave the same as 3 (docs/demo.md, "Whole movements, rest to rest").
BOUT_NOISE_FACTOR = 3.0
#: With ``bouts``: keywords whose bouts are the same movements are one key motion
#: (:func:`same_movements`). False: every keyword (group of spellings) is a key
#: motion of its own, the method before 2026-12-23, where a keyword read over one
#: loop of a figure-eight is a second key motion that performs the whole figure-eight
#: (docs/demo.md, "One key motion per movement").
MERGE_SAME_MOVEMENTS = True

#: With ``bouts`` and ``split_rest="auto"``, whether the bouts choose their own rest
#: (:func:`choose_bout_rest`: at least the cut's, the one at which each keyword's whole
#: movements are most alike in length). False is the method before (2026-12-23), where
#: bouts end at rests as long as the cut's; for a person who pauses long inside a
#: motion the cut's criterion is flat and chose the shortest rest, so bouts were
#: strokes (a slower person's held-out vocabulary 0.58 -> 0.78, docs/demo.md,
#: "The bouts' own rest").
BOUT_REST_CHOSEN = True

#: With ``split_rest="auto"``, whether the rest is the shortest candidate whose
#: spread is within one standard error of the smallest (the one-standard-error
#: rule of Breiman et al. 1984; :func:`choose_rest`), instead of the smallest
#: itself. The spread is a mean over keywords of a few occurrences each, so near
#: its minimum the curve is often flat within its noise, and its smallest value then
#: sometimes lies at a rest that joins repetitions (fourth vocabulary seed 18: 0.248
#: at 30 frames against 0.250 at 10). Not a default yet (2026-12-23; docs/demo.md,
#: "The shortest rest within its noise").
REST_WITHIN_SE = False

#: With ``group_variants`` and ``trim``, whether keyword groups whose spellings differ
#: only in which rest letter they hold are one key motion (:func:`rest_letters`,
#: :func:`alike_at_rest`). The rest posture often splits over several states, and with
#: more sensor noise a motion that passes through it is then spelled once per rest
#: state (the held-out beckon at 5 mm: ``5 0 5 0``, ``5 1 5 1``, ``5 2 5 2``). Not a
#: default yet (2026-12-24; docs/demo.md, "Rest letters alike").
REST_LETTERS_ALIKE = False

#: With ``trim``, where the sensor is noisy (:func:`trim_floor`): a keyword's first
#: or last letter that is a rest letter (:func:`rest_letters`) is trimmed where the
#: speed rises out of the rest's own noise (:data:`BOUT_NOISE_FACTOR` times the
#: sessions' 10th percentile of speed), not only above 5 % of the motion's peak.
#: With 4-5 mm of sensor noise a resting hand is faster than 5 % of a small
#: motion's peak, the trim kept the rests around a repetition and the join ran
#: over several repetitions; letters of the motion itself keep the 5 % rule, so
#: pauses inside a motion are not cut as rests. With a quieter sensor (the
#: default person's 1 mm, 3 mm) nothing changes. False: the 5 % rule alone, the
#: method before (2026-12-24; 5 mm held-out vocabulary F1 0.77 -> 0.91, fifth
#: 0.88 -> 0.94, on seeds 100-119 0.78 -> 0.91 and 0.79 -> 0.90; docs/demo.md,
#: "Rests in the noise").
TRIM_REST_AT_FLOOR = True
#: With ``bouts`` and ``split_rest="auto"``: the bouts' rest is no shorter than the
#: gap between the person's pauses and rests (:func:`still_gap`, Otsu's threshold on
#: the log durations of the sessions' stills). A person who pauses long inside a
#: motion (0.2-0.8 s) has both kinds of still between 5 and 20 frames, and the bouts'
#: criterion (their lengths most alike) is then often flat from strokes to whole
#: motions, so a bout was a stroke or half a beckon. False: from the cut's rest up, the
#: method before (2026-12-24; the slower person's held-out vocabulary 0.83 -> 0.96 on
#: seeds 100-119; docs/demo.md, "Pauses and rests apart").
REST_FROM_STILLS = True
#: With ``split_rest="auto"`` and ``trim``: the cut's rest is at most the gap between
#: the person's pauses and rests (:func:`still_gap`). The cut joins a keyword's
#: occurrences across stills shorter than its rest, and a still as long as the gap is
#: a rest between two movements, so a longer rest joins repetitions; where its
#: criterion (occurrence lengths most alike) is flat it sometimes chose one
#: (fourth vocabulary, seed 18: rest 30 frames, F1 0.51). The gap is taken over the
#: stills no shorter than the cut's shortest rest (``still_gap(shortest=)``), not over
#: the turning points. False: any rest, the method before (2026-12-24; docs/demo.md,
#: "No cut across a rest").
CUT_WITHIN_GAP = True
#: With ``trim``: a keyword group whose keyword is spelled with rest letters alone
#: (:func:`rest_letters`) is not a key motion. It reads the person at rest; with bouts
#: its occurrences stretch over every movement that starts from rest, and as a key
#: motion it merged real motions into itself (:func:`same_movements`) and was
#: demonstrated for nothing. False: every keyword group a key motion, the method before
#: (2026-12-24; docs/demo.md, "No cut across a rest").
MOVING_KEYWORDS = True


def method_constants() -> dict[str, float | bool]:
    """The module constants that shape a fit beyond the learner's settings, as they are now.

    :data:`keymotion.movement.STILL_HYSTERESIS` (where a rest ends, in training
    and in recognition), :data:`keymotion.motion.CENTRED_EXEMPLAR` (which
    occurrence a key motion is performed as), :data:`REST_FLOOR_AT_WINDOW`
    (the shortest rest ``split_rest="auto"`` may choose) and
    :data:`BOUT_NOISE_FACTOR` (the noise floor of a rest, with ``bouts``),
    :data:`MERGE_SAME_MOVEMENTS` (keywords of the same movements as one key motion,
    with ``bouts``), :data:`CHAINED_VARIANTS` (how ``group_variants`` groups
    spellings), :data:`BOUT_REST_CHOSEN` (the bouts' own rest),
    :data:`REST_WITHIN_SE` (how the cut's rest is read off its curve),
    :data:`REST_LETTERS_ALIKE` (spellings alike but for rest letters grouped) and
    :data:`SPREAD_OVER_ALL` (the shape merge's and the training check's spread),
    :data:`TRIM_REST_AT_FLOOR` (rest letters trimmed at the noise floor),
    :data:`REST_FROM_STILLS` (the bouts' rest no shorter than the pauses),
    :data:`CUT_WITHIN_GAP` (the cut's rest no longer than the gap between
    pauses and rests) and :data:`MOVING_KEYWORDS` (no key motion of rest
    letters alone). A
    saved model records them (``fit.constants`` of ``model.json``), and loading one learned with
    other values warns, since a benchmark that patches one of them makes a model
    that this keymotion's settings alone would not.
    """
    return {
        "still_hysteresis": float(_movement.STILL_HYSTERESIS),
        "centred_exemplar": bool(_motion.CENTRED_EXEMPLAR),
        "rest_floor_at_window": bool(REST_FLOOR_AT_WINDOW),
        "bout_noise_factor": float(BOUT_NOISE_FACTOR),
        "merge_same_movements": bool(MERGE_SAME_MOVEMENTS),
        "chained_variants": bool(CHAINED_VARIANTS),
        "bout_rest_chosen": bool(BOUT_REST_CHOSEN),
        "rest_within_se": bool(REST_WITHIN_SE),
        "rest_letters_alike": bool(REST_LETTERS_ALIKE),
        "spread_over_all": bool(SPREAD_OVER_ALL),
        "trim_rest_at_floor": bool(TRIM_REST_AT_FLOOR),
        "rest_from_stills": bool(REST_FROM_STILLS),
        "cut_within_gap": bool(CUT_WITHIN_GAP),
        "moving_keywords": bool(MOVING_KEYWORDS),
    }


#: Named configurations (``KeyMotionLearner.from_method``, ``keymotion learn --method``).
#:
#: ``"paper"`` is the paper's pipeline exactly as SPEC specifies (the class defaults).
#: ``"keymotion"`` is what the benchmarks favour on realistic motion
#: (docs/demo.md, docs/benchmarks.md): transitions learned by EM instead of the
#: fixed sticky ``Z``, shrunk towards the paper's sticky ``Z`` by a Dirichlet prior
#: worth half the data (``transition_weight=0.5``: fewer flickering states; on
#: physio-pted motif F1 0.27 -> 0.32, higher on all 5 seeds), 50 EM iterations
#: with 3 restarts started from k-means of windowed frame statistics (mean,
#: spread and speed at three scales; ``init="windows"``: mocap6 Hamming 0.387 ->
#: 0.254 over 5 seeds, tutor F1 higher on 40 unseen seeds; docs/demo.md), and the MDL chunker
#: (description-length gain criterion, one-edit tolerant recognition) instead of
#: Umemura's thresholds, with its second search over the words (``phrases``: a
#: motion made of several strokes is one keyword; physio-pted motif F1 0.30 -> 0.35
#: with the one-window start, higher on all 5 seeds); of the restarts it keeps the
#: one whose documents the chunker codes shortest (``restart_criterion``; tutor
#: F1 0.81 -> 0.97 on the paper's vocabulary's seeds 0-19, physio-pted level;
#: docs/demo.md, "Which restart"). Both keymotion methods number the letters by
#: use (``sort_states``: letter 0 is the most used state, usually the rest, so
#: letters compare across runs); the chunker's result does not depend on the
#: letters' names, so this renames and changes nothing else.
#: ``"keymotion"`` also decodes with Viterbi and every state at least 0.5 s long
#: (``min_state``, in seconds, which :meth:`KeyMotionLearner.from_method` turns
#: into ``decode="viterbi"`` and ``min_duration`` frames at the ``rate`` it is
#: given): the chatter between two states that spells one repetition many ways is
#: gone (physio-pted motif F1 0.369 -> 0.512, above the matrix profile's 0.410,
#: with every shortest state from 0.3 to 1 s above it; mocap6 and cmu86, not
#: looked at when choosing it, Hamming 0.254 -> 0.251 and 0.295 -> 0.291;
#: docs/min_state.md). Positions keep the per-frame argmax: the tutor's strokes
#: last 0.15-0.8 s and its F1 falls with a shortest state over 0.2 s.
#: ``"keymotion-positions"`` is ``"keymotion"`` for positions (markers, keypoints,
#: the simulated tutor's hand, ``keymotion demo``): occurrences trimmed to the
#: movement (:data:`keymotion.movement.POSITION_TRIM`), repeats without a rest
#: joined, occurrences cut at rests and joined across pauses, the rest chosen from
#: the data, no shorter than the speed's window (``split_rest="auto"``,
#: :data:`REST_FLOOR_AT_WINDOW`: tutor F1 0.89 -> 0.95 and 0.62 -> 0.73 on the
#: alternative and held-out vocabularies, never lower on 40 unseen seeds or with a
#: person who pauses and rests about twice or half as long; docs/demo.md, "Cut at
#: rests"), keywords one edit apart grouped as spellings of one key motion
#: (``group_variants``; tutor F1 on the held-out vocabulary 0.38 -> 0.62, higher
#: on all three vocabularies; physio-pted lower, so ``"keymotion"`` does not group;
#: docs/demo.md, "Spelling variants"), key motions learned from what the person
#: performs in one go (``joined_motions``: the held-out vocabulary's circle, read as
#: two half circles, is performed whole; docs/demo.md, "Joined motions"), and no
#: prior on ``Z`` (on the tutor's hand positions the prior lowered motif F1 over 40
#: unseen seeds, 0.76 -> 0.71 on the paper's vocabulary; docs/demo.md) and no
#: phrases (no gain on the tutor; docs/demo.md), and every occurrence aligned to its
#: key motion's own trajectory by subsequence DTW (``align``: held-out vocabulary
#: 0.76 -> 0.84, 0.68 -> 0.77 on 40 unseen seeds, the other two level; docs/demo.md,
#: "Aligned occurrences"), and the robot performing each key motion's most typical
#: recorded occurrence instead of its AR rollout (``perform="exemplar"``; docs/demo.md,
#: "Performed as an exemplar"), and every occurrence extended to its whole movement,
#: rest to rest, with keywords of the same movements one key motion (``bouts``, since
#: 2026-12-23: tutor F1 0.73 -> 0.88 on the fourth vocabulary, 0.80 -> 0.89 on the fifth,
#: 0.88 -> 0.91 on the held-out one, both motions kept in 99 of 100 seeds against 70, the
#: filter exact as often; with a slower or noisier person exact less often on the
#: held-out vocabulary; docs/demo.md, "Whole movements, rest to rest" and "One key motion
#: per movement"), and key motions of one shape one key motion (``merge_shapes``, since
#: 2026-12-24: held-out 0.91 -> 0.94, fifth 0.90 -> 0.92, a third to a half fewer
#: meaningful key motions; docs/demo.md, "Key motions of one shape"), and an occurrence
#: recognised in a new recording only where it looks like its key motion (``verify_shape``
#: 2.0, since 2026-12-24: over 500 tutor runs the filter exact in 492 against 485, both
#: motions kept in 490 against 486, none fewer; docs/demo.md, "Recognised where it looks
#: like the key motion").

METHODS: Mapping[str, Mapping[str, Any]] = {
    "paper": {
        "n_states": 10,
        "n_iter": 5,
        "n_init": 1,
        "init": "random",
        "fit_transitions": False,
        "transition_weight": 0.0,
        "extractor": "umemura",
        "chunker": None,
        "trim": None,
        "join_repeats": False,
        "group_variants": False,
        "joined_motions": False,
        "split_rest": 0,
        "restart_criterion": "likelihood",
        "sort_states": False,
        "min_state": None,
        "align": False,
        "bouts": False,
        "merge_shapes": False,
        "verify_shape": None,
        "perform": "rollout",
    },
    "keymotion": {
        "n_states": 10,
        "n_iter": 50,
        "n_init": 3,
        "init": "windows",
        "fit_transitions": True,
        "transition_weight": 0.5,
        "extractor": "mdl",
        "chunker": {"criterion": "gain", "phrases": True},
        "trim": None,
        "join_repeats": False,
        "group_variants": False,
        "joined_motions": False,
        "split_rest": 0,
        "restart_criterion": "description_length",
        "sort_states": True,
        "min_state": 0.5,
        "align": False,
        "bouts": False,
        "merge_shapes": False,
        "verify_shape": None,
        "perform": "rollout",
    },
    "keymotion-positions": {
        "n_states": 10,
        "n_iter": 50,
        "n_init": 3,
        "init": "windows",
        "fit_transitions": True,
        "transition_weight": 0.0,
        "extractor": "mdl",
        "chunker": {"criterion": "gain", "phrases": False},
        "trim": POSITION_TRIM,
        "join_repeats": True,
        "group_variants": True,
        "joined_motions": True,
        "split_rest": "auto",
        "restart_criterion": "description_length",
        "sort_states": True,
        "min_state": None,
        "align": True,
        "bouts": True,
        "merge_shapes": True,
        "verify_shape": 2.0,
        "perform": "exemplar",
    },
}


@dataclass(frozen=True)
class Occurrence:
    """Where a keyword stands in a session: frames ``start .. stop - 1`` (stop exclusive).

    ``session`` indexes the list of sessions given to ``fit``; ``start``/``stop``
    index that session's rows.
    """

    session: int
    start: int
    stop: int
    keyword: Letters

    @property
    def n_frames(self) -> int:
        return self.stop - self.start

    def holds(self, span: tuple[int, int, int] | None) -> bool:
        """Whether the ``(session, start, stop)`` frames ``span`` lie inside this occurrence."""
        return span is not None and (
            self.session == span[0] and self.start <= span[1] and span[2] <= self.stop
        )


class KeyMotionLearner:
    """Learn key motions from unsegmented sessions (paper phases 1–2, SPEC §2–§5).

    Parameters
    ----------
    n_states, n_iter, order, constant, self_transition, fit_transitions, transition_prior, \
    transition_weight, fit_pi, reg_covar, init, init_window, n_init, tol : see
        :class:`keymotion.SARM`.
    extractor : {"umemura", "mdl"}, default "umemura"
        The keyword extractor: ``"umemura"`` is the paper's (SPEC §4,
        :func:`keymotion.keywords.extract_keywords`); ``"mdl"`` is the
        minimum-description-length chunker
        (:func:`keymotion.chunking.extract_keywords_mdl`), which has no
        thresholds and recognises keywords with one letter inserted, dropped
        or substituted.
    ub, ma, fmax, score_min, max_n : see :class:`keymotion.keywords.ExtractorConfig`.
        Defaults are the paper's (UB 0.9, MA 2, F_max 0.4, score_min -0.5).
        Used by ``extractor="umemura"`` only; ignored with ``"mdl"``.
    chunker : dict, optional
        Settings of the MDL chunker, the keyword arguments of
        :class:`keymotion.chunking.ChunkerConfig` (``min_count``,
        ``max_length``, ``criterion``, ``tolerant``, ``phrases``, ``shift``), e.g.
        ``{"criterion": "gain"}``. Used by ``extractor="mdl"`` only; ``None``
        means the chunker's defaults.
    decode : {"map", "viterbi"}, default "map"
        How documents are read off the SARM (the paper: per-frame argmax, Eq. 11).
    min_duration : int, default 1
        With ``decode="viterbi"``, the shortest run a letter may have, in frames
        (removes state flicker; see :meth:`SARM.decode`).
    sort_states : bool, default False
        Number the letters by how much each state is used (see :class:`SARM`).
    adapt_prior : float or None, default None
        Every state gets a version for each group of training sessions (each
        session by default; a person with ``fit(..., groups=)``), tied to the
        shared state by a prior worth this many frames (see :class:`SARM`). The
        training documents are read with their group's version; new recordings
        (recognition, reactions) and the key motions use the shared states,
        so :func:`keymotion.io.save_learner` keeps only those: a loaded learner
        recognises as the fitted one does. None: one version for all (the
        paper's model).
    anneal : float in (0, 1] or None, default None
        EM with deterministic annealing from this inverse temperature (see
        :class:`SARM`); None: plain EM.
    trim : float in (0, 1) or None, default None
        Trim every occurrence (training and recognised) to its movement:
        drop the leading and trailing frames whose speed is below ``trim``
        times the occurrence's peak speed (movement onset and offset,
        :func:`keymotion.movement.trim_span`). A keyword that begins or ends
        with a rest letter otherwise covers the whole rest. Where the sensor
        is noisy, a rest letter at either end is still below the rest's own
        noise floor too (``trim_floor_``, :data:`TRIM_REST_AT_FLOOR`). ``None`` keeps
        the letters' whole runs (SPEC). Letters, keywords and motions are
        unchanged.
    trim_window : int, default 5
        Frames of the moving average applied before the speed is taken
        (:func:`keymotion.movement.movement_speed`).
    join_repeats : bool, default False
        With ``trim``: consecutive occurrences of the same keyword with no
        still frame between them (the hand never came to rest) are one
        occurrence, the key motion performed several times in one movement
        (the cycles of a wave, the two halves of a square that the letters
        spell alike). Repetitions separated by a rest stay apart.
    join_gap : int, default 0
        With ``join_repeats``: also join occurrences whose trimmed spans are at
        most this many frames apart (a brief pause at a turning point, which
        trimming treats as still). 0 joins only occurrences that touch. A
        pause shorter than the person's rests between motions is what this is
        for; on the simulated tutor 10 frames (0.4 s) raise motif-set F1 on two
        of three vocabularies, but that is also the tutor's longest pause
        (docs/demo.md, "Pauses inside a movement"). ``split_rest="auto"``
        chooses it from the data.
    split_rest : int or "auto", default 0
        With ``trim``: cut every occurrence (training and recognised) where
        the hand is still inside it for at least this many frames, a rest
        between two movements rather than a pause within one
        (:func:`keymotion.movement.split_span`; still from below ``trim``
        times the occurrence's peak speed until the speed reaches twice that,
        :func:`keymotion.movement.still_frames`); each piece is an occurrence
        of the keyword, covering the letters under it. 0 never cuts. It is
        the other side of ``join_gap``: with ``join_gap = split_rest - 1``
        still stretches shorter than ``split_rest`` frames are pauses (joined
        across) and longer ones are rests (cut at). A keyword whose letters
        run over a rest (a cycle of strokes through the rest posture, read
        twice) then still finds each repetition. On the simulated tutor 12
        frames (0.48 s, with ``join_gap=11``) raise motif-set F1 on all three
        vocabularies, but 0.5 s is also where that tutor's rests begin.
        ``"auto"`` (``"keymotion-positions"``; ``join_gap`` left at 0) chooses
        ``N`` from the data, the one that makes each keyword's occurrences most
        alike in length (:func:`choose_rest`), no shorter than ``trim_window``
        (:data:`REST_FLOOR_AT_WINDOW`) and no longer than the gap between the
        person's pauses and rests (:data:`CUT_WITHIN_GAP`), and sets ``join_gap = N - 1``;
        ``rest_curve_`` holds what it chose from (docs/demo.md, "Cut at
        rests"). Without ``trim`` or ``join_repeats``, ``"auto"`` cuts nothing.
    group_variants : bool, default False
        Treat keywords one edit apart (a letter inserted, dropped or
        substituted, the edits the MDL chunker's recogniser forgives), or one
        of four or more letters inside a longer one, as spellings of one key
        motion: every keyword of three or more letters joins the group of the
        most frequent spelling it is so linked to (:func:`variant_groups`; not
        by chains of links, :data:`CHAINED_VARIANTS`), each group
        is represented by its most frequent spelling, and its occurrences are
        those of all its spellings (joined across spellings with
        ``join_repeats``). A motion read with an extra letter now and then (a
        slow stretch, a brief pause) otherwise splits into several keywords,
        each covering part of its repetitions; on the simulated tutor
        grouping raises motif-set F1 on every vocabulary, on physio-pted it
        lowers it (docs/demo.md, "Spelling variants").
    joined_motions : bool, default False
        With ``join_repeats``: learn a key motion from what the person
        typically performs in one go. When most of a keyword's joined
        occurrences join two or more (the median number of parts is ``k >= 2``:
        the person draws the motion as two halves that the letters spell as
        one word each, a circle read as its half circle twice), its motion
        (:attr:`KeyMotion.letters`) is that of the most frequent letter string
        among the joined occurrences of ``k`` parts, learned from the joined
        occurrences that read it (:func:`typical_reading`); otherwise the
        keyword's own. The keyword, its occurrences and its recognition are
        unchanged. Without it the robot performs the half circle, which the
        person does not answer (docs/demo.md, "Joined motions").
    align : bool, default False
        Re-align every key motion's training occurrences to its own trajectory
        (:mod:`keymotion.alignment`): the medoid of its occurrences under DTW is
        looked for along the sessions with subsequence DTW, and a match that
        overlaps an occurrence by half or more and is at least as long replaces
        it. The letters still say where a key motion was performed; the
        trajectory says where it starts and stops, whatever pauses and letters
        a repetition has: a circle found as its half circle grows to the whole
        circle. On the simulated tutor's held-out vocabulary motif-set F1 rises
        (0.76 -> 0.84 on seeds 0-19, 0.68 -> 0.77 on unseen seeds 100-139),
        the other two stay level, and physio-pted's IMU is level; with 15 mm
        of sensor noise it falls (0.53 -> 0.48), where the letters'
        occurrences are already runs of repetitions (docs/demo.md, "Aligned
        occurrences"). Letters, keywords and motions are unchanged; the
        training occurrences and the spans :meth:`recognize` returns move.
    bouts : bool, default False
        With ``trim`` and a rest (``split_rest``): extend every occurrence,
        after alignment, to the whole movement it is part of, from the rest
        before it to the rest after it (:func:`keymotion.movement.movement_bout`,
        a gesture unit), and merge a keyword's occurrences that then overlap.
        A keyword read over one loop of a figure-eight or half a circle then
        has the whole motion as its occurrence, in training and in
        :meth:`recognize`, and the robot performs the whole motion
        (``perform="exemplar"``). Still pauses shorter than the rest are
        crossed; a rest is still below the occurrence's threshold but never
        below :data:`BOUT_NOISE_FACTOR` times the session's resting speed, so
        sensor noise does not hide it. Keywords whose bouts are then the same
        movements are one key motion (:func:`same_movements`, ``merged_``,
        :data:`MERGE_SAME_MOVEMENTS`): the one that reads the most of them
        stands for the others, its occurrences are all of theirs, and
        :meth:`recognize` reports it for any of their spellings. With
        ``split_rest="auto"`` the rest that ends a bout is chosen on the bouts
        (``bout_rest_``, :func:`choose_bout_rest`, :data:`BOUT_REST_CHOSEN`; a
        slower person's held-out vocabulary 0.58 -> 0.78).
        On for ``"keymotion-positions"``: on the simulated tutor motif-set F1 rises
        (fourth vocabulary 0.73 -> 0.88, fifth 0.80 -> 0.89, held-out 0.88 ->
        0.91) and both motions are kept in 99 of 100 seeds against 70
        (docs/demo.md, "Whole movements, rest to rest" and "One key motion
        per movement").
    merge_shapes : bool, default False
        With ``bouts``: key motions whose exemplars' trajectories are within
        their spread of each other (over all their occurrences since
        2026-12-24, :data:`SPREAD_OVER_ALL`) become one (:func:`same_shapes`), after
        the merge of the same movements: two whole readings of one motion
        that occur in different repetitions. ``merged_`` then lists every
        keyword group a key motion stands for, and it performs what its own
        keyword performed before the merge; ``movements_`` keeps the key
        motions before the merge, and :func:`keymotion.interaction.role_reversal`
        reads the person's answers both ways (:meth:`recognize`, ``members``).
        On for ``"keymotion-positions"`` (since 2026-12-24): over 500 tutor runs
        (five vocabularies; unseen seeds; a slower and a noisier person) motif-set
        F1 rises on the held-out vocabulary (0.91 -> 0.94; slower person 0.78 ->
        0.86) and the fifth (0.90 -> 0.92), level on the others, the filter exact
        in 485 runs against 484, both motions kept in 486 against 490, and the
        list of meaningful key motions a third to a half shorter (docs/demo.md,
        "Key motions of one shape", "Answers read both ways").
    verify_shape : float or None, default None
        With ``perform="exemplar"``: an occurrence that :meth:`recognize` finds
        in a new recording counts only where it looks like its key motion, its
        DTW distance to the key motion's exemplar (both minus their mean frame)
        at most this many times the key motion's *spread*
        (:func:`shape_spread`, ``shape_spreads_``: the median distance of its
        training occurrences). The letters say where a key motion may be; the
        trajectory confirms it, so a spelling that also reads rest and small
        movements (the slower person's beckon, ``3 0 3 0``, read in 4 of 20
        idle windows at 2.9-3.6 spreads, in the person's answers at a median of
        1.1) is not "recognised" in idle behaviour. The training occurrences
        are checked the same way once the spreads are measured (the one that
        holds the exemplar is kept), so ``occurrences_`` lists where the
        person performed the key motion, not every reading of its letters.
        2.0 for ``"keymotion-positions"`` (since 2026-12-24): over
        500 tutor runs the filter keeps exactly the meaningful key motions in
        492 against 485 and both motions in 490 against 486, none fewer
        (docs/demo.md, "Recognised where it looks like the key motion"); with
        the training occurrences checked too, motif-set F1 rises in 18 of 20
        vocabulary-person cells, the paper vocabulary's two level (held-out
        0.94 -> 0.97, fourth 0.86 -> 0.88, slower person's fourth 0.74 -> 0.81;
        "Training occurrences checked the same way"). The training check's
        spread is measured over all the occurrences, recognition's over the
        first :data:`SPREAD_OCCURRENCES` (since 2026-12-24, with the shape
        merge's: fourth 0.88 -> 0.91, slower person's fourth 0.81 -> 0.86,
        the filter exact in 491 of 500 runs against 492; "The spread over all
        occurrences"). None reads occurrences from the letters alone.
    perform : {"rollout", "exemplar"}, default "rollout"
        What the robot performs for a keyword (:attr:`KeyMotion.trajectory`).
        ``"rollout"``: the noise-free AR rollout of its letters with their mean
        durations (SPEC M1-M3, the paper). ``"exemplar"``: the recorded frames
        of its most typical occurrence, the medoid of its (with ``align``,
        aligned) occurrences' shapes under DTW, each minus its mean frame
        (:func:`keymotion.motion.exemplar_motion`).
        A rollout of linear regimes need not look like the motion the letters
        were read from; the exemplar is one the person performed. On the
        simulated tutor's held-out vocabulary, the seeds in which both
        meaningful motions are kept rose from 7 to 16 of 20 (docs/demo.md,
        "Performed as an exemplar"). Only what is performed changes; letters,
        keywords and occurrences do not. Meant for positions: an exemplar of
        IMU channels is no more a command than their rollout.
    restart_criterion : {"likelihood", "description_length"}, default "likelihood"
        Which of the ``n_init`` EM restarts the learner keeps. ``"likelihood"``
        is the SARM's own choice, the highest log-likelihood.
        ``"description_length"`` (``extractor="mdl"`` only) writes the
        documents and runs the MDL chunker for every restart and keeps the one
        whose documents have the shortest description (lexicon + corpus + edit
        channel, :attr:`ChunkExtraction.description_length`): the letters that
        read most like repeated words. On the simulated tutor that picks
        restarts that find the motions more often (motif-set F1 0.81 -> 0.97 on
        the paper's vocabulary), where the likelihood does not tell them apart
        (docs/demo.md, "Which restart").
        It costs one chunker run per restart.
    random_state : int, Generator or None
    progress : bool, default False
        Progress bar over EM.

    Attributes
    ----------
    model_ : SARM
    documents_ : list of Document
        One per session; letter runs index the session's frames.
    extraction_ : Extraction or ChunkExtraction
        Word list, segmentations and keywords (a
        :class:`keymotion.chunking.ChunkExtraction` with ``extractor="mdl"``).
    keywords_ : tuple of tuple of int
        The keywords, longest first (with ``group_variants``, one per group:
        its most frequent spelling; with ``bouts``, one per key motion:
        :attr:`merged_`'s keys).
    variants_ : dict keyword -> tuple of tuple of int
        Every extracted keyword group and its spellings, its representative
        first (just itself without ``group_variants``); before ``bouts``
        merges them, so it may hold keywords that are not in ``keywords_``.
        With ``trim`` and :data:`MOVING_KEYWORDS`, not the groups whose
        keyword is spelled with ``rest_letters_`` alone: the extraction's
        keywords (``extraction_.keywords``) may hold more.
    rest_letters_ : tuple of int
        With ``trim`` and :data:`TRIM_REST_AT_FLOOR`, :data:`MOVING_KEYWORDS` or
        :data:`REST_LETTERS_ALIKE` (with ``group_variants``): the letters most of
        whose frames are still (:func:`rest_letters`), which the trim cuts at
        ``trim_floor_``, no key motion is spelled with alone and ``variants_``
        (with :data:`REST_LETTERS_ALIKE`) reads as one; empty otherwise.
    trim_floor_ : float
        With ``trim`` and :data:`TRIM_REST_AT_FLOOR`: the speed below which a rest
        letter at either end of an occurrence is still, in training and in
        recognition (:func:`trim_floor`); 0, the 5 % rule alone, where the sensor
        is quiet enough for it.
    merged_ : dict keyword -> tuple of tuple of int
        With ``bouts``: every key motion's keyword, first, and the keyword
        groups (keys of ``variants_``) whose movements are its own
        (:func:`same_movements`; with ``merge_shapes``, also those of the key
        motions of its shape); without, every keyword alone.
        :meth:`spellings` gives all the spellings a key motion stands for.
    movements_ : dict keyword -> tuple of tuple of int
        ``merged_`` before ``merge_shapes`` merged key motions of one shape
        (the same without it): the key motions of :func:`same_movements`.
        ``recognize(X, members=True)`` reads those merged into another on
        their own too.
    restart_description_lengths_ : ndarray, shape (n_init,) or None
        With ``restart_criterion="description_length"``: every restart's
        description length in bits (``model_.restart_`` is the shortest's);
        None otherwise.
    motions_ : dict keyword -> KeyMotion
        What the robot performs for each keyword (its letters are the
        keyword's, or with ``joined_motions`` possibly its typical reading;
        with ``perform="exemplar"`` its trajectory is a recorded occurrence).
    occurrences_ : dict keyword -> list of Occurrence
        Where each keyword stands in the training sessions; with
        ``extractor="mdl"`` this includes repetitions read with one edit
        (:meth:`ChunkExtraction.occurrence_spans`), while ``motions_`` are
        learned from the exact repetitions only. With ``align`` the spans are
        the aligned ones; with ``verify_shape`` only those that look like
        their key motion.
    templates_ : dict keyword -> ndarray, shape (m, D)
        With ``align``: every key motion's template, the medoid of its
        occurrences under DTW (:func:`keymotion.alignment.key_motion_template`;
        none for a keyword with fewer than two occurrences); empty otherwise.
    split_rest_, join_gap_ : int
        The rest (frames) at which occurrences are cut and the gap they are
        joined across, in training and in recognition: ``split_rest`` and
        ``join_gap`` as given, or as chosen with ``split_rest="auto"``.
    rest_curve_ : ndarray, shape (n_candidates, 2) or None
        With ``split_rest="auto"``: every candidate rest and the spread of
        occurrence lengths it gives (:func:`choose_rest`); None otherwise.
    bout_rest_ : int
        With ``bouts``: the shortest still that ends a bout, in training and
        in recognition; with ``split_rest="auto"`` chosen on the bouts
        (:func:`choose_bout_rest`, at least ``split_rest_`` and, with
        :data:`REST_FROM_STILLS`, the gap between pauses and rests,
        :func:`still_gap`), else ``split_rest_``. 0 without bouts.
    shape_spreads_ : dict keyword -> float
        With ``verify_shape``: every key motion's spread (:func:`shape_spread`,
        NaN for one without an occurrence of three frames), the unit of
        ``verify_shape`` in :meth:`recognize`, measured on the first
        :data:`SPREAD_OCCURRENCES` training occurrences before they are
        checked (the training check's own unit is the spread over all of
        them, not stored); empty otherwise.
    bout_rest_curve_ : ndarray, shape (n_candidates, 3) or None
        When ``bout_rest_`` was chosen: every candidate, the spread of the
        bouts' lengths and their number (:func:`choose_bout_rest`); None
        otherwise.

    Examples
    --------
    >>> from keymotion.datasets import make_motif_sessions
    >>> data = make_motif_sessions(random_state=0)
    >>> learner = KeyMotionLearner(n_states=6, n_iter=20, random_state=0).fit(data.sessions)
    >>> all(len(k) >= 2 for k in learner.keywords_)
    True
    """

    def __init__(
        self,
        n_states: int = 10,
        n_iter: int = 5,
        *,
        order: int = 1,
        constant: float | None = PAPER_CONSTANT,
        self_transition: float = PAPER_SELF_TRANSITION,
        fit_transitions: bool = False,
        transition_prior: float = 0.0,
        transition_weight: float = 0.0,
        fit_pi: bool = False,
        reg_covar: float = 1e-6,
        init: Literal["random", "windows"] = "random",
        init_window: int | None = None,
        n_init: int = 1,
        tol: float | None = None,
        extractor: Literal["umemura", "mdl"] = "umemura",
        ub: float = 0.9,
        ma: int = 2,
        fmax: float = 0.4,
        score_min: float = -0.5,
        max_n: int | None = None,
        chunker: Mapping[str, Any] | None = None,
        decode: Literal["map", "viterbi"] = "map",
        min_duration: int = 1,
        sort_states: bool = False,
        adapt_prior: float | None = None,
        anneal: float | None = None,
        trim: float | None = None,
        trim_window: int = 5,
        join_repeats: bool = False,
        join_gap: int = 0,
        split_rest: int | Literal["auto"] = 0,
        group_variants: bool = False,
        joined_motions: bool = False,
        align: bool = False,
        bouts: bool = False,
        merge_shapes: bool = False,
        verify_shape: float | None = None,
        perform: Literal["rollout", "exemplar"] = "rollout",
        restart_criterion: Literal["likelihood", "description_length"] = "likelihood",
        random_state: int | np.random.Generator | None = None,
        progress: bool = False,
    ) -> None:
        self.n_states = n_states
        self.n_iter = n_iter
        self.order = order
        self.constant = constant
        self.self_transition = self_transition
        self.fit_transitions = fit_transitions
        self.transition_prior = transition_prior
        self.transition_weight = transition_weight
        self.fit_pi = fit_pi
        self.reg_covar = reg_covar
        self.init = init
        self.init_window = init_window
        self.n_init = n_init
        self.tol = tol
        self.extractor = extractor
        self.ub = ub
        self.ma = ma
        self.fmax = fmax
        self.score_min = score_min
        self.max_n = max_n
        self.chunker = chunker
        self.decode = decode
        self.min_duration = min_duration
        self.sort_states = sort_states
        self.adapt_prior = adapt_prior
        self.anneal = anneal
        self.trim = trim
        self.trim_window = trim_window
        self.join_repeats = join_repeats
        self.join_gap = join_gap
        self.split_rest = split_rest
        self.group_variants = group_variants
        self.joined_motions = joined_motions
        self.align = align
        self.bouts = bouts
        self.merge_shapes = merge_shapes
        self.verify_shape = verify_shape
        self.perform = perform
        self.restart_criterion = restart_criterion
        self.random_state = random_state
        self.progress = progress

    @classmethod
    def from_method(
        cls, method: str = "keymotion", *, rate: float | None = None, **overrides: Any
    ) -> KeyMotionLearner:
        """A learner with the settings of a named method (:data:`METHODS`), then ``overrides``.

        Parameters
        ----------
        method : {"keymotion", "keymotion-positions", "paper"}
            ``"paper"`` reproduces the paper's pipeline (SPEC); ``"keymotion"``
            is the improved default of the command line; ``"keymotion-positions"``
            is that method for position data (markers, keypoints).
        rate : float, optional
            Frames per second of the sessions. Needed by a method with a shortest
            state in seconds (``"keymotion"``: 0.5 s), which becomes
            ``decode="viterbi"`` with ``min_duration=round(min_state * rate)``
            frames (:func:`keymotion.sarm.min_duration_for`).
        **overrides
            Any constructor argument, e.g. ``random_state=0`` or ``n_states=8``,
            and ``min_state`` (seconds; 0 or None decodes per frame, the paper's
            Eq. 11). ``decode`` or ``min_duration`` given without ``min_state``
            replace the method's shortest state. A ``transition_prior``
            (pseudo-counts) replaces the method's ``transition_weight`` unless
            that is given too; ``extractor="umemura"`` sets
            ``restart_criterion="likelihood"`` and ``join_repeats=False`` sets
            ``joined_motions=False`` unless those are given too.

        Raises
        ------
        InvalidInputError
            If the method or ``min_state`` asks for a shortest state in seconds
            and no ``rate`` is given.

        Examples
        --------
        >>> KeyMotionLearner.from_method("paper").n_iter
        5
        >>> learner = KeyMotionLearner.from_method("keymotion", rate=25.0)
        >>> learner.decode, learner.min_duration
        ('viterbi', 12)
        """
        return cls(**method_settings(method, rate=rate, **overrides))

    @property
    def sarm(self) -> SARM:
        """An unfitted SARM with this learner's model settings."""
        return SARM(
            n_states=self.n_states,
            n_iter=self.n_iter,
            order=self.order,
            constant=self.constant,
            self_transition=self.self_transition,
            fit_transitions=self.fit_transitions,
            transition_prior=self.transition_prior,
            transition_weight=self.transition_weight,
            fit_pi=self.fit_pi,
            reg_covar=self.reg_covar,
            init=self.init,
            init_window=self.init_window,
            n_init=self.n_init,
            tol=self.tol,
            sort_states=self.sort_states,
            adapt_prior=self.adapt_prior,
            anneal=self.anneal,
            random_state=self.random_state,
            progress=self.progress,
        )

    @property
    def extractor_config(self) -> ExtractorConfig | ChunkerConfig:
        """The keyword extractor's settings (:class:`ChunkerConfig` with ``extractor="mdl"``).

        Raises
        ------
        InvalidInputError
            If ``extractor`` is not one of the choices or a setting is out of range.
        InvalidTypeError
            If ``chunker`` is not a dict of :class:`ChunkerConfig` settings.
        """
        if self.extractor == "umemura":
            return ExtractorConfig(
                ub=self.ub, ma=self.ma, fmax=self.fmax, score_min=self.score_min, max_n=self.max_n
            )
        if self.extractor != "mdl":
            raise InvalidInputError(
                f"extractor must be 'umemura' (the paper's) or 'mdl' (MDL chunking), got "
                f"{self.extractor!r}."
            )
        options = {} if self.chunker is None else self.chunker
        if not isinstance(options, Mapping):
            raise InvalidTypeError(
                f"chunker must be None or a dict of ChunkerConfig settings, got "
                f"{type(options).__name__}; e.g. chunker={{'criterion': 'gain'}}."
            )
        known = tuple(f.name for f in dataclasses.fields(ChunkerConfig))
        unknown = sorted(str(key) for key in options if key not in known)
        if unknown:
            raise InvalidInputError(
                f"chunker has unknown setting(s) {', '.join(unknown)}; the settings are "
                f"{', '.join(known)} (see keymotion.chunking.ChunkerConfig)."
            )
        return ChunkerConfig(**options)

    def fit(
        self, sessions: Sequence[FloatArray], groups: Sequence[Hashable] | None = None
    ) -> KeyMotionLearner:
        """Fit the SARM, write documents, extract keywords and their motions.

        Parameters
        ----------
        sessions : list of ndarray, each (T_i, D)
            Recorded sessions, time first, without the constant column.
        groups : sequence of hashable, optional
            With ``adapt_prior``: the group of every session (e.g. the person
            recorded, or the recording a document was cut from). Default:
            every session its own group.
        """
        if self.decode not in ("map", "viterbi"):
            raise InvalidInputError(f"decode must be 'map' or 'viterbi', got {self.decode!r}.")
        config = self.extractor_config
        check_fraction(self.trim, "trim")
        _require_bool(self.join_repeats, "join_repeats")
        if self.join_repeats and self.trim is None:
            raise InvalidInputError(
                "join_repeats=True needs trim (e.g. trim=0.05): repetitions are joined where "
                "the trimmed occurrences touch."
            )
        if (
            isinstance(self.join_gap, bool)
            or not isinstance(self.join_gap, int | np.integer)
            or self.join_gap < 0
        ):
            raise InvalidInputError(
                f"join_gap must be an integer number of frames >= 0, got {self.join_gap!r}."
            )
        if self.join_gap and not self.join_repeats:
            raise InvalidInputError(
                f"join_gap={self.join_gap} needs join_repeats=True: it says how far apart "
                "joined occurrences may be."
            )
        wants_auto = isinstance(self.split_rest, str) and self.split_rest == "auto"
        if wants_auto and self.join_gap:
            raise InvalidInputError(
                f"split_rest='auto' sets join_gap to the chosen rest minus one; got "
                f"join_gap={self.join_gap!r} too. Pass split_rest=0 to join across "
                "join_gap frames without cutting, or split_rest in frames."
            )
        if not wants_auto and check_rest(self.split_rest) and self.trim is None:
            raise InvalidInputError(
                f"split_rest={self.split_rest} needs trim (e.g. trim=0.05): a frame is still "
                "when its speed is below trim times the occurrence's peak speed."
            )
        _require_bool(self.group_variants, "group_variants")
        _require_bool(self.joined_motions, "joined_motions")
        if self.joined_motions and not self.join_repeats:
            raise InvalidInputError(
                "joined_motions=True needs join_repeats=True (and trim): a key motion is "
                "learned from the joined occurrences."
            )
        _require_bool(self.align, "align")
        _require_bool(self.bouts, "bouts")
        if self.bouts and (self.trim is None or (not wants_auto and self.split_rest == 0)):
            raise InvalidInputError(
                f"bouts=True needs trim and a rest (trim={self.trim!r}, split_rest="
                f"{self.split_rest!r}): a bout runs from one rest to the next. Pass e.g. "
                "trim=0.05, split_rest='auto' (method 'keymotion-positions'), or bouts=False "
                "(--no-bouts)."
            )
        _require_bool(self.merge_shapes, "merge_shapes")
        if self.merge_shapes and not self.bouts:
            raise InvalidInputError(
                "merge_shapes=True compares whole movements and needs bouts=True "
                "(method 'keymotion-positions'), or merge_shapes=False."
            )
        if self.perform not in PERFORM:
            raise InvalidInputError(
                f"perform must be one of {', '.join(map(repr, PERFORM))}, got {self.perform!r}: "
                "'rollout' for the AR rollout of the keyword (the paper), 'exemplar' for its "
                "most typical recorded occurrence."
            )
        if self.verify_shape is not None:
            if not _is_number(self.verify_shape) or not (
                math.isfinite(self.verify_shape) and self.verify_shape > 0
            ):
                raise InvalidInputError(
                    "verify_shape must be None or a positive number of spreads (e.g. 2.0), "
                    f"got {self.verify_shape!r}."
                )
            if self.perform != "exemplar":
                raise InvalidInputError(
                    f"verify_shape={self.verify_shape!r} compares a recognised occurrence with "
                    "its key motion's exemplar and needs perform='exemplar'; pass "
                    "verify_shape=None with perform='rollout'."
                )
        check_window(self.trim_window)
        if self.restart_criterion not in RESTART_CRITERIA:
            raise InvalidInputError(
                f"restart_criterion must be one of {', '.join(map(repr, RESTART_CRITERIA))}, "
                f"got {self.restart_criterion!r}."
            )
        by_length = self.restart_criterion == "description_length"
        if by_length and not isinstance(config, ChunkerConfig):
            raise InvalidInputError(
                "restart_criterion='description_length' needs extractor='mdl': Umemura's "
                "extractor gives no description length; use restart_criterion='likelihood'."
            )
        model = self.sarm.fit(sessions, groups=groups)
        sessions = _session_list(sessions)
        candidates = [model.restart(i) for i in range(self.n_init)] if by_length else [model]
        fits = [(m, *self._extract(m, sessions, config)) for m in candidates]
        self.restart_description_lengths_ = None
        if by_length:
            lengths = np.array([ex.description_length for _, _, ex in fits])  # type: ignore[union-attr]
            self.restart_description_lengths_ = lengths
            fits = [fits[int(np.argmin(lengths))]]
        self.model_, self.documents_, self.extraction_ = fits[0]
        self.rest_letters_: tuple[int, ...] = ()
        self.trim_floor_ = 0.0
        speeds = (
            [movement_speed(X, self.trim_window) for X in sessions] if self.trim is not None else []
        )
        if speeds and (
            TRIM_REST_AT_FLOOR or MOVING_KEYWORDS or (REST_LETTERS_ALIKE and self.group_variants)
        ):
            self.rest_letters_ = rest_letters(self.documents_, speeds)
            if TRIM_REST_AT_FLOOR:
                self.trim_floor_ = trim_floor(speeds, float(self.trim))  # type: ignore[arg-type]
        alike = self.rest_letters_ if REST_LETTERS_ALIKE else ()
        resting = self.rest_letters_ if MOVING_KEYWORDS else ()
        self.variants_ = keyword_variants(self.extraction_, self.group_variants, alike, resting)
        self.keywords_ = tuple(self.variants_)
        self.rest_curve_ = None
        if self._chooses_rest():
            shortest = max(2, self.trim_window) if REST_FLOOR_AT_WINDOW else 2
            longest = None
            if CUT_WITHIN_GAP:  # among the stills no shorter than the cut's shortest rest
                trim = float(self.trim)  # type: ignore[arg-type]
                gap = still_gap(speeds, trim, self.trim_floor_, shortest)
                longest = gap if gap >= shortest else None
            rest, self.rest_curve_ = choose_rest(
                self.extraction_, self.documents_, sessions, float(self.trim),  # type: ignore[arg-type]
                self.trim_window, self.variants_, shortest=shortest, within_se=REST_WITHIN_SE,
                longest=longest,
            )  # fmt: skip
            self.split_rest_, self.join_gap_ = rest, max(rest - 1, 0)
        else:
            rest = 0 if wants_auto else int(self.split_rest)  # "auto" without trim or join
            self.split_rest_, self.join_gap_ = rest, int(self.join_gap)
        tokens = training_tokens(
            self.extraction_, self.documents_, sessions, self.trim, self.trim_window,
            self.join_repeats, self.variants_, self.join_gap_, self.split_rest_,
        )  # fmt: skip
        self.occurrences_ = {kw: [t.occurrence for t in toks] for kw, toks in tokens.items()}
        self.templates_ = key_motion_templates(self.occurrences_, sessions) if self.align else {}
        self.occurrences_ = aligned_occurrences(self.occurrences_, sessions, self.templates_)
        self.merged_: dict[Letters, tuple[Letters, ...]] = {kw: (kw,) for kw in self.keywords_}
        self.bout_rest_, self.bout_rest_curve_ = 0, None
        if self.bouts and self.split_rest_ and self.trim is not None:
            before = self.occurrences_
            self.bout_rest_ = self.split_rest_
            if BOUT_REST_CHOSEN and self._chooses_rest():
                least = self.split_rest_
                if REST_FROM_STILLS:
                    least = max(least, still_gap(speeds, float(self.trim), self.trim_floor_))
                self.bout_rest_, self.bout_rest_curve_ = choose_bout_rest(
                    before, speeds, float(self.trim), least
                )
            self.occurrences_ = bout_occurrences(before, speeds, float(self.trim), self.bout_rest_)
            if MERGE_SAME_MOVEMENTS:
                reads = bout_reads(before, self.occurrences_, speeds)
                self.merged_ = same_movements(self.occurrences_, self.keywords_, reads)
            self.occurrences_ = merged_occurrences(self.occurrences_, self.merged_)
            self.keywords_ = tuple(self.merged_)
        self.motions_ = {}
        for kw in self.keywords_:
            letters, where = kw, self.extraction_.occurrences(kw)
            typical = typical_reading(tokens[kw], self.documents_) if self.joined_motions else None
            if typical is not None:
                letters, where = typical
            motion = keyword_motion(self.model_.params_, letters, self.documents_, where, sessions)
            if self.perform == "exemplar":
                motion = self._exemplar(motion, kw, sessions)
            self.motions_[kw] = motion
        self.movements_ = dict(self.merged_)
        if self.merge_shapes and self.bout_rest_:
            self._merge_shapes(sessions)
        self.shape_spreads_: dict[Letters, float] = {}
        if self.verify_shape is not None:
            self._check_training_shapes(sessions)
        return self

    def _check_training_shapes(self, sessions: Sequence[FloatArray]) -> None:
        """Measure the spreads and keep the training occurrences that look like their key motion.

        One DTW distance per occurrence (as the letters and bouts give them)
        serves all three: ``shape_spreads_`` (recognition's unit) is the
        median over the first :data:`SPREAD_OCCURRENCES`, the training check's
        unit the median over all of them (:data:`SPREAD_OVER_ALL`, as the shape
        merge measures it), and each occurrence is checked as :meth:`recognize`
        checks a new recording's (:meth:`_alike`); the occurrence that holds
        the frames a key motion performs (its exemplar) is always kept.
        """
        checked: dict[Letters, list[Occurrence]] = {}
        for kw, occurrences in self.occurrences_.items():
            motion = self.motions_[kw]
            distances = _shape_distances(motion.trajectory, occurrences, sessions)
            self.shape_spreads_[kw] = _median_distance(distances[:SPREAD_OCCURRENCES])
            spread = _median_distance(distances[: _spread_first()])
            checked[kw] = [
                o
                for o, distance in zip(occurrences, distances, strict=True)
                if o.holds(motion.exemplar) or self._alike(float(distance), spread)
            ]
        self.occurrences_ = checked

    def _merge_shapes(self, sessions: Sequence[FloatArray]) -> None:
        """Key motions of one shape become one (``merge_shapes``, :func:`same_shapes`).

        A kept key motion's occurrences are the union of its members' (themselves
        unions of their keyword groups' bouts), as one union of all the groups'
        bouts. It performs what it performed before (its own exemplar, the most
        typical of its own movements), a movement that lies in one of them.
        Shapes are compared on the exemplars whatever is performed: a rollout of
        linear regimes need not look like the motion (the tables' rollout row,
        held-out F1 0.81 when rollouts were compared, 0.94 now; docs/demo.md,
        "The shape merge as the default"), and the key motions found do not
        depend on ``perform``.
        """
        shapes = self.motions_
        if self.perform != "exemplar":
            shapes = {kw: self._exemplar(m, kw, sessions) for kw, m in self.motions_.items()}
        heads = same_shapes(self.keywords_, self.occurrences_, shapes, sessions)
        rank = {g: i for i, g in enumerate(self.variants_)}
        self.merged_ = {
            h: (
                h,
                *sorted((g for m in ms for g in self.merged_[m] if g != h), key=rank.__getitem__),
            )
            for h, ms in heads.items()
        }
        self.occurrences_ = merged_occurrences(self.occurrences_, heads)
        self.keywords_ = tuple(self.merged_)
        self.motions_ = {h: self.motions_[h] for h in heads}

    def _exemplar(
        self, motion: KeyMotion, kw: Letters, sessions: Sequence[FloatArray]
    ) -> KeyMotion:
        """``motion`` performed as the most typical of ``kw``'s occurrences (``exemplar``)."""
        spans = [(o.session, o.start, o.stop) for o in self.occurrences_[kw]]
        return exemplar_motion(motion, sessions, spans)

    def _extract(
        self, model: SARM, sessions: list[FloatArray], config: ExtractorConfig | ChunkerConfig
    ) -> tuple[list[Document], Extraction | ChunkExtraction]:
        """The documents of ``sessions`` under ``model`` and their keyword extraction."""
        documents = model.documents(
            sessions,
            algorithm=self.decode,
            min_duration=self.min_duration,
            groups=getattr(model, "session_groups_", None),
        )
        if isinstance(config, ChunkerConfig):
            return documents, extract_keywords_mdl(
                documents, config=config, random_state=self.random_state
            )
        return documents, extract_keywords(documents, config=config)

    def motion(self, keyword: Sequence[int]) -> KeyMotion:
        """The key motion of one of ``keywords_`` (SPEC §5)."""
        self._check_fitted()
        kw = as_letters(keyword, "keyword")
        if kw not in self.motions_:
            for rep in self.keywords_:
                if kw in self.spellings(rep):
                    raise InvalidInputError(
                        f"{list(kw)} is a spelling of the keyword {list(rep)} "
                        f"({'bouts' if kw in self.merged_[rep] else 'group_variants'}=True); "
                        "ask for that keyword's motion."
                    )
            raise InvalidInputError(
                f"{list(kw)} is not a keyword; keywords are {[list(k) for k in self.keywords_]}. "
                "For any other n-gram use keymotion.motion.keyword_motion with the training "
                "sessions."
            )
        return self.motions_[kw]

    def spellings(self, keyword: Sequence[int]) -> tuple[Letters, ...]:
        """Every spelling one of ``keywords_`` stands for, itself first.

        Those of its spelling variants (``variants_``) and, with ``bouts``, of
        the keywords merged into it because their movements are its own
        (``merged_``).
        """
        self._check_fitted()
        kw = as_letters(keyword, "keyword")
        if kw not in self.merged_:
            raise InvalidInputError(
                f"{list(kw)} is not a keyword; keywords are {[list(k) for k in self.keywords_]}."
            )
        return tuple(v for member in self.merged_[kw] for v in self.variants_[member])

    def document(self, X: FloatArray) -> Document:
        """The document of a new recording under the fitted SARM (SPEC §3)."""
        self._check_fitted()
        states = self.model_.decode(X, algorithm=self.decode, min_duration=self.min_duration)
        return compress(states[self.order :], offset=self.order)

    def recognize(self, X: FloatArray, *, members: bool = False) -> list[Occurrence]:
        """Keywords recognised in a new recording (SPEC R1), as frame spans.

        Runs the frozen SARM, writes the document, segments it with the
        training word list (no recount) and returns the segments that are
        keywords, in time order. ``Occurrence.session`` is 0. With
        ``extractor="mdl"`` a keyword read with one edit is recognised too
        (:meth:`keymotion.chunking.ChunkExtraction.recognize_spans`). With
        ``align`` the occurrences are aligned to ``templates_`` as in training,
        so a training session is recognised with its training occurrences. With
        ``verify_shape`` only the occurrences that look like their key motion
        are kept (within that many ``shape_spreads_`` of its exemplar).

        Parameters
        ----------
        X : ndarray, shape (T, D)
        members : bool, default False
            With ``merge_shapes``: also report every key motion that was
            merged into another by its shape (a key of ``movements_`` that is
            not one of ``keywords_``) where its own movements are read, with
            its own keyword. :func:`keymotion.interaction.role_reversal` reads
            the person's reactions so: a merged key motion is read wherever
            any of its readings is, which makes an answer spelled broadly as
            common in idle behaviour as its broadest spelling, while a
            specific reading of it stays rare there.
        """
        _require_bool(members, "members")
        doc = self.document(X)
        if isinstance(self.extraction_, ChunkExtraction):
            spans = self.extraction_.recognize_spans(doc)
        else:
            spans, i = [], 0
            keywords = set(self.keywords_)
            for seg in self.extraction_.segment(doc):
                if seg in keywords:
                    spans.append((seg, i, i + len(seg)))
                i += len(seg)
        speed = movement_speed(X, self.trim_window) if self.trim is not None else None
        group = {v: rep for rep, spellings in self.variants_.items() for v in spellings}
        rest = frozenset(self.rest_letters_) if self.trim_floor_ else frozenset()
        found = []
        for kw, a, b in spans:
            if kw not in group:  # a keyword of rest letters alone (MOVING_KEYWORDS)
                continue
            moving = _frames(doc, a, b, speed, self.trim, rest, self.trim_floor_)
            found.append(Token(Occurrence(0, *moving, keyword=group[kw]), a, b))
        if self.split_rest_ and speed is not None and self.trim is not None:
            found = _split_tokens(found, [doc], [speed], self.trim, self.split_rest_)
        if self.join_repeats:
            found = _join_tokens(found, self.join_gap_)
        occurrences = [t.occurrence for t in found]
        bouts = bool(self.bout_rest_) and speed is not None  # 0: fit made no bouts
        if not self.templates_ and not bouts:
            return self._looking_alike(X, occurrences)
        by_keyword: dict[Letters, list[Occurrence]] = {}
        for o in occurrences:
            by_keyword.setdefault(o.keyword, []).append(o)
        frames = [np.asarray(X, dtype=np.float64)]
        out = aligned_occurrences(by_keyword, frames, self.templates_)
        if bouts:
            assert speed is not None and self.trim is not None  # bouts says so
            out = bout_occurrences(out, [speed], float(self.trim), self.bout_rest_)
            groups = self.merged_
            if members:
                groups = groups | {m: g for m, g in self.movements_.items() if m not in groups}
            out = merged_occurrences(out, groups)
        ordered = sorted((o for occ in out.values() for o in occ), key=lambda o: (o.start, o.stop))
        return self._looking_alike(X, ordered)

    def _looking_alike(self, X: npt.ArrayLike, found: list[Occurrence]) -> list[Occurrence]:
        """``found`` less the occurrences that do not look like their key motion (``verify_shape``).

        A key motion merged into another by its shape (``recognize(members=True)``)
        is compared with the one it was merged into (:meth:`_key_motion_of`).
        """
        if self.verify_shape is None:
            return found
        frames = np.asarray(X, dtype=np.float64)
        shapes: dict[Letters, FloatArray] = {}
        return [
            o
            for o in found
            if self._looks_like(self._key_motion_of(o.keyword), frames[o.start : o.stop], shapes)
        ]

    def _looks_like(
        self, keyword: Letters, frames: npt.ArrayLike, shapes: dict[Letters, FloatArray]
    ) -> bool:
        """Whether ``frames`` lie within ``verify_shape`` spreads of ``keyword``'s exemplar.

        Both minus their mean frame; ``shapes`` caches the centred exemplars.
        An occurrence of two frames or fewer, or of a key motion without a
        spread, has nothing to compare and is kept.
        """
        spread = self.shape_spreads_[keyword]
        A = np.asarray(frames, dtype=np.float64)
        if self.verify_shape is None or len(A) <= 2 or math.isnan(spread):
            return True
        if keyword not in shapes:
            shapes[keyword] = _centred(self.motions_[keyword].trajectory)
        return self._alike(dtw_distance(shapes[keyword], _centred(A)), spread)

    def _alike(self, distance: float, spread: float) -> bool:
        """The ``verify_shape`` rule: ``distance`` at most that many ``spread`` (NaN: kept)."""
        factor = self.verify_shape
        if factor is None or math.isnan(distance) or math.isnan(spread):
            return True
        return distance <= factor * spread

    def _key_motion_of(self, keyword: Letters) -> Letters:
        """The key motion that stands for ``keyword``: itself, or the one it was merged into."""
        if keyword in self.motions_:
            return keyword
        return next(kw for kw, groups in self.merged_.items() if keyword in groups)

    def _chooses_rest(self) -> bool:
        """Whether ``fit`` chooses the rest (``split_rest="auto"``, trimmed and joined)."""
        return self.split_rest == "auto" and self.trim is not None and bool(self.join_repeats)

    def _check_fitted(self) -> None:
        if not hasattr(self, "extraction_"):
            raise NotFittedError(
                "This KeyMotionLearner is not fitted yet; call fit(sessions) first."
            )


def method_settings(
    method: str = "keymotion", *, rate: float | None = None, **overrides: Any
) -> dict[str, Any]:
    """The :class:`KeyMotionLearner` arguments of a named method, then ``overrides``.

    What :meth:`KeyMotionLearner.from_method` passes to the constructor (a new
    dict, safe to change): :data:`METHODS` ``[method]`` with its shortest state
    in seconds (``min_state``) turned into ``decode`` and ``min_duration``
    frames at ``rate``. Parameters and errors as there.
    """
    if method not in METHODS:
        raise InvalidInputError(
            f"method must be one of {sorted(METHODS)}, got {method!r}; 'paper' is the "
            "paper's pipeline, 'keymotion' the improved one ('keymotion-positions' for "
            "marker or keypoint positions)."
        )
    settings: dict[str, Any] = {
        k: (dict(v) if isinstance(v, Mapping) else v) for k, v in METHODS[method].items()
    }
    if overrides.get("transition_prior") and "transition_weight" not in overrides:
        settings["transition_weight"] = 0.0  # a prior given in pseudo-counts replaces it
    if overrides.get("extractor") == "umemura" and "restart_criterion" not in overrides:
        settings["restart_criterion"] = "likelihood"  # Umemura's extractor has no code length
    if overrides.get("join_repeats") is False and "joined_motions" not in overrides:
        settings["joined_motions"] = False  # learned from joined occurrences
    if overrides.get("bouts") is False and "merge_shapes" not in overrides:
        settings["merge_shapes"] = False  # compares whole movements, the bouts
    if overrides.get("perform") == "rollout" and "verify_shape" not in overrides:
        settings["verify_shape"] = None  # compares with the exemplar
    min_state = settings.pop("min_state", None)
    whose = f"method {method!r} keeps every state at least {min_state} s (min_state), which"
    if "min_state" in overrides:
        min_state = overrides.pop("min_state")
        whose = f"min_state={min_state!r}"
        if not (min_state is None or _is_number(min_state) and 0 <= min_state < np.inf):
            raise InvalidInputError(
                f"min_state must be a finite number of seconds >= 0 (0 or None: per frame), "
                f"got {min_state!r}."
            )
    elif "decode" in overrides or "min_duration" in overrides:
        min_state = None  # decoding given in frames replaces the method's seconds
    settings.update(overrides)
    if min_state:
        if rate is None:
            raise InvalidInputError(
                f"{whose} needs the frame rate: pass rate=<frames per second>, or "
                "min_state=0 to decode per frame."
            )
        if "min_duration" in overrides:
            raise InvalidInputError(
                f"min_state={min_state:g} and min_duration={overrides['min_duration']!r} "
                "both set the shortest state; give one of them."
            )
        if settings.get("decode", "map") == "map" and "decode" in overrides:
            raise InvalidInputError(
                f"min_state={min_state:g} needs decode='viterbi' (a per-frame argmax "
                "cannot enforce run lengths); drop decode='map'."
            )
        settings["decode"] = "viterbi"
        settings["min_duration"] = min_duration_for(float(min_state), float(rate))
    return settings


def _is_number(value: object) -> bool:
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool | np.bool_
    )


def _frames(
    doc: Document,
    start: int,
    stop: int,
    speed: FloatArray | None = None,
    trim: float | None = None,
    rest: frozenset[int] = frozenset(),
    floor: float = 0.0,
) -> tuple[int, int]:
    """Frames ``[first, last + 1)`` of the letters ``[start, stop)`` of a document.

    With ``speed`` and ``trim``, the first and last letters' runs are trimmed
    to the movement (:func:`keymotion.movement.trim_span`); a first or last
    letter in ``rest`` is still below ``floor`` too (:data:`TRIM_REST_AT_FLOOR`).
    """
    a, b = doc.span(start, stop - start)
    if speed is None or trim is None:
        return a, b
    head = int(doc.starts[start] + doc.durations[start])
    tail = int(doc.starts[stop - 1])
    head_floor = floor if int(doc.letters[start]) in rest else 0.0
    tail_floor = floor if int(doc.letters[stop - 1]) in rest else 0.0
    return trim_span(
        speed, a, b, trim, head=head, tail=tail, head_floor=head_floor, tail_floor=tail_floor
    )


@dataclass(frozen=True)
class Token:
    """A training occurrence with the letters it covers.

    ``occurrence`` spans frames; ``first .. stop - 1`` are the letters of
    document ``occurrence.session`` it covers, and ``parts`` is how many
    occurrences were joined into it (1 without ``join_repeats``).
    """

    occurrence: Occurrence
    first: int
    stop: int
    parts: int = 1


def training_tokens(
    extraction: Extraction | ChunkExtraction,
    documents: Sequence[Document],
    sessions: Sequence[FloatArray],
    trim: float | None,
    trim_window: int,
    join_repeats: bool = False,
    variants: Mapping[Letters, Sequence[Letters]] | None = None,
    join_gap: int = 0,
    split_rest: int = 0,
) -> dict[Letters, list[Token]]:
    """:func:`training_occurrences` with the letters each occurrence covers."""
    speeds = [movement_speed(X, trim_window) for X in sessions] if trim is not None else None
    spelled = _spelling_tokens(extraction, documents, speeds, trim)
    return _assemble(spelled, documents, speeds, trim, variants, join_repeats, join_gap, split_rest)


def _spelling_tokens(
    extraction: Extraction | ChunkExtraction,
    documents: Sequence[Document],
    speeds: Sequence[FloatArray] | None,
    trim: float | None,
) -> dict[Letters, list[Token]]:
    """Every keyword's training occurrences, each spelling alone, trimmed with ``trim``."""
    out: dict[Letters, list[Token]] = {}
    # the learner's trim_floor_ and rest_letters_, from the same sessions
    floor = trim_floor(speeds, trim) if TRIM_REST_AT_FLOOR and speeds and trim else 0.0
    rest = frozenset(rest_letters(documents, speeds)) if floor and speeds else frozenset()
    for kw in extraction.keywords:
        if isinstance(extraction, ChunkExtraction):
            spans = extraction.occurrence_spans(kw)
        else:
            spans = [(d, i, i + len(kw)) for d, i in extraction.occurrences(kw)]
        out[kw] = [
            Token(
                Occurrence(
                    d,
                    *_frames(
                        documents[d], a, b, None if speeds is None else speeds[d], trim, rest, floor
                    ),
                    keyword=kw,
                ),
                a,
                b,
            )
            for d, a, b in spans
        ]
    return out


def _assemble(
    spelled: Mapping[Letters, Sequence[Token]],
    documents: Sequence[Document],
    speeds: Sequence[FloatArray] | None,
    trim: float | None,
    variants: Mapping[Letters, Sequence[Letters]] | None,
    join_repeats: bool,
    join_gap: int,
    split_rest: int,
) -> dict[Letters, list[Token]]:
    """Cut each spelling's tokens at rests, group the spellings, then join repeats."""
    out = dict(spelled)
    if split_rest and speeds is not None and trim is not None:
        out = {kw: _split_tokens(t, documents, speeds, trim, split_rest) for kw, t in out.items()}
    groups = {kw: (kw,) for kw in out} if variants is None else variants
    grouped = {
        rep: sorted(
            (
                dataclasses.replace(t, occurrence=dataclasses.replace(t.occurrence, keyword=rep))
                for kw in spellings
                for t in out[kw]
            ),
            key=lambda t: (t.occurrence.session, t.occurrence.start, t.occurrence.stop),
        )
        for rep, spellings in groups.items()
    }
    if join_repeats:
        grouped = {rep: _join_tokens(toks, join_gap) for rep, toks in grouped.items()}
    return grouped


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
        As :func:`keyword_variants` gives (``variants_``); None: every keyword alone.
    shortest : int >= 2, default 2
        The shortest candidate. The learner passes ``trim_window`` (at least 2;
        :data:`REST_FLOOR_AT_WINDOW`): shorter stills are turning points
        smoothed by the window. ``benchmarks/bench_rest_floor.py`` compares both.
    within_se : bool, default False
        The one-standard-error rule (Breiman et al. 1984, *Classification and
        Regression Trees*; Hastie et al., *The Elements of Statistical Learning*,
        7.10): the shortest candidate whose spread is at most the smallest plus that
        spread's standard error (:func:`_log_spread_se`, the keywords' sds taken as
        independent), so that a minimum no deeper than the curve's noise does not
        move the rest (:data:`REST_WITHIN_SE`).
    longest : int >= shortest, optional
        The longest candidate. The learner passes the gap between the person's
        pauses and rests (:func:`still_gap`, :data:`CUT_WITHIN_GAP`): a still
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


def training_occurrences(
    extraction: Extraction | ChunkExtraction,
    documents: Sequence[Document],
    sessions: Sequence[FloatArray],
    trim: float | None,
    trim_window: int,
    join_repeats: bool = False,
    variants: Mapping[Letters, Sequence[Letters]] | None = None,
    join_gap: int = 0,
    split_rest: int = 0,
) -> dict[Letters, list[Occurrence]]:
    """Every keyword's occurrences in the training sessions, as frame spans.

    With the MDL chunker these include the repetitions read with one edit
    (:meth:`ChunkExtraction.occurrence_spans`); with ``trim`` each span is
    trimmed to its movement; with ``variants`` (keyword -> its spellings, as
    :func:`keyword_variants` gives) a keyword's occurrences are those of all its
    spellings, in time order (None: every keyword alone); and with
    ``join_repeats`` touching occurrences of a keyword (at most ``join_gap``
    frames apart) become one; with ``split_rest`` (and ``trim``) each span is
    first cut at the rests inside it.
    Used by :meth:`KeyMotionLearner.fit` and by
    :func:`keymotion.io.load_learner`, so a loaded model has the same
    occurrences.
    """
    tokens = training_tokens(
        extraction, documents, sessions, trim, trim_window, join_repeats, variants, join_gap,
        split_rest,
    )  # fmt: skip
    return {kw: [t.occurrence for t in toks] for kw, toks in tokens.items()}


def key_motion_templates(
    occurrences: Mapping[Letters, Sequence[Occurrence]], sessions: Sequence[FloatArray]
) -> dict[Letters, FloatArray]:
    """Every key motion's template for ``align=True``: the medoid of its occurrences.

    :func:`keymotion.alignment.key_motion_template` of each keyword's spans; a
    keyword with fewer than two occurrences of two frames or more has none.
    """
    out: dict[Letters, FloatArray] = {}
    for kw, occ in occurrences.items():
        template = key_motion_template(sessions, [(o.session, o.start, o.stop) for o in occ])
        if template is not None:
            out[kw] = template
    return out


def aligned_occurrences(
    occurrences: Mapping[Letters, Sequence[Occurrence]],
    sessions: Sequence[FloatArray],
    templates: Mapping[Letters, FloatArray],
) -> dict[Letters, list[Occurrence]]:
    """Every key motion's occurrences re-aligned to its template (``align=True``).

    :func:`keymotion.alignment.align_to_template` for each keyword that has a
    template; the others keep their occurrences.
    """
    out: dict[Letters, list[Occurrence]] = {}
    for kw, occ in occurrences.items():
        if kw not in templates:
            out[kw] = list(occ)
            continue
        given = [(o.session, o.start, o.stop) for o in occ]
        spans = align_to_template(templates[kw], sessions, given)
        out[kw] = [Occurrence(d, a, b, keyword=kw) for d, a, b in spans]
    return out


def bout_occurrences(
    occurrences: Mapping[Letters, Sequence[Occurrence]],
    speeds: Sequence[FloatArray],
    trim: float,
    rest: int,
) -> dict[Letters, list[Occurrence]]:
    """Every occurrence extended to its movement bout, rest to rest (``bouts=True``).

    :func:`keymotion.movement.movement_bout` of each occurrence, on its
    session's speed, with the still threshold no lower than
    :data:`BOUT_NOISE_FACTOR` times that session's 10th percentile of speed;
    a keyword's bouts that overlap (two parts of one movement) become one, so
    each movement counts once.
    """
    floors = _rest_floors(speeds)
    out: dict[Letters, list[Occurrence]] = {}
    for kw, occ in occurrences.items():
        spans = (
            (o.session, *movement_bout(speeds[o.session], o.start, o.stop, trim, rest,
                                       floor=floors[o.session]))
            for o in occ
        )  # fmt: skip
        out[kw] = _union(spans, kw)  # sorts them
    return out


def _require_bool(value: object, name: str) -> None:
    """Refuse an on/off setting that is not True or False (numpy's bools count)."""
    if not isinstance(value, bool | np.bool_):
        raise InvalidTypeError(f"{name} must be True or False, got {value!r}.")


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
        paper and alternative vocabularies). :data:`CUT_WITHIN_GAP` passes the
        cut's shortest rest, the speed's window, below which a still is a
        turning point smoothed by the window (:data:`REST_FLOOR_AT_WINDOW`).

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
    the bouts instead (:func:`bout_occurrences` at ``N``): the whole movements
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


def trim_floor(speeds: Sequence[FloatArray], trim: float) -> float:
    """The speed below which a rest letter is still for the trim; 0 where the sensor is quiet.

    A sensor is noisy for the trim when, in most sessions, even the quietest
    tenth of the frames (the 10th percentile of speed, the resting hand's own
    speed) is faster than ``trim`` of the fast movements (``trim`` times the
    99th percentile): the 5 % rule then sees no rest through the noise, and a
    rest letter is still below the sessions' resting floor, the median over
    them of :data:`BOUT_NOISE_FACTOR` times that percentile (as a bout's rest):
    one floor for the sensor, so that recognition trims a recording as training
    trimmed it. Otherwise the 5 % rule sees the rests and the floor is 0. On the
    simulated tutor the ratio of the two percentiles is at most 0.45 with the
    default 1 mm of noise, about 1 at 4 mm for small gestures and 3-4 at 5 mm
    (:data:`TRIM_REST_AT_FLOOR`).

    Parameters
    ----------
    speeds : list of ndarray, each (T_i,)
        Every session's speed (:func:`keymotion.movement.movement_speed`).
    trim : float in (0, 1)
        The trim's fraction of the peak speed (``KeyMotionLearner(trim=...)``).

    Returns
    -------
    float
        In speed units; 0 with no session.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> stroke = np.r_[np.zeros(40), np.linspace(0, 20, 20), np.full(40, 20.0)]
    >>> quiet = movement_speed(np.c_[stroke + rng.normal(0, 0.05, 100)])
    >>> noisy = movement_speed(np.c_[stroke + rng.normal(0, 2.0, 100)])
    >>> trim_floor([quiet, quiet, noisy], 0.05)
    0.0
    >>> bool(trim_floor([noisy], 0.05) == BOUT_NOISE_FACTOR * np.percentile(noisy, 10))
    True
    """
    noisy = [v.size > 0 and np.percentile(v, 10) >= trim * np.percentile(v, 99) for v in speeds]
    if 2 * sum(noisy) <= len(speeds):
        return 0.0
    return float(np.median(_rest_floors(speeds)))


def _rest_floors(speeds: Sequence[FloatArray]) -> list[float]:
    """Every session's resting speed floor: :data:`BOUT_NOISE_FACTOR` times its 10th percentile."""
    return [BOUT_NOISE_FACTOR * float(np.percentile(v, 10)) if v.size else 0.0 for v in speeds]


def bout_reads(
    occurrences: Mapping[Letters, Sequence[Occurrence]],
    bouts: Mapping[Letters, Sequence[Occurrence]],
    speeds: Sequence[FloatArray],
) -> dict[Letters, list[int]]:
    """How much of each of its bouts every keyword reads itself, in frames of movement.

    For every keyword and each of its ``bouts`` (:func:`bout_occurrences` of
    ``occurrences``): the frames of its ``occurrences`` inside the bout whose
    speed is above the session's resting floor (the noise floor of
    :func:`bout_occurrences`). A keyword of the whole motion reads all of a
    bout; one of a loop of a figure-eight half of it; one of the rest and a
    movement's first stroke a few frames of every movement that starts from rest.
    """
    floors = _rest_floors(speeds)
    out: dict[Letters, list[int]] = {}
    for kw, own in bouts.items():
        reads = [0] * len(own)
        for o in occurrences.get(kw, ()):
            moving = int(np.count_nonzero(speeds[o.session][o.start : o.stop] > floors[o.session]))
            for i, b in enumerate(own):  # an occurrence lies in one bout of its keyword
                if b.session == o.session and b.start <= o.start and o.stop <= b.stop:
                    reads[i] += moving
                    break
        out[kw] = reads
    return out


def _union(spans: Iterable[tuple[int, int, int]], keyword: Letters) -> list[Occurrence]:
    """Spans ``(session, start, stop)`` as occurrences of ``keyword``, overlapping ones as one."""
    merged: list[list[int]] = []
    for d, a, b in sorted(spans):
        if merged and merged[-1][0] == d and a < merged[-1][2]:
            merged[-1][2] = max(merged[-1][2], b)
        else:
            merged.append([d, a, b])
    return [Occurrence(d, a, b, keyword=keyword) for d, a, b in merged]


def _read_better(
    bouts: Sequence[Occurrence],
    reads: Sequence[int],
    others: Sequence[Occurrence],
    other_reads: Sequence[int],
) -> int:
    """How many of ``bouts`` are one of ``others`` that its keyword reads at least as much of.

    The same bout: same session, overlapping by at least half the longer.
    """
    by_session: dict[int, list[tuple[Occurrence, int]]] = {}
    for o, r in zip(others, other_reads, strict=True):
        by_session.setdefault(o.session, []).append((o, r))
    return sum(
        any(
            r >= own
            and min(b.stop, o.stop) - max(b.start, o.start) >= 0.5 * max(b.n_frames, o.n_frames)
            for o, r in by_session.get(b.session, ())
        )
        for b, own in zip(bouts, reads, strict=True)
    )


def same_movements(
    bouts: Mapping[Letters, Sequence[Occurrence]],
    keywords: Sequence[Letters],
    reads: Mapping[Letters, Sequence[int]],
) -> dict[Letters, tuple[Letters, ...]]:
    """Keywords whose bouts are the same movements, as one key motion (``bouts=True``).

    With bouts, a keyword read over part of a motion (one loop of a
    figure-eight, a circle's first strokes) has the whole motion as its
    occurrences, the same movements as the keyword of the whole: performed, it
    is the same motion. A keyword joins the key motion of another when at
    least half of its bouts are bouts of that keyword (same session,
    overlapping by at least half the longer of the two) which that keyword
    reads at least as much of (``reads``, :func:`bout_reads`): on those
    movements the other is the better reading. Going through the keywords from
    the one that reads the most movement to the least (ties: the earlier in
    ``keywords``), each joins the key motion so far that holds the most of its
    bouts so, if one holds half, else it is a key motion of its own. A keyword
    of the rest and a movement's first stroke has every movement that starts
    from rest as its bouts but reads little of them, so it gathers no motions;
    one that reads a piece across two repetitions of another motion, whose
    bouts hold that motion too, is not its better reading there; and only a key
    motion's own keyword is compared, not everything merged into it, so no
    chain of half-overlaps carries one motion into another.

    Parameters
    ----------
    bouts : mapping keyword -> list of Occurrence
        Every keyword's bouts (:func:`bout_occurrences`).
    keywords : sequence of tuple of int
        The keywords, in the order the key motions come in.
    reads : mapping keyword -> sequence of int
        How much of each of its bouts every keyword reads itself
        (:func:`bout_reads`), one per bout.

    Returns
    -------
    dict keyword -> tuple of keywords
        Every key motion's own keyword, first, then those merged into it (in
        ``keywords`` order); in the order of the key motions' own keywords in
        ``keywords``.

    Examples
    --------
    >>> whole = [Occurrence(0, 10, 50, (1, 2, 3)), Occurrence(0, 80, 120, (1, 2, 3))]
    >>> loop = [Occurrence(0, 12, 50, (2, 3))]
    >>> other = [Occurrence(0, 200, 240, (4, 5))]
    >>> same_movements(
    ...     {(1, 2, 3): whole, (2, 3): loop, (4, 5): other},
    ...     [(1, 2, 3), (2, 3), (4, 5)],
    ...     {(1, 2, 3): [40, 38], (2, 3): [20], (4, 5): [35]},
    ... )
    {(1, 2, 3): ((1, 2, 3), (2, 3)), (4, 5): ((4, 5),)}
    """
    keywords = [tuple(k) for k in keywords]
    rank = {kw: i for i, kw in enumerate(keywords)}
    own = {kw: list(bouts.get(kw, ())) for kw in keywords}
    read = {kw: list(reads.get(kw, [0] * len(own[kw]))) for kw in keywords}
    for kw in keywords:
        if len(read[kw]) != len(own[kw]):
            raise InvalidInputError(
                f"same_movements got {len(read[kw])} reads for the {len(own[kw])} bouts of "
                f"{list(kw)}; give one per bout (keymotion.pipeline.bout_reads)."
            )
    heads: list[Letters] = []
    members: dict[Letters, list[Letters]] = {}
    for kw in sorted(keywords, key=lambda k: (-sum(read[k]), rank[k])):
        held = [(_read_better(own[kw], read[kw], own[h], read[h]), -i) for i, h in enumerate(heads)]
        best = max(held, default=(0, 0))
        if own[kw] and 2 * best[0] >= len(own[kw]):
            members[heads[-best[1]]].append(kw)
        else:
            heads.append(kw)
            members[kw] = [kw]
    return {
        h: (h, *sorted(members[h][1:], key=rank.__getitem__))
        for h in sorted(heads, key=rank.__getitem__)
    }


def same_shapes(
    keywords: Sequence[Letters],
    occurrences: Mapping[Letters, Sequence[Occurrence]],
    motions: Mapping[Letters, KeyMotion],
    sessions: Sequence[FloatArray],
) -> dict[Letters, tuple[Letters, ...]]:
    """Key motions of one shape, as one: every key motion kept and those it stands for.

    Two whole readings of one motion that occur in different repetitions have
    different bouts, so :func:`same_movements` keeps them apart, and the
    filter must keep both. Their shapes tell (``benchmarks/diagnose_same_motion.py``):
    a key motion's *spread* is the median DTW distance
    (:func:`keymotion.evaluation.dtw_distance`) from its trajectory (the
    learner gives its exemplar's) to its occurrences, each minus its mean
    frame (:func:`shape_spread`, over all of them since 2026-12-24; the
    first eight before), and two key motions of one motion are about a
    spread apart, two motions several.
    Going from the key motion with the most occurrences to the fewest (ties:
    in ``keywords`` order), one joins the nearest key motion kept so far whose
    trajectory is within the *smaller* of their two spreads of its own (a
    key motion of wide spread does not gather others), else it is kept.

    Parameters
    ----------
    keywords : sequence of keywords
        The key motions (``keywords_``), in their order.
    occurrences : dict keyword -> list of Occurrence
        Their occurrences (bouts).
    motions : dict keyword -> KeyMotion
        The shape of each: the learner passes its exemplar (the most typical
        occurrence, :func:`keymotion.motion.exemplar_motion`), whatever it performs.
    sessions : list of ndarray, each (T_i, D)
        The training sessions.

    Returns
    -------
    dict keyword -> tuple of keywords
        Every kept key motion, in ``keywords`` order, and the key motions it
        stands for, itself first, then in ``keywords`` order.
    """
    rank = {kw: i for i, kw in enumerate(keywords)}
    shape = {kw: _centred(motions[kw].trajectory) for kw in keywords}
    spread = {}
    for kw in keywords:
        value = shape_spread(
            motions[kw].trajectory, occurrences.get(kw, ()), sessions, first=_spread_first()
        )
        spread[kw] = 0.0 if math.isnan(value) else value
    members: dict[Letters, list[Letters]] = {}
    for kw in sorted(keywords, key=lambda k: (-len(occurrences.get(k, ())), rank[k])):
        near = [
            (d, head)
            for head in members
            if (d := dtw_distance(shape[kw], shape[head])) <= min(spread[kw], spread[head])
        ]
        if near:
            members[min(near, key=lambda x: (x[0], rank[x[1]]))[1]].append(kw)
        else:
            members[kw] = [kw]
    return {
        head: (head, *sorted((m for m in members[head] if m != head), key=rank.__getitem__))
        for head in sorted(members, key=rank.__getitem__)
    }


def _centred(frames: npt.ArrayLike) -> FloatArray:
    """``frames`` minus their mean frame: a shape, wherever it was performed."""
    A = np.asarray(frames, dtype=np.float64)
    return A - A.mean(axis=0)


#: How many of a key motion's first occurrences recognition's spread measures
#: (``shape_spreads_``, :func:`shape_spread`'s ``first``).
SPREAD_OCCURRENCES = 8
#: Whether the shape merge (:func:`same_shapes`) and the training check
#: (``verify_shape``) measure a key motion's spread over all its occurrences
#: (since 2026-12-24) rather than over its first :data:`SPREAD_OCCURRENCES` as
#: recognition does (False: the method before, a row of the tables).
SPREAD_OVER_ALL = True


def _spread_first() -> int | None:
    """How many occurrences the merge's and the training check's spread measure (None: all)."""
    return None if SPREAD_OVER_ALL else SPREAD_OCCURRENCES


def shape_spread(
    trajectory: npt.ArrayLike,
    occurrences: Sequence[Occurrence],
    sessions: Sequence[FloatArray],
    first: int | None = None,
) -> float:
    """How far a key motion's occurrences lie from its trajectory: its *spread*.

    The median DTW distance (:func:`keymotion.evaluation.dtw_distance`) from
    ``trajectory`` to its occurrences (or its first ``first``) of three
    frames or more, each minus its mean frame (so where the person stood
    does not count). :func:`same_shapes` merges key motions within it of
    each other and ``verify_shape`` checks the training occurrences within a
    multiple of it, measured over all occurrences; recognition's unit
    (``shape_spreads_``) is measured over the first
    :data:`SPREAD_OCCURRENCES`. NaN with no such occurrence.

    Over all occurrences the spread does not depend on how the sessions are
    ordered: with sessions grouped by topic, a key motion's first eight can
    all be misreadings of another motion (the fourth vocabulary's
    figure-eight, seed 4: its first eight are zigzags at about one spread,
    its true figure-eights at 0.05-0.4), so two of its spreads kept the
    zigzags among its occurrences (docs/demo.md, "The spread over all
    occurrences").

    Parameters
    ----------
    trajectory : array_like, shape (L, D)
        The key motion's shape (the learner passes its exemplar).
    occurrences : sequence of Occurrence
        Its training occurrences.
    sessions : sequence of ndarray, each (T_i, D)
        The training sessions.
    first : int or None, default None
        Measure only the first this many occurrences (before those of two
        frames or fewer are left out); None: all.

    Returns
    -------
    float
    """
    if first is not None:
        if not isinstance(first, numbers.Integral) or isinstance(first, bool):
            raise InvalidTypeError(
                f"shape_spread's first must be a whole number or None, got {first!r} "
                f"({type(first).__name__})."
            )
        if first < 1:
            raise InvalidInputError(
                f"shape_spread's first must be 1 or more (how many occurrences to measure), "
                f"got {first}; pass None to measure all of them."
            )
    return _median_distance(_shape_distances(trajectory, list(occurrences)[:first], sessions))


def _shape_distances(
    trajectory: npt.ArrayLike, occurrences: Sequence[Occurrence], sessions: Sequence[FloatArray]
) -> FloatArray:
    """Each occurrence's DTW distance to ``trajectory``, both minus their mean frame.

    NaN for an occurrence of two frames or fewer, which has no shape to compare.
    """
    shape = _centred(trajectory)
    return np.array(
        [
            dtw_distance(shape, _centred(sessions[o.session][o.start : o.stop]))
            if o.stop - o.start > 2
            else math.nan
            for o in occurrences
        ],
        dtype=np.float64,
    )


def _median_distance(distances: FloatArray) -> float:
    """The median of ``distances`` that are not NaN; NaN when none is."""
    measured = distances[~np.isnan(distances)]
    return float(np.median(measured)) if measured.size else math.nan


def merged_occurrences(
    occurrences: Mapping[Letters, Sequence[Occurrence]],
    groups: Mapping[Letters, Sequence[Letters]],
) -> dict[Letters, list[Occurrence]]:
    """Every key motion's occurrences: those of the keywords merged into it, as one.

    ``groups`` is :func:`same_movements`' result (``merged_``); overlapping
    occurrences of one key motion become one. A keyword not in ``occurrences``
    contributes none.
    """
    return {
        rep: _union(
            ((o.session, o.start, o.stop) for kw in members for o in occurrences.get(kw, ())),
            rep,
        )
        for rep, members in groups.items()
    }


def typical_reading(
    tokens: Sequence[Token], documents: Sequence[Document]
) -> tuple[Letters, list[tuple[int, int]]] | None:
    """The letters a keyword is typically performed as in one go, and where they stand.

    ``k`` is the median number of parts of the keyword's (joined) training
    occurrences, the lower median for an even count. With ``k >= 2`` the
    result is the most frequent letter string among the occurrences of ``k``
    parts (ties: the earliest) and every occurrence that reads it, as
    ``(document, first letter)`` for :func:`keymotion.motion.keyword_motion`;
    with ``k < 2`` (most occurrences are one part) it is None.

    Parameters
    ----------
    tokens : sequence of Token
        One keyword's occurrences (:func:`training_tokens`).
    documents : sequence of Document
        The training documents they index.

    Examples
    --------
    >>> from keymotion.documents import compress
    >>> import numpy as np
    >>> doc = compress(np.array([0, 1, 2, 1, 2, 0, 1, 2, 1, 2, 0, 1, 2, 0]))
    >>> occ = Occurrence(0, 0, 1, keyword=(1, 2))
    >>> tokens = [Token(occ, 1, 5, 2), Token(occ, 6, 10, 2), Token(occ, 11, 13, 1)]
    >>> typical_reading(tokens, [doc])
    ((1, 2, 1, 2), [(0, 1), (0, 6)])
    """
    if not tokens:
        return None
    parts = sorted(t.parts for t in tokens)
    k = parts[(len(parts) - 1) // 2]
    if k < 2:
        return None
    readings = [tuple(documents[t.occurrence.session].letters[t.first : t.stop]) for t in tokens]
    counts = Counter(r for t, r in zip(tokens, readings, strict=True) if t.parts == k)
    letters = counts.most_common(1)[0][0]  # ties: first encountered, i.e. the earliest
    return letters, [
        (t.occurrence.session, t.first)
        for t, r in zip(tokens, readings, strict=True)
        if r == letters
    ]


def one_edit_apart(a: Sequence[int], b: Sequence[int]) -> bool:
    """Whether ``b`` is ``a`` with exactly one letter inserted, dropped or substituted.

    Levenshtein distance 1: the edits the MDL chunker's recogniser forgives
    (:class:`keymotion.chunking.ChunkerConfig`, ``tolerant``).

    Examples
    --------
    >>> one_edit_apart((3, 8, 6, 9), (3, 4, 8, 6, 9)), one_edit_apart((1, 2), (2, 1))
    (True, False)
    """
    a, b = tuple(a), tuple(b)
    if len(a) > len(b):
        a, b = b, a
    if len(b) - len(a) > 1 or a == b:
        return False
    i = 0  # the first position where they differ
    while i < len(a) and a[i] == b[i]:
        i += 1
    if len(a) == len(b):
        return a[i + 1 :] == b[i + 1 :]
    return a[i:] == b[i + 1 :]


#: The shortest keyword that :func:`variant_groups` groups with a longer one holding it.
MIN_INSIDE = 4
#: False: :func:`variant_groups` links every spelling to its group's representative,
#: the most frequent one; True: keywords are grouped by chains of linked pairs (the
#: method before 2026-12-23), where a four-letter start that two motions share
#: (``0 3 2 1`` of a zigzag and of a figure-eight) joins both into one group
#: (docs/demo.md, "One key motion per movement").
CHAINED_VARIANTS = False


def variant_groups(
    keywords: Sequence[Letters], counts: Sequence[int]
) -> dict[Letters, tuple[Letters, ...]]:
    """Keywords grouped into spellings of one key motion, each linked to the most frequent.

    Two keywords of three or more letters are linked when they are
    :func:`one_edit_apart`, or when the shorter one has at least
    :data:`MIN_INSIDE` letters and lies :func:`inside` the longer one: a
    motion whose repetitions sometimes stop early or start late gives the
    chunker both the whole reading and the part (the held-out circle reads
    ``5 7 8 6 7 0``, and ``5 7 8 6`` where a pause at a via-point follows).
    Going through the keywords from the most frequent (``counts``, ties: the
    earlier in ``keywords``), each joins the first group whose representative
    it is linked to, else it starts a group of its own: every spelling is one
    edit from (or part of) its group's representative, never a chain of
    edits away, where a four-letter start that two motions share (``0 3 2 1``
    of the fourth vocabulary's zigzag and of its figure-eight) would join both
    (with :data:`CHAINED_VARIANTS`, the method before 2026-12-23, groups are
    the connected components of the links). Keywords of two letters stay alone:
    one edit changes half of them, and a pair is one edit from every
    three-letter keyword that holds both its letters (a rest pair would
    gather motions); for the same reason a three-letter keyword is not grouped
    with the longer ones holding it (a stroke that two motions share would
    join them: on fresh seeds of the paper's vocabulary it did). Each group is
    keyed by its representative, the spelling with the most occurrences
    (ties: the earlier in ``keywords``); the groups come in the
    order of their representatives in ``keywords`` and list the
    representative first, then the others in ``keywords`` order.

    Parameters
    ----------
    keywords : sequence of tuple of int
    counts : sequence of int, one per keyword
        How often each keyword occurs.

    Returns
    -------
    dict representative -> tuple of spellings

    Examples
    --------
    >>> groups = variant_groups([(3, 4, 8, 6, 9), (3, 8, 6, 9), (4, 1, 5), (4, 5)], [13, 34, 7, 83])
    >>> groups[(3, 8, 6, 9)], groups[(4, 1, 5)], groups[(4, 5)]
    (((3, 8, 6, 9), (3, 4, 8, 6, 9)), ((4, 1, 5),), ((4, 5),))
    >>> variant_groups([(5, 7, 8, 6, 7, 0), (5, 7, 8, 6), (8, 6, 7)], [20, 26, 9])
    {(5, 7, 8, 6): ((5, 7, 8, 6), (5, 7, 8, 6, 7, 0)), (8, 6, 7): ((8, 6, 7),)}
    """
    keywords = [tuple(k) for k in keywords]
    if len(counts) != len(keywords):
        raise InvalidInputError(
            f"variant_groups got {len(counts)} counts for {len(keywords)} keywords; give one "
            "count per keyword."
        )
    root = list(range(len(keywords)))  # union-find over keyword indices

    def find(i: int) -> int:
        while root[i] != i:
            root[i] = root[root[i]]
            i = root[i]
        return i

    def linked(a: Letters, b: Letters) -> bool:
        short, longer = (a, b) if len(a) <= len(b) else (b, a)
        return one_edit_apart(a, b) or (len(short) >= MIN_INSIDE and inside(short, longer))

    long = [i for i, k in enumerate(keywords) if len(k) >= 3]
    if CHAINED_VARIANTS:
        for n, i in enumerate(long):
            for j in long[n + 1 :]:
                if linked(keywords[i], keywords[j]):
                    root[find(i)] = find(j)
    else:  # each spelling linked to its group's representative, most frequent first
        heads: list[int] = []
        for i in sorted(long, key=lambda i: (-counts[i], i)):
            head = next((h for h in heads if linked(keywords[h], keywords[i])), None)
            if head is None:
                heads.append(i)
            else:
                root[i] = head
    members: dict[int, list[int]] = {}
    for i in range(len(keywords)):
        members.setdefault(find(i), []).append(i)
    reps = {r: max(m, key=lambda i: (counts[i], -i)) for r, m in members.items()}
    out: dict[Letters, tuple[Letters, ...]] = {}
    for i in sorted(reps.values()):
        group = members[find(i)]
        out[keywords[i]] = (keywords[i], *(keywords[j] for j in group if j != i))
    return out


def keyword_variants(
    extraction: Extraction | ChunkExtraction,
    group: bool,
    rest: Iterable[int] = (),
    resting: Iterable[int] = (),
) -> dict[Letters, tuple[Letters, ...]]:
    """The learner's keywords and the spellings each stands for (``variants_``).

    With ``group``, :func:`variant_groups` of the extraction's keywords,
    counted by their training occurrences (with the MDL chunker including
    those read with one edit), and with ``rest`` letters (``rest_letters_``)
    the groups :func:`alike_at_rest` then joins; otherwise every keyword alone.
    With ``resting`` letters (``rest_letters_``, :data:`MOVING_KEYWORDS`), the
    groups whose keyword is spelled with them alone are left out: the person
    at rest is not a key motion.
    """
    keywords = tuple(extraction.keywords)
    groups: dict[Letters, tuple[Letters, ...]]
    if not group:
        groups = {kw: (kw,) for kw in keywords}
    else:
        if isinstance(extraction, ChunkExtraction):
            counts = [len(extraction.occurrence_spans(kw)) for kw in keywords]
        else:
            counts = [len(extraction.occurrences(kw)) for kw in keywords]
        groups = variant_groups(keywords, counts)
        rest = frozenset(int(x) for x in rest)
        if rest:
            groups = alike_at_rest(groups, dict(zip(keywords, counts, strict=True)), rest)
    still = frozenset(int(x) for x in resting)
    return {kw: g for kw, g in groups.items() if not (still and set(kw) <= still)}


def rest_letters(documents: Sequence[Document], speeds: Sequence[FloatArray]) -> tuple[int, ...]:
    """The letters most of whose frames are still: the states of the rest posture.

    A frame is still when its speed is below its session's resting floor
    (:data:`BOUT_NOISE_FACTOR` times the session's 10th percentile of speed,
    the noise floor of a rest with ``bouts``); a letter is a rest letter when
    more than half of the frames of all its runs are still.

    Parameters
    ----------
    documents : list of Document
        The sessions' documents (``documents_``); ``starts`` index the frames.
    speeds : list of ndarray, each (T_i,)
        Every session's speed (:func:`keymotion.movement.movement_speed`).

    Returns
    -------
    tuple of int
        The rest letters, in increasing order.
    """
    if len(documents) != len(speeds):
        raise InvalidInputError(
            f"rest_letters got {len(documents)} documents and {len(speeds)} speeds; give one "
            "speed per session."
        )
    letters, still = [], []
    for doc, speed, floor in zip(documents, speeds, _rest_floors(speeds), strict=True):
        if len(doc):  # the runs tile the frames from the first run's start on
            first = int(doc.starts[0])
            frames = speed[first : first + int(doc.durations.sum())]
            letters.append(np.repeat(np.asarray(doc.letters, np.int64), doc.durations))
            still.append(frames < floor)
    if not letters:
        return ()
    letter, is_still = np.concatenate(letters), np.concatenate(still)
    total = np.bincount(letter)
    return tuple(int(j) for j in np.flatnonzero(2 * np.bincount(letter, weights=is_still) > total))


def alike_at_rest(
    groups: Mapping[Letters, Sequence[Letters]],
    counts: Mapping[Letters, int],
    rest: frozenset[int],
) -> dict[Letters, tuple[Letters, ...]]:
    """Keyword groups whose representatives differ only in rest letters, as one group.

    Two representatives are alike when they have the same length and the same
    letter at every place where either holds a letter not in ``rest``: a
    motion through the rest posture spelled with one rest state or another.
    A representative of rest letters alone stays alone (every rest would be
    one). A joined group is keyed by the member with the most occurrences
    (the sum of ``counts`` over its spellings; ties: the earlier group) and
    lists that member's spellings, then the others', in group order; groups
    come in the order of their representatives in ``groups``.

    Examples
    --------
    >>> groups = {(5, 0, 5, 0): ((5, 0, 5, 0),), (3, 4): ((3, 4),), (5, 1, 5, 1): ((5, 1, 5, 1),)}
    >>> alike_at_rest(groups, {(5, 0, 5, 0): 9, (3, 4): 7, (5, 1, 5, 1): 12}, frozenset({0, 1}))
    {(3, 4): ((3, 4),), (5, 1, 5, 1): ((5, 1, 5, 1), (5, 0, 5, 0))}
    """
    joined: dict[object, list[Letters]] = {}
    for rep in groups:
        moving = any(x not in rest for x in rep)
        key = tuple(-1 if x in rest else x for x in rep) if moving else ("alone", rep)
        joined.setdefault(key, []).append(rep)
    order = {rep: i for i, rep in enumerate(groups)}
    out: list[tuple[Letters, tuple[Letters, ...]]] = []
    for members in joined.values():
        head = max(members, key=lambda r: (sum(counts.get(k, 0) for k in groups[r]), -order[r]))
        rest_of = [r for r in members if r != head]
        out.append((head, tuple(k for r in (head, *rest_of) for k in groups[r])))
    return dict(sorted(out, key=lambda item: order[item[0]]))


def _split_tokens(
    tokens: Sequence[Token],
    documents: Sequence[Document],
    speeds: Sequence[FloatArray],
    trim: float,
    rest: int,
) -> list[Token]:
    """Cut each token at the rests inside it (:func:`keymotion.movement.split_span`).

    A piece covers the letters whose runs overlap its frames and counts as
    one part; a token without a rest inside is kept as it is.
    """
    out: list[Token] = []
    for t in tokens:
        o = t.occurrence
        out.extend(
            _cut(
                t, documents[o.session], split_span(speeds[o.session], o.start, o.stop, trim, rest)
            )
        )
    return out


def _cut(t: Token, doc: Document, pieces: Sequence[tuple[int, int]]) -> list[Token]:
    """``t`` as the frame spans ``pieces``, each with the letters whose runs overlap it."""
    if len(pieces) == 1:
        return [t]
    o, out = t.occurrence, []
    ends = doc.starts[t.first : t.stop] + doc.durations[t.first : t.stop]
    for a, b in pieces:
        first = t.first + int(np.searchsorted(ends, a, side="right"))
        stop = t.first + int(np.searchsorted(doc.starts[t.first : t.stop], b, side="left"))
        out.append(Token(dataclasses.replace(o, start=a, stop=b), first, max(stop, first + 1)))
    return out


def _join_tokens(tokens: Sequence[Token], gap: int = 0) -> list[Token]:
    """Join each occurrence to the keyword's previous one when they are one movement.

    In session and time order, an occurrence is joined to the previous
    occurrence of the same keyword in the same session when they touch or
    overlap (no still frame between them), or are at most ``gap`` frames
    apart. Other keywords' occurrences do not matter, in training (one
    keyword's occurrences at a time) as in recognition. A joined token covers
    the letters of both and counts their parts; tokens stay in time order.
    """
    out: list[Token] = []
    last: dict[tuple[int, Letters], int] = {}  # (session, keyword) -> index in out
    order = sorted(
        tokens, key=lambda t: (t.occurrence.session, t.occurrence.start, t.occurrence.stop)
    )
    for t in order:
        o = t.occurrence
        k = last.get((o.session, o.keyword))
        if k is not None and o.start <= out[k].occurrence.stop + gap:
            prev = out[k]
            joined = Occurrence(
                o.session, prev.occurrence.start, max(o.stop, prev.occurrence.stop), o.keyword
            )
            out[k] = Token(
                joined, min(prev.first, t.first), max(prev.stop, t.stop), prev.parts + t.parts
            )
        else:
            last[(o.session, o.keyword)] = len(out)
            out.append(t)
    return out


def _session_list(sessions) -> list[FloatArray]:
    if isinstance(sessions, np.ndarray) and sessions.ndim == 2:
        return [np.asarray(sessions, dtype=np.float64)]
    return [np.asarray(X, dtype=np.float64) for X in sessions]
