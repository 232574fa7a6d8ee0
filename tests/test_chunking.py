"""MDL chunker: planted languages, the code, the search, Viterbi, the interface."""

from __future__ import annotations

import itertools
import math
from dataclasses import fields

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import gammaln

from keymotion.chunking import ChunkerConfig, ChunkExtraction, extract_keywords_mdl, lstar
from keymotion.datasets import planted_documents, planted_words
from keymotion.documents import compress
from keymotion.errors import InvalidInputError, InvalidTypeError
from keymotion.keywords import Extraction, WordList, extract_keywords, segment

# --------------------------------------------------------------------------- helpers


def spans(segs):
    out, i = set(), 0
    for s in segs:
        out.add((i, i + len(s)))
        i += len(s)
    return out


def token_f(predicted, true):
    """Token F-score: a token is right iff both its boundaries are (standard word-seg F)."""
    tp = n_pred = n_true = 0
    for p, t in zip(predicted, true, strict=True):
        a, b = spans(p), spans(t)
        tp += len(a & b)
        n_pred += len(a)
        n_true += len(b)
    return 2 * tp / (n_pred + n_true)


def multi_words(result):
    return {w for w in result.lexicon if len(w) >= 2}


# --------------------------------------------------------------------------- (a) recovery


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_four_three_letter_words_are_recovered(seed):
    rng = np.random.default_rng(seed)
    words = planted_words(rng, 10, [3, 3, 3, 3])
    docs, tokens, _ = planted_documents(rng, words)
    result = extract_keywords_mdl(docs, criterion="gain")
    assert multi_words(result) == set(words)
    assert set(result.keywords) == set(words)
    assert token_f(result.segmentations, tokens) >= 0.95


@pytest.mark.parametrize("seed", [0, 1])
def test_words_of_lengths_two_to_five_are_recovered(seed):
    rng = np.random.default_rng(100 + seed)
    words = planted_words(rng, 12, [2, 3, 4, 5, 5])
    docs, tokens, _ = planted_documents(rng, words, n_documents=15, n_words=50, n_letters=12)
    result = extract_keywords_mdl(docs, criterion="gain")
    assert set(result.keywords) == set(words)
    assert token_f(result.segmentations, tokens) >= 0.95


@pytest.mark.parametrize("seed", [0, 3])
def test_topical_criterion_drops_words_spread_over_every_document(seed):
    # Three background words ("rest", flicker) in every document at the same rate;
    # each document also repeats one of three motion words.
    rng = np.random.default_rng(seed)
    words = planted_words(rng, 10, [2, 3, 3, 3, 3, 4])
    back, motions = words[:3], words[3:]
    docs, tokens = [], []
    for d in range(18):
        topic = motions[d % 3]
        toks = [topic if rng.random() < 0.25 else back[rng.integers(0, 3)] for _ in range(40)]
        tokens.append(toks)
        docs.append([a for t in toks for a in t])
    result = extract_keywords_mdl(docs)
    assert multi_words(result) == set(words)
    assert set(result.keywords) == set(motions)
    assert max(result.topicality[w] for w in back) <= 0 < min(result.topicality[m] for m in motions)
    assert set(extract_keywords_mdl(docs, criterion="gain").keywords) == set(words)
    assert token_f(result.segmentations, tokens) >= 0.95


# --------------------------------------------------------------------------- (b) robustness


@pytest.fixture(scope="module")
def noisy():
    rng = np.random.default_rng(7)
    words = planted_words(rng, 10, [3, 3, 3, 3])
    docs, tokens, truth = planted_documents(rng, words, edit_rate=0.1)
    return words, docs, tokens, truth, extract_keywords_mdl(docs, criterion="gain")


def test_edited_repetitions_do_not_change_the_keywords(noisy):
    words, docs, tokens, _, result = noisy
    assert set(result.keywords) == set(words)
    assert multi_words(result) == set(words)  # no variant became a word of its own
    assert 0.05 < result.edit_rate < 0.2  # about the planted 10 %
    assert token_f(result.segmentations, tokens) >= 0.95


