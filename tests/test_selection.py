"""Choosing the number of states on planted data."""

from __future__ import annotations

import numpy as np
import pytest

from keymotion.datasets import make_switching_ar
from keymotion.errors import InvalidInputError
from keymotion.selection import n_parameters, select_n_states


@pytest.fixture(scope="module")
def planted():
    return make_switching_ar(n_sessions=4, n_frames=300, n_regimes=3, random_state=5).sessions


def test_both_criteria_find_the_planted_number_of_regimes(planted):
    sel = select_n_states(planted, candidates=[1, 2, 3, 4, 5], n_iter=30, n_init=3, criterion="bic")
    assert sel.best == 3
    assert sel.candidates[int(np.argmax(sel.heldout))] == 3
    assert "| 3 **<-** |" in sel.table()
    assert not sel.at_largest
    # Too few candidates: the pick is the largest tried, which the caller is told.
    short = select_n_states(planted, candidates=[1, 2], n_iter=30, n_init=3, criterion="bic")
    assert short.best == 2 and short.at_largest


def test_n_parameters_counts_what_is_learned(planted):
    from keymotion import SARM

    m = SARM(n_states=2, n_iter=1, random_state=0).fit(planted)
    assert n_parameters(m) == 2 * (3 * 4 + 6)
    m = SARM(n_states=2, n_iter=1, random_state=0, fit_transitions=True, fit_pi=True).fit(planted)
    assert n_parameters(m) == 2 * (3 * 4 + 6) + 2 + 1


def test_selection_errors(planted):
    with pytest.raises(InvalidInputError, match="candidates"):
        select_n_states(planted, candidates=[0])
    with pytest.raises(InvalidInputError, match="at least 2 sessions"):
        select_n_states(planted[:1], candidates=[2])
    with pytest.raises(InvalidInputError, match="n_folds"):
        select_n_states(planted, candidates=[2], n_folds=9)
