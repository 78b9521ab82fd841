"""Random problems of the IPC 2002 RoversNumeric kind for
``domains/rovers-like.pddl`` (issue 24: an energy level built up over
several steps before the goal action).

A problem is built from one ``numpy.random.Generator``: each rover drives
over a road map of its own (a random spanning tree of the waypoints plus a
few random edges, both ways), every road is in line of sight (``visible``)
and so are a few more pairs; soil and rock samples lie at random waypoints,
each objective is seen from one to three waypoints, each camera supports a
random set of modes and is calibrated on a random objective.  The goal asks
for soil and rock data from some of the sampled waypoints and images of
some objectives in modes that a camera supports, each sent to the lander.
Rovers start with 20-60 energy units and recharge 20 at a time in the sun,
only while at most 80, so a long drive waits for several recharges.

Solvable by construction: a **witness plan** does the goals one after the
other with a rover that can, driving the shortest roads and recharging at
the nearest sunny waypoint whenever the energy left would not bring it
back to one; where it cannot (a target too far from every sunny
waypoint), another waypoint is put in the sun and the witness is made
again, so in the end it always succeeds (every waypoint in the sun at the
worst).  :func:`witness_plan` writes it.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from planner.experiments.depots import check_count

MODES = ("colour", "high_res", "low_res")
#: the domain's energy use per action (domains/rovers-like.pddl)
COST = {"navigate": 8, "sample_soil": 3, "sample_rock": 5, "calibrate": 2, "take_image": 1,
        "communicate_soil_data": 4, "communicate_rock_data": 4, "communicate_image_data": 6}
RECHARGE, RECHARGE_BELOW = 20, 80
ENERGY = (20, 60)           # a rover's energy at the start, uniform integers
MAX_ROVERS, MAX_WAYPOINTS, MAX_CAMERAS, MAX_OBJECTIVES = 20, 100, 40, 40


@dataclass(frozen=True)
class Rovers:
    """A generated rovers problem: the objects by count and the facts by
    index (``roads[r]`` the (from, to) pairs rover r may drive, both ways
    listed; ``visible`` the line-of-sight pairs; ``equipped[r]`` a subset of
    "soil", "rock", "imaging"; ``cameras[c]`` = (rover, modes, calibration
    objective); ``seen_from[o]`` the waypoints objective o is seen from);
    ``goal_*`` the data asked for; ``witness`` the witness plan's actions."""

    name: str
    seed: int | None
    waypoints: int
    rover_at: tuple[int, ...]
    energy: tuple[int, ...]
    equipped: tuple[frozenset[str], ...]
    roads: tuple[tuple[tuple[int, int], ...], ...]
    visible: tuple[tuple[int, int], ...]
    cameras: tuple[tuple[int, tuple[str, ...], int], ...]
    seen_from: tuple[tuple[int, ...], ...]
    soil: tuple[int, ...]
    rock: tuple[int, ...]
    sun: tuple[int, ...]
    lander_at: int
    goal_soil: tuple[int, ...]
    goal_rock: tuple[int, ...]
    goal_image: tuple[tuple[int, str], ...]
    witness: tuple[str, ...]


def _road_map(rng: np.random.Generator, n: int, extra: int) -> set[tuple[int, int]]:
    """A random connected road map over ``n`` waypoints, both directions."""
    order = [int(w) for w in rng.permutation(n)]
    edges: set[tuple[int, int]] = set()
    for k in range(1, n):
        a, b = order[k], order[int(rng.integers(k))]
        edges |= {(a, b), (b, a)}
    for _ in range(extra):
        a, b = (int(w) for w in rng.integers(n, size=2))
        if a != b:
            edges |= {(a, b), (b, a)}
    return edges


