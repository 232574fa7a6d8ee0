"""SARM: E-step against brute force, M-step against least squares, EM invariants, errors."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment
from scipy.stats import multivariate_normal

from keymotion import SARM, SarmParams
from keymotion.datasets import make_motif_sessions, make_switching_ar
from keymotion.errors import InvalidInputError, InvalidTypeError, NotFittedError
from keymotion.sarm import (
    PAPER_SELF_TRANSITION,
    annealing_schedule,
    forward_backward,
    forward_filter,
    frame_loglik,
    m_step,
    min_duration_for,
    regressors,
    self_transition_for,
    smooth_eq7,
    sticky_transitions,
    window_features,
)


def random_params(rng, M=3, D=2, order=1, constant=100.0, dense_z=True) -> SarmParams:
    K = order * D + (constant is not None)
    A = rng.normal(0, 0.3, (M, D, K))
    if order:
        A[:, :, :D] += np.eye(D) * 0.8
        A[:, :, order * D :] *= 0.01  # keep the offset c * A[..., -1] of the order of the data
    Q = np.empty((M, D, D))
    for j in range(M):
        G = rng.normal(size=(D, D))
        Q[j] = G @ G.T + 0.5 * np.eye(D)
    Z = rng.dirichlet(np.ones(M), size=M) if dense_z else sticky_transitions(M, 0.9)
    pi = rng.dirichlet(np.ones(M))
    return SarmParams(A=A, Q=Q, Z=Z, pi=pi, order=order, constant=constant)


def brute_force(params: SarmParams, X):
    """Enumerate every state path of a tiny sequence: marginals, pairwise sums, log-lik."""
    p = params.order
    Phi = regressors(X, p, params.constant)
    Y = X[p:]
    n, M = len(Y), params.n_states
    logL = np.array(
        [
            [multivariate_normal(params.A[j] @ Phi[t], params.Q[j]).logpdf(Y[t]) for j in range(M)]
            for t in range(n)
        ]
    )
    shift = logL.max()
    L = np.exp(logL - shift)
    W = np.zeros((n, M))
    xi = np.zeros((M, M))
    total = 0.0
    best, best_path = -1.0, None
    for path in itertools.product(range(M), repeat=n):
        prob = params.pi[path[0]] * L[0, path[0]]
        for t in range(1, n):
            prob *= params.Z[path[t - 1], path[t]] * L[t, path[t]]
        total += prob
        for t in range(n):
            W[t, path[t]] += prob
        for t in range(1, n):
            xi[path[t - 1], path[t]] += prob
        if prob > best:
            best, best_path = prob, path
    return W / total, xi / total, np.log(total) + n * shift, np.array(best_path), logL


def hungarian_accuracy(pred, true):
    pred, true = np.concatenate(pred), np.concatenate(true)
    C = np.zeros((pred.max() + 1, true.max() + 1))
    np.add.at(C, (pred, true), 1)
    r, c = linear_sum_assignment(-C)
    return C[r, c].sum() / len(pred)


# ----------------------------------------------------------------- E-step references


@pytest.mark.parametrize("order", [0, 1, 2])
@pytest.mark.parametrize("dense_z", [True, False])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_e_step_matches_brute_force(seed, dense_z, order):
    rng = np.random.default_rng(seed)
    params = random_params(rng, M=3, D=2, order=order, dense_z=dense_z)
    X = rng.normal(0, 2.0, (5 + order, 2))
    W_ref, xi_ref, ll_ref, _, logL_ref = brute_force(params, X)

    logL = frame_loglik(params, X)
    np.testing.assert_allclose(logL, logL_ref, rtol=1e-10, atol=1e-10)

    W, xi, ll = forward_backward(logL, params.Z, params.pi)
    np.testing.assert_allclose(W, W_ref, atol=1e-12)
    np.testing.assert_allclose(xi, xi_ref.sum() * xi_ref / xi_ref.sum(), atol=1e-12)
    assert ll == pytest.approx(ll_ref, abs=1e-10)

    filtered, ll_f = forward_filter(logL, params.Z, params.pi)
    np.testing.assert_allclose(smooth_eq7(filtered, params.Z), W_ref, atol=1e-12)
    assert ll_f == pytest.approx(ll_ref, abs=1e-10)

    model = SARM.from_params(params)
    post = model.posterior(X)
    assert post.shape == (len(X), 3)
    np.testing.assert_allclose(post[order:], W_ref, atol=1e-12)
    np.testing.assert_array_equal(post[:order], np.repeat(post[order : order + 1], order, axis=0))
    assert model.score(X) == pytest.approx(ll_ref, abs=1e-10)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_viterbi_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    params = random_params(rng, M=3, D=2)
    X = rng.normal(0, 2.0, (7, 2))
    *_, best_path, _ = brute_force(params, X)
    path = SARM.from_params(params).decode(X, algorithm="viterbi")
    np.testing.assert_array_equal(path[1:], best_path)
    assert path[0] == path[1]


def run_lengths(path):
    change = np.flatnonzero(np.diff(path)) + 1
    return np.diff(np.concatenate(([0], change, [len(path)])))


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_min_duration_viterbi_matches_brute_force(seed, d):
    rng = np.random.default_rng(seed)
    params = random_params(rng, M=3, D=2, dense_z=bool(seed % 2))
    X = rng.normal(0, 3.0, (8, 2))  # 7 modelled steps
    logL = frame_loglik(params, X)
    best, best_path = -np.inf, None
    for path in itertools.product(range(3), repeat=len(logL)):
        runs = run_lengths(np.array(path))
        if len(runs) > 2 and runs[1:-1].min() < d:
            continue  # inner runs must last >= d; the first and last may be cut short
        lp = np.log(params.pi[path[0]]) + logL[0, path[0]]
        for t in range(1, len(path)):
            lp += np.log(params.Z[path[t - 1], path[t]]) + logL[t, path[t]]
        if lp > best + 1e-12:
            best, best_path = lp, path
    got = SARM.from_params(params).decode(X, algorithm="viterbi", min_duration=d)
    np.testing.assert_array_equal(got[1:], best_path)


def test_min_duration_removes_flicker_and_needs_viterbi():
    data = make_switching_ar(n_sessions=2, n_frames=300, n_regimes=3, random_state=0)
    model = SARM(n_states=6, n_iter=10, random_state=0).fit(data.sessions)
    for X in data.sessions:
        runs = run_lengths(model.decode(X, algorithm="viterbi", min_duration=5)[1:])
        assert runs[1:-1].min() >= 5
    with pytest.raises(InvalidInputError, match="needs algorithm='viterbi'"):
        model.decode(data.sessions[0], min_duration=3)
    with pytest.raises(InvalidInputError, match="min_duration must be an integer >= 1"):
        model.decode(data.sessions[0], algorithm="viterbi", min_duration=0)


def test_map_decode_is_posterior_argmax_with_low_index_ties():
    rng = np.random.default_rng(5)
    params = random_params(rng)
    X = rng.normal(size=(30, 2))
    model = SARM.from_params(params)
    np.testing.assert_array_equal(model.decode(X), model.posterior(X).argmax(axis=1))


def test_sessions_are_independent_and_lists_match_single_calls():
    rng = np.random.default_rng(7)
    params = random_params(rng, dense_z=False)
    sessions = [rng.normal(size=(n, 2)) for n in (12, 2, 30)]
    model = SARM.from_params(params)
    posts = model.posterior(sessions)
    for X, W in zip(sessions, posts, strict=True):
        np.testing.assert_allclose(W, model.posterior(X), atol=1e-13)
    assert model.score(sessions) == pytest.approx(sum(model.score(X) for X in sessions))


# ----------------------------------------------------------------- M-step references


def test_one_state_em_equals_ordinary_least_squares():
    data = make_switching_ar(n_sessions=3, n_frames=200, n_regimes=2, random_state=3)
    model = SARM(n_states=1, n_iter=3, random_state=0).fit(data.sessions)
    Phi = np.vstack([regressors(X, 1, 100.0) for X in data.sessions])
    Y = np.vstack([X[1:] for X in data.sessions])
    coef, *_ = np.linalg.lstsq(Phi, Y, rcond=None)
    np.testing.assert_allclose(model.params_.A[0], coef.T, rtol=1e-8, atol=1e-10)
    resid = Y - Phi @ coef
    Q = resid.T @ resid / len(Y) + 1e-6 * np.eye(3)
    np.testing.assert_allclose(model.params_.Q[0], Q, rtol=1e-8)
    assert np.ptp(model.loglik_history_) < 1e-6 * abs(model.loglik_history_[0])


def _two_state_m_step_case(seed: int, T: int):
    """A weighted AR(1) fit for state 0 and an empty state 1, with its least-squares answer.

    Returns the statistics and weights for :func:`m_step`, previous parameters, and state
    0's weighted least-squares coefficients and residual covariance (numpy's lstsq).
    """
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(T, 2)).cumsum(axis=0)
    Phi, Y = regressors(X, 1, 100.0), X[1:]
    w = rng.uniform(0.1, 1.0, len(Y))
    z = np.hstack([Phi, Y])
    stats = np.stack([(z * w[:, None]).T @ z, np.zeros((5, 5))])
    weights = np.array([w.sum(), 0.0])
    previous = random_params(rng, M=2, D=2)
    sw = np.sqrt(w)[:, None]
    coef, *_ = np.linalg.lstsq(Phi * sw, Y * sw, rcond=None)
    resid = Y - Phi @ coef
    return stats, weights, previous, coef.T, (resid * w[:, None]).T @ resid / w.sum()


def test_m_step_is_weighted_least_squares_and_skips_empty_states():
    stats, weights, previous, A_ls, Q_ls = _two_state_m_step_case(11, 100)
    A, Q = m_step(stats, weights, previous)
    np.testing.assert_allclose(A[0], A_ls, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(Q[0], Q_ls + 1e-6 * np.eye(2), rtol=1e-8)
    np.testing.assert_array_equal(A[1], previous.A[1])
    np.testing.assert_array_equal(Q[1], previous.Q[1])


def test_noise_floor_adds_its_variance_to_every_states_noise_and_leaves_a_alone():
    # state 0 has frames, state 1 none (it keeps its previous parameters, floor or not)
    stats, weights, previous, A_ls, Q_ls = _two_state_m_step_case(12, 80)
    s = 0.7
    A, Q = m_step(stats, weights, previous, reg_covar=0.0, noise_floor=s)
    np.testing.assert_allclose(A[0], A_ls, rtol=1e-9, atol=1e-12)  # least squares as before
    np.testing.assert_allclose(Q[0], Q_ls + s * s * np.eye(2), rtol=1e-8)
    np.testing.assert_array_equal(Q[1], previous.Q[1])
    # with reg_covar the two add up
    _, Q2 = m_step(stats, weights, previous, reg_covar=0.01, noise_floor=s)
    np.testing.assert_allclose(Q2[0], Q[0] + 0.01 * np.eye(2), rtol=1e-10)
    # 0 is the plain M-step, bit for bit
    plain = m_step(stats, weights, previous)
    zero = m_step(stats, weights, previous, noise_floor=0.0)
    np.testing.assert_array_equal(plain[0], zero[0])
    np.testing.assert_array_equal(plain[1], zero[1])


def test_noise_floor_setting_is_checked():
    X = np.cumsum(np.random.default_rng(0).normal(size=(60, 2)), axis=0)
    for bad in (-1.0, float("nan"), float("inf"), True, "1"):
        with pytest.raises(InvalidInputError, match="noise_floor must be None or a finite number"):
            SARM(n_states=2, n_iter=2, noise_floor=bad).fit(X)
    a = SARM(n_states=2, n_iter=3, random_state=0).fit(X)
    b = SARM(n_states=2, n_iter=3, random_state=0, noise_floor=0.0).fit(X)
    np.testing.assert_array_equal(a.params_.A, b.params_.A)  # 0: no floor
    c = SARM(n_states=2, n_iter=3, random_state=0, noise_floor=2.0).fit(X)
    assert np.linalg.eigvalsh(c.params_.Q).min() >= 4.0 - 1e-9
    assert "noise_floor=2.0" in repr(c)


def test_singular_gram_uses_pseudo_inverse():
    # One channel moves, the other stays put in this state's frames: the Gram matrix
    # of (x1, x2, c) is singular because x2 == c / 50.
    rng = np.random.default_rng(0)
    x1 = np.empty(60)
    x1[0] = 5.0
    for t in range(1, 60):
        x1[t] = 0.9 * x1[t - 1] + 1.0 + rng.normal(0, 0.01)
    X = np.column_stack([x1, np.full(60, 2.0)])
    Phi, Y = regressors(X, 1, 100.0), X[1:]
    z = np.hstack([Phi, Y])
    A, Q = m_step((z.T @ z)[None], np.array([59.0]), random_params(np.random.default_rng(0), 1, 2))
    assert np.all(np.isfinite(A)) and np.all(np.isfinite(Q))
    np.testing.assert_allclose(A[0] @ Phi.T, Y.T, atol=0.05)


# ----------------------------------------------------------------- EM behaviour


@pytest.mark.parametrize("fit_transitions", [False, True])
def test_em_log_likelihood_never_decreases(fit_transitions):
    data = make_motif_sessions(n_per_topic=2, n_frames=300, random_state=1)
    model = SARM(
        n_states=6,
        n_iter=25,
        fit_transitions=fit_transitions,
        fit_pi=fit_transitions,
        random_state=2,
    ).fit(data.sessions)
    hist = model.loglik_history_
    assert len(hist) == 26
    assert np.all(np.diff(hist) >= -1e-7 * np.abs(hist[1:]))
    assert hist[-1] > hist[0]
    if fit_transitions:
        np.testing.assert_allclose(model.params_.Z.sum(axis=1), 1.0)
        assert not np.allclose(model.params_.Z, sticky_transitions(6))
    else:
        np.testing.assert_array_equal(model.params_.Z, sticky_transitions(6))
        np.testing.assert_array_equal(model.params_.pi, np.full(6, 1 / 6))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_recovers_planted_switching_ar_up_to_relabelling(seed):
    data = make_switching_ar(n_sessions=5, n_frames=400, n_regimes=3, random_state=seed)
    model = SARM(n_states=3, n_iter=40, n_init=5, random_state=0).fit(data.sessions)
    assert hungarian_accuracy(model.decode(data.sessions), data.states) > 0.95
    assert hungarian_accuracy(model.decode(data.sessions, "viterbi"), data.states) > 0.95


def test_same_seed_same_result_and_restarts_keep_the_best():
    data = make_switching_ar(n_sessions=3, n_frames=200, random_state=4)
    a = SARM(n_states=3, n_iter=5, n_init=3, random_state=9).fit(data.sessions)
    b = SARM(n_states=3, n_iter=5, n_init=3, random_state=9).fit(data.sessions)
    np.testing.assert_array_equal(a.params_.A, b.params_.A)
    np.testing.assert_array_equal(a.loglik_history_, b.loglik_history_)
    assert a.loglik_history_[-1] == a.restart_logliks_.max()
    assert len(a.restart_logliks_) == 3
    assert a.restart_ == int(np.argmax(a.restart_logliks_))


def test_restart_gives_each_restart_as_its_own_fitted_model():
    data = make_switching_ar(n_sessions=3, n_frames=200, random_state=4)
    model = SARM(n_states=3, n_iter=5, n_init=3, random_state=9, sort_states=True)
    model.fit(data.sessions)
    kept = model.params_.A.copy()
    for i in range(3):
        # Restart i's parameters give the log-likelihood EM reported for restart i.
        one = model.restart(i)
        assert one.restart_ == i and one.loglik_history_[-1] == model.restart_logliks_[i]
        assert one.score(data.sessions) == pytest.approx(model.restart_logliks_[i], rel=1e-6)
        np.testing.assert_array_equal(one.restart_logliks_, model.restart_logliks_)
        assert np.all(np.diff(one.state_weights_) <= 0)  # sorted like the kept restart
    best = model.restart(model.restart_)
    np.testing.assert_array_equal(best.params_.A, kept)
    assert len({model.restart(i).params_.A.tobytes() for i in range(3)}) == 3
    np.testing.assert_array_equal(model.params_.A, kept)  # the model itself is unchanged
    for bad in (3, -1, 1.0, True):
        with pytest.raises(InvalidInputError, match="restart must be an integer in 0 .. 2"):
            model.restart(bad)
    with pytest.raises(NotFittedError):
        SARM().restart(0)


def test_sort_states_orders_letters_by_use_and_changes_nothing_else():
    data = make_switching_ar(n_sessions=3, n_frames=300, n_regimes=3, random_state=2)
    plain = SARM(n_states=4, n_iter=10, random_state=1, fit_transitions=True).fit(data.sessions)
    ranked = SARM(
        n_states=4, n_iter=10, random_state=1, fit_transitions=True, sort_states=True
    ).fit(data.sessions)
    assert np.all(np.diff(ranked.state_weights_) <= 0)
    order = np.argsort(-plain.state_weights_, kind="stable")
    np.testing.assert_array_equal(ranked.params_.A, plain.params_.A[order])
    np.testing.assert_array_equal(ranked.params_.Z, plain.params_.Z[np.ix_(order, order)])
    X = data.sessions[0]
    np.testing.assert_allclose(ranked.posterior(X), plain.posterior(X)[:, order], atol=1e-12)
    assert ranked.score(X) == pytest.approx(plain.score(X))
    np.testing.assert_allclose(ranked.state_weights_.sum(), sum(len(x) - 1 for x in data.sessions))


def test_tol_stops_early_and_marks_convergence():
    data = make_switching_ar(n_sessions=3, n_frames=200, random_state=4)
    model = SARM(n_states=3, n_iter=200, tol=1e-3, random_state=0).fit(data.sessions)
    assert model.converged_
    assert model.n_iter_ < 200
    assert len(model.loglik_history_) == model.n_iter_ + 1


def test_unreached_tol_warns():
    from keymotion.errors import ConvergenceWarning

    data = make_switching_ar(n_sessions=3, n_frames=200, random_state=4)
    with pytest.warns(ConvergenceWarning, match="did not reach tol"):
        SARM(n_states=3, n_iter=1, tol=1e-12, random_state=0).fit(data.sessions)


def test_degenerate_states_stay_finite():
    # Far more states than regimes: some end up with (almost) no weight.
    data = make_switching_ar(n_sessions=2, n_frames=400, n_regimes=1, random_state=0)
    model = SARM(n_states=8, n_iter=30, random_state=0).fit(data.sessions)
    for name in ("A", "Q"):
        assert np.all(np.isfinite(getattr(model.params_, name)))
    W = model.posterior(data.sessions[0])
    assert np.all(np.isfinite(W))
    np.testing.assert_allclose(W.sum(axis=1), 1.0)


def test_order_zero_is_a_gaussian_hmm():
    rng = np.random.default_rng(0)
    X = rng.normal([1.0, -2.0, 5.0], [1.0, 2.0, 0.5], size=(400, 3))
    model = SARM(n_states=1, n_iter=2, order=0, random_state=0).fit([X])
    np.testing.assert_allclose(model.params_.A[0, :, 0] * 100.0, X.mean(axis=0), rtol=1e-10)
    np.testing.assert_allclose(model.params_.Q[0], np.cov(X.T, bias=True) + 1e-6 * np.eye(3))
    assert model.posterior(X).shape == (400, 1)
    with pytest.raises(InvalidInputError, match="order=0 with constant=None"):
        SARM(n_states=1, order=0, constant=None).fit([X])


def test_constant_off_fits_a_pure_linear_model():
    data = make_switching_ar(n_sessions=2, n_frames=300, random_state=1)
    model = SARM(n_states=2, n_iter=3, constant=None, random_state=0).fit(data.sessions)
    assert model.params_.A.shape == (2, 3, 3)
    assert model.params_.constant is None


def test_paper_transition_matrix_and_4x4_form():
    Z = sticky_transitions(10)
    assert Z[0, 0] == 0.964
    np.testing.assert_allclose(Z[0, 1], 0.004)
    params = random_params(np.random.default_rng(0), M=2, D=3)
    full = params.transition_matrix(0)
    np.testing.assert_array_equal(full[3], [0, 0, 0, 1])
    x = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose((full @ np.append(x, 100.0))[:3], params.A[0] @ np.append(x, 100.0))


def test_documents_start_at_frame_one_and_tile_the_session():
    data = make_motif_sessions(n_per_topic=1, n_frames=200, random_state=0)
    model = SARM(n_states=4, n_iter=3, random_state=0).fit(data.sessions)
    docs = model.documents(data.sessions)
    states = model.decode(data.sessions)
    for doc, s, X in zip(docs, states, data.sessions, strict=True):
        assert doc.starts[0] == 1
        assert doc.n_frames == len(X) - 1
        np.testing.assert_array_equal(doc.states(), s[1:])


# ----------------------------------------------------------------- properties


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), M=st.integers(1, 4), T=st.integers(2, 40))
def test_posteriors_are_distributions(seed, M, T):
    rng = np.random.default_rng(seed)
    params = random_params(rng, M=M, D=2, dense_z=bool(seed % 2))
    X = rng.normal(0, 5.0, (T, 2))
    W = SARM.from_params(params).posterior(X)
    assert W.shape == (T, M)
    assert np.all(W >= 0)
    np.testing.assert_allclose(W.sum(axis=1), 1.0, atol=1e-12)


# ----------------------------------------------------------------- bad input


@pytest.fixture(scope="module")
def fitted():
    data = make_switching_ar(n_sessions=2, n_frames=200, random_state=0)
    return SARM(n_states=2, n_iter=2, random_state=0).fit(data.sessions)


@pytest.mark.parametrize(
    ("sessions", "error", "match"),
    [
        ([], InvalidInputError, "empty list"),
        ([np.ones(10)], InvalidInputError, r"shape \(10,\).*reshape"),
        ([np.ones((2, 3, 4))], InvalidInputError, "2-D"),
        ([np.zeros((1, 3))], InvalidInputError, "1 frame"),
        ([np.full((50, 2), np.nan)], InvalidInputError, "non-finite.*frame 0, channel 0"),
        ([np.array([[0.0, 1.0], [np.inf, 2.0], [1.0, 2.0]])], InvalidInputError, "frame 1"),
        ([np.array([["a", "b"], ["c", "d"]])], InvalidTypeError, "dtype"),
        ("abc", InvalidTypeError, "str"),
    ],
)
def test_bad_sessions_give_clear_errors(sessions, error, match):
    with pytest.raises(error, match=match):
        SARM(n_states=2).fit(sessions)


def test_constant_channel_is_rejected_with_a_hint():
    rng = np.random.default_rng(0)
    X = np.column_stack([rng.normal(size=300).cumsum(), np.full(300, 100.0)])
    with pytest.raises(InvalidInputError, match=r"Channel 1 is constant \(100\).*appends"):
        SARM(n_states=2).fit([X])


def test_too_few_frames_for_the_parameters():
    X = np.random.default_rng(0).normal(size=(40, 3)).cumsum(axis=0)
    with pytest.raises(InvalidInputError, match=r"39 modelled frames \(117 values\) for 10 states"):
        SARM(n_states=10).fit([X])
    # Every frame carries D values: 25 frames x 3 channels fit 2 states x 18 parameters.
    assert SARM(n_states=2, n_iter=2, random_state=0).fit([X[:26]]).params_.A.shape == (2, 3, 4)


def test_mismatched_channels_and_unfitted_use(fitted):
    with pytest.raises(InvalidInputError, match="Session 1 has 2 channels; expected 3"):
        SARM(n_states=2).fit([np.ones((50, 3)).cumsum(0), np.ones((50, 2))])
    with pytest.raises(InvalidInputError, match="expected 3 like the training data"):
        fitted.posterior(np.ones((10, 2)))
    with pytest.raises(NotFittedError, match="not fitted"):
        SARM().posterior(np.ones((10, 3)))
    with pytest.raises(InvalidInputError, match="'map' or 'viterbi'"):
        fitted.decode(np.ones((10, 3)), algorithm="best")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n_states": 0}, "n_states must be an integer >= 1, got 0"),
        ({"n_iter": 2.5}, "n_iter must be an integer"),
        ({"constant": 0}, "constant must be a finite non-zero"),
        ({"self_transition": 1.5}, "self_transition must be in"),
        ({"reg_covar": -1}, "reg_covar"),
        ({"init": "kmeans"}, "init must be one of 'random', 'windows', got 'kmeans'"),
        ({"init": "windows", "init_window": 0}, "init_window must be None or an integer >= 1"),
        ({"init": "windows", "init_window": 2.5}, "init_window must be None or an integer"),
        ({"adapt_prior": -1.0}, r"adapt_prior must be None or a finite number >= 0 \(frames\)"),
        ({"adapt_prior": float("nan")}, "adapt_prior must be None or a finite number"),
        ({"adapt_prior": True}, "adapt_prior must be None or a finite number"),
        ({"adapt_prior": "20"}, "adapt_prior must be None or a finite number"),
        ({"anneal": 0.0}, r"anneal must be None \(plain EM\) or .* in \(0, 1\], got 0.0"),
        ({"anneal": 1.5}, r"anneal must be None .* got 1.5; e.g. 0.1"),
        ({"anneal": True}, "anneal must be None"),
        ({"anneal": "0.1"}, "anneal must be None"),
    ],
)
def test_bad_hyperparameters(kwargs, match):
    X = np.random.default_rng(0).normal(size=(200, 3)).cumsum(axis=0)
    with pytest.raises(InvalidInputError, match=match):
        SARM(**kwargs).fit([X])


def test_bad_params_are_rejected():
    rng = np.random.default_rng(0)
    p = random_params(rng, M=2, D=2)
    with pytest.raises(InvalidInputError, match="Z row"):
        SarmParams(A=p.A, Q=p.Q, Z=np.array([[0.5, 0.4], [0.5, 0.5]]), pi=p.pi)
    with pytest.raises(InvalidInputError, match="last axis must be 3"):
        SarmParams(A=p.A[:, :, :2], Q=p.Q, Z=p.Z, pi=p.pi)
    with pytest.raises(InvalidInputError, match="not positive definite"):
        SARM.from_params(SarmParams(A=p.A, Q=-p.Q, Z=p.Z, pi=p.pi)).posterior(np.ones((5, 2)))


# --------------------------------------------------------------------------- sticky prior on Z


def test_self_transition_for_gives_the_target_mean_duration():
    p = self_transition_for(1.0, 25.0)
    assert 1.0 / (1.0 - p) == pytest.approx(25.0)
    # The paper's 0.964 at 25 Hz is a mean stay of about 1.1 s.
    assert 1.0 / (1.0 - PAPER_SELF_TRANSITION) / 25.0 == pytest.approx(1.11, abs=0.01)
    with pytest.raises(InvalidInputError, match="more than one frame"):
        self_transition_for(0.02, 25.0)
    with pytest.raises(InvalidInputError, match="rate"):
        self_transition_for(1.0, 0)


def test_min_duration_for_rounds_seconds_to_frames():
    assert min_duration_for(0.5, 25.0) == 12  # 12.5 rounds to even
    assert min_duration_for(0.5, 10.0) == 5
    assert min_duration_for(0.01, 25.0) == 1  # never below one frame
    for bad in (0, -1.0, float("nan"), True):
        with pytest.raises(InvalidInputError, match="min_state_s must be a positive number"):
            min_duration_for(bad, 25.0)
    with pytest.raises(InvalidInputError, match="rate must be a positive number"):
        min_duration_for(0.5, 0)


def test_transition_prior_is_a_dirichlet_map_between_learned_and_fixed_z():
    data = make_switching_ar(n_sessions=3, n_frames=300, n_regimes=3, random_state=4)
    Z0 = sticky_transitions(3, 0.9)

    def z(prior):
        m = SARM(n_states=3, n_iter=1, self_transition=0.9, fit_transitions=True,
                 transition_prior=prior, random_state=0).fit(data.sessions)  # fmt: skip
        return m.params_.Z

    z_ml, z_weak, z_strong = z(0.0), z(50.0), z(5000.0)
    # Same E-step, so each MAP row is the convex combination
    # (n_j Z_ml_j + s Z0_j) / (n_j + s) with n_j the expected transitions out of j.
    for zs, s in ((z_weak, 50.0), (z_strong, 5000.0)):
        lam = np.array(
            [np.linalg.lstsq((z_ml[j] - Z0[j])[:, None], zs[j] - Z0[j], rcond=None)[0][0]
             for j in range(3)]
        )  # fmt: skip
        assert np.allclose(lam[:, None] * (z_ml - Z0) + Z0, zs, atol=1e-10)
        n = s * lam / (1.0 - lam)  # implied transition counts: the same for both strengths
        if s == 50.0:
            n_weak = n
        else:
            assert np.allclose(n, n_weak, rtol=1e-6)
    assert np.all((lam > 0) & (lam < 1))
    assert np.abs(z_strong - Z0).max() < np.abs(z_weak - Z0).max() < np.abs(z_ml - Z0).max()
    with pytest.raises(InvalidInputError, match="transition_prior"):
        SARM(n_states=3, fit_transitions=True, transition_prior=-1.0).fit(data.sessions)


@pytest.mark.parametrize("order", [1, 2])
def test_transition_weight_is_the_prior_in_shares_of_the_data(order):
    data = make_switching_ar(n_sessions=3, n_frames=300, n_regimes=3, random_state=4)
    data.sessions[1] = data.sessions[1][:220]  # sessions of different lengths
    # T - order - 1 transitions per session (the chain starts at frame `order`), over M rows.
    per_row = sum(len(X) - order - 1 for X in data.sessions) / 3

    def fit(**prior):
        return SARM(n_states=3, n_iter=4, order=order, self_transition=0.9, fit_transitions=True,
                    random_state=0, **prior).fit(data.sessions)  # fmt: skip

    by_weight = fit(transition_weight=0.5)
    by_count = fit(transition_prior=0.5 * per_row)
    assert np.allclose(by_weight.params_.Z, by_count.params_.Z, atol=1e-10)
    assert np.allclose(by_weight.params_.A, by_count.params_.A, atol=1e-8)
    assert not np.allclose(by_weight.params_.Z, fit().params_.Z, atol=1e-3)
    with pytest.raises(InvalidInputError, match="transition_weight"):
        fit(transition_weight=-0.1)
    with pytest.raises(InvalidInputError, match="give one of them"):
        fit(transition_weight=0.5, transition_prior=10.0)


# --------------------------------------------------------------------------- initialisation


def test_window_features_are_standardised_local_mean_spread_and_speed():
    rng = np.random.default_rng(0)
    sessions = [rng.normal(size=(30, 2)).cumsum(axis=0), rng.normal(size=(17, 2))]
    window, order = 5, 1
    rows = []
    for X in sessions:
        T = len(X)
        change = [X[1] - X[0]] + [X[t] - X[t - 1] for t in range(1, T)]
        change = np.array(change)
        for t in range(order, T):
            # A centred window of 5 frames; past the ends the end frames repeat.
            idx = np.clip(np.arange(t - 2, t + 3), 0, T - 1)
            speed = np.sqrt((change[idx] ** 2).mean(axis=0))
            rows.append(np.r_[X[idx].mean(axis=0), X[idx].std(axis=0), speed])
    expected = np.array(rows)
    expected = (expected - expected.mean(axis=0)) / expected.std(axis=0)
    np.testing.assert_allclose(window_features(sessions, window, order), expected, atol=1e-9)


def test_window_features_only_centre_a_constant_column():
    X = np.c_[np.arange(20.0), np.full(20, 3.0)]
    F = window_features([X], 3)
    assert F.shape == (20, 6)
    np.testing.assert_array_equal(F[:, 1], 0.0)
    np.testing.assert_array_equal(F[:, 3], 0.0)
    np.testing.assert_array_equal(F[:, 4:], 0.0)  # a steady pace, and no motion at all
    # A one-frame session has no change: its speed is 0, not an error.
    F = window_features([X, X[:1] + 1.0], 3)
    assert F.shape == (21, 6) and np.isfinite(F).all()


def paced_regimes(seed):
    """Two regimes at the same posture and amplitude, one four times the other's pace."""
    rng = np.random.default_rng(seed)
    sessions, truth = [], []
    for _ in range(3):
        parts, labels = [], []
        for j in rng.permutation(np.repeat([0, 1], 2)):
            n = int(rng.integers(150, 200))
            phase = rng.uniform(0, 2 * np.pi)
            t = np.arange(n) * (0.4 if j == 0 else 1.6) + phase
            parts.append(np.c_[np.sin(t), np.cos(t)] + rng.normal(scale=0.05, size=(n, 2)))
            labels.append(np.full(n, j))
        sessions.append(np.vstack(parts))
        truth.append(np.concatenate(labels))
    return sessions, truth


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_windows_init_tells_regimes_apart_by_pace(seed):
    from keymotion.sarm import _kmeans_labels, init_windows

    sessions, truth = paced_regimes(seed)
    labels = np.concatenate([y[1:] for y in truth])
    D = sessions[0].shape[1]
    F = np.hstack([window_features(sessions, w, order=1) for w in init_windows(32)])
    speed = np.zeros(F.shape[1], dtype=bool)
    for k in range(3):  # each window's block: D means, D spreads, D speeds
        speed[k * 3 * D + 2 * D : (k + 1) * 3 * D] = True
    gap = np.abs(F[labels == 0].mean(axis=0) - F[labels == 1].mean(axis=0))
    # Every window spans whole turns of both circles: means and spreads agree,
    # the speeds differ by several standard deviations.
    assert gap[~speed].max() < 0.5 and gap[speed].min() > 1.5

    def found(columns):
        return sum(
            hungarian_accuracy([_kmeans_labels(columns, 2, np.random.default_rng(r))], [labels])
            > 0.95
            for r in range(10)
        )

    # k-means++ from one seed may still split along the 12 uninformative columns
    # (one reason the SARM restarts); without the speeds no start finds the paces.
    assert found(F) >= 2
    assert found(F[:, ~speed]) == 0