def test_edited_repetitions_are_found_in_training_and_recognised(noisy):
    words, docs, tokens, truth, result = noisy
    edited = [
        (d, i, tok, w)
        for d in range(len(docs))
        for i, (tok, w) in enumerate(zip(tokens[d], truth[d], strict=True))
        if tok != w
    ]
    assert len(edited) > 50
    found = {w: set(result.occurrence_spans(w)) for w in words}
    starts = [sorted(spans(t)) for t in tokens]
    hits = sum(
        (
            d,
            *starts[d][i],
        )
        in found[w]
        for d, i, _, w in edited
    )
    assert hits >= 0.85 * len(edited)
    # exact occurrences are the clean repetitions only, and read the keyword
    for w in words:
        for d, i in result.occurrences(w):
            assert tuple(docs[d][i : i + len(w)]) == w
    # a repetition on its own, with one edit, is recognised as its keyword
    alone = [result.recognize(tok) == [w] for _, _, tok, w in edited]
    assert sum(alone) >= 0.85 * len(edited)
    plain = sum(result.recognize(tok, tolerant=False) == [w] for _, _, tok, w in edited)
    assert plain < 0.1 * len(edited)  # e.g. 9 inserted before (9, 0, 4)


def test_tolerant_false_keeps_the_plain_code():
    rng = np.random.default_rng(7)
    words = planted_words(rng, 10, [3, 3, 3, 3])
    docs, _, _ = planted_documents(rng, words, edit_rate=0.1)
    plain = extract_keywords_mdl(docs, criterion="gain", tolerant=False)
    assert plain.edit_rate == 0.0 and plain.readings == plain.segmentations
    # without the channel, the frequent variants (a letter dropped) become words
    assert set(words) < set(plain.keywords)


# --------------------------------------------------------------------------- (c) the code


def lstar_ref(n):
    total, x = math.log2(2.865064), math.log2(n)
    while x > 0:
        total += x
        x = math.log2(x)
    return total


def test_lstar_known_values():
    c0 = math.log2(2.865064)
    assert lstar(1) == pytest.approx(c0)
    assert lstar(2) == pytest.approx(c0 + 1)
    assert lstar(4) == pytest.approx(c0 + 2 + 1)
    assert lstar(16) == pytest.approx(c0 + 4 + 2 + 1)
    assert lstar(65536) == pytest.approx(c0 + 16 + 4 + 2 + 1)
    assert lstar(5) == pytest.approx(
        c0 + math.log2(5) + math.log2(math.log2(5)) + math.log2(math.log2(math.log2(5)))
    )
    # a prefix code: Kraft's sum stays below 1
    assert sum(2.0 ** -lstar(n) for n in range(1, 5000)) < 1
    with pytest.raises(InvalidInputError, match="n >= 1"):
        lstar(0)


def reference_dl(result, docs):
    """``L(W) + L(docs | W) + L(edits)`` straight from the module docstring."""
    k = len({a for d in docs for a in d})
    multi = sorted(multi_words(result))
    vm = len(multi)
    lex = lstar_ref(vm + 1) + sum(lstar_ref(len(w) - 1) + len(w) * math.log2(k) for w in multi)
    lex -= math.lgamma(vm + 1) / math.log(2)
    counts: dict[tuple[int, ...], int] = dict.fromkeys(result.lexicon, 0)
    n_multi = edits = 0
    kinds = [0, 0, 0]
    where = 0.0
    for segs, reads in zip(result.segmentations, result.readings, strict=True):
        for s, r in zip(segs, reads, strict=True):
            counts[r] += 1
            if len(r) >= 2:
                n_multi += 1
            if s != r:
                edits += 1
                n = len(r)
                kind = len(s) - n + 1
                kinds[kind] += 1
                where += [math.log2(n), math.log2(n * (k - 1)), math.log2((n - 1) * k)][kind]
    v, n_tok = len(counts), sum(counts.values())
    kt = gammaln(n_tok + v / 2) - gammaln(v / 2)
    kt -= sum(gammaln(c + 0.5) - gammaln(0.5) for c in counts.values())
    corpus = kt / math.log(2)
    flags = (
        gammaln(n_multi + 1) + 2 * gammaln(0.5) - gammaln(edits + 0.5)
        - gammaln(n_multi - edits + 0.5)
    ) / math.log(2)  # fmt: skip
    kind_bits = (
        gammaln(edits + 1.5) - gammaln(1.5) - sum(gammaln(c + 0.5) - gammaln(0.5) for c in kinds)
    ) / math.log(2)
    return lex, corpus, flags + kind_bits + where


