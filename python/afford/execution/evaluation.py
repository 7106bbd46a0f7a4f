"""An evaluation that no single room can flatter (``afford evaluate``): a policy driven through many
rooms drawn by :func:`afford.execution.rooms.cluttered_room`, on a patrol along each room, side by
side with the obstacle-avoidance baseline and with the oracle (the same rule given perfect
perception), every run from the same start with the same seed.

The runs are independent, so they go on worker processes (``workers``), each building its own
world from the room's seed; a run returns plain data (metrics, its path, where the objects ended),
which is what the results file and the pictures need. The per-room and pooled figures are ratios
of physics-decided counts: metres along the heading per step, contacts with touched objects that
stayed put per 10 m driven, wall contacts, stalls, random turns, objects pushed out of the way.
"""

from __future__ import annotations

import math
import os
import secrets
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from afford._core import Behaviour, Robot, Shortcuts, World
from afford.execution.navigation_run import Step
from afford.execution.network_policy import (
    NetworkPolicy,
    load_clean_networks,
    load_networks,
    model_networks,
    network_policy,
)
from afford.execution.policies import Decision, OraclePolicy, Policy, Preferences, twin_of
from afford.execution.room_run import CONTACT_STEPS as CONTACT_STEPS
from afford.execution.room_run import GOALS as GOALS
from afford.execution.room_run import RoomRun as RoomRun
from afford.execution.room_run import preferences_of, retraces_of, turn_side_of

#: The rooms of the committed evaluation: cluttered_room(seed) for these seeds. None is the shipped
#: room's (seed 0), none is used by a test, and none was used to choose the policy's preferences.
EVALUATION_SEEDS: tuple[int, ...] = tuple(range(1001, 1021))
#: The rooms the expected-progress rule's preferences were chosen on (afford evaluate --seeds 2001-2010).
TUNING_SEEDS: tuple[int, ...] = tuple(range(2001, 2011))
#: The policies an evaluation drives, in the order the reports show them.
POLICIES: tuple[str, ...] = ("learned", "baseline", "oracle")
#: What the evaluation's rooms are: cluttered_room's defaults (8 m x 5 m, 40 objects).
ROOM_LENGTH_M = 8.0
#: Where a patrol turns: this far (m) before each end wall.
PATROL_MARGIN_M = 1.2
#: How an evaluation's random turns choose their side (afford.execution.navigator.TURN_SIDES): at
#: random, the thesis's. "perceived" was tried on 30 tuning rooms (TUNING_SEEDS and 2011-2030, the
#: execution page's tuning table) and told apart from it by none of its figures, so the default stays.
TURN_SIDE = "random"
#: Whether the learned policy learns online in an evaluation (AffordancePolicy's and NetworkPolicy's
#: ``online``): off. On the 30 tuning rooms (TUNING_SEEDS and 2011-2030, the tuning table's rows
#: with "learns online" no and yes) the corrections after each mistake made the robot shy of scenes
#: like it, near walls above all: with them it went less far, turned at random about twice as often
#: and touched more of what stayed put, in both sets of rooms.
ONLINE = False
#: Whether the navigator retraces (Navigator's ``retrace``) where nothing is worth doing right after a
#: clean behaviour, for every policy alike: off, the thesis's random turn. On the 30 tuning rooms (the
#: tuning table's rows "retraces" yes and no) it halved the oracle's and the baseline's contacts per
#: step but spared the learned policy's (made mostly by its chosen behaviours) about a tenth, with less
#: progress; and a retrace adds distance driven, not progress (the execution page's account).
RETRACE = False


def navigation_shortcuts() -> Shortcuts:
    """The physics shortcuts of every evaluation step: objects at rest sleep until touched, and a
    behaviour ends once the robot has stalled against something (both checked against the full
    simulation by afford bench explore); nothing that would leave the robot elsewhere."""
    s = Shortcuts()
    s.sleep_objects = True
    s.stop_when_stalled = True
    return s


def random_seeds(n: int) -> list[int]:
    """``n`` distinct room seeds drawn now (from the operating system's randomness), in
    [1,000,000, 2^31): rooms that neither the committed evaluation, the tuning nor a test used."""
    out: set[int] = set()
    while len(out) < n:
        out.add(1_000_000 + secrets.randbelow(2**31 - 1_000_000))
    return sorted(out)