def piecewise_regimes(seed):
    """Three regimes that differ in posture and in rhythm: still, oscillating, trembling."""
    rng = np.random.default_rng(seed)
    sessions, truth = [], []
    for _ in range(3):
        parts, labels = [], []
        for j in rng.permutation(3):
            n = int(rng.integers(80, 120))
            t = np.arange(n)
            if j == 0:
                x = rng.normal(scale=0.2, size=(n, 2))
            elif j == 1:
                x = 5.0 + 3.0 * np.c_[np.sin(t / 3), np.cos(t / 3)]
                x += rng.normal(scale=0.2, size=(n, 2))
            else:
                x = np.array([-5.0, 5.0]) + rng.normal(scale=1.0, size=(n, 2))
            parts.append(x)
            labels.append(np.full(n, j))
        sessions.append(np.vstack(parts))
        truth.append(np.concatenate(labels))
    return sessions, truth


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_windows_init_starts_from_the_regimes_random_init_does_not(seed):
    sessions, truth = piecewise_regimes(seed)
    # n_iter=0: the states are those of the initial M-step alone.
    windows = SARM(n_states=3, n_iter=0, init="windows", init_window=15, random_state=seed)
    random = SARM(n_states=3, n_iter=0, random_state=seed)
    assert hungarian_accuracy(windows.fit(sessions).decode(sessions), truth) > 0.9
    assert hungarian_accuracy(random.fit(sessions).decode(sessions), truth) < 0.7
    # After EM both may find the regimes, but never a worse optimum from windows here.
    em_w = SARM(n_states=3, n_iter=20, init="windows", init_window=15, random_state=seed)
    em_r = SARM(n_states=3, n_iter=20, random_state=seed)
    assert em_w.fit(sessions).loglik_history_[-1] >= em_r.fit(sessions).loglik_history_[-1] - 1e-6