@pytest.mark.parametrize(
    "docs",
    [
        [[0, 1, 2, 0, 1, 2, 3], [3, 0, 1, 2, 4, 0, 1, 2], [0, 1, 2, 3, 4]],
        [[1, 2, 1, 2, 1, 2], [2, 1, 2, 1]],
        [[0, 1], [2]],
    ],
)
def test_description_length_matches_a_direct_computation(docs):
    result = extract_keywords_mdl(docs, min_count=1, criterion="gain")
    lex, corpus, channel = reference_dl(result, docs)
    assert result.lexicon_bits == pytest.approx(lex, abs=1e-9)
    assert result.corpus_bits == pytest.approx(corpus, abs=1e-9)
    assert result.channel_bits == pytest.approx(channel, abs=1e-9)
    assert result.description_length == pytest.approx(lex + corpus + channel, abs=1e-9)
    # the search starts from the letters alone
    letters_only = extract_keywords_mdl([[a] for d in docs for a in d])  # nothing to merge
    assert len(letters_only.history) == 1


def test_description_length_matches_with_edited_tokens(noisy):
    _, docs, _, _, result = noisy
    assert any(
        s != r
        for segs, reads in zip(result.segmentations, result.readings, strict=True)
        for s, r in zip(segs, reads, strict=True)
    )
    lex, corpus, channel = reference_dl(result, docs)
    assert result.description_length == pytest.approx(lex + corpus + channel, rel=1e-12)
    assert result.channel_bits == pytest.approx(channel, rel=1e-12)


def test_history_strictly_decreases_from_the_letters():
    rng = np.random.default_rng(4)
    words = planted_words(rng, 8, [2, 3, 4])
    docs, _, _ = planted_documents(
        rng, words, n_documents=10, n_words=40, edit_rate=0.1, n_letters=8
    )
    result = extract_keywords_mdl(docs)
    h = np.array(result.history)
    assert h.size >= 3 and np.all(np.diff(h) < 0)
    # history[0]: every token a letter, V = K words, KT code plus nothing else
    flat = [a for d in docs for a in d]
    k, n = len(set(flat)), len(flat)
    counts = np.bincount(flat)
    letters = lstar_ref(1) + (
        gammaln(n + k / 2) - gammaln(k / 2) - np.sum(gammaln(counts + 0.5) - gammaln(0.5))
    ) / math.log(2)
    assert h[0] == pytest.approx(letters)


def test_gains_are_positive_for_planted_words_and_keywords():
    rng = np.random.default_rng(5)
    words = planted_words(rng, 10, [3, 3, 3, 3])
    docs, _, _ = planted_documents(rng, words)
    result = extract_keywords_mdl(docs, criterion="gain")
    assert all(result.gains[w] > 10 for w in words)
    assert set(result.gains) == multi_words(result)


# --------------------------------------------------------------------------- (d) Viterbi


