"""What an evaluation shows (afford.execution.evaluation's results): the README's table, pooled
beside the goals, and a picture per room with the policies side by side from above."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from afford._core import Pose
from afford.execution.room_run import CONTACT_STEPS, GOALS, RoomRun, preferences_of, retraces_of, turn_side_of

#: How the reports name the policies.
TITLES = {"learned": "learned affordances", "baseline": "obstacle avoidance", "oracle": "oracle (the physics)"}


def save_room(path: str | Path, seed: int, runs: Sequence[RoomRun]) -> Path:
    """One panel per policy's run through cluttered_room(seed), titled with its figures."""
    from afford._core import RobotDescription
    from afford.execution.rooms import cluttered_room
    from afford.pictures.figures import save_figure, subplots
    from afford.pictures.topdown import draw_run

    objects = list(cluttered_room(seed).objects)
    robot = RobotDescription.kurt3d()
    fig, axes = subplots(1, len(runs), figsize=(6.0 * len(runs), 4.3), dpi=110, squeeze=False)
    for ax, run in zip(axes[0], runs, strict=True):
        m = run.metrics
        end = {n: Pose(np.asarray(v[:3]), np.asarray(v[3:])) for n, v in run.end_poses.items()}
        title = (f"cluttered_room({seed}), {TITLES.get(run.policy, run.policy)}: {m['along_per_step_m']:.2f} m/step "
                 "along the patrol\n"
                 f"{m['stalls']} stalls, {m['random_turns']} random turns, {m['pushed']} pushed, "
                 f"{m['blocking_contacts_per_10m']:.1f} contacts with what stayed put per 10 m")
        draw_run(ax, objects, end, np.asarray(run.path), robot, title, run.events)
        ax.set_xlim(-4.4, 4.4)
        ax.set_ylim(-2.9, 2.9)
        ax.title.set_fontsize(9)
    fig.tight_layout()
    return save_figure(fig, path)


def _consecutive(seeds: Sequence[int]) -> bool:
    """Whether the seeds are a run a, a + 1, ..., b (without building the range: run-time seeds
    lie up to 2^31 apart)."""
    return all(b - a == 1 for a, b in zip(seeds, seeds[1:], strict=False))