def test_windows_init_default_window_is_the_mean_state_duration():
    data = make_switching_ar(n_sessions=2, n_frames=300, random_state=3)
    for st_, frames in ((0.964, 28), (0.9, 10)):
        auto = SARM(n_states=3, n_iter=3, init="windows", self_transition=st_, random_state=5)
        given = SARM(
            n_states=3, n_iter=3, init="windows", init_window=frames, self_transition=st_,
            random_state=5,
        )  # fmt: skip
        np.testing.assert_array_equal(
            auto.fit(data.sessions).params_.A, given.fit(data.sessions).params_.A
        )
    other = SARM(n_states=3, n_iter=3, init="windows", init_window=5, random_state=5)
    assert not np.array_equal(other.fit(data.sessions).params_.A, auto.params_.A)


def test_windows_init_clusters_three_window_scales(monkeypatch):
    import keymotion.sarm as sarm_module
    from keymotion.sarm import init_windows

    assert init_windows(28) == (14, 28, 56) and init_windows(3) == (2, 3, 6)
    assert init_windows(1) == (1, 2)  # no window twice
    seen, clustered = [], []
    features, kmeans = sarm_module.window_features, sarm_module._kmeans_labels

    def spy_features(sessions, window, order=0):
        seen.append(window)
        return features(sessions, window, order)

    def spy_kmeans(F, k, rng):
        clustered.append(F)
        return kmeans(F, k, rng)

    monkeypatch.setattr(sarm_module, "window_features", spy_features)
    monkeypatch.setattr(sarm_module, "_kmeans_labels", spy_kmeans)
    data = make_switching_ar(n_sessions=2, n_frames=300, random_state=3)
    SARM(n_states=3, n_iter=1, init="windows", init_window=10).fit(data.sessions)
    assert seen == [5, 10, 20]
    D = data.sessions[0].shape[1]
    expected = np.hstack([features(data.sessions, w, 1) for w in (5, 10, 20)])
    assert clustered[0].shape == (2 * 299, 3 * 3 * D)
    np.testing.assert_array_equal(clustered[0], expected)


