"""3-D views of what afford simulates (``afford view``; ``afford.pictures.viewer.show`` in a notebook): a
world's solids, a scan's point cloud with the grids a behaviour reads, an exploration trial's seven
behaviours, and a navigation run under a time slider. Drawn with plotly (the ``afford[viewer]``
extra): one self-contained offline HTML file per view, or inline in a notebook.

Frames: the world's (metres; x forward from the robot's start, y left, z up). What is drawn comes
from the core: objects from their specs, the robot from its collision solids (Robot.parts), points
from a real scan, and every replayed pose from what perform() recorded.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from afford._core import (
    FeatureLayout,
    RobotDescription,
    ScannerConfig,
    Shortcuts,
    World,
    behaviour_named,
    downscale_ranges,
    parse_world_xml,
)

# The views are saved and framed where they are made (afford.pictures.html's, re-exported).
from afford.pictures.html import plotly_objects as plotly_objects
from afford.pictures.html import save_html as save_html
from afford.pictures.html import top_view as top_view
from afford.pictures.meshes import Mesh, merge, object_mesh, placed, pose_of_row, robot_meshes

#: Colours of what is not an object (objects keep their own spec colour).
ROBOT_COLOURS = {"body": "#4d4d4d", "wheel": "#1a1a1a", "scanner": "#1f5fd6"}
HIGHLIGHT = "#ff1a1a"     # points in the grids a behaviour reads
SUCCESS, FAILURE = "#16a34a", "#dc2626"
GROUND = "#e5e5e5"


def _hex(rgb: Sequence[float] | npt.NDArray[np.float64]) -> str:
    return "#" + "".join(f"{int(round(255 * min(1.0, max(0.0, c)))):02x}" for c in rgb)


# --- traces ---------------------------------------------------------------------------------------

def _mesh_trace(v: npt.NDArray[Any], f: npt.NDArray[np.int64], colour: str | Sequence[str], name: str,
                **style: Any) -> Any:
    """One Mesh3d: a colour for all of it, or one per triangle; ``style`` its legend ``group``
    (default the name), ``legend`` (shown or not), ``opacity``, ``hover`` text (one, or one per
    vertex; default the name) and ``scene``."""
    unknown = set(style) - {"group", "legend", "opacity", "hover", "scene"}
    if unknown:
        raise TypeError(f"_mesh_trace: unknown style {', '.join(sorted(unknown))}")
    go = plotly_objects()
    colours = {"color": colour} if isinstance(colour, str) else {"facecolor": list(colour)}
    return go.Mesh3d(x=v[:, 0], y=v[:, 1], z=v[:, 2], i=f[:, 0], j=f[:, 1], k=f[:, 2], **colours,
                     flatshading=True, opacity=style.get("opacity", 1.0), name=name,
                     legendgroup=style.get("group") or name, showlegend=style.get("legend", False),
                     hovertext=style.get("hover") or name, hoverinfo="text", scene=style.get("scene", "scene"),
                     lighting={"ambient": 0.55, "diffuse": 0.7, "specular": 0.05, "facenormalsepsilon": 0},
                     lightposition={"x": 100, "y": 200, "z": 1000})


def _coloured(pieces: Sequence[tuple[Mesh, str, str]]) -> tuple[Mesh, list[str], list[str]]:
    """Meshes with a colour and a label each as one mesh, its per-triangle colours and per-vertex
    labels: one trace draws them all (a scene of many traces is slow to draw)."""
    mesh = merge(m for m, _, _ in pieces)
    faces = [c for m, c, _ in pieces for _ in range(len(m[1]))]
    labels = [t for m, _, t in pieces for _ in range(len(m[0]))]
    return mesh, faces, labels


def _ground(lo: npt.NDArray[np.float64], hi: npt.NDArray[np.float64], scene: str = "scene") -> list[Any]:
    """A ground plate under the scene and 0.5 m grid lines on it."""
    go = plotly_objects()
    lo, hi = np.floor(lo * 2) / 2 - 0.5, np.ceil(hi * 2) / 2 + 0.5
    plate = go.Mesh3d(x=[lo[0], hi[0], hi[0], lo[0]], y=[lo[1], lo[1], hi[1], hi[1]], z=[-0.002] * 4,
                      i=[0, 0], j=[1, 2], k=[2, 3], color=GROUND, hoverinfo="skip", showlegend=False,
                      name="ground", scene=scene)
    xs, ys, zs = [], [], []
    for x in np.arange(lo[0], hi[0] + 1e-9, 0.5):
        xs += [x, x, None]
        ys += [lo[1], hi[1], None]
        zs += [0.0, 0.0, None]
    for y in np.arange(lo[1], hi[1] + 1e-9, 0.5):
        xs += [lo[0], hi[0], None]
        ys += [y, y, None]
        zs += [0.0, 0.0, None]
    lines = go.Scatter3d(x=xs, y=ys, z=zs, mode="lines", line={"color": "#bdbdbd", "width": 1},
                         hoverinfo="skip", showlegend=False, name="grid", scene=scene)
    return [plate, lines]


def _world_traces(world: World, scene: str = "scene", opacity: float = 1.0,
                  also: npt.NDArray[np.float64] | None = None, skip: Iterable[str] = (),
                  robot: bool = True) -> list[Any]:
    """Ground (under everything, ``also`` included), objects in their colours (one trace; those in
    ``skip`` left out) and the robot's parts (one trace, unless ``robot`` is False)."""
    left_out = set(skip)
    pieces = [(object_mesh(o.spec), _hex(o.spec.color),
               f"{o.spec.name} ({o.spec.label or 'object'})") for o in world.objects() if o.spec.name not in left_out]
    traces, corners = [], [m[0] for m, _, _ in pieces]
    if pieces:
        (v, f), faces, labels = _coloured(pieces)
        traces.append(_mesh_trace(v, f, faces, "objects", opacity=opacity, hover=labels, scene=scene))
    if world.has_robot:
        pose = world.robot.pose()
        rv, rf, faces, labels = _robot_mesh(robot_meshes(world), [*pose.position, *pose.orientation])
        corners.append(np.asarray(rv, dtype=np.float64))
        if robot:
            traces.append(_mesh_trace(rv, rf, faces, "robot", legend=True, hover=labels, scene=scene))
    if also is not None and len(also):
        corners.append(also)  # the ground reaches under these points too
    points = np.vstack(corners) if corners else np.zeros((1, 3))
    return _ground(points[:, :2].min(axis=0), points[:, :2].max(axis=0), scene) + traces


