"""The learning pipeline in one estimator: SARM -> documents -> keywords -> key motions.

:class:`KeyMotionLearner` runs the paper's phases 1–2 (Fig. 2): fit a SARM on
the sessions (§2.2), write each session as a document (§3), extract keywords
without a dictionary (§2.3; Umemura's extractor, or the MDL chunker of
:mod:`keymotion.chunking`), and turn every keyword back into a motion
(footnote 6). It also recognises keywords in new motion (Fig. 4, SPEC R1).

The learner wires the pieces; each lives in the module of its concept:
:mod:`keymotion.occurrences` (keyword occurrences in frames: trimmed, cut at
rests, joined, aligned, extended to whole movements), :mod:`keymotion.rests`
(the rest chosen from the data), :mod:`keymotion.variants` (spellings of one
key motion) and :mod:`keymotion.merging` (keywords of one motion as one key
motion). The module constants below, and those of the steps in the modules
above, are switches kept so that a benchmark row can run the method as it was
before each change; :func:`method_constants` lists them all.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Hashable, Mapping, Sequence
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from . import merging as _merging
from . import motion as _motion
from . import movement as _movement
from . import occurrences as _occurrences
from . import variants as _variants
from ._types import FloatArray, Letters
from .chunking import ChunkerConfig, ChunkExtraction, extract_keywords_mdl
from .documents import Document, as_letters, compress
from .errors import InvalidInputError, InvalidTypeError, NotFittedError
from .evaluation import dtw_distance
from .keywords import Extraction, ExtractorConfig, extract_keywords
from .merging import (
    _centred,
    _median_distance,
    _same_bout,
    _shape_distances,
    _spread_first,
    bouts_held,
    same_movements,
    same_shapes,
    shape_split,
)
from .motion import KeyMotion, exemplar_motion, keyword_motion
from .movement import (
    POSITION_TRIM,
    check_fraction,
    check_rest,
    check_window,
    movement_speed,
    still_noise,
)
from .occurrences import (
    Occurrence,
    Token,
    _frames,
    _join_tokens,
    _split_tokens,
    aligned_occurrences,
    bout_occurrences,
    bout_reads,
    key_motion_templates,
    merged_occurrences,
    rest_letters,
    training_tokens,
    trim_floor,
    typical_reading,
)
from .rests import choose_bout_rest, choose_rest, still_gap
from .sarm import (
    PAPER_CONSTANT,
    PAPER_SELF_TRANSITION,
    SARM,
    _as_list,
    _validate_session,
    min_duration_for,
)
from .variants import keyword_variants

__all__ = ["METHODS", "KeyMotionLearner", "method_constants", "method_settings", "noise_floor_for"]

#: Values of ``KeyMotionLearner(restart_criterion=...)``.
RESTART_CRITERIA = ("likelihood", "description_length")
#: Values of ``KeyMotionLearner(perform=...)``: what the robot performs for a keyword.
PERFORM = ("rollout", "exemplar")
#: Settings that work on a key motion's exemplar, and what they are with
#: ``perform="rollout"`` unless given: the shape checks compare with the exemplar,
#: a split's sides each perform their own, and the average is the exemplar's.
#: ``method_settings`` and ``keymotion learn`` both apply it.
WITHOUT_EXEMPLAR = {"verify_shape": None, "split_shapes": None, "average_exemplar": False}
#: With ``split_rest="auto"``: no rest shorter than the speed's moving-average
#: window (``trim_window``) is chosen. Below it a turning point without a pause,
#: smoothed over the window, looks as still as a rest, and cutting there splits
#: one motion into strokes. False: candidates from 2 frames, the method before
#: (2026-12-22; held-out vocabulary F1 0.87 -> 0.88 on seeds 0-19 and
#: 0.77 -> 0.80 on 100-119, a slower person's 0.49 -> 0.52, never lower in twelve
#: conditions; docs/demo.md, "A rest no shorter than the speed's window").
REST_FLOOR_AT_WINDOW = True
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
        "bout_noise_factor": float(_occurrences.BOUT_NOISE_FACTOR),
        "merge_same_movements": bool(MERGE_SAME_MOVEMENTS),
        "chained_variants": bool(_variants.CHAINED_VARIANTS),
        "bout_rest_chosen": bool(BOUT_REST_CHOSEN),
        "rest_within_se": bool(REST_WITHIN_SE),
        "rest_letters_alike": bool(REST_LETTERS_ALIKE),
        "spread_over_all": bool(_merging.SPREAD_OVER_ALL),
        "trim_rest_at_floor": bool(_occurrences.TRIM_REST_AT_FLOOR),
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
#: like the key motion"), and a key motion whose occurrences fall in two shapes split in
#: two (``split_shapes`` 0.5, since 2026-12-25: over 960 tutor runs F1 higher by more than
#: 0.02 in 41, lower in 6, the slower person's fourth vocabulary 0.897 -> 0.947, the
#: filter exact in one run fewer; docs/demo.md, "Key motions of two shapes, split"),
#: and a noise floor under the SARM's states (``noise_floor="auto"``, since 2026-12-25:
#: over 1,200 tutor runs F1 higher by more than 0.02 in 350 and lower in 180, every
#: vocabulary 0.94 or more at 0 and 0.3 mm of sensor noise where three were at 0.91, the
#: filter exact in 1,180 against 1,181; docs/demo.md, "A noise floor under the states"),
#: and the robot performing the DTW average of each key motion's occurrences, scaled to its
#: medoid's size (``average_exemplar``, since 2026-12-25: over 1,280 tutor runs, eight
#: persons by eight vocabularies, F1 higher by more than 0.02 in 154 and lower in 42, the
#: 5 mm sixth 0.81 -> 0.86 and small-quick 0.47 -> 0.54, both motions kept in
#: 1,227 against 1,217, the filter exact in 1,222 against 1,219; ``keymotion demo``'s robot
#: practises with gain 1.5 with it; docs/demo.md, "The exemplar averaged").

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
        "split_shapes": None,
        "noise_floor": None,
        "perform": "rollout",
        "average_exemplar": False,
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
        "split_shapes": None,
        "noise_floor": None,
        "perform": "rollout",
        "average_exemplar": False,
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
        # Aligned occurrences (align=True) were a default from 2026-12-18 to 2026-12-25:
        # since occurrences are whole movements (bouts) they earn nothing at 0-1 mm and
        # cost F1 through noise (docs/demo.md, "Alignment off").
        "align": False,
        "bouts": True,
        "merge_shapes": True,
        "verify_shape": 2.0,
        "split_shapes": 0.5,
        "noise_floor": "auto",
        "perform": "exemplar",
        "average_exemplar": True,
    },
}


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
    rest_anchor : int or None, default None
        :class:`SARM`'s ``rest_anchor``: the states model positions relative
        to where the hand rests, anchored at still runs of at least this many
        frames (e.g. 25, 1 s at 25 Hz; :func:`keymotion.movement.rest_posture`),
        in training and in every recording recognised; speeds, trims, bouts,
        exemplars and the shape checks keep the positions as recorded. For
        small quick gestures (a few centimetres in a fraction of a second),
        whose absolute positions split the rest into a state per place and
        leave the gesture one letter of jitter; it costs larger motions with
        sensor noise (docs/demo.md, "Small quick motions"). Needs
        ``perform="exemplar"``: the states' rollout would be relative to the
        rest posture (a key motion without any occurrence of two frames or
        more, which has no exemplar and keeps its rollout, would be so too).
        None: absolute positions.
    noise_floor : float, "auto" or None, default None
        (``"auto"`` in ``method="keymotion-positions"`` since 2026-12-25)
        :class:`SARM`'s ``noise_floor``: every state's noise gets the variance of
        a white noise of this standard deviation per channel (data units) on top
        of its own, so no state predicts a frame better. ``"auto"`` (needs ``trim``)
        takes the noise whose frame-to-frame change is as large as what the
        trim calls still (:func:`keymotion.movement.still_noise`: ``trim``
        times the sessions' peak speed, over ``sqrt(D)``), fitted as
        ``noise_floor_``. With a very clean sensor the states of a resting hand
        otherwise predict a frame to a fraction of a millimetre, and one
        motion is spelled differently in every repetition (docs/demo.md, "A
        noise floor under the states"). None: none.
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
        Those figures are from before ``bouts``: with whole movements it earns
        nothing at 0-1 mm of noise and costs F1 through more (4 mm 0.925 ->
        0.913 over eight vocabularies), so ``"keymotion-positions"`` leaves it
        off since 2026-12-25 (docs/demo.md, "Alignment off").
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
    split_shapes : float or None, default None
        With ``perform="exemplar"``: a key motion whose occurrences split in
        two shapes with at least this mean silhouette (:func:`shape_split`; 0.5
        is Kaufman & Rousseeuw's "reasonable structure") is split. Two motions
        that share a stroke can be read with the same letters, and their bouts
        are then one key motion of two shapes (the slower person's zigzag and
        figure-eight, the sixth vocabulary's rock and ell). The side that is
        mostly another key motion's movements goes to it (``misread_``), any
        other becomes a key motion of its own (``split_from_``); each key
        motion split performs its own side's exemplar, and :meth:`recognize`
        gives a new occurrence to the nearer of the two exemplars. Over 960
        tutor runs (six vocabularies; the default, slower, quicker and noisy
        persons; fresh seeds) motif-set F1 is higher by more than 0.02 in 41
        runs and lower in 6 (the slower person's fourth vocabulary 0.897 ->
        0.947, the sixth 0.910 -> 0.940), the filter keeps exactly the
        meaningful key motions in one run fewer, and a fit lists up to 0.7
        more key motions per seed (docs/demo.md, "Key motions of two shapes,
        split"); 0.5 in ``method="keymotion-positions"`` since 2026-12-25.
        None: no split.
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
    average_exemplar : bool, default False
        With ``perform="exemplar"``: perform the DTW barycentre of the key
        motion's occurrences (:func:`keymotion.motion.dtw_average`) instead of
        the recorded medoid, its timing and size kept (the average scaled by
        the least-squares factor onto the medoid,
        :data:`keymotion.motion.SIZED_AVERAGE`) and the sensor's noise averaged
        out. The shape checks (``merge_shapes``, ``split_shapes``,
        ``verify_shape``) compare with it too. On in
        ``method="keymotion-positions"`` since 2026-12-25; docs/demo.md, "The
        exemplar averaged".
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
    noise_floor_ : float or None
        The SARM's noise floor this fit used (``noise_floor``, with ``"auto"``
        resolved on the training sessions); None: none.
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
    split_from_ : dict keyword -> keyword
        With ``split_shapes``: every key motion split off another by its
        shapes and the keyword it was split from (whose spellings it shares,
        :meth:`spellings`); empty otherwise.
    misread_ : dict keyword -> keyword
        With ``split_shapes``: every key motion some of whose occurrences were
        another key motion's movements, told apart by their shapes, and that
        key motion, which holds them (:meth:`recognize` gives it an
        occurrence whose shape is nearer its exemplar); empty otherwise.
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
        rest_anchor: int | None = None,
        noise_floor: float | Literal["auto"] | None = None,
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
        split_shapes: float | None = None,
        perform: Literal["rollout", "exemplar"] = "rollout",
        average_exemplar: bool = False,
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
        self.rest_anchor = rest_anchor
        self.noise_floor = noise_floor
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
        self.split_shapes = split_shapes
        self.perform = perform
        self.average_exemplar = average_exemplar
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
            ``restart_criterion="likelihood"``, ``join_repeats=False`` sets
            ``joined_motions=False``, ``perform="rollout"`` the shape checks and
            ``average_exemplar`` off, and ``trim=None`` a method's
            ``noise_floor="auto"`` to None unless those are given too.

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
            rest_anchor=self.rest_anchor,
            noise_floor=getattr(self, "noise_floor_", None)
            if self.noise_floor == "auto"
            else self.noise_floor,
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
        _require_bool(self.average_exemplar, "average_exemplar")
        if self.average_exemplar and self.perform != "exemplar":
            raise InvalidInputError(
                "average_exemplar=True averages a key motion's occurrences into what it "
                "performs and needs perform='exemplar' (method 'keymotion-positions'), or "
                "average_exemplar=False."
            )
        if self.rest_anchor is not None and self.perform != "exemplar":
            raise InvalidInputError(
                f"rest_anchor={self.rest_anchor!r} models positions relative to the rest "
                "posture, and the AR rollout of such states is relative to it too; it needs "
                "perform='exemplar' (method 'keymotion-positions'), or rest_anchor=None."
            )
        if self.split_shapes is not None:
            if not _is_number(self.split_shapes) or not 0.0 < self.split_shapes < 1.0:
                raise InvalidInputError(
                    "split_shapes must be None or the silhouette a key motion's split in two "
                    f"shapes needs, in (0, 1) (e.g. 0.5), got {self.split_shapes!r}."
                )
            if self.perform != "exemplar":
                raise InvalidInputError(
                    f"split_shapes={self.split_shapes!r} performs each side of a split as its "
                    "own recorded exemplar and needs perform='exemplar'; pass "
                    "split_shapes=None with perform='rollout'."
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
        self.noise_floor_ = noise_floor_for(self.noise_floor, sessions, self.trim, self.trim_window)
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
            _occurrences.TRIM_REST_AT_FLOOR
            or MOVING_KEYWORDS
            or (REST_LETTERS_ALIKE and self.group_variants)
        ):
            self.rest_letters_ = rest_letters(self.documents_, speeds)
            if _occurrences.TRIM_REST_AT_FLOOR:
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
        self.split_from_: dict[Letters, Letters] = {}
        self.misread_: dict[Letters, Letters] = {}
        if self.split_shapes is not None:
            self._split_shapes(sessions)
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
            self.shape_spreads_[kw] = _median_distance(distances[: _merging.SPREAD_OCCURRENCES])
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

    def _split_shapes(self, sessions: Sequence[FloatArray]) -> None:
        """Key motions of two shapes become two (``split_shapes``, :func:`shape_split`).

        Where a key motion's occurrences split cleanly in two shapes, the side
        that holds its exemplar keeps its keyword and performs the exemplar of
        its own side. The other side is either another key motion's movements,
        misread with these letters (at least half of its occurrences are
        occurrences of one other key motion, the test :func:`same_movements`
        merges by; not one that itself misreads another's): they are that key
        motion's (``misread_``), which performs what it did; or it becomes a
        key motion of its own, just after it in ``keywords_``, named by its
        occurrences' most common reading that names nothing else (no split
        where every reading does, or where they are fewer than a key motion
        needs to be split itself, twice :data:`keymotion.merging.MIN_SPLIT_SIDE`: a few odd
        movements, often small ones the person makes at rest), performing its
        own exemplar (``split_from_``). Then, as :meth:`recognize` assigns a new
        recording's, every occurrence of three frames or more of a key motion
        that misread another's goes to the one of the two whose exemplar its
        shape is nearer (one of the other's own movements is not added
        twice), and then every occurrence of a key motion split in two (its
        own and those just given to it) to the nearer of the two.
        """
        taken = set(self.keywords_) | {
            v for groups in self.merged_.values() for g in groups for v in self.variants_[g]
        }
        threshold = float(self.split_shapes)  # type: ignore[arg-type]
        sides: dict[Letters, tuple[list[Occurrence], list[Occurrence]]] = {}
        for kw in self.keywords_:
            own, motion = self.occurrences_[kw], self.motions_[kw]
            split = shape_split(own, sessions, threshold)
            if split is None:
                continue
            _, labels, _ = split
            holder = [int(s) for o, s in zip(own, labels, strict=True) if o.holds(motion.exemplar)]
            kept = holder[0] if holder else int(np.argmax(np.bincount(labels, minlength=2)))
            sides[kw] = tuple(  # type: ignore[assignment]
                [o for o, s in zip(own, labels, strict=True) if s == side]
                for side in (kept, 1 - kept)
            )
        motions = dict(self.motions_)
        children: dict[Letters, Letters] = {}  # parent -> the key motion split off it
        for kw, (mine, rest) in sides.items():
            held, target = max(
                ((bouts_held(rest, self.occurrences_[k]), k) for k in self.keywords_ if k != kw),
                key=lambda x: x[0],
                default=(0, None),
            )
            if target is not None and 2 * held >= len(rest):
                if target in self.misread_:
                    continue  # it misreads another's itself: no chain of them
                self.misread_[kw] = target
            elif len(rest) < 2 * _merging.MIN_SPLIT_SIDE:
                continue  # too few to be split themselves, too few to be a key motion
            else:
                name = self._reading_name(rest, taken, [*self.keywords_, *children.values()])
                if name is None:
                    continue  # a motion of its own with no name left: no split
                taken.add(name)
                children[kw] = name
                motions[name] = exemplar_motion(
                    motions[kw], sessions, _spans(rest), self.average_exemplar
                )
            motions[kw] = exemplar_motion(
                motions[kw], sessions, _spans(mine), self.average_exemplar
            )
        for kw, target in list(self.misread_.items()):
            if target in self.misread_:  # it was found to misread another after kw chose it
                del self.misread_[kw]
                motions[kw] = self.motions_[kw]
        shapes = {kw: _centred(m.trajectory) for kw, m in motions.items()}
        occurrences = {kw: list(occ) for kw, occ in self.occurrences_.items()}
        for kw, target in self.misread_.items():
            mine, given = _nearer_sides(
                occurrences[kw], sessions, shapes[kw], shapes[target], target
            )
            occurrences[kw] = mine
            occurrences[target] = _given_to(occurrences[target], given, sessions, shapes[target])
        keywords: list[Letters] = []
        for kw in self.keywords_:
            keywords.append(kw)
            child = children.get(kw)
            if child is None:
                continue
            mine, given = _nearer_sides(occurrences[kw], sessions, shapes[kw], shapes[child], child)
            if not mine or not given:  # no side left: no split (it performs its side's)
                del motions[child]
                continue
            occurrences[kw], occurrences[child] = mine, given
            keywords.append(child)
            self.split_from_[child] = kw
        self.keywords_ = tuple(keywords)
        self.occurrences_ = {kw: occurrences[kw] for kw in keywords}
        self.motions_ = {kw: motions[kw] for kw in keywords}

    def _reading_name(
        self, occurrences: Sequence[Occurrence], taken: set[Letters], names: Sequence[Letters]
    ) -> Letters | None:
        """The most common reading of ``occurrences`` that names no other key motion (None: none).

        A reading is the letters of the document runs an occurrence overlaps;
        it may not be in ``taken`` (every keyword and spelling), nor hold one
        of ``names`` (the key motions) or lie inside one, since the
        contingency filter counts an answer wherever a recognised key motion's
        letters hold it (:class:`keymotion.reactions.ContingencyRule`'s
        ``inside``). Ties go to the reading met first.
        """
        counts: dict[Letters, int] = {}
        for o in occurrences:
            doc = self.documents_[o.session]
            ends = doc.starts + doc.durations
            inside = (doc.starts < o.stop) & (ends > o.start)
            reading = tuple(int(doc.letters[i]) for i in np.flatnonzero(inside))
            if len(reading) < 2 or reading in taken:
                continue
            if any(_holds(reading, k) or _holds(k, reading) for k in names):
                continue  # it would read as that key motion (ContingencyRule's inside)
            counts[reading] = counts.get(reading, 0) + 1
        return max(counts, key=counts.__getitem__) if counts else None

    def _exemplar(
        self, motion: KeyMotion, kw: Letters, sessions: Sequence[FloatArray]
    ) -> KeyMotion:
        """``motion`` performed as the most typical of ``kw``'s occurrences (``exemplar``)."""
        spans = [(o.session, o.start, o.stop) for o in self.occurrences_[kw]]
        return exemplar_motion(motion, sessions, spans, self.average_exemplar)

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

    def read_as(self, keyword: Sequence[int]) -> Letters:
        """The extracted keyword whose letters read one of ``keywords_`` (its word-list entry).

        The keyword itself, or for a key motion split off another by its
        shapes (``split_shapes``, ``split_from_``) the keyword it was split
        from: its own letters name it, the other's read it.
        """
        self._check_fitted()
        kw = as_letters(keyword, "keyword")
        if kw not in self.motions_:
            raise InvalidInputError(
                f"{list(kw)} is not a keyword; keywords are {[list(k) for k in self.keywords_]}."
            )
        return getattr(self, "split_from_", {}).get(kw, kw)

    def spellings(self, keyword: Sequence[int]) -> tuple[Letters, ...]:
        """Every spelling one of ``keywords_`` stands for, itself first.

        Those of its spelling variants (``variants_``) and, with ``bouts``, of
        the keywords merged into it because their movements are its own
        (``merged_``).
        """
        self._check_fitted()
        kw = as_letters(keyword, "keyword")
        kw = getattr(self, "split_from_", {}).get(kw, kw)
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
            return self._looking_alike(X, self._split_sides(X, occurrences))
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
        return self._looking_alike(X, self._split_sides(X, ordered))

    def _split_sides(self, X: npt.ArrayLike, found: list[Occurrence]) -> list[Occurrence]:
        """``found``, each occurrence of a split key motion on its nearer side (``split_shapes``).

        As in training: first every occurrence of a key motion that misread
        another's movements (``misread_``) goes to the one of the two whose
        exemplar its shape is nearer under DTW, dropped where that key motion
        found the same movement itself (:func:`bouts_held`); then every
        occurrence of a key motion split in two (``split_from_``) goes to the
        nearer of the two. One of two frames or fewer stays the keyword's own.
        """
        misread = getattr(self, "misread_", {})
        children = {parent: child for child, parent in getattr(self, "split_from_", {}).items()}
        if not misread and not children:
            return found
        frames = np.asarray(X, dtype=np.float64)
        shape: dict[Letters, FloatArray] = {}

        def shape_of(kw: Letters) -> FloatArray:
            if kw not in shape:
                shape[kw] = _centred(self.motions_[kw].trajectory)
            return shape[kw]

        out = [o for o in found if o.keyword not in misread]
        for kw, target in misread.items():  # in fit's order, key motion by key motion
            mine, given = _nearer_sides(
                [o for o in found if o.keyword == kw], [frames], shape_of(kw), shape_of(target),
                target,
            )  # fmt: skip
            own = [f for f in out if f.keyword == target]
            out = [f for f in out if f.keyword != target] + mine
            out += _given_to(own, given, [frames], shape_of(target))
        final = []
        for o in sorted(out, key=lambda o: (o.start, o.stop)):
            if o.keyword in children:
                child = children[o.keyword]
                mine, given = _nearer_sides(
                    [o], [frames], shape_of(o.keyword), shape_of(child), child
                )
                o = (mine or given)[0]
            final.append(o)
        return final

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
    if overrides.get("perform") == "rollout":
        settings.update({k: v for k, v in WITHOUT_EXEMPLAR.items() if k not in overrides})
    if "trim" in overrides and overrides["trim"] is None and "noise_floor" not in overrides:
        if settings["noise_floor"] == "auto":
            settings["noise_floor"] = None  # measured from what the trim calls still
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