def test_windows_init_is_seeded_and_restarts_differ():
    data = make_switching_ar(n_sessions=3, n_frames=300, n_regimes=3, random_state=1)
    a = SARM(n_states=4, n_iter=5, n_init=3, init="windows", random_state=2).fit(data.sessions)
    b = SARM(n_states=4, n_iter=5, n_init=3, init="windows", random_state=2).fit(data.sessions)
    np.testing.assert_array_equal(a.params_.A, b.params_.A)
    np.testing.assert_array_equal(a.restart_logliks_, b.restart_logliks_)
    assert len(set(a.restart_logliks_.round(6))) > 1  # each restart its own k-means seed


def test_windows_init_on_long_recordings_fits_centroids_on_a_sample(monkeypatch):
    import keymotion.sarm as sarm_module

    sessions, truth = piecewise_regimes(0)
    monkeypatch.setattr(sarm_module, "INIT_SAMPLE", 300)  # of 811 modelled frames
    fit = lambda seed, n_iter=0: SARM(  # noqa: E731
        n_states=3, n_iter=n_iter, init="windows", init_window=15, random_state=seed
    ).fit(sessions)
    np.testing.assert_array_equal(fit(0).params_.A, fit(0).params_.A)
    # One k-means++ run on a third of the frames is a start, not a solution: most
    # starts already find the regimes, and a few EM iterations from any of them do.
    found = [hungarian_accuracy(fit(seed).decode(sessions), truth) > 0.9 for seed in range(10)]
    assert sum(found) >= 6
    assert all(hungarian_accuracy(fit(s, 10).decode(sessions), truth) > 0.95 for s in range(10))