def _robot_mesh(parts: dict[str, Mesh], row: Sequence[float]
                ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.int64], list[str], list[str]]:
    """The robot's parts as one mesh at a pose row, with per-triangle colours and per-vertex labels."""
    (v, f), faces, labels = _coloured([(m, ROBOT_COLOURS[p], f"robot: {p}") for p, m in parts.items()])
    return placed(v, row), f, faces, labels


def _layout(fig: Any, title: str, scenes: Sequence[str] = ("scene",)) -> Any:
    for s in scenes:
        fig.layout[s].update(aspectmode="data", xaxis_title="x (m)", yaxis_title="y (m)", zaxis_title="z (m)",
                             camera={"eye": {"x": -1.1, "y": -1.3, "z": 0.9}, "up": {"x": 0, "y": 0, "z": 1}},
                             bgcolor="white")
    fig.update_layout(title=title, margin={"l": 0, "r": 0, "t": 40, "b": 0}, paper_bgcolor="white",
                      legend={"itemsizing": "constant"})
    return fig


# --- the four views -------------------------------------------------------------------------------

def world_figure(world: World, title: str = "world") -> Any:
    """The objects and walls as solids in their colours, the robot as its parts, the ground grid."""
    go = plotly_objects()
    traces = _world_traces(world)
    return _layout(go.Figure(traces), title)


def grids_of_beams(layout: FeatureLayout, rows: npt.NDArray[np.intp], cols: npt.NDArray[np.intp]
                   ) -> npt.NDArray[np.intp]:
    """The feature grid of each beam (row, col), by FeatureLayout.grid_of_beam."""
    return np.array([layout.grid_of_beam(float(r), float(c)) for r, c in zip(rows, cols, strict=True)],
                    dtype=np.intp)