def brute_force(x, wordlist):
    """Best segmentation by enumeration, SPEC K6/K7 (costs, then ties)."""
    best = None
    n = len(x)
    if n == 0:
        return []
    for cuts in itertools.product([0, 1], repeat=max(n - 1, 0)):
        bounds = [0] + [i + 1 for i, c in enumerate(cuts) if c] + [n]
        segs = [tuple(x[a:b]) for a, b in itertools.pairwise(bounds)]
        score = 0.0
        for s in segs:
            if s in wordlist:
                score += wordlist[s].score
            elif len(s) == 1:
                score += -10000.0
            else:
                break
        else:
            lengths = tuple(len(s) for s in segs)
            key = (score, -len(segs), lengths)
            if best is None or score > best[0][0] + 1e-9:
                best = (key, segs)
            elif abs(score - best[0][0]) <= 1e-9 and (-len(segs), lengths) > best[0][1:]:
                best = (key, segs)
    return best[1]


@pytest.fixture(scope="module")
def small():
    # nested words (2, 3) < (1, 2, 3) < (0, 1, 2, 3) with equal costs: ties matter
    docs = [
        [0, 1, 2, 3, 0, 1, 2, 3, 4, 1, 2, 3, 4, 2, 3],
        [1, 2, 3, 4, 0, 1, 2, 3, 1, 2, 3, 2, 3, 4],
        [2, 3, 4, 1, 2, 3, 0, 1, 2, 3, 4, 2, 3],
    ] * 2
    result = extract_keywords_mdl(docs, min_count=1, criterion="gain")
    assert {(2, 3), (1, 2, 3), (0, 1, 2, 3)} <= set(result.wordlist)
    return result


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(0, 4), min_size=0, max_size=9))
def test_segment_is_the_optimal_segmentation(small, x):
    got = small.segment(x)
    assert got == brute_force(x, small.wordlist)
    assert got == segment(x, small.wordlist)  # the word list is a valid SPEC K6 word list


# --------------------------------------------------------------------------- (e) interface


def test_same_interface_as_extraction(small):
    plain = extract_keywords([[0, 1, 2, 0, 1, 2], [0, 1, 2, 0, 1, 2], [0, 1, 2, 0, 1, 2]], ma=1)
    for name in dir(plain):
        if not name.startswith("_"):
            assert hasattr(small, name), name
    assert {f.name for f in fields(Extraction)} - {"config"} <= {
        f.name for f in fields(ChunkExtraction)
    }
    assert isinstance(small.wordlist, WordList)
    assert small.n_documents == 6 == small.wordlist.n_documents
    assert isinstance(small.totals, tuple) and all(isinstance(t, float) for t in small.totals)
    assert all(t <= 0 for t in small.totals)
    assert isinstance(small.keywords, tuple) and isinstance(small.keyword_set, frozenset)
    assert all(isinstance(k, tuple) and all(type(a) is int for a in k) for k in small.keywords)
    assert all(type(a) is int for segs in small.segmentations for s in segs for a in s)
    assert small.keywords == tuple(sorted(small.keywords, key=lambda g: (-len(g), g)))
    for kw in small.keywords:
        assert small.wordlist[kw].df1 >= 1
        occ = small.occurrences(kw)
        assert occ and all(isinstance(d, int) and isinstance(i, int) for d, i in occ)


def test_pipeline_code_works_unchanged_with_a_chunk_extraction():
    from keymotion.datasets import make_motif_sessions
    from keymotion.interaction import recognize_reaction
    from keymotion.motion import keyword_motion
    from keymotion.pipeline import KeyMotionLearner
    from keymotion.reactions import Trial, collect_evidence

    data = make_motif_sessions(random_state=0)
    learner = KeyMotionLearner(n_states=6, n_iter=10, random_state=0, extractor="mdl")
    learner.fit(data.sessions)
    ex = learner.extraction_
    assert isinstance(ex, ChunkExtraction) and learner.keywords_
    kw = learner.keywords_[0]
    motion = keyword_motion(
        learner.model_.params_, kw, learner.documents_, ex.occurrences(kw), data.sessions
    )
    assert motion.letters == kw and np.all(np.isfinite(motion.trajectory))
    found = recognize_reaction(learner, data.sessions[0])
    assert {o.keyword for o in found} <= set(learner.keywords_)
    trials = [Trial(kw, tuple(dict.fromkeys(o.keyword for o in found)))] * 3
    evidence = collect_evidence(trials)
    assert evidence[kw].n_trials == 3
    assert evidence[kw].n_positive == (3 if found else 0)