def test_progress_bar_goes_to_stderr_on_a_terminal_and_is_silent_in_pipes(capsys, monkeypatch):
    import rich.console

    from keymotion.sarm import _NoBar, _progress_bar, _RichBar

    X = np.random.default_rng(0).normal(size=(60, 2)).cumsum(axis=0)
    # Piped (as under pytest): no bar, so logs get no blank lines.
    assert isinstance(_progress_bar(True, 3), _NoBar)
    SARM(n_states=2, n_iter=3, random_state=0, progress=True).fit([X])
    assert capsys.readouterr() == ("", "")
    monkeypatch.setattr(rich.console.Console, "is_terminal", property(lambda self: True))
    assert isinstance(_progress_bar(True, 3), _RichBar)
    assert isinstance(_progress_bar(False, 3), _NoBar)
    SARM(n_states=2, n_iter=3, random_state=0, progress=True).fit([X])
    out, _ = capsys.readouterr()
    assert out == ""  # the bar is drawn on stderr; stdout stays clean for results


# ----------------------------------------------------------------- adaptation (adapt_prior)


def _weighted_fit(Phi, Y, w, reg=1e-6):
    """Weighted least squares ``x_t ~ A phi_t`` and the weighted residual covariance."""
    sw = np.sqrt(w)[:, None]
    coef, *_ = np.linalg.lstsq(Phi * sw, Y * sw, rcond=None)
    resid = Y - Phi @ coef
    return coef.T, (resid * w[:, None]).T @ resid / w.sum() + reg * np.eye(Y.shape[1])


