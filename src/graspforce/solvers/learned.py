"""A learned solver for one grasp: a small network predicts the dual, the exact solver certifies.

The paper's future work compares the exact methods with a neural network.  Done honestly, a
network is a *starting point*, never an answer by itself:

1. ``fit(loads)``: label each training load with the exact optimum (the real-time solver,
   the ``socp`` optimum), keep the loads it certifies (infeasible ones are dropped and
   counted), and train a scikit-learn ``MLPRegressor`` (extra ``learn``) from the load
   g (6,) [N, N m] to the optimal dual multipliers w* = (y*, nu*) of the real-time kernel
   (r equilibrium multipliers in the kernel's orthonormal basis, then one nu >= 0 per finite
   torque limit).  Inputs and targets are standardised.
2. ``predict(g)``: w_hat by the network's forward pass (numpy, the fitted weights; identical
   to ``MLPRegressor.predict`` without its per-call input validation), and forces from the
   dual's output layer lambda_hat = W^-1 P_C(-A^T w_hat / 2) (:mod:`graspforce.solvers.rnn`):
   always inside every friction cone, but in equilibrium only as far as the prediction is
   right.
3. ``solve(g)`` (polish): the real-time kernel's Newton started from w_hat
   (:meth:`RealtimeSolver.warm_start`), which certifies the optimum (or infeasibility, by its
   Farkas bound) exactly as a cold or warm-started solve does.  ``solve(g, polish=False)``
   returns the raw prediction, ``optimal`` only if it passes the exact-constraint check AND
   its :class:`~graspforce.Certificate` holds; otherwise ``max_iterations`` (uncertified).

So the learned solver is never ``optimal`` unless certified, and a load outside the training
set costs at most a cold Newton solve.
"""

from __future__ import annotations

import time
import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.problem import ForceProblem
from ..core.solution import Certificate, Solution
from ..core.status import Status
from ..errors import InputError, MissingExtraError

__all__ = ["LearnedSolver", "sample_loads"]


def _sklearn_mlp() -> Any:
    try:
        from sklearn.neural_network import MLPRegressor
    except ImportError as e:
        raise MissingExtraError(
            "gf.LearnedSolver needs scikit-learn: pip install 'graspforce[learn]'"
        ) from e
    return MLPRegressor


