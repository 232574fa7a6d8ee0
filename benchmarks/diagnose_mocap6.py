"""Why keymotion's segmentation of mocap6 stops near Hamming 0.27 (issue 6).

    python benchmarks/diagnose_mocap6.py                  # seeds 0-9, 10 restarts each
    python benchmarks/diagnose_mocap6.py --seeds 20 --restarts 30 \
        --out docs/mocap6_diagnosis.md --figure docs/figures/mocap6_states.png \
        --likelihood-figure docs/figures/mocap6_restarts.png
    python benchmarks/diagnose_mocap6.py --seeds 20 --restarts 30 --adapt-prior 20 \
        --group person --out docs/mocap6_diagnosis_adapted.md \
        --likelihood-figure docs/figures/mocap6_restarts_adapted.png
    python benchmarks/diagnose_mocap6.py --seeds 20 --restarts 30 --adapt-prior 20 \
        --group person --anneal 0.1 --out docs/mocap6_diagnosis_annealed.md

mocap6's six routines come from two people, CMU subjects 13 (sequences 13_29,
13_30, 13_31) and 14 (14_06, 14_14, 14_20). For every seed this fits the SARM of
``METHODS["keymotion"]`` (told the 12 behaviours, as in the benchmark table)
with ``--restarts`` EM restarts, decodes every restart as the method does
(Viterbi, every state at least 0.5 s), and scores each restart as the
benchmark does (normalised Hamming distance after one-to-one matching,
first frame of each sequence dropped). For every restart it also counts the
behaviours that both people perform and that the restart **splits by
person**: the state that labels most of the behaviour's frames in subject
13's sequences is not the one that does in subject 14's. Both states then
compete for one behaviour in the matching, so one of them counts as error,
and with 12 states some other pair of behaviours has to share one.

Reported:

- per number of split behaviours, how many restarts and their mean Hamming;
- the rank correlation, over the restarts of each seed, of log-likelihood
  with Hamming and with the number of splits (negative: the higher the
  likelihood, the better);
- what the restart choice gives: the highest log-likelihood of the first 3
  restarts (the method's ``n_init=3``), of the first 10, 20 and 30 (as many as
  were run) and of all restarts, the mean restart and the best one (an oracle
  that reads the labels);
- how much the two people differ in the behaviours split most often: the
  standard deviation of a channel over the behaviour's frames, per person, for
  the channels where the two differ most.

With ``--adapt-prior FRAMES`` every restart gives each state its own version
per ``--group`` (``person``: CMU subject 13 or 14, from the sequence names;
``recording``: every sequence), tied to the shared state by a prior worth that
many frames (``SARM(adapt_prior=...)``), and every sequence is decoded with its
group's version. With per-person versions the likelihood stops rewarding a
split by person, so it tells the restarts apart better (docs/demo.md, "Which
restart, with each person's own version").

With ``--anneal BETA`` EM anneals from the inverse temperature ``BETA``
(``SARM(anneal=...)``, docs/demo.md, "Annealing").

With ``--likelihood-figure``: every restart's Hamming distance against its
log-likelihood, standardised within its seed (so seeds compare), with the
restart the likelihood keeps of each seed's first 10 marked.

With ``--figure``: the true behaviours and the decoded states of seed 0's kept
restart (``n_init=3``), states coloured by the behaviour they are matched to.
"""

from __future__ import annotations

import argparse
import os
import time
from collections import Counter
from pathlib import Path

import numpy as np
from scipy.stats import spearmanr

from keymotion.evaluation import frame_scores, match_states
from keymotion.pipeline import KeyMotionLearner
from keymotion.realdata import LabelledDataset, load_mocap6

N_INIT = 3  # METHODS["keymotion"]'s restarts
#: Restart counts whose likelihood choice is reported besides the method's and all.
FIRST_K = (10, 20)


def subjects(data: LabelledDataset) -> list[str]:
    """The CMU subject of every sequence, from its name (``"13_29"`` -> ``"13"``)."""
    return [name.split("_")[0] for name in data.session_names]


def split_by_person(
    data: LabelledDataset, states: list[np.ndarray], min_frames: int = 20
) -> list[str]:
    """Behaviours whose dominant state differs between the people who perform them."""
    who = subjects(data)
    split = []
    for b, name in enumerate(data.label_names):
        dominant = set()
        for person in sorted(set(who)):
            frames = np.concatenate(
                [
                    z[1:][y[1:] == b]
                    for z, y, w in zip(states, data.labels, who, strict=True)
                    if w == person
                ]
            )
            if frames.size >= min_frames:
                dominant.add(int(np.bincount(frames).argmax()))
        if len(dominant) > 1:
            split.append(name)
    return split