class JudgedPolicy:
    """A policy whose "nothing worth doing" the physics judges: when ``policy`` chooses nothing (so
    the navigator turns at random), the oracle is asked the same question in a twin of ``world``
    (built from its spec and put in its state: every behaviour tried there and undone), and the
    decision keeps its answer (Decision.judged, Decision.physics). A run then tells the random
    turns that better perception would have spared from those the rule takes with perfect
    perception too. The world the robot drives in is never touched (World.restore_state puts its
    bodies back bit for bit, but not everything the simulator keeps: trials undone in it made
    some runs drift apart), so a judged run is the unjudged run."""

    def __init__(self, policy: Policy, world: World, preferences: Preferences | None = None) -> None:
        self.policy, self.world, self.preferences, self.name = policy, world, preferences, policy.name

    def choose(self, robot: Robot, ranked: Sequence[Behaviour], seed: int, heading: float | None = None) -> Decision:
        d = self.policy.choose(robot, ranked, seed, heading)
        if d.behaviour is None:
            twin = twin_of(self.world)
            d.judged = True
            d.physics = OraclePolicy(twin, self.preferences).choose(twin.robot, ranked, seed, heading).behaviour
        return d

    def learn(self, behaviour: str, succeeded: bool, clean: bool | None = None) -> bool:
        return self.policy.learn(behaviour, succeeded, clean)


def judged_turns(steps: Sequence[Step]) -> dict[str, int]:
    """Of a run's random turns, how many the physics judged and how many of those it would have
    spared (the rule given perfect perception chose a behaviour there): {} when none was judged."""
    turns = [s for s in steps if s.random_turn and s.decision.judged]
    return {"random_turns_judged": len(turns), "random_turns_with_a_way": sum(s.decision.physics is not None
                                                                            for s in turns)} if turns else {}


def contacts_by_step(steps: Sequence[Step]) -> dict[str, int]:
    """A run's contacts with objects that stayed put (Step.stayed), by the kind of step that made
    them (CONTACT_STEPS): where perception of the behaviours can spare them, and where it cannot."""
    out = dict.fromkeys(CONTACT_STEPS.values(), 0)
    for s in steps:
        out[CONTACT_STEPS.get(s.behaviour, CONTACT_STEPS["behaviour"])] += len(s.stayed)
    return out


def run_room(model: str, seed: int, policy: str, steps: int, nav_seed: int = 0,
             preferences: dict[str, float] | None = None, online: bool = ONLINE,
             turn_side: str = TURN_SIDE, networks: str | None = None, retrace: bool = RETRACE) -> RoomRun:
    """``policy`` ("learned", "baseline" or "oracle") for ``steps`` steps through cluttered_room(seed)
    on a patrol; the learned policy and the oracle back off after a stall, the baseline never stalls.
    The learned policy's random turns are judged by the physics (JudgedPolicy).
    ``turn_side``: how a random turn chooses its side (Navigator's; "physics", a ceiling, judges
    the learned policy's and the oracle's turns, never the baseline's). ``networks``: a folder of grid
    networks (afford bench network --out) from which the learned policy perceives success instead of
    the model's SVMs, and staying clean from the folder's clean/ networks when it has them, else from
    the model's clean models (network_policy). ``retrace``: whether the navigator retraces where
    nothing is worth doing (Navigator's), whatever the policy.

    Why so many parameters: run_room is one job of evaluate, whose options it carries."""
    import time

    from afford.execution.motivation import Patrol
    from afford.execution.navigator import BACK_OFF_M, Navigator
    from afford.execution.policies import AffordancePolicy, ObstacleAvoidance, Preferences
    from afford.execution.rooms import cluttered_room
    from afford.learning import AffordanceModel

    if policy not in POLICIES:
        raise ValueError(f"policy must be one of {', '.join(POLICIES)}, got {policy!r}")
    t = time.perf_counter()
    world = World(cluttered_room(seed))
    pref = Preferences(**(preferences or {}))
    chosen: Policy
    learned: AffordancePolicy | NetworkPolicy | None = None
    if policy == "learned":
        svms = AffordanceModel.load(model)
        learned = (network_policy(networks, svms, online=online, preferences=pref)
                   if networks is not None else AffordancePolicy(svms, online=online, preferences=pref))
        chosen = JudgedPolicy(learned, world, pref)
    elif policy == "oracle":
        chosen = OraclePolicy(world, pref)
    else:
        chosen = ObstacleAvoidance()
    patrol = Patrol.of_room(ROOM_LENGTH_M, PATROL_MARGIN_M)
    # The baseline is the hand-written avoider: its turns are never judged by the physics.
    nav = Navigator(world, chosen, patrol, seed=nav_seed,
                    back_off_m=0.0 if policy == "baseline" else BACK_OFF_M, turn_around=True,
                    shortcuts=navigation_shortcuts(), retrace=retrace,
                    turn_side="random" if policy == "baseline" and turn_side == "physics" else turn_side)
    run = nav.navigate(steps)
    metrics = {**run.metrics(), **judged_turns(run.steps), **contacts_by_step(run.steps)}
    metrics["reversals"] = patrol.reversals
    metrics["clean_models"] = len(learned.clean if isinstance(learned, NetworkPolicy) else learned.model.clean
                                  ) if learned is not None else None
    end = run.steps[-1].object_poses if run.steps else {}
    return RoomRun(seed=seed, policy=policy, metrics=metrics, path=run.path().tolist(), events=run.events(),
                   end_poses={n: [*p.position, *p.orientation] for n, p in end.items()},
                   seconds=time.perf_counter() - t)


