"""Collision figures: the arm's capsule model, needles, the patient, clearance charts.

:func:`collision_scene_figure` draws the arm as :func:`labkit.collision.clearance` sees it (its
capsules) among needles (:func:`add_needles`: axis, exact capsule and the 2020 chain of spheres)
and the patient (:func:`add_patient`), with the closest pair (:func:`add_closest_pair`).
:func:`link_clearance_figure` and :func:`trajectory_clearance_figure` chart clearances per link
and per time step; :func:`segment_sphere_section_figure` compares the 2020 report's measure with
the true clearance. The ``*_data`` functions return what a widget update replaces.
"""

from __future__ import annotations

import numpy as np
import plotly.graph_objects as go

from .. import collision
from .._checks import as_float_array, check_joints, check_points
from ..collision import Needle, link_capsules, report_segment_sphere, segment_sphere_distance
from ..robots import UR5E, RobotModel, get_model
from ._robot import _add_base, add_robot
from ._scene import (
    _LIGHT_POSITION,
    _LIGHTING,
    COLORS,
    _check_fig,
    _merge,
    _meta,
    add_box,
    add_frame,
    add_plane,
    capsule_mesh,
    scene_figure,
    xyz_columns,
)

#: One colour per capsule of :data:`labkit.collision.LINK_NAMES` (base ... tool).
CAPSULE_COLORS = (
    "#8c8c8c",
    "#1f77b4",
    "#17becf",
    "#1f77b4",
    "#2ca02c",
    "#bcbd22",
    "#ff7f0e",
    "#9467bd",
    "#444444",
)
#: Colour of the capsule, needle or bar that is closest to collision (or colliding).
HIGHLIGHT_COLOR = "#d62728"
_CAPSULE_SIDES, _CAPSULE_LAT = 12, 3  # facets of a drawn capsule: round enough, light enough


def _highlight_set(highlight, n: int, name: str = "highlight") -> set:
    if highlight is None:
        return set()
    items = [highlight] if isinstance(highlight, int | np.integer) else list(highlight)
    out = set()
    for h in items:
        if isinstance(h, bool) or not isinstance(h, int | np.integer):
            raise TypeError(f"{name}: expected integer indices, got {type(h).__name__}")
        if h >= n or h < -1:
            raise ValueError(f"{name}: expected indices in [0, {n}) (or -1 for none), got {h}")
        if h >= 0:
            out.add(int(h))
    return out


def capsule_trace_data(
    q,
    model: RobotModel | str = UR5E,
    *,
    tcp=None,
    tool_radius=None,
    highlight=None,
    key: str = "capsules",
) -> dict:
    """Coordinates and face colours of the arm's capsule model at one configuration.

    The plain function behind :func:`add_link_capsules` and the collision apps' updates.

    Parameters
    ----------
    q : array_like, shape (6,)
        Joint angles [rad].
    model : RobotModel or str, optional
    tcp : array_like, shape (6,) or (4, 4), optional
        Flange-to-TCP offset; adds the tool capsule (:func:`labkit.collision.link_capsules`).
    tool_radius : float, optional
        Tool capsule radius [m].
    highlight : int or sequence of int, optional
        Capsule indices drawn in :data:`HIGHLIGHT_COLOR` (-1: none).
    key : str, optional
        Tag prefix; the trace is ``"<key>/mesh"``.

    Returns
    -------
    data : dict
        ``{"<key>/mesh": {"x", "y", "z", "facecolor"}}``.

    Examples
    --------
    >>> d = capsule_trace_data(np.zeros(6), highlight=2)
    >>> len(d["capsules/mesh"]["x"]), len(d["capsules/mesh"]["facecolor"])
    (592, 1152)
    >>> d["capsules/mesh"]["facecolor"][2 * 144]
    '#d62728'
    """
    m = get_model(model)
    qa = check_joints(q, "q")
    if qa.shape != (6,):
        raise ValueError(f"q: expected shape (6,) (one configuration), got {qa.shape}")
    caps = link_capsules(qa, m, tcp=tcp, tool_radius=tool_radius)
    n_links = len(caps.names)
    hi = _highlight_set(highlight, n_links)
    v, f = capsule_mesh(caps.p1, caps.p2, caps.radius, n=_CAPSULE_SIDES, n_lat=_CAPSULE_LAT)
    verts, _ = _merge(v, f)
    colors = [HIGHLIGHT_COLOR if i in hi else CAPSULE_COLORS[i] for i in range(n_links)]
    face = np.repeat(np.array(colors, dtype=object), f.shape[0]).tolist()
    return {f"{key}/mesh": {**xyz_columns(verts), "facecolor": face}}


