"""The rest chosen from the data (keymotion.rests): the cut's, the bouts', the still gap."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from keymotion.errors import InvalidInputError
from keymotion.occurrences import bout_occurrences


def _strokes_and_rests(first_strokes=(8, 12, 16, 10, 14), pause=6, rests=(15, 20, 25, 18)):
    """A session of two-stroke movements of 40 frames, whose first strokes vary in length.

    Each movement: a first stroke, a still pause of ``pause`` frames, a second
    stroke that makes up the 40; movements are ``rests`` apart (and 30 still
    frames at each end). The keyword reads each movement's first stroke.
    """
    from keymotion.occurrences import Occurrence

    speed, occ, t = [np.zeros(30)], [], 30
    for i, s1 in enumerate(first_strokes):
        s2 = 40 - s1 - pause
        speed += [np.full(s1, 5.0), np.zeros(pause), np.full(s2, 5.0)]
        occ.append(Occurrence(0, t, t + s1, (1, 2)))
        t += 40
        gap = rests[i] if i < len(rests) else 30
        speed.append(np.zeros(gap))
        t += gap
    return np.concatenate(speed), {(1, 2): occ}


def _reference_gap(durations):
    """Otsu's threshold on log durations by brute force: every split, its between-class variance."""
    x = np.log(np.asarray(durations, float))
    best, gap = -1.0, 0
    for t in sorted(set(durations))[1:]:
        low, high = x[np.asarray(durations) < t], x[np.asarray(durations) >= t]
        between = low.size * high.size * (low.mean() - high.mean()) ** 2
        if between > best + 1e-12:
            best, gap = between, t
    return gap


def test_duration_spread_is_the_mean_sd_of_log_lengths_over_repeated_keywords():
    from keymotion.occurrences import Occurrence
    from keymotion.rests import duration_spread

    occ = {
        (1, 2): [Occurrence(0, 0, 10, (1, 2)), Occurrence(0, 20, 40, (1, 2))],
        (3, 4): [Occurrence(0, 0, 5, (3, 4))] * 3,  # alike: spread 0
        (5, 6): [Occurrence(0, 0, 7, (5, 6))],  # once: left out
    }
    assert duration_spread(occ) == pytest.approx(np.mean([np.log(2) / 2, 0.0]))
    assert np.isnan(duration_spread({(5, 6): occ[(5, 6)]}))


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.one_of(st.floats(0, 1), st.just(float("nan"))), min_size=1, max_size=8),
    st.floats(0, 0.5),
)
def test_shortest_within_is_the_first_candidate_no_worse_than_the_best_plus_tolerance(
    values, tolerance
):
    from keymotion.rests import _shortest_within

    curve = np.column_stack([np.arange(len(values)) * 3 + 5, values])
    finite = [v for v in values if v == v]
    if not finite:
        with pytest.raises(ValueError):
            _shortest_within(curve, tolerance)
        return
    brute = next(5 + 3 * i for i, v in enumerate(values) if v == v and v <= min(finite) + tolerance)
    assert _shortest_within(curve, tolerance) == brute
    assert _shortest_within(curve, 0.0) == 5 + 3 * values.index(min(finite))  # the first best


def test_spread_standard_error_is_the_sample_sds_averaged():
    from keymotion.rests import _log_spread_se

    lists = [[10, 20], [5, 5, 5], [8, 12, 9, 30], [7]]
    sds = [np.std(np.log(x)) for x in lists[:3]]
    spread, se = _log_spread_se(lists)
    assert spread == pytest.approx(np.mean(sds))
    assert se == pytest.approx(np.sqrt(sds[0] ** 2 / 2 + 0 + sds[2] ** 2 / 6) / 3)
    assert all(np.isnan(_log_spread_se([[7], []])))
    # the large-sample formula against the sd's own spread over normal samples
    rng = np.random.default_rng(0)
    sd_hat = [np.std(rng.normal(3.0, 0.2, 40)) for _ in range(4000)]
    _, one = _log_spread_se([np.exp(rng.normal(3.0, 0.2, 40))])
    assert one == pytest.approx(np.std(sd_hat), rel=0.15)


