"""Keyword occurrences in frames (keymotion.occurrences): joined, cut at rests, grouped, bouts."""

from __future__ import annotations

import numpy as np
import pytest

from keymotion.errors import InvalidInputError
from keymotion.movement import movement_speed
from keymotion.occurrences import bout_occurrences
from keymotion.tutor import minimum_jerk


def _joined(tokens, gap=0):
    from keymotion.occurrences import _join_tokens

    return [(t.occurrence.session, t.occurrence.start, t.occurrence.stop, t.first, t.stop)
            for t in _join_tokens(tokens, gap)]  # fmt: skip


def test_grouped_spellings_are_joined_across_spellings():
    from keymotion.documents import compress
    from keymotion.keywords import Extraction, ExtractorConfig, WordEntry, WordList
    from keymotion.occurrences import training_occurrences

    # One run of two frames per letter; the tokens 1 2 3 | 1 2 4 3 touch, the last stands alone.
    tokens = [(1, 2, 3), (1, 2, 4, 3), (5,), (1, 2, 3)]
    doc = compress(np.repeat([x for t in tokens for x in t], 2))
    words = {t: WordEntry(2, 1, 0.0) for t in set(tokens)}
    extraction = Extraction(
        ExtractorConfig(), WordList(words, 1), [tokens], (0.0,), ((1, 2, 4, 3), (1, 2, 3))
    )
    groups = {(1, 2, 3): ((1, 2, 3), (1, 2, 4, 3))}
    whole = training_occurrences(extraction, [doc], [], None, 5, True, groups)
    assert [(o.start, o.stop, o.keyword) for o in whole[(1, 2, 3)]] == [
        (0, 14, (1, 2, 3)),  # the two spellings, touching: one occurrence
        (16, 22, (1, 2, 3)),
    ]
    alone = training_occurrences(extraction, [doc], [], None, 5, True)
    assert [(o.start, o.stop) for o in alone[(1, 2, 3)]] == [(0, 6), (16, 22)]
    assert [(o.start, o.stop) for o in alone[(1, 2, 4, 3)]] == [(6, 14)]


def test_typical_reading_takes_the_median_number_of_parts():
    from keymotion.documents import compress
    from keymotion.occurrences import Occurrence, Token, typical_reading

    # letters: 0 | 1 2 1 2 | 0 | 1 2 1 2 | 0 | 1 2 | 0 | 1 2 1 2 1 2
    doc = compress(np.array([0, 1, 2, 1, 2, 0, 1, 2, 1, 2, 0, 1, 2, 0, 1, 2, 1, 2, 1, 2]))
    occ = Occurrence(0, 0, 1, keyword=(1, 2))  # frames do not matter here
    twice_a, twice_b = Token(occ, 1, 5, 2), Token(occ, 6, 10, 2)
    once, thrice = Token(occ, 11, 13, 1), Token(occ, 14, 20, 3)
    assert typical_reading([], [doc]) is None
    assert typical_reading([once, once, twice_a], [doc]) is None  # most are one part
    assert typical_reading([once, twice_a], [doc]) is None  # lower median of (1, 2)
    expected = ((1, 2, 1, 2), [(0, 1), (0, 6)])
    assert typical_reading([once, twice_a, twice_b, thrice], [doc]) == expected
    # Of two readings of the median's parts, the more frequent; on a tie, the earliest.
    odd = Token(occ, 0, 3, 2)  # 0 1 2
    assert typical_reading([odd, twice_a, twice_b], [doc]) == expected
    assert typical_reading([odd, twice_a], [doc]) == ((0, 1, 2), [(0, 0)])


def test_joined_tokens_cover_the_letters_and_count_the_parts():
    from keymotion.documents import compress
    from keymotion.keywords import Extraction, ExtractorConfig, WordEntry, WordList
    from keymotion.occurrences import training_tokens

    tokens = [(1, 2, 3), (1, 2, 4, 3), (5,), (1, 2, 3)]  # the first two touch
    doc = compress(np.repeat([x for t in tokens for x in t], 2))
    words = {t: WordEntry(2, 1, 0.0) for t in set(tokens)}
    extraction = Extraction(
        ExtractorConfig(), WordList(words, 1), [tokens], (0.0,), ((1, 2, 4, 3), (1, 2, 3))
    )
    groups = {(1, 2, 3): ((1, 2, 3), (1, 2, 4, 3))}
    joined = training_tokens(extraction, [doc], [], None, 5, True, groups)[(1, 2, 3)]
    assert [(t.first, t.stop, t.parts) for t in joined] == [(0, 7, 2), (8, 11, 1)]
    assert [(t.occurrence.start, t.occurrence.stop) for t in joined] == [(0, 14), (16, 22)]
    apart = training_tokens(extraction, [doc], [], None, 5, False, groups)[(1, 2, 3)]
    assert [(t.first, t.stop, t.parts) for t in apart] == [(0, 3, 1), (3, 7, 1), (8, 11, 1)]