def add_link_capsules(
    fig,
    q,
    model: RobotModel | str = UR5E,
    *,
    tcp=None,
    tool_radius=None,
    highlight=None,
    key: str = "capsules",
    name: str = "capsule model",
    opacity: float = 0.35,
):
    """Draw the capsules that :func:`labkit.collision.clearance` checks, over the arm at ``q``.

    One translucent mesh, one colour per capsule (:data:`CAPSULE_COLORS`); hovering names the
    capsule and its radius.

    Parameters
    ----------
    fig : go.Figure
    q : array_like, shape (6,)
        Joint angles [rad].
    model, tcp, tool_radius, highlight, key
        As in :func:`capsule_trace_data`.
    name : str, optional
        Legend label.
    opacity : float, optional

    Returns
    -------
    fig : the same figure

    Examples
    --------
    >>> from labkit.plots import robot_figure, trace_tag
    >>> fig = add_link_capsules(robot_figure(np.zeros(6)), np.zeros(6), tcp=[0, 0, 0.1, 0, 0, 0])
    >>> trace_tag(fig.data[-1]), fig.data[-1].hovertext[-1]
    ('capsules/mesh', 'tool, r = 45.0 mm')
    """
    _check_fig(fig)
    m = get_model(model)
    data = capsule_trace_data(q, m, tcp=tcp, tool_radius=tool_radius, highlight=highlight, key=key)[
        f"{key}/mesh"
    ]
    caps = link_capsules(check_joints(q, "q"), m, tcp=tcp, tool_radius=tool_radius)
    v, f = capsule_mesh(caps.p1, caps.p2, caps.radius, n=_CAPSULE_SIDES, n_lat=_CAPSULE_LAT)
    _, faces = _merge(v, f)
    labels = [f"{nm}, r = {1000 * r:.1f} mm" for nm, r in zip(caps.names, caps.radius, strict=True)]
    hover = np.repeat(np.array(labels, dtype=object), v.shape[-2]).tolist()
    fig.add_trace(
        go.Mesh3d(
            x=data["x"],
            y=data["y"],
            z=data["z"],
            i=faces[:, 0].astype(np.int32),
            j=faces[:, 1].astype(np.int32),
            k=faces[:, 2].astype(np.int32),
            facecolor=data["facecolor"],
            opacity=float(opacity),
            name=name,
            meta=_meta(f"{key}/mesh"),
            hovertext=hover,
            hoverinfo="text",
            showlegend=True,
            flatshading=False,
            lighting=_LIGHTING,
            lightposition=_LIGHT_POSITION,
        )
    )
    return fig


def _check_needles(needles) -> list:
    items = [needles] if isinstance(needles, Needle) else list(needles)
    for k, n in enumerate(items):
        if not isinstance(n, Needle):
            raise TypeError(
                f"needles[{k}]: expected a labkit.collision.Needle, got {type(n).__name__}"
            )
        if n.batch_shape != ():
            raise ValueError(
                f"needles[{k}]: expected a single needle, got a batch of shape {n.batch_shape}"
            )
    return items


def _merged_mesh(p0, p1, radius, n_items: int) -> dict:
    if n_items == 0:
        return {"x": [], "y": [], "z": [], "i": [], "j": [], "k": []}
    v, f = capsule_mesh(p0, p1, np.maximum(radius, 1e-5), n=10, n_lat=3)
    verts, faces = _merge(v, f)
    return {
        **xyz_columns(verts),
        "i": faces[:, 0].astype(np.int32),
        "j": faces[:, 1].astype(np.int32),
        "k": faces[:, 2].astype(np.int32),
    }


