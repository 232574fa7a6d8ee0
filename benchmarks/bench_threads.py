"""EM time per iteration with numba's threads on an idle and on a busy machine.

    python benchmarks/bench_threads.py            # idle, then every core busy
    python benchmarks/bench_threads.py --busy 1   # one core busy only

The E-step is one numba kernel, parallel over sessions. Its OpenMP workers, by
default, spin while they wait for work; when other processes hold every core
(parallel jobs over seeds, a CI runner, a test runner), each parallel region then
waits for a worker the scheduler has set aside. keymotion sets
``OMP_WAIT_POLICY=PASSIVE`` on import unless the user set it (workers sleep while
they wait). This times one EM iteration (learned ``Z``, 10 states, 3 channels,
sessions of 500 frames) for a few numbers of sessions, with one thread and with
all, under both wait policies, first on an idle machine and then with ``--busy``
other jobs running beside it (default: one per core; each fits SARMs on one
thread, as parallel jobs over seeds do). Each setting runs
in a fresh process, because OpenMP reads the policy once, when it starts.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import subprocess
import sys
import time

SIZES = (6, 21, 200, 2000)  # sessions of 500 frames: mocap6-, tutor-, large-sized


def _busy(stop) -> None:  # pragma: no cover - another job on the machine
    """Fit SARMs on one thread until told to stop, as a job running beside this one."""
    import numba

    from keymotion.datasets import make_switching_ar
    from keymotion.sarm import SARM

    numba.set_num_threads(1)
    sessions = make_switching_ar(n_sessions=20, n_frames=500, random_state=1).sessions
    while not stop.is_set():
        SARM(n_states=8, n_iter=5, random_state=0, fit_transitions=True).fit(sessions)


def _child(threads: int) -> dict[int, float]:
    import numba
    import numpy as np

    from keymotion.datasets import make_switching_ar
    from keymotion.sarm import SARM

    numba.set_num_threads(threads)
    sessions = make_switching_ar(
        n_sessions=max(SIZES), n_frames=500, n_regimes=10, random_state=0
    ).sessions
    SARM(n_states=10, n_iter=1, random_state=0, fit_transitions=True).fit(sessions[:4])
    out = {}
    for n in SIZES:
        sub, best = sessions[:n], np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            SARM(n_states=10, n_iter=1, random_state=0, fit_transitions=True).fit(sub)
            t1 = time.perf_counter()
            SARM(n_states=10, n_iter=6, random_state=0, fit_transitions=True).fit(sub)
            t2 = time.perf_counter()
            best = min(best, ((t2 - t1) - (t1 - t0)) / 5)
        out[n] = best
    return out


def _run(policy: str, threads: int) -> dict[int, float]:
    env = {**os.environ, "OMP_WAIT_POLICY": policy}
    cmd = [sys.executable, __file__, "--child", str(threads)]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return {int(k): v for k, v in json.loads(out.stdout.strip().splitlines()[-1]).items()}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--busy", type=int, default=os.cpu_count() or 1, help="other jobs")
    p.add_argument("--child", type=int, default=0, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child:
        print(json.dumps(_child(args.child)))
        return 0
    cores = os.cpu_count() or 1
    print(f"{cores} CPUs; ms per EM iteration, sessions of 500 frames, 10 states, learned Z")
    print(f"| machine | wait policy | threads | {' | '.join(f'{n} sessions' for n in SIZES)} |")
    print("|---|---|---|" + "---|" * len(SIZES))
    for busy in (0, args.busy):
        stop = mp.get_context("spawn").Event()
        hogs = [
            mp.get_context("spawn").Process(target=_busy, args=(stop,), daemon=True)
            for _ in range(busy)
        ]
        for h in hogs:
            h.start()
        try:
            for policy in ("ACTIVE", "PASSIVE"):
                for threads in sorted({1, cores}):
                    ms = _run(policy, threads)
                    cells = " | ".join(f"{1e3 * ms[n]:.1f}" for n in SIZES)
                    where = "idle" if not busy else f"{busy} busy processes"
                    print(f"| {where} | {policy.lower()} | {threads} | {cells} |", flush=True)
        finally:
            stop.set()
            for h in hogs:
                h.join()
    return 0


if __name__ == "__main__":
    sys.exit(main())
