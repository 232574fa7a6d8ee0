"""Spellings of one key motion (keymotion.variants): one edit apart, grouped."""

from __future__ import annotations

import pytest

from keymotion.errors import InvalidInputError


def levenshtein(a, b):
    """Edit distance by the textbook recursion over every prefix pair (a reference)."""
    if not a or not b:
        return len(a) + len(b)
    return min(
        levenshtein(a[1:], b) + 1,
        levenshtein(a, b[1:]) + 1,
        levenshtein(a[1:], b[1:]) + (a[0] != b[0]),
    )


def test_one_edit_apart_is_levenshtein_distance_one():
    import itertools

    from keymotion.variants import one_edit_apart

    words = [w for n in range(5) for w in itertools.product(range(3), repeat=n)]
    for a in words:
        for b in words:
            assert one_edit_apart(a, b) == (levenshtein(a, b) == 1), (a, b)


def test_variant_groups_link_spellings_to_the_most_frequent_one():
    from unittest import mock

    from keymotion import variants
    from keymotion.variants import variant_groups

    a, b, c = (1, 2, 3), (1, 2, 4, 3), (1, 5, 4, 3)  # a-b and b-c one edit; a-c two
    d, e = (7, 8, 0), (7, 9, 0)
    groups = variant_groups([a, b, c, d, e, (6, 6, 6)], [5, 9, 1, 4, 4, 2])
    assert groups == {b: (b, a, c), d: (d, e), (6, 6, 6): ((6, 6, 6),)}  # tie: the earlier
    # c is one edit from b only: with a the most frequent spelling it is not a's
    groups = variant_groups([a, b, c], [9, 5, 1])
    assert groups == {a: (a, b), c: (c,)}
    with mock.patch.object(variants, "CHAINED_VARIANTS", True):  # the method before: chains
        assert variant_groups([a, b, c], [9, 5, 1]) == {a: (a, b, c)}
    # Two-letter keywords stay alone, even one edit from a longer one or each other.
    pairs = [(4, 5), (4, 1, 5), (4, 6)]
    assert variant_groups(pairs, [3, 2, 1]) == {k: (k,) for k in pairs}
    assert variant_groups([], []) == {}
    with pytest.raises(InvalidInputError, match="2 counts for 1 keywords"):
        variant_groups([a], [1, 2])


def test_variant_groups_join_a_keyword_of_four_letters_or_more_to_one_holding_it():
    from keymotion.variants import MIN_INSIDE, variant_groups

    assert MIN_INSIDE == 4
    whole, part = (5, 7, 8, 6, 7, 0), (7, 8, 6, 7)  # two letters short at each end
    groups = variant_groups([whole, part], [20, 26])
    assert groups == {part: (part, whole)}  # the more frequent spelling stands for both
    # a three-letter keyword inside longer ones stays alone: a shared stroke, not a motion
    stroke, up, square = (2, 3, 4), (0, 2, 3, 4, 1, 0), (9, 2, 3, 4, 8, 9)
    assert variant_groups([up, square, stroke], [9, 8, 30]) == {
        k: (k,) for k in (up, square, stroke)
    }
    # but a four-letter one links every keyword that holds it
    shared = (2, 3, 4, 1)
    groups = variant_groups([(0, 2, 3, 4, 1, 0), (2, 3, 4, 1, 8, 9), shared], [9, 8, 30])
    assert groups == {shared: (shared, (0, 2, 3, 4, 1, 0), (2, 3, 4, 1, 8, 9))}


def test_alike_at_rest_joins_groups_that_differ_only_in_rest_letters():
    from keymotion.variants import alike_at_rest

    groups = {
        (5, 0, 5, 0): ((5, 0, 5, 0), (5, 0, 5)),
        (2, 4): ((2, 4),),
        (5, 1, 5, 1): ((5, 1, 5, 1),),
        (0, 1): ((0, 1),),
        (1, 0): ((1, 0),),
        (5, 1, 5): ((5, 1, 5),),
        (6, 1, 5, 1): ((6, 1, 5, 1),),
    }
    counts = {(5, 0, 5, 0): 4, (5, 0, 5): 3, (2, 4): 9, (5, 1, 5, 1): 6, (0, 1): 20, (1, 0): 20,
              (5, 1, 5): 2, (6, 1, 5, 1): 5}  # fmt: skip
    out = alike_at_rest(groups, counts, frozenset({0, 1}))
    # 4 + 3 occurrences against 6: the first group heads, its spellings first
    assert out[(5, 0, 5, 0)] == ((5, 0, 5, 0), (5, 0, 5), (5, 1, 5, 1))
    assert (5, 1, 5, 1) not in out
    assert out[(0, 1)] == ((0, 1),) and out[(1, 0)] == ((1, 0),)  # rest alone stays alone
    assert out[(5, 1, 5)] == ((5, 1, 5),) and out[(6, 1, 5, 1)] == ((6, 1, 5, 1),)
    spellings = sorted(k for v in out.values() for k in v)
    assert spellings == sorted(k for v in groups.values() for k in v)  # every spelling once
    assert list(out) == [k for k in groups if k in out]
    assert alike_at_rest(groups, counts, frozenset()) == groups
    counts[(5, 1, 5, 1)] = 8  # now the second group has more occurrences and heads
    assert alike_at_rest(groups, counts, frozenset({0, 1}))[(5, 1, 5, 1)] == (
        (5, 1, 5, 1), (5, 0, 5, 0), (5, 0, 5),
    )  # fmt: skip
