"""Random problems of the IPC 2002 depots kind (crates on pallets, moved by
trucks with hoists), in its three forms: STRIPS (``domains/depots.pddl``),
simple-time (``domains/depots-time.pddl``) and numeric
(``domains/depots-like.pddl``: truck load limits, crate weights, fuel cost).

A problem is built from one ``numpy.random.Generator`` as IPC's generator
lays its instances out: every place (depots first, then distributors) has a
pallet and a hoist of its own, the remaining pallets and hoists and the
trucks stand at random places, and the crates are stacked on random pallets.
The goal is found by a **witness walk**: random moves of a clear crate onto
another clear surface, each done by the place's hoist, through a random
truck when the surface is elsewhere (drive, lift, load, drive, unload, drop);
the goal is where a random subset of the crates ends up (``on`` facts, as
IPC's goals state them).  The walk is a plan that reaches the goal
(:func:`witness_plan` writes it), so every problem is solvable; a truck
carries one crate at a time in it, so a load limit of at least the heaviest
crate is enough for the numeric form.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FORMS = ("strips", "time", "numeric")
DOMAIN_FILES = {"strips": "depots.pddl", "time": "depots-time.pddl",
                "numeric": "depots-like.pddl"}
DOMAIN_NAMES = {"strips": "depots", "time": "depots-time", "numeric": "depots-like"}
#: the fixed durations of domains/depots-time.pddl
DURATIONS = {"drive": 10, "lift": 1, "drop": 1, "load": 3, "unload": 4}
SEPARATION = 0.01         # s between consecutive steps of the timed witness plan
#: the largest counts :func:`random_depots` accepts (beyond IPC 2002's largest
#: instance several times over: beyond these a count is a typo)
MAX_PLACES, MAX_TRUCKS, MAX_HOISTS, MAX_PALLETS, MAX_CRATES = 50, 50, 100, 100, 200
WEIGHTS = (10, 100)       # a crate's weight, uniform integers (numeric form)
LOAD_LIMITS = (100, 400)  # a truck's load limit, at least the heaviest crate


@dataclass(frozen=True)
class Depots:
    """A generated depots problem.

    ``places`` are the place names (depots first); ``trucks``, ``hoists``,
    ``pallets`` the place index of each; ``piles[p]`` the crates on pallet p,
    bottom first; ``goal`` the (crate, surface name) pairs of the goal's
    ``on`` facts; ``weights`` and ``limits`` the numeric form's crate weights
    and truck load limits; ``witness`` the walk's actions (text, in order).
    """

    name: str
    seed: int | None
    form: str
    depots: int
    places: tuple[str, ...]
    trucks: tuple[int, ...]
    hoists: tuple[int, ...]
    pallets: tuple[int, ...]
    piles: tuple[tuple[int, ...], ...]
    goal: tuple[tuple[int, str], ...]
    weights: tuple[int, ...]
    limits: tuple[int, ...]
    witness: tuple[str, ...]


def check_count(what: str, n: int, lo: int, hi: int) -> None:
    """A generator's count ``n`` of ``what`` within [lo, hi], else ValueError."""
    if not lo <= n <= hi:
        raise ValueError(f"{what} must be from {lo} to {hi}, got {n}")


