"""``afford bench view``: how long a 3-D view takes to show its first frame in a real browser
(headless Chromium, software WebGL), beside an empty plotly 3-D page opened in the same run: the
browser and plotly.js alone, which no view can beat. The navigation run is the issue's case: 150
steps of the learned policy beside the baseline in the cluttered room."""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any

#: The goal: a 150-step run's view shows its first frame within this many seconds.
GOAL_S = 5.0


def first_frame(html: Path, chromium: str, timeout_ms: int = 20000) -> tuple[float, float]:
    """Seconds from the start of loading to the first frame drawn and to the slider's frames being
    ready, as the page's own clock has them (viewer's post-script writes them into the title)."""
    done = subprocess.run(
        [chromium, "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--host-resolver-rules=MAP * ~NOTFOUND", "--window-size=1400,800", f"--timeout={timeout_ms}",
         "--dump-dom", html.resolve().as_uri()], capture_output=True, text=True, timeout=timeout_ms / 1000 + 60)
    m = re.search(r"<title>drawn (\d+)(?: ready (\d+))?</title>", done.stdout)
    if not m:
        raise RuntimeError(f"{html}: the page did not draw within {timeout_ms} ms")
    return int(m.group(1)) / 1000, int(m.group(2) or m.group(1)) / 1000


def run(steps: int = 150, repeats: int = 3, out: str | Path | None = None) -> dict[str, Any]:
    """Best of ``repeats`` first-frame times of the empty page, the cluttered room and a
    ``steps``-step navigation run with its baseline (navigated here, into ``out`` or a temporary
    folder)."""
    import plotly.graph_objects as go

    from afford.execution.runner import navigate
    from afford.pictures import viewer
    from afford.worlds import load_world

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if not chromium:
        raise RuntimeError("afford bench view needs Chromium (apt-get install chromium)")
    folder = Path(out) if out is not None else Path(tempfile.mkdtemp(prefix="afford-bench-view-"))
    navigate("complex", "cluttered_room", steps, folder / "run", baseline=True, video=False, progress=False)
    pages = {
        "empty": viewer.save_html(go.Figure([go.Scatter3d(x=[0, 1], y=[0, 1], z=[0, 1])]), folder / "empty.html"),
        "world": viewer.save_html(viewer.world_figure(load_world("cluttered_room")), folder / "world.html"),
        "run": viewer.save_html(viewer.run_figure(folder / "run"), folder / "run.html"),
    }
    times: dict[str, tuple[float, float]] = {}
    for _ in range(repeats):  # interleaved, so that a busy moment hits every page alike
        for name, page in pages.items():
            t = first_frame(page, chromium)
            times[name] = min(times.get(name, t), t)
    return {"suite": "view", "steps": steps, "repeats": repeats, "renderer": "headless Chromium, SwiftShader",
            "first_frame_s": {k: v[0] for k, v in times.items()},
            "frames_ready_s": {k: v[1] for k, v in times.items()},
            "run_over_empty": times["run"][0] / times["empty"][0],
            "html_mb": {k: p.stat().st_size / 2**20 for k, p in pages.items()},
            "goal_s": GOAL_S, "goal_met": times["run"][0] <= GOAL_S}


def format_result(r: dict[str, Any]) -> str:
    f = r["first_frame_s"]
    return (f"view: first frame of a {r['steps']}-step run with its baseline {f['run']:.2f} s "
            f"(goal {r['goal_s']:.0f} s: {'met' if r['goal_met'] else 'not met'}), the cluttered room "
            f"{f['world']:.2f} s, an empty plotly 3-D page {f['empty']:.2f} s in the same run "
            f"({r['run_over_empty']:.2f}x); {r['renderer']}; the run's file {r['html_mb']['run']:.1f} MB")


def markdown(r: dict[str, Any]) -> str:
    """The README's bench-view block: each page's first frame beside the empty page's."""
    f, ready, size = r["first_frame_s"], r["frames_ready_s"], r["html_mb"]
    rows = [("an empty plotly 3-D page (the floor)", "empty"), ("the cluttered room (`afford view cluttered_room`)",
                                                                "world"),
            (f"a {r['steps']}-step navigation run beside its baseline (`afford view RUN_DIR`)", "run")]
    lines = ["| page | first frame | frames ready | over the empty page | file |", "| --- | --- | --- | --- | --- |"]
    for label, k in rows:
        lines.append(f"| {label} | {f[k]:.2f} s | {ready[k]:.2f} s | {f[k] / f['empty']:.2f}x | {size[k]:.1f} MB |")
    m = r.get("machine", {})
    lines += ["", f"*Best of {r['repeats']} in {r['renderer']} on {m.get('cores', '?')} cores "
                  f"({m.get('cpu', '?')}), {m.get('date', '?')}; goal for the run: first frame within "
                  f"{r['goal_s']:.0f} s ({'met' if r['goal_met'] else 'not met'}).*"]
    return "\n".join(lines)
