"""Switching autoregressive model (SARM), fitted by EM over several sessions (SPEC §2).

Model (paper Eq. 1, SPEC 2.1–2.2). A hidden Markov chain ``s_t`` with
transition matrix ``Z(i, j) = Pr(s_t = j | s_{t-1} = i)`` switches between
``M`` linear AR regimes::

    x_t = A_j phi_t + v_t,   v_t ~ N(0, Q_j),   j = s_t,
    phi_t = (x_{t-1}, ..., x_{t-p}, c).

Users pass their channels (e.g. hand x, y, z in mm); the model appends the
constant ``c`` itself (paper: ``c = 100``). Appending ``c`` to ``x_t`` and
fitting a 4x4 ``A_j`` whose last row is fixed to ``(0, 0, 0, 1)``, as SPEC 2.2
specifies, is exactly this model: the constant's own row is never fitted and its
noise is identically zero, so ``A`` here stores only the fitted rows, shape
``(M, D, p*D + 1)``, and ``Q`` is ``(M, D, D)``.

Time index (SPEC 2.3). A session's first ``p`` frames have no (complete)
regressor, so the chain and the likelihood run over frames ``p .. T-1``
(0-based; the paper's ``t = 2..T`` for ``p = 1``). ``pi`` is the distribution
of the state at frame ``p``. Arrays "aligned with the input" repeat the state
or posterior of frame ``p`` on frames ``0 .. p-1``; documents start at frame
``p``.

The pure functions below (``frame_loglik``, ``forward_filter``,
``smooth_eq7``, ``forward_backward``, ``m_step``) are usable on their own; the
estimator :class:`SARM` wires them, with the hot loops compiled by numba.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import numbers
import warnings
from collections.abc import Hashable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal, overload

import numpy as np
from scipy import linalg
from scipy.cluster.vq import kmeans2, vq
from scipy.ndimage import uniform_filter1d

from . import _kernels
from ._types import FloatArray, IntArray
from .documents import Document, compress
from .errors import ConvergenceWarning, InvalidInputError, InvalidTypeError, NotFittedError
from .movement import rest_posture

__all__ = [
    "SARM",
    "SarmParams",
    "annealing_schedule",
    "forward_backward",
    "forward_filter",
    "frame_loglik",
    "init_windows",
    "min_duration_for",
    "m_step",
    "smooth_eq7",
    "self_transition_for",
    "sticky_transitions",
    "window_features",
]

#: The paper's fixed self-transition probability (§3.1).
PAPER_SELF_TRANSITION = 0.964
#: The paper's constant term appended to the position (§3.1), in mm.
PAPER_CONSTANT = 100.0
#: A state whose total posterior weight falls below this keeps its parameters (SPEC 2.6).
MIN_STATE_WEIGHT = 1e-8


# --------------------------------------------------------------------------- parameters


@dataclass(frozen=True, eq=False)
class SarmParams:
    """Parameters of a SARM (paper Eqs. 1, 6; SPEC 2.1–2.2).

    Attributes
    ----------
    A : ndarray, shape (M, D, K)
        Regression matrices: state ``j`` predicts ``x_t = A[j] @ phi_t``, with
        ``phi_t = (x_{t-1}, ..., x_{t-p}, c)`` of length ``K = p*D + 1`` (or
        ``p*D`` without a constant).
    Q : ndarray, shape (M, D, D)
        Noise covariances, symmetric positive definite.
    Z : ndarray, shape (M, M)
        Transition matrix, ``Z[i, j] = Pr(s_t = j | s_{t-1} = i)``; rows sum to 1.
    pi : ndarray, shape (M,)
        Distribution of the first modelled state (frame ``p``).
    order : int
        AR order ``p``.
    constant : float or None
        The constant ``c`` appended to the regressor; None for a model without offset.
    """

    A: FloatArray
    Q: FloatArray
    Z: FloatArray
    pi: FloatArray
    order: int = 1
    constant: float | None = PAPER_CONSTANT

    def __post_init__(self) -> None:
        A = _readonly(self.A, "A", ndim=3)
        M, D, K = A.shape
        if self.order < 0 or int(self.order) != self.order:
            raise InvalidInputError(f"order must be an integer >= 0, got {self.order!r}.")
        if self.order == 0 and self.constant is None:
            raise InvalidInputError(
                "order=0 with constant=None leaves nothing to regress on; an order-0 model "
                "(a Gaussian HMM, x_t = b_j + v_t) needs the constant."
            )
        if self.constant is not None and (not math.isfinite(self.constant) or self.constant == 0):
            raise InvalidInputError(
                f"constant must be a finite non-zero number or None, got {self.constant!r}."
            )
        expected_k = self.order * D + (self.constant is not None)
        if K != expected_k:
            raise InvalidInputError(
                f"A has shape {A.shape}; with D={D} channels, order={self.order} and "
                f"constant={self.constant} its last axis must be {expected_k}."
            )
        Q = _readonly(self.Q, "Q", shape=(M, D, D))
        Z = _readonly(self.Z, "Z", shape=(M, M))
        pi = _readonly(self.pi, "pi", shape=(M,))
        if np.any(Z < 0) or not np.allclose(Z.sum(axis=1), 1.0, atol=1e-8):
            row = int(np.argmax(np.abs(Z.sum(axis=1) - 1.0)))
            raise InvalidInputError(
                f"Z row {row} sums to {Z[row].sum():.6g} (min entry {Z.min():.3g}); expected "
                "non-negative rows summing to 1. Normalise Z."
            )
        if np.any(pi < 0) or not np.isclose(pi.sum(), 1.0, atol=1e-8):
            raise InvalidInputError(f"pi sums to {pi.sum():.6g}; expected a distribution.")
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "Q", Q)
        object.__setattr__(self, "Z", Z)
        object.__setattr__(self, "pi", pi)
        object.__setattr__(self, "order", int(self.order))

    @property
    def n_states(self) -> int:
        """Number of hidden states ``M``."""
        return self.A.shape[0]

    @property
    def n_channels(self) -> int:
        """Number of modelled channels ``D`` (without the constant)."""
        return self.A.shape[1]

    def transition_matrix(self, j: int) -> FloatArray:
        """State ``j``'s AR matrix in the paper's form (order 1 only).

        With a constant this is the 4x4 (for 3 channels) matrix acting on
        ``(x, y, z, c)`` whose last row is ``(0, ..., 0, 1)`` (SPEC 2.2).
        """
        if self.order != 1:
            raise InvalidInputError("transition_matrix() is defined for order 1 only.")
        if self.constant is None:
            return self.A[j].copy()
        D = self.n_channels
        full = np.zeros((D + 1, D + 1))
        full[:D] = self.A[j]
        full[D, D] = 1.0
        return full


def _check_positive(**values: object) -> None:
    for name, v in values.items():
        if (
            isinstance(v, bool)
            or not isinstance(v, int | float)
            or not (math.isfinite(v) and v > 0)
        ):
            raise InvalidInputError(f"{name} must be a positive number, got {v!r}.")


def self_transition_for(mean_duration_s: float, rate: float) -> float:
    """Self-transition probability whose geometric state duration has the given mean.

    A state that stays with probability ``p`` lasts ``1 / (1 - p)`` frames on
    average, so ``p = 1 - 1 / (mean_duration_s * rate)``. The paper's 0.964 at
    25 Hz is a mean duration of 1.1 s.

    Parameters
    ----------
    mean_duration_s : float
        Target mean time in one state, in seconds; more than one frame.
    rate : float
        Frames per second.
    """
    _check_positive(mean_duration_s=mean_duration_s, rate=rate)
    frames = mean_duration_s * rate
    if frames <= 1.0:
        raise InvalidInputError(
            f"mean_duration_s={mean_duration_s!r} at rate={rate!r} Hz is {frames:g} frames; "
            "a state must last more than one frame on average."
        )
    return 1.0 - 1.0 / frames


def min_duration_for(min_state_s: float, rate: float) -> int:
    """Shortest state run in frames for a shortest time in one state, in seconds.

    ``round(min_state_s * rate)``, at least 1: the ``min_duration`` of
    :meth:`SARM.decode` (with ``algorithm="viterbi"``) that keeps every state
    for at least ``min_state_s``. 0.5 s at 25 Hz is 12 frames.

    Parameters
    ----------
    min_state_s : float
        Shortest time in one state, in seconds; positive.
    rate : float
        Frames per second.
    """
    _check_positive(min_state_s=min_state_s, rate=rate)
    return max(1, int(round(min_state_s * rate)))


def _check_anneal(anneal: object) -> float | None:
    """Validate ``SARM(anneal=...)``: None, or a starting inverse temperature in (0, 1]."""
    if anneal is None:
        return None
    if (
        isinstance(anneal, bool)
        or not isinstance(anneal, numbers.Real)
        or not 0.0 < float(anneal) <= 1.0
    ):
        raise InvalidInputError(
            f"anneal must be None (plain EM) or the starting inverse temperature in (0, 1], "
            f"got {anneal!r}; e.g. 0.1."
        )
    return float(anneal)


def annealing_schedule(anneal: float | None, n_iter: int) -> FloatArray:
    """Inverse temperature of every E-step of EM with deterministic annealing.

    ``beta_i = anneal ** (1 - i / R)`` for the E-steps ``i < R = n_iter // 2``
    (a geometric rise from ``anneal`` towards 1) and ``beta_i = 1`` from ``R``
    on, so the second half of the iterations is plain EM and the last E-step,
    whose log-likelihood ranks the restarts, is untempered. ``None`` (or 1) is
    plain EM throughout. :class:`SARM` (``anneal``) raises every frame's
    emission likelihood to the power ``beta_i`` in the E-step.

    Parameters
    ----------
    anneal : float in (0, 1] or None
        The first E-step's inverse temperature ``beta_0``.
    n_iter : int >= 0
        EM iterations; there are ``n_iter + 1`` E-steps (the last one scores).

    Returns
    -------
    ndarray, shape (n_iter + 1,)
        Non-decreasing, ending in 1.

    Examples
    --------
    >>> annealing_schedule(0.01, 4).round(3).tolist()
    [0.01, 0.1, 1.0, 1.0, 1.0]
    >>> annealing_schedule(None, 2).tolist()
    [1.0, 1.0, 1.0]
    """
    betas = np.ones(n_iter + 1)
    beta0 = _check_anneal(anneal)
    rise = n_iter // 2
    if beta0 is not None and rise > 0:
        betas[:rise] = beta0 ** (1.0 - np.arange(rise) / rise)
    return betas


def sticky_transitions(n_states: int, self_transition: float = PAPER_SELF_TRANSITION) -> FloatArray:
    """The paper's fixed transition matrix: ``self_transition`` on the diagonal, the rest shared.

    For ``M = 10`` and ``0.964`` the off-diagonal entries are ``0.004`` (SPEC §1).
    """
    if not 0.0 < self_transition <= 1.0:
        raise InvalidInputError(f"self_transition must be in (0, 1], got {self_transition!r}.")
    if n_states == 1:
        return np.ones((1, 1))
    off = (1.0 - self_transition) / (n_states - 1)
    Z = np.full((n_states, n_states), off)
    np.fill_diagonal(Z, self_transition)
    return Z


# --------------------------------------------------------------------------- pure math


def regressors(
    X: FloatArray, order: int = 1, constant: float | None = PAPER_CONSTANT
) -> FloatArray:
    """Regressors ``phi_t = (x_{t-1}, ..., x_{t-p}, c)`` for ``t = p .. T-1``, shape (T-p, K)."""
    X = np.asarray(X, dtype=np.float64)
    T = X.shape[0]
    cols = [X[order - lag : T - lag] for lag in range(1, order + 1)]
    if constant is not None:
        cols.append(np.full((T - order, 1), float(constant)))
    return np.hstack(cols) if cols else np.zeros((T - order, 0))


def frame_loglik(params: SarmParams, X: FloatArray) -> FloatArray:
    """Log-likelihood of every modelled frame under every state (Eq. 6).

    Parameters
    ----------
    params : SarmParams
    X : ndarray, shape (T, D)

    Returns
    -------
    ndarray, shape (T - p, M)
        ``log N(x_t; A_j phi_t, Q_j)`` for ``t = p .. T-1``.
    """
    X = np.ascontiguousarray(X, dtype=np.float64)
    offsets = np.array([0, X.shape[0]], dtype=np.int64)
    B, Linv, lognorm = _whitening(params)
    const = 0.0 if params.constant is None else float(params.constant)
    return _kernels.log_likelihoods(X, offsets, params.order, const, B, Linv, lognorm)


def forward_filter(loglik: FloatArray, Z: FloatArray, pi: FloatArray) -> tuple[FloatArray, float]:
    """Filtered state probabilities ``Pr(s_t = j | x_{1:t})`` (Eqs. 2–5).

    A plain NumPy reference; :func:`forward_backward` is the fast path.

    Parameters
    ----------
    loglik : ndarray, shape (n, M)
        ``log L_t(j)`` from :func:`frame_loglik`.
    Z : ndarray, shape (M, M)
    pi : ndarray, shape (M,)

    Returns
    -------
    filtered : ndarray, shape (n, M)
    log_likelihood : float
        ``sum_t log c_t`` plus the per-step shifts.
    """
    n, M = loglik.shape
    filtered = np.empty((n, M))
    total = 0.0
    prior = np.asarray(pi, dtype=np.float64)
    for t in range(n):
        if t > 0:
            prior = filtered[t - 1] @ Z  # sum_i Z(i, j) f_{t-1}(i), Eq. 5
        shift = loglik[t].max()
        f = np.exp(loglik[t] - shift) * prior
        c = f.sum()
        total += shift + np.log(c)
        filtered[t] = f / c
    return filtered, float(total)


def smooth_eq7(filtered: FloatArray, Z: FloatArray) -> FloatArray:
    """The paper's backward smoother, Eq. (7), from the filtered probabilities.

    ``W_t(j) = sum_k f_t(j) Z(j, k) / p_{t+1}(k) * W_{t+1}(k)`` with the one-step
    prediction ``p_{t+1}(k) = sum_i Z(i, k) f_t(i)``. Gives the same posteriors as
    the alpha-beta recursion of :func:`forward_backward`.

    Returns
    -------
    ndarray, shape (n, M)
    """
    n, _ = filtered.shape
    W = np.empty_like(filtered)
    W[-1] = filtered[-1]
    for t in range(n - 2, -1, -1):
        predicted = filtered[t] @ Z
        ratio = np.divide(W[t + 1], predicted, out=np.zeros_like(predicted), where=predicted > 0)
        W[t] = filtered[t] * (Z @ ratio)
    return W


def forward_backward(
    loglik: FloatArray, Z: FloatArray, pi: FloatArray
) -> tuple[FloatArray, FloatArray, float]:
    """Smoothed posteriors and pairwise marginals of one sequence (E-step, SPEC 2.4).

    Scaled alpha-beta recursion (compiled), identical to Eq. (7).

    Parameters
    ----------
    loglik : ndarray, shape (n, M)
        ``log L_t(j)``.
    Z : ndarray, shape (M, M)
    pi : ndarray, shape (M,)

    Returns
    -------
    W : ndarray, shape (n, M)
        ``W_t^j = Pr(s_t = j | x_{1:T})``.
    xi : ndarray, shape (M, M)
        ``sum_t Pr(s_{t-1} = i, s_t = j | x_{1:T})``.
    log_likelihood : float
    """
    loglik = np.ascontiguousarray(loglik, dtype=np.float64)
    Z = np.ascontiguousarray(Z, dtype=np.float64)
    n, M = loglik.shape
    W = np.empty((n, M))
    xi = np.zeros((M, M))
    sticky, d, b = _sticky_form(Z)
    ll = _kernels._forward_backward_one(
        loglik, np.asarray(pi, dtype=np.float64), Z, sticky, d, b, W, xi
    )
    return W, xi, float(ll)


def m_step(
    stats: FloatArray,
    weights: FloatArray,
    previous: SarmParams,
    reg_covar: float = 1e-6,
    noise_floor: float = 0.0,
) -> tuple[FloatArray, FloatArray]:
    """AR parameters from weighted sufficient statistics (corrected Eqs. 8–9, SPEC 2.5–2.6).

    Parameters
    ----------
    stats : ndarray, shape (M, K + D, K + D)
        ``sum_l sum_t W_t^j z_t z_t'`` with ``z_t = (phi_t, x_t)`` (symmetric).
    weights : ndarray, shape (M,)
        ``sum_l sum_t W_t^j``.
    previous : SarmParams
        States with weight below ``1e-8`` keep these parameters.
    reg_covar : float
        Added to the diagonal of every ``Q_j`` (in squared data units).
    noise_floor : float, default 0
        Standard deviation (data units) of a white noise added to every state's
        prediction of the next frame: its square joins ``reg_covar`` on the
        diagonal of every ``Q_j``, while ``A_j`` stays the least-squares one. No
        state then predicts a frame better than this resolution, so states are
        not told apart by differences smaller than it. 0 is the plain M-step.

    Returns
    -------
    A : ndarray, shape (M, D, K)
        ``A_j = (sum W x_t phi_t')(sum W phi_t phi_t')^{-1}`` (Eq. 8, corrected).
    Q : ndarray, shape (M, D, D)
        ``Q_j = (sum W x_t x_t' - A_j sum W phi_t x_t') / sum W`` (Eq. 9, corrected),
        the weighted residual covariance.
    """
    stats = np.ascontiguousarray(stats, dtype=np.float64)
    weights = np.ascontiguousarray(weights, dtype=np.float64)
    reg_covar = float(reg_covar) + float(noise_floor) ** 2
    A, Q, needs_pinv = _kernels.m_step(
        stats, weights, previous.A.copy(), previous.Q.copy(), float(reg_covar), MIN_STATE_WEIGHT
    )
    K = A.shape[2]
    for j in map(int, np.flatnonzero(needs_pinv)):
        # Singular regressor Gram matrix (SPEC 2.6): minimum-norm solution.
        Spp, Syp, Syy = stats[j, :K, :K], stats[j, K:, :K], stats[j, K:, K:]
        A[j] = Syp @ linalg.pinv(Spp)
        Q[j] = (Syy - A[j] @ Syp.T) / weights[j] + reg_covar * np.eye(A.shape[1])
    for j in range(A.shape[0]):
        if weights[j] >= MIN_STATE_WEIGHT:
            Q[j] = _regularise_covariance(Q[j], reg_covar, already_added=True)
    return A, Q


# --------------------------------------------------------------------------- estimator


@dataclass
class _Data:
    """Sessions concatenated for the kernels."""

    X: FloatArray  # (sum T_i, D), C-contiguous
    offsets: IntArray  # (n_sessions + 1,)
    lengths: IntArray  # (n_sessions,)

    @property
    def n_steps(self) -> int:
        return int(self.offsets[-1])


@dataclass
class _Run:
    params: SarmParams
    history: list[float] = field(default_factory=list)
    converged: bool = False
    weights: FloatArray = field(default_factory=lambda: np.zeros(0))
    group_params: list[SarmParams] = field(default_factory=list)


@dataclass
class _Groups:
    """Sessions by group for ``adapt_prior``: labels, and each group's sessions and data."""

    labels: tuple[Hashable, ...]  # one per group, in order of first appearance
    of_session: tuple[Hashable, ...]  # the group of every session
    members: list[IntArray]  # session indices of every group
    data: list[_Data]  # every group's sessions, concatenated for the kernels


