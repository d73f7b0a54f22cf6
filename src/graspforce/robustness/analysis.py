"""``robustness(...)``: Monte Carlo probability of grasp failure and its sensitivities.

For every grasp (a paper scenario, a grasp file, a problem) and method:

1. plan: lambda* = the method's answer on the planned geometry and load;
2. draw the contact offsets (and friction) in seeded batches (batch b of grasp G uses
   ``SeedSequence(seed, spawn_key=(crc32(G), b))``, the same draws for every method: common
   random numbers, and the same numbers for any worker count or executor);
3. per draw, the criteria's factors S (see :mod:`.criteria`), failure at kappa: S > kappa;
4. p_f(kappa) with Wilson intervals, kappa for p_f <= 1 % and 0.1 %, score-function
   sensitivities alpha_mu, alpha_sigma per variable and per contact (:mod:`.estimators`).

Stopping: with ``rel_halfwidth`` set, batches are added (in rounds of growing size) until,
for every method of a grasp, the primary criterion's (the first in ``criteria``) p_f at
``stop_kappa`` (default: the first kappa) has a Wilson half-width <= rel_halfwidth * p_f,
or ``max_samples`` is reached; the rule is checked after each batch in order, so the
result does not depend on ``workers``.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, field
from statistics import NormalDist
from typing import Any

import numpy as np
import pandas as pd

from ..core.problem import ForceProblem
from ..errors import GraspForceError, InputError
from ..io.atomic import atomic_write
from ..names import PAPER_GRASPS
from ..parallel import Executor
from ..solvers import solve
from .criteria import GripCriterion, ReplanCriterion, settle_load
from .estimators import (
    batch_rng,
    factor_quantile,
    failure_curve,
    first_stop,
    score_sensitivities,
)
from .perturb import GraspModel, Perturbation
from .readings import HandPose, ReachCriterion, rerun_factor
from .settings import RobustnessSettings, parse_method, settings_from

__all__ = [
    "PAPER_METHODS",
    "RobustnessResult",
    "RobustnessSettings",
    "model_from_scenario",
    "parse_method",
    "robustness",
]

#: The paper's Table 10 columns.
PAPER_METHODS = ("lmi", "nonlinear", "linear:4", "linear:10", "linear:20")
TARGETS = (0.01, 0.001)
CURVE_GRID = np.round(np.linspace(1.0, 3.0, 201), 6)


# --------------------------------------------------------------------------- sources
def model_from_scenario(sc: Any, name: str) -> GraspModel:
    """A :class:`GraspModel` from a paper scenario: object surface, link Jacobians.

    The link Jacobians (for ``jacobian="follow"``) come from ``sc.hand.jacobian`` at each
    contact's phalanx (``sc.contact_links``); they are checked against the problem's J
    (R_i^T Jv_i must equal its rows) and dropped, with a note, if they disagree.
    """
    problem, wrench = sc.problem, np.asarray(sc.weight, float)
    shape = getattr(sc, "object", None)
    model = GraspModel.from_problem(problem, wrench, name=name, shape=shape)
    points = getattr(sc, "contact_points", None)
    if shape is not None and points is not None and getattr(sc, "hand", None) is not None:
        model.hand_pose = HandPose(sc.hand, np.asarray(sc.q, float), tuple(points), shape)
    if getattr(sc, "contact_links", None) is None:  # e.g. a MuJoCo scenario
        return model  # from_problem's note stands: the Jacobian held fixed, no link information
    model.notes = [n for n in model.notes if "held fixed" not in n]
    try:
        jv, jw = _link_jacobians(sc)
    except Exception as e:  # any layout we do not understand: fall back, say so
        model.notes.append(f"link Jacobians unavailable ({e}); jacobian='fixed'")
        return model
    if jv is not None:
        J = problem.jacobian
        frames = problem.grasp.frames
        ok = True
        for i in range(problem.n_contacts):
            o = problem.offsets[i]
            rows = frames[i].T @ jv[i]
            if not np.allclose(rows, J[o : o + 3], atol=1e-7 * max(1.0, np.abs(J).max())):
                ok = False
        if ok:
            model.jv, model.jw = jv, jw
        else:
            model.notes.append("link Jacobians disagree with the problem's J; jacobian='fixed'")
    return model


def _link_jacobians(sc: Any) -> tuple[np.ndarray | None, np.ndarray | None]:
    hand, q, links = sc.hand, np.asarray(sc.q, float), sc.contact_links
    p = sc.problem
    if p.jacobian is None:
        return None, None
    k = p.jacobian.shape[1]
    nc = p.n_contacts
    jv = np.zeros((nc, 3, k))
    jw = np.zeros((nc, 3, k))
    for i, c in enumerate(p.grasp.contacts):
        link = links[i]
        if link is None or (isinstance(link, str) and link.startswith("palm")):
            continue
        if isinstance(link, tuple) and len(link) == 2:
            digit, seg = link
        else:
            digit, seg = link.digit, getattr(link, "name", getattr(link, "link", None))
        if isinstance(seg, str) and seg.startswith("palm"):
            continue
        idx = hand.segment(digit, seg).link if isinstance(seg, str) else int(seg)
        T = hand.fingers[digit].frames(hand.digit_q(q, digit))[idx]
        p_local = T[:3, :3].T @ (c.position - T[:3, 3])
        j6 = hand.jacobian(q, digit, idx, p_local)
        jv[i], jw[i] = j6[:3], j6[3:]
    return jv, jw


def _resolve(source: Any) -> tuple[str, str, Any]:
    """(grasp label, model label, picklable spec) of one source."""
    if isinstance(source, GraspModel):
        return source.name, _model_label(source.problem), source
    if isinstance(source, tuple) and len(source) == 2 and isinstance(source[0], ForceProblem):
        m = GraspModel.from_problem(source[0], source[1])
        return m.name, _model_label(m.problem), m
    if isinstance(source, str):
        from ..io.gripfile import load_grasp_file
        from ..io.sources import PaperGraspName, parse_source

        parsed = parse_source(source)
        if isinstance(parsed, PaperGraspName):
            return parsed.name, parsed.model, ("paper", parsed.name, parsed.model)

        gfile = load_grasp_file(source)
        m = GraspModel.from_problem(gfile.problem, gfile.wrench, name=gfile.name)
        return m.name, _model_label(m.problem), m
    if hasattr(source, "problem") and hasattr(source, "weight"):
        name = str(getattr(source, "name", "scenario"))
        m = model_from_scenario(source, name)
        return name, _model_label(m.problem), m
    raise InputError(
        "a robustness source is a paper grasp name ('tip', 'tripod', 'cylinder', optionally "
        "':soft'), a grasp file path, a Scenario, a GraspModel or a (ForceProblem, wrench) "
        f"pair; got {type(source).__name__}"
    )


def _model_label(p: ForceProblem) -> str:
    kinds = set(p.models)
    return kinds.pop() if len(kinds) == 1 else "mixed"


_MODELS: dict[Any, GraspModel] = {}
_PLANS: dict[Any, Any] = {}


def _model(spec: Any) -> GraspModel:
    if isinstance(spec, GraspModel):
        return spec
    key = spec
    if key not in _MODELS:
        import importlib

        # importlib, not "from .. import scenarios": the package's lazy __getattr__ recurses
        scenarios = importlib.import_module("graspforce.scenarios")
        _, name, model = spec
        sc = scenarios.paper_grasp(name, model=model)
        _MODELS[key] = model_from_scenario(sc, f"{name}")
    return _MODELS[key]


def _fingerprint(model: GraspModel) -> str:
    """A digest of everything a plan depends on (stable across processes; recomputed each
    call, a few small arrays, rather than memoised on the model)."""
    import hashlib

    p = model.problem
    h = hashlib.sha1()
    for arr in (
        p.G,
        model.wrench,
        p.mu_given,
        p.torsion_given,
        p.min_normal,
        p.max_normal,
        p.jacobian,
        p.torque_lower,
        p.torque_upper,
    ):
        if arr is not None:
            h.update(np.ascontiguousarray(arr).tobytes())
    h.update(repr((p.models, p.friction_safety, p.torsion_weight)).encode())
    return h.hexdigest()


def _plan(case: str, model: GraspModel, method: str, floor: float) -> dict[str, Any]:
    key = (case, _fingerprint(model), method, floor)
    if key in _PLANS:
        return _PLANS[key]
    name, options = parse_method(method)
    p = model.problem
    g = model.wrench
    deficiency = 6 - p.rank
    g_plan, removed, _ = settle_load(p.G, g, deficiency) if p.outside_range(g) else (g, 0.0, 0)
    plan: dict[str, Any] = {"method": method, "error": None, "settled_plan": removed}
    try:
        sol = solve(p, g_plan, method=name, **options)
    except GraspForceError as e:
        plan["error"] = f"{type(e).__name__}: {e}"
        _PLANS[key] = plan
        return plan
    if not sol.found:
        plan["error"] = f"planned grasp not solved ({sol.status})"
        _PLANS[key] = plan
        return plan
    plan["solution"] = sol
    plan["grip"] = GripCriterion(model, sol.normal_forces, floor=floor)
    ga = p.G[:, plan["grip"].cols]
    plan["grip_deficiency"] = 6 - int(np.linalg.matrix_rank(ga, tol=1e-9 * np.abs(ga).max()))
    plan["deficiency"] = deficiency
    plan["replan"] = ReplanCriterion(model, name, sol, **options)
    _PLANS[key] = plan
    return plan


@dataclass(frozen=True)
class _Chunk:
    case: str
    spec: Any
    stream: int
    batch: int
    size: int
    batch_size: int
    seed: int
    perturbation: Perturbation
    methods: tuple[str, ...]
    criteria: tuple[str, ...]
    floor: float


def _factors(crit: str, plan: dict[str, Any], smp: Any, g: np.ndarray, done: dict):
    """(factors (n,), statuses, settled moments (n,)) of one criterion over a batch.

    ``done`` holds the criteria already computed for this batch: ``rerun`` reads the
    statuses of ``replan`` (the same re-run) instead of solving again."""
    n = len(smp)
    fac, status, settled = np.empty(n), [], np.zeros(n)
    if crit == "rerun" and "replan" in done:
        st = done["replan"][1]
        return np.array([rerun_factor(x) for x in st]), list(st), done["replan"][2]
    for k in range(n):
        if crit == "reach":
            fac[k], st = plan["reach"].factor(smp, k)
        elif crit == "grip":
            Ga = smp.G[k][:, plan["grip"].cols]
            gk, settled[k], _ = settle_load(Ga, g, plan["grip_deficiency"])
            J = None if smp.J is None else smp.J[k]
            fac[k], st = plan["grip"].factor(smp.G[k], J, smp.mu[k], smp.torsion[k], gk)
        else:  # replan, rerun: the method re-run on the perturbed grasp
            gk, settled[k], _ = settle_load(smp.G[k], g, plan["deficiency"])
            fac[k], st = plan["replan"].factor(smp, k, gk)
            if crit == "rerun":
                fac[k] = rerun_factor(st)
        status.append(st)
    return fac, status, settled


def _run_chunk(ch: _Chunk) -> pd.DataFrame:
    """Per-sample rows of one batch, every method and criterion (top level: picklable)."""
    model = _model(ch.spec)
    names = ch.perturbation.variables(model.n_contacts)[0]
    rng = batch_rng(ch.seed, ch.stream, ch.batch)
    x = ch.perturbation.draw(model.n_contacts, rng, ch.batch_size)[: ch.size]
    smp = ch.perturbation.apply(model, x)
    frames = []
    reach = None  # geometric only: the same for every method, computed once per batch
    for method in ch.methods:
        plan = _plan(ch.case, model, method, ch.floor)
        if plan["error"] is not None:
            continue
        n = len(smp)
        out: dict[str, Any] = {
            "case": ch.case,
            "method": method,
            "sample": ch.batch * ch.batch_size + np.arange(n),
            "batch": ch.batch,
        }
        done: dict[str, tuple] = {}
        settled = np.zeros(n)
        for crit in ch.criteria:
            if crit == "reach":
                reach = reach or _factors(crit, {"reach": ReachCriterion(model)}, smp, None, {})
                done[crit] = reach
            else:
                done[crit] = _factors(crit, plan, smp, model.wrench, done)
            out[f"{crit}_factor"], out[f"{crit}_status"] = done[crit][0], done[crit][1]
            settled = np.maximum(settled, done[crit][2])
        out["settled_moment"] = settled
        for j, nm in enumerate(names):
            out[f"x_{nm}"] = x[:, j]
        frames.append(pd.DataFrame(out))
    if not frames:
        return pd.DataFrame()
    return pd.concat(frames, ignore_index=True)


# --------------------------------------------------------------------------- result
@dataclass
class RobustnessResult:
    """Everything one run produced (all tables are pandas DataFrames).

    samples: one row per (grasp, method, draw): factors and status per criterion, the
        settled moment [N m], the draws x_* [m] (friction: log-factor).
    curves: p_f(kappa) with Wilson interval per case, method, criterion (``stated`` marks
        the requested kappas).
    targets: kappa needed for p_f <= 1 % and 0.1 %, with order-statistic intervals.
    sensitivities: per variable: dp_f/dm, dp_f/ds [1/m], alpha_mu, alpha_sigma (+ SEs).
    contacts: per contact: alpha_sigma = sum over its location variables (the normalised
        derivative of p_f with respect to the log of that contact's SD), |alpha_mu|
        (norm over its two directions), ranked.
    cases: per case: grasp, model, rank, unresisted direction, notes; plans: per (case,
        method): planned total normal force or why no plan.
    """

    samples: pd.DataFrame
    curves: pd.DataFrame
    targets: pd.DataFrame
    sensitivities: pd.DataFrame
    contacts: pd.DataFrame
    cases: pd.DataFrame
    plans: pd.DataFrame
    settings: dict[str, Any] = field(default_factory=dict)

    def table10(self, criterion: str = "grip", kappa: float | None = None) -> pd.DataFrame:
        """The Table 10 replica: p_f [%] (Wilson interval) per (grasp, model) x method."""
        kappa = self.settings["kappas"][0] if kappa is None else float(kappa)
        c = self.curves
        c = c[(c.criterion == criterion) & np.isclose(c.kappa, kappa)]
        cell = c.assign(
            text=[
                f"{100 * p:.2f}% [{100 * lo:.2f}, {100 * hi:.2f}]"
                for p, lo, hi in zip(c.p_f, c.lower, c.upper)
            ]
        )
        table = cell.pivot_table(
            index=["grasp", "model"], columns="method", values="text", aggfunc="first"
        )
        cols = [m for m in self.settings["methods"] if m in table.columns]
        return table.reindex(columns=cols).fillna("—")

    def to_parquet(self, directory: str) -> dict[str, str]:
        """Write robustness.parquet (samples) and robustness_<table>.parquet, atomically."""
        import json
        import os

        os.makedirs(directory, exist_ok=True)
        paths = {}
        tables = {
            "robustness": self.samples,
            "robustness_curves": self.curves,
            "robustness_targets": self.targets,
            "robustness_sensitivities": self.sensitivities,
            "robustness_contacts": self.contacts,
            "robustness_cases": self.cases,
            "robustness_plans": self.plans,
        }
        meta = json.dumps(self.settings, default=str)
        for name, df in tables.items():
            path = os.path.join(directory, f"{name}.parquet")
            _atomic_parquet(df, path, meta)
            paths[name] = path
        return paths


def _atomic_parquet(df: pd.DataFrame, path: str, meta: str) -> None:

    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(df, preserve_index=False)
    table = table.replace_schema_metadata(
        {**(table.schema.metadata or {}), b"graspforce.robustness": meta.encode()}
    )
    atomic_write(path, lambda tmp: pq.write_table(table, tmp))


# --------------------------------------------------------------------------- driver
def robustness(
    source: Any = None, *, settings: RobustnessSettings | None = None, **options: Any
) -> RobustnessResult:
    """Probability of grasp failure under contact-location uncertainty, and sensitivities.

    source : one source or a list (paper grasp name ``"tip"``/``"tripod:soft"``..., grasp
        file path, Scenario, :class:`GraspModel`, ``(ForceProblem, wrench)``); ``None``: the
        paper's three grasps, hard and soft.
    settings, options : a :class:`RobustnessSettings` and/or its fields as keywords
        (``method``, ``sigma``, ``samples``, ``criteria=("grip", "replan", "rerun",
        "reach")``, ``kappas``, ``seed``, ``workers``, ...; see :mod:`.settings`); keywords
        override the fields of ``settings``.
    """
    st = settings_from(settings, options)
    cases = _cases(source)
    for _key, _, _, spec in cases:  # sigma against each grasp's contact count, up front
        st.perturbation.variables(_model(spec).n_contacts)
    frames, stops = _sample(cases, st)
    rows = [df for key in frames for df in frames[key] if len(df)]
    samples_df = pd.concat(rows, ignore_index=True) if rows else pd.DataFrame()
    info = {key: (grasp, ml) for key, grasp, ml, _ in cases}
    if len(samples_df):
        samples_df.insert(1, "grasp", samples_df.case.map(lambda k: info[k][0]))
        samples_df.insert(2, "model", samples_df.case.map(lambda k: info[k][1]))
    return _summarise(samples_df, cases, st, st.record(stops))


def _cases(source: Any) -> list[tuple[str, str, str, Any]]:
    """(case key "grasp:model", grasp, model label, spec) per source (see robustness)."""
    if source is None:
        sources: list[Any] = [f"{g}:{md}" for g in PAPER_GRASPS for md in ("hard", "soft")]
    elif isinstance(source, (list, tuple)) and not (
        len(source) == 2 and isinstance(source[0], ForceProblem)
    ):
        sources = list(source)
    else:
        sources = [source]
    cases = []
    for src in sources:
        grasp, model_label, spec = _resolve(src)
        cases.append((f"{grasp}:{model_label}", grasp, model_label, spec))
    return cases


def _chunk(key: str, spec: Any, b: int, st: RobustnessSettings) -> _Chunk:
    size = min(st.batch_size, st.target_samples - b * st.batch_size)
    return _Chunk(key, spec, zlib.crc32(key.encode()), b, size, st.batch_size, st.seed,
                  st.perturbation, st.methods, tuple(st.criteria), st.floor)  # fmt: skip


def _sample(cases, st: RobustnessSettings) -> tuple[dict[str, list[pd.DataFrame]], dict]:
    """Draw batches until each case has its samples (or meets the stopping rule).

    Batches per case per round: all at once for a fixed sample count; with the stopping
    rule, a first round of 2 per lane, then the number the current estimate predicts (at
    most doubling), in multiples of the lanes: few executor start-ups, little overshoot;
    results are cut at the first batch meeting the rule.
    """
    frames: dict[str, list[pd.DataFrame]] = {c[0]: [] for c in cases}
    running = {c[0] for c in cases}
    next_batch = dict.fromkeys(running, 0)
    lanes = max(1, st.workers if st.scheduler is None else 4)
    first = math.ceil(st.target_samples / st.batch_size) if st.rel_halfwidth is None else 2 * lanes
    wave = dict.fromkeys(running, first)
    stops: dict[str, int] = {}
    with Executor(st.workers, st.scheduler) as executor:
        while running:
            chunks = []
            for key, _, _, spec in cases:
                for _ in range(wave[key] if key in running else 0):
                    if next_batch[key] * st.batch_size >= st.target_samples:
                        break
                    chunks.append(_chunk(key, spec, next_batch[key], st))
                    next_batch[key] += 1
            if not chunks:
                break
            results = executor.map(_run_chunk, chunks, desc="robustness", progress=st.progress)
            for ch, df in zip(chunks, results):
                frames[ch.case].append(df)
            for key in list(running):
                _advance(key, frames, running, next_batch, wave, stops, lanes, st)
    return frames, stops


def _advance(key, frames, running, next_batch, wave, stops, lanes, st) -> None:
    """After a round: stop a finished case, or size its next wave (see :func:`_sample`)."""
    if next_batch[key] * st.batch_size >= st.target_samples:
        running.discard(key)
    if st.rel_halfwidth is None:
        return
    crit, rel, conf = st.criteria[0], st.rel_halfwidth, st.confidence
    stop = _stop_index(frames[key], crit, st.stop_kappa, rel, conf)
    if stop is not None:
        frames[key] = frames[key][: stop + 1]
        stops[key] = stop + 1
        running.discard(key)
        return
    done = next_batch[key]
    need = _predicted_batches(frames[key], crit, st.stop_kappa, rel, conf, st.batch_size)
    more = min(max(need - done, lanes), 2 * done) if need else 2 * done
    wave[key] = max(lanes, math.ceil(more / lanes) * lanes)


def _predicted_batches(dfs, criterion, kappa, rel, confidence, batch_size) -> int | None:
    """Batches the stopping rule should need, from the current p_f (None if no failure)."""
    df = pd.concat(dfs, ignore_index=True)
    if not len(df):
        return None
    p = df.groupby("method")[f"{criterion}_factor"].apply(
        lambda s: float(np.mean(~(s.to_numpy() <= kappa)))
    )
    p_min = float(p.min())
    if p_min <= 0:
        return None
    z = NormalDist().inv_cdf(0.5 + confidence / 2)
    n = 1.1 * z * z * (1.0 - p_min) / (p_min * rel * rel)
    return math.ceil(n / batch_size)


def _stop_index(dfs, criterion, kappa, rel, confidence) -> int | None:
    fails, counts = [], []
    for df in dfs:
        if not len(df):
            return None
        grouped = df.groupby("method", sort=True)[f"{criterion}_factor"]
        f = grouped.apply(lambda s: int(np.sum(~(s.to_numpy() <= kappa))))
        fails.append(f.to_numpy())
        counts.append(grouped.size().to_numpy())
    return first_stop(np.array(fails), np.array(counts), rel, confidence)


# --------------------------------------------------------------------------- summary
def _summarise(samples_df, cases, st: RobustnessSettings, record) -> RobustnessResult:
    """The result tables from the per-sample rows (see :class:`RobustnessResult`)."""
    out: dict[str, list] = {k: [] for k in ("curves", "targets", "sens", "contacts")}
    case_rows, plan_rows = [], []
    for key, grasp, ml, spec in cases:
        model = _model(spec)
        case_rows.append(_case_row(key, grasp, ml, model))
        for method in st.methods:
            plan = _plan(key, model, method, st.floor)
            plan_rows.append(_plan_row(key, grasp, ml, method, plan, model.n_contacts))
            if plan["error"] is not None or not len(samples_df):
                continue
            rows = samples_df[(samples_df.case == key) & (samples_df.method == method)]
            if len(rows):
                base = {"case": key, "grasp": grasp, "model": ml, "method": method}
                _criterion_rows(out, rows, base, model.n_contacts, st)
    contacts = pd.DataFrame(out["contacts"])
    if len(contacts):
        contacts["rank"] = (
            contacts.groupby(["case", "method", "criterion", "kappa"])["alpha_sigma"]
            .rank(ascending=False, method="first", na_option="bottom")
            .astype(int)
        )
    return RobustnessResult(
        samples=samples_df,
        curves=pd.concat(out["curves"], ignore_index=True) if out["curves"] else pd.DataFrame(),
        targets=pd.DataFrame(out["targets"]),
        sensitivities=pd.DataFrame(out["sens"]),
        contacts=contacts,
        cases=pd.DataFrame(case_rows),
        plans=pd.DataFrame(plan_rows),
        settings=record,
    )


def _case_row(key: str, grasp: str, ml: str, model: GraspModel) -> dict[str, Any]:
    p = model.problem
    notes = list(model.notes)
    if p.rank < 6:
        u = model.grasp.unresisted_directions()[:, 0]
        notes.append(
            f"rank(G) = {p.rank}: the moment about the contact line (unresisted direction "
            f"{np.round(u, 3).tolist()}) is removed from each load (the object swings "
            "about that line and settles)"
        )
    return {"case": key, "grasp": grasp, "model": ml, "n_contacts": p.n_contacts,
            "rank": p.rank, "surface": model.surface.name, "notes": " | ".join(notes)}  # fmt: skip


def _plan_row(key, grasp, ml, method, plan, nc) -> dict[str, Any]:
    row = {"case": key, "grasp": grasp, "model": ml, "method": method,
           "planned": plan["error"] is None, "reason": plan["error"] or ""}  # fmt: skip
    if plan["error"] is None:
        row["planned_total_normal"] = float(np.sum(plan["solution"].normal_forces))
        row["released_contacts"] = int(nc - plan["grip"].active.size)
    return row


def _criterion_rows(out, rows, base, nc, st: RobustnessSettings) -> None:
    """Curves, kappa targets and sensitivities of every criterion for one (case, method)."""
    names, contact, kind, m, s = st.perturbation.variables(nc)
    X = rows[[f"x_{nm}" for nm in names]].to_numpy()
    grid = np.unique(np.concatenate([CURVE_GRID, np.array(st.kappas)]))
    for c in st.criteria:
        S = rows[f"{c}_factor"].to_numpy()
        b = {**base, "criterion": c}
        cur = failure_curve(S, grid, st.confidence)
        cur["stated"] = np.isin(cur.kappa, st.kappas)
        out["curves"].append(cur.assign(**b))
        for t in TARGETS:
            fq = factor_quantile(S, t, st.confidence)
            out["targets"].append({**b, "target_p_f": t, "kappa": fq.kappa, "lower": fq.lower,
                                   "upper": fq.upper, "n": fq.n})  # fmt: skip
        for kv in st.kappas:
            sens = score_sensitivities(~(S <= kv), X, m, s)
            out["sens"] += _sensitivity_rows({**b, "kappa": kv}, sens, names, contact, kind, m, s)
            out["contacts"] += _contact_rows({**b, "kappa": kv}, sens, contact, kind, nc)


def _sensitivity_rows(b, sens, names, contact, kind, m, s) -> list[dict[str, Any]]:
    return [
        {**b, "p_f": sens.p_f, "variable": nm, "contact": int(contact[j]) + 1, "kind": kind[j],
         "mean": m[j], "sd": s[j], "dp_dm": sens.dp_dm[j], "se_dp_dm": sens.se_dm[j],
         "dp_ds": sens.dp_ds[j], "se_dp_ds": sens.se_ds[j], "alpha_mu": sens.alpha_mu[j],
         "se_alpha_mu": sens.se_alpha_mu[j], "alpha_sigma": sens.alpha_sigma[j],
         "se_alpha_sigma": sens.se_alpha_sigma[j]}
        for j, nm in enumerate(names)
    ]  # fmt: skip


def _contact_rows(b, sens, contact, kind, nc) -> list[dict[str, Any]]:
    """Per contact: alpha_sigma summed over its location variables, |alpha_mu| (norm)."""
    loc = np.array([kd in ("u", "v") for kd in kind])
    rows = []
    for ci in range(nc):
        sel = loc & (contact == ci)
        rows.append({**b, "p_f": sens.p_f, "contact": ci + 1,
                     "alpha_sigma": float(np.sum(sens.alpha_sigma[sel])),
                     "se_alpha_sigma": float(np.sqrt(np.sum(sens.se_alpha_sigma[sel] ** 2))),
                     "alpha_mu_norm": float(np.linalg.norm(sens.alpha_mu[sel]))})  # fmt: skip
    return rows
