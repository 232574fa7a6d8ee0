"""MDL chunking: a key-motion extractor without hand-set thresholds (issue 6, item 3).

Umemura's extractor (:mod:`keymotion.keywords`) needs four metaparameters
(``UB, MA, F_max, score_min``) with no theoretical basis. This module finds a
lexicon by *minimum description length* instead: the lexicon ``W`` and the
segmentation of the documents into words of ``W`` are the ones that make the
two-part code

.. math::

    L(W) + L(\\text{documents} \\mid W)

shortest. Nothing is thresholded; a word is in the lexicon because it pays for
itself in bits. The code includes a noisy channel, so a repetition with one
letter inserted, dropped or substituted is coded as an edited token of its word
rather than paying for a lexicon entry of its own.

The code
--------
``K`` letters, ``V = K + V_m`` lexicon words (all single letters plus ``V_m``
multi-letter words), ``c_w`` tokens of word ``w`` in the segmentation,
``N = sum_w c_w`` tokens. All logarithms are base 2 (bits).

``L(W)``, the lexicon
    ``L*(V_m + 1)`` for the number of multi-letter words, then each word as
    its length (``L*(n - 1)``, ``n >= 2``) and its letters (``n log2 K``),
    minus ``log2 V_m!`` because the words form a set (their order carries no
    information). ``L*`` is Rissanen's universal code for integers
    ``n >= 1``: ``log2 c0 + log2 n + log2 log2 n + ...`` (positive terms,
    ``c0 = 2.865064``). Single letters are the alphabet, known to both sides.
``L(documents | W)``, the corpus
    The token sequence under the Krichevsky–Trofimov (Dirichlet-1/2
    multinomial) code over the ``V`` words, a proper universal code that needs
    no separate parameter cost:
    ``log2 G(N + V/2) - log2 G(V/2) - sum_w [log2 G(c_w + 1/2) - log2 G(1/2)]``
    with ``G`` the gamma function. Document lengths in letters are the same
    for every lexicon and are left out (the decoder reads tokens until a
    document's letters are complete).
``L(edits)``, the channel
    Each of the ``N_m`` tokens of a multi-letter word carries a flag, edited
    or clean, sent with the KT code of a binary sequence (``E`` edited):
    ``log2 G(N_m + 1) + 2 log2 G(1/2) - log2 G(E + 1/2) - log2 G(N_m - E + 1/2)``.
    Each edited token then sends its kind (drop, substitution, insertion;
    KT code over the three kinds) and where it falls in its ``n``-letter
    word with the new letter: ``log2 n`` for a drop, ``log2 n + log2 (K - 1)``
    for a substitution, ``log2 (n - 1) + log2 K`` for an insertion (between two
    letters of the word: a letter added at either end is a neighbouring token,
    not an edit). Without
    edited tokens this part is ``log2 [G(N_m + 1) sqrt(pi) / G(N_m + 1/2)]``,
    about ``(1/2) log2 (pi N_m)``. An edited token must span at least 2 letters.

``DL = L(W) + L(documents | W) + L(edits)``.

The search
----------
Start from single letters (``W`` = alphabet, the segmentation = the letters).
Then repeat, accepting a step only if the total description length ``DL``
strictly drops (so :attr:`ChunkExtraction.history` decreases strictly).
Ties between equally good steps are broken by the letters' codes, which number
the letters by use (most frequent first, ties by first appearance), so renaming
the letters renames the result and changes nothing else:

1. **Merge** (BPE-like). Count adjacent token pairs ``(a, b)`` in the current
   segmentation (non-overlapping for ``a == b``) and compute, exactly, the
   change of ``DL`` if every such pair became one token of a new word ``ab``.
   Take the *locally best* merges: those with a negative change that is the
   best among all pairs sharing a word with them (the best merge overall is
   always among them; disjoint merges barely interact, so this does in one
   pass what one-merge-at-a-time greedy would do in several). If applying them
   together does not lower ``DL``, only the best one is applied.
2. **Re-segment** (hard EM). Viterbi over the letters with segment costs
   ``-log2 p(w)``, ``p(w) = (c_w + 1/2) / (N + V/2)`` (the KT predictive
   probability), then recount; repeated while ``DL`` drops. Words left with
   no token are dropped.
3. **Prune**, when no merge helps. For every multi-letter word compute its
   *gain*: how many bits ``DL`` would grow without it (below). Words with
   gain ``<= 0`` are removed (all at once, else the worst alone) if that lowers
   ``DL`` after re-segmenting; then merging resumes.
3b. **Shift** (``shift=True``), when neither merging nor pruning helps. A
   word ``w`` whose tokens are mostly followed by the word ``s`` repeats in the
   cycle ``w s`` (a motion performed again and again with a rest between).
   Merging finds *a* window of that cycle, but which one depends on the order
   of the merges: the triangle ``5 0 6 4 5 0 2 1 8 3 5`` (rest letter ``5``,
   also at a corner pause) can end up as the word ``0 2 1 8 3 5 0 6 4``, the
   end of one triangle and the start of the next, which tiles a run of
   triangles as well but cannot read a triangle on its own. Every other
   window of the cycle, as long as ``w`` or as the whole cycle (at most
   ``max_length``), is tried in place of ``w``, most frequent words first;
   the first that lowers ``DL`` after re-segmenting is kept, and merging
   resumes. Without edited tokens
   (``tolerant=False``) the final ``DL`` is then never longer than without
   shifting: the search is the same up to the first shift, which lowers it.

The first phase stops when no merge, removal or shift lowers ``DL``; no token
is edited in it. The second phase (with ``tolerant=True``, the default) lets
tokens be edited readings of the multi-letter words:

4. **Edited re-segmentation** (hard EM). Viterbi over the letters where a
   multi-letter word ``g`` may also be read with one edit, at cost
   ``-log2 p(g) - log2 epsilon - log2 p(kind) + (position and letter bits)``,
   a clean reading at ``-log2 p(g) - log2 (1 - epsilon)``, with ``epsilon``
   and ``p(kind)`` the KT estimates from the previous segmentation
   (``epsilon`` starts at ``1/2``).
5. **Absorb variants**. A multi-letter word one edit away from a word with
   more tokens is a candidate variant. Remove all candidates at once, else
   each alone (fewest tokens first), re-segmenting as in 4 with ``epsilon``
   raised to count the variant's tokens as edits.

Both accept a step only if ``DL`` strictly drops, so ``history`` keeps
decreasing; the phase stops when neither lowers ``DL`` and ``epsilon`` has
settled. Clean data leave no edited token and ``epsilon = 1/(2 (N_m + 1))``.

Gain of a word
--------------
``gain(w) = DL(W - {w}) - DL(W)`` in bits, computed at the end of the first
phase (no edited tokens), where the corpus without ``w``
re-segments every occurrence of ``w`` together with its neighbouring tokens
(Viterbi over that stretch of letters with the current costs, ``w`` banned)
and leaves every other token alone. This is a valid code without ``w``, so it
bounds the best such code from above; the gain is computed exactly for it.

Keywords
--------
A lexicon word ``g`` is a keyword iff

1. ``len(g) >= 2`` (a key motion is a sequence of states),
2. ``gain(g) > 0``: the word pays for itself (it is a real unit of the
   documents, not a chance juxtaposition),
3. at least one of its training tokens is clean (its motion is learned from
   the exact repetitions, SPEC M1), and
4. with ``criterion="topical"`` (the default), ``topicality(g) > 0``: its
   tokens are concentrated in some documents. Key motions are what a person
   repeats in *some* sessions; a unit spread evenly over all sessions (the
   rest posture, a state flicker) is part of the background, the role
   Umemura's ``F_max`` plays.

``topicality(g)`` is again a difference of code lengths, for the token counts
``k_d`` of ``g`` per document given their total ``n``: under H0 the tokens
fall into documents in proportion to their numbers of tokens ``m_d``
(multinomial, no parameters); under H1 there is a set ``S`` of ``s``
documents with their own rate, sent as ``log2(D + 1) + log2 C(D, s)`` bits,
and the number ``n_S`` of tokens inside ``S``, sent uniformly in
``log2(n + 1)`` bits. Given ``n_S`` both hypotheses spread the tokens within
``S`` and within the rest alike, so the difference reduces to

.. math::

    \\text{topicality} = \\max_S \\left[-\\log_2 \\mathrm{Binom}(n_S; n, M_S / M)
    - \\log_2 (n + 1) - \\log_2 (D + 1) - \\log_2 \\binom{D}{s}\\right]

with ``M_S`` the tokens of ``S`` and ``M`` of all ``D`` non-empty documents;
``S`` is searched over the ``s`` documents with the highest rate
``k_d / m_d``. ``topicality > 0`` means the topic model codes the counts in
fewer bits than the length-proportional one, after paying for naming ``S``:
no significance level to set. With one document it is 0 (no topics to find).
``criterion="gain"`` drops this condition (all multi-letter words of the
lexicon are keywords), e.g. for documents without topics.

Phrases (``phrases=True``)
--------------------------
Letters make words, and words make motions: on real data the lexicon's
words are often strokes that several motions share (an up-down and a square
both begin with the same rise), and a motion is then a phrase of words that
no single word covers. With ``phrases=True`` the search runs a second time,
over the word tokens of the first (each token replaced by the word it is
read as, so an edited reading is its word), with the same settings but no
``max_length`` (that caps the first level's words): its multi-token words are
*phrases*. The final segmentation
(:attr:`ChunkExtraction.segmentations`) joins the tokens of every phrase
token into one, and the keywords are chosen from the top of this hierarchy,
so no stretch of letters counts for two keywords:

1. a phrase is a keyword iff it is a keyword of the second search (its
   criterion, over word tokens), is not a shorter unit repeated (``u u``: a
   run of repetitions is not a new motion), and occurs at least once exactly;
2. a first-level keyword stays a keyword iff at most half of its tokens lie
   inside phrase tokens (it is mostly a unit of its own) and one of the others
   is clean.

A phrase's entry in :attr:`ChunkExtraction.wordlist` has its document
frequencies and, as ``score``, the sum of its words' scores;
:attr:`ChunkExtraction.phrase_level` is the second search's result (over
word symbols, :attr:`ChunkExtraction.phrase_words`). Recognition reads
words (with edits), then phrases of the word symbols (with edits), and
reports phrase keywords and the keyword words outside them.

Noise inside repetitions
------------------------
With the second phase a corrupted repetition is an edited token of its word
(:attr:`ChunkExtraction.readings`, :meth:`ChunkExtraction.occurrence_spans`),
and a variant that the first phase had made a word of its own is absorbed
when that shortens the code. Recognition (:meth:`ChunkExtraction.recognize`)
uses the same channel with the trained ``epsilon``
(:attr:`ChunkExtraction.edit_rate`) and edit kinds: an edited reading is
chosen when it is the cheapest, so clean training data (tiny ``epsilon``)
all but switch edits off. :meth:`ChunkExtraction.segment` never edits.

Examples
--------
>>> rng = np.random.default_rng(0)
>>> words = [(0, 1, 2), (3, 4, 5), (6, 7, 8), (9, 0, 4)]
>>> docs = [[a for i in rng.integers(0, 4, 60) for a in words[i]] for _ in range(20)]
>>> result = extract_keywords_mdl(docs, criterion="gain")
>>> sorted(result.keywords)
[(0, 1, 2), (3, 4, 5), (6, 7, 8), (9, 0, 4)]
>>> result.segment([0, 1, 2, 9, 0, 4])
[(0, 1, 2), (9, 0, 4)]
>>> result.recognize([0, 1, 2, 9, 4])  # (9, 0, 4) with its 0 dropped
[(0, 1, 2), (9, 0, 4)]
>>> result.recognize([0, 1, 2, 9, 4], tolerant=False)
[(0, 1, 2)]
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Literal

import numpy as np
import numpy.typing as npt
from scipy.special import gammaln

from ._chunking_kernels import (
    _LN2,
    _apply_merges,
    _count_pairs,
    _doc_freqs,
    _gains,
    _lstar,
    _segment_all,
    _segment_tolerant,
)
from ._types import FloatArray, IntArray, Letters
from .documents import Document, _as_int_array, as_letters
from .errors import ConvergenceWarning, InvalidInputError, InvalidTypeError
from .keywords import WordEntry, WordList

__all__ = [
    "ChunkExtraction",
    "ChunkerConfig",
    "extract_keywords_mdl",
    "lstar",
]

DocumentLike = Document | Sequence[int]
Criterion = Literal["topical", "gain"]

TIE_TOL = 1e-9
"""Segmentation costs closer than this (bits) tie; as SPEC K7."""

UNKNOWN_COST = 10000.0
"""Cost in bits of a letter never seen in training (Umemura's ``-10000``, SPEC K6)."""

_DL_TOL = 1e-7  # a step must lower DL by more than this many bits
_MAX_STEPS = 100_000
_MAX_EM_PASSES = 50
_MAX_EDIT_PASSES = 20
_MAX_ABSORB_TRIALS = 20


# --------------------------------------------------------------------------- config


def _is_int(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_)


@dataclass(frozen=True)
class ChunkerConfig:
    """Settings of the MDL chunker (:func:`extract_keywords_mdl`).

    None of them is a threshold on a score: the lexicon is whatever minimises
    the description length.

    Parameters
    ----------
    min_count : int, default 2
        A merge ``(a, b)`` is considered only if the pair occurs at least this
        often in the current segmentation. It only prunes the search: a pair
        seen once can hardly pay for a lexicon entry (``>= 10`` bits for two
        letters over 10), and the DL test still decides. ``>= 1``.
    max_length : int or None, default None
        Longest word, in letters (``>= 2``), or ``None`` for no cap.
    criterion : {"topical", "gain"}, default "topical"
        Which lexicon words are keywords: ``"gain"`` keeps every multi-letter
        word with a positive description-length gain; ``"topical"`` also
        requires a positive topicality (see the module docstring).
    tolerant : bool, default True
        Whether :meth:`ChunkExtraction.recognize` reads a keyword with one
        letter inserted, dropped or substituted as the keyword (noisy-channel
        code, module docstring). ``segment`` never does.
    phrases : bool, default False
        Run the same search once more over the word tokens, so that a motion
        made of several words (an exercise repetition of four strokes) is one
        keyword: the second articulation (module docstring, "Phrases").
    shift : bool, default False
        Also try moving each word along the cycle it repeats in (module
        docstring, step 3b), so that a motion repeated with rests between is
        the window that reads it on its own, not one that straddles a rest.

    Raises
    ------
    InvalidInputError
        If a value is out of range or ``criterion`` is not one of the choices.
    InvalidTypeError
        If a value has the wrong type.
    """

    min_count: int = 2
    max_length: int | None = None
    criterion: Criterion = "topical"
    tolerant: bool = True
    phrases: bool = False
    shift: bool = False

    def __post_init__(self) -> None:
        if not _is_int(self.min_count):
            raise InvalidTypeError(
                f"ChunkerConfig.min_count must be an integer >= 1, got {self.min_count!r} "
                f"({type(self.min_count).__name__})."
            )
        if self.min_count < 1:
            raise InvalidInputError(
                f"ChunkerConfig.min_count must be >= 1, got {self.min_count!r}; the default "
                "2 considers every pair that occurs at least twice."
            )
        object.__setattr__(self, "min_count", int(self.min_count))
        if self.max_length is not None:
            if not _is_int(self.max_length):
                raise InvalidTypeError(
                    f"ChunkerConfig.max_length must be None or an integer >= 2, got "
                    f"{self.max_length!r} ({type(self.max_length).__name__})."
                )
            if self.max_length < 2:
                raise InvalidInputError(
                    f"ChunkerConfig.max_length must be None or >= 2, got {self.max_length!r}; "
                    "words of one letter are the alphabet. Use None for no cap."
                )
            object.__setattr__(self, "max_length", int(self.max_length))
        if self.criterion not in ("topical", "gain"):
            raise InvalidInputError(
                f"ChunkerConfig.criterion must be 'topical' or 'gain', got {self.criterion!r}."
            )
        if not isinstance(self.tolerant, bool | np.bool_):
            raise InvalidTypeError(
                f"ChunkerConfig.tolerant must be True or False, got {self.tolerant!r}."
            )
        object.__setattr__(self, "tolerant", bool(self.tolerant))
        if not isinstance(self.phrases, bool | np.bool_):
            raise InvalidTypeError(
                f"ChunkerConfig.phrases must be True or False, got {self.phrases!r}."
            )
        object.__setattr__(self, "phrases", bool(self.phrases))
        if not isinstance(self.shift, bool | np.bool_):
            raise InvalidTypeError(
                f"ChunkerConfig.shift must be True or False, got {self.shift!r}."
            )
        object.__setattr__(self, "shift", bool(self.shift))


# --------------------------------------------------------------------------- code lengths


def lstar(n: int) -> float:
    """Rissanen's universal code length ``L*(n)`` in bits for an integer ``n >= 1``.

    ``L*(n) = log2 c0 + log2 n + log2 log2 n + ...`` over the positive terms,
    ``c0 = 2.865064`` so that ``sum_n 2^-L*(n) = 1``.

    Examples
    --------
    >>> round(lstar(1), 4), round(lstar(2), 4), round(lstar(16), 4)
    (1.5186, 2.5186, 8.5186)
    """
    if not _is_int(n) or n < 1:
        raise InvalidInputError(f"lstar needs an integer n >= 1, got {n!r}.")
    return float(_lstar(int(n)))


def _word_cost(length: int, log2k: float) -> float:
    """Bits to write one multi-letter lexicon word: its length, then its letters."""
    return float(_lstar(length - 1)) + length * log2k


def _lexicon_bits(n_multi: int, cost_sum: float) -> float:
    return float(_lstar(n_multi + 1)) + cost_sum - float(gammaln(n_multi + 1.0)) / _LN2


def _flag_bits(n_multi_tokens: float, n_edited: float) -> float:
    """KT code (bits) of the edited / clean flags of the multi-letter tokens."""
    m, e = float(n_multi_tokens), float(n_edited)
    if m <= 0:
        return 0.0
    return (
        float(gammaln(m + 1.0) + 2.0 * gammaln(0.5) - gammaln(e + 0.5) - gammaln(m - e + 0.5))
        / _LN2
    )


def _edit_bits(n: IntArray, kind: IntArray, k: int) -> FloatArray:
    """Bits for where an edit of ``kind`` (0 drop, 1 substitution, 2 insertion) falls in an
    ``n``-letter word, and the new letter: ``log2 n``, ``log2 n (K - 1)``, ``log2 (n - 1) K``
    (a letter is inserted between two letters of the word).
    """
    n = np.asarray(n, dtype=np.float64)
    kind = np.asarray(kind)
    sub = np.log2(n) + math.log2(max(k - 1, 1))
    ins = np.log2(np.maximum(n - 1.0, 1.0)) + math.log2(max(k, 1))
    return np.asarray(np.where(kind == 0, np.log2(n), np.where(kind == 1, sub, ins)))


def _kt_bits(counts: FloatArray) -> float:
    """KT (Dirichlet-1/2) code length in bits of a sequence with these symbol counts."""
    c = np.asarray(counts, dtype=np.float64)
    v = c.size
    return (
        float(
            gammaln(c.sum() + v / 2.0) - gammaln(v / 2.0) - np.sum(gammaln(c + 0.5) - gammaln(0.5))
        )
        / _LN2
    )


def _corpus_bits(counts: FloatArray, n_tokens: float) -> float:
    v = counts.size
    if v == 0:
        return 0.0
    s = float(np.sum(gammaln(counts + 0.5))) - v * float(gammaln(0.5))
    return (float(gammaln(n_tokens + v / 2.0)) - float(gammaln(v / 2.0)) - s) / _LN2


# --------------------------------------------------------------------------- trie


@dataclass(frozen=True)
class _Trie:
    """Lexicon words (dense letter codes) as a trie of sorted key arrays.

    Level ``n`` holds one node per distinct length-``n`` prefix; a node's key
    is ``parent * K + code`` with ``parent`` its index in level ``n - 1``, and
    level ``n``'s sorted keys are ``keys[offsets[n-1]:offsets[n]]``. ``wid`` is
    the word id ending at each node, -1 for a bare prefix.
    """

    keys: IntArray
    wid: IntArray
    offsets: IntArray

    @classmethod
    def build(cls, words: Sequence[Letters], ids: Iterable[int], k: int) -> _Trie:
        child: dict[tuple[int, int], int] = {}
        parent, last, level, wid = [0], [0], [0], [-1]
        for w_id in ids:
            node = 0
            for n, c in enumerate(words[w_id], 1):
                nxt = child.get((node, c))
                if nxt is None:
                    nxt = len(parent)
                    child[(node, c)] = nxt
                    parent.append(node)
                    last.append(c)
                    level.append(n)
                    wid.append(-1)
                node = nxt
            wid[node] = w_id
        parent_a = np.array(parent, np.int64)
        last_a = np.array(last, np.int64)
        level_a = np.array(level, np.int64)
        wid_a = np.array(wid, np.int64)
        local = np.zeros(parent_a.size, np.int64)
        keys: list[IntArray] = []
        wids: list[IntArray] = []
        for n in range(1, int(level_a.max()) + 1):
            nodes = np.flatnonzero(level_a == n)
            key = local[parent_a[nodes]] * k + last_a[nodes]
            order = np.argsort(key, kind="stable")
            local[nodes[order]] = np.arange(nodes.size)
            keys.append(key[order])
            wids.append(wid_a[nodes[order]])
        offsets = np.zeros(len(keys) + 1, np.int64)
        np.cumsum([x.size for x in keys], out=offsets[1:])
        empty = np.zeros(0, np.int64)
        return cls(
            np.concatenate(keys) if keys else empty,
            np.concatenate(wids) if wids else empty,
            offsets,
        )


# --------------------------------------------------------------------------- the search


@dataclass
class _Corpus:
    letters: list[Letters]
    alphabet: IntArray  # (K,) distinct letters, the letter of each dense code
    codes: IntArray  # (T,) dense codes, documents back to back
    starts: IntArray  # (DN,)
    stops: IntArray  # (DN,)


def _document_letters(document: object, name: str) -> Letters:
    """:func:`as_letters`, but a sequence with a bad letter names the letter."""
    if isinstance(document, Sequence | np.ndarray) and not isinstance(document, str | bytes):
        return tuple(_as_int_array(list(document), name).tolist())
    return as_letters(document, name)  # type: ignore[arg-type]


def _prepare(documents: object) -> _Corpus:
    if isinstance(documents, Document | str | bytes) or not isinstance(documents, Iterable):
        raise InvalidTypeError(
            f"documents must be a sequence of documents (Document objects or sequences of "
            f"integer letters), got {type(documents).__name__}. Wrap a single document in a "
            "list: [doc]."
        )
    letters = [_document_letters(d, f"documents[{i}]") for i, d in enumerate(documents)]
    if not letters:
        raise InvalidInputError(
            "documents is empty; the MDL chunker needs at least one document (DN >= 1)."
        )
    lengths = np.fromiter((len(d) for d in letters), dtype=np.int64, count=len(letters))
    flat = np.fromiter((a for d in letters for a in d), dtype=np.int64, count=int(lengths.sum()))
    if flat.size and flat.min() < 0:
        i = next(i for i, d in enumerate(letters) if d and min(d) < 0)
        raise InvalidInputError(
            f"documents[{i}] has the negative letter {min(letters[i])}; letters are "
            "hidden-state indices and must be >= 0."
        )
    alphabet, codes = np.unique(flat, return_inverse=True)
    codes = codes.astype(np.int64).ravel()
    # Dense codes by use (most frequent letter first, ties by first appearance), not by
    # letter value: the search breaks ties between equally good steps by code, so this
    # makes its result independent of what the letters are called.
    first = np.full(alphabet.size, codes.size, np.int64)
    np.minimum.at(first, codes, np.arange(codes.size, dtype=np.int64))
    order = np.lexsort((first, -np.bincount(codes, minlength=alphabet.size)))
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    stops = np.cumsum(lengths)
    return _Corpus(letters, alphabet[order].astype(np.int64), rank[codes], stops - lengths, stops)


class _Search:
    """State of the description-length search over one corpus (internal).

    The state is a lexicon (``alive`` word ids; ``words`` also keeps dead ids)
    and a segmentation: tokens ``tok`` (word ids) starting at letters ``pos``,
    ``tlen`` letters long, ``edited`` where a token is a one-edit reading of
    its word, ``bounds`` the first token of each document.
    """

    def __init__(self, corpus: _Corpus, cfg: ChunkerConfig) -> None:
        self.corpus = corpus
        self.cfg = cfg
        self.k = int(corpus.alphabet.size)
        self.log2k = math.log2(self.k) if self.k > 1 else 0.0
        self.words: list[Letters] = [(c,) for c in range(self.k)]
        self.index: dict[Letters, int] = {}  # alive multi-letter word -> id
        self.wlen = np.ones(self.k, np.int64)
        self.wcost = np.zeros(self.k)
        self.alive = np.ones(self.k, bool)
        self.tok = corpus.codes.copy()
        self.pos = np.arange(self.tok.size, dtype=np.int64)
        self.tlen = np.ones(self.tok.size, np.int64)
        self.edited = np.zeros(self.tok.size, bool)
        self.bounds = np.concatenate(([0], corpus.stops)).astype(np.int64)
        self.counts = np.bincount(self.tok, minlength=self.k).astype(np.int64)
        self.gain_of: dict[int, float] = {}
        self.history: list[float] = []
        self.dl = self._dl(self.counts, self.alive, self.tok, self.tlen, self.edited)
        self.history.append(self.dl)

    # ---------------------------------------------------------------- accounting

    @property
    def n_multi(self) -> int:
        return int(self.alive[self.k :].sum())

    @property
    def n_multi_tokens(self) -> int:
        return int(self.counts[self.k :].sum())

    @property
    def edit_rate(self) -> float:
        """KT estimate of the share of edited multi-letter tokens (0 without tolerance)."""
        if not self.cfg.tolerant:
            return 0.0
        return (float(self.edited.sum()) + 0.5) / (self.n_multi_tokens + 1.0)

    def _parts(
        self,
        counts: IntArray,
        alive: npt.NDArray[np.bool_],
        tok: IntArray,
        tlen: IntArray,
        edited: npt.NDArray[np.bool_],
    ) -> tuple[float, float, float]:
        """``L(W)``, the KT corpus code and the edit channel's code, in bits."""
        multi = alive.copy()
        multi[: self.k] = False
        lex = _lexicon_bits(int(multi.sum()), float(self.wcost[multi].sum()))
        c = counts[alive].astype(np.float64)
        corpus = _corpus_bits(c, float(c.sum()))
        n_edit = int(edited.sum())
        channel = _flag_bits(float(counts[self.k :].sum()), n_edit)
        if n_edit:
            n, kind = self._edits(tok, tlen, edited)
            channel += _kt_bits(np.bincount(kind, minlength=3).astype(np.float64))
            channel += float(np.sum(_edit_bits(n, kind, self.k)))
        return lex, corpus, channel

    def _edits(
        self, tok: IntArray, tlen: IntArray, edited: npt.NDArray[np.bool_]
    ) -> tuple[IntArray, IntArray]:
        """Word length and edit kind (0 drop, 1 substitution, 2 insertion) of edited tokens."""
        n = self.wlen[tok[edited]]
        return n, tlen[edited] - n + 1

    @property
    def type_probs(self) -> FloatArray:
        """KT predictive probabilities of the three edit kinds in the current segmentation."""
        kind = self._edits(self.tok, self.tlen, self.edited)[1]
        c = np.bincount(kind, minlength=3).astype(np.float64)
        return (c + 0.5) / (c.sum() + 1.5)

    def _dl(
        self,
        counts: IntArray,
        alive: npt.NDArray[np.bool_],
        tok: IntArray,
        tlen: IntArray,
        edited: npt.NDArray[np.bool_],
    ) -> float:
        return sum(self._parts(counts, alive, tok, tlen, edited))

    def parts(self) -> tuple[float, float, float]:
        return self._parts(self.counts, self.alive, self.tok, self.tlen, self.edited)

    def costs(self, alive: npt.NDArray[np.bool_] | None = None) -> FloatArray:
        """Segment cost ``-log2 p(w)`` of each alive word (KT predictive), inf otherwise."""
        alive = self.alive if alive is None else alive
        c = self.counts.astype(np.float64)
        v = int(alive.sum())
        out = np.full(c.size, np.inf)
        if v == 0:
            return out
        total = float(c[alive].sum()) + v / 2.0
        out[alive] = np.log2(total) - np.log2(c[alive] + 0.5)
        return out

    def trie(self, alive: npt.NDArray[np.bool_] | None = None) -> _Trie:
        alive = self.alive if alive is None else alive
        return _Trie.build(self.words, np.flatnonzero(alive).tolist(), self.k)

    # ---------------------------------------------------------------- steps

    def _commit(
        self,
        tok: IntArray,
        pos: IntArray,
        bounds: IntArray,
        alive: npt.NDArray[np.bool_],
        tlen: IntArray | None = None,
        edited: npt.NDArray[np.bool_] | None = None,
    ) -> bool:
        """Adopt a segmentation if it lowers DL (dropping words left without tokens)."""
        tlen = self.wlen[tok] if tlen is None else tlen
        edited = np.zeros(tok.size, bool) if edited is None else edited
        counts = np.bincount(tok, minlength=alive.size).astype(np.int64)
        alive = alive.copy()
        alive[self.k :] &= counts[self.k :] > 0
        dl = self._dl(counts, alive, tok, tlen, edited)
        if not dl < self.dl - _DL_TOL:
            return False
        for w in np.flatnonzero(self.alive & ~alive).tolist():
            if self.index.get(self.words[w]) == w:
                del self.index[self.words[w]]
        self.tok, self.pos, self.bounds = tok, pos, bounds
        self.tlen, self.edited = tlen, edited
        self.counts, self.alive, self.dl = counts, alive, dl
        self.history.append(dl)
        return True

    def resegment(self) -> None:
        """Viterbi re-segmentation and recount (hard EM) while DL drops."""
        for _ in range(_MAX_EM_PASSES):
            if not self._viterbi_step(self.alive):
                return

    def _viterbi_step(self, alive: npt.NDArray[np.bool_]) -> bool:
        t = self.trie(alive)
        tok, pos, bounds = _segment_all(
            self.corpus.codes, self.corpus.starts, self.corpus.stops,
            t.keys, t.wid, t.offsets, self.k, self.costs(alive), TIE_TOL,
        )  # fmt: skip
        return self._commit(tok, pos, bounds, alive)

    def _add_words(self, new: list[Letters]) -> IntArray:
        first = len(self.words)
        self.words.extend(new)
        lens = np.array([len(w) for w in new], np.int64)
        self.wlen = np.concatenate((self.wlen, lens))
        self.wcost = np.concatenate(
            (self.wcost, np.array([_word_cost(n, self.log2k) for n in lens.tolist()]))
        )
        self.alive = np.concatenate((self.alive, np.zeros(len(new), bool)))
        self.counts = np.concatenate((self.counts, np.zeros(len(new), np.int64)))
        return np.arange(first, first + len(new), dtype=np.int64)

    def merge_step(self) -> bool:
        """One round of merges (module docstring, step 1); True if DL dropped."""
        keys, n = _count_pairs(self.tok, self.bounds)
        if keys.size == 0:
            return False
        a = keys >> 32
        b = keys & 0xFFFFFFFF
        ok = n >= self.cfg.min_count
        if self.cfg.max_length is not None:
            ok &= self.wlen[a] + self.wlen[b] <= self.cfg.max_length
        keys, n, a, b = keys[ok], n[ok], a[ok], b[ok]
        if keys.size == 0:
            return False
        delta = self._merge_delta(a, b, n)
        neg = np.flatnonzero(delta < -_DL_TOL)
        cand = [i for i in neg.tolist() if (self.words[a[i]] + self.words[b[i]]) not in self.index]
        if not cand:
            return False
        ci = np.array(cand, np.int64)
        keys, a, b, delta = keys[ci], a[ci], b[ci], delta[ci]
        order = np.lexsort((keys, delta))
        rank = np.empty(order.size, np.int64)
        rank[order] = np.arange(order.size)
        best = np.full(len(self.words), order.size, np.int64)
        np.minimum.at(best, a, rank)
        np.minimum.at(best, b, rank)
        chosen = np.flatnonzero((best[a] == rank) & (best[b] == rank))
        chosen = chosen[np.argsort(rank[chosen])]
        # Disjoint pairs can still spell the same word ((ab, c) and (a, bc)): keep the
        # better one, so that no two lexicon entries share their letters.
        spelled: set[Letters] = set()
        keep = []
        for i in chosen.tolist():
            w = self.words[a[i]] + self.words[b[i]]
            if w not in spelled:
                spelled.add(w)
                keep.append(i)
        chosen = np.array(keep, np.int64)
        if self._apply(keys, a, b, chosen):
            return True
        return chosen.size > 1 and self._apply(keys, a, b, chosen[:1])

    def _apply(self, keys: IntArray, a: IntArray, b: IntArray, chosen: IntArray) -> bool:
        new = [self.words[a[i]] + self.words[b[i]] for i in chosen.tolist()]
        n_before = len(self.words)
        ids = self._add_words(new)
        order = np.argsort(keys[chosen])
        tok, pos, bounds = _apply_merges(
            self.tok, self.pos, self.bounds, keys[chosen][order], ids[order]
        )
        alive = self.alive.copy()
        alive[ids] = True
        if self._commit(tok, pos, bounds, alive):
            for w, i in zip(new, ids.tolist(), strict=True):
                if self.alive[i]:
                    self.index[w] = i
            self.resegment()
            return True
        self._forget_words(n_before)
        return False

    def _forget_words(self, n_before: int) -> None:
        """Undo :meth:`_add_words` back to ``n_before`` words (a step that was not taken)."""
        del self.words[n_before:]
        self.wlen = self.wlen[:n_before]
        self.wcost = self.wcost[:n_before]
        self.alive = self.alive[:n_before]
        self.counts = self.counts[:n_before]

    def _merge_delta(self, a: IntArray, b: IntArray, n: IntArray) -> FloatArray:
        """Exact change of DL (bits) if every counted pair ``(a, b)`` became one token."""
        c = self.counts.astype(np.float64)
        nf = n.astype(np.float64)
        same = a == b
        ca = c[a]
        cb = c[b]
        ca2 = np.where(same, ca - 2 * nf, ca - nf)
        cb2 = cb - nf
        multi_a = a >= self.k
        multi_b = b >= self.k
        drop_a = multi_a & (ca2 == 0)
        drop_b = ~same & multi_b & (cb2 == 0)
        change = gammaln(ca2 + 0.5) - gammaln(ca + 0.5) + gammaln(nf + 0.5) - gammaln(0.5)
        change += np.where(same, 0.0, gammaln(cb2 + 0.5) - gammaln(cb + 0.5))
        v = float(self.alive.sum())
        n_tok = float(self.tok.size)
        v2 = v + 1 - drop_a - drop_b
        corpus = (
            gammaln(n_tok - nf + v2 / 2) - gammaln(n_tok + v / 2) - gammaln(v2 / 2) + gammaln(v / 2)
        ) - change
        vm = self.n_multi
        vm2 = vm + 1 - drop_a.astype(np.int64) - drop_b.astype(np.int64)  # in [vm - 1, vm + 1]
        lst = np.array([_lstar(x + 1) if x >= 0 else 0.0 for x in (vm - 1, vm, vm + 1)])
        lex = lst[vm2 - vm + 1] - _lstar(vm + 1)
        lex = lex + _vec_word_cost(self.wlen[a] + self.wlen[b], self.log2k)
        lex = lex - np.where(drop_a, self.wcost[a], 0.0) - np.where(drop_b, self.wcost[b], 0.0)
        lex = lex - (gammaln(vm2 + 1.0) - gammaln(vm + 1.0)) / _LN2
        # flags of the multi-letter tokens (none edited in this phase)
        m = float(self.n_multi_tokens)
        removed = np.where(same, 2 * nf * multi_a, nf * multi_a + nf * multi_b)
        flags = _vec_flag0(m + nf - removed) - _vec_flag0(np.array([m]))[0]
        return np.asarray(corpus / _LN2 + lex + flags, dtype=np.float64)

    def gains(self, evaluate: IntArray) -> FloatArray:
        """Description-length gain of each word id in ``evaluate`` (bits; no edited tokens)."""
        if evaluate.size == 0:
            return np.zeros(0)
        t = self.trie()
        occ = np.argsort(self.tok, kind="stable").astype(np.int64)
        occ_start = np.searchsorted(
            self.tok[occ], np.arange(len(self.words) + 1, dtype=np.int64)
        ).astype(np.int64)
        tok_doc = np.repeat(np.arange(self.bounds.size - 1, dtype=np.int64), np.diff(self.bounds))
        return _gains(
            self.corpus.codes, self.tok, self.pos, tok_doc, self.bounds, self.wlen,
            self.counts, evaluate.astype(np.int64), occ, occ_start, t.keys, t.wid,
            t.offsets, self.k, self.costs(), self.wcost, int(self.alive.sum()),
            self.n_multi, self.n_multi_tokens, TIE_TOL,
        )  # fmt: skip

    def prune_step(self) -> bool:
        """Remove words that do not pay for themselves (step 3); True if DL dropped."""
        multi = np.flatnonzero(self.alive[self.k :]) + self.k
        if multi.size == 0:
            return False
        g = self.gains(multi)
        bad = multi[g <= 0]
        if bad.size == 0:
            return False
        tries = [bad] if bad.size == 1 else [bad, multi[[int(np.argmin(g))]]]
        for remove in tries:
            alive = self.alive.copy()
            alive[remove] = False
            if self._viterbi_step(alive):
                self.resegment()
                return True
        return False

    def shift_step(self) -> bool:
        """Move a word along the cycle it repeats in (step 3b); True if DL dropped.

        A word ``w`` whose tokens are mostly followed by the word ``s`` repeats in
        the cycle ``w s``. Every other window of that cycle, as long as ``w`` or
        as the whole cycle, is tried in place of ``w`` (most frequent words
        first); the first that lowers ``DL`` after re-segmenting is kept.
        """
        multi = np.flatnonzero(self.alive[self.k :]) + self.k
        if multi.size == 0:
            return False
        nxt = np.full(self.tok.size, -1, np.int64)
        nxt[:-1] = self.tok[1:]
        ends = self.bounds[1:] - 1
        nxt[ends[ends >= 0]] = -1  # a document's last token has no successor
        for w in multi[np.argsort(-self.counts[multi], kind="stable")].tolist():
            after = nxt[self.tok == w]
            after = after[after >= 0]
            if after.size == 0:
                continue
            values, counts = np.unique(after, return_counts=True)
            word = self.words[w]
            cycle = word + self.words[int(values[np.argmax(counts)])]
            tries: list[Letters] = []
            longest = self.cfg.max_length or len(cycle)
            for j in range(1, len(cycle)):
                turned = cycle[j:] + cycle[:j]
                for c in (turned[: len(word)], turned[:longest]):
                    if c != word and c not in self.index and c not in tries:
                        tries.append(c)
            for c in tries:
                n_before = len(self.words)
                new = int(self._add_words([c])[0])
                self.counts[new] = self.counts[w]  # it takes w's place in the costs
                alive = self.alive.copy()
                alive[w] = False
                alive[new] = True
                if self._viterbi_step(alive):
                    if self.alive[new]:
                        self.index[c] = new
                    self.resegment()
                    return True
                self._forget_words(n_before)
        return False

    # ---------------------------------------------------------------- edit channel

    def _tolerant_step(
        self, alive: npt.NDArray[np.bool_], eps: float, types: FloatArray
    ) -> tuple[bool, float]:
        """Viterbi with one-edit readings of the multi-letter words at rate ``eps``.

        ``types`` are the probabilities of the three edit kinds. Returns whether
        the segmentation lowered DL (and was adopted) and the KT estimate of
        the edit rate in it.
        """
        parents = np.flatnonzero(alive[self.k :]) + self.k
        if parents.size == 0:
            return False, eps
        model = _Model(
            self.corpus.alphabet, tuple(self.words), self.trie(alive), self.costs(alive),
            parents, parents, eps, types,
        )  # fmt: skip
        c = self.corpus
        tok, pos, lens, bounds, edited = model.tolerant(c.codes, c.starts, c.stops, eps, types)
        n_multi_tok = int(np.count_nonzero(tok >= self.k))
        estimate = (float(edited.sum()) + 0.5) / (n_multi_tok + 1.0)
        return self._commit(tok, pos, bounds, alive, lens, edited), estimate

    def _variants(self) -> list[tuple[int, int]]:
        """``(v, g)``: alive multi-letter words ``v`` one edit away from an alive word ``g``
        with more tokens (the one with the most tokens), fewest tokens first."""
        out = []
        k = self.k
        for v, w in sorted((i, w) for w, i in self.index.items()):
            n = len(w)
            near: list[Letters] = [w[:i] + w[i + 1 :] for i in range(n)] if n > 2 else []
            near += [w[:i] + (c,) + w[i:] for i in range(n + 1) for c in range(k)]
            near += [w[:i] + (c,) + w[i + 1 :] for i in range(n) for c in range(k) if c != w[i]]
            parents = [g for x in near if (g := self.index.get(x)) is not None]
            parents = [g for g in parents if self.counts[g] > self.counts[v]]
            if parents:
                out.append((v, max(parents, key=lambda g: (int(self.counts[g]), -g))))
        return sorted(out, key=lambda vg: (int(self.counts[vg[0]]), vg[0]))

    def _absorb(self) -> bool:
        """Drop variant words, their tokens read as edited neighbours; True if DL dropped.

        The batch to try is the longest run of the rarest variants whose tokens
        would all cost fewer bits as edits of their parent (at the edit rate
        the batch itself implies) than as their own word plus its lexicon
        entry (plug-in costs); then each batch member alone. The exact DL
        decides.
        """
        pairs = self._variants()
        if not pairs:
            return False
        cost = self.costs()
        types = self.type_probs
        n_m = self.n_multi_tokens
        n_edit = float(self.edited.sum())
        v = np.array([p[0] for p in pairs], np.int64)
        g = np.array([p[1] for p in pairs], np.int64)
        kind = self.wlen[v] - self.wlen[g] + 1
        c = self.counts[v].astype(np.float64)
        own = c * cost[v] + self.wcost[v]
        where = _edit_bits(self.wlen[g], kind, self.k) - np.log2(types[kind])
        eps = np.minimum((n_edit + np.cumsum(c) + 0.5) / (n_m + 1.0), 0.5)
        # pays[j, i]: variant i is cheaper as edits at the rate of the batch v[: j + 1]
        pays = own[None, :] > c[None, :] * (cost[g] + where)[None, :] - np.outer(np.log2(eps), c)
        ok = [bool(pays[j, : j + 1].all()) for j in range(v.size)]
        longest = max((j + 1 for j in range(v.size) if ok[j]), default=0)
        chosen = v[:longest].tolist()
        trials = [chosen] if chosen else []
        trials += [[x] for x in chosen[:_MAX_ABSORB_TRIALS]] if len(chosen) > 1 else []
        for remove in trials:
            alive = self.alive.copy()
            alive[remove] = False
            rate = (n_edit + float(self.counts[remove].sum()) + 0.5) / (n_m + 1.0)
            if self._tolerant_step(alive, min(rate, 0.5), types)[0]:
                return True
        return False

    def channel(self) -> None:
        """Second phase: edited readings (hard EM on ``epsilon``) and variant absorption."""
        if not self.cfg.tolerant or self.n_multi == 0:
            return
        eps = 0.5
        stale = False  # nothing changed since the last failed absorption
        for _ in range(_MAX_EDIT_PASSES):
            accepted, estimate = self._tolerant_step(self.alive, eps, self.type_probs)
            absorbed = False
            if accepted or not stale:
                while self._absorb():
                    absorbed = True
                stale = True
            if accepted or absorbed:
                stale = False
            converged = abs(estimate - eps) <= 1e-3 * eps
            if not (accepted or absorbed) and converged:
                return
            eps = self.edit_rate if accepted or absorbed else estimate

    def run(self) -> None:
        if self.tok.size == 0:
            return
        for _ in range(_MAX_STEPS):
            if not (
                self.merge_step() or self.prune_step() or (self.cfg.shift and self.shift_step())
            ):
                break
        else:
            warnings.warn(
                f"The MDL chunker stopped after {_MAX_STEPS} rounds while the description "
                "length was still dropping; the lexicon may be incomplete.",
                ConvergenceWarning,
                stacklevel=3,
            )
        multi = np.flatnonzero(self.alive[self.k :]) + self.k
        self.gain_of = dict(zip(multi.tolist(), self.gains(multi).tolist(), strict=True))
        self.channel()


def _vec_flag0(m: FloatArray) -> FloatArray:
    """:func:`_flag_bits` with no edited token, elementwise."""
    m = np.asarray(m, dtype=np.float64)
    safe = np.maximum(m, 1.0)
    out = (gammaln(safe + 1.0) - gammaln(safe + 0.5) + gammaln(0.5)) / _LN2
    return np.where(m > 0, out, 0.0)


def _vec_word_cost(lengths: IntArray, log2k: float) -> FloatArray:
    return np.array([_lstar(int(n) - 1) for n in lengths.tolist()]) + lengths * log2k


# --------------------------------------------------------------------------- topicality


def _topicality(k_d: IntArray, m_d: IntArray) -> float:
    """Bits saved by a topic split of a word's per-document counts (module docstring)."""
    keep = m_d > 0
    k_d, m_d = k_d[keep].astype(np.float64), m_d[keep].astype(np.float64)
    n_docs = k_d.size
    n = float(k_d.sum())
    if n_docs < 2 or n == 0:
        return 0.0
    order = np.lexsort((m_d, -(k_d / m_d)))
    k_s, m_s = k_d[order], m_d[order]
    top = min(int(np.count_nonzero(k_d)), n_docs - 1)
    s = np.arange(1, top + 1, dtype=np.float64)
    n1 = np.cumsum(k_s)[:top]
    q = np.cumsum(m_s)[:top] / m_d.sum()
    n0 = n - n1
    log_binom = (
        gammaln(n + 1) - gammaln(n1 + 1) - gammaln(n0 + 1) + n1 * np.log(q) + n0 * np.log1p(-q)
    )
    log_choose = gammaln(n_docs + 1) - gammaln(s + 1) - gammaln(n_docs - s + 1)
    bits = (-log_binom - log_choose) / _LN2 - math.log2(n + 1) - math.log2(n_docs + 1)
    return float(bits.max())


# --------------------------------------------------------------------------- result


@dataclass(frozen=True)
class _Model:
    """What segmenting new letters needs (internal)."""

    alphabet: IntArray
    words: tuple[Letters, ...]  # by id, in dense codes
    trie: _Trie
    cost: FloatArray  # -log2 p(w) by id (inf for words not in the lexicon)
    keyword_ids: IntArray
    parent_ids: IntArray  # words that may be read with one edit (the multi-letter ones)
    edit_rate: float
    type_probs: FloatArray  # (3,) probabilities of a drop, a substitution, an insertion

    def codes(self, letters: Letters) -> IntArray:
        seq = np.asarray(letters, dtype=np.int64)
        k = self.alphabet.size
        if k == 0:
            return np.full(seq.size, -1, np.int64)
        by_value = np.argsort(self.alphabet)
        known = self.alphabet[by_value]
        idx = np.minimum(np.searchsorted(known, seq), k - 1)
        return np.where(known[idx] == seq, by_value[idx], -1).astype(np.int64)

    def segment(self, codes: IntArray) -> tuple[IntArray, IntArray]:
        start = np.zeros(1, np.int64)
        stop = np.array([codes.size], np.int64)
        tok, pos, _ = _segment_all(
            codes, start, stop, self.trie.keys, self.trie.wid, self.trie.offsets,
            int(self.alphabet.size), self.cost, TIE_TOL,
        )  # fmt: skip
        return tok, pos

    def tolerant(
        self,
        codes: IntArray,
        starts: IntArray,
        stops: IntArray,
        edit_rate: float,
        type_probs: FloatArray,
    ) -> tuple[IntArray, IntArray, IntArray, IntArray, npt.NDArray[np.bool_]]:
        """Viterbi with one-edit readings of the parent words (module docstring, "Noise")."""
        k = int(self.alphabet.size)
        kw = [self.words[w] for w in self.parent_ids.tolist()]
        kw_off = np.zeros(len(kw) + 1, np.int64)
        np.cumsum([len(w) for w in kw], out=kw_off[1:])
        kw_codes = np.array([c for w in kw for c in w], np.int64)
        lens = np.diff(kw_off)
        log_eps = math.log2(edit_rate)
        log_keep = math.log2(1.0 - edit_rate)
        cost = self.cost.copy()
        cost[self.parent_ids] -= log_keep
        edit_cost = (
            (self.cost[self.parent_ids] - log_eps)[:, None]
            - np.log2(type_probs)[None, :]
            + _edit_bits(lens[:, None], np.arange(3)[None, :], k)
        )
        pairs = sorted({(c, q) for q, w in enumerate(kw) for c in w[:2]})
        by_letter = np.array([q for _, q in pairs], np.int64)
        by_letter_off = np.searchsorted(
            np.array([c for c, _ in pairs], np.int64), np.arange(k + 1)
        ).astype(np.int64)
        return _segment_tolerant(
            codes, starts, stops, self.trie.keys, self.trie.wid, self.trie.offsets, k, cost,
            kw_codes, kw_off, self.parent_ids, edit_cost, by_letter, by_letter_off, TIE_TOL,
        )  # fmt: skip


def _display_order(grams: Iterable[Letters]) -> tuple[Letters, ...]:
    return tuple(sorted(grams, key=lambda g: (-len(g), g)))


@dataclass(frozen=True, eq=False)
class ChunkExtraction:
    """Result of :func:`extract_keywords_mdl`; used like :class:`keymotion.keywords.Extraction`.

    Attributes
    ----------
    config : ChunkerConfig
        The settings used.
    wordlist : WordList
        Every lexicon word (single letters included) with its ``DF_1``,
        ``DF_2`` counted on the training documents as SPEC K1–K2 (every start
        position, overlaps allowed) and ``score = log2 p(w)``, the word's log
        probability under the trained unigram code. So ``score`` is the
        Viterbi segment score: ``keymotion.keywords.segment(x, wordlist)``
        gives the same segmentation as :meth:`segment`.
    segmentations : list of list of tuple of int
        One MDL segmentation per training document: the letters of each
        token, concatenating back to the document. A token read as a word
        with one edit appears with its own letters (see :attr:`readings`).
        This is the search's final segmentation, so it can differ in places
        from :meth:`segment` of the same document, which re-segments with the
        final costs and no edits.
    readings : list of list of tuple of int
        The lexicon word each token of :attr:`segmentations` stands for
        (the same as the token unless it is an edited reading).
    totals : tuple of float
        Minus the code length (bits, <= 0) of each document's tokens under
        the final code: ``log2 p(w)`` per token plus, for a multi-letter
        token, ``log2 (1 - epsilon)`` if clean, ``log2 epsilon - log2 (K (2n + 1))``
        if edited.
    keywords : tuple of tuple of int
        Keywords (module docstring, "Keywords"), sorted by ``(-length, tuple)``.
    gains : mapping tuple -> float
        Description-length gain (bits) of every multi-letter lexicon word.
    topicality : mapping tuple -> float
        Topicality (bits) of every multi-letter lexicon word.
    history : tuple of float
        Total description length (bits) after every accepted step of the
        search, starting with the letters alone; strictly decreasing.
    lexicon_bits, corpus_bits, channel_bits : float
        The three parts of the final description length ``history[-1]``:
        ``L(W)``, the KT code of the tokens, and the edit flags and edits.
    edit_rate : float
        ``epsilon``, the KT estimate of the share of multi-letter tokens
        read with one edit in training (0 with ``tolerant=False``).
    phrase_level : ChunkExtraction or None
        With ``config.phrases``: the second search, over word symbols (its
        letters are indices into :attr:`phrase_words`); ``None`` otherwise.
        :attr:`segmentations`, :attr:`readings` and :attr:`keywords` are then
        the joined ones (module docstring, "Phrases"), the other attributes
        those of the first search.
    phrase_words : tuple of tuple of int
        The first-level word of every symbol of :attr:`phrase_level` (empty
        without phrases).
    """

    config: ChunkerConfig
    wordlist: WordList
    segmentations: list[list[Letters]]
    readings: list[list[Letters]]
    totals: tuple[float, ...]
    keywords: tuple[Letters, ...]
    gains: Mapping[Letters, float]
    topicality: Mapping[Letters, float]
    history: tuple[float, ...]
    lexicon_bits: float
    corpus_bits: float
    channel_bits: float
    edit_rate: float
    _model: _Model = field(repr=False)
    phrase_level: ChunkExtraction | None = None
    phrase_words: tuple[Letters, ...] = ()
    _occurrence_cache: dict[Letters, list[tuple[int, int]]] = field(
        default_factory=dict, init=False, repr=False
    )

    @property
    def n_documents(self) -> int:
        """``DN``, the number of training documents."""
        return self.wordlist.n_documents

    @property
    def keyword_set(self) -> frozenset[Letters]:
        """The keywords as a frozenset."""
        return frozenset(self.keywords)

    @property
    def lexicon(self) -> tuple[Letters, ...]:
        """All lexicon words, single letters included, sorted by ``(-length, tuple)``."""
        return _display_order(self.wordlist)

    @property
    def description_length(self) -> float:
        """Final description length in bits, ``lexicon_bits + corpus_bits + channel_bits``."""
        return self.history[-1]

    def segment(self, letters: DocumentLike) -> list[Letters]:
        """Segment new letters with the trained lexicon (no retraining, no edits).

        Parameters
        ----------
        letters : Document or sequence of int

        Returns
        -------
        list of tuple of int
            Lexicon words (or single letters never seen in training, cost
            ``10000`` bits each) whose costs ``-log2 p(w)`` sum to the least;
            they concatenate back to ``letters``. Ties as SPEC K7.

        Raises
        ------
        InvalidTypeError
            If a letter is not an integer.
        """
        seq = _document_letters(letters, "letters")
        codes = self._model.codes(seq)
        _, pos = self._model.segment(codes)
        ends = pos[1:].tolist() + [len(seq)] if pos.size else []
        return [seq[a:b] for a, b in zip(pos.tolist(), ends, strict=True)]

    def recognize_spans(
        self, letters: DocumentLike, tolerant: bool | None = None
    ) -> list[tuple[Letters, int, int]]:
        """Keywords found in ``letters``, as ``(keyword, start, stop)`` letter spans.

        Parameters
        ----------
        letters : Document or sequence of int
        tolerant : bool, optional
            Read a lexicon word with one letter inserted, dropped or
            substituted as the word (module docstring, "Noise"). Defaults to
            ``config.tolerant``; has no effect if :attr:`edit_rate` is 0.

        Returns
        -------
        list of (tuple of int, int, int)
            The keyword and the letters ``[start, stop)`` it covers, in order.
            ``stop - start`` differs from the keyword's length for an edited
            reading.
        """
        seq = _document_letters(letters, "letters")
        tol = self.config.tolerant if tolerant is None else bool(tolerant)
        tokens = self._tokens(seq, tol)
        keys = self.keyword_set
        if self.phrase_level is None:
            return [(r, a, b) for r, a, b in tokens if r in keys]
        return self._phrase_spans(tokens, tol, keys)

    def _tokens(self, seq: Letters, tolerant: bool) -> list[tuple[Letters, int, int]]:
        """First-level tokens of ``seq``: (word read, start, stop) letter spans."""
        if not tolerant or not self._model.parent_ids.size or self._model.edit_rate <= 0.0:
            out, i = [], 0
            for g in self.segment(seq):
                out.append((g, i, i + len(g)))
                i += len(g)
            return out
        codes = self._model.codes(seq)
        tok, pos, lens, _, _ = self._model.tolerant(
            codes, np.zeros(1, np.int64), np.array([codes.size], np.int64),
            self._model.edit_rate, self._model.type_probs,
        )  # fmt: skip
        words = self._model.words
        alphabet = self._model.alphabet
        return [
            (tuple(alphabet[list(words[w])].tolist()) if w >= 0 else seq[p : p + n], p, p + n)
            for w, p, n in zip(tok.tolist(), pos.tolist(), lens.tolist(), strict=True)
        ]

    def _phrase_spans(
        self, tokens: list[tuple[Letters, int, int]], tolerant: bool, keys: frozenset[Letters]
    ) -> list[tuple[Letters, int, int]]:
        """Phrase keywords over the word tokens, and keyword words outside them."""
        assert self.phrase_level is not None
        symbol = {w: i for i, w in enumerate(self.phrase_words)}
        symbols = [symbol.get(r, -1) for r, _, _ in tokens]
        out, inside = [], np.zeros(len(tokens), bool)
        # A word never seen in training is in no phrase: read the runs between such words.
        cuts = [-1] + [i for i, c in enumerate(symbols) if c < 0] + [len(symbols)]
        for lo, hi in zip(cuts[:-1], cuts[1:], strict=True):
            if hi - lo < 3:
                continue  # a phrase has at least two words
            for p, a, b in self.phrase_level.recognize_spans(symbols[lo + 1 : hi], tolerant):
                letters = _phrase_letters(p, self.phrase_words)
                if letters in keys:
                    a, b = a + lo + 1, b + lo + 1
                    out.append((letters, tokens[a][1], tokens[b - 1][2]))
                    inside[a:b] = True
        out += [t for t, done in zip(tokens, inside, strict=True) if not done and t[0] in keys]
        return sorted(out, key=lambda t: t[1])

    def recognize(self, letters: DocumentLike, tolerant: bool | None = None) -> list[Letters]:
        """Keywords found in ``letters``, in order (SPEC R1).

        With ``tolerant=False`` these are the segments of :meth:`segment`
        that are keywords, as in :meth:`keymotion.keywords.Extraction.recognize`.
        With ``tolerant=True`` (default ``config.tolerant``) a keyword
        repetition with one letter inserted, dropped or substituted is also
        recognised, when the noisy-channel code makes that reading the
        cheapest (see :meth:`recognize_spans`).
        """
        return [g for g, _, _ in self.recognize_spans(letters, tolerant)]

    def occurrences(self, keyword: Sequence[int]) -> list[tuple[int, int]]:
        """Where an n-gram is a segment of the training segmentations (SPEC M1).

        Only exact repetitions: the letters at ``(d, i)`` are the n-gram, as
        :func:`keymotion.motion.keyword_motion` needs. For the edited
        repetitions too, see :meth:`occurrence_spans`.

        Returns
        -------
        list of (int, int)
            ``(document index, letter index)`` of each occurrence, in document
            order. Empty if the n-gram is never a segment.
        """
        g = as_letters(keyword, "keyword")
        index = self._occurrence_cache
        if not index and any(self.segmentations):
            for d, segs in enumerate(self.segmentations):
                i = 0
                for seg in segs:
                    index.setdefault(seg, []).append((d, i))
                    i += len(seg)
        return list(index.get(g, []))

    def occurrence_spans(self, keyword: Sequence[int]) -> list[tuple[int, int, int]]:
        """Every token read as ``keyword`` in training, edited readings included.

        Returns
        -------
        list of (int, int, int)
            ``(document index, start letter, stop letter)``, stop exclusive,
            in document order.
        """
        g = as_letters(keyword, "keyword")
        out = []
        for d, (segs, reads) in enumerate(zip(self.segmentations, self.readings, strict=True)):
            i = 0
            for seg, r in zip(segs, reads, strict=True):
                if r == g:
                    out.append((d, i, i + len(seg)))
                i += len(seg)
        return out


# --------------------------------------------------------------------------- entry point


def _check_random_state(random_state: object) -> None:
    if random_state is None or isinstance(random_state, np.random.Generator):
        return
    if not _is_int(random_state):
        raise InvalidTypeError(
            f"random_state must be None, a non-negative integer or a numpy Generator, got "
            f"{random_state!r} ({type(random_state).__name__})."
        )
    if int(random_state) < 0:  # type: ignore[call-overload]
        raise InvalidInputError(
            f"random_state must be a non-negative integer, got {random_state!r}; e.g. 0."
        )


def extract_keywords_mdl(
    documents: Sequence[DocumentLike],
    *,
    min_count: int = 2,
    max_length: int | None = None,
    criterion: Criterion = "topical",
    tolerant: bool = True,
    phrases: bool = False,
    shift: bool = False,
    random_state: int | np.random.Generator | None = None,
    config: ChunkerConfig | None = None,
) -> ChunkExtraction:
    """Find a lexicon, segmentations and keywords by minimum description length.

    Parameters
    ----------
    documents : sequence of Document or of sequences of int
        Training documents, one per session; at least one. Empty documents
        are allowed and count towards ``DN``.
    min_count, max_length, criterion, tolerant, phrases, shift
        Settings; see :class:`ChunkerConfig`.
    random_state : int, numpy Generator or None
        Accepted for the estimator contract; the MDL search is deterministic
        and does not draw random numbers, so every seed gives the same result.
    config : ChunkerConfig, optional
        All settings at once, instead of the individual arguments.

    Returns
    -------
    ChunkExtraction
        Lexicon (as ``wordlist``), segmentations, keywords and the search's
        description-length history.

    Raises
    ------
    InvalidInputError
        If ``documents`` is empty, holds a negative letter or a setting is out
        of range, or ``config`` is combined with non-default settings.
    InvalidTypeError
        If ``documents`` is not a sequence of documents or a letter is not an
        integer.

    Notes
    -----
    The code, the search, the gain and the keyword criterion are described in
    the module docstring (:mod:`keymotion.chunking`). Cost: each round is a
    few linear passes over the ``T`` letters (pair counting, merging, a
    Viterbi over a trie of the lexicon, all compiled with numba) and rounds
    merge many disjoint pairs at once, so about ``10^6`` letters take seconds.
    """
    if config is None:
        cfg = ChunkerConfig(
            min_count=min_count,
            max_length=max_length,
            criterion=criterion,
            tolerant=tolerant,
            phrases=phrases,
            shift=shift,
        )
    else:
        if not isinstance(config, ChunkerConfig):
            raise InvalidTypeError(f"config must be a ChunkerConfig, got {type(config).__name__}.")
        given = {
            "min_count": min_count,
            "max_length": max_length,
            "criterion": criterion,
            "tolerant": tolerant,
            "phrases": phrases,
            "shift": shift,
        }
        default = ChunkerConfig()
        clash = [k for k, v in given.items() if v != getattr(default, k)]
        if clash:
            raise InvalidInputError(
                f"extract_keywords_mdl got config=... and also {', '.join(clash)}; pass either "
                "config or the individual settings (use dataclasses.replace(config, ...))."
            )
        cfg = config
    _check_random_state(random_state)
    corpus = _prepare(documents)
    search = _Search(corpus, cfg)
    search.run()
    result = _result(search)
    return _with_phrases(result) if cfg.phrases else result


def _phrase_letters(phrase: Sequence[int], words: Sequence[Letters]) -> Letters:
    """The letters of a phrase of word symbols."""
    return tuple(c for s in phrase for c in words[s])


def _periodic(seq: Sequence[int]) -> bool:
    """Whether ``seq`` is a shorter sequence repeated, ``u * k`` with ``k >= 2``."""
    n = len(seq)
    return any(n % p == 0 and tuple(seq[p:]) == tuple(seq[:-p]) for p in range(1, n // 2 + 1))


def _count(seq: IntArray, gram: Letters) -> int:
    """Occurrences of ``gram`` in ``seq`` at every start position (overlaps allowed)."""
    n = len(gram)
    if seq.size < n:
        return 0
    windows = np.lib.stride_tricks.sliding_window_view(seq, n)
    return int(np.all(windows == np.asarray(gram, np.int64), axis=1).sum())


def _with_phrases(base: ChunkExtraction) -> ChunkExtraction:
    """The second articulation: phrases of words (module docstring, "Phrases")."""
    words = base.lexicon
    symbol = {w: i for i, w in enumerate(words)}
    level = extract_keywords_mdl(
        [[symbol[r] for r in reads] for reads in base.readings],
        config=ChunkerConfig(
            min_count=base.config.min_count,
            criterion=base.config.criterion,
            tolerant=base.config.tolerant,
            shift=base.config.shift,
        ),
    )
    documents = [
        np.array([c for seg in segs for c in seg], np.int64) for segs in base.segmentations
    ]
    phrases = {
        _phrase_letters(p, words): p
        for p in level.keywords
        if not _periodic(p)  # a run of repetitions is not a new motion
    }
    counts = {g: [_count(doc, g) for doc in documents] for g in phrases}
    phrases = {g: p for g, p in phrases.items() if any(counts[g])}  # spelt once as it is
    segmentations, readings = [], []
    inside: dict[Letters, int] = {}
    for segs, reads, sym_segs, sym_reads in zip(
        base.segmentations, base.readings, level.segmentations, level.readings, strict=True
    ):
        # Walk the second level's tokens over the first level's.
        segs2: list[Letters] = []
        reads2: list[Letters] = []
        i = 0
        for sym_seg, sym_read in zip(sym_segs, sym_reads, strict=True):
            j = i + len(sym_seg)
            letters = _phrase_letters(sym_read, words)
            if letters in phrases:
                segs2.append(tuple(c for seg in segs[i:j] for c in seg))
                reads2.append(letters)
                for r in reads[i:j]:
                    inside[r] = inside.get(r, 0) + 1
            else:
                segs2 += segs[i:j]
                reads2 += reads[i:j]
            i = j
        segmentations.append(segs2)
        readings.append(reads2)
    free = {w: 0 for w in base.keywords}
    clean = {w: 0 for w in base.keywords}
    exact = set()
    for segs, reads in zip(segmentations, readings, strict=True):
        for seg, r in zip(segs, reads, strict=True):
            if r in free:
                free[r] += 1
                clean[r] += seg == r
            if r in phrases and seg == r:
                exact.add(r)
    keywords = [w for w in base.keywords if free[w] >= inside.get(w, 0) and clean[w] > 0]
    keywords += [g for g in phrases if g in exact]
    entries = dict(base.wordlist)
    gains, topicality = dict(base.gains), dict(base.topicality)
    for g, p in phrases.items():
        if g not in entries:
            score = sum(base.wordlist[words[s]].score for s in p)
            df = counts[g]
            entries[g] = WordEntry(sum(c >= 1 for c in df), sum(c >= 2 for c in df), score)
        gains.setdefault(g, level.gains[p])
        topicality.setdefault(g, level.topicality[p])
    return dataclasses.replace(
        base,
        wordlist=WordList(entries, base.n_documents),
        segmentations=segmentations,
        readings=readings,
        keywords=_display_order(set(keywords)),
        gains=MappingProxyType(gains),
        topicality=MappingProxyType(topicality),
        phrase_level=level,
        phrase_words=words,
    )


def _result(search: _Search) -> ChunkExtraction:
    corpus, cfg, k = search.corpus, search.cfg, search.k
    alphabet = corpus.alphabet
    n_docs = corpus.starts.size
    n_words = len(search.words)
    ids = np.flatnonzero(search.alive)
    multi = ids[ids >= k]
    words = search.words
    letters_of = {w: tuple(alphabet[list(words[w])].tolist()) for w in ids.tolist()}
    gains = {letters_of[w]: float(search.gain_of[w]) for w in multi.tolist()}

    trie = search.trie()
    df1, df2 = _doc_freqs(
        corpus.codes, corpus.starts, corpus.stops, trie.keys, trie.wid, trie.offsets, k,
        n_words,
    )  # fmt: skip
    cost = search.costs()
    entries = {
        letters_of[w]: WordEntry(int(df1[w]), int(df2[w]), float(-cost[w])) for w in ids.tolist()
    }

    m_d = np.diff(search.bounds)
    tok_doc = np.repeat(np.arange(n_docs, dtype=np.int64), m_d)
    is_multi = search.tok >= k
    pair, cnt = np.unique(tok_doc[is_multi] * n_words + search.tok[is_multi], return_counts=True)
    per_word: dict[int, IntArray] = {int(w): np.zeros(n_docs, np.int64) for w in multi.tolist()}
    for p, c in zip(pair.tolist(), cnt.tolist(), strict=True):
        per_word[p % n_words][p // n_words] = c
    topicality = {letters_of[w]: _topicality(per_word[w], m_d) for w in multi.tolist()}

    clean = np.bincount(search.tok[~search.edited], minlength=n_words)
    keyword_ids = [
        w
        for w in multi.tolist()
        if clean[w] > 0
        and gains[letters_of[w]] > 0
        and (cfg.criterion == "gain" or topicality[letters_of[w]] > 0)
    ]
    keywords = _display_order(letters_of[w] for w in keyword_ids)

    eps = search.edit_rate
    types = search.type_probs
    flat = alphabet[corpus.codes].tolist() if corpus.codes.size else []
    ends = search.pos[1:].tolist() + [corpus.codes.size] if search.pos.size else []
    segs = [tuple(flat[a:b]) for a, b in zip(search.pos.tolist(), ends, strict=True)]
    reads = [letters_of[w] for w in search.tok.tolist()]
    bounds = search.bounds.tolist()
    segmentations = [segs[bounds[d] : bounds[d + 1]] for d in range(n_docs)]
    readings = [reads[bounds[d] : bounds[d + 1]] for d in range(n_docs)]
    tok_bits = cost[search.tok] if search.tok.size else np.zeros(0)
    if eps > 0 and search.tok.size:
        n = search.wlen[search.tok]
        kind = np.clip(search.tlen - n + 1, 0, 2)
        edit = -math.log2(eps) - np.log2(types[kind]) + _edit_bits(n, kind, k)
        channel = np.where(search.edited, edit, -math.log2(1.0 - eps))
        tok_bits = tok_bits + np.where(is_multi, channel, 0.0)
    totals = tuple(
        -float(tok_bits[a:b].sum()) if b > a else 0.0
        for a, b in zip(bounds[:-1], bounds[1:], strict=True)
    )
    model = _Model(
        alphabet=alphabet,
        words=tuple(words),
        trie=trie,
        cost=cost,
        keyword_ids=np.array(keyword_ids, np.int64),
        parent_ids=multi.astype(np.int64),
        edit_rate=eps,
        type_probs=types,
    )
    lex_bits, corpus_bits, channel_bits = search.parts()
    return ChunkExtraction(
        config=cfg,
        wordlist=WordList(entries, n_docs),
        segmentations=segmentations,
        readings=readings,
        totals=totals,
        keywords=keywords,
        gains=MappingProxyType(gains),
        topicality=MappingProxyType(topicality),
        history=tuple(search.history),
        lexicon_bits=lex_bits,
        corpus_bits=corpus_bits,
        channel_bits=channel_bits,
        edit_rate=eps,
        _model=model,
    )