def scan_figure(world: World, behaviour: str | None = None, model: Any = None, seed: int = 0,
                stride: int = 3, config: ScannerConfig | None = None, near: float = 4.0) -> Any:
    """The robot's scan as a point cloud coloured by range, seen from anywhere, beside the range image
    with its 30 x 30 grids. With ``behaviour``, the points in its grids are highlighted: the grids a
    model learned relevant (``model``: an AffordanceModel), else the grids that see the ground its
    footprint sweeps (geometry). The cloud holds every ``stride``-th beam each way that returned
    within ``near`` metres."""
    go = plotly_objects()
    from plotly.subplots import make_subplots

    from afford.perception.range_images import footprint_grids

    cfg = config if config is not None else ScannerConfig()
    if config is None:
        cfg.seed = seed
    image = world.robot.scan(cfg)
    layout = FeatureLayout()
    points = np.asarray(image.points(), dtype=np.float64).reshape(image.rows, image.cols, 3)
    ranges = np.asarray(image.ranges, dtype=np.float64)
    grid_rows, grid_cols = np.meshgrid(np.arange(0, image.rows, stride), np.arange(0, image.cols, stride),
                                       indexing="ij")
    rows, cols = grid_rows.ravel(), grid_cols.ravel()
    keep = ranges[rows, cols] <= near  # the returns near enough to see the scene by (every grid is still drawn)
    rows, cols = rows[keep], cols[keep]
    grids: set[int] = set()
    source = ""
    if behaviour is not None:
        if model is not None:
            grids, source = set(model.relevant_grids(behaviour)), "relevant grids (learned)"
        else:
            grids = set(footprint_grids(behaviour_named(behaviour), world.robot.description))
            source = "footprint grids (geometry)"
    lit = np.isin(grids_of_beams(layout, rows, cols), sorted(grids)) if grids else np.zeros(rows.size, dtype=bool)
    fig = make_subplots(rows=1, cols=2, column_widths=[0.6, 0.4], specs=[[{"type": "scene"}, {"type": "xy"}]],
                        subplot_titles=["scan, seen from anywhere", "range image and its 30 x 30 grids"])
    p, r = points[rows, cols], ranges[rows, cols]
    traces = _world_traces(world, opacity=0.35, also=p)
    for t in traces:
        fig.add_trace(t, row=1, col=1)
    fig.add_trace(go.Scatter3d(x=p[~lit, 0], y=p[~lit, 1], z=p[~lit, 2], mode="markers", name="scan points",
                               marker={"size": 1.6, "color": r[~lit], "colorscale": "Viridis", "cmin": 0,
                                       "cmax": float(np.nanmax(r)), "colorbar": {"title": "range (m)", "x": 0.55}},
                               hoverinfo="skip"), row=1, col=1)
    if lit.any():
        fig.add_trace(go.Scatter3d(x=p[lit, 0], y=p[lit, 1], z=p[lit, 2], mode="markers",
                                   name=f"{behaviour}: {source}", marker={"size": 2.6, "color": HIGHLIGHT},
                                   hoverinfo="skip"), row=1, col=1)
    grey = np.asarray(downscale_ranges(image), dtype=np.float64).reshape(layout.image_rows, layout.image_cols)
    # As Figure 5.3: nearer is darker, max range white, no return black (the axes' background).
    fig.add_trace(go.Heatmap(z=np.where(np.isfinite(grey), grey, np.nan), colorscale="gray", zmin=0,
                             zmax=image.max_range, showscale=False, hoverinfo="skip"), row=1, col=2)
    step = layout.pixels_per_grid
    for g in range(layout.grid_rows + 1):
        fig.add_shape(type="line", x0=-0.5, x1=layout.image_cols - 0.5, y0=g * step - 0.5, y1=g * step - 0.5,
                      line={"color": "#9ca3af", "width": 0.5}, row=1, col=2)
    for g in range(layout.grid_cols + 1):
        fig.add_shape(type="line", y0=-0.5, y1=layout.image_rows - 0.5, x0=g * step - 0.5, x1=g * step - 0.5,
                      line={"color": "#9ca3af", "width": 0.5}, row=1, col=2)
    for g in sorted(grids):
        gr, gc = divmod(g, layout.grid_cols)
        fig.add_shape(type="rect", x0=gc * step - 0.5, x1=(gc + 1) * step - 0.5, y0=gr * step - 0.5,
                      y1=(gr + 1) * step - 0.5, line={"color": HIGHLIGHT, "width": 1.5}, row=1, col=2)
    fig.update_yaxes(autorange="reversed", scaleanchor="x2", showticklabels=False, showgrid=False, row=1, col=2)
    fig.update_xaxes(showticklabels=False, showgrid=False, row=1, col=2)
    fig.update_layout(plot_bgcolor="black")
    title = "scan" + (f": {behaviour}'s {source}" if behaviour else "")
    return _layout(fig, title)


