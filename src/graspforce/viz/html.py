"""Interactive 3-D views of a grasp as self-contained HTML pages (plotly; the ``html`` extra).

The page embeds plotly.js (no CDN: it works offline) and shows, in the palm frame in mm: the
hand's bones per digit, the palm, the object, every contact (numbered from 1) with its frame
(n, t, o), the force it applies to the object as an arrow ending at the contact, and its
friction cone. Drag to rotate, scroll to zoom. Hovering a contact shows its finger and
phalanx, its force components in the contact frame [N] and in the palm frame [N], its margin
to slipping and the torques of the joints that move it. Buttons and the legend toggle the
cones and frames.

The margin to slipping of a contact is m = lambda_n - sqrt((lambda_t^2 + lambda_o^2)/mu^2
+ lambda_m^2/mu_t^2) [N] (the lambda_m term for soft contacts only): the normal force that could
be lost before the contact slides, at its true mu (no safety factor); 0 on the cone's surface.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError, MissingExtraError
from ..io.atomic import write_text
from ..objects import Box, Cylinder
from .style import (
    CONE_COLOUR,
    DIGIT_COLOURS,
    FRAME_COLOURS,
    INK,
    NEUTRAL_COLOUR,
    OBJECT_COLOUR,
    PALM_FACE_COLOUR,
    arrow_scale,
    cone_outline,
)

__all__ = ["contact_hover", "problem_figure", "scenario_figure", "slip_margin", "write_html"]

MM = 1e3  # the page is drawn in millimetres


def _plotly():
    try:
        import plotly.graph_objects as go
    except ImportError as e:
        raise MissingExtraError.named("html", "interactive HTML views", str(e)) from e
    return go


def slip_margin(force, mu: float, torsion: float | None) -> float:
    """lambda_n - sqrt((lambda_t^2 + lambda_o^2)/mu^2 + lambda_m^2/mu_t^2) [N] (module doc)."""
    f = np.asarray(force, float)
    s = (f[1] ** 2 + f[2] ** 2) / mu**2
    if len(f) == 4 and torsion:
        s += f[3] ** 2 / torsion**2
    return float(f[0] - math.sqrt(s))


def _joint_lines(problem, solution, i: int, names) -> list[str]:
    """'name: tau N m' for the joints whose Jacobian column moves contact i."""
    J = problem.jacobian
    tau = solution.joint_torques if solution is not None else None
    if J is None or tau is None:
        return []
    start, stop = int(problem.offsets[i]), int(problem.offsets[i + 1])
    cols = np.flatnonzero(np.any(np.asarray(J)[start:stop] != 0, axis=0))
    out = []
    for j in cols:
        name = names[j] if names is not None and j < len(names) else f"joint {j + 1}"
        out.append(f"{name}: {tau[j]:.4g} N m")
    return out


def contact_hover(problem, solution, i: int, label: str, joint_names=None) -> str:
    """The hover text of contact i (0-based; shown numbered from 1)."""
    c = problem.grasp.contacts[i]
    lines = [f"<b>contact {label}</b>", f"μ = {c.mu:g}, {c.model} contact"]
    if solution is None or not solution.found:
        status = "not solved" if solution is None else solution.status
        lines.append(f"no forces ({status})")
        return "<br>".join(lines)
    f = np.asarray(solution.forces[i], float)
    names = "n t o m".split()[: len(f)]
    lines.append("force (contact frame): " + ", ".join(
        f"λ_{k} = {v:.4g}" for k, v in zip(names, f)) + " N" + (" (λ_m in N m)" if len(f) == 4
                                                                  else ""))  # fmt: skip
    fo = np.asarray(solution.object_forces[i], float)
    lines.append(f"force on object (palm frame): [{fo[0]:.4g}, {fo[1]:.4g}, {fo[2]:.4g}] N")
    m = slip_margin(f, c.mu, c.torsion)
    share = f" ({100 * m / f[0]:.0f} % of λ_n)" if f[0] > 0 else ""
    lines.append(f"margin to slipping: {m:.4g} N{share}")
    lines += _joint_lines(problem, solution, i, joint_names)
    return "<br>".join(lines)


def _cylinder_mesh(obj):
    th = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    k = len(th)
    ring = np.c_[obj.radius * np.cos(th), obj.radius * np.sin(th)]
    pts = np.vstack([np.c_[ring, np.full(k, z)] for z in (-obj.length / 2, obj.length / 2)])
    pts = np.vstack([pts, [[0, 0, -obj.length / 2], [0, 0, obj.length / 2]]])
    pts = (pts @ obj.rotation.T + obj.position) * MM
    tri = []
    for a in range(k):
        b = (a + 1) % k
        tri += [(a, b, k + a), (b, k + b, k + a), (2 * k, b, a), (2 * k + 1, k + a, k + b)]
    i, j, kk = np.array(tri).T
    return pts, i, j, kk


def _box_mesh(obj):
    c = obj.corners() * MM  # corner index = 4 i + 2 j + k over the three axes
    quads = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    tri = [t for a, b, cc, d in quads for t in ((a, b, cc), (a, cc, d))]
    i, j, k = np.array(tri).T
    return c, i, j, k


def _object_trace(go, obj):
    if isinstance(obj, Cylinder):
        pts, i, j, k = _cylinder_mesh(obj)
    elif isinstance(obj, Box):
        pts, i, j, k = _box_mesh(obj)
    else:
        return None
    return go.Mesh3d(
        x=pts[:, 0], y=pts[:, 1], z=pts[:, 2], i=i, j=j, k=k, color=OBJECT_COLOUR,
        opacity=0.45, name="object", hoverinfo="name", showlegend=True, flatshading=True,
    )  # fmt: skip


def _segments_xyz(pairs):
    """[(p, q), ...] -> x, y, z lists with None between the segments (one line trace)."""
    xs, ys, zs = [], [], []
    for p, q in pairs:
        for arr, v in ((xs, 0), (ys, 1), (zs, 2)):
            arr += [p[v] * MM, q[v] * MM, None]
    return xs, ys, zs


def _hand_traces(go, hand, q):
    traces = []
    palm = hand.palm
    outline = np.c_[palm.outline, np.full(len(palm.outline), palm.surface_z)] * MM
    n = len(outline)
    traces.append(go.Mesh3d(
        x=outline[:, 0], y=outline[:, 1], z=outline[:, 2],
        i=[0] * (n - 2), j=list(range(1, n - 1)), k=list(range(2, n)),
        color=PALM_FACE_COLOUR, opacity=0.5, name="palm", legendgroup="hand", hoverinfo="name",
        showlegend=True,
    ))  # fmt: skip
    frames = hand.frames(q)
    for digit, fr in frames.items():
        if digit == "wrist":
            continue
        pairs = []
        if digit in ("index", "middle"):
            pairs.append((hand.cmc[digit], hand.mcp[digit]))
        for (d, _name), seg in hand.segments.items():
            if d == digit:
                t = fr[seg.link]
                pairs.append((t[:3, :3] @ seg.start + t[:3, 3], t[:3, 3]))
        x, y, z = _segments_xyz(pairs)
        traces.append(go.Scatter3d(
            x=x, y=y, z=z, mode="lines", line=dict(color=DIGIT_COLOURS[digit], width=14),
            opacity=0.6, name=digit, legendgroup="hand", hoverinfo="name",
        ))  # fmt: skip
    return traces


def _cones_mesh(specs) -> tuple[np.ndarray, np.ndarray]:
    """Vertices [mm] (v, 3) and triangles (t, 3) of cones (apex p, axis n, mu, slant [m])."""
    verts, tri = [], []
    for p, n, mu, slant in specs:
        rim, apex = cone_outline(p, n, mu, slant)
        base = len(verts)
        verts += [apex, *rim]
        tri += [(base, base + 1 + a, base + 1 + (a + 1) % len(rim)) for a in range(len(rim))]
    return np.array(verts) * MM, np.array(tri)


def _contact_traces(go, problem, solution, labels, colours, frame_length, force_length,
                    joint_names):  # fmt: skip
    """Contacts (one trace: the browser test counts its points), frames, forces, cones."""
    contacts = problem.grasp.contacts
    P = np.array([c.position for c in contacts])
    hover = [contact_hover(problem, solution, i, labels[i], joint_names)
             for i in range(len(contacts))]  # fmt: skip
    # plain lists (not typed arrays): the page's data then shows one point per contact
    traces = {"contacts": [go.Scatter3d(
        x=(P[:, 0] * MM).tolist(), y=(P[:, 1] * MM).tolist(), z=(P[:, 2] * MM).tolist(),
        mode="markers+text",
        marker=dict(size=6, color=colours, line=dict(color=INK, width=1)),
        text=[str(i + 1) for i in range(len(contacts))], textposition="top center",
        hovertext=hover, hoverinfo="text", name="contacts", legendgroup="contacts",
    )], "frames": [], "forces": [], "cones": []}  # fmt: skip
    for k, (axis, col) in enumerate(zip("nto", FRAME_COLOURS)):
        pairs = [(c.position, c.position + frame_length * c.frame[:, k]) for c in contacts]
        x, y, z = _segments_xyz(pairs)
        traces["frames"].append(go.Scatter3d(
            x=x, y=y, z=z, mode="lines", line=dict(color=col, width=4), name=f"frame {axis}",
            legendgroup="frames", hoverinfo="name",
        ))  # fmt: skip
    if solution is None or not solution.found:
        return traces
    f = np.asarray(solution.object_forces, float)
    per_newton, _ = arrow_scale(f, force_length)
    tails = P - per_newton * f
    x, y, z = _segments_xyz(list(zip(tails, P)))
    traces["forces"].append(go.Scatter3d(
        x=x, y=y, z=z, mode="lines", line=dict(color=INK, width=6),
        name=f"forces on object (largest {force_length * MM:g} mm = "
             f"{np.max(np.linalg.norm(f, axis=1)):.3g} N)",
        legendgroup="forces", hoverinfo="skip",
    ))  # fmt: skip
    heads = [(p, fi) for p, fi in zip(P, f) if np.linalg.norm(fi) > 0]
    if heads:  # arrow heads: small solid cones whose apex is the contact
        V, T = _cones_mesh([(p, fi, 0.36, 0.2 * force_length) for p, fi in heads])
        traces["forces"].append(go.Mesh3d(
            x=V[:, 0], y=V[:, 1], z=V[:, 2], i=T[:, 0], j=T[:, 1], k=T[:, 2], color=INK,
            name="arrow heads", legendgroup="forces", showlegend=False, hoverinfo="skip",
        ))  # fmt: skip
    V, T = _cones_mesh([(c.position, c.normal, c.mu, 0.4 * force_length) for c in contacts])
    traces["cones"].append(go.Mesh3d(
        x=V[:, 0], y=V[:, 1], z=V[:, 2], i=T[:, 0], j=T[:, 1], k=T[:, 2], color=CONE_COLOUR,
        opacity=0.22, name="friction cones", legendgroup="cones", hoverinfo="name",
        showlegend=True,
    ))  # fmt: skip
    return traces


def _layout(fig, title, solution, groups):
    """Title (says INFEASIBLE when no forces were found), mm axes, toggle buttons."""
    if solution is not None and not solution.found:
        reason = solution.info.get("reason") or "no forces hold this load"
        title = f"{title}: <b>{solution.status.upper()}</b> ({reason})"[:200]
    buttons = []
    for group, idx in groups.items():
        if not idx:
            continue
        for state in ("hide", "show"):
            vis = [True if state == "show" else "legendonly"] * len(idx)
            buttons.append(dict(label=f"{state} {group}", method="restyle",
                                args=[{"visible": vis}, idx]))  # fmt: skip
    fig.update_layout(
        title=dict(text=title, x=0.5),
        scene=dict(
            xaxis_title="x (distal) [mm]", yaxis_title="y (ulnar) [mm]",
            zaxis_title="z (volar) [mm]", aspectmode="data",
        ),
        legend=dict(x=0.0, y=1.0, bgcolor="rgba(255,255,255,0.8)"),
        margin=dict(l=0, r=0, t=50, b=0),
        updatemenus=[dict(type="buttons", direction="right", x=1.0, xanchor="right", y=1.0,
                          buttons=buttons, showactive=False)] if buttons else [],
        paper_bgcolor="white",
    )  # fmt: skip


def _assemble(go, base_traces, ctraces, title, solution):
    fig = go.Figure()
    for t in base_traces:
        fig.add_trace(t)
    groups = {}
    for group in ("contacts", "frames", "forces", "cones"):
        start = len(fig.data)
        for t in ctraces[group]:
            fig.add_trace(t)
        groups[group] = list(range(start, len(fig.data)))
    _layout(fig, title, solution, {"cones": groups["cones"], "frames": groups["frames"]})
    return fig


def scenario_figure(scenario, solution=None, title: str | None = None,
                    frame_length: float = 0.007, force_length: float = 0.03):  # fmt: skip
    """A plotly Figure of a paper scenario (hand, object, contacts, forces, cones)."""
    go = _plotly()
    if solution is not None and len(solution.object_forces) != len(scenario.contacts):
        raise InputError("solution does not belong to this scenario (contact counts differ)")
    links = scenario.contact_links or [("palm", "palm")] * len(scenario.contacts)
    labels = [f"{i + 1}: {d}" + ("" if d == s else f" {s} phalanx")
              for i, (d, s) in enumerate(links)]  # fmt: skip
    colours = [DIGIT_COLOURS.get(d, INK) for d, _ in links]
    base = [t for t in [_object_trace(go, scenario.object)] if t is not None]
    base += _hand_traces(go, scenario.hand, scenario.q)
    ct = _contact_traces(go, scenario.problem, solution, labels, colours, frame_length,
                         force_length, getattr(scenario.hand, "joint_names", None))  # fmt: skip
    return _assemble(go, base, ct, title or f"{scenario.name} grasp, {scenario.model} contacts",
                     solution)  # fmt: skip


def problem_figure(problem, solution=None, title: str | None = None,
                   force_length: float | None = None):  # fmt: skip
    """A plotly Figure of a grasp without a hand (a grasp file): contacts, frames, forces."""
    go = _plotly()
    grasp = getattr(problem, "grasp", None)
    if grasp is None:
        raise InputError("drawing needs contact positions: a problem built from a Grasp")
    if solution is not None and len(solution.object_forces) != grasp.n_contacts:
        raise InputError("solution does not belong to this problem (contact counts differ)")
    P = np.array([c.position for c in grasp.contacts])
    span = max(float(np.ptp(P, axis=0).max()), 0.02)
    fl = force_length if force_length is not None else span
    labels = [str(i + 1) for i in range(grasp.n_contacts)]
    ct = _contact_traces(go, problem, solution, labels, [NEUTRAL_COLOUR] * grasp.n_contacts,
                         0.25 * span, fl, None)  # fmt: skip
    c = np.asarray(grasp.center, float) * MM
    base = [go.Scatter3d(x=[c[0]], y=[c[1]], z=[c[2]], mode="markers", name="reference point",
                         marker=dict(symbol="x", size=5, color=INK))]  # fmt: skip
    return _assemble(go, base, ct, title or f"grasp with {grasp.n_contacts} contacts", solution)


def write_html(fig, path) -> str:
    """Write ``fig`` as one self-contained page (plotly.js embedded), atomically."""
    html = fig.to_html(include_plotlyjs=True, full_html=True, config={"displaylogo": False})
    write_text(path, html)
    return str(path)