def pooled(runs: Sequence[RoomRun]) -> dict[str, Any]:
    """One policy's runs pooled: sums over the rooms, then the ratios of the sums."""
    steps = sum(r.metrics["steps"] for r in runs)
    distance = sum(r.metrics["distance_m"] for r in runs)
    total = {k: sum(r.metrics[k] for r in runs) for k in ("along_m", "stalls", "random_turns", "turn_arounds",
                                                          "blocking_contacts", "wall_contacts", "pushed",
                                                          "back_offs")}
    if runs and all("retraces" in r.metrics for r in runs):  # runs made since retraces are counted
        total["retraces"] = sum(r.metrics["retraces"] for r in runs)
    # Encounters (NavigationRun.blocking_encounters), in runs that count them (runs made before
    # they were counted, and reused, do not).
    # The random turns the physics judged, in runs that judge them (the learned policy's).
    if runs and all("random_turns_judged" in r.metrics or not r.metrics["random_turns"] for r in runs):
        for k in ("random_turns_judged", "random_turns_with_a_way"):
            total[k] = sum(r.metrics.get(k, 0) for r in runs)
        total["random_turn_with_a_way_share"] = total["random_turns_with_a_way"] / steps if steps else 0.0
    if runs and all("random_turns_hemmed_in" in r.metrics for r in runs):  # runs whose turns the physics judged
        total["random_turns_hemmed_in"] = sum(r.metrics["random_turns_hemmed_in"] for r in runs)
    if runs and all(k in r.metrics for r in runs for k in CONTACT_STEPS.values()):  # runs made since they are counted
        total.update({k: sum(r.metrics[k] for r in runs) for k in CONTACT_STEPS.values()})
    if runs and all("blocking_encounters" in r.metrics for r in runs):
        encounters = sum(r.metrics["blocking_encounters"] for r in runs)
        total["blocking_encounters"] = encounters
        total["blocking_encounters_per_10m"] = 10 * encounters / distance if distance else 0.0
    return {"rooms": len(runs), "steps": steps, "distance_m": distance, **total,
            "along_per_step_m": total["along_m"] / steps if steps else 0.0,
            "blocking_contacts_per_10m": 10 * total["blocking_contacts"] / distance if distance else 0.0,
            # Per 10 m of progress along the motivation: going back and forth adds to the distance, not to this.
            "blocking_contacts_per_10m_along": (10 * total["blocking_contacts"] / total["along_m"]
                                                if total["along_m"] > 0 else None),
            "stall_share": total["stalls"] / steps if steps else 0.0,
            "random_turn_share": total["random_turns"] / steps if steps else 0.0,
            **({"retrace_share": total["retraces"] / steps if steps else 0.0} if "retraces" in total else {}),
            "stuck": sum(bool(r.metrics["stuck"]) for r in runs)}


