"""Prototype, not part of keymotion: a version of every state per person or recording (issue 6).

    python benchmarks/explore_adapted_states.py --group person --strength 20 --seeds 20
    python benchmarks/explore_adapted_states.py --group recording --strength 20 --seeds 20

docs/demo.md, "A lead: each person's own version of every state". On mocap6,
one SARM state often covers a behaviour for one of the two people and another
state covers it for the other (``benchmarks/diagnose_mocap6.py``). Here every
state ``j`` has, for every group ``g`` (person or recording), its own AR matrix
and noise covariance, tied to the state's shared ones by a conjugate-style
prior worth ``strength`` frames (MAP adaptation, Gauvain and Lee 1994)::

    A_jg = (S_xphi_jg + s A_j C_j) (S_phiphi_jg + s C_j)^-1
    Q_jg = (R_jg + s Q_j) / (n_jg + s)

with ``A_j, Q_j`` the pooled maximum-likelihood fit, ``C_j`` the state's mean
regressor second moment and ``R_jg`` the group's weighted residual scatter.
Everything else is ``METHODS["keymotion"]``: windowed start, 3 restarts kept by
likelihood, 50 EM iterations, transitions learned under the sticky prior,
Viterbi with every state at least 0.5 s. A very large strength gives the
method's own result. EM runs in NumPy with a loop over sessions, so it is
slower than the SARM (about 4 s per seed here).
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from keymotion import sarm as S
from keymotion.evaluation import frame_scores
from keymotion.pipeline import KeyMotionLearner
from keymotion.realdata import load_mocap6


def regressors(X: np.ndarray, constant: float) -> tuple[np.ndarray, np.ndarray]:
    """``(phi_t, x_t)`` for ``t = 1 .. T-1`` of a first-order AR with a constant."""
    return np.hstack([X[:-1], np.full((len(X) - 1, 1), constant)]), X[1:]


def adapted_m_step(sessions, weights, group, n_groups, strength, reg=1e-6):
    """Per-group ``A`` (G, M, D, K) and ``Q`` (G, M, D, D) from per-session responsibilities."""
    M = weights[0].shape[1]
    D = sessions[0].shape[1]
    K = D + 1
    Spp = np.zeros((n_groups, M, K, K))
    Sxp = np.zeros((n_groups, M, D, K))
    Sxx = np.zeros((n_groups, M, D, D))
    n = np.zeros((n_groups, M))
    for X, W, g in zip(sessions, weights, group, strict=True):
        P, Y = regressors(X, S.PAPER_CONSTANT)
        Spp[g] += np.einsum("tj,tk,tl->jkl", W, P, P)
        Sxp[g] += np.einsum("tj,td,tk->jdk", W, Y, P)
        Sxx[g] += np.einsum("tj,td,te->jde", W, Y, Y)
        n[g] += W.sum(0)
    A = np.zeros((n_groups, M, D, K))
    Q = np.zeros((n_groups, M, D, D))
    ridge = 1e-8 * np.eye(K)
    for j in range(M):
        total = max(n[:, j].sum(), 1e-9)
        shared_A = Sxp[:, j].sum(0) @ np.linalg.pinv(Spp[:, j].sum(0) + ridge)
        C = Spp[:, j].sum(0) / total
        scatter = []
        for g in range(n_groups):
            A[g, j] = (Sxp[g, j] + strength * shared_A @ C) @ np.linalg.pinv(
                Spp[g, j] + strength * C + ridge
            )
            Ag = A[g, j]
            scatter.append(Sxx[g, j] - Ag @ Sxp[g, j].T - Sxp[g, j] @ Ag.T + Ag @ Spp[g, j] @ Ag.T)
        shared_Q = sum(scatter) / total
        for g in range(n_groups):
            q = (scatter[g] + strength * shared_Q) / (n[g, j] + strength) + reg * np.eye(D)
            Q[g, j] = 0.5 * (q + q.T)
    return A, Q


def fit_adapted(sessions, group, n_states, rate, strength, seed, n_iter=50, n_init=3):
    """Parameters of every group (list of SarmParams) and the learner they came from."""
    n_groups = int(max(group)) + 1
    learner = KeyMotionLearner.from_method(
        "keymotion", rate=rate, n_states=n_states, random_state=seed
    )
    model = learner.sarm
    data = model._prepare(sessions, fitting=True)
    rng = np.random.default_rng(seed)
    M = model.n_states
    cuts = np.cumsum([len(X) - 1 for X in sessions])[:-1]
    best = None
    for _ in range(n_init):
        weights = np.split(model._initial_weights(data, rng), cuts)
        params = model._initial_params(sessions[0].shape[1])
        Z, pi, pairs = params.Z, params.pi, None
        for _ in range(n_iter + 1):
            A, Q = adapted_m_step(sessions, weights, group, n_groups, strength)
            if pairs is not None:
                counts = sum(pairs)
                counts = counts + 0.5 * counts.sum() / M * S.sticky_transitions(
                    M, model.self_transition
                )
                Z = counts / counts.sum(1, keepdims=True)
            per_group = [
                dataclasses.replace(params, A=A[g], Q=Q[g], Z=Z, pi=pi) for g in range(n_groups)
            ]
            weights, pairs, loglik = [], [], 0.0
            for X, g in zip(sessions, group, strict=True):
                W, xi, ll = S.forward_backward(S.frame_loglik(per_group[g], X), Z, pi)
                weights.append(W)
                pairs.append(xi)
                loglik += ll
        if best is None or loglik > best[0]:
            best = (loglik, per_group)
    return best[1], learner


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--group", choices=["person", "recording"], default="person")
    parser.add_argument("--strength", type=float, default=20.0, help="prior, in frames")
    parser.add_argument("--seeds", type=int, default=10, help="seeds 0 .. N-1")
    parser.add_argument("--data-root", type=Path, default=None, help="folder holding mocap6/")
    args = parser.parse_args(argv)
    data = load_mocap6(None if args.data_root is None else args.data_root / "mocap6")
    names = [n.split("_")[0] if args.group == "person" else n for n in data.session_names]
    group = [sorted(set(names)).index(n) for n in names]
    scores = []
    for seed in range(args.seeds):
        per_group, learner = fit_adapted(
            data.sessions, group, len(data.label_names), data.rate, args.strength, seed
        )
        states = [
            S.SARM.from_params(per_group[g]).decode(
                X, algorithm="viterbi", min_duration=learner.min_duration
            )
            for X, g in zip(data.sessions, group, strict=True)
        ]
        scores.append(frame_scores(data.labels, states, skip_first=1).hamming)
        print(f"seed {seed}: Hamming {scores[-1]:.3f}", flush=True)
    print(
        f"{args.group}, strength {args.strength:g} frames, seeds 0-{args.seeds - 1}: "
        f"Hamming {np.mean(scores):.3f} ± {np.std(scores, ddof=1):.3f}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