def _f(v: float | None, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


#: Each pooled figure that is a ratio over the rooms: (numerator, denominator, scale) of a room's
#: metrics, the pooled figure being scale * sum(numerators) / sum(denominators).
RATIOS = {"along_per_step_m": ("along_m", "steps", 1.0),
          "blocking_contacts_per_10m": ("blocking_contacts", "distance_m", 10.0),
          "blocking_encounters_per_10m": ("blocking_encounters", "distance_m", 10.0),
          "blocking_contacts_per_10m_along": ("blocking_contacts", "along_m", 10.0),
          "stall_share": ("stalls", "steps", 1.0),
          "random_turn_share": ("random_turns", "steps", 1.0), "retrace_share": ("retraces", "steps", 1.0),
          "random_turn_with_a_way_share": ("random_turns_with_a_way", "steps", 1.0)}


def standard_error(rooms: Sequence[dict[str, Any]], key: str) -> float | None:
    """The standard error over the rooms of the pooled figure ``key`` (one of RATIOS), each room's
    metrics in ``rooms``: the ratio estimator's, sqrt(sum (y_i - R x_i)^2 / (n (n - 1))) / mean(x)
    for R = sum(y) / sum(x) (with equal denominators, the sample deviation of the rooms' own
    figures over sqrt(n)). None with fewer than two rooms, or rooms without the metric."""
    num, den, scale = RATIOS[key]
    if len(rooms) < 2 or any(num not in r or den not in r for r in rooms):
        return None
    y = np.array([float(r[num]) for r in rooms]) * scale
    x = np.array([float(r[den]) for r in rooms])
    if x.sum() <= 0:
        return None
    ratio = y.sum() / x.sum()
    n = len(rooms)
    return float(np.sqrt(np.sum((y - ratio * x) ** 2) / (n * (n - 1))) / x.mean())


def pooled_ratio(rooms: Sequence[dict[str, Any]], key: str) -> float | None:
    """The pooled figure ``key`` (one of RATIOS) from each room's metrics, for results that did not
    pool it; None without rooms, rooms without the metric or a denominator that sums to 0."""
    num, den, scale = RATIOS[key]
    if not rooms or any(num not in r or den not in r for r in rooms):
        return None
    total = sum(float(r[den]) for r in rooms)
    return scale * sum(float(r[num]) for r in rooms) / total if total > 0 else None


def _with_error(value: float | None, se: float | None, fmt: str) -> str:
    return _f(value, fmt) + ("" if se is None or value is None else f" ± {format(se, fmt)}")


#: The evaluation table's row of each kind of step's contacts (CONTACT_STEPS), in its order.
_CONTACT_LABELS = {"behaviour": "of them (all, not per 10 m), in the behaviours chosen",
                   "random-turn": "in random turns on the spot",
                   "turn-around": "in turns on the spot towards the patrol's heading",
                   "back-off": "in backing off after a stall",
                   "retrace": "in retraces, back along the behaviour before"}


#: The evaluation table's rows: (label, pooled figure, format), skipped where no policy has the figure.
_ROWS = [("metres along the patrol per step", "along_per_step_m", ".3f"),
         ("contacts with objects that stayed put, per 10 m", "blocking_contacts_per_10m", ".2f"),
         *((label, CONTACT_STEPS[kind], "d") for kind, label in _CONTACT_LABELS.items()),
         ("the same once per encounter (a contact going on into the next step: once), per 10 m",
          "blocking_encounters_per_10m", ".2f"),
         ("contacts with objects that stayed put, per 10 m along the patrol (of progress: going back and forth "
          "adds to the distance driven, not to this)", "blocking_contacts_per_10m_along", ".2f"),
         ("wall contacts", "wall_contacts", "d"),
         ("stalls (share of the steps)", "stall_share", ".1%"),
         ("random turns (share of the steps)", "random_turn_share", ".1%"),
         ("of them, where the physics afforded a way (the same rule given perfect perception chose a "
          "behaviour there; share of the steps)", "random_turn_with_a_way_share", ".1%"),
         ("of them (all), hemmed in: turns judged by the physics that found no clean way, to either side, "
          "backing off first or not", "random_turns_hemmed_in", "d"),
         ("retraces, back along the behaviour before where nothing was worth doing (share of the steps)",
          "retrace_share", ".1%"),
         ("objects pushed out of the way", "pushed", "d"),
         ("rooms stuck in at the end", "stuck", "d"),
         ("distance driven (m)", "distance_m", ".0f")]


def evaluation_table(results: dict[str, Any]) -> str:
    """The README's evaluation block: the policies pooled over the rooms, then how the goals stand."""
    pool = results["pooled"]
    names = [p for p in results["policies"] if p in pool]
    lines = [f"| {len(results['seeds'])} rooms x {results['steps']} steps, pooled | "
             + " | ".join(TITLES.get(n, n) for n in names) + " |",
             "| --- |" + " --- |" * len(names)]
    per_room = {n: _runs(results, n) for n in names}
    for label, key, fmt in _ROWS:
        # A ratio results did not pool (made before it was reported) is pooled from their rooms.
        value = {n: pool[n][key] if key in pool[n] else pooled_ratio(per_room[n], key) if key in RATIOS else None
                 for n in names}
        if all(v is None for v in value.values()):  # encounters: not in results made before they were counted
            continue
        cells = [_with_error(value[n], standard_error(per_room[n], key) if key in RATIOS else None, fmt)
                 for n in names]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    g = results.get("goals", {})
    lines.append("")
    parts = [f"never stuck: {'yes' if g.get('never_stuck') else 'no'}",
             f"stalls {_f(g.get('stall_share'), '.1%')} of the steps (goal at most {GOALS['max_stall_share']:.0%})",
             f"random turns {_f(g.get('random_turn_share'), '.1%')} (goal at most "
             f"{GOALS['max_random_turn_share']:.0%}; their side "
             + _TURN_SIDE_WORDS.get(turn_side_of(results), "at random") + ")"]
    if "retrace_share" in results["pooled"].get("learned", {}):
        parts.append(f"retraces {results['pooled']['learned']['retrace_share']:.1%} (not counted as random turns: "
                     "each drives the behaviour before back along the way it came)")
    if "rooms_with_contacts_at_most_baseline" in g:
        along = _rooms_at_most_baseline(results, "learned", "blocking_contacts_per_10m_along") or (0,)
        counts = [f"per 10 m along the patrol: in {along[0]}"]
        if "rooms_with_encounters_at_most_baseline" in g:
            counts.insert(0, f"once per encounter: in {g['rooms_with_encounters_at_most_baseline']}")
        parts.append(f"contacts per 10 m at most the baseline's in {g['rooms_with_contacts_at_most_baseline']} of "
                     f"{len(results['seeds'])} rooms ({'; '.join(counts)})"
                     + f", pushing {'more' if g.get('pushes_more') else 'no more'} objects than it"
                     + ("; the oracle's contacts at most the baseline's in {} of {}".format(*oracle_rooms)
                        if (oracle_rooms := _rooms_at_most_baseline(results, "oracle")) is not None else ""))
    if "share_of_oracle_progress" in g:
        parts.append(f"progress {g['share_of_oracle_progress']:.0%} of the oracle's (goal at least "
                     f"{GOALS['min_oracle_share']:.0%})")
    learned = _runs(results, "learned")
    if learned and not results.get("clean_networks") and not any(r.get("clean_models") for r in learned):
        parts.append("the model holds no clean models (learned from a store without blocking_contact), so the rule "
                     "counted every behaviour as clean")
    m = results.get("machine") or {}
    seeds = results["seeds"]
    where = (f"rooms cluttered_room({seeds[0]}) to ({seeds[-1]})" if _consecutive(seeds)
             else f"rooms of seeds {', '.join(map(str, seeds))}")
    reused = results.get("reused")
    ran = [p for p in results["policies"] if not reused or p not in reused["policies"]]
    model = results.get("model")
    goals = "; ".join(parts)
    lines.append("± one standard error over the rooms (the rooms are the sample, each a run of its own): two "
                 "figures less than about two standard errors apart are not told apart by these rooms.")
    lines.append("")
    nets = results.get("networks")
    clean = (f"its {results['clean_networks']['count']} clean network(s) (`{nets}`'s clean/)"
             if results.get("clean_networks") else f"the clean models of `{model}`")
    drives = (f"The learned policy perceives success through the grid networks of `{nets}` and staying clean through "
              f"{clean}. " if nets else f"The learned policy drives with the model `{model}`. ")
    lines.append((drives if model else "")
                 + goals[0].upper() + goals[1:] + f". {where.capitalize()}; {results['seconds'] / 60:.1f} min for "
                 f"{', '.join(ran)} on {results['workers']} worker processes"
                 + (f" of an {m['cpu']} ({m['date']})" if m else "")
                 + (f"; the runs of {' and '.join(reused['policies'])}, which do not read the model, taken from the "
                    f"evaluation of {(reused.get('machine') or {}).get('date', 'before')} "
                    f"({reused['seconds'] / 60:.1f} min for all three then)" if reused else "") + ".")
    return "\n".join(lines)


#: How the evaluation's sentence names each side rule of the random turns (navigator.TURN_SIDES).
_TURN_SIDE_WORDS = {"perceived": "towards what the policy perceived as most open", "random": "at random",
                    "physics": "judged by the physics, backing off first where both sides touch (a ceiling: no "
                               "robot perceives that)"}


def _rooms(seeds: Sequence[int]) -> str:
    return f"{seeds[0]}-{seeds[-1]}" if _consecutive(seeds) else ", ".join(map(str, seeds))


def tuning_table(runs: Sequence[dict[str, Any]]) -> str:
    """The README's tuning block: each evaluation on tuning rooms, one row per model, policy and
    preferences, pooled over its rooms (the learned policy's model and preferences were chosen from
    these)."""
    lines = ["| rooms | model | policy | failure cost (m) | least P(success) | random turn's cost (m) | "
             "random turns' side | learns online | retraces | m along the patrol per step | contacts with what "
             "stayed put per 10 m | the same per 10 m along the patrol | of them, in the navigator's own moves | "
             "stalls | random turns | retraces (share of the steps) | pushed | stuck |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- "
             "| --- |"]
    rows, along = [], "blocking_contacts_per_10m_along"  # pooled from the rooms of results that did not pool it
    for r in runs:
        pref = preferences_of(r)
        for p in r["policies"]:
            learned, rule = p == "learned", p != "baseline"  # the oracle runs the rule too
            nets = r.get("networks") if learned else None
            model = str(r.get("model", "")) + (f"` + networks `{nets}" if nets else "") if learned else ""
            model += f"` + clean networks `{nets}/clean" if learned and nets and r.get("clean_networks") else ""
            rows.append((r["seeds"], r["steps"], p != "learned", model, p,
                         pref["failure_cost"] if learned else -1.0, pref["min_success"] if learned else -1.0,
                         pref["turn_cost"] if rule else -1.0,
                         turn_side_of(r), ("yes" if r.get("online", True) else "no") if learned else "-",
                         "yes" if retraces_of(r) else "no",
                         q if along in (q := r["pooled"][p]) else {**q, along: pooled_ratio(_runs(r, p), along)}))
    for seeds, steps, _, model, p, cost, least, turn, side, online, back, q in sorted(rows, key=lambda t: t[:11]):
        lines.append(f"| {_rooms(seeds)} ({steps} steps) | {f'`{model}`' if model else '-'} | {TITLES.get(p, p)} | "
                     f"{_f(cost if cost >= 0 else None, 'g')} | {_f(least if least >= 0 else None, 'g')} | "
                     f"{_f(turn if turn >= 0 else None, 'g')} | {side} | {online} | {back} | "
                     f"{q['along_per_step_m']:.3f} | {q['blocking_contacts_per_10m']:.2f} | "
                     f"{_f(q['blocking_contacts_per_10m_along'], '.2f')} | {_own_moves(q)} | {q['stall_share']:.1%} | "
                     f"{q['random_turn_share']:.1%} | {_f(q.get('retrace_share'), '.1%')} | {q['pushed']} | "
                     f"{q['stuck']} |")
    return "\n".join(lines)


def _own_moves(pool: dict[str, Any]) -> str:
    """The share of a policy's contacts with what stayed put made in the navigator's own moves
    (random turns, turns towards the heading, backing off, retracing), where no perception of the behaviours
    rates them; "-" for runs made before contacts were counted by step."""
    if CONTACT_STEPS["behaviour"] not in pool or not pool["blocking_contacts"]:
        return "-"
    own = sum(pool.get(key, 0) for kind, key in CONTACT_STEPS.items() if kind != "behaviour")  # none retraced before
    return f"{own / pool['blocking_contacts']:.0%}"


def models_table(runs: Sequence[tuple[str, dict[str, Any]]]) -> str:
    """The learned policy of each model on the same rooms, one row per (model label, evaluation
    results), each pooled over its rooms beside how many rooms its contacts stayed at most the
    baseline's: the figures that decided (or did not) which model the evaluation drives with."""
    lines = ["| rooms | model | learns online | failure cost (m) | random turn's cost (m) | retraces | m along the "
             "patrol per step | of the oracle's | contacts with what stayed put per 10 m | rooms with contacts at "
             "most the baseline's | stalls | random turns | pushed | stuck |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for label, r in runs:
        q, g = r["pooled"]["learned"], r.get("goals", {})
        oracle = g.get("share_of_oracle_progress")
        rooms = _rooms(r["seeds"]) if _consecutive(r["seeds"]) else f"{len(r['seeds'])} drawn at run time"
        along = _with_error(q["along_per_step_m"], standard_error(_runs(r, "learned"), "along_per_step_m"), ".3f")
        online = "yes" if r.get("online", True) else "no"
        pref = preferences_of(r)
        lines.append(f"| {rooms} ({r['steps']} steps) | {label} | {online} | {pref['failure_cost']:g} | "
                     f"{pref['turn_cost']:g} | {'yes' if retraces_of(r) else 'no'} | {along} | "
                     f"{_f(oracle, '.0%')} | {q['blocking_contacts_per_10m']:.2f} | "
                     f"{g.get('rooms_with_contacts_at_most_baseline', '-')} of {len(r['seeds'])} | "
                     f"{q['stall_share']:.1%} | {q['random_turn_share']:.1%} | {q['pushed']} | {q['stuck']} |")
    return "\n".join(lines)


def _rooms_at_most_baseline(results: dict[str, Any], policy: str,
                            key: str = "blocking_contacts_per_10m") -> tuple[int, int] | None:
    """In how many of the rooms both ran ``policy``'s contacts per 10 m with what stayed put (or
    ``key``, another of RATIOS, from each room's metrics) were at most the baseline's (the goal's
    count, for a policy or a figure it does not name), and of how many; None when no room has both."""
    rooms = [by for by in results["rooms"].values() if policy in by and "baseline" in by]
    if not rooms:
        return None

    def figure(m: dict[str, Any]) -> float:
        value = m[key] if key in m else pooled_ratio([m], key)
        return math.inf if value is None else value  # no progress: no figure to beat

    return sum(figure(by[policy]) <= figure(by["baseline"]) for by in rooms), len(rooms)


def _runs(results: dict[str, Any], policy: str) -> list[dict[str, Any]]:
    """A policy's metrics in each room of an evaluation's results that it ran in."""
    return [by[policy] for by in results["rooms"].values() if policy in by]


def headline_rows(results: dict[str, Any]) -> list[tuple[str, str, str]]:
    """The README headline's rows of an evaluation (afford.docs): progress, contacts and the steps
    spent going nowhere (random turns, retraces) of the learned policy, the baseline and the oracle,
    each as (what, afford's figure, the thesis's)."""
    pool, n_rooms = results["pooled"], len(results["seeds"])
    names = ("learned", "baseline", "oracle")
    encounters = all("blocking_encounters_per_10m" in pool[p] for p in names)

    def trio(key: str, fmt: str) -> str:
        return " / ".join(format(pool[p][key], fmt) for p in names)

    rows = [(f"{n_rooms} rooms never seen, m along the patrol per step: learned (model `{results['model']}`"
             f"{', success from its grid network' if results.get('networks') else ''}) / obstacle avoider / oracle",
             trio("along_per_step_m", ".3f"), "one room (Figure 6.13)"),
            ("contacts with what did not move, once per encounter, per 10 m: learned / obstacle avoider / oracle"
             if encounters else "contacts with what did not move, per 10 m: learned / obstacle avoider / oracle",
             trio("blocking_encounters_per_10m" if encounters else "blocking_contacts_per_10m", ".2f"), "-"),
            ("random turns (nothing worth doing): learned (of them, where the physics afforded a way) / obstacle "
             "avoider / oracle", " / ".join(f"{pool[p]['random_turn_share']:.1%}" + (
                 f" ({pool[p]['random_turn_with_a_way_share']:.1%})" if "random_turn_with_a_way_share" in pool[p]
                 else "") for p in names), "-")]
    if all("retrace_share" in pool[p] for p in names):
        rows.append(("retraces (nothing worth doing just after a clean behaviour: driven back the way it came): "
                     "learned / obstacle avoider / oracle", trio("retrace_share", ".1%"), "-"))
    return rows
