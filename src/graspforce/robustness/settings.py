"""``RobustnessSettings``: every option of :func:`graspforce.robustness.robustness`, checked once.

Fields (all keyword arguments of ``robustness``):

method : a method name or a list (``"linear:10"`` = linear with 10 segments).
sigma, mean : [m] SD and mean of each contact offset (scalar, per contact, or per contact and
    direction); ``jacobian``, ``mu_cv``: see :class:`~graspforce.robustness.Perturbation`.
samples : draws per grasp (ignored when ``rel_halfwidth`` is set: then up to ``max_samples``,
    stopping by the rule of :mod:`graspforce.robustness.analysis`).
criteria : among ``"grip"``, ``"replan"``, ``"rerun"``, ``"reach"``; kappas >= 1.
floor : [N] cap floor of the grip criterion for contacts the plan releases.
seed, workers, scheduler : reproducible seeding; executor as :class:`~graspforce.parallel.Executor`.
batch_size, stop_kappa, confidence, progress : batching, the stopping rule's kappa (default the
    first), the confidence of the Wilson intervals, a progress bar.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.checks import check_int
from ..errors import InputError
from ..parallel import check_workers
from .criteria import check_criteria
from .perturb import DEFAULT_SIGMA, Perturbation

__all__ = ["RobustnessSettings", "parse_method", "settings_from"]


def _check_kappas(kappas: ArrayLike) -> tuple[float, ...]:
    try:
        k = tuple(float(v) for v in np.atleast_1d(np.asarray(kappas, dtype=float)))
    except (TypeError, ValueError) as e:
        raise InputError(f"kappas must be numbers >= 1, got {kappas!r}") from e
    if not k or any(not math.isfinite(v) or v < 1.0 for v in k):
        raise InputError(f"kappas (grip factors) must be finite numbers >= 1, got {kappas!r}")
    return k


def _positive_int(name: str, value: object) -> int:
    return check_int(name, value, 1)


def parse_method(spec: str) -> tuple[str, dict[str, Any]]:
    """``"linear:10"`` -> ("linear", {"segments": 10}); other names pass through."""
    if not isinstance(spec, str) or not spec:
        raise InputError(f"a method must be a name such as 'socp' or 'linear:10', got {spec!r}")
    name, _, arg = spec.partition(":")
    from ..solvers import methods as registered

    if name not in registered():
        raise InputError(
            f"unknown method {name!r}; available methods: {', '.join(registered())} "
            "(linear takes its segments as 'linear:10')"
        )
    if not arg:
        return name, {}
    if name != "linear":
        raise InputError(f"only 'linear' takes ':segments' (e.g. 'linear:10'), got {spec!r}")
    try:
        return name, {"segments": int(arg)}
    except ValueError as e:
        raise InputError(f"segments must be an integer in {spec!r}") from e


def _methods(method: str | Sequence[str]) -> tuple[str, ...]:
    methods = (method,) if isinstance(method, str) else tuple(method)  # type: ignore[arg-type]
    if not methods:
        raise InputError("give at least one method")
    for m in methods:
        parse_method(m)
    return methods


@dataclass(frozen=True)
class RobustnessSettings:
    """The options of one robustness run (module docstring); validated on construction."""

    method: str | Sequence[str] = "socp"
    sigma: ArrayLike = DEFAULT_SIGMA
    samples: int = 2000
    criteria: Sequence[str] = ("grip", "replan")
    kappas: Sequence[float] = (1.1, 1.25, 1.5)
    seed: int = 0
    workers: int = 1
    scheduler: str | None = None
    rel_halfwidth: float | None = None
    max_samples: int = 200_000
    mean: ArrayLike = 0.0
    jacobian: str = "auto"
    mu_cv: float = 0.0
    floor: float = 0.0
    batch_size: int = 250
    stop_kappa: float | None = None
    confidence: float = 0.95
    progress: bool = False

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "method", _methods(self.method))
        put(self, "criteria", check_criteria(self.criteria))
        put(self, "kappas", _check_kappas(self.kappas))
        for name in ("samples", "max_samples", "batch_size"):
            put(self, name, _positive_int(name, getattr(self, name)))
        put(self, "seed", check_int("seed", self.seed, 0))
        if self.scheduler is None:
            put(self, "workers", check_workers(self.workers))
        if self.rel_halfwidth is not None:
            r = float(self.rel_halfwidth)
            if not (0 < r < 1):
                raise InputError(f"rel_halfwidth must be in (0, 1), e.g. 0.1, got {r!r}")
            put(self, "rel_halfwidth", r)
        k = self.kappas[0] if self.stop_kappa is None else _check_kappas([self.stop_kappa])[0]
        put(self, "stop_kappa", k)
        put(self, "floor", float(self.floor))
        self.perturbation  # noqa: B018  (checks sigma, mean, jacobian, mu_cv)

    @property
    def methods(self) -> tuple[str, ...]:
        return self.method  # type: ignore[return-value]

    @property
    def perturbation(self) -> Perturbation:
        return Perturbation(self.sigma, self.mean, self.jacobian, self.mu_cv)

    @property
    def target_samples(self) -> int:
        """Draws per grasp to aim for: ``max_samples`` with the stopping rule, else ``samples``."""
        return self.max_samples if self.rel_halfwidth is not None else self.samples

    def record(self, stops: dict[str, int]) -> dict[str, Any]:
        """The JSON-able record kept with the results (``RobustnessResult.settings``)."""
        d = asdict(self)
        for k in ("workers", "scheduler", "progress", "method"):
            d.pop(k)
        d.update(
            methods=list(self.methods),
            criteria=list(self.criteria),
            kappas=list(self.kappas),
            sigma=np.asarray(self.sigma, float).tolist(),
            mean=np.asarray(self.mean, float).tolist(),
            mu_cv=float(self.mu_cv),
            stopped_after_batches=stops,
        )
        return d


def settings_from(settings: RobustnessSettings | None, options: dict[str, Any]):
    """``settings`` (or the defaults) with ``options`` replacing fields; unknown keys are an
    InputError naming the allowed ones."""
    names = {f.name for f in fields(RobustnessSettings)}
    unknown = sorted(set(options) - names)
    if unknown:
        raise InputError(
            f"unknown robustness option(s) {', '.join(unknown)}; "
            f"allowed: {', '.join(sorted(names))}"
        )
    if settings is None:
        return RobustnessSettings(**options)
    if not isinstance(settings, RobustnessSettings):
        raise InputError(f"settings must be a RobustnessSettings, got {type(settings).__name__}")
    return RobustnessSettings(**{**{n: getattr(settings, n) for n in names}, **options})
