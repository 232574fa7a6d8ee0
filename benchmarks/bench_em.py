"""EM speed of keymotion's SARM against dynamax's LinearAutoregressiveHMM.

Workload (issue 2): M = 10 states, 3 channels + the constant (D = 4 in the
paper's notation), 2,000 sessions x 500 frames = 10^6 frames, fixed sticky Z
(the paper's default) and, as a second row, learned Z.

    python benchmarks/bench_em.py            # keymotion rows (+ dynamax if installed)
    python benchmarks/bench_em.py --quick    # 200 sessions, for a smoke run

Times one EM iteration (E-step + M-step) after warm-up, best of ``--repeat``
runs, in this process. Peak memory is the process's peak RSS (ru_maxrss), which
includes the Python interpreter, numpy, numba and the data itself.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from keymotion.datasets import make_switching_ar
from keymotion.sarm import INITS, SARM


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def time_keymotion(sessions, n_states: int, n_iter: int, repeat: int, **kw) -> float:
    """Seconds per EM iteration: (time of n_iter + 1 iterations - time of 1) / n_iter."""
    SARM(n_states=n_states, n_iter=1, random_state=0, **kw).fit(sessions[:4])  # compile/load
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        SARM(n_states=n_states, n_iter=1, random_state=0, **kw).fit(sessions)
        t1 = time.perf_counter()
        SARM(n_states=n_states, n_iter=1 + n_iter, random_state=0, **kw).fit(sessions)
        t2 = time.perf_counter()
        best = min(best, ((t2 - t1) - (t1 - t0)) / n_iter)
    return best


_FIRST_FIT = """
import time
t0 = time.perf_counter()
import numpy as np
from keymotion import SARM
X = np.random.default_rng(0).normal(size=(300, 3)).cumsum(axis=0)
SARM(n_states=3, n_iter=2, random_state=0).fit([X, X[::-1].copy()]).posterior(X)
print(time.perf_counter() - t0)
"""


def first_fit_seconds(cache_dir: str) -> float:
    """Import + first small fit in a new Python process with numba's cache in ``cache_dir``."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run(
        [sys.executable, "-c", _FIRST_FIT], capture_output=True, text=True, check=True, env=env
    )
    return float(out.stdout.strip().splitlines()[-1])


def start_seconds(sessions, n_states: int, repeat: int, init: str) -> float:
    """Seconds of one EM start: the initial responsibilities and the first M-step."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        SARM(n_states=n_states, n_iter=0, init=init, random_state=0).fit(sessions)
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sessions", type=int, default=2000)
    parser.add_argument("--frames", type=int, default=500)
    parser.add_argument("--states", type=int, default=10)
    parser.add_argument("--iters", type=int, default=5)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--no-dynamax", action="store_true")
    args = parser.parse_args(argv)
    if args.quick:
        args.sessions, args.repeat = 200, 1
    data = make_switching_ar(
        n_sessions=args.sessions, n_frames=args.frames, n_regimes=args.states, random_state=0
    )
    sessions = data.sessions
    n = args.sessions * args.frames
    rows = []
    t = time_keymotion(sessions, args.states, args.iters, args.repeat)
    rows.append(("keymotion SARM, fixed sticky Z (paper)", "float64", t, peak_rss_mb()))
    t = time_keymotion(
        sessions, args.states, args.iters, args.repeat, fit_transitions=True, fit_pi=True
    )
    rows.append(("keymotion SARM, learned Z and pi", "float64", t, peak_rss_mb()))
    if not args.no_dynamax:
        sys.path.insert(0, str(Path(__file__).parent))
        from _dynamax_reference import dynamax_em_seconds_per_iter

        stacked = np.stack(sessions)
        for x64 in (False, True):
            t = dynamax_em_seconds_per_iter(stacked, args.states, x64=x64)
            if t is None:
                print("dynamax not installed (pip install 'keymotion[bench]'); skipping it.")
                break
            rows.append(
                (
                    "dynamax LinearAutoregressiveHMM",
                    "float64" if x64 else "float32",
                    t,
                    peak_rss_mb(),
                )
            )
    ref = rows[0][2]
    starts = {init: start_seconds(sessions, args.states, args.repeat, init) for init in INITS}
    with tempfile.TemporaryDirectory() as cache:
        cold = [first_fit_seconds(cache) for _ in range(2)]  # empty cache, then filled
    print(
        f"\n{args.sessions} sessions x {args.frames} frames = {n:,} frames, "
        f"M = {args.states}, 3 channels + constant\n"
    )
    print("| method | dtype | s / EM iteration | vs keymotion | peak RSS so far (MB) |")
    print("|---|---|---|---|---|")
    for name, dtype, t, rss in rows:
        print(f"| {name} | {dtype} | {t:.3f} | {t / ref:.1f}x | {rss:.0f} |")
    print(
        "\nOne EM start (initial responsibilities, first M-step, the final E-step): "
        + ", ".join(f"init={k!r} {v:.2f} s" for k, v in starts.items())
        + " (once per restart)."
    )
    print(
        f"\nImport + first small fit in a new process: {cold[0]:.1f} s with an empty numba "
        f"cache (compiles), {cold[1]:.1f} s in the next process (loads the cache)."
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