class SARM:
    """Switching autoregressive model fitted by EM (Taniguchi et al. 2008, §2.2; SPEC §2).

    Parameters
    ----------
    n_states : int, default 10
        Number of hidden states ``M`` (letters). The paper uses 10.
    n_iter : int, default 5
        EM iterations (each an E-step then an M-step). The paper uses 5.
    order : int, default 1
        AR order ``p``.
    constant : float or None, default 100.0
        The constant term ``c`` the model appends to every regressor (SPEC 2.2).
        None fits a purely linear AR model without offset.
    self_transition : float, default 0.964
        Diagonal of the fixed sticky ``Z`` (the rest shared equally); also the
        starting point when ``fit_transitions`` is True.
    fit_transitions : bool, default False
        Re-estimate ``Z`` (corrected Eq. 10). The paper keeps it fixed.
    transition_prior : float, default 0.0
        Strength, in pseudo-transitions per row, of a Dirichlet prior on each
        row of ``Z`` centred on the sticky matrix of ``self_transition``; used
        when ``fit_transitions`` is True (MAP M-step
        ``Z_j = (n_j + s Z0_j) / (sum_k n_jk + s)``, with ``n_j`` the expected
        transition counts out of state ``j``). 0 is maximum likelihood; large
        values approach the paper's fixed ``Z``. With ``self_transition`` from
        :func:`self_transition_for` this sets the stickiness from a target mean
        state duration, as keypoint-MoSeq's ``kappa`` does.
    transition_weight : float, default 0.0
        The same Dirichlet prior with its strength given as a share of the
        data instead of in pseudo-counts: every row gets
        ``s = transition_weight * n / M`` pseudo-transitions, with ``n`` the
        number of transitions in the training sessions (``T - order - 1``
        per session of ``T`` frames: the chain starts at frame ``order``)
        and ``M = n_states``. So ``1`` lets the prior weigh as
        much as an average state's own transitions, whatever the length of
        the recordings. Cannot be combined with ``transition_prior``.
    fit_pi : bool, default False
        Re-estimate ``pi``. The paper keeps it uniform.
    reg_covar : float, default 1e-6
        Added to the diagonal of each ``Q_j`` (squared data units, e.g. mm^2).
    noise_floor : float or None, default None
        Standard deviation (data units, e.g. mm) of a white noise added to every
        state's prediction of the next frame (:func:`m_step`): its square is added
        to the diagonal of every ``Q_j`` with ``reg_covar``, the AR matrices are
        fitted as before. With a very clean sensor the states of a resting hand
        otherwise differ by a fraction of a millimetre, alternate, and the
        letters of one motion differ from repetition to repetition
        (docs/demo.md, "A noise floor under the states"). None (or 0): none,
        the paper's M-step.
    init : {"random", "windows"}, default "random"
        How EM starts. ``"random"`` is SPEC 2.7 (the paper's): random
        responsibilities, then one M-step, so every state starts close to the
        one AR fit of all the data and EM must break the symmetry itself.
        ``"windows"`` clusters the frames first: each channel's mean, standard
        deviation and speed (root mean square of the frame-to-frame change)
        over centred windows of half, one and two times ``init_window`` frames
        (:data:`INIT_SCALES`, :func:`init_windows`, :func:`window_features`),
        standardised, grouped into ``M`` clusters by k-means++; every frame
        gives weight 0.9 to its cluster's state (the rest evenly), then the
        M-step. States start as distinct regimes of the data (a posture, a
        rhythm, a pace), which reaches higher likelihoods and states closer to
        the annotated behaviours (docs/demo.md, "Where EM starts"). Each restart
        draws its own k-means seed from ``random_state``.
    init_window : int or None, default None
        Middle window length in frames for ``init="windows"``. None uses the mean
        state duration of the sticky ``Z``, ``1 / (1 - self_transition)``
        (28 frames for the paper's 0.964: 1.1 s at 25 Hz), so the window
        follows the duration a state is expected to last.
    n_init : int, default 1
        Restarts; the run with the highest final log-likelihood is kept.
    tol : float or None, default None
        Stop when the log-likelihood gain per modelled frame falls below
        ``tol``. None runs exactly ``n_iter`` iterations, as the paper does.
    sort_states : bool, default False
        Relabel the states after fitting by decreasing total posterior weight on
        the training data, so letter 0 is the most used state and labels are
        comparable across runs and seeds. The paper's labels are arbitrary.
    adapt_prior : float or None, default None
        Gives every state its own version in every group of sessions (a
        person, a recording): the group's ``A_j, Q_j`` are fitted to the
        group's frames plus ``adapt_prior`` frames' worth of the state's
        pooled statistics, so the versions are tied to the shared state by a
        conjugate prior (MAP adaptation, as of a speech recogniser to a
        speaker; Gauvain and Lee 1994). 0 fits each group on its own; large
        values give the shared model. ``Z`` and ``pi`` stay shared. ``fit``
        takes the groups (default: every session its own); ``decode``,
        ``posterior`` and ``documents`` take the group whose version to use
        and use the shared states otherwise (a new recording). The
        log-likelihoods EM reports (``loglik_history_``, ``restart_logliks_``)
        are those of the groups' versions; :meth:`score` uses the shared states.
        None: one version of every state for all sessions (the paper's model).
        docs/demo.md, "Each recording's own version of the states".
    anneal : float in (0, 1] or None, default None
        Deterministic annealing EM (Ueda and Nakano 1998): the E-step raises
        every frame's emission likelihood ``L_t(j)`` (Eq. 6) to the power
        ``beta``, which rises geometrically from ``anneal`` to 1 over the first
        half of the iterations (:func:`annealing_schedule`); the second half
        is plain EM. A low ``beta`` flattens the posteriors, so the early
        iterations share every frame among several states and EM depends less
        on where it started. It helps mocap6 with one version of the states per person
        (``adapt_prior``) and hurts keyword discovery on the simulated person:
        docs/demo.md, "Annealing". None: plain EM (the paper's).
    rest_anchor : int or None, default None
        Model positions relative to where the hand rests: every session given
        to :meth:`fit`, :meth:`posterior`, :meth:`decode`, :meth:`score`,
        :meth:`frame_loglik` and :meth:`documents` first has its rest posture
        taken away (:func:`keymotion.movement.rest_posture`, anchored at every
        still run of at least this many frames, longer than the pauses inside
        a motion: e.g. 25, 1 s at 25 Hz). An AR state of absolute positions
        with ``A`` below the identity pulls the hand to one place, so a rest
        splits into a state per place the hand rests at and a small quick
        gesture becomes jitter between them; relative to the rest posture the
        rest is one state wherever the person stands. The parameters (and a
        rollout of them) are then relative to the rest posture too. On small
        quick gestures it helps and on larger ones with sensor noise it costs:
        docs/demo.md, "Small quick motions". None: absolute positions (the
        paper's).
    random_state : int, numpy Generator or None
        Seed of the random initialisation (SPEC 2.7).
    progress : bool, default False
        Show a progress bar over EM iterations.

    Attributes
    ----------
    params_ : SarmParams
        Learned ``A``, ``Q``, ``Z``, ``pi``.
    loglik_history_ : ndarray, shape (n_iter_ + 1,)
        Log-likelihood after the initial M-step and after every EM iteration;
        never decreases (up to the ``reg_covar`` ridge). With ``anneal``, the
        entries of the annealed E-steps are the tempered objective's (the
        emission log-likelihoods times ``beta``); from ``n_iter // 2`` on they
        are the model's and never decrease.
    n_iter_ : int
        Iterations run in the kept restart.
    converged_ : bool
        Whether ``tol`` was reached (always False when ``tol`` is None).
    state_weights_ : ndarray, shape (M,)
        Total posterior weight ``sum_t W_t^j`` of each state on the training data.
    restart_logliks_ : ndarray, shape (n_init,)
        Final log-likelihood of every restart.
    restart_ : int
        Which restart the fitted attributes are from: the highest
        log-likelihood (see :meth:`restart` for another).
    n_features_in_ : int
        Number of channels ``D`` seen during fit.
    group_params_ : dict group -> SarmParams
        With ``adapt_prior``: every group's version of the states (``Z`` and
        ``pi`` as in ``params_``, whose ``A, Q`` are the pooled fit).
    session_groups_ : tuple
        With ``adapt_prior``: the group of every training session, in order.

    Notes
    -----
    Initialisation (SPEC 2.7): every modelled frame draws a responsibility
    vector from Dirichlet(1, ..., 1), then one M-step gives the first ``A, Q``.
    That works at any data scale.

    Examples
    --------
    >>> from keymotion.datasets import make_switching_ar
    >>> data = make_switching_ar(n_sessions=4, n_frames=300, random_state=0)
    >>> model = SARM(n_states=3, n_iter=20, random_state=0).fit(data.sessions)
    >>> model.posterior(data.sessions[0]).shape
    (300, 3)
    """

    def __init__(
        self,
        n_states: int = 10,
        n_iter: int = 5,
        *,
        order: int = 1,
        constant: float | None = PAPER_CONSTANT,
        self_transition: float = PAPER_SELF_TRANSITION,
        fit_transitions: bool = False,
        transition_prior: float = 0.0,
        transition_weight: float = 0.0,
        fit_pi: bool = False,
        reg_covar: float = 1e-6,
        noise_floor: float | None = None,
        init: Literal["random", "windows"] = "random",
        init_window: int | None = None,
        n_init: int = 1,
        tol: float | None = None,
        sort_states: bool = False,
        adapt_prior: float | None = None,
        anneal: float | None = None,
        rest_anchor: int | None = None,
        random_state: int | np.random.Generator | None = None,
        progress: bool = False,
    ) -> None:
        self.n_states = n_states
        self.n_iter = n_iter
        self.order = order
        self.constant = constant
        self.self_transition = self_transition
        self.fit_transitions = fit_transitions
        self.transition_prior = transition_prior
        self.transition_weight = transition_weight
        self.fit_pi = fit_pi
        self.reg_covar = reg_covar
        self.noise_floor = noise_floor
        self.init = init
        self.init_window = init_window
        self.n_init = n_init
        self.tol = tol
        self.random_state = random_state
        self.sort_states = sort_states
        self.adapt_prior = adapt_prior
        self.anneal = anneal
        self.rest_anchor = rest_anchor
        self.progress = progress

    def __repr__(self) -> str:
        defaults = SARM()
        changed = [
            f"{k}={v!r}"
            for k, v in vars(self).items()
            if not k.endswith("_") and not k.startswith("_") and not _same(v, getattr(defaults, k))
        ]
        return f"SARM({', '.join(changed)})"

    @classmethod
    def from_params(cls, params: SarmParams, **kwargs) -> SARM:
        """A fitted-state SARM that uses ``params`` as they are (no EM).

        ``order`` and ``constant`` are taken from ``params``; other keyword
        arguments are stored as hyperparameters.
        """
        if not isinstance(params, SarmParams):
            raise InvalidTypeError(f"params must be a SarmParams, got {type(params).__name__}.")
        model = cls(
            n_states=params.n_states, order=params.order, constant=params.constant, **kwargs
        )
        model.params_ = params
        model.n_features_in_ = params.n_channels
        model.loglik_history_ = np.zeros(0)
        model.n_iter_ = 0
        model.converged_ = False
        model.restart_logliks_ = np.zeros(0)
        model.restart_ = 0
        return model

    # ------------------------------------------------------------------ fit

    def fit(
        self,
        sessions: Sequence[FloatArray] | FloatArray,
        groups: Sequence[Hashable] | None = None,
    ) -> SARM:
        """Fit by EM over one or several sessions (SPEC 2.4–2.8).

        Parameters
        ----------
        sessions : list of ndarray, each shape (T_i, D), or one ndarray (T, D)
            Recorded sessions of possibly different lengths, time first. Do not
            include the constant column: the model appends ``constant`` itself.
        groups : sequence of hashable, optional
            With ``adapt_prior``: the group of every session (e.g. who was
            recorded), one label per session; sessions with one label share
            their version of the states. Default: every session its own group
            (labels ``0 .. n_sessions - 1``).

        Returns
        -------
        self
        """
        self._check_hyperparameters()
        data = self._prepare(sessions, fitting=True)
        parts = self._groups(data, groups)
        rng = np.random.default_rng(self.random_state)
        runs = []
        for _ in range(self.n_init):
            runs.append(self._fit_once(data, rng, parts))
        finals = np.array([r.history[-1] for r in runs])
        if self.sort_states:
            for r in runs:
                order = np.argsort(-r.weights, kind="stable")
                r.params, r.weights = _permuted(r.params, order), r.weights[order]
                r.group_params = [_permuted(g, order) for g in r.group_params]
        self._runs = runs
        self._parts = parts
        self.restart_logliks_ = finals
        self.n_features_in_ = data.X.shape[1]
        self._keep(int(np.argmax(finals)))
        best = runs[self.restart_]
        if self.tol is not None and not best.converged:
            warnings.warn(
                f"EM did not reach tol={self.tol} per frame in n_iter={self.n_iter} "
                f"iterations (last gain {np.diff(best.history)[-1] / self._n_modelled(data):.3g} "
                "per frame). Increase n_iter or tol.",
                ConvergenceWarning,
                stacklevel=2,
            )
        return self

    def _keep(self, i: int) -> None:
        run = self._runs[i]
        self.restart_ = i
        self.params_ = run.params
        self.state_weights_ = run.weights
        self.loglik_history_ = np.asarray(run.history)
        self.n_iter_ = len(run.history) - 1
        self.converged_ = run.converged
        parts = getattr(self, "_parts", None)
        if parts is None:
            for name in ("group_params_", "session_groups_"):
                self.__dict__.pop(name, None)
        else:
            self.group_params_ = dict(zip(parts.labels, run.group_params, strict=True))
            self.session_groups_ = parts.of_session

    def restart(self, i: int) -> SARM:
        """A copy of this fitted model that keeps restart ``i`` instead of the best one.

        ``fit`` keeps the restart with the highest log-likelihood; a caller with
        another criterion (e.g. :class:`keymotion.pipeline.KeyMotionLearner`'s
        ``restart_criterion="description_length"``) compares the restarts with
        this. Restarts are numbered in the order EM ran them
        (``restart_logliks_[i]``); a model made by :meth:`from_params` or loaded
        from a file has only the kept one, ``restart_``.

        Parameters
        ----------
        i : int
            In ``0 .. len(restart_logliks_) - 1``.

        Returns
        -------
        SARM
        """
        self._check_fitted()
        runs = getattr(self, "_runs", None)
        kept = range(len(runs)) if runs is not None else range(self.restart_, self.restart_ + 1)
        if isinstance(i, bool) or not isinstance(i, int | np.integer) or int(i) not in kept:
            raise InvalidInputError(
                f"restart must be an integer in {kept[0]} .. {kept[-1]} (the restarts this "
                f"model kept), got {i!r}."
            )
        model = copy.copy(self)
        if runs is not None:
            model._keep(int(i))
        return model

    def _fit_once(self, data: _Data, rng: np.random.Generator, parts: _Groups | None) -> _Run:
        M = self.n_states
        n_modelled = self._n_modelled(data)
        # SPEC 2.7 (init="random"): random responsibilities, then one M-step.
        W0 = self._initial_weights(data, rng)
        stats, wsum = _kernels.stats_given_weights(
            data.X, data.offsets, self.order, self._const, W0, M
        )
        del W0
        params = self._initial_params(data.X.shape[1])
        A, Q = m_step(
            _symmetric(stats.sum(axis=0)), wsum.sum(axis=0), params, self.reg_covar, self._floor
        )
        params = dataclasses.replace(params, A=A, Q=Q)
        groups = (
            self._adapted(params, [params] * len(parts.labels), stats, wsum, parts) if parts else []
        )
        run = _Run(params, group_params=groups)
        betas = annealing_schedule(self.anneal, self.n_iter)
        bar = _progress_bar(self.progress, self.n_iter)
        for it in range(self.n_iter + 1):
            ll, stats, wsum, xi, w_first = self._e_step(
                data,
                params,
                want_stats=it < self.n_iter,
                parts=parts,
                group_params=groups,
                beta=float(betas[it]),
            )
            run.history.append(ll)
            # While annealing, the log-likelihoods are the tempered ones: no convergence test.
            if it > 0 and self.tol is not None and betas[it - 1] == 1.0:
                if (run.history[-1] - run.history[-2]) / n_modelled < self.tol:
                    run.converged = True
                    break
            if it == self.n_iter:
                break
            params = self._m_step(params, stats, wsum, xi, w_first)
            if parts:
                groups = self._adapted(params, groups, stats, wsum, parts)
            run.params, run.group_params = params, groups
            bar.advance(ll)
        bar.close()
        run.params, run.group_params = params, groups
        run.weights = wsum.sum(axis=0)
        return run

    def _adapted(
        self,
        shared: SarmParams,
        previous: list[SarmParams],
        stats: FloatArray,
        wsum: FloatArray,
        parts: _Groups,
    ) -> list[SarmParams]:
        """Every group's ``A, Q``: its statistics plus ``adapt_prior`` frames of the pooled ones.

        The pooled statistics of state ``j`` over ``n_j`` frames, scaled by
        ``adapt_prior / n_j``, are ``adapt_prior`` frames drawn from the pooled
        fit; adding them to a group's statistics and solving the usual M-step
        gives the MAP estimate under a conjugate (matrix-normal inverse-Wishart
        style) prior centred on the pooled fit.
        """
        assert self.adapt_prior is not None
        pooled = _symmetric(stats.sum(axis=0))
        n = wsum.sum(axis=0)
        scale = np.where(n > MIN_STATE_WEIGHT, float(self.adapt_prior) / np.maximum(n, 1e-300), 0.0)
        out = []
        for members, before in zip(parts.members, previous, strict=True):
            own = _symmetric(stats[members].sum(axis=0)) + scale[:, None, None] * pooled
            weights = wsum[members].sum(axis=0) + scale * n
            A, Q = m_step(own, weights, before, self.reg_covar, self._floor)
            out.append(dataclasses.replace(shared, A=A, Q=Q))
        return out

    def _groups(self, data: _Data, groups: Sequence[Hashable] | None) -> _Groups | None:
        """Validate ``fit``'s ``groups`` and split the sessions by them."""
        n = len(data.lengths)
        if self.adapt_prior is None:
            if groups is not None:
                raise InvalidInputError(
                    "groups= gives every session's group for adapt_prior, which is None; "
                    "set adapt_prior (e.g. 20 frames) or leave groups out."
                )
            return None
        of_session = tuple(range(n)) if groups is None else _labels(groups, n, "groups", "session")
        try:
            labels = tuple(dict.fromkeys(of_session))
        except TypeError as exc:
            raise InvalidInputError(
                f"groups labels must be hashable (numbers, strings), got {of_session!r}."
            ) from exc
        members, parts = [], []
        for label in labels:
            idx = np.array([i for i, g in enumerate(of_session) if g == label], dtype=np.int64)
            lengths = data.lengths[idx]
            members.append(idx)
            parts.append(
                _Data(
                    X=np.ascontiguousarray(
                        np.concatenate([data.X[data.offsets[i] : data.offsets[i + 1]] for i in idx])
                    ),
                    offsets=np.concatenate(([0], np.cumsum(lengths))).astype(np.int64),
                    lengths=lengths,
                )
            )
        return _Groups(labels, of_session, members, parts)

    def _initial_weights(self, data: _Data, rng: np.random.Generator) -> FloatArray:
        """Responsibilities of the initial M-step, shape (modelled frames, M)."""
        M = self.n_states
        if self.init == "random":
            return rng.dirichlet(np.ones(M), size=self._n_modelled(data))
        sessions = [data.X[a:b] for a, b in zip(data.offsets[:-1], data.offsets[1:], strict=True)]
        features = np.hstack(
            [window_features(sessions, w, self.order) for w in init_windows(self._window())]
        )
        labels = _kmeans_labels(features, M, rng)
        W = np.full((len(labels), M), INIT_SPREAD / M)
        W[np.arange(len(labels)), labels] += 1.0 - INIT_SPREAD
        return W

    def _window(self) -> int:
        if self.init_window is not None:
            return int(self.init_window)
        if self.self_transition >= 1.0:
            return 1
        return max(1, round(1.0 / (1.0 - self.self_transition)))

    def _e_step(
        self,
        data: _Data,
        params: SarmParams,
        want_stats: bool = True,
        parts: _Groups | None = None,
        group_params: Sequence[SarmParams] = (),
        beta: float = 1.0,
    ):
        if parts is None:
            ll, stats, wsum, xi, w_first = self._e_step_kernel(data, params, want_stats, beta)
            return float(ll.sum()), stats, wsum, xi, w_first
        # One kernel call per group with its version of the states, back in session order.
        n = len(data.lengths)
        out = [
            self._e_step_kernel(d, g, want_stats, beta)
            for d, g in zip(parts.data, group_params, strict=True)
        ]
        ll = np.zeros(n)
        stats = np.zeros((n if want_stats else 0, *out[0][1].shape[1:]))
        wsum = np.zeros((n, self.n_states))
        want_xi = want_stats and self.fit_transitions  # as _e_step_kernel asks the kernel
        xi = np.zeros((n if want_xi else 0, self.n_states, self.n_states))
        w_first = np.zeros((n, self.n_states))
        for members, (ll_g, stats_g, wsum_g, xi_g, first_g) in zip(parts.members, out, strict=True):
            ll[members], wsum[members], w_first[members] = ll_g, wsum_g, first_g
            if want_stats:
                stats[members] = stats_g
            if want_xi:
                xi[members] = xi_g
        return float(ll.sum()), stats, wsum, xi, w_first

    def _e_step_kernel(self, data: _Data, params: SarmParams, want_stats: bool, beta: float = 1.0):
        B, Linv, lognorm = _whitening(params)
        if beta != 1.0:
            # Tempered emissions: beta * log L_t(j) = beta * lognorm_j - 0.5 |sqrt(beta) r_t|^2.
            root = math.sqrt(beta)
            B, Linv, lognorm = B * root, Linv * root, lognorm * beta
        sticky, d, b = _sticky_form(params.Z)
        return _kernels.e_step(
            data.X,
            data.offsets,
            self.order,
            self._const,
            B,
            Linv,
            lognorm,
            params.pi,
            params.Z,
            sticky,
            d,
            b,
            want_stats,
            want_stats and self.fit_transitions,
            _NO_OUTPUT,
        )

    def _m_step(self, params, stats, wsum, xi, w_first) -> SarmParams:
        A, Q = m_step(
            _symmetric(stats.sum(axis=0)), wsum.sum(axis=0), params, self.reg_covar, self._floor
        )
        Z, pi = params.Z, params.pi
        if self.fit_transitions:
            counts = xi.sum(axis=0)
            strength = self._prior_strength(counts)
            if strength > 0:
                # Dirichlet MAP: add the prior's pseudo-counts, centred on the sticky Z0.
                Z0 = sticky_transitions(params.n_states, self.self_transition)
                counts = counts + strength * Z0
            rows = counts.sum(axis=1)
            # Corrected Eq. 10: normalise by sum_t W_{t-1}^i, i.e. by the row total.
            Z = np.where(
                rows[:, None] > MIN_STATE_WEIGHT, counts / np.maximum(rows, 1e-300)[:, None], Z
            )
        if self.fit_pi:
            pi = w_first.mean(axis=0)
            pi = pi / pi.sum()
        return dataclasses.replace(params, A=A, Q=Q, Z=Z, pi=pi)

    def _prior_strength(self, counts: FloatArray) -> float:
        """Pseudo-transitions per row of the Dirichlet prior on ``Z``."""
        if self.transition_weight > 0:
            # The expected counts sum to the number of transitions, T - order - 1 per session.
            return float(self.transition_weight * counts.sum() / len(counts))
        return float(self.transition_prior)

    def _initial_params(self, D: int) -> SarmParams:
        M = self.n_states
        K = self.order * D + (self.constant is not None)
        return SarmParams(
            A=np.zeros((M, D, K)),
            Q=np.broadcast_to(np.eye(D), (M, D, D)).copy(),
            Z=sticky_transitions(M, self.self_transition),
            pi=np.full(M, 1.0 / M),
            order=self.order,
            constant=self.constant,
        )

    # ------------------------------------------------------------------ inference

    @overload
    def posterior(self, X: FloatArray, group: Hashable | None = ...) -> FloatArray: ...
    @overload
    def posterior(
        self, X: Sequence[FloatArray], group: Sequence[Hashable] | None = ...
    ) -> list[FloatArray]: ...

    def posterior(self, X, group=None):
        """Smoothed state probabilities ``W_t^j`` (Eq. 7), aligned with the input frames.

        Parameters
        ----------
        X : ndarray, shape (T, D), or a list of such arrays
        group : hashable, or a sequence of them for a list, optional
            With ``adapt_prior``: the training group whose version of the states
            to use (for a list, one group per array). None: the shared states.

        Returns
        -------
        ndarray, shape (T, M), or a list of them
            Rows sum to 1. Frames ``0 .. p-1`` have no predecessor and no state of
            their own (SPEC 2.3); their rows repeat frame ``p``'s so the array
            lines up with the input. They do not enter the likelihood.
        """
        if group is not None and not _one_session(X):
            return [self.posterior(x, g) for x, g in self._with_groups(X, group)]
        params = self._params_for(group)
        single, data = self._prepare_inference(X)
        B, Linv, lognorm = _whitening(params)
        sticky, d, b = _sticky_form(params.Z)
        W = np.empty((self._n_modelled(data), self.n_states))
        _kernels.e_step(
            data.X,
            data.offsets,
            self.order,
            self._const,
            B,
            Linv,
            lognorm,
            params.pi,
            params.Z,
            sticky,
            d,
            b,
            False,
            False,
            W,
        )
        out = self._align(W, data)
        return out[0] if single else out

    @overload
    def decode(
        self,
        X: FloatArray,
        algorithm: Literal["map", "viterbi"] = ...,
        min_duration: int = ...,
        group: Hashable | None = ...,
    ) -> IntArray: ...
    @overload
    def decode(
        self,
        X: Sequence[FloatArray],
        algorithm: Literal["map", "viterbi"] = ...,
        min_duration: int = ...,
        group: Sequence[Hashable] | None = ...,
    ) -> list[IntArray]: ...

    def decode(
        self, X, algorithm: Literal["map", "viterbi"] = "map", min_duration: int = 1, group=None
    ):
        """Most likely state of every frame.

        Parameters
        ----------
        X : ndarray, shape (T, D), or a list of such arrays
        algorithm : {"map", "viterbi"}, default "map"
            ``"map"``: per-frame argmax of the posterior, ``s_t* = argmax_j W_t^j``
            (Eq. 11; ties to the lowest index), as the paper does. ``"viterbi"``:
            the single most likely state path.
        min_duration : int, default 1
            With ``"viterbi"``: the most likely path in which every run of a state
            lasts at least this many frames (runs cut by the start or end of the
            recording excepted). Removes state flicker; 1 is plain Viterbi.
        group : hashable, or a sequence of them for a list, optional
            As in :meth:`posterior`.

        Returns
        -------
        ndarray of int, shape (T,), or a list of them
            Frames ``0 .. p-1`` repeat frame ``p``'s state (see :meth:`posterior`).
        """
        if (
            isinstance(min_duration, bool)
            or not isinstance(min_duration, int | np.integer)
            or (min_duration < 1)
        ):
            raise InvalidInputError(f"min_duration must be an integer >= 1, got {min_duration!r}.")
        if group is not None and not _one_session(X):
            return [
                self.decode(x, algorithm, min_duration, g) for x, g in self._with_groups(X, group)
            ]
        params = self._params_for(group)
        if algorithm == "map":
            if min_duration > 1:
                raise InvalidInputError(
                    "min_duration > 1 needs algorithm='viterbi' (a per-frame argmax cannot "
                    "enforce run lengths)."
                )
            W = self.posterior(X, group)
            return [w.argmax(axis=1) for w in W] if isinstance(W, list) else W.argmax(axis=1)
        if algorithm != "viterbi":
            raise InvalidInputError(f"algorithm must be 'map' or 'viterbi', got {algorithm!r}.")
        single, data = self._prepare_inference(X)
        logL = self._loglik_frames(data, params)
        steps = data.offsets - np.arange(len(data.offsets)) * self.order
        with np.errstate(divide="ignore"):
            log_pi, log_Z = np.log(params.pi), np.log(params.Z)
        if min_duration == 1:
            paths, _ = _kernels.viterbi(logL, steps, log_pi, log_Z)
        else:
            paths, _ = _kernels.viterbi_min_duration(logL, steps, log_pi, log_Z, int(min_duration))
        out = [o[:, 0] for o in self._align(paths[:, None], data)]
        return out[0] if single else out

    def score(self, X: FloatArray | Sequence[FloatArray]) -> float:
        """Log-likelihood ``log p(x_{p:T} | x_{0:p})``, summed over sessions (SPEC 2.4)."""
        _, data = self._prepare_inference(X)
        B, Linv, lognorm = _whitening(self.params_)
        sticky, d, b = _sticky_form(self.params_.Z)
        ll, *_ = _kernels.e_step(
            data.X,
            data.offsets,
            self.order,
            self._const,
            B,
            Linv,
            lognorm,
            self.params_.pi,
            self.params_.Z,
            sticky,
            d,
            b,
            False,
            False,
            _NO_OUTPUT,
        )
        return float(ll.sum())

    def frame_loglik(self, X: FloatArray) -> FloatArray:
        """``log L_t(j)`` (Eq. 6) for frames ``p .. T-1`` of one session, shape (T - p, M)."""
        self._check_fitted()
        X = self._relative(_validate_session(X, 0, self.n_features_in_, self.order))
        return frame_loglik(self.params_, X)

    def documents(
        self,
        sessions: Sequence[FloatArray] | FloatArray,
        algorithm: Literal["map", "viterbi"] = "map",
        min_duration: int = 1,
        groups: Sequence[Hashable] | None = None,
    ) -> list[Document]:
        """One document per session: decoded states with repeats collapsed (SPEC §3).

        Documents start at frame ``p`` (the first frame with a state), so
        ``Document.starts`` index rows of the session array directly.
        ``algorithm`` and ``min_duration`` are as in :meth:`decode`; ``groups``
        is :meth:`decode`'s ``group`` for a list (one per session).
        """
        states = self.decode(
            _as_list(sessions), algorithm=algorithm, min_duration=min_duration, group=groups
        )
        return [compress(s[self.order :], offset=self.order) for s in states]

    # ------------------------------------------------------------------ helpers

    @property
    def _floor(self) -> float:
        return 0.0 if self.noise_floor is None else float(self.noise_floor)

    @property
    def _const(self) -> float:
        return 0.0 if self.constant is None else float(self.constant)

    def _n_modelled(self, data: _Data) -> int:
        return data.n_steps - self.order * len(data.lengths)

    def _loglik_frames(self, data: _Data, params: SarmParams | None = None) -> FloatArray:
        B, Linv, lognorm = _whitening(self.params_ if params is None else params)
        return _kernels.log_likelihoods(
            data.X, data.offsets, self.order, self._const, B, Linv, lognorm
        )

    def _align(self, per_step: FloatArray, data: _Data) -> list[FloatArray]:
        out = []
        p = self.order
        for i, (start, stop) in enumerate(zip(data.offsets[:-1], data.offsets[1:], strict=True)):
            rows = per_step[start - i * p : stop - (i + 1) * p]
            out.append(np.concatenate([np.repeat(rows[:1], p, axis=0), rows]))
        return out

    def _check_fitted(self) -> None:
        if not hasattr(self, "params_"):
            raise NotFittedError("This SARM is not fitted yet; call fit(sessions) before using it.")

    def _params_for(self, group: Hashable | None) -> SarmParams:
        """The states of one training group (``adapt_prior``), or the shared ones for None."""
        self._check_fitted()
        if group is None:
            return self.params_
        versions = getattr(self, "group_params_", None)
        if versions is None:
            raise InvalidInputError(
                f"group={group!r} needs a model fitted with adapt_prior; this one has one "
                "version of every state (leave group out)."
            )
        try:
            return versions[group]
        except (KeyError, TypeError):
            known = list(versions)
            shown = ", ".join(map(repr, known[:8])) + (", ..." if len(known) > 8 else "")
            raise InvalidInputError(
                f"group={group!r} is not a training group; the groups are {shown}. Leave "
                "group out to use the shared states (a new recording)."
            ) from None

    def _with_groups(self, X: Sequence[FloatArray], group: Sequence[Hashable]):
        """Pairs (array, group) for a list of arrays and one group label per array."""
        arrays = _as_list(X)
        return list(zip(arrays, _labels(group, len(arrays), "group", "array"), strict=True))

    def _relative(self, X: FloatArray) -> FloatArray:
        """``X`` as the states model it: less the rest posture with ``rest_anchor``."""
        if self.rest_anchor is None:
            return X
        return X - rest_posture(X, int(self.rest_anchor))

    def _prepare_inference(self, X) -> tuple[bool, _Data]:
        self._check_fitted()
        single = _one_session(X)
        return single, self._prepare(X, fitting=False)

    def _prepare(self, sessions, fitting: bool) -> _Data:
        arrays = _as_list(sessions)
        if not arrays:
            raise InvalidInputError(
                "Got an empty list of sessions; pass at least one (T, D) array."
            )
        D = None if fitting else self.n_features_in_
        checked = []
        for i, X in enumerate(arrays):
            X = self._relative(_validate_session(X, i, D, self.order))
            D = X.shape[1]
            checked.append(X)
        lengths = np.array([len(X) for X in checked], dtype=np.int64)
        data = _Data(
            X=np.ascontiguousarray(np.concatenate(checked), dtype=np.float64),
            offsets=np.concatenate(([0], np.cumsum(lengths))).astype(np.int64),
            lengths=lengths,
        )
        if fitting:
            self._check_identifiable(data)
        return data

    def _check_identifiable(self, data: _Data) -> None:
        X = data.X
        spread = X.max(axis=0) - X.min(axis=0)
        const = np.flatnonzero(spread == 0)
        if const.size:
            k = int(const[0])
            hint = (
                " If it is the paper's constant term c, drop it: the model appends "
                f"constant={self.constant} itself."
                if self.constant is not None
                else ""
            )
            raise InvalidInputError(
                f"Channel {k} is constant ({X[0, k]:g}) in every session, so its noise "
                f"covariance would be singular. Remove that channel.{hint}"
            )
        D = X.shape[1]
        K = self.order * D + (self.constant is not None)
        per_state = D * K + D * (D + 1) // 2
        n = self._n_modelled(data)
        # Each frame is D observed values; each state's regression needs K frames at least.
        if n * D < self.n_states * per_state or n < self.n_states * K:
            raise InvalidInputError(
                f"Only {n} modelled frames ({n * D} values) for {self.n_states} states x "
                f"{per_state} parameters each ({self.n_states * per_state} in all, and "
                f"{K} frames per state for its regression); record more frames or use "
                "fewer states."
            )

    def _check_hyperparameters(self) -> None:
        def bad(name, value, expected):
            raise InvalidInputError(f"{name} must be {expected}, got {value!r}.")

        for name in ("n_states", "n_iter", "order", "n_init"):
            v = getattr(self, name)
            low = 0 if name in ("n_iter", "order") else 1
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < low:
                bad(name, v, f"an integer >= {low}")
        if self.constant is not None and (
            not isinstance(self.constant, int | float)
            or not math.isfinite(self.constant)
            or self.constant == 0
        ):
            bad("constant", self.constant, "a finite non-zero number or None")
        if not 0.0 < self.self_transition <= 1.0:
            bad("self_transition", self.self_transition, "in (0, 1]")
        for name, unit, optional in (("transition_prior", "pseudo-counts per row", False),
                                     ("transition_weight", "a share of the data", False),
                                     ("noise_floor", "data units, e.g. mm", True),
                                     ("adapt_prior", "frames", True)):  # fmt: skip
            v = getattr(self, name)
            if optional and v is None:
                continue
            number = isinstance(v, int | float) and not isinstance(v, bool)
            if not (number and math.isfinite(v) and v >= 0):
                bad(name, v, f"{'None or ' * optional}a finite number >= 0 ({unit})")
        tp, tw = self.transition_prior, self.transition_weight
        if tp > 0 and tw > 0:
            raise InvalidInputError(
                f"transition_prior={tp!r} and transition_weight={tw!r} both set the strength "
                "of the prior on Z; give one of them (the other 0)."
            )
        if not (isinstance(self.reg_covar, int | float) and self.reg_covar >= 0):
            bad("reg_covar", self.reg_covar, "a number >= 0")
        if self.init not in INITS:
            bad("init", self.init, f"one of {', '.join(map(repr, INITS))}")
        w = self.init_window
        if w is not None and (isinstance(w, bool) or not isinstance(w, int | np.integer) or w < 1):
            bad("init_window", w, "None or an integer >= 1 (frames)")
        if self.tol is not None and not (isinstance(self.tol, int | float) and self.tol >= 0):
            bad("tol", self.tol, "None or a number >= 0")
        _check_anneal(self.anneal)
        r = self.rest_anchor
        if r is not None and (isinstance(r, bool) or not isinstance(r, int | np.integer) or r < 1):
            bad("rest_anchor", r, "None or an integer >= 1 (frames; e.g. 25, 1 s at 25 Hz)")


