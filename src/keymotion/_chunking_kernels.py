"""Compiled inner loops of the MDL chunker (numba).

Everything here is a pure function over arrays; :mod:`keymotion.chunking`
wires it and documents the code they count in bits. The documents are one
array of letter (or token) codes with ``bounds`` (``bounds[d]:bounds[d+1]`` is
document ``d``); a segmentation is an array of word ids with their start
letters. Compiled code is cached on disk (``cache=True``), so only the first
process on a machine pays the compile time.

- :func:`_count_pairs` and :func:`_apply_merges`: the pair counts and merges of
  the search's bottom-up proposals;
- :func:`_dp` and :func:`_segment_all`: Viterbi segmentation into lexicon
  words, least summed word cost;
- :func:`_gains`: the description-length gain of each word;
- :func:`_doc_freqs`: every word's ``DF_1`` and ``DF_2`` (SPEC K1-K2);
- :func:`_one_edit` and :func:`_segment_tolerant`: the segmentation that also
  reads a keyword with one letter inserted, dropped or substituted.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from ._types import FloatArray, IntArray

_LOG2_C0 = math.log2(2.865064)
_LN2 = math.log(2.0)
_BIG = 1 << 62


@numba.njit(cache=True)
def _lstar(n: int) -> float:  # pragma: no cover - compiled
    total = _LOG2_C0
    x = math.log2(n)
    while x > 0.0:
        total += x
        x = math.log2(x)
    return total


@numba.njit(inline="always")
def _hash(key: int) -> int:  # pragma: no cover - compiled
    x = np.uint64(key) * np.uint64(11400714819323198485)
    return np.int64(x >> np.uint64(20))  # type: ignore[return-value]


@numba.njit(cache=True)
def _count_pairs(tok: IntArray, bounds: IntArray) -> tuple[IntArray, IntArray]:  # pragma: no cover
    """Adjacent token pairs ``(a << 32) | b`` within documents and their counts.

    A run of ``r`` equal tokens holds ``r // 2`` pairs of itself (they do not
    overlap), the number a left-to-right merge would replace.
    """
    n = tok.size
    cap = 16
    while cap < 2 * n:
        cap *= 2
    mask = cap - 1
    hk = np.full(cap, -1, np.int64)
    hv = np.zeros(cap, np.int64)
    used = 0
    for d in range(bounds.size - 1):
        last_self = -2
        for j in range(bounds[d], bounds[d + 1] - 1):
            a = tok[j]
            b = tok[j + 1]
            if a == b:
                if last_self == j - 1:
                    last_self = -2
                    continue
                last_self = j
            key = (a << 32) | b
            h = _hash(key) & mask
            while True:
                if hk[h] == key:
                    hv[h] += 1
                    break
                if hk[h] == -1:
                    hk[h] = key
                    hv[h] = 1
                    used += 1
                    break
                h = (h + 1) & mask
    keys = np.empty(used, np.int64)
    vals = np.empty(used, np.int64)
    m = 0
    for h in range(cap):
        if hk[h] != -1:
            keys[m] = hk[h]
            vals[m] = hv[h]
            m += 1
    order = np.argsort(keys)
    return keys[order], vals[order]


@numba.njit(cache=True)
def _apply_merges(
    tok: IntArray, pos: IntArray, bounds: IntArray, sel_keys: IntArray, sel_new: IntArray
) -> tuple[IntArray, IntArray, IntArray]:  # pragma: no cover - compiled
    """Replace every selected pair (sorted keys) by its new token, left to right."""
    n = tok.size
    out_t = np.empty(n, np.int64)
    out_p = np.empty(n, np.int64)
    out_b = np.zeros(bounds.size, np.int64)
    m = 0
    for d in range(bounds.size - 1):
        j = bounds[d]
        e = bounds[d + 1]
        while j < e:
            if j + 1 < e:
                key = (tok[j] << 32) | tok[j + 1]
                q = np.searchsorted(sel_keys, key)
                if q < sel_keys.size and sel_keys[q] == key:
                    out_t[m] = sel_new[q]
                    out_p[m] = pos[j]
                    m += 1
                    j += 2
                    continue
            out_t[m] = tok[j]
            out_p[m] = pos[j]
            m += 1
            j += 1
        out_b[d + 1] = m
    return out_t[:m].copy(), out_p[:m].copy(), out_b


@numba.njit(cache=True)
def _dp(
    codes: IntArray,
    s: int,
    e: int,
    keys: IntArray,
    wid: IntArray,
    offsets: IntArray,
    k: int,
    cost: FloatArray,
    banned: int,
    tol: float,
    best: FloatArray,
    nseg: IntArray,
    choice: IntArray,
    chwid: IntArray,
    cand_len: IntArray,
    cand_cost: FloatArray,
    cand_wid: IntArray,
) -> None:  # pragma: no cover - compiled
    """Backward Viterbi over ``codes[s:e]`` minimising the summed word costs.

    Fills ``best`` (least cost of each suffix), ``nseg`` (segments of the chosen
    suffix segmentation), ``choice`` (length of the segment chosen at each
    position) and ``chwid`` (its word id, -1 for an unknown letter). Ties
    within ``tol`` go to fewer segments, then to the longer first segment,
    as SPEC K7.
    """
    nlev = offsets.size - 1
    for i in range(e - 1, s - 1, -1):
        m = 0
        node = 0
        for n in range(1, min(nlev, e - i) + 1):
            c = codes[i + n - 1]
            if c < 0:
                break
            key = node * k + c
            lo = offsets[n - 1]
            hi = offsets[n]
            j = lo + np.searchsorted(keys[lo:hi], key)
            if j >= hi or keys[j] != key:
                break
            node = j - lo
            w = wid[j]
            if w >= 0 and w != banned:
                cand_len[m] = n
                cand_cost[m] = cost[w]
                cand_wid[m] = w
                m += 1
        if m == 0 or cand_len[0] != 1:
            cand_len[m] = 1
            cand_cost[m] = 10000.0
            cand_wid[m] = -1
            m += 1
        mn = np.inf
        for c in range(m):
            j = i + cand_len[c]
            t = cand_cost[c] + (best[j] if j < e else 0.0)
            if t < mn:
                mn = t
        bl = 0
        bn = _BIG
        bw = -1
        for c in range(m):
            ln = cand_len[c]
            j = i + ln
            if cand_cost[c] + (best[j] if j < e else 0.0) <= mn + tol:
                ns = 1 + (nseg[j] if j < e else 0)
                if ns < bn or (ns == bn and ln > bl):
                    bn = ns
                    bl = ln
                    bw = cand_wid[c]
        best[i] = mn
        nseg[i] = bn
        choice[i] = bl
        chwid[i] = bw


@numba.njit(cache=True)
def _segment_all(
    codes: IntArray,
    starts: IntArray,
    stops: IntArray,
    keys: IntArray,
    wid: IntArray,
    offsets: IntArray,
    k: int,
    cost: FloatArray,
    tol: float,
) -> tuple[IntArray, IntArray, IntArray]:  # pragma: no cover - compiled
    """Viterbi-segment every document; tokens (word ids), their start letters, bounds."""
    size = codes.size
    best = np.zeros(size)
    nseg = np.zeros(size, np.int64)
    choice = np.zeros(size, np.int64)
    chwid = np.zeros(size, np.int64)
    nlev = offsets.size - 1
    cl = np.zeros(nlev + 2, np.int64)
    cc = np.zeros(nlev + 2)
    cw = np.zeros(nlev + 2, np.int64)
    tok = np.empty(size, np.int64)
    pos = np.empty(size, np.int64)
    bounds = np.zeros(starts.size + 1, np.int64)
    nt = 0
    for d in range(starts.size):
        s = starts[d]
        e = stops[d]
        _dp(
            codes, s, e, keys, wid, offsets, k, cost, -1, tol, best, nseg, choice, chwid,
            cl, cc, cw,
        )  # fmt: skip
        i = s
        while i < e:
            tok[nt] = chwid[i]
            pos[nt] = i
            nt += 1
            i += choice[i]
        bounds[d + 1] = nt
    return tok[:nt].copy(), pos[:nt].copy(), bounds


@numba.njit(cache=True)
def _gains(
    codes: IntArray,
    tok: IntArray,
    pos: IntArray,
    tok_doc: IntArray,
    bounds: IntArray,
    wlen: IntArray,
    counts: IntArray,
    evaluate: IntArray,
    occ: IntArray,
    occ_start: IntArray,
    keys: IntArray,
    wid: IntArray,
    offsets: IntArray,
    k: int,
    cost: FloatArray,
    wcost: FloatArray,
    n_alive: int,
    n_multi: int,
    n_multi_tok: int,
    tol: float,
) -> FloatArray:  # pragma: no cover - compiled
    """Description-length gain (bits) of each word in ``evaluate``.

    The code is the one of :mod:`keymotion.chunking`'s docstring.

    Every occurrence of the word is re-segmented together with its neighbouring
    tokens, the word banned; the change of the code (KT corpus code, flags of
    the multi-letter tokens, lexicon) is exact for that segmentation. No token
    is edited here (the search's first phase).
    """
    size = codes.size
    best = np.zeros(size)
    nseg = np.zeros(size, np.int64)
    choice = np.zeros(size, np.int64)
    chwid = np.zeros(size, np.int64)
    nlev = offsets.size - 1
    cl = np.zeros(nlev + 2, np.int64)
    cc = np.zeros(nlev + 2)
    cw = np.zeros(nlev + 2, np.int64)
    delta = np.zeros(counts.size, np.int64)
    mark = np.zeros(counts.size, np.bool_)
    touched = np.empty(counts.size, np.int64)
    out = np.zeros(evaluate.size)
    n_tok = tok.size
    v = n_alive
    base = math.lgamma(n_tok + v / 2.0) - math.lgamma(v / 2.0)
    lex = -_lstar(n_multi + 1) + _lstar(n_multi) + math.log2(n_multi)
    flags = _flag0(n_multi_tok)
    for q in range(evaluate.size):
        w = evaluate[q]
        nt = 0
        dn = 0
        dm = 0
        a = occ_start[w]
        b = occ_start[w + 1]
        r = a
        while r < b:
            j = occ[r]
            d = tok_doc[j]
            j0 = max(j - 1, bounds[d])
            j1 = min(j + 1, bounds[d + 1] - 1)
            while r + 1 < b and tok_doc[occ[r + 1]] == d and occ[r + 1] - 1 <= j1:
                r += 1
                j1 = min(occ[r] + 1, bounds[d + 1] - 1)
            r += 1
            s = pos[j0]
            e = pos[j1] + wlen[tok[j1]]
            _dp(
                codes,
                s,
                e,
                keys,
                wid,
                offsets,
                k,
                cost,
                w,
                tol,
                best,
                nseg,
                choice,
                chwid,
                cl,
                cc,
                cw,
            )
            for jj in range(j0, j1 + 1):
                x = tok[jj]
                if not mark[x]:
                    mark[x] = True
                    touched[nt] = x
                    nt += 1
                delta[x] -= 1
                dn -= 1
                if x >= k:
                    dm -= 1
            i = s
            while i < e:
                x = chwid[i]
                if not mark[x]:
                    mark[x] = True
                    touched[nt] = x
                    nt += 1
                delta[x] += 1
                dn += 1
                if x >= k:
                    dm += 1
                i += choice[i]
        change = 0.0
        for t in range(nt):
            x = touched[t]
            if delta[x] != 0:
                change += math.lgamma(counts[x] + delta[x] + 0.5) - math.lgamma(counts[x] + 0.5)
            delta[x] = 0
            mark[x] = False
        v2 = v - 1
        corpus = math.lgamma(n_tok + dn + v2 / 2.0) - math.lgamma(v2 / 2.0) - base - change
        out[q] = corpus / _LN2 + lex - wcost[w] + _flag0(n_multi_tok + dm) - flags
    return out


@numba.njit(cache=True)
def _flag0(m: int) -> float:  # pragma: no cover - compiled
    """``keymotion.chunking._flag_bits`` with no edited token.

    ``log2 [G(m + 1) sqrt(pi) / G(m + 1/2)]``.
    """
    if m <= 0:
        return 0.0
    return (math.lgamma(m + 1.0) - math.lgamma(m + 0.5) + math.lgamma(0.5)) / _LN2


@numba.njit(cache=True)
def _doc_freqs(
    codes: IntArray,
    starts: IntArray,
    stops: IntArray,
    keys: IntArray,
    wid: IntArray,
    offsets: IntArray,
    k: int,
    n_words: int,
) -> tuple[IntArray, IntArray]:  # pragma: no cover - compiled
    """``DF_1``, ``DF_2`` of every trie word over the documents (SPEC K1–K2, overlaps)."""
    df1 = np.zeros(n_words, np.int64)
    df2 = np.zeros(n_words, np.int64)
    cnt = np.zeros(n_words, np.int64)
    touched = np.empty(n_words, np.int64)
    nlev = offsets.size - 1
    for d in range(starts.size):
        nt = 0
        e = stops[d]
        for i in range(starts[d], e):
            node = 0
            for n in range(1, min(nlev, e - i) + 1):
                c = codes[i + n - 1]
                key = node * k + c
                lo = offsets[n - 1]
                hi = offsets[n]
                j = lo + np.searchsorted(keys[lo:hi], key)
                if j >= hi or keys[j] != key:
                    break
                node = j - lo
                w = wid[j]
                if w >= 0:
                    if cnt[w] == 0:
                        touched[nt] = w
                        nt += 1
                    cnt[w] += 1
        for t in range(nt):
            w = touched[t]
            df1[w] += 1
            if cnt[w] >= 2:
                df2[w] += 1
            cnt[w] = 0
    return df1, df2


@numba.njit(cache=True)
def _one_edit(  # pragma: no cover - compiled
    codes: IntArray, i: int, span: int, kw: IntArray, a: int, n: int
) -> bool:
    """Whether ``codes[i:i+span]`` is ``kw[a:a+n]`` with exactly one edit."""
    if span == n:
        mism = 0
        for t in range(n):
            if codes[i + t] != kw[a + t]:
                mism += 1
                if mism > 1:
                    return False
        return mism == 1
    if span == n - 1:  # one letter of the keyword dropped
        t = 0
        while t < span and codes[i + t] == kw[a + t]:
            t += 1
        for u in range(t, span):
            if codes[i + u] != kw[a + u + 1]:
                return False
        return True
    if span == n + 1:  # one letter inserted between two letters of the keyword
        t = 0
        while t < n and codes[i + t] == kw[a + t]:
            t += 1
        for p in range(1, min(t, n - 1) + 1):  # codes[:p] == kw[:p]; is codes[p+1:] == kw[p:]?
            ok = True
            for u in range(p, n):
                if codes[i + u + 1] != kw[a + u]:
                    ok = False
                    break
            if ok:
                return True
        return False
    return False


@numba.njit(cache=True)
def _segment_tolerant(
    codes: IntArray,
    starts: IntArray,
    stops: IntArray,
    keys: IntArray,
    wid: IntArray,
    offsets: IntArray,
    k: int,
    cost: FloatArray,
    kw_codes: IntArray,
    kw_off: IntArray,
    kw_wid: IntArray,
    kw_edit_cost: FloatArray,
    by_letter: IntArray,
    by_letter_off: IntArray,
    tol: float,
) -> tuple[IntArray, IntArray, IntArray, IntArray, npt.NDArray[np.bool_]]:  # pragma: no cover
    """Viterbi with edited keyword readings (:mod:`keymotion.chunking`'s docstring, "Noise").

    Returns tokens (word ids; an edited reading carries its keyword's id), their
    start letters, lengths, document bounds and whether each is edited.
    ``by_letter`` lists, per letter code, the keywords whose first or second
    letter it is: an edited reading starting at ``i`` must start with the
    keyword's first or second letter or have it second.
    """
    size = codes.size
    best = np.zeros(size)
    nseg = np.zeros(size, np.int64)
    choice = np.zeros(size, np.int64)
    chwid = np.zeros(size, np.int64)
    chedit = np.zeros(size, np.bool_)
    nlev = offsets.size - 1
    max_kw = 0
    for q in range(kw_wid.size):
        max_kw = max(max_kw, kw_off[q + 1] - kw_off[q])
    ncand = nlev + 3 * (kw_wid.size * 2 + 1) + 2
    cl = np.zeros(ncand, np.int64)
    cc = np.zeros(ncand)
    cw = np.zeros(ncand, np.int64)
    ce = np.zeros(ncand, np.bool_)
    tok = np.empty(size, np.int64)
    pos = np.empty(size, np.int64)
    lens = np.empty(size, np.int64)
    edited = np.empty(size, np.bool_)
    bounds = np.zeros(starts.size + 1, np.int64)
    seen = np.full(kw_wid.size, -1, np.int64)
    nt = 0
    for d in range(starts.size):
        s = starts[d]
        e = stops[d]
        for i in range(e - 1, s - 1, -1):
            m = 0
            node = 0
            for n in range(1, min(nlev, e - i) + 1):
                c = codes[i + n - 1]
                if c < 0:
                    break
                key = node * k + c
                lo = offsets[n - 1]
                hi = offsets[n]
                j = lo + np.searchsorted(keys[lo:hi], key)
                if j >= hi or keys[j] != key:
                    break
                node = j - lo
                w = wid[j]
                if w >= 0:
                    cl[m] = n
                    cc[m] = cost[w]
                    cw[m] = w
                    ce[m] = False
                    m += 1
            if m == 0 or cl[0] != 1:
                cl[m] = 1
                cc[m] = 10000.0
                cw[m] = -1
                ce[m] = False
                m += 1
            for first in range(2):
                if i + first >= e:
                    break
                c = codes[i + first]
                if c < 0:
                    continue
                for r in range(by_letter_off[c], by_letter_off[c + 1]):
                    q = by_letter[r]
                    if seen[q] == i:
                        continue
                    seen[q] = i
                    a = kw_off[q]
                    n = kw_off[q + 1] - a
                    for span in range(max(2, n - 1), n + 2):
                        if i + span > e:
                            break
                        if _one_edit(codes, i, span, kw_codes, a, n):
                            cl[m] = span
                            cc[m] = kw_edit_cost[q, span - n + 1]
                            cw[m] = kw_wid[q]
                            ce[m] = True
                            m += 1
            mn = np.inf
            for c in range(m):
                j = i + cl[c]
                t = cc[c] + (best[j] if j < e else 0.0)
                if t < mn:
                    mn = t
            bl = 0
            bn = _BIG
            bw = -1
            be = False
            for c in range(m):
                ln = cl[c]
                j = i + ln
                if cc[c] + (best[j] if j < e else 0.0) <= mn + tol:
                    ns = 1 + (nseg[j] if j < e else 0)
                    if ns < bn or (ns == bn and ln > bl) or (ns == bn and ln == bl and be):
                        bn = ns
                        bl = ln
                        bw = cw[c]
                        be = ce[c]
            best[i] = mn
            nseg[i] = bn
            choice[i] = bl
            chwid[i] = bw
            chedit[i] = be
        i = s
        while i < e:
            tok[nt] = chwid[i]
            pos[nt] = i
            lens[nt] = choice[i]
            edited[nt] = chedit[i]
            nt += 1
            i += choice[i]
        bounds[d + 1] = nt
    return tok[:nt].copy(), pos[:nt].copy(), lens[:nt].copy(), bounds, edited[:nt].copy()
