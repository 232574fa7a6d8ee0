"""Time the MDL chunker against Umemura's extractor on planted languages.

Run ``python benchmarks/bench_chunking.py [--sizes 100000 1000000]``.
Prints a Markdown table: corpus, letters, extractor, seconds, the multi-letter
words of the lexicon (MDL) or the listed n-grams of length >= 2 (Umemura),
whether the planted words are exactly the keywords found with
``criterion="gain"`` (MDL) and the token F-score of the training
segmentations against the planted words.

Corpora (seeded), documents of 300 words written without breaks:

``4x3``
    Four three-letter words over 10 letters, drawn uniformly.
``2-5``
    Five words of lengths 2, 3, 4, 5, 5 over 12 letters.
``4x3+edits``
    As ``4x3``, with one letter inserted (unlike its neighbours) or dropped inside 10 % of the
    repetitions (a token is right if the chunker's token covers exactly the
    edited repetition).

``MDL + phrases`` adds the second search over the words (``phrases=True``); on
these one-level languages it should find no phrase and change nothing, so its
row shows what the second search costs.

Umemura's extractor runs with the paper's settings; it is not meant to
segment a corpus into its words (its word list holds every n-gram repeated in
more than ``MA`` documents), so its token F mostly shows how different the two
segmentations are. Timings include numba warm-up only for the first call,
which is made on a tiny corpus before timing.
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

from keymotion.chunking import extract_keywords_mdl
from keymotion.datasets import planted_documents, planted_words
from keymotion.keywords import extract_keywords

WORDS_PER_DOC = 300


def corpus(name: str, n_letters: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    k = 12 if name == "2-5" else 10
    words = planted_words(rng, k, [2, 3, 4, 5, 5] if name == "2-5" else [3, 3, 3, 3])
    edit_rate = 0.1 if name.endswith("edits") else 0.0
    mean_len = float(np.mean([len(w) for w in words]))
    n_docs = max(1, round(n_letters / (mean_len * WORDS_PER_DOC)))
    docs, tokens, _ = planted_documents(rng, words, n_docs, WORDS_PER_DOC, edit_rate, k)
    return words, docs, [[len(t) for t in toks] for toks in tokens]


def token_f(segmentations, true_lengths) -> float:
    tp = n_pred = n_true = 0
    for segs, lengths in zip(segmentations, true_lengths, strict=True):
        a = set(itertools.pairwise(np.cumsum([0] + [len(s) for s in segs]).tolist()))
        b = set(itertools.pairwise(np.cumsum([0, *lengths]).tolist()))
        tp += len(a & b)
        n_pred += len(a)
        n_true += len(b)
    return 2 * tp / (n_pred + n_true)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000])
    parser.add_argument("--corpora", nargs="+", default=["4x3", "2-5", "4x3+edits"])
    args = parser.parse_args()

    warm = [[0, 1, 2, 0, 1, 2, 3, 0, 1, 2]] * 4
    extract_keywords_mdl(warm)
    extract_keywords(warm)

    print("| corpus | letters | documents | extractor | s | multi-letter words | "
          "planted = keywords | token F |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    for name, size in itertools.product(args.corpora, args.sizes):
        words, docs, lengths = corpus(name, size)
        n = sum(map(len, docs))
        t = time.perf_counter()
        mdl = extract_keywords_mdl(docs, criterion="gain")
        t_mdl = time.perf_counter() - t
        n_multi = sum(len(w) >= 2 for w in mdl.wordlist)
        ok = set(mdl.keywords) == set(words)
        f = token_f(mdl.segmentations, lengths)
        print(f"| {name} | {n:,} | {len(docs)} | MDL | {t_mdl:.2f} | {n_multi} | {ok} | {f:.3f} |")
        t = time.perf_counter()
        phrases = extract_keywords_mdl(docs, criterion="gain", phrases=True)
        t_phr = time.perf_counter() - t
        n_multi = sum(len(w) >= 2 for w in phrases.wordlist)
        ok = set(phrases.keywords) == set(words)
        f = token_f(phrases.segmentations, lengths)
        print(
            f"| {name} | {n:,} | {len(docs)} | MDL + phrases | {t_phr:.2f} | {n_multi} | {ok} "
            f"| {f:.3f} |"
        )
        t = time.perf_counter()
        ume = extract_keywords(docs)
        t_ume = time.perf_counter() - t
        n_multi = sum(len(w) >= 2 for w in ume.wordlist)
        f = token_f(ume.segmentations, lengths)
        ok = set(ume.keywords) == set(words)
        print(
            f"| {name} | {n:,} | {len(docs)} | Umemura | {t_ume:.2f} | {n_multi} | {ok} | {f:.3f} |"
        )


if __name__ == "__main__":
    main()