# --------------------------------------------------------------------------- initialisation

#: ``SARM(init=...)`` choices.
INITS = ("random", "windows")
#: Share of a frame's initial weight spread evenly over all states (``init="windows"``).
INIT_SPREAD = 0.1
#: Rows that ``init="windows"``'s k-means fits its centroids on, at most.
INIT_SAMPLE = 50_000
#: Windows of ``init="windows"``, as multiples of ``init_window``: an octave each side,
#: so regimes shorter and longer than the expected state duration are both seen.
INIT_SCALES = (0.5, 1.0, 2.0)


def window_features(sessions: Sequence[FloatArray], window: int, order: int = 0) -> FloatArray:
    """Local mean, standard deviation and speed of every channel, standardised.

    The speed is the root mean square of the frame-to-frame change
    ``x_t - x_{t-1}`` over the window (the first frame repeats the first
    change): two regimes at the same posture and amplitude but a different pace
    (a slow and a brisk repetition of one movement) differ there.

    Parameters
    ----------
    sessions : list of ndarray, each shape (T_i, D)
    window : int
        Frames of the centred moving window (edges repeat the end frames).
    order : int, default 0
        Frames dropped at the start of every session (the AR order), so rows
        line up with the modelled frames.

    Returns
    -------
    ndarray, shape (sum_i (T_i - order), 3 D)
        Columns: the ``D`` means, the ``D`` standard deviations, the ``D``
        speeds; every column scaled to zero mean and unit variance over all
        rows (a constant column is only centred).
    """
    rows = []
    for X in sessions:
        mean = uniform_filter1d(X, window, axis=0, mode="nearest")
        square = uniform_filter1d(X * X, window, axis=0, mode="nearest")
        spread = np.sqrt(np.maximum(square - mean * mean, 0.0))
        change = np.diff(X, axis=0)
        change = np.vstack([change[:1], change]) if len(change) else np.zeros_like(X)
        speed = np.sqrt(uniform_filter1d(change * change, window, axis=0, mode="nearest"))
        rows.append(np.hstack([mean, spread, speed])[order:])
    F = np.vstack(rows)
    F -= F.mean(axis=0)
    scale = F.std(axis=0)
    return F / np.where(scale > 0, scale, 1.0)