def goals(per_room: dict[str, dict[str, RoomRun]], pool: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """How the learned policy meets the goals, beside the baseline and the oracle."""
    learned, base, oracle = pool.get("learned"), pool.get("baseline"), pool.get("oracle")
    out: dict[str, Any] = {}
    if learned is None:
        return out
    rooms = [r for r in per_room.values() if "learned" in r]
    out["never_stuck"] = learned["stuck"] == 0
    out["max_room_stall_share"] = max(r["learned"].metrics["stalls"] / max(1, r["learned"].metrics["steps"])
                                      for r in rooms)
    out["stall_share"] = learned["stall_share"]
    out["stalls_met"] = learned["stall_share"] <= GOALS["max_stall_share"]
    out["random_turn_share"] = learned["random_turn_share"]
    out["random_turns_met"] = learned["random_turn_share"] <= GOALS["max_random_turn_share"]
    if base is not None:
        def at_most_baseline(per_10m: str) -> tuple[int, bool]:
            """Rooms where the learned policy's rate is at most the baseline's, and whether the goal
            is met: pooled at most the baseline's, in enough rooms, pushing more."""
            fewer = sum(r["learned"].metrics[per_10m] <= r["baseline"].metrics[per_10m] for r in rooms
                        if "baseline" in r)
            return fewer, (learned[per_10m] <= base[per_10m] and learned["pushed"] > base["pushed"]
                           and fewer >= math.ceil(GOALS["min_rooms_with_fewer_contacts"] * len(rooms)))

        out["rooms_with_contacts_at_most_baseline"], out["contacts_met"] = at_most_baseline(
            "blocking_contacts_per_10m")
        out["pushes_more"] = learned["pushed"] > base["pushed"]
        if "blocking_encounters_per_10m" in learned and "blocking_encounters_per_10m" in base:
            out["rooms_with_encounters_at_most_baseline"], out["encounters_met"] = at_most_baseline(
                "blocking_encounters_per_10m")
        out["beats_baseline_progress"] = learned["along_per_step_m"] > base["along_per_step_m"]
    if oracle is not None and oracle["along_per_step_m"] > 0:
        out["share_of_oracle_progress"] = learned["along_per_step_m"] / oracle["along_per_step_m"]
        out["oracle_met"] = out["share_of_oracle_progress"] >= GOALS["min_oracle_share"]
    return out


def evaluate(model: str | Path, seeds: Sequence[int], steps: int, out: str | Path | None = None,
             policies: Sequence[str] = POLICIES, workers: int | None = None, progress: bool = True,
             pictures: bool = True, preferences: dict[str, float] | None = None, online: bool = ONLINE,
             label: str = "committed", reuse: dict[str, Any] | None = None,
             turn_side: str = TURN_SIDE, networks: str | Path | None = "model",
             retrace: bool = RETRACE) -> dict[str, Any]:
    """``afford evaluate``: every policy through every room (``steps`` steps each) on ``workers``
    processes (default: every core) with a progress bar; per room and pooled metrics, the goals,
    and with ``out`` results.json and (with ``pictures``) room-SEED.png, the policies side by side.

    ``reuse``: the results of an earlier evaluation of the same rooms, steps and afford version
    (and, for the oracle's runs, preferences), whose runs of the policies that do not read the
    model (the baseline, the oracle) and are not in ``policies`` are taken as they are instead of
    being run again (they are the same runs: every run is a function of its room, its seed and
    the code). Their pictures
    are not redrawn (the results keep no paths); ``results["reused"]`` names where they came from.
    The baseline's runs are the same whatever ``turn_side`` (its answers carry no chances, and
    the physics never judges its turns), the oracle's are not (results of before ``turn_side`` was
    recorded turned at random).

    ``turn_side``: how the random turns of the learned policy and the oracle choose their side
    (afford.execution.navigator.TURN_SIDES; default TURN_SIDE). "physics" is a ceiling: what
    perfect perception of the navigator's own turns would give each.

    ``retrace``: whether the navigator drives the last behaviour back where nothing is worth doing
    right after it (Navigator's ``retrace``; default RETRACE), for every policy alike. Runs are
    reused only from results of the same setting (results made before it was recorded did not
    retrace).

    ``networks``: a folder of grid networks the learned policy perceives success from
    (NetworkPolicy), with the model's clean models; "model" (the default): the model's own
    networks/ when it has some (the shipped ``complex`` has), else its SVMs; None: its SVMs. The
    results name the networks.

    Why so many parameters: each is an option of ``afford evaluate`` with a default, independent of
    the others, given by name (a notebook sets the two or three it changes).

    Raises
    ------
    ValueError
        For no seeds, repeated seeds, an unknown policy or turn side, or steps outside 1 .. 100,000;
        for runs to reuse of other rooms, steps or afford version, of the learned
        policy, of another retrace setting, or of the oracle with other preferences or another turn side.
    """
    import json
    import time

    import afford
    from afford.learning import AffordanceModel
    from afford.resources import machine

    seeds = [int(s) for s in seeds]
    if not seeds or len(set(seeds)) != len(seeds):
        raise ValueError(f"an evaluation needs distinct room seeds, got {seeds}")
    unknown = [p for p in policies if p not in POLICIES]
    if unknown or not policies:
        raise ValueError(f"policies must be some of {', '.join(POLICIES)}, got {list(policies)}")
    if not 1 <= steps <= 100_000:
        raise ValueError(f"steps must be 1 .. 100,000, got {steps}")
    resolved = str(AffordanceModel.resolve(model))
    AffordanceModel.load(resolved)  # a bad model is named now, not inside a worker
    if networks == "model":
        networks = str(model) if model_networks(resolved) is not None else None
    chosen_preferences = _preferences_json(preferences)  # refused now, not inside a worker
    from afford.execution.navigator import check_turn_side

    check_turn_side(turn_side)  # refused now, not inside a worker
    reused = _reusable(reuse, seeds, steps, chosen_preferences, policies, turn_side, retrace)
    clean_networks: list[Any] = []
    if networks is not None:
        load_networks(networks)  # a bad network is named now, not inside a worker
        clean_networks = load_clean_networks(networks)
        networks = str(networks)
    jobs = [(resolved, seed, p, steps, 0, chosen_preferences, online, turn_side, networks, retrace) for seed in seeds
            for p in policies]
    n_workers = max(1, min(workers or os.cpu_count() or 1, len(jobs)))
    t = time.perf_counter()
    runs = _run_rooms(jobs, n_workers, progress,
                      f"evaluate: {len(seeds)} rooms x {len(policies)} policies x {steps} steps")
    seconds = time.perf_counter() - t
    ran = list(policies)
    policies = [p for p in POLICIES if p in ran or p in reused["policies"]]
    runs += [RoomRun(seed, p, {k: v for k, v in reuse["rooms"][str(seed)][p].items() if k != "seconds"},
                     seconds=reuse["rooms"][str(seed)][p].get("seconds", 0.0))
             for seed in seeds for p in reused["policies"]] if reuse is not None else []
    per_room: dict[str, dict[str, RoomRun]] = {}
    for r in sorted(runs, key=lambda r: (seeds.index(r.seed), policies.index(r.policy))):
        per_room.setdefault(str(r.seed), {})[r.policy] = r
    pool_of = {p: pooled([r for r in runs if r.policy == p]) for p in policies}
    results: dict[str, Any] = {
        "schema": "afford.evaluation", "schema_version": 1, "label": label, "model": str(model),
        **({"networks": networks} if networks is not None else {}),
        # Where P(clean) came from: the networks' clean/ ensemble (its size and training trials), or the SVMs.
        **({"clean_networks": {"count": len(clean_networks), "trials": clean_networks[0].info.get("trials")}}
           if clean_networks else {}), "steps": steps,
        "afford_version": afford.__version__, "seeds": seeds, "policies": list(policies), "room": ROOM,
        "preferences": chosen_preferences, "online": online, "turn_side": turn_side, "retrace": retrace,
        "seconds": seconds, "workers": n_workers, "machine": machine(), "goals_set": GOALS, "pooled": pool_of,
        "goals": goals(per_room, pool_of),
        "rooms": {seed: {p: {**r.metrics, "seconds": r.seconds} for p, r in by.items()}
                  for seed, by in per_room.items()}}
    if reused["policies"]:
        results["reused"] = reused
    if out is not None:
        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "results.json").write_text(json.dumps(results, indent=1) + "\n")
        if pictures:
            from afford.report.evaluation import save_room

            for seed, by in per_room.items():
                save_room(folder / f"room-{seed}.png", int(seed), [by[p] for p in ran])
    return results