def needle_trace_data(needles, *, highlight=None, key: str = "needles") -> dict:
    """Trace data of needles: each axis, the exact capsules, the report's chains of spheres.

    Parameters
    ----------
    needles : sequence of labkit.collision.Needle
    highlight : int or sequence of int, optional
        Needles whose axis is drawn in :data:`HIGHLIGHT_COLOR`.
    key : str, optional
        Tag prefix: ``"<key>/axis<j>"`` per needle, ``"<key>/capsules"``, ``"<key>/spheres"``.

    Returns
    -------
    data : dict
        ``{tag: {...}}``; the meshes carry their faces (``i, j, k``), which change with the
        number of spheres.

    Examples
    --------
    >>> from labkit.collision import Needle
    >>> d = needle_trace_data([Needle([0, 0, 0.1], [0, 0, 0], 0.002, n_spheres=7)], highlight=0)
    >>> sorted(d), d["needles/axis0"]["line"]["color"]
    (['needles/axis0', 'needles/capsules', 'needles/spheres'], '#d62728')
    >>> len(d["needles/spheres"]["x"]) // 7                     # vertices per sphere
    62
    """
    items = _check_needles(needles)
    hi = _highlight_set(highlight, len(items))
    out = {}
    for j, n in enumerate(items):
        color = HIGHLIGHT_COLOR if j in hi else COLORS["obstacle"]
        out[f"{key}/axis{j}"] = {**xyz_columns(np.stack([n.p1, n.p2])), "line": {"color": color}}
    if items:
        p1 = np.stack([n.p1 for n in items])
        p2 = np.stack([n.p2 for n in items])
        r = np.array([float(n.radius) for n in items])
        c = np.concatenate([n.sphere_centers for n in items])
        rs = np.concatenate([np.full(n.n_spheres, float(n.radius)) for n in items])
    else:
        p1 = p2 = c = np.zeros((0, 3))
        r = rs = np.zeros(0)
    out[f"{key}/capsules"] = _merged_mesh(p1, p2, r, len(items))
    out[f"{key}/spheres"] = _merged_mesh(c, c, rs, len(c))
    return out


def add_needles(
    fig, needles, *, highlight=None, key: str = "needles", spheres: bool = True, names=None
):
    """Draw needles: the axis of each (a thick line), the exact capsules, the report's spheres.

    Parameters
    ----------
    fig : go.Figure
    needles : sequence of labkit.collision.Needle
    highlight : int or sequence of int, optional
        Needles drawn in :data:`HIGHLIGHT_COLOR`.
    key : str, optional
        Tag prefix (see :func:`needle_trace_data`).
    spheres : bool, optional
        Show the chains of spheres (they are always added, hidden when False).
    names : sequence of str, optional
        Legend labels of the axes (default "needle 1", "needle 2", ...).

    Returns
    -------
    fig : the same figure

    Examples
    --------
    >>> from labkit.collision import Needle
    >>> from labkit.plots import trace_tag
    >>> fig = add_needles(scene_figure(), [Needle([0, 0, 0.1], [0, 0, 0], 0.002)])
    >>> [trace_tag(t) for t in fig.data]
    ['needles/axis0', 'needles/capsules', 'needles/spheres']
    """
    _check_fig(fig)
    items = _check_needles(needles)
    if names is not None and len(names) != len(items):
        raise ValueError(f"names: expected {len(items)} labels, got {len(names)}")
    data = needle_trace_data(items, highlight=highlight, key=key)
    for j in range(len(items)):
        d = data[f"{key}/axis{j}"]
        label = f"needle {j + 1}" if names is None else str(names[j])
        fig.add_trace(
            go.Scatter3d(
                x=d["x"],
                y=d["y"],
                z=d["z"],
                mode="lines",
                name=label,
                meta=_meta(f"{key}/axis{j}"),
                hoverinfo="name",
                line=dict(color=d["line"]["color"], width=7),
            )
        )
    for part, label, color, opacity in (
        ("capsules", "needles (exact capsules)", COLORS["obstacle"], 0.35),
        ("spheres", "needles (the report's spheres)", "#e7ba52", 0.8),
    ):
        d = data[f"{key}/{part}"]
        fig.add_trace(
            go.Mesh3d(
                **d,
                name=label,
                color=color,
                opacity=opacity,
                meta=_meta(f"{key}/{part}"),
                hoverinfo="name",
                showlegend=True,
                lighting=_LIGHTING,
                lightposition=_LIGHT_POSITION,
                visible=True if part == "capsules" or spheres else "legendonly",
            )
        )
    return fig


def closest_pair_data(points, *, key: str = "closest") -> dict:
    """Trace data of a closest pair (two points, or nothing when they are not finite).

    Parameters
    ----------
    points : array_like, shape (2, 3)
        The witness points [m] (e.g. ``Clearance.closest_points``).
    key : str, optional
        Tag prefix; the trace is ``"<key>/pair"``.

    Examples
    --------
    >>> closest_pair_data([[0, 0, 0], [0, 0, 0.1]])["closest/pair"]["z"].tolist()
    [0.0, 0.10000000149011612]
    >>> closest_pair_data(np.full((2, 3), np.nan))["closest/pair"]["x"].shape
    (0,)
    """
    p = as_float_array(points, "points")
    if p.shape != (2, 3):
        raise ValueError(f"points: expected shape (2, 3), got {p.shape}")
    return {f"{key}/pair": xyz_columns(p if np.isfinite(p).all() else np.zeros((0, 3)))}