def test_join_repeats_joins_touching_occurrences_of_one_keyword_only():
    from keymotion.occurrences import Occurrence, Token

    a, b = (1, 2), (3, 4)
    tokens = [  # (occurrence frames, its letters)
        Token(Occurrence(0, 10, 20, keyword=a), 0, 2),
        Token(Occurrence(0, 20, 31, keyword=a), 2, 4),  # touches: joined
        Token(Occurrence(0, 31, 40, keyword=b), 4, 6),  # another keyword
        Token(Occurrence(0, 40, 45, keyword=a), 6, 8),  # touches b, not a's last one: apart
        Token(Occurrence(0, 50, 60, keyword=a), 8, 10),  # a gap (the hand rested): apart
        Token(Occurrence(1, 60, 70, keyword=a), 0, 2),  # another session
        Token(Occurrence(1, 70, 71, keyword=a), 2, 4),
    ]
    assert _joined(tokens) == [
        (0, 10, 31, 0, 4),
        (0, 31, 40, 4, 6),
        (0, 40, 45, 6, 8),
        (0, 50, 60, 8, 10),
        (1, 60, 71, 0, 4),
    ]


def test_join_gap_joins_occurrences_a_brief_pause_apart():
    from keymotion.occurrences import Occurrence, Token, _join_tokens

    a, b = (1, 2), (3, 4)
    tokens = [
        Token(Occurrence(0, 10, 20, keyword=a), 0, 2),
        Token(Occurrence(0, 23, 30, keyword=a), 2, 4),  # 3 frames after: joined with gap >= 3
        Token(Occurrence(0, 31, 35, keyword=b), 4, 6),  # another keyword: does not matter
        Token(Occurrence(0, 40, 45, keyword=a), 7, 9),  # 10 frames after a's last
        Token(Occurrence(1, 41, 45, keyword=a), 0, 2),  # another session
    ]
    apart = [(0, 10, 20, 0, 2), (0, 23, 30, 2, 4), (0, 31, 35, 4, 6), (0, 40, 45, 7, 9),
             (1, 41, 45, 0, 2)]  # fmt: skip
    assert _joined(tokens) == _joined(tokens, 2) == apart
    assert _joined(tokens, 3) == [(0, 10, 30, 0, 4), *apart[2:]]
    assert _joined(tokens, 10) == [(0, 10, 45, 0, 9), apart[2], apart[4]]
    assert [t.parts for t in _join_tokens(tokens, 10)] == [3, 1, 1]


def test_split_tokens_cut_at_rests_and_cover_the_letters_under_each_piece():
    from keymotion.documents import Document
    from keymotion.occurrences import Occurrence, Token, _split_tokens

    # letters 0..4 with runs [0, 5), [5, 10), [10, 22), [22, 26), [26, 30)
    doc = Document(letters=(1, 2, 0, 3, 4), durations=np.array([5, 5, 12, 4, 4]),
                   starts=np.array([0, 5, 10, 22, 26]))  # fmt: skip
    speed = np.r_[np.full(11, 2.0), np.zeros(10), np.full(9, 2.0)]  # still at 11-20
    kw = (1, 2, 0, 3, 4)
    token = Token(Occurrence(0, 0, 30, keyword=kw), 0, 5)
    assert _split_tokens([token], [doc], [speed], 0.05, rest=11) == [token]  # a pause
    pieces = _split_tokens([token], [doc], [speed], 0.05, rest=10)
    spans = [(t.occurrence.start, t.occurrence.stop, t.first, t.stop, t.parts) for t in pieces]
    # frames 0-10 are letters 0-2 (letter 2's run starts at 10); frames 21-29 letters 2-4
    assert spans == [(0, 11, 0, 3, 1), (21, 30, 2, 5, 1)]
    assert all(t.occurrence.keyword == kw for t in pieces)


