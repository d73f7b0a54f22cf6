"""Monte Carlo estimators: probability of failure, its confidence interval, sensitivities.

Everything here works on plain arrays of per-sample results, so it is tested on synthetic
limit states with known answers (see ``tests/paper/test_robustness.py``).

Probability of failure (paper eq. 26) from n samples with k failures:

    p_f = k / n,   Wilson score interval (confidence c, z = Phi^-1((1 + c)/2)):
    (p + z^2/(2n) -/+ z sqrt(p(1-p)/n + z^2/(4n^2))) / (1 + z^2/n)

Factor curve.  A criterion gives per sample the smallest sufficient factor S_k (grip factor,
or replanned/planned total normal force); the sample fails at factor kappa when S_k > kappa,
so one sample set gives the whole curve p_f(kappa) = P(S > kappa), non-increasing in kappa.

Factor for a target p*: the smallest kappa with p_f(kappa) <= p*, i.e. the q = 1 - p*
quantile of S, estimated by the order statistic S_(ceil(n q)), with a distribution-free
interval [S_(l), S_(u)] on the ranks l, u = n q -/+ z sqrt(n q (1 - q)) (rounded outward).

Score-function (likelihood-ratio) sensitivities.  For independent x_i ~ N(m_i, s_i^2) and
xi_i = (x_i - m_i)/s_i,

    dp_f/dm_i = E[1_fail (x_i - m_i)/s_i^2]        = E[1_fail xi_i] / s_i
    dp_f/ds_i = E[1_fail ((x_i - m_i)^2 - s_i^2)/s_i^3] = E[1_fail (xi_i^2 - 1)] / s_i

estimated by sample means, standard errors std/sqrt(n).  Normalised (paper eqs. 27-28):

    alpha_mu,i = dp_f/dm_i * s_i / p_f = E[1_fail xi_i] / p_f
    alpha_sigma,i = dp_f/ds_i * s_i / p_f = E[1_fail (xi_i^2 - 1)] / p_f

(ratio estimators; standard errors by the delta method, std(1_fail (h - alpha))/(p_f sqrt n)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from statistics import NormalDist

import numpy as np
import pandas as pd

from ..errors import InputError

__all__ = [
    "FactorQuantile",
    "Probability",
    "Sensitivities",
    "batch_rng",
    "check_confidence",
    "factor_quantile",
    "failure_curve",
    "first_stop",
    "probability",
    "score_sensitivities",
    "wilson_interval",
]


def check_confidence(confidence: float) -> float:
    """A confidence level in (0, 1)."""
    c = float(confidence)
    if not (0.0 < c < 1.0):
        raise InputError(f"confidence must be in (0, 1), e.g. 0.95, got {confidence!r}")
    return c


def _z(confidence: float) -> float:
    return NormalDist().inv_cdf(0.5 + check_confidence(confidence) / 2.0)


def wilson_interval(
    failures: np.ndarray | int, n: np.ndarray | int, confidence: float = 0.95
) -> tuple[np.ndarray, np.ndarray]:
    """Wilson score interval (lower, upper) for k failures out of n (vectorised; n >= 1)."""
    k = np.asarray(failures, dtype=float)
    n_ = np.asarray(n, dtype=float)
    if np.any(n_ < 1):
        raise InputError("a probability estimate needs at least one sample (n >= 1)")
    if np.any((k < 0) | (k > n_)):
        raise InputError("failures must be between 0 and the number of samples")
    z = _z(confidence)
    p = k / n_
    denom = 1.0 + z * z / n_
    centre = (p + z * z / (2.0 * n_)) / denom
    half = z * np.sqrt(p * (1.0 - p) / n_ + z * z / (4.0 * n_ * n_)) / denom
    lo = np.where(k == 0, 0.0, np.maximum(0.0, centre - half))
    hi = np.where(k == n_, 1.0, np.minimum(1.0, centre + half))
    return lo, hi


@dataclass(frozen=True)
class Probability:
    """p_f = failures / n with its Wilson interval at ``confidence``."""

    failures: int
    n: int
    estimate: float
    lower: float
    upper: float
    confidence: float

    @property
    def half_width(self) -> float:
        return 0.5 * (self.upper - self.lower)

    @property
    def rel_half_width(self) -> float:
        """Half-width over the estimate (inf when no failure was seen)."""
        return self.half_width / self.estimate if self.estimate > 0 else math.inf


def probability(failures: int, n: int, confidence: float = 0.95) -> Probability:
    """:class:`Probability` for ``failures`` out of ``n`` samples."""
    lo, hi = wilson_interval(failures, n, confidence)
    return Probability(int(failures), int(n), failures / n, float(lo), float(hi), confidence)


def _check_factors(factors: object) -> np.ndarray:
    s = np.asarray(factors, dtype=float).ravel()
    if s.size == 0:
        raise InputError("no samples: the factor array is empty")
    return s


def failure_curve(factors: object, kappas: object, confidence: float = 0.95) -> pd.DataFrame:
    """p_f(kappa) = P(S > kappa) with Wilson intervals, one row per kappa.

    ``factors`` (n,) are the per-sample smallest sufficient factors S_k (inf: no factor
    suffices; NaN: the evaluation failed, counted as a failure, conservatively).
    Columns: kappa, failures, n, p_f, lower, upper.
    """
    s = _check_factors(factors)
    k_arr = np.atleast_1d(np.asarray(kappas, dtype=float))
    fail = np.where(np.isnan(s), np.inf, s)[None, :] > k_arr[:, None]
    k = fail.sum(axis=1)
    lo, hi = wilson_interval(k, s.size, confidence)
    return pd.DataFrame(
        {
            "kappa": k_arr,
            "failures": k.astype(int),
            "n": s.size,
            "p_f": k / s.size,
            "lower": lo,
            "upper": hi,
        }
    )


@dataclass(frozen=True)
class FactorQuantile:
    """The factor kappa needed for p_f <= target, with an order-statistic interval.

    ``kappa`` is inf when more than a fraction ``target`` of samples cannot be held at any
    factor; ``upper`` is inf when n is too small to bound it.
    """

    target: float
    kappa: float
    lower: float
    upper: float
    n: int
    confidence: float


def factor_quantile(factors: object, target: float, confidence: float = 0.95) -> FactorQuantile:
    """Smallest kappa with empirical P(S > kappa) <= target (see module docstring)."""
    s = _check_factors(factors)
    t = float(target)
    if not (0.0 < t < 1.0):
        raise InputError(f"target p_f must be in (0, 1), e.g. 0.01, got {target!r}")
    s = np.sort(np.where(np.isnan(s), np.inf, s))
    n = s.size
    q = 1.0 - t
    rank = max(1, math.ceil(n * q - 1e-9))
    z = _z(confidence)
    spread = z * math.sqrt(n * q * (1.0 - q))
    lo_rank = math.floor(n * q - spread)
    hi_rank = math.ceil(n * q + spread) + 1
    lower = float(s[lo_rank - 1]) if lo_rank >= 1 else -math.inf
    upper = float(s[hi_rank - 1]) if hi_rank <= n else math.inf
    return FactorQuantile(t, float(s[rank - 1]), lower, upper, n, confidence)


@dataclass(frozen=True)
class Sensitivities:
    """Score-function sensitivities of p_f to each variable's mean m_i and SD s_i.

    Arrays (d,): dp_dm [1/m], dp_ds [1/m] with standard errors se_dm, se_ds; normalised
    alpha_mu, alpha_sigma (eqs. 27-28, dimensionless) with se_alpha_mu, se_alpha_sigma
    (NaN when p_f = 0 or s_i = 0).
    """

    p_f: float
    n: int
    dp_dm: np.ndarray
    se_dm: np.ndarray
    dp_ds: np.ndarray
    se_ds: np.ndarray
    alpha_mu: np.ndarray
    se_alpha_mu: np.ndarray
    alpha_sigma: np.ndarray
    se_alpha_sigma: np.ndarray


def score_sensitivities(failed: object, x: object, mean: object, sd: object) -> Sensitivities:
    """Likelihood-ratio estimates of dp_f/dm_i, dp_f/ds_i and alpha_mu,i, alpha_sigma,i.

    ``failed`` (n,) booleans, ``x`` (n, d) the sampled variables, ``mean`` and ``sd`` (d,)
    their normal parameters (see module docstring for the formulas).
    """
    f = np.asarray(failed, dtype=float).ravel()
    X = np.asarray(x, dtype=float)
    if X.ndim == 1:
        X = X[:, None]
    n = f.size
    if n == 0 or X.shape[0] != n:
        raise InputError(f"need one row of x per sample: {X.shape[0]} rows for {n} samples")
    d = X.shape[1]
    m = np.broadcast_to(np.asarray(mean, dtype=float), (d,))
    s = np.broadcast_to(np.asarray(sd, dtype=float), (d,))
    if np.any(s < 0) or not np.all(np.isfinite(s)):
        raise InputError("standard deviations must be finite and >= 0")
    with np.errstate(divide="ignore", invalid="ignore"):
        xi = np.where(s > 0, (X - m) / np.where(s > 0, s, 1.0), np.nan)
        h_m = f[:, None] * xi  # 1_fail xi
        h_s = f[:, None] * (xi * xi - 1.0)  # 1_fail (xi^2 - 1)
        root_n = math.sqrt(n)
        dp_dm = h_m.mean(axis=0) / s
        dp_ds = h_s.mean(axis=0) / s
        ddof = 1 if n > 1 else 0
        se_dm = h_m.std(axis=0, ddof=ddof) / root_n / s
        se_ds = h_s.std(axis=0, ddof=ddof) / root_n / s
        p = f.mean()
        nan = np.full(d, np.nan)
        if p > 0:
            a_mu = h_m.mean(axis=0) / p
            a_sig = h_s.mean(axis=0) / p
            se_a_mu = (f[:, None] * (xi - a_mu)).std(axis=0, ddof=ddof) / (p * root_n)
            se_a_sig = (f[:, None] * (xi * xi - 1.0 - a_sig)).std(axis=0, ddof=ddof) / (p * root_n)
            # delta method for a ratio of means: the denominator's noise enters via -alpha 1_f
        else:
            a_mu = a_sig = se_a_mu = se_a_sig = nan
    return Sensitivities(float(p), n, dp_dm, se_dm, dp_ds, se_ds, a_mu, se_a_mu, a_sig, se_a_sig)


def batch_rng(seed: int, stream: int, batch: int) -> np.random.Generator:
    """The generator of batch ``batch`` of stream ``stream`` (e.g. a grasp) under ``seed``.

    ``SeedSequence(seed, spawn_key=(stream, batch))``: the same numbers whichever worker
    draws them and however many batches are drawn, so results never depend on the executor.
    """
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(stream, batch)))


def first_stop(
    failures: object, counts: object, rel_halfwidth: float, confidence: float = 0.95
) -> int | None:
    """Index of the first batch after which the stopping rule holds, or None.

    ``failures`` and ``counts`` are per-batch (b,) or per-batch and per-monitored quantity
    (b, r); the rule holds after batch j when, for every monitored quantity, the cumulative
    estimate has at least one failure and its Wilson half-width over the estimate is
    <= ``rel_halfwidth``.  Checking after every batch in order (not after every wave of
    parallel batches) keeps the stopped sample set independent of the worker count.
    """
    k = np.cumsum(np.asarray(failures, dtype=float), axis=0)
    n = np.cumsum(np.asarray(counts, dtype=float), axis=0)
    if k.ndim == 1:
        k, n = k[:, None], n[:, None]
    lo, hi = wilson_interval(k, n, confidence)
    p = k / n
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(k > 0, 0.5 * (hi - lo) / p, np.inf)
    ok = np.all(rel <= rel_halfwidth, axis=1)
    idx = np.nonzero(ok)[0]
    return int(idx[0]) if idx.size else None