def _holds(longer: Sequence[int], shorter: Sequence[int]) -> bool:
    """Whether ``shorter``'s letters stand, in a row, inside ``longer`` (or are it)."""
    n = len(shorter)
    return any(tuple(longer[i : i + n]) == tuple(shorter) for i in range(len(longer) - n + 1))


def _spans(occurrences: Sequence[Occurrence]) -> list[tuple[int, int, int]]:
    """``(session, start, stop)`` of every occurrence."""
    return [(o.session, o.start, o.stop) for o in occurrences]


def _in_time(o: Occurrence) -> tuple[int, int]:
    return (o.session, o.start)


def _nearer_sides(
    occurrences: Sequence[Occurrence],
    sessions: Sequence[FloatArray],
    own: FloatArray,
    other: FloatArray,
    name: Letters,
) -> tuple[list[Occurrence], list[Occurrence]]:
    """``occurrences`` split between the shape ``own`` and the shape ``other`` (named ``name``).

    Each of three frames or more goes to the nearer under DTW (ties: ``own``);
    one of two frames or fewer stays.
    """
    mine, given = [], []
    for o in occurrences:
        frames = sessions[o.session][o.start : o.stop]
        if o.n_frames > 2 and _nearer([own, other], frames) == 1:
            given.append(dataclasses.replace(o, keyword=name))
        else:
            mine.append(o)
    return mine, given