@pytest.mark.parametrize("prior", [0.0, 30.0])
def test_adapted_states_are_least_squares_on_the_group_plus_prior_frames(prior):
    # One state: every frame has weight 1, so a group's version must be the weighted
    # least-squares fit with weight 1 on its own frames and prior / n on every frame.
    data = make_switching_ar(n_sessions=3, n_frames=200, n_regimes=2, random_state=3)
    groups = ["a", "a", "b"]
    model = SARM(n_states=1, n_iter=3, adapt_prior=prior, random_state=0)
    model.fit(data.sessions, groups=groups)
    Phi = np.vstack([regressors(X, 1, 100.0) for X in data.sessions])
    Y = np.vstack([X[1:] for X in data.sessions])
    of_frame = np.concatenate(
        [[g] * (len(X) - 1) for g, X in zip(groups, data.sessions, strict=True)]
    )
    assert model.session_groups_ == ("a", "a", "b")
    assert list(model.group_params_) == ["a", "b"]
    for g in ("a", "b"):
        A, Q = _weighted_fit(Phi, Y, (of_frame == g) + prior / len(Y))
        np.testing.assert_allclose(model.group_params_[g].A[0], A, rtol=1e-7, atol=1e-9)
        np.testing.assert_allclose(model.group_params_[g].Q[0], Q, rtol=1e-7)
        np.testing.assert_array_equal(model.group_params_[g].Z, model.params_.Z)
    # the shared states are the pooled fit
    A, Q = _weighted_fit(Phi, Y, np.ones(len(Y)))
    np.testing.assert_allclose(model.params_.A[0], A, rtol=1e-7, atol=1e-9)