def test_stored_pieces_must_lie_in_the_letters_spans_and_cover_each():
    from keymotion.io import _pieces_fit
    from keymotion.occurrences import Occurrence

    kw = (1, 2)
    whole = [Occurrence(0, 0, 30, kw), Occurrence(0, 40, 60, kw), Occurrence(1, 0, 9, kw)]
    assert _pieces_fit([(0, 2, 10), (0, 15, 28), (0, 41, 59), (1, 1, 8)], whole, join=False)
    assert _pieces_fit([(0, 2, 10), (0, 15, 55), (1, 1, 8)], whole, join=True)
    assert not _pieces_fit([(0, 2, 10), (0, 15, 55), (1, 1, 8)], whole, join=False)
    assert not _pieces_fit([(0, 2, 10), (1, 1, 8)], whole, join=False)  # 40-60 uncovered
    assert not _pieces_fit([(0, 2, 10), (0, 8, 20), (0, 41, 59), (1, 1, 8)], whole, False)
    assert not _pieces_fit([(0, 41, 59), (0, 2, 10), (1, 1, 8)], whole, join=False)  # order
    assert not _pieces_fit([(0, 2, 10), (0, 41, 59), (1, 1, 12)], whole, join=False)  # outside


def test_the_trim_floor_is_the_rest_floor_where_most_sessions_are_noisy():
    from keymotion.occurrences import BOUT_NOISE_FACTOR, trim_floor

    rng = np.random.default_rng(1)
    rest, move = np.zeros((60, 3)), minimum_jerk([0, 0, 0], [0, 0, 200], 25)
    X = np.vstack([rest, move, move[-1] + rest])
    quiet = [movement_speed(X + rng.normal(0, 0.2, X.shape)) for _ in range(3)]
    noisy = [movement_speed(X + rng.normal(0, 5.0, X.shape)) for _ in range(3)]
    for v in quiet:  # the 5 % rule sees these rests; not those
        assert np.percentile(v, 10) < 0.05 * np.percentile(v, 99)
    for v in noisy:
        assert np.percentile(v, 10) >= 0.05 * np.percentile(v, 99)
    assert trim_floor(quiet, 0.05) == 0.0
    # most sessions are noisy: the median of every session's resting floor
    floors = [BOUT_NOISE_FACTOR * np.percentile(v, 10) for v in noisy + quiet[:1]]
    assert trim_floor(noisy + quiet[:1], 0.05) == np.median(floors) > 0
    assert trim_floor(noisy[:1] + quiet[:1], 0.05) == 0.0  # half are not most
    assert trim_floor([], 0.05) == 0.0


def test_rest_letters_are_the_states_mostly_still():
    from keymotion.documents import Document
    from keymotion.occurrences import BOUT_NOISE_FACTOR, rest_letters

    rng = np.random.default_rng(3)
    scale = np.array([0.05, 0.1, 5.0, 8.0, 0.6])  # 0, 1 slow; 2, 3 fast; 4 in between
    docs, speeds, frames, letters_of = [], [], [], []
    for _ in range(3):
        T = 240
        bounds = np.r_[1, np.sort(rng.choice(np.arange(3, T - 2), 20, replace=False)), T]
        letters = [int(rng.integers(5))]
        while len(letters) < bounds.size - 1:
            x = int(rng.integers(5))
            if x != letters[-1]:
                letters.append(x)
        per_frame = np.repeat(letters, np.diff(bounds))
        speed = np.r_[0.0, rng.gamma(2.0, 1.0, T - 1) * scale[per_frame]]
        docs.append(Document(tuple(letters), np.diff(bounds), bounds[:-1]))
        speeds.append(speed)
        floor = BOUT_NOISE_FACTOR * np.percentile(speed, 10)
        frames.append(speed[1:] < floor)
        letters_of.append(per_frame)
    still, per_frame = np.concatenate(frames), np.concatenate(letters_of)
    expected = tuple(
        j for j in range(5) if (per_frame == j).any() and still[per_frame == j].mean() > 0.5
    )
    assert rest_letters(docs, speeds) == expected
    assert {0, 1} <= set(expected) and not {2, 3} & set(expected)
    with pytest.raises(InvalidInputError, match="2 documents and 3 speeds"):
        rest_letters(docs[:2], speeds)


def test_bouts_of_one_movement_merge():
    from keymotion.occurrences import Occurrence

    v = np.array([0, 0, 0, 4, 3, 0, 5, 4, 0, 0, 0, 3, 3, 0, 0, 0], dtype=float)
    occ = {(1, 2): [Occurrence(0, 3, 5, (1, 2)), Occurrence(0, 6, 8, (1, 2))]}
    assert bout_occurrences(occ, [v], 0.1, 2) == {(1, 2): [Occurrence(0, 3, 8, (1, 2))]}


def test_an_occurrence_holds_the_frames_inside_it():
    from keymotion.occurrences import Occurrence

    o = Occurrence(2, 10, 20, keyword=(1, 2))
    assert o.holds((2, 10, 20)) and o.holds((2, 12, 15))
    for outside in ((2, 9, 15), (2, 12, 21), (1, 12, 15), None):
        assert not o.holds(outside)