def _given_to(
    own: Sequence[Occurrence],
    given: Sequence[Occurrence],
    sessions: Sequence[FloatArray],
    shape: FloatArray,
) -> list[Occurrence]:
    """One key motion's occurrences ``own`` with those another misread (``given``) added.

    A given occurrence that is the same movement as some of ``own`` (the same
    session, overlapping by half the longer) replaces them where its shape is
    nearer the key motion's ``shape`` (minus its mean frame) under DTW than
    each of theirs, and is left out otherwise; one of two frames or fewer has
    no shape and loses. In time order.
    """

    def distance(o: Occurrence) -> float:
        if o.n_frames <= 2:
            return math.inf
        return dtw_distance(shape, _centred(sessions[o.session][o.start : o.stop]))

    out = list(own)
    for g in given:
        same = [o for o in out if _same_bout(g, o)]
        if not same:
            out.append(g)
            continue
        mine = distance(g)
        if all(mine < distance(o) for o in same):
            out = [o for o in out if o not in same] + [g]
    return sorted(out, key=_in_time)


def _nearer(shapes: Sequence[FloatArray], frames: npt.ArrayLike) -> int:
    """Which of ``shapes`` (each minus its mean frame) ``frames`` is nearest under DTW.

    Ties go to the first.
    """
    shape = _centred(frames)
    distances = [dtw_distance(s, shape) for s in shapes]
    return int(np.argmin(distances))


