"""Where the keywords occur in the training sessions, in frames.

A keyword's occurrence in a document is a run of letters; the key motion's is
the frames the person moved in. This module turns one into the other, as
:class:`keymotion.KeyMotionLearner` does with its settings: the letters' runs
trimmed to the movement (``trim``), repeats without a rest joined
(``join_repeats``), occurrences cut at rests and joined across pauses
(``split_rest``, ``join_gap``), every spelling of a keyword group read as the
group's (``group_variants``), aligned to the key motion's own trajectory
(``align``), and extended to the whole movement, rest to rest (``bouts``).
"""

from __future__ import annotations

import dataclasses
from collections import Counter
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ._types import FloatArray, Letters
from .alignment import align_to_template, key_motion_template
from .chunking import ChunkExtraction
from .documents import Document
from .errors import InvalidInputError
from .keywords import Extraction
from .movement import REST_SPEED_FACTOR, movement_bout, movement_speed, split_span, trim_span

__all__ = [
    "BOUT_NOISE_FACTOR",
    "TRIM_REST_AT_FLOOR",
    "Occurrence",
    "Token",
    "aligned_occurrences",
    "bout_occurrences",
    "bout_reads",
    "key_motion_templates",
    "merged_occurrences",
    "rest_letters",
    "training_occurrences",
    "training_tokens",
    "trim_floor",
    "typical_reading",
]

#: With ``bouts``: a rest's still threshold is at least this many times the
#: session's 10th percentile of speed, the resting hand's own speed. With 5 mm of
#: sensor noise the resting hand is faster than 5 % of a motion's peak, so without
#: it the rests between repetitions are not still and a bout runs over several;
#: 2 and 5 gave the same as 3 (docs/demo.md, "Whole movements, rest to rest").
BOUT_NOISE_FACTOR = REST_SPEED_FACTOR  # 3: one factor for every still threshold over the noise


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
    :func:`keymotion.variants.keyword_variants` gives) a keyword's occurrences are those of all its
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


def merged_occurrences(
    occurrences: Mapping[Letters, Sequence[Occurrence]],
    groups: Mapping[Letters, Sequence[Letters]],
) -> dict[Letters, list[Occurrence]]:
    """Every key motion's occurrences: those of the keywords merged into it, as one.

    ``groups`` is :func:`keymotion.merging.same_movements`' result (``merged_``); overlapping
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
