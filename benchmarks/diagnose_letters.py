"""Do repetitions of one motion get the same letters? (issue 6, item 1)

    python benchmarks/diagnose_letters.py                 # 5 seeds, both vocabularies
    python benchmarks/diagnose_letters.py --seeds 2 --figure docs/figures/letters.png

For every setting and seed: record the simulated tutor's 21 sessions, fit the
learner, and transcribe every planted repetition of a meaningful motion into
its letters (decoded states over the repetition's frames, repeats collapsed).
A key-motion extractor that counts exact n-grams (Umemura's) can only find a
motion whose repetitions share a string. Reported per motion, mean ± sd over
seeds:

- ``modal share``: fraction of repetitions spelled exactly like the most
  common spelling;
- ``spellings / rep.``: distinct spellings per repetition (1/n_reps = all
  equal, 1 = all different);
- ``edit to modal``: mean Levenshtein distance to the modal spelling divided by
  its length (0 = identical).

With ``--figure`` it also draws, for the first seed and first setting, every
repetition's letters as a coloured raster (one row per repetition), which shows
where the spellings diverge.
"""

from __future__ import annotations

import argparse
from collections import Counter
from pathlib import Path

import numpy as np

from keymotion.experiment import true_spans
from keymotion.pipeline import KeyMotionLearner
from keymotion.tutor import SimulatedTutor, alternative_vocabulary, paper_vocabulary

SETTINGS: dict[str, dict] = {
    "paper (10 states, 5 it.)": dict(n_states=10, n_iter=5),
    "10 states, 50 it.": dict(n_states=10, n_iter=50),
    "5 states, 30 it., 3 restarts": dict(n_states=5, n_iter=30, n_init=3),
    "learned Z, 50 it.": dict(n_states=10, n_iter=50, fit_transitions=True),
    "Viterbi, min. run 3, 30 it.": dict(n_states=10, n_iter=30, decode="viterbi", min_duration=3),
    "learned Z, 50 it., 3 random starts": dict(
        n_states=10, n_iter=50, n_init=3, fit_transitions=True
    ),
    "learned Z, 50 it., 3 windowed starts (keymotion-positions)": dict(
        n_states=10, n_iter=50, n_init=3, fit_transitions=True, init="windows"
    ),
}


def levenshtein(a: tuple[int, ...], b: tuple[int, ...]) -> int:
    """Edit distance (insert, delete, substitute: cost 1 each)."""
    prev = list(range(len(b) + 1))
    for i, x in enumerate(a, 1):
        cur = [i]
        for j, y in enumerate(b, 1):
            cur.append(min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (x != y)))
        prev = cur
    return prev[-1]


def frame_states(learner: KeyMotionLearner, n_frames: list[int]) -> list[np.ndarray]:
    """Decoded state of every frame of every training session (-1 where none)."""
    out = []
    for doc, T in zip(learner.documents_, n_frames, strict=True):
        s = np.full(T, -1, dtype=np.int64)
        if len(doc.letters):
            start = int(doc.starts[0])
            s[start : start + doc.n_frames] = doc.states()
        out.append(s)
    return out


def spellings(states: list[np.ndarray], spans: list[tuple[int, int, int]]) -> list[tuple]:
    """Letters of each repetition: its frames' states with repeats collapsed."""
    words = []
    for s, a, b in spans:
        x = states[s][a:b]
        x = x[x >= 0]
        keep = np.r_[True, x[1:] != x[:-1]] if len(x) else np.zeros(0, bool)
        words.append(tuple(int(v) for v in x[keep]))
    return words


def consistency(words: list[tuple]) -> tuple[float, float, float]:
    counts = Counter(words)
    modal, n_modal = counts.most_common(1)[0]
    edit = np.mean([levenshtein(w, modal) / max(len(modal), 1) for w in words])
    return n_modal / len(words), len(counts) / len(words), float(edit)


def run(setting: dict, seed: int, vocabulary: str) -> dict[str, tuple]:
    vocab = paper_vocabulary() if vocabulary == "paper" else alternative_vocabulary()
    tutor = SimulatedTutor(vocabulary=vocab)
    recs = tutor.record_sessions(np.random.default_rng(seed))
    learner = KeyMotionLearner(random_state=seed, **setting).fit([r.X for r in recs])
    states = frame_states(learner, [r.n_frames for r in recs])
    out = {}
    for name, spans in true_spans(recs, tutor).items():
        words = spellings(states, spans)
        out[name] = (*consistency(words), words)
    return out


def raster(words: list[tuple], n_states: int, title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from keymotion.plotting import state_colors

    width = max(len(w) for w in words)
    grid = np.full((len(words), width), np.nan)
    for i, w in enumerate(words):
        grid[i, : len(w)] = w
    order = np.argsort([str(w) for w in words], kind="stable")
    fig, ax = plt.subplots(figsize=(0.35 * width + 2, 0.18 * len(words) + 1.5))
    cmap = matplotlib.colors.ListedColormap(state_colors(n_states)).with_extremes(bad="white")
    ax.imshow(
        np.ma.masked_invalid(grid[order]),
        cmap=cmap,
        vmin=-0.5,
        vmax=n_states - 0.5,
        aspect="auto",
        interpolation="nearest",
    )
    for i, row in enumerate(grid[order]):
        for j, v in enumerate(row):
            if not np.isnan(v):
                ax.text(j, i, str(int(v)), ha="center", va="center", fontsize=6)
    ax.set_xlabel("letter position within the repetition")
    ax.set_ylabel("repetition (sorted by spelling)")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--vocabulary", choices=["paper", "alternative", "both"], default="both")
    ap.add_argument("--figure", type=Path, default=None)
    ap.add_argument("--only", nargs="*", help="setting names (default: all)")
    args = ap.parse_args()
    vocabs = ["paper", "alternative"] if args.vocabulary == "both" else [args.vocabulary]
    print("| vocabulary | setting | motion | modal share | spellings / rep. | edit to modal |")
    print("|---|---|---|---|---|---|")
    for vocab in vocabs:
        names = args.only or list(SETTINGS)
        for i, (name, setting) in enumerate((n, SETTINGS[n]) for n in names):
            per_motion: dict[str, list] = {}
            for seed in range(args.seeds):
                for motion, (share, spell, edit, words) in run(setting, seed, vocab).items():
                    per_motion.setdefault(motion, []).append((share, spell, edit))
                    if args.figure is not None and i == 0 and seed == 0:
                        path = args.figure.with_name(f"{args.figure.stem}_{vocab}_{motion}.png")
                        raster(
                            words,
                            setting["n_states"],
                            f"{motion}: letters of each repetition ({name}, seed 0)",
                            path,
                        )
            for motion, rows in per_motion.items():
                a = np.asarray(rows)
                m, s = a.mean(0), a.std(0)
                print(
                    f"| {vocab} | {name} | {motion} | {m[0]:.2f} ± {s[0]:.2f} | "
                    f"{m[1]:.2f} ± {s[1]:.2f} | {m[2]:.2f} ± {s[2]:.2f} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