def _distances(n: int, edges: tuple[tuple[int, int], ...], start: int) -> list[int]:
    """Roads from ``start`` to every waypoint (breadth first; -1 unreachable)."""
    nexts: list[list[int]] = [[] for _ in range(n)]
    for a, b in edges:
        nexts[a].append(b)
    dist = [-1] * n
    dist[start] = 0
    queue = deque([start])
    while queue:
        a = queue.popleft()
        for b in sorted(nexts[a]):
            if dist[b] < 0:
                dist[b] = dist[a] + 1
                queue.append(b)
    return dist


def random_rovers(*, rovers: int, waypoints: int, cameras: int, objectives: int,
                  rng: np.random.Generator, goal_share: float = 0.5, seed: int | None = None,
                  name: str | None = None) -> Rovers:
    """A random, solvable rovers problem (see the module's docstring).

    Parameters
    ----------
    rovers, waypoints, cameras, objectives: the counts (cameras are put on
        the rovers equipped for imaging; at least 2 waypoints).
    rng: the only source of randomness (the same seed, the same problem).
    goal_share: the chance of each sample and each (objective, mode) that a
        camera supports to be in the goal (at least one goal in all).
    seed: recorded in the problem file's header only.

    Raises
    ------
    ValueError: for counts out of range.
    """
    check_count("rovers", rovers, 1, MAX_ROVERS)
    check_count("waypoints", waypoints, 2, MAX_WAYPOINTS)
    check_count("cameras", cameras, 1, MAX_CAMERAS)
    check_count("objectives", objectives, 1, MAX_OBJECTIVES)
    n = waypoints
    kinds = ("soil", "rock", "imaging")
    equipped = [set(k for k in kinds if rng.random() < 0.6) for _ in range(rovers)]
    for kind in kinds:        # every kind on some rover
        if not any(kind in e for e in equipped):
            equipped[int(rng.integers(rovers))].add(kind)
    imagers = [r for r in range(rovers) if "imaging" in equipped[r]]
    roads = [_road_map(rng, n, int(rng.integers(n // 2 + 1))) for _ in range(rovers)]
    visible = set().union(*roads)
    for _ in range(n):
        a, b = (int(w) for w in rng.integers(n, size=2))
        if a != b:
            visible |= {(a, b), (b, a)}
    cams = []
    for c in range(cameras):
        modes = tuple(m for m in MODES if rng.random() < 0.5) or (MODES[int(rng.integers(3))],)
        cams.append((imagers[c % len(imagers)] if c < len(imagers)
                     else int(rng.choice(imagers)), modes, int(rng.integers(objectives))))
    seen_from = tuple(
        tuple(sorted(int(w) for w in rng.choice(n, size=int(rng.integers(1, min(3, n) + 1)),
                                                replace=False)))
        for _ in range(objectives))
    soil = tuple(w for w in range(n) if rng.random() < 0.5)
    rock = tuple(w for w in range(n) if rng.random() < 0.5)
    lander_at = int(rng.integers(n))
    rover_at = tuple(int(w) for w in rng.integers(n, size=rovers))
    energy = tuple(int(e) for e in rng.integers(ENERGY[0], ENERGY[1] + 1, size=rovers))
    sun = set(int(w) for w in rng.choice(n, size=max(1, n // 4), replace=False))
    pick = lambda xs: tuple(x for x in xs if rng.random() < goal_share)  # noqa: E731
    goal_soil, goal_rock = pick(soil), pick(rock)
    images = sorted({(o, m) for _, modes, _ in cams for o in range(objectives) for m in modes})
    goal_image = pick(images)
    if not (goal_soil or goal_rock or goal_image):
        goal_image = (images[int(rng.integers(len(images)))],)
    road_sets = tuple(tuple(sorted(e)) for e in roads)
    problem = dict(name=name or f"rovers-{rovers}x{n}", seed=seed, waypoints=n,
                   rover_at=rover_at, energy=energy,
                   equipped=tuple(frozenset(e) for e in equipped), roads=road_sets,
                   visible=tuple(sorted(visible)), cameras=tuple(cams), seen_from=seen_from,
                   soil=soil, rock=rock, lander_at=lander_at, goal_soil=goal_soil,
                   goal_rock=goal_rock, goal_image=goal_image)
    # who does what in the witness: drawn once, before the sun may grow
    doers = ([("soil", w, int(rng.choice([r for r in range(rovers) if "soil" in equipped[r]])))
              for w in goal_soil]
             + [("rock", w, int(rng.choice([r for r in range(rovers) if "rock" in equipped[r]])))
                for w in goal_rock]
             + [("image", (o, m), int(rng.choice([c for c, (_, ms, _) in enumerate(cams)
                                                   if m in ms])))
                for o, m in goal_image])
    while True:
        witness = _witness(problem, sorted(sun), doers)
        if witness is not None:
            return Rovers(**problem, sun=tuple(sorted(sun)), witness=tuple(witness))
        dark = [w for w in range(n) if w not in sun]
        sun.add(dark[int(rng.integers(len(dark)))])


def _witness(p: dict, sun: list[int], doers: list) -> list[str] | None:
    """The witness plan (module docstring), or None where a rover cannot
    reach a target and the sun again within one full charge."""
    n = p["waypoints"]
    dist = [[_distances(n, roads, w) for w in range(n)] for roads in p["roads"]]
    pos, energy = list(p["rover_at"]), list(p["energy"])
    full = [False] * len(pos)
    out: list[str] = []

    def dsun(r: int, w: int) -> int:
        return min(dist[r][w][s] for s in sun)

    def walk(r: int, to: int) -> None:
        d = dist[r]
        while pos[r] != to:        # the neighbour one road nearer the target
            a = pos[r]
            b = min(b for (x, b) in p["roads"][r] if x == a and d[b][to] == d[a][to] - 1)
            out.append(f"(navigate rover{r} waypoint{a} waypoint{b})")
            energy[r] -= COST["navigate"]
            pos[r] = b

    def go_and_act(r: int, to: int, cost: int, text: str) -> bool:
        need = lambda at: 8 * dist[r][at][to] + cost + 8 * dsun(r, to)  # noqa: E731
        if energy[r] < need(pos[r]):
            sunny = min(sun, key=lambda s: (dist[r][pos[r]][s], s))
            walk(r, sunny)
            while energy[r] <= RECHARGE_BELOW:
                out.append(f"(recharge rover{r} waypoint{sunny})")
                energy[r] += RECHARGE
            if energy[r] < need(sunny):
                return False
        walk(r, to)
        out.append(text)
        energy[r] -= cost
        return True

    def send(r: int, what: str, args: str) -> bool:
        spots = sorted(x for (x, y) in p["visible"] if y == p["lander_at"])
        best = min(spots, key=lambda x: (dist[r][pos[r]][x] + dsun(r, x), x))
        return go_and_act(r, best, COST[f"communicate_{what}_data"],
                          f"(communicate_{what}_data rover{r} general {args} "
                          f"waypoint{best} waypoint{p['lander_at']})")

    for r in range(len(pos)):
        if energy[r] < 8 * dsun(r, pos[r]):
            return None
    for kind, what, who in doers:
        if kind in ("soil", "rock"):
            r, w = who, what
            if full[r]:
                out.append(f"(drop rover{r} rover{r}store)")
            if not go_and_act(r, w, COST[f"sample_{kind}"],
                              f"(sample_{kind} rover{r} rover{r}store waypoint{w})"):
                return None
            full[r] = True
            if not send(r, kind, f"waypoint{w}"):
                return None
        else:
            (o, m), c = what, who
            r, _, target = p["cameras"][c]
            cal = min(p["seen_from"][target], key=lambda w: (dist[r][pos[r]][w], w))
            if not go_and_act(r, cal, COST["calibrate"],
                              f"(calibrate rover{r} camera{c} objective{target} waypoint{cal})"):
                return None
            spot = min(p["seen_from"][o], key=lambda w: (dist[r][pos[r]][w], w))
            if not go_and_act(r, spot, COST["take_image"],
                              f"(take_image rover{r} waypoint{spot} objective{o} camera{c} {m})"):
                return None
            if not send(r, "image", f"objective{o} {m}"):
                return None
    return out


def witness_plan(problem: Rovers) -> str:
    """The witness plan as a plan file (a sequence of actions)."""
    return "\n".join([f"; witness plan of {problem.name}"] + list(problem.witness)) + "\n"


def rovers_pddl(problem: Rovers, *, header: str = "") -> str:
    """The problem file of ``problem`` for ``domains/rovers-like.pddl``."""
    m = problem
    R, W = len(m.rover_at), m.waypoints
    out = [f"; {line}" if line else ";" for line in header.splitlines()]
    out += [f"; {m.name}: {R} rovers, {W} waypoints, {len(m.cameras)} cameras, "
            f"{len(m.seen_from)} objectives, {len(m.sun)} waypoints in the sun, generated"
            + ("" if m.seed is None else f" with seed {m.seed}") + ".",
            "; Solvable: a witness plan does every goal (planner.experiments.rovers);",
            "; for domains/rovers-like.pddl.",
            f"(define (problem {m.name})", "  (:domain rovers-like)", "  (:objects",
            "    general - lander", f"    {' '.join(MODES)} - mode",
            f"    {' '.join(f'rover{r}' for r in range(R))} - rover",
            f"    {' '.join(f'rover{r}store' for r in range(R))} - store",
            f"    {' '.join(f'waypoint{w}' for w in range(W))} - waypoint",
            f"    {' '.join(f'camera{c}' for c in range(len(m.cameras)))} - camera",
            f"    {' '.join(f'objective{o}' for o in range(len(m.seen_from)))} - objective",
            "  )", "  (:init", "    (= (recharges) 0)",
            f"    (at_lander general waypoint{m.lander_at}) (channel_free general)"]
    out += ["    " + " ".join(f"(visible waypoint{a} waypoint{b})" for a, b in m.visible)]
    out += [f"    (in_sun waypoint{w})" for w in m.sun]
    out += [f"    (at_soil_sample waypoint{w})" for w in m.soil]
    out += [f"    (at_rock_sample waypoint{w})" for w in m.rock]
    for r in range(R):
        out.append(f"    (at rover{r} waypoint{m.rover_at[r]}) (available rover{r}) "
                   f"(= (energy rover{r}) {m.energy[r]}) (store_of rover{r}store rover{r}) "
                   f"(empty rover{r}store)")
        out += [f"    (equipped_for_{k}{'' if k == 'imaging' else '_analysis'} rover{r})"
                for k in ("soil", "rock", "imaging") if k in m.equipped[r]]
        out += ["    " + " ".join(f"(can_traverse rover{r} waypoint{a} waypoint{b})"
                                  for a, b in m.roads[r])]
    for c, (r, modes, target) in enumerate(m.cameras):
        out.append(f"    (on_board camera{c} rover{r}) (calibration_target camera{c} "
                   f"objective{target}) " + " ".join(f"(supports camera{c} {x})" for x in modes))
    for o, spots in enumerate(m.seen_from):
        out.append("    " + " ".join(f"(visible_from objective{o} waypoint{w})" for w in spots))
    out[-1] += ")"
    out.append("  (:goal (and")
    out += [f"    (communicated_soil_data waypoint{w})" for w in m.goal_soil]
    out += [f"    (communicated_rock_data waypoint{w})" for w in m.goal_rock]
    out += [f"    (communicated_image_data objective{o} {x})" for o, x in m.goal_image]
    out[-1] += "))"
    out.append("  (:metric minimize (recharges)))")
    return "\n".join(out) + "\n"


#: sizes like IPC 2002's rovers instances 1-10 (rovers, waypoints, cameras,
#: objectives)
IPC_LIKE = ((1, 4, 1, 2), (1, 5, 1, 2), (2, 4, 2, 2), (2, 5, 2, 2), (2, 6, 2, 3),
            (2, 8, 2, 3), (3, 8, 3, 3), (3, 10, 3, 4), (4, 10, 4, 4), (4, 12, 4, 5))