def add_closest_pair(
    fig, points, *, key: str = "closest", name: str = "closest pair", color: str = HIGHLIGHT_COLOR
):
    """The segment between the closest points of two bodies, with a marker at each end.

    Returns
    -------
    fig : the same figure

    Examples
    --------
    >>> from labkit.plots import trace_tag
    >>> fig = add_closest_pair(go.Figure(), [[0, 0, 0], [0, 0, 0.1]])
    >>> trace_tag(fig.data[0]), fig.data[0].mode
    ('closest/pair', 'lines+markers')
    """
    _check_fig(fig)
    d = closest_pair_data(points, key=key)[f"{key}/pair"]
    fig.add_trace(
        go.Scatter3d(
            **d,
            mode="lines+markers",
            name=name,
            meta=_meta(f"{key}/pair"),
            hoverinfo="name",
            line=dict(color=color, width=8),
            marker=dict(size=4, color=color),
        )
    )
    return fig


def add_patient(
    fig, patient, *, name: str = "patient", tag: str = "scene/patient", plane_size=(0.55, 1.5)
):
    """Draw a patient obstacle: a :class:`~labkit.collision.Box`, ``Rectangle`` or ``Plane``.

    Parameters
    ----------
    fig : go.Figure
    patient : labkit.collision.Box, Rectangle or Plane
        A single obstacle.
    name, tag : str, optional
    plane_size : (float, float), optional
        Side lengths [m] drawn for an unbounded plane.

    Returns
    -------
    fig : the same figure

    Examples
    --------
    >>> from labkit.plots import trace_tag
    >>> from labkit.scenarios import TABLE
    >>> trace_tag(add_patient(go.Figure(), TABLE).data[0])
    'scene/patient'
    """
    _check_fig(fig)
    if isinstance(patient, collision.Box):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = patient.rotation, patient.center
        return add_box(
            fig,
            -patient.half_extents,
            patient.half_extents,
            T=T,
            name=name,
            color=COLORS["plane"],
            opacity=0.35,
            tag=tag,
        )
    if isinstance(patient, collision.Rectangle):
        hu, hv = patient.half_u, patient.half_v
        return add_plane(
            fig,
            patient.center,
            np.cross(hu, hv),
            x_axis=hu,
            name=name,
            tag=tag,
            size=(2 * float(np.linalg.norm(hu)), 2 * float(np.linalg.norm(hv))),
        )
    if isinstance(patient, collision.Plane):
        return add_plane(fig, patient.point, patient.normal, size=plane_size, name=name, tag=tag)
    raise TypeError(
        f"patient: expected a labkit.collision Box, Rectangle or Plane, got "
        f"{type(patient).__name__}"
    )


def _mm_values(values, name: str, n: int) -> np.ndarray:
    v = as_float_array(values, name).reshape(-1)
    if v.shape != (n,):
        raise ValueError(f"{name}: expected {n} values, got {v.shape[0]}")
    return 1000.0 * v


def link_clearance_data(report, true, patient=None, *, key: str = "links") -> dict:
    """Bar heights [mm] and colours of :func:`link_clearance_figure` (the plain update data).

    Parameters
    ----------
    report : array_like, shape (n_links,)
        The report's measure per link [m] (smallest over the needles).
    true : array_like, shape (n_links,)
        True clearance per link [m] (capsule to needle capsules).
    patient : array_like, shape (n_links,), optional
        Signed clearance to the patient [m].
    key : str, optional
        Tag prefix: ``"<key>/report"``, ``"<key>/true"``, ``"<key>/patient"``.

    Returns
    -------
    data : dict
        Colliding links (clearance < 0) get :data:`HIGHLIGHT_COLOR` bars.

    Examples
    --------
    >>> d = link_clearance_data([0.05, 0.2], [-0.01, 0.1])
    >>> d["links/true"]["y"].tolist(), d["links/true"]["marker"]["color"][0]
    ([-10.0, 100.0], '#d62728')
    """
    r = as_float_array(report, "report").reshape(-1)
    n = r.size
    t = _mm_values(true, "true", n)
    out = {
        f"{key}/report": {"y": 1000.0 * r},
        f"{key}/true": {
            "y": t,
            "marker": {"color": [HIGHLIGHT_COLOR if v < 0 else "#1f77b4" for v in t]},
        },
    }
    if patient is not None:
        p = _mm_values(patient, "patient", n)
        out[f"{key}/patient"] = {
            "y": p,
            "marker": {"color": [HIGHLIGHT_COLOR if v < 0 else COLORS["plane"] for v in p]},
        }
    return out


