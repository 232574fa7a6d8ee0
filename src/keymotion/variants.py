"""Spellings of one key motion: keywords one edit apart grouped (``group_variants``).

A motion repeated by a person is not spelled the same way every time: a
letter is inserted, dropped or changed, and the chunker finds each spelling
as a keyword of its own. :func:`variant_groups` groups them around the most
frequent, :func:`keyword_variants` gives the learner its groups.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

from ._types import Letters
from .chunking import ChunkExtraction
from .documents import inside
from .errors import InvalidInputError
from .keywords import Extraction

__all__ = [
    "CHAINED_VARIANTS",
    "alike_at_rest",
    "keyword_variants",
    "one_edit_apart",
    "variant_groups",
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
    :data:`MIN_INSIDE` letters and lies :func:`keymotion.documents.inside` the longer one: a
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
    With ``resting`` letters (``rest_letters_``, :data:`keymotion.pipeline.MOVING_KEYWORDS`), the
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