def _run_rooms(jobs: Sequence[tuple[Any, ...]], workers: int, progress: bool, desc: str) -> list[RoomRun]:
    """run_room of every job, on ``workers`` processes (1: in this one), with a progress bar."""
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from tqdm import tqdm

    runs: list[RoomRun] = []
    bar = tqdm(total=len(jobs), desc=desc, unit="run", disable=not progress)
    if workers == 1:
        for job in jobs:
            runs.append(run_room(*job))
            bar.update(1)
    else:
        from afford.resources import die_with_parent

        with ProcessPoolExecutor(max_workers=workers, initializer=die_with_parent, initargs=(os.getpid(),)) as pool:
            futures = [pool.submit(run_room, *job) for job in jobs]
            try:
                for f in as_completed(futures):
                    runs.append(f.result())
                    bar.update(1)
            except BaseException:  # a failed run (or Ctrl-C) ends the evaluation now, not after the rest
                pool.shutdown(wait=False, cancel_futures=True)
                raise
    bar.close()
    return runs


#: The rooms an evaluation drives through, as its results record them.
ROOM = {"generator": "afford.execution.rooms.cluttered_room", "length_m": ROOM_LENGTH_M,
        "patrol_margin_m": PATROL_MARGIN_M}
#: The policies whose runs do not read the model, and so may be reused from an earlier evaluation.
MODEL_FREE = ("baseline", "oracle")