def link_clearance_figure(
    names,
    report,
    true,
    patient=None,
    *,
    key: str = "links",
    title=None,
    height: int = 300,
    width=None,
) -> go.Figure:
    """Per link: the report's measure beside the true clearance (and the patient's), in mm.

    Parameters
    ----------
    names : sequence of str
        Link names (x axis).
    report, true, patient
        As in :func:`link_clearance_data` [m].
    key : str, optional
    title : str, optional
    height, width : int, optional
        [px].

    Returns
    -------
    fig : go.Figure
        Bar traces tagged ``"<key>/report"``, ``"<key>/true"`` (and ``"<key>/patient"``).

    Examples
    --------
    >>> from labkit.plots import trace_tag
    >>> fig = link_clearance_figure(["a", "b"], [0.05, 0.2], [-0.01, 0.1])
    >>> [trace_tag(t) for t in fig.data], fig.layout.barmode
    (['links/report', 'links/true'], 'group')
    """
    labels = [str(nm) for nm in names]
    data = link_clearance_data(report, true, patient, key=key)
    if len(labels) != len(data[f"{key}/true"]["y"]):
        raise ValueError(
            f"names: expected {len(data[f'{key}/true']['y'])} labels, got {len(labels)}"
        )
    fig = go.Figure()
    series = [
        ("report", "the report's measure (centre line vs spheres)", "#b0b0b0"),
        ("true", "true clearance (capsule vs needle)", None),
        ("patient", "to the patient (signed)", None),
    ]
    for part, label, color in series:
        d = data.get(f"{key}/{part}")
        if d is None:
            continue
        marker = d.get("marker", {"color": color})
        fig.add_trace(
            go.Bar(
                x=labels,
                y=d["y"],
                name=label,
                meta=_meta(f"{key}/{part}"),
                marker=marker,
                hovertemplate="%{x}: %{y:.1f} mm<extra>" + label + "</extra>",
            )
        )
    fig.update_layout(
        template="plotly_white",
        barmode="group",
        height=int(height),
        title=title,
        width=None if width is None else int(width),
        uirevision="labkit",
        margin=dict(l=60, r=10, t=40 if title else 10, b=40),
        yaxis=dict(title="clearance [mm]", zeroline=True, zerolinewidth=2, zerolinecolor="#444"),
        legend=dict(orientation="h", x=0, y=1.02, yanchor="bottom"),
    )
    return fig


