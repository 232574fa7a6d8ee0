"""The summary table of docs/demo.md, copied from bench_demo.py's JSON files.

    python benchmarks/demo_summary.py                # print it
    python benchmarks/demo_summary.py --write docs/demo.md

Reads ``docs/demo_{paper,alternative,held-out,fourth,fifth,sixth,seventh}.json`` (written by
``bench_demo.py``) and prints one row per vocabulary and chosen setting:
motif-set F1 (mean ± sd over seeds), in how many seeds the filter kept exactly
the meaningful keywords, and in how many both meaningful motions were kept.
With ``--write FILE`` the table in FILE (the one whose header is
:data:`HEADER`) is replaced instead. Nothing in the table is typed by hand.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

VOCABULARIES = ("paper", "alternative", "held-out", "fourth", "fifth", "sixth", "seventh")
#: Short name in the summary -> setting of bench_demo.SETTINGS, in display order.
ROWS = {
    "paper (SPEC)": "paper",
    "keymotion (`keymotion-positions`, confirmed filter)": "keymotion (learned Z, 50 it., "
    "3 restarts, MDL gain, trim, join, variants, joined motions) + contingency, confirmed",
    "keymotion, occurrences aligned to the key motion's trajectory (`align=True`, the method "
    "before 2026-12-25, sixth session)": "keymotion, occurrences aligned to each key motion's "
    "trajectory (align=True: the method before 2026-12-25, sixth session) + contingency",
    "keymotion, the recorded medoid performed, practised with gain 1 (the method before "
    "2026-12-25, fifth session)": "keymotion, the recorded medoid performed and practised with "
    "gain 1 (average_exemplar=False, practice_gain=1: the method before 2026-12-25, fifth "
    "session) + contingency",
    "keymotion, occurrences as the letters give them (`align=False`, the method before)": (
        "keymotion, occurrences as the letters give them (no alignment, align=False, the "
        "method before) + contingency"
    ),
    "keymotion, the robot performs the AR rollout (`perform='rollout'`, the method before)": (
        "keymotion, the robot performs each keyword's AR rollout (perform='rollout', the method "
        "before) + contingency"
    ),
    "keymotion, responses counted only where recognised (`inside=False`, the filter before)": (
        "keymotion, responses counted only where recognised (ContingencyRule(inside=False), the "
        "filter before) + contingency"
    ),
    "keymotion, a rest ended by any frame above the still threshold (no hysteresis, the "
    "method before)": "keymotion, a rest ended by any frame above the still threshold (no "
    "hysteresis, the method before) + contingency",
    "keymotion, the exemplar the medoid of the occurrences as recorded (the method before)": (
        "keymotion, the exemplar is the medoid of the occurrences as recorded, not of their "
        "shapes (the method before) + contingency"
    ),
    "keymotion, occurrences not extended to their movement, spellings grouped by chains "
    "(`bouts=False`, the method before)": "keymotion, occurrences not extended to their "
    "movement, spellings grouped by chains (bouts=False, chained variants: the method "
    "before) + contingency",
    "keymotion, every keyword its own key motion (no merging, the method before)": "keymotion, "
    "every keyword its own key motion (no merging of keywords of the same movements, the "
    "method before) + contingency",
    "keymotion, spellings grouped by chains of links (the method before)": "keymotion, "
    "spellings grouped by chains of links (chained variants, the method before) + contingency",
    "keymotion, bouts end at the cut's rest (no rest of their own, the method before)": (
        "keymotion, bouts end at rests as long as the cut's (no rest of their own, the method "
        "before) + contingency"
    ),
    "keymotion, key motions of one shape kept apart (`merge_shapes=False`, the method before)": (
        "keymotion, key motions of one shape kept apart (merge_shapes=False, the method before) "
        "+ contingency"
    ),
    "keymotion, occurrences from the letters alone (`verify_shape=None`, the method before)": (
        "keymotion, occurrences read from the letters alone, in training and in reactions "
        "(verify_shape=None, the method before) + contingency"
    ),
    "keymotion, the merge's and the training check's spread over the first eight occurrences "
    "(`SPREAD_OVER_ALL=False`, the method before)": (
        "keymotion, the shape merge's and the training check's spread over the first eight "
        "occurrences (SPREAD_OVER_ALL=False, the method before) + contingency"
    ),
    "keymotion, the bouts' rest from the cut's up, not from the gap between pauses and rests "
    "(`REST_FROM_STILLS=False`, the method before)": (
        "keymotion, bouts' rest from the cut's up, shorter than the gap between pauses and "
        "rests (REST_FROM_STILLS=False, the method before) + contingency"
    ),
    "keymotion, the cut's rest longer than the gap between pauses and rests "
    "(`CUT_WITHIN_GAP=False`, the method before)": (
        "keymotion, the cut's rest longer than the gap between pauses and rests if its lengths "
        "say so (CUT_WITHIN_GAP=False, the method before) + contingency"
    ),
    "keymotion, a keyword of rest letters alone a key motion too (`MOVING_KEYWORDS=False`, the "
    "method before)": (
        "keymotion, a keyword of rest letters alone a key motion too (MOVING_KEYWORDS=False, the "
        "method before) + contingency"
    ),
    "keymotion, rest letters trimmed at 5 % of the peak whatever the noise "
    "(`TRIM_REST_AT_FLOOR=False`, the method before)": (
        "keymotion, rest letters trimmed at 5 % of the peak whatever the sensor's noise "
        "(TRIM_REST_AT_FLOOR=False, the method before) + contingency"
    ),
    "keymotion + the shortest rest within one standard error (`REST_WITHIN_SE`, not a default)": (
        "keymotion + the shortest rest within one standard error of the best (REST_WITHIN_SE, "
        "not a default) + contingency"
    ),
    "keymotion + spellings that differ only in rest letters one key motion "
    "(`REST_LETTERS_ALIKE`, not a default)": (
        "keymotion + spellings that differ only in rest letters one key motion "
        "(REST_LETTERS_ALIKE, not a default) + contingency"
    ),
    "keymotion, key motions of two shapes kept one (`split_shapes=None`, the method before)": (
        "keymotion, key motions of two shapes kept one (split_shapes=None, the method before) + "
        "contingency"
    ),
    "keymotion, no noise floor under the SARM's states (`noise_floor=None`, the method before)": (
        "keymotion, no noise floor under the SARM's states (noise_floor=None, the method before) + "
        "contingency"
    ),
    "keymotion, the robot performs each key motion as it is (`practice=0`, the method before)": (
        "keymotion, the robot performs each key motion as it is, without practice (practice=0, the "
        "method before) + contingency"
    ),
    "keymotion, neither the noise floor nor practice (the method before 2026-12-25)": (
        "keymotion, neither the noise floor nor practice (the method before 2026-12-25) + "
        "contingency"
    ),
    "keymotion, 10 idle windows per round (`--idle 10`, the method before)": (
        "keymotion, 10 idle windows per round (n_baseline=10, the method before) + contingency"
    ),
    "keymotion, a rest chosen from 2 frames up (no floor at the speed's window, the method "
    "before)": "keymotion, a rest chosen from 2 frames up, not from the speed's window (the "
    "method before) + contingency",
    "keymotion, repeats joined only where they touch (`split_rest=0`, the method before)": (
        "keymotion, repeats joined only where they touch (split_rest=0, the method before "
        "the rest was chosen) + contingency"
    ),
    "keymotion, one round of demonstrations": "keymotion, one round of demonstrations (no "
    "confirmation) + contingency",
    "keymotion, no joined motions": "keymotion, motions of the keywords themselves (no joined "
    "motions) + contingency",
    "keymotion + joined across pauses up to 0.4 s (`join_gap=10`, not a default)": (
        "keymotion, repeats joined across pauses of up to 10 frames (0.4 s, join_gap=10) "
        "+ contingency"
    ),
    "keymotion + joined across stills under 0.48 s and cut at longer ones (`join_gap=11, "
    "split_rest=12`, not a default)": "keymotion, stills under 12 frames joined across, from "
    "12 frames cut at (0.48 s, join_gap=11, split_rest=12) + contingency",
    "keymotion, no variant groups": "keymotion, no variant groups + contingency",
    "keymotion, no join": "keymotion, trim, no join + contingency",
    "keymotion, no trim": "keymotion, no trim + contingency",
    "keymotion, random EM start (SPEC 2.7)": "keymotion, random init (SPEC 2.7) + contingency",
    'keymotion + phrases (second MDL search, as `METHODS["keymotion"]`)': "keymotion, "
    "phrases (second MDL search, as METHODS keymotion) + contingency",
    "keymotion + words shifted along their cycles (`shift`, not a default)": "keymotion, words "
    "shifted along the cycles they repeat in (chunker shift) + contingency",
    "keymotion + sticky prior on Z (`transition_weight` 0.5)": "keymotion, sticky prior on Z "
    "(transition_weight 0.5, as METHODS keymotion)",
    "keymotion + annealed EM (`anneal=0.1`, not a default)": "keymotion, annealed EM "
    "(anneal=0.1) + contingency",
    "keymotion, MDL topical criterion": "keymotion, MDL topical + contingency",
    "keymotion + positions relative to the rest posture (`rest_anchor=25`, not a default)": (
        "keymotion + the SARM on positions relative to the rest posture (rest_anchor=25, 1 s; "
        "not a default) + contingency"
    ),
}
HEADER = "| vocabulary | method | motif-set F1 | kept = meaningful | both motions kept |"


def table(folder: Path) -> str:
    lines = [HEADER, "|---|---|---|---|---|"]
    for vocabulary in VOCABULARIES:
        results = json.loads((folder / f"demo_{vocabulary}.json").read_text())
        by_setting = {r["setting"]: r["runs"] for r in results}
        for short, setting in ROWS.items():
            if setting not in by_setting:
                raise SystemExit(f"demo_{vocabulary}.json has no setting {setting!r}")
            runs = by_setting[setting]
            f1 = np.array([r["motif_f1"] for r in runs])
            exact = sum(r["exact"] for r in runs)
            both = sum(r["all_motions_kept"] for r in runs)
            sd = f1.std(ddof=1) if f1.size > 1 else 0.0
            lines.append(
                f"| {vocabulary} | {short} | {f1.mean():.2f} ± {sd:.2f} | {exact}/{len(runs)} | "
                f"{both}/{len(runs)} |"
            )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--docs", type=Path, default=Path("docs"), help="folder of the JSON")
    parser.add_argument("--write", type=Path, default=None, help="replace the table in FILE")
    args = parser.parse_args(argv)
    text = table(args.docs)
    if args.write is None:
        print(text)
        return 0
    lines = args.write.read_text().split("\n")
    if HEADER not in lines:
        raise SystemExit(f"{args.write} has no table headed {HEADER!r}")
    start = lines.index(HEADER)
    stop = start
    while stop < len(lines) and lines[stop].startswith("|"):
        stop += 1
    args.write.write_text("\n".join([*lines[:start], text, *lines[stop:]]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