# --------------------------------------------------------------------------- (f) contract


def test_deterministic_and_random_state_accepted():
    rng = np.random.default_rng(1)
    docs, _, _ = planted_documents(
        rng, planted_words(rng, 10, [3, 3, 4]), n_documents=8, edit_rate=0.1
    )
    a = extract_keywords_mdl(docs, random_state=0)
    b = extract_keywords_mdl(docs, random_state=0)
    c = extract_keywords_mdl(docs, random_state=np.random.default_rng(5))
    for other in (b, c):
        assert a.keywords == other.keywords and a.history == other.history
        assert a.segmentations == other.segmentations and a.readings == other.readings
        assert a.wordlist == other.wordlist


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"min_count": 0}, InvalidInputError, "min_count must be >= 1, got 0"),
        ({"min_count": 2.5}, InvalidTypeError, "min_count must be an integer.*2.5"),
        ({"max_length": 1}, InvalidInputError, "max_length must be None or >= 2, got 1"),
        ({"max_length": "3"}, InvalidTypeError, "max_length.*'3'"),
        ({"criterion": "adapt"}, InvalidInputError, "'topical' or 'gain', got 'adapt'"),
        ({"tolerant": "yes"}, InvalidTypeError, "tolerant must be True or False, got 'yes'"),
        ({"phrases": 1}, InvalidTypeError, "phrases must be True or False, got 1"),
        ({"shift": "on"}, InvalidTypeError, "shift must be True or False, got 'on'"),
        ({"random_state": "seed"}, InvalidTypeError, "random_state.*'seed'"),
        ({"random_state": -1}, InvalidInputError, "random_state.*-1"),
        ({"config": {"min_count": 2}}, InvalidTypeError, "config must be a ChunkerConfig"),
        ({"config": ChunkerConfig(), "min_count": 3}, InvalidInputError, "either config"),
    ],
)
def test_bad_settings_are_named(kwargs, error, match):
    with pytest.raises(error, match=match):
        extract_keywords_mdl([[0, 1, 0, 1]], **kwargs)


@pytest.mark.parametrize(
    ("docs", "error", "match"),
    [
        ([], InvalidInputError, "documents is empty.*at least one document"),
        ([[0, 1.5, 2]], InvalidTypeError, r"documents\[0\].*1.5"),
        ([[0, 1], "012"], InvalidTypeError, r"documents\[1\] is a str"),
        ([[0, 1], [2, -1]], InvalidInputError, r"documents\[1\] has the negative letter -1"),
        ([0, 1, 2], InvalidTypeError, r"documents\[0\]"),
        ("0120", InvalidTypeError, "Wrap a single document in a list"),
    ],
)
def test_bad_documents_are_named(docs, error, match):
    with pytest.raises(error, match=match):
        extract_keywords_mdl(docs)


def test_bad_letters_in_recognition(small):
    with pytest.raises(InvalidTypeError, match="0.5"):
        small.recognize([0, 0.5])
    assert small.segment([9, 9]) == [(9,), (9,)]  # unseen letters are single segments


def test_degenerate_corpora():
    empty = extract_keywords_mdl([[], []])
    assert empty.keywords == () and empty.segmentations == [[], []] and empty.totals == (0.0, 0.0)
    one = extract_keywords_mdl([[3]])
    assert one.lexicon == ((3,),) and one.segment([3, 4]) == [(3,), (4,)]
    doc = compress([0, 0, 1, 1, 2] * 8)  # Document objects are accepted
    assert extract_keywords_mdl([doc], criterion="gain").keywords == ((0, 1, 2),)