def _reusable(reuse: dict[str, Any] | None, seeds: Sequence[int], steps: int, preferences: dict[str, float],
              policies: Sequence[str], turn_side: str = TURN_SIDE, retrace: bool = RETRACE) -> dict[str, Any]:
    """What evaluate takes from ``reuse``: its runs of the model-free policies not run now, checked
    to be of the same rooms, steps, afford version and retrace setting (results that do not record
    one did not retrace), and the oracle's of the same preferences and turn side (results that do
    not record one turned at random; the baseline reads neither).
    Online learning is the learned policy's alone (the baseline and the oracle learn nothing), so
    it need not match."""
    import afford

    if reuse is None:
        return {"policies": []}
    if not isinstance(reuse, dict) or reuse.get("schema") != "afford.evaluation":
        raise ValueError("the runs to reuse must be an afford evaluate results.json (schema afford.evaluation)")
    take = [p for p in reuse.get("policies", []) if p not in policies]
    if any(p not in MODEL_FREE for p in take):
        raise ValueError(f"only the runs of {', '.join(MODEL_FREE)} can be reused (they do not read the model); name "
                         f"the others in the policies: {', '.join(p for p in take if p not in MODEL_FREE)}")
    # The oracle runs the rule, so its runs carry the preferences and turn sides; the baseline reads neither.
    differ = [what for what, mine, theirs in [
        ("steps", steps, reuse.get("steps")), ("room", ROOM, reuse.get("room")),
        ("afford version", afford.__version__, reuse.get("afford_version", afford.__version__)),
        ("retraces", retrace, retraces_of(reuse)),
        *([("the oracle's preferences", preferences, preferences_of(reuse)),
           ("the oracle's turn sides", turn_side, turn_side_of(reuse))] if "oracle" in take else [])]
        if mine != theirs]
    missing = [s for s in seeds if any(p not in (reuse.get("rooms") or {}).get(str(s), {}) for p in take)]
    if differ or missing:
        raise ValueError("the runs to reuse are not of this evaluation: "
                         + ", ".join(differ + ([f"rooms {missing[:3]}{' ...' if len(missing) > 3 else ''} missing"]
                                               if missing else [])) + " differ")
    return {"policies": take, "label": reuse.get("label"), "seconds": reuse.get("seconds"),
            "turn_side": turn_side_of(reuse),
            "machine": reuse.get("machine"), "model": reuse.get("model")}


def _preferences_json(preferences: dict[str, float] | None) -> dict[str, float]:
    """The preferences the policies will use, checked as they would check them (ValueError)."""
    from afford.execution.policies import Preferences

    try:
        return asdict(Preferences(**(preferences or {})))
    except TypeError as e:
        raise ValueError(f"preferences: {e}") from None