def session_groups(data: LabelledDataset, group: str) -> list[str]:
    """One label per sequence: its CMU subject (``"person"``) or its name (``"recording"``)."""
    if group == "person":
        return subjects(data)
    if group == "recording":
        return list(data.session_names)
    raise ValueError(f"group must be 'person' or 'recording', got {group!r}.")


def restarts(
    data: LabelledDataset,
    seed: int,
    n_init: int,
    adapt_prior: float | None = None,
    group: str = "person",
    anneal: float | None = None,
) -> list[dict]:
    """Log-likelihood, Hamming and split behaviours of every restart of one seed.

    With ``adapt_prior`` every state has one version per ``group`` and every
    sequence is decoded with its group's version; ``anneal`` as in :class:`SARM`.
    """
    learner = KeyMotionLearner.from_method(
        "keymotion",
        rate=data.rate,
        n_states=len(data.label_names),
        random_state=seed,
        n_init=n_init,
        adapt_prior=adapt_prior,
        anneal=anneal,
    )
    groups = None if adapt_prior is None else session_groups(data, group)
    model = learner.sarm.fit(data.sessions, groups=groups)
    rows = []
    for i, loglik in enumerate(model.restart_logliks_):
        kept = model.restart(i)
        states = kept.decode(
            data.sessions,
            algorithm=learner.decode,
            min_duration=learner.min_duration,
            group=groups,
        )
        rows.append(
            dict(
                seed=seed,
                restart=i,
                loglik=float(loglik),
                hamming=frame_scores(data.labels, states, skip_first=1).hamming,
                split=split_by_person(data, states),
                states=states,
            )
        )
    return rows


def spread_table(data: LabelledDataset, behaviour: str, n_channels: int = 5) -> str:
    """Standard deviation of one behaviour's frames, per person: the channels that differ most."""
    b = data.label_names.index(behaviour)
    who = subjects(data)
    people = sorted(set(who))
    sd = {}
    for p in people:
        frames = [
            X[y == b] for X, y, w in zip(data.sessions, data.labels, who, strict=True) if w == p
        ]
        sd[p] = np.vstack(frames).std(axis=0)
    lines = [
        "| channel | " + " | ".join(f"subject {p}" for p in people) + " | ratio |",
        "|---" * (len(people) + 2) + "|",
    ]
    ratio = sd[people[0]] / np.maximum(sd[people[1]], 1e-12)
    for c in np.argsort(-np.abs(np.log(ratio)))[:n_channels]:
        cells = " | ".join(f"{sd[p][c]:.1f}" for p in people)
        lines.append(f"| {data.channel_names[c]} | {cells} | {ratio[c]:.2f} |")
    return "\n".join(lines)