# --------------------------------------------------------------------------- (g) invariants


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.lists(st.integers(0, 4), max_size=25), min_size=1, max_size=4),
    st.sampled_from(["topical", "gain"]),
    st.booleans(),
    st.booleans(),
    st.booleans(),
)
def test_segmentations_concatenate_back_and_the_code_only_shrinks(
    docs, criterion, tolerant, phrases, shift
):
    result = extract_keywords_mdl(
        docs, criterion=criterion, tolerant=tolerant, min_count=1, phrases=phrases, shift=shift
    )
    for d, segs, reads in zip(docs, result.segmentations, result.readings, strict=True):
        assert [a for s in segs for a in s] == d
        assert len(reads) == len(segs)
        assert all(r in result.wordlist for r in reads)
        assert [a for s in result.segment(d) for a in s] == d
    assert np.all(np.diff(result.history) < 0)
    assert result.description_length == pytest.approx(
        result.lexicon_bits + result.corpus_bits + result.channel_bits
    )
    assert result.keyword_set <= multi_words(result)
    for kw in result.keywords:
        assert result.occurrences(kw) and result.gains[kw] > 0


@settings(max_examples=40, deadline=None)
@given(st.lists(st.lists(st.integers(0, 4), max_size=30), min_size=1, max_size=4))
def test_shifting_never_lengthens_the_plain_code(docs):
    # Without edited tokens the search with shifts is the plain one until its first
    # accepted shift, which lowers DL, and every later step lowers it further.
    plain = extract_keywords_mdl(docs, criterion="gain", tolerant=False, min_count=1)
    shifted = extract_keywords_mdl(docs, criterion="gain", tolerant=False, min_count=1, shift=True)
    n = len(plain.history)
    assert shifted.history[:n] == plain.history
    assert shifted.description_length <= plain.description_length
    capped = extract_keywords_mdl(docs, criterion="gain", min_count=1, max_length=3, shift=True)
    assert all(len(w) <= 3 for w in capped.lexicon)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.lists(st.integers(0, 5), max_size=30), min_size=1, max_size=4),
    st.permutations(range(6)),
    st.booleans(),
    st.booleans(),
)
def test_renaming_the_letters_renames_the_result(docs, perm, tolerant, phrases):
    # The search breaks ties between equally good steps, and a tie-break by letter value
    # would let the names of the hidden states (arbitrary after EM) change the keywords.
    name = [7 * p + 3 for p in perm]  # a bijection onto other, unsorted letter values
    renamed = [[name[a] for a in d] for d in docs]
    cfg = {"min_count": 1, "tolerant": tolerant, "phrases": phrases, "criterion": "gain"}
    a = extract_keywords_mdl(docs, **cfg)
    b = extract_keywords_mdl(renamed, **cfg)

    def rename(word):
        return tuple(name[c] for c in word)

    assert b.history == a.history
    assert b.keyword_set == {rename(w) for w in a.keywords}
    assert b.segmentations == [[rename(s) for s in segs] for segs in a.segmentations]
    assert b.readings == [[rename(r) for r in reads] for reads in a.readings]
    assert dict(b.gains) == {rename(w): g for w, g in a.gains.items()}
    probe = [c for d in docs[::-1] for c in d]
    assert b.recognize([name[c] for c in probe]) == [rename(w) for w in a.recognize(probe)]


def _repeated_motion_corpus(rng):
    """Topic documents that repeat one motion between rests, and mixed ones.

    The motion ``0 6 4 5 0 2 1 8 3`` has the rest letter ``5`` inside (a pause at a
    corner), as the tutor's triangle reads; ``5`` also separates the motions.
    """
    motion, others = [0, 6, 4, 5, 0, 2, 1, 8, 3], [[7, 9], [2, 7], [9, 1, 7]]
    docs = []
    for _ in range(4):
        docs.append([5] + [a for _ in range(int(rng.integers(5, 10))) for a in [*motion, 5]])
    for _ in range(6):
        doc = [5]
        for _ in range(10):
            doc += (motion if rng.random() < 0.2 else others[int(rng.integers(3))]) + [5]
        docs.append(doc)
    return motion, docs