def init_windows(window: int) -> tuple[int, ...]:
    """The windows of ``init="windows"`` around a middle ``window`` (:data:`INIT_SCALES`).

    Examples
    --------
    >>> init_windows(28)
    (14, 28, 56)
    >>> init_windows(1)
    (1, 2)
    """
    return tuple(dict.fromkeys(max(1, round(window * s)) for s in INIT_SCALES))


def _kmeans_labels(F: FloatArray, k: int, rng: np.random.Generator) -> IntArray:
    """k-means++ cluster of every row (scipy's ``kmeans2``).

    Beyond :data:`INIT_SAMPLE` rows the centroids are fitted on that many rows
    drawn at random and every row goes to its nearest centroid, so a start
    takes about a second on 10^6 frames (benchmarks/README.md).
    """
    sample = F
    if len(F) > INIT_SAMPLE:
        sample = F[np.sort(rng.choice(len(F), INIT_SAMPLE, replace=False))]
    with warnings.catch_warnings():
        # An empty cluster only means its state starts from the even share.
        warnings.filterwarnings("ignore", "One of the clusters is empty", UserWarning)
        centroids, labels = kmeans2(sample, k, minit="++", seed=rng)
    if sample is not F:
        labels, _ = vq(F, centroids, check_finite=False)
    return np.asarray(labels, dtype=np.int64)