def trajectory_clearance_figure(
    steps,
    clearance,
    names,
    *,
    self_clearance=None,
    report=None,
    first_collision=None,
    key: str = "profile",
    title=None,
    height: int = 300,
    width=None,
) -> go.Figure:
    """Clearance per time step of a move: one line per obstacle, self-collision, the report's.

    Parameters
    ----------
    steps : array_like, shape (n,)
        Time step numbers (x axis).
    clearance : array_like, shape (n, n_obstacles)
        Smallest clearance of the arm to each obstacle per step [m].
    names : sequence of str
        Obstacle labels.
    self_clearance : array_like, shape (n,), optional
        Smallest clearance between non-adjacent capsules [m].
    report : array_like, shape (n,), optional
        The report's measure per step [m] (smallest over links and needles).
    first_collision : int, optional
        Step of the first collision, marked with a vertical line.
    key : str, optional
        Tag prefix: ``"<key>/<k>"`` per obstacle, ``"<key>/self"``, ``"<key>/report"`` and
        ``"<key>/now"`` (a vertical cursor at the shown step, empty until updated).
    title : str, optional
    height, width : int, optional

    Returns
    -------
    fig : go.Figure

    Examples
    --------
    >>> from labkit.plots import trace_tag
    >>> fig = trajectory_clearance_figure([0, 1, 2], [[0.1], [0.05], [-0.01]], ["needle"],
    ...                                   first_collision=2)
    >>> [trace_tag(t) for t in fig.data], fig.data[0].y.tolist()
    (['profile/0', 'profile/now'], [100.0, 50.0, -10.0])
    """
    x = as_float_array(steps, "steps").reshape(-1)
    c = as_float_array(clearance, "clearance")
    labels = [str(nm) for nm in names]
    if c.ndim != 2 or c.shape != (x.size, len(labels)):
        raise ValueError(f"clearance: expected shape ({x.size}, {len(labels)}), got {c.shape}")
    fig = go.Figure()
    palette = ("#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f")
    for k, label in enumerate(labels):
        color = COLORS["plane"] if "patient" in label else palette[k % len(palette)]
        fig.add_trace(
            go.Scatter(
                x=x,
                y=1000.0 * c[:, k],
                mode="lines+markers",
                name=label,
                meta=_meta(f"{key}/{k}"),
                line=dict(color=color),
                marker=dict(size=5),
            )
        )
    if self_clearance is not None:
        fig.add_trace(
            go.Scatter(
                x=x,
                y=_mm_values(self_clearance, "self_clearance", x.size),
                mode="lines",
                name="arm to itself",
                meta=_meta(f"{key}/self"),
                line=dict(color="#7f7f7f", dash="dot"),
            )
        )
    if report is not None:
        fig.add_trace(
            go.Scatter(
                x=x,
                y=_mm_values(report, "report", x.size),
                mode="lines",
                name="the report's measure",
                meta=_meta(f"{key}/report"),
                line=dict(color="#b0b0b0", dash="dash", width=3),
            )
        )
    fig.add_trace(
        go.Scatter(
            x=[],
            y=[],
            mode="lines",
            name="shown step",
            meta=_meta(f"{key}/now"),
            line=dict(color="black", width=1),
            showlegend=False,
            hoverinfo="skip",
        )
    )
    fig.update_layout(
        template="plotly_white",
        height=int(height),
        title=title,
        width=None if width is None else int(width),
        uirevision="labkit",
        margin=dict(l=60, r=10, t=40 if title else 10, b=40),
        xaxis=dict(title="time step", dtick=1 if x.size <= 25 else None),
        yaxis=dict(title="clearance [mm]", zeroline=True, zerolinewidth=2, zerolinecolor="#444"),
        legend=dict(orientation="h", x=0, y=1.02, yanchor="bottom"),
    )
    if first_collision is not None:
        k = int(first_collision)
        fig.add_vline(x=k, line=dict(color=HIGHLIGHT_COLOR, width=2, dash="dash"))
        fig.add_annotation(
            x=k,
            y=0.98,
            yref="paper",
            text=f" first collision: step {k}",
            showarrow=False,
            xanchor="left",
            yanchor="top",
            bgcolor="rgba(255,255,255,0.8)",
            font=dict(color=HIGHLIGHT_COLOR),
        )
    return fig