def _is_number(value: object) -> bool:
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool | np.bool_
    )


def _require_bool(value: object, name: str) -> None:
    """Refuse an on/off setting that is not True or False (numpy's bools count)."""
    if not isinstance(value, bool | np.bool_):
        raise InvalidTypeError(f"{name} must be True or False, got {value!r}.")


def noise_floor_for(
    noise_floor: float | Literal["auto"] | None,
    sessions: Sequence[FloatArray],
    trim: float | None,
    trim_window: int = 5,
) -> float | None:
    """The SARM's noise floor of a ``noise_floor`` setting (:class:`KeyMotionLearner`).

    ``"auto"`` is :func:`keymotion.movement.still_noise` of ``sessions`` at the
    ``trim`` fraction (``trim`` must be set); a number or None is returned as it
    is (:class:`SARM` validates it). ``keymotion learn --states auto`` fits its
    candidates with the same floor as the learner.
    """
    if noise_floor != "auto":
        return noise_floor
    if trim is None:
        raise InvalidInputError(
            "noise_floor='auto' is the noise as large as what the trim calls still and needs "
            "trim (e.g. trim=0.05, method 'keymotion-positions'); give a number (data "
            "units) or None."
        )
    arrays: list[FloatArray] = []
    for i, X in enumerate(_as_list(sessions)):  # refused as the SARM refuses it, first
        arrays.append(_validate_session(X, i, arrays[0].shape[1] if arrays else None, 0))
    return still_noise(arrays, float(trim), trim_window)


def _session_list(sessions) -> list[FloatArray]:
    if isinstance(sessions, np.ndarray) and sessions.ndim == 2:
        return [np.asarray(sessions, dtype=np.float64)]
    return [np.asarray(X, dtype=np.float64) for X in sessions]