def test_a_strong_adapt_prior_gives_the_shared_model():
    data = make_switching_ar(n_sessions=3, n_frames=300, n_regimes=3, random_state=2)
    kwargs = dict(n_states=3, n_iter=15, init="windows", n_init=2, random_state=1)
    plain = SARM(**kwargs).fit(data.sessions)
    strong = SARM(**kwargs, adapt_prior=1e12).fit(data.sessions)
    np.testing.assert_allclose(strong.params_.A, plain.params_.A, rtol=1e-5, atol=1e-7)
    for version in strong.group_params_.values():
        np.testing.assert_allclose(version.A, plain.params_.A, rtol=1e-5, atol=1e-7)
    groups = list(strong.session_groups_)
    assert groups == [0, 1, 2]  # every session its own group by default
    for a, b in zip(
        strong.decode(data.sessions, group=groups), plain.decode(data.sessions), strict=True
    ):
        np.testing.assert_array_equal(a, b)
    assert not hasattr(plain, "group_params_")


def test_adapted_model_decodes_with_the_groups_version():
    data = make_switching_ar(n_sessions=4, n_frames=250, n_regimes=3, random_state=5)
    model = SARM(n_states=3, n_iter=10, adapt_prior=5.0, random_state=0)
    model.fit(data.sessions, groups=["p", "q", "p", "q"])
    X = data.sessions[1]
    own = SARM.from_params(model.group_params_["q"])
    np.testing.assert_array_equal(model.decode(X, group="q"), own.decode(X))
    np.testing.assert_array_equal(model.decode(X, "viterbi", 3, "q"), own.decode(X, "viterbi", 3))
    np.testing.assert_allclose(model.posterior(X, group="q"), own.posterior(X))
    shared = SARM.from_params(model.params_)
    np.testing.assert_array_equal(model.decode(X), shared.decode(X))  # a new recording
    both = model.decode(data.sessions[:2], group=["p", "q"])
    np.testing.assert_array_equal(both[1], own.decode(X))
    docs = model.documents(data.sessions, groups=model.session_groups_)
    assert docs[1].letters == own.documents([X])[0].letters
    # the versions differ from each other and from the shared states
    assert not np.allclose(model.group_params_["p"].A, model.group_params_["q"].A)


def test_adaptation_follows_sort_states_and_restarts():
    data = make_switching_ar(n_sessions=3, n_frames=300, n_regimes=3, random_state=2)
    kwargs = dict(n_states=4, n_iter=8, n_init=3, adapt_prior=10.0, random_state=1)
    plain = SARM(**kwargs).fit(data.sessions)
    ranked = SARM(**kwargs, sort_states=True).fit(data.sessions)
    order = np.argsort(-plain.state_weights_, kind="stable")
    for g in plain.group_params_:
        np.testing.assert_array_equal(ranked.group_params_[g].A, plain.group_params_[g].A[order])
        np.testing.assert_array_equal(ranked.group_params_[g].Z, ranked.params_.Z)
    versions = {ranked.restart(i).group_params_[0].A.tobytes() for i in range(3)}
    assert len(versions) == 3
    assert ranked.restart(ranked.restart_).group_params_[0].A.tobytes() == (
        ranked.group_params_[0].A.tobytes()
    )


def test_bad_groups_give_clear_errors():
    data = make_switching_ar(n_sessions=3, n_frames=200, random_state=4)
    with pytest.raises(InvalidInputError, match="groups= gives every session's group for adapt"):
        SARM(n_states=2).fit(data.sessions, groups=[0, 0, 1])
    adapted = SARM(n_states=2, n_iter=2, adapt_prior=10.0)
    with pytest.raises(InvalidInputError, match="groups has 2 labels for 3 sessions"):
        adapted.fit(data.sessions, groups=[0, 1])
    with pytest.raises(InvalidInputError, match="one label per session, got 'abc'"):
        adapted.fit(data.sessions, groups="abc")
    with pytest.raises(InvalidInputError, match="labels must be hashable"):
        adapted.fit(data.sessions, groups=[[0], [0], [1]])
    adapted.fit(data.sessions, groups=np.array([7, 7, 8]))
    assert adapted.session_groups_ == (7, 7, 8) and type(adapted.session_groups_[0]) is int
    X = data.sessions[0]
    with pytest.raises(
        InvalidInputError, match="group=9 is not a training group; the groups are 7, 8"
    ):
        adapted.decode(X, group=9)
    with pytest.raises(InvalidInputError, match="group has 1 labels for 2 arrays"):
        adapted.decode(data.sessions[:2], group=[7])
    plain = SARM(n_states=2, n_iter=2).fit(data.sessions)
    with pytest.raises(InvalidInputError, match="group=0 needs a model fitted with adapt_prior"):
        plain.posterior(X, group=0)


# ----------------------------------------------------------------- deterministic annealing