def sample_loads(
    center: ArrayLike, force: float, moment: float = 0.0, n: int = 1000, seed: int = 0
):
    """(n, 6) loads g = center + (f, m), f uniform in the ball |f| <= ``force`` [N] and m in
    the ball |m| <= ``moment`` [N m]: a training set around a nominal load (e.g. the weight).
    Some may be infeasible; :meth:`LearnedSolver.fit` drops those."""
    c = np.asarray(center, dtype=float)
    if c.shape != (6,) or not np.all(np.isfinite(c)):
        raise InputError(f"center must be a finite load (6,) [N, N m], got {center!r}")
    for name, v in (("force", force), ("moment", moment)):
        if not np.isfinite(v) or v < 0:
            raise InputError(f"{name} radius must be a finite number >= 0, got {v!r}")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InputError(f"n must be a positive integer, got {n!r}")
    rng = np.random.default_rng(seed)

    def ball(r: float) -> np.ndarray:
        d = rng.normal(size=(n, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        return d * (r * rng.uniform(size=(n, 1)) ** (1 / 3))

    return c + np.hstack([ball(force), ball(moment)])


class LearnedSolver:
    """Predict-then-certify solver for one :class:`ForceProblem` (see the module docstring).

    Parameters
    ----------
    problem : the grasp's problem (soft contacts need torsion_weight > 0, as for realtime).
    hidden : hidden layer sizes of the MLP.
    max_iter, seed : MLPRegressor's training epochs and random state.

    Notes
    -----
    Attributes after :meth:`fit`: ``n_train`` (certified training loads), ``n_dropped``
    (training loads the exact solver did not certify optimal), ``train_error`` (relative
    RMS of the fitted multipliers), ``train_converged`` (False when the epoch limit ended the
    training).
    """

    def __init__(
        self,
        problem: ForceProblem,
        hidden: tuple[int, ...] = (64, 64),
        max_iter: int = 500,
        seed: int = 0,
        solver: str = "lbfgs",
    ) -> None:
        if not isinstance(problem, ForceProblem):
            raise InputError(f"problem must be a graspforce.ForceProblem, got {problem!r}")
        self._mlp_cls = _sklearn_mlp()
        from ..realtime import RealtimeSolver
        from .rnn import RnnSolver

        self.problem = problem
        self.hidden = tuple(int(h) for h in hidden)
        if not self.hidden or min(self.hidden) < 1:
            raise InputError(f"hidden must be positive layer sizes, got {hidden!r}")
        self.max_iter, self.seed, self.solver = int(max_iter), int(seed), solver
        self.realtime = RealtimeSolver(problem)
        self.realtime.load_kernel()  # the labels are the kernel's multipliers: wait for it
        self._layer = RnnSolver(problem)  # the dual's output layer x(w), same rows as the kernel
        if self._layer.A.shape[0] != self.realtime.rank + self.realtime.n_torque_rows:
            raise RuntimeError("learned: dual layout differs from the realtime kernel's")
        self.model: Any = None
        self.n_train = self.n_dropped = 0
        self.train_error = float("nan")

    # ---------------------------------------------------------------- training
    def label(self, loads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(loads kept, their optimal multipliers): exact solves, certified ones only."""
        keep, ws = [], []
        for i, g in enumerate(loads):
            if self.realtime.solve(g).status == "optimal":
                keep.append(i)
                ws.append(self.realtime.multipliers)
        return loads[keep], np.array(ws).reshape(len(keep), -1)

    def fit(self, loads: ArrayLike) -> LearnedSolver:
        """Label ``loads`` (n, 6) [N, N m] with the exact optimum and train the network."""
        gs = np.array(loads, dtype=float)
        if gs.ndim != 2 or gs.shape[1] != 6 or not np.all(np.isfinite(gs)):
            raise InputError(f"loads must be finite, shape (n, 6); got shape {gs.shape}")
        X, Y = self.label(gs)
        self.n_train, self.n_dropped = len(X), len(gs) - len(X)
        if self.n_train < 10:
            raise InputError(
                f"only {self.n_train} of {len(gs)} training loads are feasible; need >= 10"
            )
        self._xm, self._xs = X.mean(0), np.where(X.std(0) > 0, X.std(0), 1.0)
        self._ym, self._ys = Y.mean(0), np.where(Y.std(0) > 0, Y.std(0), 1.0)
        model = self._mlp_cls(
            hidden_layer_sizes=self.hidden,
            activation="relu",
            solver=self.solver,
            max_iter=self.max_iter,
            tol=1e-9,
            random_state=self.seed,
        )
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1, user_api="blas"), warnings.catch_warnings():
            # tiny matrices: BLAS threads only cost; an epoch limit reached is reported below
            warnings.simplefilter("ignore", category=UserWarning)
            model.fit((X - self._xm) / self._xs, (Y - self._ym) / self._ys)
        self.train_converged = bool(model.n_iter_ < self.max_iter)
        self.model = model
        self._W = [np.asarray(c) for c in model.coefs_]
        self._b = [np.asarray(b) for b in model.intercepts_]
        fitted = self.predict_batch(X)
        self.train_error = float(np.sqrt(np.mean((fitted - Y) ** 2)) / max(np.abs(Y).max(), 1e-300))
        self.realtime.reset()
        return self

    # -------------------------------------------------------------- prediction
    def _need_fit(self) -> None:
        if self.model is None:
            raise InputError("LearnedSolver.fit(loads) must be called before predicting")

    def predict_batch(self, loads: np.ndarray) -> np.ndarray:
        """Predicted multipliers (n, r + q) for loads (n, 6): the MLP's forward pass."""
        self._need_fit()
        h = (np.atleast_2d(loads) - self._xm) / self._xs
        for W, b in zip(self._W[:-1], self._b[:-1]):
            h = np.maximum(h @ W + b, 0.0)
        out = (h @ self._W[-1] + self._b[-1]) * self._ys + self._ym
        out[:, self.realtime.rank :] = np.maximum(out[:, self.realtime.rank :], 0.0)
        return out

    def predict(self, wrench: ArrayLike) -> np.ndarray:
        """Predicted multipliers w_hat (r + q,) for one load (6,)."""
        return self.predict_batch(self.problem.check_wrench(wrench)[None, :])[0]

    def forces(self, multipliers: np.ndarray) -> np.ndarray:
        """lambda(w) = W^-1 P_C(-A^T w / 2) (m,): the dual's primal point (inside every cone)."""
        return self._layer.winv * self._layer.output(multipliers)

    # ------------------------------------------------------------------ solves
    def solve(self, wrench: ArrayLike, polish: bool = True) -> Solution:
        """Forces for one load g (6,) [N, N m]: predict, then polish/certify (see module doc)."""
        g = self.problem.check_wrench(wrench)
        start = time.perf_counter()
        w_hat = self.predict(g)
        if polish:
            self.realtime.warm_start(w_hat)
            sol = self.realtime.solve(g)
            sol.solve_time = time.perf_counter() - start
            sol.method = "learned"
            sol.info["polished"] = True
            return sol
        lam = self.forces(w_hat)
        elapsed = time.perf_counter() - start
        return self._certify(g, lam, w_hat, elapsed)

    def _certify(self, g: np.ndarray, lam: np.ndarray, w: np.ndarray, elapsed: float) -> Solution:
        """The raw prediction as a Solution: optimal only when it passes the exact check and
        its :class:`~graspforce.Certificate` (multipliers recovered from the primal) holds."""
        p = self.problem
        sol = Solution(p, g, lam, "max_iterations", "learned", solve_time=elapsed)
        sol.objective = float(lam @ lam)
        sol.info = {"polished": False, "multipliers": w}
        if sol.check():  # cheap test first: a raw prediction rarely passes it
            sol.certificate = Certificate.from_primal(p, g, lam)
            if sol.certificate.holds:
                sol.status = Status.OPTIMAL
                return sol
        sol.info["reason"] = "prediction not certified (exact check or certificate fails)"
        return sol