def trial_figure(store: str | Path, index: int) -> Any:
    """An exploration trial: its world and scan, and each behaviour's path with its outcome (success
    or failure, what it touched, how far each object moved), each toggled from the legend."""
    from afford.exploration import Repository, TrialConfig
    from afford.exploration.provenance import robot_from_plain

    go = plotly_objects()
    repo = Repository.open(store)
    if not 0 <= index < repo.n_trials:
        raise ValueError(f"{store}: trial {index} outside the store's trials 0..{repo.n_trials - 1}")
    if index not in set(repo.committed().tolist()):
        raise ValueError(f"{store}: trial {index} is not committed yet (resume the exploration first); "
                         f"{len(repo)} of its {repo.n_trials} trials are")
    # Through the verifying path: every chunk read is checked against its commit's digest.
    xml = str(repo.read("environments", [index])[0])
    seed = int(repo.read("seeds", [index])[0])
    config = TrialConfig.from_json(repo.attrs["trial_config"])
    spec = parse_world_xml(xml, f"{store} trial {index}")
    spec.physics.seed = config.physics_seed
    world = World(spec, robot_from_plain(repo.attrs.get("robot")) or RobotDescription.kurt3d())  # the store's robot
    stored = np.asarray(repo.read("success", [index])[0])
    traces = _world_traces(world)
    scanner = ScannerConfig()
    scanner.noise_sigma, scanner.seed = config.noise_sigma, seed
    image = world.robot.scan(scanner)
    pts = np.asarray(image.points(), dtype=np.float64).reshape(-1, 3)[::9]
    pts = pts[np.isfinite(pts[:, 0])]
    traces.append(go.Scatter3d(x=pts[:, 0], y=pts[:, 1], z=pts[:, 2], mode="markers", name="scan points",
                               marker={"size": 1.2, "color": "#6b7280"}, hoverinfo="skip", visible="legendonly"))
    shortcuts = Shortcuts.all() if config.shortcuts else Shortcuts()
    start = {o.spec.name: o.spec for o in world.objects()}
    for k, b in enumerate(config.tried()):
        o = world.robot.perform(b, shortcuts, record=True)
        world.reset()
        moved = {n: float(np.linalg.norm(np.asarray(p[-1].position) - np.asarray(p[0].position)))
                 for n, p in o.object_poses.items()}
        verdict = "success" if o.success else "failure"
        hover = (f"{b.name}: {verdict} (stored: {'success' if stored[k] else 'failure'}); touched "
                 f"{', '.join(o.touched) or 'nothing'}; moved " +
                 (", ".join(f"{n} {d * 100:.0f} cm" for n, d in moved.items()) or "nothing"))
        path = np.array([[*p.position] for p in o.robot_poses]) if o.robot_poses else np.asarray(o.path)
        colour = SUCCESS if o.success else FAILURE
        traces.append(go.Scatter3d(x=path[:, 0], y=path[:, 1], z=np.full(len(path), 0.01), mode="lines",
                                   line={"color": colour, "width": 6}, name=f"{b.name}: {verdict}",
                                   legendgroup=b.name, hovertext=hover, hoverinfo="text"))
        for n, poses in o.object_poses.items():
            v, f = object_mesh(start[n], poses[-1])
            traces.append(_mesh_trace(v, f, colour, f"{n} after {b.name}", group=b.name, opacity=0.35,
                                      hover=f"{n} after {b.name}: moved {moved[n] * 100:.0f} cm"))
    return _layout(go.Figure(traces), f"trial {index} of {Path(store).name}: click a behaviour to hide it")