# --------------------------------------------------------------------------- internals

_NO_OUTPUT = np.empty((0, 0))


def _same(a, b) -> bool:
    try:
        return bool(a == b)
    except Exception:  # noqa: BLE001 - arrays or generators
        return a is b


def _readonly(value, name, ndim=None, shape=None) -> FloatArray:
    arr = np.array(value, dtype=np.float64)
    if ndim is not None and arr.ndim != ndim:
        raise InvalidInputError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}.")
    if shape is not None and arr.shape != shape:
        raise InvalidInputError(f"{name} must have shape {shape}, got {arr.shape}.")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} contains NaN or inf.")
    arr.setflags(write=False)
    return arr


def _permuted(params: SarmParams, order: IntArray) -> SarmParams:
    """The states of ``params`` in the order ``order`` (new state ``i`` is old ``order[i]``)."""
    return dataclasses.replace(
        params,
        A=params.A[order],
        Q=params.Q[order],
        Z=params.Z[np.ix_(order, order)],
        pi=params.pi[order],
    )


def _symmetric(upper: FloatArray) -> FloatArray:
    """(P, P, M) upper-triangular accumulators -> (M, P, P) symmetric matrices."""
    S = np.moveaxis(upper, -1, 0)
    return np.triu(S) + np.swapaxes(np.triu(S, 1), 1, 2)


