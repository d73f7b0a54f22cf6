"""The study grid: grasps x contact models x method variants x load directions x magnitudes.

The paper's study (Cloutier & Yang 2018, Results section) is the full product

    3 grasps (tip, tripod, cylinder) x 2 contact models (hard HF, soft SF)
    x 7 method variants (socp, nonlinear, lmi, linear n_s = 4, 10, 20, socp_sum)
    x 18 directions (Table 2) x 100 magnitudes  = 75 600 solves.

A *variant* is a method plus its options: ``linear`` comes with ``segments`` n_s (the number
of edges of the polyhedral friction cone, paper eq. 21); the other methods have
``segments = 0``.  For SF contact ``linear`` uses the methods' soft polyhedral approximation
(the paper does not publish it).  :class:`StudyGrid` is a frozen, picklable description of a
subset of that product; :func:`quick_grid` is the preset of ``graspforce study --quick``.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field

from ..core.checks import check_int
from ..errors import InputError
from ..names import PAPER_GRASPS

__all__ = [
    "DEFAULT_MAGNITUDES",
    "DEFAULT_SCENARIOS",
    "GRASPS",
    "METHODS",
    "MODELS",
    "N_DIRECTIONS",
    "OPTIONAL_METHODS",
    "QUICK_MAGNITUDES",
    "QUICK_OVERRIDES",
    "SEGMENTS",
    "StudyGrid",
    "Variant",
    "full_grid",
    "quick_grid",
]

GRASPS = PAPER_GRASPS
MODELS = ("hard", "soft")
METHODS = ("socp", "nonlinear", "lmi", "linear", "socp_sum")
#: Methods a study can name (``--methods ... rnn``) but the default grid leaves out (slow).
OPTIONAL_METHODS = ("rnn", "barrier")
SEGMENTS = (4, 10, 20)
N_DIRECTIONS = 18
DEFAULT_MAGNITUDES = 100
#: The quick preset's magnitude indices into the 100-magnitude sweep, and its per-grasp
#: overrides (grasp, directions, magnitude indices): none, every grasp gets the same grid.
QUICK_MAGNITUDES = (33, 66)
QUICK_OVERRIDES: tuple = ()
#: Import path of the scenario provider (an object or module with ``paper_grasp(name,
#: model)``, ``loads(name, n)`` and ``directions()``).
DEFAULT_SCENARIOS = "graspforce.scenarios"


@dataclass(frozen=True, order=True)
class Variant:
    """A method with its options; ``segments`` is n_s for ``linear`` and 0 otherwise."""

    method: str
    segments: int = 0

    @property
    def label(self) -> str:
        """``"linear-10"`` for the LP with 10 segments, else the method name."""
        return f"{self.method}-{self.segments}" if self.segments else self.method

    @property
    def options(self) -> dict[str, int]:
        """Keyword options for :func:`graspforce.get_solver`."""
        return {"segments": self.segments} if self.segments else {}


def _names(kind: str, given: Iterable[str] | None, allowed: Sequence[str]) -> tuple[str, ...]:
    if given is None:
        return tuple(allowed)
    if isinstance(given, str):
        given = [given]
    out: list[str] = []
    for g in given:
        if not isinstance(g, str) or g not in allowed:
            raise InputError(f"unknown {kind} {g!r}; allowed: {', '.join(allowed)}")
        if g not in out:
            out.append(g)
    if not out:
        raise InputError(f"at least one {kind} is needed; allowed: {', '.join(allowed)}")
    return tuple(out)


def _ints(kind: str, given: Iterable[int] | None, default: Sequence[int], lo: int, hi: int):
    if given is None:
        return tuple(default)
    if isinstance(given, int):
        given = [given]
    out: list[int] = []
    for v in given:
        v = check_int(kind, v, lo, hi)
        if v not in out:
            out.append(v)
    if not out:
        raise InputError(f"at least one {kind} value is needed")
    return tuple(sorted(out))


@dataclass(frozen=True)
class StudyGrid:
    """A validated subset of the study grid.

    Parameters
    ----------
    grasps, models, methods : names among :data:`GRASPS`, :data:`MODELS`, :data:`METHODS`.
    segments : n_s values (integers >= 3) for the ``linear`` method.
    n_magnitudes : size of the magnitude sweep per direction (the paper: 100); the loads
        are the scenario provider's ``loads(grasp, n_magnitudes)``.
    magnitudes : indices (0-based) into that sweep to solve; ``None`` = all of them.
    directions : Table 2 direction numbers, 1..18.
    overrides : per-grasp ``(grasp, directions, magnitudes)`` replacing the two above for
        that grasp (the quick preset thins the expensive cylinder grasp this way).
    seed : recorded in every row (the methods are deterministic; no global random state is
        seeded or drawn from).
    scenarios : import path of the scenario provider (tests inject a stand-in).
    """

    grasps: tuple[str, ...] = GRASPS
    models: tuple[str, ...] = MODELS
    methods: tuple[str, ...] = METHODS
    segments: tuple[int, ...] = SEGMENTS
    n_magnitudes: int = DEFAULT_MAGNITUDES
    directions: tuple[int, ...] = field(default=tuple(range(1, N_DIRECTIONS + 1)))
    seed: int = 0
    scenarios: str = DEFAULT_SCENARIOS
    magnitudes: tuple[int, ...] | None = None
    overrides: tuple[tuple[str, tuple[int, ...], tuple[int, ...]], ...] = ()

    @classmethod
    def build(
        cls,
        grasps: Iterable[str] | None = None,
        models: Iterable[str] | None = None,
        methods: Iterable[str] | None = None,
        segments: Iterable[int] | None = None,
        n_magnitudes: int | None = None,
        directions: Iterable[int] | None = None,
        seed: int = 0,
        scenarios: str = DEFAULT_SCENARIOS,
        available: Sequence[str] | None = None,
        magnitudes: Iterable[int] | None = None,
        overrides: Iterable[tuple[str, Iterable[int], Iterable[int]]] = (),
    ) -> StudyGrid:
        """Validate user choices (``None`` = everything) and build the grid.

        ``available`` are the registered solver methods (default :func:`graspforce.methods`);
        a method of the study that is not registered is an error, naming what is.
        """
        methods_ = (
            METHODS if methods is None else _names("method", methods, METHODS + OPTIONAL_METHODS)
        )
        if available is None:
            from ..solvers import methods as registered

            available = registered()
        missing = [m for m in methods_ if m not in available]
        if missing:
            raise InputError(
                f"method(s) {', '.join(missing)} are not available in this installation; "
                "available: "
                f"{', '.join(m for m in METHODS + OPTIONAL_METHODS if m in available) or 'none'}"
            )
        n = DEFAULT_MAGNITUDES if n_magnitudes is None else n_magnitudes
        n = check_int("the number of magnitudes", n, 1, 10_000)
        seed = check_int("seed", seed, 0)
        if not isinstance(scenarios, str) or not scenarios:
            raise InputError(f"scenarios must be an import path, got {scenarios!r}")
        grasps_ = _names("grasp", grasps, GRASPS)
        all_dirs = range(1, N_DIRECTIONS + 1)
        mags = None if magnitudes is None else _ints("magnitudes", magnitudes, (), 0, n - 1)
        over = []
        for item in overrides:
            try:
                g, dirs, ms = item
            except (TypeError, ValueError) as e:
                raise InputError(
                    f"an override is (grasp, directions, magnitude indices), got {item!r}"
                ) from e
            (g,) = _names("grasp", [g], GRASPS)
            if g in grasps_:
                over.append(
                    (g, _ints("directions", dirs, (), 1, 18), _ints("magnitudes", ms, (), 0, n - 1))
                )
        return cls(
            grasps=grasps_,
            models=_names("contact model", models, MODELS),
            methods=methods_,
            segments=_ints("segments", segments, SEGMENTS, 3, 1000),
            n_magnitudes=n,
            directions=_ints("directions", directions, all_dirs, 1, 18),
            seed=seed,
            scenarios=scenarios,
            magnitudes=mags,
            overrides=tuple(over),
        )

    def loads_of(self, grasp: str) -> tuple[tuple[int, ...], tuple[int, ...]]:
        """(directions, magnitude indices) solved for ``grasp``."""
        for g, dirs, mags in self.overrides:
            if g == grasp:
                return dirs, mags
        mags = self.magnitudes if self.magnitudes is not None else range(self.n_magnitudes)
        return self.directions, tuple(mags)

    def variants(self) -> tuple[Variant, ...]:
        """Method variants in study order (linear once per n_s)."""
        out: list[Variant] = []
        for m in self.methods:
            if m == "linear":
                out.extend(Variant(m, s) for s in self.segments)
            else:
                out.append(Variant(m))
        return tuple(out)

    @property
    def n_rows(self) -> int:
        """Number of solves (= result rows) of the grid."""
        per_grasp = 0
        for g in self.grasps:
            dirs, mags = self.loads_of(g)
            per_grasp += len(dirs) * len(mags)
        return per_grasp * len(self.models) * len(self.variants())

    def settings(self) -> dict[str, object]:
        """The grid as plain JSON-able data (stored in the Parquet file's metadata)."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    def study_id(self) -> str:
        """A short hash of :meth:`settings`: equal settings, equal id, on any machine."""
        text = json.dumps(self.settings(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:12]


def full_grid(**changes: object) -> StudyGrid:
    """The paper's full study (plus ``socp``): every grasp, model, variant, 18 x 100 loads."""
    return StudyGrid.build(**changes)  # type: ignore[arg-type]


def quick_grid(**changes: object) -> StudyGrid:
    """``--quick`` (under a minute on 2 cores): every grasp, model and method variant; all
    18 directions at :data:`QUICK_MAGNITUDES` (magnitude indices 33 and 66 of the
    100-magnitude sweep, i.e. 1/3 and 2/3 of its range: the loads are rows of the full
    study): 1512 solves, 5-15 s on 2 workers here.
    """
    changes.setdefault("n_magnitudes", DEFAULT_MAGNITUDES)
    changes.setdefault("magnitudes", QUICK_MAGNITUDES)
    changes.setdefault("overrides", QUICK_OVERRIDES)
    return StudyGrid.build(**changes)  # type: ignore[arg-type]