def test_annealing_schedule_rises_geometrically_over_the_first_half():
    betas = annealing_schedule(0.1, 10)
    assert betas.shape == (11,)
    np.testing.assert_allclose(betas[:5], 0.1 ** (1 - np.arange(5) / 5))
    np.testing.assert_array_equal(betas[5:], 1.0)
    assert np.all(np.diff(np.log(betas[:6])) == pytest.approx(-np.log(0.1) / 5))
    for plain in (None, 1.0):
        np.testing.assert_array_equal(annealing_schedule(plain, 7), np.ones(8))
    np.testing.assert_array_equal(annealing_schedule(0.1, 1), [1.0, 1.0])  # no half to anneal
    assert annealing_schedule(0.1, 0).tolist() == [1.0]


@pytest.mark.parametrize("beta", [0.05, 0.3, 1.0])
@pytest.mark.parametrize("seed", [0, 1])
def test_annealed_e_step_is_the_posterior_of_tempered_emissions(seed, beta):
    """The kernel's E-step at ``beta`` against enumeration with ``L_t(j) ** beta``."""
    rng = np.random.default_rng(seed)
    params = random_params(rng, M=3, D=2, order=1)
    X = rng.normal(0, 2.0, (6, 2))
    _, _, _, _, logL = brute_force(params, X)
    paths = np.array(list(itertools.product(range(3), repeat=len(X) - 1)))
    logp = np.log(params.pi[paths[:, 0]]) + beta * logL[np.arange(len(X) - 1), paths].sum(axis=1)
    logp += np.log(params.Z[paths[:, :-1], paths[:, 1:]]).sum(axis=1)
    prob = np.exp(logp - logp.max())
    prob /= prob.sum()
    W_ref = np.stack([np.bincount(paths[:, t], prob, minlength=3) for t in range(len(X) - 1)])
    xi_ref = np.zeros((3, 3))
    for t in range(1, len(X) - 1):
        np.add.at(xi_ref, (paths[:, t - 1], paths[:, t]), prob)

    model = SARM.from_params(params, fit_transitions=True)
    data = model._prepare([X], fitting=False)
    ll, _, wsum, xi, w_first = model._e_step_kernel(data, params, True, beta)
    np.testing.assert_allclose(w_first[0], W_ref[0], atol=1e-12)
    np.testing.assert_allclose(wsum[0], W_ref.sum(axis=0), atol=1e-12)
    np.testing.assert_allclose(xi[0], xi_ref, atol=1e-12)
    # its log-likelihood is the tempered objective's: log sum_paths pi Z... L ** beta
    tempered = np.log(params.pi[paths[:, 0]]) + beta * logL[np.arange(len(X) - 1), paths].sum(1)
    tempered += np.log(params.Z[paths[:, :-1], paths[:, 1:]]).sum(axis=1)
    assert ll.sum() == pytest.approx(np.logaddexp.reduce(tempered), abs=1e-9)


def test_anneal_one_is_plain_em_and_annealing_changes_the_fit():
    data = make_switching_ar(n_sessions=3, n_frames=300, random_state=4)
    kw = dict(n_states=3, n_iter=12, init="windows", fit_transitions=True, random_state=0)
    plain = SARM(**kw).fit(data.sessions)
    one = SARM(**kw, anneal=1.0).fit(data.sessions)
    np.testing.assert_array_equal(one.params_.A, plain.params_.A)
    np.testing.assert_array_equal(one.loglik_history_, plain.loglik_history_)
    hot = SARM(**kw, anneal=0.05).fit(data.sessions)
    assert not np.allclose(hot.params_.A, plain.params_.A)
    # the second half is plain EM: its log-likelihoods never decrease
    tail = hot.loglik_history_[6:]
    assert np.all(np.diff(tail) >= -1e-7 * np.abs(tail[1:]))
    assert hot.restart_logliks_[0] == hot.loglik_history_[-1]
    again = SARM(**kw, anneal=0.05).fit(data.sessions)
    np.testing.assert_array_equal(again.params_.A, hot.params_.A)


def test_annealing_tests_convergence_only_at_full_temperature():
    data = make_switching_ar(n_sessions=2, n_frames=300, random_state=5)
    kw = dict(n_states=3, n_iter=40, random_state=1, tol=1e9)  # any gain "converges"
    assert SARM(**kw).fit(data.sessions).n_iter_ == 1
    annealed = SARM(**kw, anneal=0.2).fit(data.sessions)
    assert annealed.n_iter_ == 21  # E-step 20 is the first at beta = 1, 21 the first test
    assert annealed.converged_


def test_annealing_tempers_every_groups_e_step(monkeypatch):
    data = make_switching_ar(n_sessions=4, n_frames=250, random_state=6)
    kw = dict(n_states=3, n_iter=10, adapt_prior=20.0, random_state=0)
    groups = ["a", "a", "b", "b"]
    plain = SARM(**kw).fit(data.sessions, groups=groups)
    seen = []
    kernel = SARM._e_step_kernel

    def spy(self, data_, params, want_stats, beta=1.0):
        seen.append((len(data_.lengths), beta))
        return kernel(self, data_, params, want_stats, beta)

    monkeypatch.setattr(SARM, "_e_step_kernel", spy)
    hot = SARM(**kw, anneal=0.1).fit(data.sessions, groups=groups)
    assert set(hot.group_params_) == {"a", "b"}
    # one kernel call per group (two sessions each) per E-step, all at the schedule's beta
    expected = [b for b in annealing_schedule(0.1, 10) for _ in range(2)]
    assert [n for n, _ in seen] == [2] * len(expected)
    np.testing.assert_allclose([b for _, b in seen], expected)
    assert hot.loglik_history_[0] != pytest.approx(plain.loglik_history_[0], rel=1e-3)


def test_rest_anchor_models_the_sessions_less_their_rest_posture():
    """SARM(rest_anchor=k) is the plain SARM of X - rest_posture(X, k), in every method."""
    from keymotion.movement import rest_posture
    from keymotion.tutor import SimulatedTutor

    recs = SimulatedTutor().record_sessions(np.random.default_rng(1), n_per_topic=1)
    sessions = [r.X for r in recs]
    relative = [X - rest_posture(X, 25) for X in sessions]
    a = SARM(n_states=4, n_iter=4, random_state=0, rest_anchor=25).fit(sessions)
    b = SARM(n_states=4, n_iter=4, random_state=0).fit(relative)
    np.testing.assert_allclose(a.params_.A, b.params_.A)
    np.testing.assert_allclose(a.params_.Q, b.params_.Q)
    X, R = sessions[0], relative[0]
    np.testing.assert_allclose(a.posterior(X), b.posterior(R))
    np.testing.assert_array_equal(
        a.decode(X, algorithm="viterbi"), b.decode(R, algorithm="viterbi")
    )
    np.testing.assert_allclose(a.frame_loglik(X), b.frame_loglik(R))
    assert a.score(sessions) == pytest.approx(b.score(relative))
    assert a.documents(sessions) == b.documents(relative)
    for bad in (0, 2.5, True, "1 s"):
        with pytest.raises(InvalidInputError, match="rest_anchor must be None or an integer"):
            SARM(rest_anchor=bad).fit(sessions)