def _regularise_covariance(Q: FloatArray, reg: float, already_added: bool = False) -> FloatArray:
    """Symmetrise, add ``reg`` to the diagonal, and clip eigenvalues at ``reg`` if needed."""
    Q = 0.5 * (Q + Q.T)
    if not already_added:
        Q = Q + reg * np.eye(Q.shape[0])
    d = np.diag(Q)
    # Cheap check first: the eigen-decomposition is only needed for the rare
    # residual covariance that rounding left (nearly) indefinite.
    if np.all(d > 0) and _kernels._cholesky(Q, np.empty_like(Q)):
        return Q
    w, V = np.linalg.eigh(Q)
    floor = max(reg, 1e-12 * max(float(np.abs(d).max()), 1e-300))
    Q = (V * np.maximum(w, floor)) @ V.T
    return 0.5 * (Q + Q.T)


def _whitening(params: SarmParams) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``B_j = L_j^{-1} A_j``, ``L_j^{-1}`` and the Gaussian log-normaliser per state."""
    B, Linv, lognorm, ok = _kernels.whitening(params.A, params.Q)
    B = np.ascontiguousarray(np.moveaxis(B, 0, -1))  # state-last for the kernels
    Linv = np.ascontiguousarray(np.moveaxis(Linv, 0, -1))
    if not ok.all():
        j = int(np.flatnonzero(~ok)[0])
        raise InvalidInputError(
            f"Q[{j}] is not positive definite (eigenvalues {np.linalg.eigvalsh(params.Q[j])}); "
            "every noise covariance must be symmetric positive definite."
        )
    return B, Linv, lognorm


def _sticky_form(Z: FloatArray) -> tuple[bool, FloatArray, FloatArray]:
    """Detect ``Z = diag(d) + b 1'`` (constant off-diagonal per row) for O(M) recursions."""
    M = Z.shape[0]
    if M == 1:
        return True, np.ones(1), np.zeros(1)
    off = Z[~np.eye(M, dtype=bool)].reshape(M, M - 1)
    if np.all(off == off[:, :1]):
        b = off[:, 0].copy()
        return True, np.diag(Z) - b, b
    return False, np.zeros(M), np.zeros(M)