def segment_sphere_section_figure(
    p1,
    p2,
    center,
    radius,
    *,
    miss: str = "endpoint",
    scale: float = 1000.0,
    unit: str = "mm",
    title=None,
    height: int = 320,
) -> go.Figure:
    """A segment and a sphere drawn in their common plane: the report's measure beside the truth.

    The plane contains the segment and the sphere's centre, so the sphere's section is a great
    circle and both the true clearance (red, :func:`labkit.collision.segment_sphere_distance`)
    and the report's measure (grey dashed, :func:`labkit.collision.report_segment_sphere`) are
    drawn at their true lengths. Coordinates: the centre at the origin, the first axis along the
    segment.

    Parameters
    ----------
    p1, p2 : array_like, shape (3,)
        Segment [m].
    center : array_like, shape (3,)
        Sphere centre [m].
    radius : float
        Sphere radius [m].
    miss : {"endpoint", "flag"}, optional
        The report's convention when the line misses.
    scale : float, optional
        Drawing units per metre (1000: mm).
    unit : str, optional
        Axis unit label.
    title : str, optional
    height : int, optional
        [px].

    Returns
    -------
    fig : go.Figure
        Traces tagged ``section/sphere``, ``section/segment``, ``section/report`` and
        ``section/true``.

    Examples
    --------
    >>> fig = segment_sphere_section_figure([-0.05, 0.0026, 0.004], [0.05, 0.0026, 0.004],
    ...                                     [0, 0, 0.004], 0.0016)
    >>> [t.name for t in fig.data][2:]
    ['the report: 48.47 mm', 'true clearance: 1.00 mm']
    """
    a, b, c = (check_points(x, n) for x, n in ((p1, "p1"), (p2, "p2"), (center, "center")))
    if a.shape != (3,) or b.shape != (3,) or c.shape != (3,):
        raise ValueError(
            f"p1, p2, center: expected shape (3,), got {a.shape}, {b.shape}, {c.shape}"
        )
    r = float(as_float_array(radius, "radius"))
    length = float(np.linalg.norm(b - a))
    if not r > 0 or length <= 0:
        raise ValueError(
            f"radius, p1, p2: expected radius > 0 and p1 != p2, got radius {r}, "
            f"segment length {length}"
        )
    e1 = (b - a) / length
    w = a - c
    e2 = w - (w @ e1) * e1
    if np.linalg.norm(e2) < 1e-12 * max(length, r):
        e2 = np.cross(e1, [1.0, 0.0, 0.0] if abs(e1[0]) < 0.9 else [0.0, 1.0, 0.0])
    e2 /= np.linalg.norm(e2)

    def flat(p):  # points (..., 3) -> section coordinates (..., 2), drawing units
        d = np.asarray(p, dtype=float) - c
        return scale * np.stack([d @ e1, d @ e2], axis=-1)

    rep = float(report_segment_sphere(a, b, c, r, miss=miss))
    cp = segment_sphere_distance(a, b, c, r, return_points=True)
    fig = go.Figure()
    t = np.linspace(0.0, 2.0 * np.pi, 97)
    fig.add_trace(
        go.Scatter(
            x=scale * r * np.cos(t),
            y=scale * r * np.sin(t),
            mode="lines",
            fill="toself",
            name="sphere",
            meta=_meta("section/sphere"),
            line=dict(color="#e7ba52"),
            hoverinfo="name",
        )
    )
    seg = flat(np.stack([a, b]))
    fig.add_trace(
        go.Scatter(
            x=seg[:, 0],
            y=seg[:, 1],
            mode="lines+markers",
            name="segment",
            meta=_meta("section/segment"),
            line=dict(color="#1f77b4", width=3),
            text=["p1", "p2"],
            hoverinfo="text",
        )
    )
    bq, cq = 2.0 * length * (e1 @ w), w @ w - r * r  # a u^2 + bq u + cq = 0 with a = length^2
    disc = bq * bq - 4.0 * length**2 * cq
    if rep > 0 and disc >= 0:  # only the line meets the sphere: end point to the nearest root
        roots = (-bq + np.array([-1.0, 1.0]) * np.sqrt(disc)) / (2.0 * length**2)
        gaps = np.abs(roots[:, None] - np.array([0.0, 1.0])[None, :])
        i, j = np.unravel_index(np.argmin(gaps), gaps.shape)
        ends = a + np.array([float(j), roots[i]])[:, None] * (b - a)
    elif rep > 0:  # the line misses: from the nearer end point to the sphere's surface
        near = a if np.linalg.norm(a - c) <= np.linalg.norm(b - c) else b
        ends = np.stack([near, near + rep * (c - near) / np.linalg.norm(c - near)])
    else:
        ends = np.zeros((0, 3))
    pts = flat(ends) if len(ends) else np.zeros((0, 2))
    fig.add_trace(
        go.Scatter(
            x=pts[:, 0],
            y=pts[:, 1],
            mode="lines+markers",
            name=f"the report: {scale * rep:.2f} {unit}",
            meta=_meta("section/report"),
            hoverinfo="name",
            line=dict(color="#7f7f7f", dash="dash", width=2),
        )
    )
    tp = flat(np.stack([cp.point_a, cp.point_b]))
    fig.add_trace(
        go.Scatter(
            x=tp[:, 0],
            y=tp[:, 1],
            mode="lines+markers",
            name=f"true clearance: {scale * float(cp.distance):.2f} {unit}",
            meta=_meta("section/true"),
            hoverinfo="name",
            line=dict(color=HIGHLIGHT_COLOR, width=3),
        )
    )
    fig.update_layout(
        template="plotly_white",
        height=int(height),
        title=title,
        margin=dict(l=60, r=10, t=40 if title else 10, b=40),
        uirevision="labkit",
        xaxis=dict(title=f"along the segment [{unit}]", zeroline=False),
        yaxis=dict(title=f"across [{unit}]", scaleanchor="x", scaleratio=1, zeroline=False),
        legend=dict(orientation="h", x=0, y=1.02, yanchor="bottom"),
    )
    return fig


