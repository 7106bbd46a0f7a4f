"""plotly for the 3-D views (the ``afford[viewer]`` extra), and a view as one self-contained
offline HTML file: plotly.js and every datum inside it, its frames held apart so that the page
draws before they load."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any


def plotly_objects() -> Any:
    """plotly.graph_objects, or an ImportError naming the extra that brings it."""
    try:
        import plotly.graph_objects as go
    except ImportError as e:  # the optional extra
        raise ImportError("the 3-D viewer needs plotly: pip install 'afford[viewer]'") from e
    return go


#: Run in the page once plotly has drawn it. A time slider's frames wait in a JSON script element
#: until the first frame is drawn, so that a long run opens as fast as a still scene; then
#: "#step=N" moves the slider to control step N (the last frame at or before it). The title then
#: reads "drawn A ready B": milliseconds from the start of loading to the first frame and to the
#: frames being ready (what `afford bench view` reads).
_POST_SCRIPT = """
var gd = document.getElementById('{plot_id}');
var first = Math.round(performance.now());
var held = document.getElementById('afford-frames');
var ready = held ? Plotly.addFrames(gd, JSON.parse(held.textContent)) : Promise.resolve();
ready.then(function () {
  var m = window.location.hash.match(/step=(\\d+)/);
  var frames = (gd._transitionData && gd._transitionData._frames) || [];
  if (m && frames.length) {
    var want = +m[1], best = frames[0].name;
    frames.forEach(function (f) { if (+f.name <= want) { best = f.name; } });
    return Plotly.animate(gd, [best], {mode: 'immediate', frame: {duration: 0, redraw: true},
                                      transition: {duration: 0}});
  }
}).then(function () { document.title = 'drawn ' + first + ' ready ' + Math.round(performance.now()); });
"""


def top_view(fig: Any) -> Any:
    """Every scene of the figure seen straight from above (orthographic, x up the screen, y to the
    left), as a map reads."""
    for name in ("scene", "scene2"):
        if name in fig.layout and fig.layout[name] is not None:
            fig.layout[name].camera = {"eye": {"x": 0, "y": 0, "z": 2.5}, "up": {"x": 1, "y": 0, "z": 0},
                                       "center": {"x": 0, "y": 0, "z": 0}, "projection": {"type": "orthographic"}}
    return fig


def save_html(fig: Any, path: str | Path) -> Path:
    """One self-contained offline HTML file: plotly.js and every datum inside it (no server, no
    network). Its address may end in #step=N (the time slider at control step N)."""
    import plotly.io as pio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    frames = list(fig.frames or [])
    still = plotly_objects().Figure(fig)
    still.frames = []
    html = still.to_html(include_plotlyjs=True, full_html=True, post_script=_POST_SCRIPT,
                         config={"displaylogo": False})
    if frames:
        held = pio.to_json(plotly_objects().Figure(frames=frames), validate=False)
        text = json.dumps(json.loads(held)["frames"], separators=(",", ":")).replace("</", "<\\/")
        html = html.replace("<body>", f'<body>\n<script type="application/json" id="afford-frames">{text}</script>', 1)
    path.write_text(html, encoding="utf-8")
    return path