def _replay(run_dir: str | Path) -> dict[str, Any]:
    path = Path(run_dir) / "replay.json" if Path(run_dir).is_dir() else Path(run_dir)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no replay (afford navigate --out DIR writes DIR/replay.json)")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"{path}: not a replay written by afford navigate ({e})") from e
    from afford.execution.runner import REPLAY_SCHEMA

    if not isinstance(data, dict) or data.get("schema") != REPLAY_SCHEMA or not isinstance(data.get("runs"), list):
        raise ValueError(f"{path}: not a replay written by afford navigate (expected schema '{REPLAY_SCHEMA}')")
    return data


def run_figure(run_dir: str | Path, max_frames: int = 200) -> Any:
    """A navigation run (what ``afford navigate --out`` wrote) under a time slider: the robot and
    every object that moves at each control step (every k-th when the run has more than
    ``max_frames``), the path drawn whole, and for each position the behaviour chosen, what was
    asked and answered, stalls, back-offs and random turns; the learned policy and the baseline side
    by side when both ran."""
    go = plotly_objects()
    from plotly.subplots import make_subplots

    from afford.exploration.provenance import robot_from_plain

    if max_frames < 1:
        raise ValueError(f"max_frames must be at least 1, got {max_frames}")
    data = _replay(run_dir)
    spec = parse_world_xml(data["world_xml"], str(run_dir))
    robot = robot_from_plain(data.get("robot")) or RobotDescription.kurt3d()
    runs = data["runs"]
    scenes = ["scene", "scene2"][:len(runs)]
    fig = make_subplots(rows=1, cols=len(runs), specs=[[{"type": "scene"}] * len(runs)],
                        subplot_titles=[r["policy"] for r in runs], horizontal_spacing=0.01)
    tracks = [_Track(fig, spec, robot, run, scenes[c], c + 1) for c, run in enumerate(runs) if run["steps"]]
    n = max((len(tr.timeline) for tr in tracks), default=0)
    stride = max(1, math.ceil(n / max_frames))
    ticks = sorted(set(range(0, n, stride)) | ({n - 1} if n else set()))
    frames, labels = [], []
    for t in ticks:
        parts = [tr.frame(t) for tr in tracks]
        frames.append(go.Frame(data=[d for p, _ in parts for d in p], traces=[i for tr in tracks for i in tr.traces],
                               name=str(t)))
        labels.append(" | ".join(label for _, label in parts))
    fig.frames = frames
    _time_slider(fig, ticks, labels)
    return _layout(fig, f"navigation run {Path(run_dir).name}: the time slider replays the physics", scenes)


class _Track:
    """One run's timeline in run_figure, and the traces of ``fig`` its frames move."""

    def __init__(self, fig: Any, spec: Any, robot: RobotDescription, run: dict[str, Any], scene: str, col: int
                 ) -> None:
        go = plotly_objects()
        specs = self.specs = {o.name: o for o in spec.objects}
        world = World(spec, robot)
        self.run, self.parts = run, robot_meshes(world, segments=10)  # every frame carries these: few vertices
        self.robot_vertices = merge(self.parts.values())[0]  # in _robot_mesh's order
        self.names = sorted({n for st in run["steps"] for n in st["objects"]})
        # Every control step: (step index, robot row, the moving objects' rows so far).
        self.timeline: list[tuple[int, list[float], dict[str, list[float]]]] = []
        last: dict[str, list[float]] = {}
        for st in run["steps"]:
            for j, row in enumerate(st["robot"]):
                last.update({n: rows[j] for n, rows in st["objects"].items()})
                self.timeline.append((st["index"], row, dict(last)))
        static = _world_traces(world, scene=scene, skip=self.names, robot=False)
        for t in static:
            fig.add_trace(t, row=1, col=col)
        pose = world.robot.pose()
        first = self.timeline[0][1] if self.timeline else [*pose.position, *pose.orientation]
        self.traces = []
        v, f, faces, labels = _robot_mesh(self.parts, first)
        fig.add_trace(_mesh_trace(v, f, faces, f"{run['policy']}: robot", legend=True, hover=labels,
                                  scene=scene), row=1, col=col)
        self.traces.append(len(fig.data) - 1)
        for n in self.names:
            ov, of = object_mesh(specs[n])
            fig.add_trace(_mesh_trace(ov, of, _hex(specs[n].color), n, hover=f"{n} ({specs[n].label})",
                                      scene=scene), row=1, col=col)
            self.traces.append(len(fig.data) - 1)
        path = np.array([r for _, r, _ in self.timeline]) if self.timeline else np.array([first])
        fig.add_trace(go.Scatter3d(x=path[:, 0], y=path[:, 1], z=np.full(len(path), 0.01), mode="lines",
                                   line={"color": "#2563eb", "width": 3}, name=f"{run['policy']}: path",
                                   hoverinfo="skip", scene=scene), row=1, col=col)

    def frame(self, t: int) -> tuple[list[Any], str]:
        """The moved traces' data at control step t (the last one once the run is over), and a label."""
        go, specs = plotly_objects(), self.specs
        step, row, objects = self.timeline[min(t, len(self.timeline) - 1)]
        v = placed(self.robot_vertices, row)
        out = [go.Mesh3d(x=v[:, 0], y=v[:, 1], z=v[:, 2])]
        for n in self.names:
            pose = pose_of_row(objects[n]) if n in objects else specs[n].pose
            w = np.asarray(object_mesh(specs[n], pose)[0], dtype=np.float32)
            out.append(go.Mesh3d(x=w[:, 0], y=w[:, 1], z=w[:, 2]))
        st = self.run["steps"][step]
        mark = (" STALLED" if st["stalled"] else " (random turn)" if st["random_turn"] else
                " (back-off)" if st["back_off"] else "")
        asked = ", ".join(f"{b} {'yes' if a else 'no'}" for b, a in st["answers"].items())
        label = f"{self.run['policy']}: step {step} {st['behaviour']}{mark}"
        return out, label + (f"; asked {asked}" if asked else "")