@pytest.mark.parametrize("seed", [0, 2, 3])
def test_shifting_finds_a_shorter_code_for_a_motion_repeated_between_rests(seed):
    motion, docs = _repeated_motion_corpus(np.random.default_rng(seed))
    plain = extract_keywords_mdl(docs, criterion="gain", tolerant=False)
    shifted = extract_keywords_mdl(docs, criterion="gain", tolerant=False, shift=True)
    # Found by trying seeds: here merging alone stops at a code that moving words
    # along their cycles shortens by tens of bits.
    assert shifted.description_length < plain.description_length - 20
    assert np.all(np.diff(shifted.history) < 0)
    # The motion stays one keyword (with a rest letter at one end), and every one
    # of its repetitions, in a run or alone, is read as it.
    (word,) = [k for k in shifted.keywords if len(k) == len(motion) + 1]
    assert word in ((5, *motion), (*motion, 5))
    n_motions = sum(
        d[i : i + len(motion)] == motion for d in docs for i in range(len(d) - len(motion) + 1)
    )
    assert len(shifted.occurrences(word)) == n_motions


def test_planted_language_generator():
    rng = np.random.default_rng(3)
    words = planted_words(rng, 6, [2, 3, 4])
    assert [len(w) for w in words] == [2, 3, 4] and len(set(words)) == 3
    assert all(a != b for w in words for a, b in itertools.pairwise(w))
    docs, tokens, truth = planted_documents(rng, words, 5, 40, edit_rate=0.5, n_letters=6)
    for doc, toks, tr in zip(docs, tokens, truth, strict=True):
        assert doc == [a for t in toks for a in t] and len(toks) == 40
        for t, w in zip(toks, tr, strict=True):
            assert w in words and abs(len(t) - len(w)) <= 1
            if t != w:  # one letter dropped or inserted, never the first
                long, short = (t, w) if len(t) > len(w) else (w, t)
                assert any(long[:i] + long[i + 1 :] == short for i in range(1, len(long)))
    assert any(
        t != w
        for toks, tr in zip(tokens, truth, strict=True)
        for t, w in zip(toks, tr, strict=True)
    )
    with pytest.raises(InvalidInputError, match="n_letters >= 2"):
        planted_words(rng, 1, [2])
    with pytest.raises(InvalidInputError, match="edit_rate"):
        planted_documents(rng, words, edit_rate=1.5)


# --------------------------------------------------------------------------- (h) phrases


def two_level_language(seed, edit_rate=0.0, extra=()):
    """Four motions made of five shared three-letter strokes (and ``extra`` words)."""
    rng = np.random.default_rng(seed)
    s = planted_words(rng, 12, [3, 3, 3, 3, 3])
    motions = [s[0] + s[1], s[0] + s[2] + s[1], s[3] + s[2], s[4] + s[3] + s[0]]
    words = motions + [s[i] for i in extra]
    docs, tokens, _ = planted_documents(
        rng, words, n_documents=20, n_words=40, edit_rate=edit_rate, n_letters=12
    )
    return s, motions, docs, tokens


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_phrases_recover_motions_made_of_shared_strokes(seed):
    # Words capped at 3 letters: the first search can only find the strokes, so whatever
    # finds the motions is the second one.
    strokes, motions, docs, tokens = two_level_language(seed)
    words = extract_keywords_mdl(docs, criterion="gain", max_length=3)
    assert token_f(words.segmentations, tokens) < 0.5  # strokes, not motions
    result = extract_keywords_mdl(docs, criterion="gain", max_length=3, phrases=True)
    assert set(result.keywords) == set(motions)  # no stroke: each lies inside motions only
    assert token_f(result.segmentations, tokens) >= 0.95
    assert result.phrase_level is not None
    assert set(result.phrase_words) == set(words.lexicon)
    for m in motions:
        assert result.occurrences(m) and result.gains[m] > 0
        assert all(tuple(docs[d][i : i + len(m)]) == m for d, i in result.occurrences(m))
        assert result.wordlist[m].df1 == sum(any(t == m for t in toks) for toks in tokens)
        # letters never seen in training do not break a phrase (the first level may read
        # one as an edit of the neighbouring stroke) nor join it to another phrase
        ((kw, a, b),) = result.recognize_spans([99, *m, 98])
        assert kw == m and a <= 1 and 1 + len(m) <= b <= 2 + len(m)