def summarise(data: LabelledDataset, rows: list[dict], n_init: int) -> str:
    seeds = sorted({r["seed"] for r in rows})
    by_seed = {s: [r for r in rows if r["seed"] == s] for s in seeds}
    out = [
        f"Seeds {seeds[0]}–{seeds[-1]} ({len(seeds)}), {n_init} restarts each, "
        f"{len(rows)} restarts in all. Hamming: normalised Hamming distance as in "
        "docs/benchmarks.md (lower is better).",
        "",
        "| behaviours split by person | restarts | mean Hamming | min | max |",
        "|---|---|---|---|---|",
    ]
    n_split = np.array([len(r["split"]) for r in rows])
    hamming = np.array([r["hamming"] for r in rows])
    for k in range(n_split.max() + 1):
        h = hamming[n_split == k]
        if h.size:
            out.append(f"| {k} | {h.size} | {h.mean():.3f} | {h.min():.3f} | {h.max():.3f} |")
    rho_h = [
        spearmanr([r["loglik"] for r in g], [r["hamming"] for r in g])[0] for g in by_seed.values()
    ]
    rho_s = [
        spearmanr([r["loglik"] for r in g], [len(r["split"]) for r in g])[0]
        for g in by_seed.values()
    ]
    rho_all = spearmanr(n_split, hamming)[0]

    def pick(g: list[dict], first: int) -> float:
        return max(g[:first], key=lambda r: r["loglik"])["hamming"]

    def ms(values: list[float]) -> str:
        return f"{np.mean(values):.3f} ± {np.std(values, ddof=1):.3f}"

    first = min(N_INIT, n_init)
    choices = {
        f"highest log-likelihood of the first {first} (the method, ``n_init={first}``)": [
            pick(g, first) for g in by_seed.values()
        ],
    }
    for k in (*(k for k in FIRST_K if first < k < n_init), n_init):
        name = f"highest log-likelihood of all {k}" if k == n_init else f"of the first {k}"
        choices[name] = [pick(g, k) for g in by_seed.values()]
    choices |= {
        "any one (mean over restarts)": [
            float(np.mean([r["hamming"] for r in g])) for g in by_seed.values()
        ],
        "the best (oracle: reads the labels)": [
            min(r["hamming"] for r in g) for g in by_seed.values()
        ],
    }
    out += [
        "",
        f"Rank correlation of the number of split behaviours with Hamming, over all "
        f"restarts: {rho_all:.2f}. Over the restarts of one seed, log-likelihood against "
        f"Hamming: median {np.nanmedian(rho_h):.2f} (per seed "
        f"{', '.join(f'{x:.2f}' for x in rho_h)}); against the number of splits: median "
        f"{np.nanmedian(rho_s):.2f}.",
        "",
        "| restart kept | Hamming (mean ± sd over seeds) |",
        "|---|---|",
        *(f"| {name} | {ms(values)} |" for name, values in choices.items()),
    ]
    kept = Counter(
        len(max(g[:first], key=lambda r: r["loglik"])["split"]) for g in by_seed.values()
    )
    out += [
        "",
        "Behaviours split by person in the restart the method keeps: "
        + ", ".join(f"{k} in {kept[k]} seeds" for k in sorted(kept))
        + ".",
    ]
    counts = Counter(name for r in rows for name in r["split"])
    out += [
        "",
        "Split by person, share of restarts: "
        + ", ".join(f"{name} {n / len(rows):.2f}" for name, n in counts.most_common())
        + ".",
    ]
    for name, _ in counts.most_common(2):
        out += [
            "",
            f"**{name}**: standard deviation over its frames, per person, of the "
            "channels that differ most (joint angles in degrees, root_ty in ASF units):",
            "",
            spread_table(data, name),
        ]
    return "\n".join(out)