def capsule_label_data(
    q, model: RobotModel | str = UR5E, *, tcp=None, tool_radius=None, key: str = "capsules"
) -> dict:
    """Name and radius of each capsule, placed beside its middle, towards the default camera.

    Examples
    --------
    >>> d = capsule_label_data(np.zeros(6))["capsules/labels"]
    >>> d["text"][2], len(d["x"])
    ('upper_arm 54 mm', 8)
    """
    qa = check_joints(q, "q")
    if qa.shape != (6,):
        raise ValueError(f"q: expected shape (6,) (one configuration), got {qa.shape}")
    caps = link_capsules(qa, model, tcp=tcp, tool_radius=tool_radius)
    toward = np.array([-0.85, -1.3, 0.5]) / np.linalg.norm([-0.85, -1.3, 0.5])  # scene_figure's
    mid = (caps.p1 + caps.p2) / 2 + (caps.radius[:, None] + 0.02) * toward
    text = [f"{n} {1000 * r:.0f} mm" for n, r in zip(caps.names, caps.radius, strict=True)]
    return {f"{key}/labels": {**xyz_columns(mid), "text": text}}


def collision_scene_figure(
    q,
    needles=(),
    patient=None,
    model: RobotModel | str = UR5E,
    *,
    tcp=None,
    tool_radius=None,
    ghosts=(),
    labels: bool = False,
    capsule_opacity: float = 0.8,
    cart=True,
    title=None,
    lo=(-0.95, -0.75, -0.35),
    hi=(0.45, 0.75, 1.0),
    height: int = 520,
) -> go.Figure:
    """The arm as the collision check sees it: its capsules among needles and the patient.

    Parameters
    ----------
    q : array_like, shape (6,)
        Joint angles [rad].
    needles : sequence of labkit.collision.Needle, optional
        Drawn by :func:`add_needles`.
    patient : labkit.collision.Box, Rectangle or Plane, optional
        Drawn by :func:`add_patient`.
    model : RobotModel or str, optional
    tcp : array_like, optional
        Flange-to-TCP offset; adds the tool capsule.
    tool_radius : float, optional
    ghosts : sequence of (key, q), optional
        Robot drawings added as translucent ghosts (e.g. the start and end of a move).
    labels : bool, optional
        Name each capsule and its radius (:func:`capsule_label_data`).
    capsule_opacity : float, optional
    cart : bool or array_like, optional
        As in :func:`robot_figure`.
    title : str, optional
    lo, hi : array_like, shape (3,), optional
        Shown box [m].
    height : int, optional

    Returns
    -------
    fig : go.Figure
        Traces tagged ``scene/cart``, ``scene/pedestal``, ``scene/base_frame``, the ghosts'
        ``<key>/ghost``, ``scene/patient``, ``capsules/mesh``, (``capsules/labels``), the
        needles' (:func:`add_needles`) and ``closest/pair`` (empty until updated).

    Examples
    --------
    >>> from labkit.plots import trace_tag
    >>> from labkit.scenarios import TABLE
    >>> fig = collision_scene_figure(np.zeros(6), patient=TABLE, labels=True)
    >>> [trace_tag(t) for t in fig.data][3:]
    ['scene/patient', 'capsules/mesh', 'capsules/labels', 'closest/pair']
    """
    m = get_model(model)
    fig = scene_figure(lo=lo, hi=hi, title=title, height=height)
    _add_base(fig, m, cart)
    add_frame(fig, np.eye(4), name="base frame", scale=0.2, tag="scene/base_frame")
    for key, qg in ghosts:
        add_robot(fig, qg, m, tcp=tcp, key=str(key), ghost=True, name=f"{key} pose")
    if patient is not None:
        add_patient(fig, patient)
    add_link_capsules(fig, q, m, tcp=tcp, tool_radius=tool_radius, opacity=capsule_opacity)
    if labels:
        d = capsule_label_data(q, m, tcp=tcp, tool_radius=tool_radius)["capsules/labels"]
        where = (
            "bottom left",
            "middle right",
            "middle right",
            "top right",
            "top center",
            "top left",
            "middle left",
            "bottom left",
            "bottom left",
        )  # neighbours apart
        fig.add_trace(
            go.Scatter3d(
                **{k: d[k] for k in "xyz"},
                text=d["text"],
                mode="text",
                name="capsule names",
                meta=_meta("capsules/labels"),
                textposition=list(where[: len(d["text"])]),
                textfont=dict(size=12, color="#222"),
                hoverinfo="text",
            )
        )
    if needles:
        add_needles(fig, needles)
    return add_closest_pair(fig, np.full((2, 3), np.nan))