def _labels(values: object, n: int, name: str, per: str) -> tuple[Hashable, ...]:
    """``values`` as a tuple of ``n`` labels, one per ``per`` (NumPy scalars made plain)."""
    if isinstance(values, str | bytes) or not isinstance(values, Sequence | np.ndarray):
        raise InvalidInputError(
            f"{name} must be a sequence with one label per {per}, got {values!r}."
        )
    labels = tuple(v.item() if isinstance(v, np.generic) else v for v in values)
    if len(labels) != n:
        raise InvalidInputError(
            f"{name} has {len(labels)} labels for {n} {per}s; give one per {per}."
        )
    return labels


def _one_session(X) -> bool:
    """Is ``X`` one (T, D) array (as opposed to a list of them)?"""
    return isinstance(X, np.ndarray) and X.ndim == 2


def _as_list(sessions) -> list:
    if isinstance(sessions, np.ndarray):
        if sessions.ndim == 2:
            return [sessions]
        if sessions.ndim == 3:
            return list(sessions)
        raise InvalidInputError(
            f"Expected a (T, D) array or a list of them, got an array of shape {sessions.shape}. "
            "For a single channel use X.reshape(-1, 1)."
        )
    if isinstance(sessions, str | bytes) or not isinstance(sessions, Sequence):
        raise InvalidTypeError(
            f"Expected a (T, D) array or a list of (T_i, D) arrays, got {type(sessions).__name__}."
        )
    return list(sessions)