def test_the_bouts_rest_is_the_one_of_whole_movements():
    from keymotion.rests import choose_bout_rest

    v, occ = _strokes_and_rests()
    rest, curve = choose_bout_rest(occ, [v], 0.1, 2)
    # below the pause (6 frames) the bouts are the strokes, 8-16 frames; from 7 frames
    # to the shortest rest (15) they are the whole 40-frame movements
    assert rest == 7
    row = {int(n): (s, c) for n, s, c in curve}
    assert row[7] == (0.0, 5) and row[2][0] > 0.1
    # from 16 frames two movements 15 apart are one bout: fewer, and unlike in length
    assert row[16][1] == 4 and row[16][0] > 0.1
    # past the longest rest (25) no still bounds a bout and they fall back to the
    # strokes, more numerous again: the search stops there
    assert curve[-1, 0] <= 26 and all(np.diff(curve[:, 2]) <= 0)
    # the shortest candidate is the cut's rest
    rest, curve = choose_bout_rest(occ, [v], 0.1, 10)
    assert rest == 10 and curve[0, 0] == 10
    with pytest.raises(InvalidInputError, match="shortest must be an integer number of frames"):
        choose_bout_rest(occ, [v], 0.1, 0)


def test_the_bouts_rest_curve_is_what_bout_occurrences_gives():
    from keymotion.occurrences import Occurrence
    from keymotion.rests import _log_spread, choose_bout_rest

    rng = np.random.default_rng(3)
    speeds = [np.where(rng.random(400) < 0.45, 0.0, rng.uniform(1, 4, 400)) for _ in range(2)]
    for v in speeds:  # long stills of random lengths
        for a in rng.integers(0, 380, 12):
            v[a : a + rng.integers(2, 20)] = 0.0
    occ = {
        kw: [
            Occurrence(int(d), int(a), int(a + rng.integers(3, 15)), kw)
            for d, a in zip(rng.integers(0, 2, 9), rng.integers(0, 380, 9), strict=True)
        ]
        for kw in ((1, 2), (3, 4, 5))
    }
    rest, curve = choose_bout_rest(occ, speeds, 0.2, 3)
    assert len(curve) > 3
    for n, spread, count in curve:
        bouts = bout_occurrences(occ, speeds, 0.2, int(n))
        assert count == sum(len(b) for b in bouts.values())
        assert spread == pytest.approx(_log_spread([o.n_frames for o in b] for b in bouts.values()))
    assert rest == int(curve[np.nanargmin(curve[:, 1]), 0])


@settings(max_examples=100, deadline=None)
@given(st.lists(st.integers(1, 60), min_size=1, max_size=25), st.integers(1, 3))
def test_still_gap_is_otsus_threshold_on_the_log_durations_of_the_stills(durations, n_sessions):
    from keymotion.rests import still_gap

    # each session: moving at speed 1, with still runs (speed 0) of the given durations
    speeds, each = [], [durations[i::n_sessions] for i in range(n_sessions)]
    for part in each:
        v = [1.0] * 3
        for n in part:
            v += [0.0] * n + [1.0] * 3
        speeds.append(np.array(v))
    found = [n for part in each for n in part]
    assert still_gap(speeds, 0.05) == (_reference_gap(found) if len(set(found)) > 1 else 0)
    # a still at an end of a session is not between two movements: not counted
    assert still_gap([np.r_[0.0, 0.0, s] for s in speeds], 0.05) == still_gap(speeds, 0.05)
    # with a shortest run, over the runs at least that long only
    long = [n for n in found if n >= 5]
    assert still_gap(speeds, 0.05, shortest=5) == (
        _reference_gap(long) if len(set(long)) > 1 else 0
    )


def test_still_gap_wants_a_whole_number_of_frames():
    from keymotion.rests import still_gap

    for bad in (0, 2.5, True):
        with pytest.raises(InvalidInputError, match="shortest must be an integer"):
            still_gap([np.ones(10)], 0.05, shortest=bad)
