"""The README's benchmark table, regenerated from results rather than typed:
``afford bench all --json bench/results/all.json --readme README.md`` rewrites the lines between
``<!-- bench:begin -->`` and ``<!-- bench:end -->``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

BEGIN, END = "<!-- bench:begin -->", "<!-- bench:end -->"


def _faster(ratio: float, digits: int = 2) -> str:
    """A speed ratio (the reference's time over afford's) as read: "1.22x faster" or "1.15x slower"."""
    return f"{ratio:.{digits}f}x faster" if ratio >= 1 else f"{1 / ratio:.{digits}f}x slower"


def rows(results: dict[str, Any]) -> list[tuple[str, str, str, str]]:
    """(what, afford, anchor or reference, ratio) per figure of each suite present."""
    out: list[tuple[str, str, str, str]] = []
    if "scan" in results:
        for n, s in results["scan"].get("scenes", {}).items():
            anchor = s.get("anchor_embree16_ms")
            out.append((f"720 x 720 scan, {n} objects, one thread", f"{s['afford_ms']:.2f} ms",
                        f"Embree coherent (anchor) {anchor:.1f} ms" if anchor else "Embree anchor not built",
                        _faster(s['afford_vs_anchor_embree16']) if anchor else "-"))
            out.append(("the same, ODE's ray collider", f"{s['afford_ms']:.2f} ms", f"{s['ode_ms']:.0f} ms",
                        _faster(s['afford_vs_ode'], 0)))
    if "features" in results:
        f = results["features"]
        out.append(("35,100 features from a scan, one thread", f"{f['afford_full_ms']:.2f} ms",
                    f"numpy {f['numpy_ms']:.0f} ms", _faster(f['afford_vs_numpy'], 0)))
        out.append((f"{f['relevant_grids']} relevant grids only", f"{f['afford_relevant_ms']:.2f} ms", "-", "-"))
    if "physics" in results:
        p = results["physics"]
        for n, r in p.get("ratio_us_per_substep_vs_anchor", {}).items():
            anchor = p["anchor"]["dt_0.01"][n]["us_per_step"]
            out.append((f"physics substep, Kurt3D and {n} objects", f"{p['us_per_substep'][n]:.0f} us",
                        f"physbench (anchor) {anchor:.1f} us", f"{r:.2f}x the anchor's time"))
    if "explore" in results:
        e = results["explore"]
        goal = e["goal_trials_per_s"]
        reps = len(e.get("repeats", []))
        of = f", the best of {reps} runs of {e['trials']}" if reps > 1 else ""
        out.append((f"complex exploration trials, {e['workers']} workers{of}", f"{e['trials_per_s']:.1f} trials/s",
                    f"goal {goal:.0f} trials/s", f"{e['trials_per_s'] / goal:.2f}x goal"))
        f = e.get("floor")
        if f:
            out.append(("the same trials, ms per trial in a worker", f"{f['afford_ms_per_trial']:.1f} ms",
                        f"plain-ODE floor {f['floor_ms_per_trial']:.1f} ms (goal <= {f['goal_ratio']:g}x)",
                        f"{f['ratio']:.2f}x the floor's time"))
    if "relieff" in results:
        r = results["relieff"]
        out.append((f"ReliefF {r['n']} x {r['d']}, k = {r['k']}, {r['jobs']} threads", f"{r['afford_s']:.2f} s",
                    f"skrebate {r['skrebate_s_at_full_size'] / 3600:.1f} h (n^2 d from {r['skrebate_n']} x "
                    f"{r['skrebate_d']})" if "skrebate_s" in r else "skrebate not installed",
                    _faster(r['speedup_at_full_size'], 0) if "skrebate_s" in r else "-"))
    return out


def markdown(results: dict[str, Any]) -> str:
    lines = ["| figure | afford | anchor / reference (same run) | ratio |", "| --- | --- | --- | --- |"]
    lines += [f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows(results)]
    if m := results.get("machine"):
        lines += ["", f"*Measured in one run on {m['cores']} cores of an {m['cpu']} ({m['date']}).*"]
    return "\n".join(lines)


def replace_block(path: str | Path, begin: str, end: str, body: str) -> Path:
    """Replaces the lines between the markers begin and end of a file with body.

    Raises
    ------
    ValueError
        When the file lacks the markers.
    """
    path = Path(path)
    text = path.read_text()
    if begin not in text or end not in text or text.index(begin) > text.index(end):
        raise ValueError(f"{path} has no {begin} ... {end} section to regenerate")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    path.write_text(head + begin + "\n" + body + "\n" + end + tail)
    return path


def block(path: str | Path, begin: str, end: str) -> str:
    """The text between the markers of a file (what replace_block wrote as body)."""
    text = Path(path).read_text()
    return text.split(begin, 1)[1].split(end, 1)[0].strip("\n")


def update_readme(path: str | Path, results: dict[str, Any]) -> Path:
    """Replaces the table between the markers.

    Raises
    ------
    ValueError
        When the file lacks the markers.
    """
    return replace_block(path, BEGIN, END, markdown(results))