def _validate_session(X, i: int, D: int | None, order: int) -> FloatArray:
    try:
        arr = np.asarray(X)
    except Exception as exc:  # noqa: BLE001 - ragged nested lists and the like
        raise InvalidTypeError(f"Session {i} could not be read as an array: {exc}.") from exc
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise InvalidTypeError(
            f"Session {i} has dtype {arr.dtype}; expected numbers. Convert text columns "
            "to float first."
        )
    if arr.ndim != 2:
        hint = " For a single channel use X.reshape(-1, 1)." if arr.ndim == 1 else ""
        raise InvalidInputError(
            f"Session {i} has shape {arr.shape}; expected a 2-D (T, D) array, time first.{hint}"
        )
    T, d = arr.shape
    if D is not None and d != D:
        raise InvalidInputError(
            f"Session {i} has {d} channels; expected {D} like the "
            f"{'first session' if i else 'training data'}."
        )
    if d == 0:
        raise InvalidInputError(f"Session {i} has no channels (shape {arr.shape}).")
    if T < order + 1:
        raise InvalidInputError(
            f"Session {i} has {T} frame(s); an order-{order} SARM needs at least {order + 1} "
            "(the first frame only serves as the predecessor of the second)."
        )
    arr = arr.astype(np.float64, copy=False)
    bad = ~np.isfinite(arr)
    if bad.any():
        t, k = (int(v) for v in np.argwhere(bad)[0])
        raise InvalidInputError(
            f"Session {i} has {int(bad.sum())} non-finite value(s), first at frame {t}, "
            f"channel {k} ({arr[t, k]}). Interpolate or drop missing samples before fitting."
        )
    return arr


class _NoBar:
    def advance(self, ll: float) -> None:
        pass

    def close(self) -> None:
        pass


class _RichBar:
    """EM progress on standard error (stdout stays clean for piped results)."""

    def __init__(self, total: int, console: Any) -> None:
        from rich.progress import Progress

        self._progress = Progress(transient=True, console=console)
        self._progress.start()
        self._task = self._progress.add_task("EM", total=total)

    def advance(self, ll: float) -> None:
        self._progress.update(self._task, advance=1, description=f"EM  log-lik {ll:.4g}")

    def close(self) -> None:
        self._progress.stop()


def _progress_bar(enabled: bool, total: int):
    """A bar on a terminal or in a notebook; nothing in logs and pipes (no blank lines)."""
    if not enabled:
        return _NoBar()
    from rich.console import Console

    console = Console(stderr=True)
    return _RichBar(total, console) if console.is_terminal or console.is_jupyter else _NoBar()