def random_depots(*, depots: int, distributors: int, trucks: int, pallets: int,
                  hoists: int, crates: int, rng: np.random.Generator, form: str = "strips",
                  goal_share: float = 0.8, seed: int | None = None,
                  name: str | None = None) -> Depots:
    """A random, solvable depots problem (see the module's docstring).

    Parameters
    ----------
    depots, distributors: the places of each kind (at least 1 place in all).
    trucks, crates: at least 1 each.
    pallets, hoists: at least one per place.
    rng: the only source of randomness (the same seed, the same problem).
    form: one of :data:`FORMS` (only the file written differs, and the
        numeric form's weights and limits).
    goal_share: the chance of each crate to be in the goal (at least one is).
    seed: recorded in the problem file's header only.

    Raises
    ------
    ValueError: for counts out of range or an unknown form.
    """
    if form not in FORMS:
        raise ValueError(f"unknown form {form!r}; choose from {', '.join(FORMS)}")
    n_places = depots + distributors
    check_count("places (depots + distributors)", n_places, 1, MAX_PLACES)
    check_count("depots", depots, 0, MAX_PLACES)
    check_count("trucks", trucks, 1, MAX_TRUCKS)
    check_count("crates", crates, 1, MAX_CRATES)
    check_count("pallets", pallets, max(n_places, 2), MAX_PALLETS)
    check_count("hoists", hoists, n_places, MAX_HOISTS)
    places = tuple([f"depot{i}" for i in range(depots)]
                   + [f"distributor{i}" for i in range(distributors)])

    def spread(count: int) -> tuple[int, ...]:
        extra = rng.integers(n_places, size=count - n_places)
        return tuple(range(n_places)) + tuple(int(p) for p in extra)

    pallet_at, hoist_at = spread(pallets), spread(hoists)
    truck_at = [int(p) for p in rng.integers(n_places, size=trucks)]
    start = [[] for _ in range(pallets)]
    for c in range(crates):
        start[int(rng.integers(pallets))].append(c)
    weights = tuple(int(w) for w in rng.integers(WEIGHTS[0], WEIGHTS[1] + 1, size=crates))
    lo = max(LOAD_LIMITS[0], max(weights))
    limits = tuple(int(v) for v in rng.integers(lo, max(lo, LOAD_LIMITS[1]) + 1, size=trucks))

    piles = [list(p) for p in start]
    below = {}                       # crate -> surface name, as the walk leaves it
    for p, pile in enumerate(piles):
        for k, c in enumerate(pile):
            below[c] = f"crate{pile[k - 1]}" if k else f"pallet{p}"
    initial = dict(below)
    witness: list[str] = []
    trucks_now = list(truck_at)
    steps = 0
    # on until some crate is elsewhere than at the start (a goal that holds
    # at the start teaches nothing)
    while steps < 3 * crates + 2 or all(below[c] == initial[c] for c in range(crates)):
        _move(rng, piles, below, pallet_at, hoist_at, trucks_now, places, witness)
        steps += 1
    chosen = [c for c in range(crates) if rng.random() < goal_share]
    moved = [c for c in range(crates) if below[c] != initial[c]]
    if not any(c in moved for c in chosen):
        chosen.append(int(rng.choice(moved)))
    goal = tuple((c, below[c]) for c in sorted(set(chosen)))
    return Depots(name or f"depots-{n_places}x{crates}-{form}", seed, form, depots, places,
                  tuple(truck_at), hoist_at, pallet_at, tuple(tuple(p) for p in start), goal,
                  weights, limits, tuple(witness))


def _move(rng: np.random.Generator, piles: list[list[int]], below: dict[int, str],
          pallet_at: tuple[int, ...], hoist_at: tuple[int, ...], truck_at: list[int],
          places: tuple[str, ...], out: list[str]) -> None:
    """One step of the witness walk: the top crate of a random pile onto the
    top of another (or an empty pallet), the actions appended to ``out``."""
    full = [p for p, pile in enumerate(piles) if pile]
    src = full[int(rng.integers(len(full)))]
    dst = [p for p in range(len(piles)) if p != src]
    if not dst:
        return
    to = dst[int(rng.integers(len(dst)))]
    crate = piles[src].pop()
    onto = f"crate{piles[to][-1]}" if piles[to] else f"pallet{to}"
    a, b = pallet_at[src], pallet_at[to]
    ha = next(h for h, p in enumerate(hoist_at) if p == a)
    hb = next(h for h, p in enumerate(hoist_at) if p == b)
    out.append(f"(lift hoist{ha} crate{crate} {below[crate]} {places[a]})")
    if a != b:
        t = int(rng.integers(len(truck_at)))
        if truck_at[t] != a:
            out.append(f"(drive truck{t} {places[truck_at[t]]} {places[a]})")
        out.append(f"(load hoist{ha} crate{crate} truck{t} {places[a]})")
        out.append(f"(drive truck{t} {places[a]} {places[b]})")
        out.append(f"(unload hoist{hb} crate{crate} truck{t} {places[b]})")
        truck_at[t] = b
    out.append(f"(drop hoist{hb} crate{crate} {onto} {places[b]})")
    piles[to].append(crate)
    below[crate] = onto