def figure(data: LabelledDataset, row: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    states = row["states"]
    to_label = match_states([y[1:] for y in data.labels], [z[1:] for z in states])
    n = len(data.label_names)
    colours = plt.get_cmap("tab20")(np.linspace(0, 1, 20))[:n]
    grey = np.array([0.55, 0.55, 0.55, 1.0])
    fig, axes = plt.subplots(len(states), 1, figsize=(9, 0.75 * len(states) + 1.4), sharex=True)
    for ax, name, y, z in zip(axes, data.session_names, data.labels, states, strict=True):
        truth = colours[y]
        decoded = np.array([colours[to_label[s]] if s in to_label else grey for s in z])
        ax.imshow(np.stack([truth, decoded]), aspect="auto", interpolation="nearest")
        ax.set_yticks([0, 1], ["true", "states"], fontsize=7)
        ax.set_ylabel(name, rotation=0, ha="right", va="center", fontsize=8)
        for s in np.flatnonzero(np.diff(z)) + 1:
            ax.axvline(s - 0.5, ymin=0, ymax=0.5, color="k", lw=0.4)
    axes[-1].set_xlabel(f"frame ({data.rate:g} Hz)")
    fig.suptitle(
        f"mocap6, seed {row['seed']}: Hamming {row['hamming']:.3f}; split by person: "
        f"{', '.join(row['split']) or 'none'}",
        fontsize=9,
    )
    handles = [Patch(color=colours[b], label=lab) for b, lab in enumerate(data.label_names)]
    handles.append(Patch(color=grey, label="unmatched state"))
    fig.legend(handles=handles, loc="lower center", ncol=7, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.09, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def likelihood_figure(rows: list[dict], path: Path, title: str, keep: int = 10) -> None:
    """Hamming against within-seed standardised log-likelihood, one dot per restart."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    seeds = sorted({r["seed"] for r in rows})
    colours = plt.get_cmap("tab20")(np.linspace(0, 1, 20))
    for k, seed in enumerate(seeds):
        g = [r for r in rows if r["seed"] == seed]
        ll = np.array([r["loglik"] for r in g])
        z = (ll - ll.mean()) / (ll.std() if ll.std() > 0 else 1.0)
        h = np.array([r["hamming"] for r in g])
        colour = colours[k % len(colours)]
        ax.scatter(z, h, s=9, color=colour, alpha=0.6, linewidths=0)
        best = int(np.argmax(ll[:keep]))
        ax.scatter(z[best], h[best], s=40, facecolors="none", edgecolors=[colour], linewidths=1.2)
    ax.axhline(0.25, color="k", lw=0.6, ls="--")
    ax.set_xlabel("log-likelihood, standardised within the seed")
    ax.set_ylabel("normalised Hamming distance")
    ax.set_title(title, fontsize=9)
    fig.text(
        0.01,
        0.01,
        f"one colour per seed; circled: the best likelihood of the first {keep}; "
        "dashed: the 0.25 target",
        fontsize=7,
    )
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _figure_link(figure: Path, report: Path | None, caption: str, alt: str) -> str:
    """Markdown for a figure under the report, its path relative to the report's folder."""
    if report is None:
        return ""
    return f"\n{caption}\n\n![{alt}]({os.path.relpath(figure, report.parent)})\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0 .. N-1")
    parser.add_argument("--restarts", type=int, default=10, help="EM restarts per seed")
    parser.add_argument("--out", type=Path, default=None, help="also write the report here")
    parser.add_argument("--figure", type=Path, default=None)
    parser.add_argument("--likelihood-figure", type=Path, default=None)
    parser.add_argument(
        "--adapt-prior",
        type=float,
        default=None,
        metavar="FRAMES",
        help="give every state one version per --group, tied by a prior worth FRAMES",
    )
    parser.add_argument("--group", choices=["person", "recording"], default="person")
    parser.add_argument(
        "--anneal",
        type=float,
        default=None,
        metavar="BETA",
        help="EM with deterministic annealing from inverse temperature BETA (SARM(anneal=))",
    )
    parser.add_argument(
        "--data-root",
        type=Path,
        default=None,
        help="folder holding mocap6/ (default: $KEYMOTION_DATA, else ../shared/data)",
    )
    args = parser.parse_args(argv)
    if args.restarts < N_INIT:
        parser.error(f"--restarts must be at least {N_INIT} (the method's own restarts)")
    data = load_mocap6(None if args.data_root is None else args.data_root / "mocap6")
    t0 = time.perf_counter()
    rows = [
        r
        for seed in range(args.seeds)
        for r in restarts(data, seed, args.restarts, args.adapt_prior, args.group, args.anneal)
    ]
    report = summarise(data, rows, args.restarts)
    command = (
        f"python benchmarks/diagnose_mocap6.py --seeds {args.seeds} --restarts {args.restarts}"
    )
    title = "# mocap6: where the segmentation's errors come from"
    section = "mocap6: why it stops near 0.27"
    if args.adapt_prior is not None:
        command += f" --adapt-prior {args.adapt_prior:g} --group {args.group}"
        title += f", with each {args.group}'s own version of the states"
        section = "Which restart, with each person's own version"
        report = (
            f"Every state has one version per {args.group}, tied to the shared state by a "
            f"prior worth {args.adapt_prior:g} frames (``adapt_prior``); every sequence is "
            "decoded with its own version.\n\n" + report
        )
    if args.anneal is not None:
        command += f" --anneal {args.anneal:g}"
        title += ", annealed EM"
        section = "Annealing"
        report = (
            f"EM anneals: every E-step of the first half of the iterations raises the emission "
            f"likelihoods to a power that rises from {args.anneal:g} to 1 (``anneal``).\n\n"
            + report
        )
    text = (
        f"{title}\n\n"
        f"Generated by `{command}` ({time.perf_counter() - t0:.0f} s); see the script's "
        f'docstring for what is measured, and docs/demo.md ("{section}") for what it '
        "means.\n\n" + report + "\n"
    )
    if args.likelihood_figure is not None:
        setting = (
            "shared states"
            if args.adapt_prior is None
            else f"one version per {args.group} ({args.adapt_prior:g} frames)"
        )
        if args.anneal is not None:
            setting += f", annealed from {args.anneal:g}"
        likelihood_figure(
            rows,
            args.likelihood_figure,
            f"mocap6, seeds 0–{args.seeds - 1}, {args.restarts} restarts each\n{setting}",
        )
        text += _figure_link(
            args.likelihood_figure,
            args.out,
            "Every restart's Hamming distance against its log-likelihood, standardised "
            "within its seed.",
            "mocap6 restarts",
        )
    if args.figure is not None:
        seed0 = [r for r in rows if r["seed"] == 0][:N_INIT]
        kept = max(seed0, key=lambda r: r["loglik"])
        figure(data, kept, args.figure)
        text += _figure_link(
            args.figure,
            args.out,
            "Seed 0's kept restart (the method's): true behaviours and decoded states, "
            "states coloured by the behaviour they are matched to.",
            "mocap6 seed 0",
        )
    print(text)
    if args.out is not None:
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