def _time_slider(fig: Any, ticks: list[int], labels: list[str]) -> None:
    """run_figure's slider over the frames (labelled with what happened) and its play and pause."""
    animate = {"mode": "immediate", "frame": {"duration": 0, "redraw": True}, "transition": {"duration": 0}}
    fig.update_layout(
        sliders=[{"active": 0, "x": 0.08, "len": 0.9, "pad": {"t": 30}, "font": {"color": "rgba(0,0,0,0)"},
                  "currentvalue": {"prefix": "", "font": {"size": 11, "color": "#111827"}},
                  "steps": [{"label": labels[i], "method": "animate", "args": [[str(t)], animate]}
                            for i, t in enumerate(ticks)]}],
        updatemenus=[{"type": "buttons", "showactive": False, "x": 0.0, "y": 0.0, "xanchor": "left",
                      "yanchor": "top", "direction": "right",
                      "buttons": [{"label": "play", "method": "animate",
                                   "args": [None, {"frame": {"duration": 60, "redraw": True}, "fromcurrent": True}]},
                                  {"label": "pause", "method": "animate",
                                   "args": [[None], {"mode": "immediate", "frame": {"duration": 0}}]}]}])


# --- output ---------------------------------------------------------------------------------------


def figure(target: Any, scan: bool = False, behaviour: str | None = None, model: Any = None, seed: int = 0,
           trial: int = 0, max_frames: int = 200) -> Any:
    """The view of what ``target`` is: a World or a world's name or XML file (world_figure; with
    ``scan`` or ``behaviour``, scan_figure), an exploration store (trial_figure of ``trial``) or a
    folder ``afford navigate --out`` wrote (run_figure)."""
    if isinstance(target, World):
        if scan or behaviour is not None:
            return scan_figure(target, behaviour, model, seed)
        return world_figure(target)
    p = Path(target)
    if (p / "replay.json").is_file() or p.name == "replay.json":
        return run_figure(p, max_frames=max_frames)
    from afford.exploration.repository import COMMIT_LOG

    if (p / COMMIT_LOG).is_file():
        return trial_figure(p, trial)
    from afford.worlds import load_world

    world = load_world(str(target))
    if scan or behaviour is not None:
        return scan_figure(world, behaviour, model, seed)
    return world_figure(world, title=str(target))


def show(target: Any, **kwargs: Any) -> Any:
    """Shows a view inline (in a notebook) or in the browser; returns the figure."""
    fig = figure(target, **kwargs)
    fig.show()
    return fig