def witness_plan(problem: Depots) -> str:
    """The witness walk as a plan file: a sequence of actions (STRIPS and
    numeric forms) or, for the simple-time form, the same steps one after
    the other with their durations."""
    lines = [f"; witness plan of {problem.name}: the random walk its goal was taken from"]
    if problem.form != "time":
        lines += list(problem.witness)
    else:
        t = 0.0
        for text in problem.witness:
            d = DURATIONS[text[1:].split()[0]]
            lines.append(f"{t:.3f}: {text} [{d:.3f}]")
            t = round(t + d + SEPARATION, 3)
    return "\n".join(lines) + "\n"


def depots_pddl(problem: Depots, *, header: str = "") -> str:
    """The problem file of ``problem`` for its form's domain
    (:data:`DOMAIN_FILES`)."""
    m = problem
    out = [f"; {line}" if line else ";" for line in header.splitlines()]
    out += [f"; {m.name}: {m.depots} depots, {len(m.places) - m.depots} distributors, "
            f"{len(m.trucks)} trucks, {len(m.pallets)} pallets, {len(m.hoists)} hoists, "
            f"{len(m.weights)} crates ({m.form}), generated"
            + ("" if m.seed is None else f" with seed {m.seed}") + ".",
            "; Solvable: the goal is where a random walk of crate moves left the crates",
            f"; (planner.experiments.depots); for domains/{DOMAIN_FILES[m.form]}.",
            f"(define (problem {m.name})", f"  (:domain {DOMAIN_NAMES[m.form]})",
            "  (:objects"]
    kinds = (("depot", [p for p in m.places if p.startswith("depot")]),
             ("distributor", [p for p in m.places if p.startswith("distributor")]),
             ("truck", [f"truck{i}" for i in range(len(m.trucks))]),
             ("pallet", [f"pallet{i}" for i in range(len(m.pallets))]),
             ("hoist", [f"hoist{i}" for i in range(len(m.hoists))]),
             ("crate", [f"crate{i}" for i in range(len(m.weights))]))
    out += [f"    {' '.join(names)} - {kind}" for kind, names in kinds if names]
    out += ["  )", "  (:init"]
    for p, at in enumerate(m.pallets):
        out.append(f"    (at pallet{p} {m.places[at]})"
                   + ("" if m.piles[p] else f" (clear pallet{p})"))
    for t, at in enumerate(m.trucks):
        out.append(f"    (at truck{t} {m.places[at]})")
    for h, at in enumerate(m.hoists):
        out.append(f"    (at hoist{h} {m.places[at]}) (available hoist{h})")
    for p, pile in enumerate(m.piles):
        for k, c in enumerate(pile):
            onto = f"crate{pile[k - 1]}" if k else f"pallet{p}"
            out.append(f"    (at crate{c} {m.places[m.pallets[p]]}) (on crate{c} {onto})"
                       + (" (clear crate%d)" % c if k == len(pile) - 1 else ""))
    if m.form == "numeric":
        out.append("    (= (fuel-cost) 0)")
        for t, limit in enumerate(m.limits):
            out.append(f"    (= (current_load truck{t}) 0) (= (load_limit truck{t}) {limit})")
        for c, w in enumerate(m.weights):
            out.append(f"    (= (weight crate{c}) {w})")
    out[-1] += ")"
    out.append("  (:goal (and")
    out += [f"    (on crate{c} {s})" for c, s in m.goal]
    out[-1] += "))"
    metric = {"time": "(total-time)", "numeric": "(fuel-cost)"}.get(m.form)
    if metric:
        out.append(f"  (:metric minimize {metric})")
    out[-1] += ")"
    return "\n".join(out) + "\n"


#: sizes like IPC 2002's depots instances 1-10 (depots, distributors, trucks,
#: pallets, hoists, crates): three places and 2-15 crates first, then more
#: places, pallets and hoists
IPC_LIKE = ((1, 2, 2, 3, 3, 2), (1, 2, 2, 3, 3, 4), (1, 2, 2, 3, 3, 6),
            (1, 2, 2, 3, 3, 8), (1, 2, 2, 3, 3, 10), (1, 2, 2, 3, 3, 15),
            (2, 2, 2, 4, 4, 6), (2, 2, 2, 4, 4, 10), (2, 2, 2, 4, 4, 15),
            (2, 2, 2, 6, 6, 8))