@pytest.mark.parametrize("seed", [0, 1])
def test_phrases_tolerate_an_edited_stroke(seed):
    strokes, motions, docs, tokens = two_level_language(seed, edit_rate=0.1)
    result = extract_keywords_mdl(docs, criterion="gain", max_length=3, phrases=True)
    assert set(motions) <= set(result.keywords)
    assert token_f(result.segmentations, tokens) >= 0.95
    # a motion with a letter dropped from its middle stroke is still read as the motion
    # (unless that variant is frequent enough to be a phrase of its own)
    variants = 0
    for m in motions:
        assert result.recognize(m) == [m]
        edited = m[:4] + m[5:]
        if edited in result.keyword_set:
            variants += 1
            continue
        assert result.recognize(edited) == [m]
        assert result.recognize(edited, tolerant=False) != [m]
        spans = result.recognize_spans(list(m) + list(edited))
        assert spans == [(m, 0, len(m)), (m, len(m), 2 * len(m) - 1)]
    assert variants <= 1


def test_a_stroke_mostly_done_alone_stays_a_keyword():
    # stroke 3 is also a frequent word of its own (3 of 7 draws); stroke 0 only inside motions
    strokes, motions, docs, tokens = two_level_language(1, extra=(3, 3, 3))
    result = extract_keywords_mdl(docs, criterion="gain", max_length=3, phrases=True)
    assert strokes[3] in result.keywords and strokes[0] not in result.keywords
    assert set(motions) <= set(result.keywords)
    found = result.recognize(list(strokes[3]) + list(motions[0]))
    assert found == [strokes[3], motions[0]]


def test_runs_of_one_unit_are_not_phrases():
    from keymotion.chunking import _periodic

    assert _periodic((1, 1)) and _periodic((1, 2, 1, 2)) and _periodic((1, 2, 3) * 3)
    assert not _periodic((1, 2)) and not _periodic((1, 2, 1)) and not _periodic((1, 2, 2, 1))
    # every document repeats one motion of two strokes: the repetition runs the second
    # search finds are not keywords
    rng = np.random.default_rng(4)
    s = planted_words(rng, 10, [3, 3, 3, 3])
    docs = [list(s[0] + s[1]) * 15 + list(s[2] + s[3]) * 15 for _ in range(6)]
    result = extract_keywords_mdl(docs, criterion="gain", max_length=3, phrases=True)
    assert result.keywords and all(len(k) <= 6 for k in result.keywords)


def test_phrases_off_is_the_first_search():
    _, _, docs, _ = two_level_language(2, edit_rate=0.1)
    a = extract_keywords_mdl(docs, criterion="gain")
    b = extract_keywords_mdl(docs, criterion="gain", phrases=False)
    assert b.phrase_level is None and b.phrase_words == ()
    assert a.keywords == b.keywords and a.segmentations == b.segmentations
    c = extract_keywords_mdl(docs, config=ChunkerConfig(criterion="gain", phrases=True))
    assert c.history == a.history and c.lexicon_bits == a.lexicon_bits  # the first search's
    assert set(a.wordlist) <= set(c.wordlist)
