"""How long must a state last? Motif-set F1 against the shortest state (``--min-state``).

    python benchmarks/bench_min_state.py                   # seeds 0-4, writes docs/min_state.md
    python benchmarks/bench_min_state.py --seeds 2 --out /tmp/ms

Decoding with Viterbi and a minimum run of ``round(seconds x rate)`` frames
(:func:`keymotion.sarm.min_duration_for`) gives every letter at least that
long. This sweeps the shortest state over a few values and scores, with the
harness of ``bench_evaluate.py`` (same units, same TSMD scoring):

- physio-pted (real IMU, 25 Hz, repetitions of 2-10 s), ``METHODS["keymotion"]``;
- the simulated tutor's motif task at 1, 5 and 15 mm noise (hand positions at
  25 Hz, strokes of 0.15-0.8 s), with ``METHODS["keymotion"]`` and with
  ``METHODS["keymotion-positions"]`` (the tutor's own method).

``0`` in the first column is the per-frame argmax (``min_state=0``); the rows
pass ``min_state`` to :meth:`keymotion.KeyMotionLearner.from_method`, so they do not
depend on the method's own default (0.5 s for ``keymotion``, 0 for positions).
Writes ``OUT/min_state.md`` and ``OUT/min_state.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from keymotion.evaluate import (
    _keymotion_motifs,
    _physio_benchmark,
    _score_motif,
    _tutor_motif_benchmark,
)

SECONDS = (0.0, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0)
NOISES = (1.0, 5.0, 15.0)
COLUMNS = [("physio", "keymotion", None)] + [
    ("tutor", m, n) for m in ("keymotion", "keymotion-positions") for n in NOISES
]


_PHYSIO = _physio_benchmark(None, None)  # loads the recordings once per process, when first used


def _f1(job: tuple[str, str, float | None, float, int]) -> tuple[tuple, float]:
    data, method, noise, seconds, seed = job
    if data == "physio":
        units = _PHYSIO.make_units(seed)
    else:
        units = _tutor_motif_benchmark(float(noise), 7).make_units(seed)  # type: ignore[arg-type]
    scores = []
    for unit in units:
        out = _keymotion_motifs(unit, seed, method, min_state=seconds)  # 0: per-frame argmax
        scores += [s["f1"] for s in _score_motif(unit, out)]
    return job, float(np.mean(scores))


def _one_thread() -> None:
    """Each worker process runs numba's kernels on one thread: ``--jobs`` processes
    already use the cores, and more threads than cores stall every parallel region
    (benchmarks/README.md, "Threads")."""
    import numba

    numba.set_num_threads(1)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1 (default 5)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    p.add_argument("--out", type=Path, default=Path("docs"))
    p.add_argument(
        "--merge",
        metavar="METHOD",
        action="append",
        help="rerun only METHOD's columns (keymotion, keymotion-positions) and keep the others "
        "from --out's min_state.json",
    )
    args = p.parse_args(argv)
    argv_used = sys.argv[1:] if argv is None else argv
    if "--out" in argv_used:  # where the files go does not change them
        i = argv_used.index("--out")
        argv_used = argv_used[:i] + argv_used[i + 2 :]
    command = " ".join(["python benchmarks/bench_min_state.py", *map(shlex.quote, argv_used)])
    t0 = time.perf_counter()
    seeds = range(args.seeds)
    rerun = [c for c in COLUMNS if not args.merge or c[1] in args.merge]
    results: dict[tuple, float] = {}
    commands = [command]
    if args.merge:
        old = json.loads((args.out / "min_state.json").read_text(encoding="utf-8"))
        if old["seconds"] != list(SECONDS):
            p.error("--merge: min_state.json was made with other shortest states")
        for d, m, n in COLUMNS:
            if (d, m, n) not in rerun:
                for s, values in old["f1"][f"{d}|{m}|{n}"].items():
                    if len(values) != args.seeds:
                        p.error(f"--merge: {len(values)} seeds stored, {args.seeds} asked")
                    results.update({(d, m, n, float(s), k): v for k, v in enumerate(values)})
        commands = [c for c in old.get("commands", [old["command"]]) if c != command] + [command]
    jobs = [(d, m, n, s, seed) for d, m, n in rerun for s in SECONDS for seed in seeds]
    with ProcessPoolExecutor(args.jobs, initializer=_one_thread) as pool:
        results.update(pool.map(_f1, jobs))
    minutes = (time.perf_counter() - t0) / 60

    def cell(d: str, m: str, n: float | None, s: float) -> tuple[float, float]:
        v = np.array([results[(d, m, n, s, seed)] for seed in range(args.seeds)])
        return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else 0.0

    heads = ["physio-pted, keymotion"] + [f"tutor {n:g} mm, {m}" for _, m, n in COLUMNS[1:]]
    lines = [
        "# The shortest state: motif-set F1 against `--min-state`",
        "",
        "Generated by the committed script; nothing below is typed in by hand. Regenerate with:",
        "",
        "```bash",
        *commands,
        "```",
        "",
        f"Mean ± sd of motif-set F1 over seeds 0–{args.seeds - 1} (TSMD protocol, tau = 0.5, "
        "as in [benchmarks.md](benchmarks.md)). Rows: the shortest time in one state "
        "(Viterbi with a minimum run of round(seconds × 25 Hz) frames); 0 is the per-frame "
        "argmax. `--method keymotion` uses 0.5 s by default, `keymotion-positions` 0. "
        "Columns: physio-pted (real IMU, repetitions of 2–10 s) with "
        "`--method keymotion`, and the simulated tutor's motif task (hand positions, strokes "
        "of 0.15–0.8 s) with `keymotion` and with `keymotion-positions`. Best of each "
        f"column in bold. The {'last merge' if args.merge else 'run'} took {minutes:.1f} min "
        f"on {os.cpu_count()} CPUs.",
        "",
        "| shortest state (s) | " + " | ".join(heads) + " |",
        "|---|" + "---|" * len(heads),
    ]
    best = {c: max(SECONDS, key=lambda s, c=c: cell(*c, s)[0]) for c in COLUMNS}
    for s in SECONDS:
        cells = []
        for c in COLUMNS:
            m, sd = cell(*c, s)
            text = f"{m:.3f} ± {sd:.3f}"
            cells.append(f"**{text}**" if best[c] == s else text)
        lines.append(f"| {s:g} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "min_state.md").write_text(text, encoding="utf-8")
    data = {
        "command": command,
        "commands": commands,
        "seconds": list(SECONDS),
        "columns": [dict(data=d, method=m, noise_mm=n) for d, m, n in COLUMNS],
        "f1": {
            f"{d}|{m}|{n}": {
                f"{s:g}": [results[(d, m, n, s, k)] for k in range(args.seeds)] for s in SECONDS
            }
            for d, m, n in COLUMNS
        },  # fmt: skip
        "minutes": minutes,
    }
    (args.out / "min_state.json").write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
