"""Stop-the-Poacher's perception module (paper §3.1.2): the team's knowledge and history as text.

The scene template (`templates/scene.txt`) states every team member's position (in team
order, by name: "Responder", or "Responder 1", "Responder 2" in a team with two), regions,
what has been searched, what has been perceived (with ticks and distances) and the recent
decisions; an animal's position appears only once perceived. The objective is
`templates/objective.txt` (`templates/objective_team.txt` for a team other than the default).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from gamellm.tasks.poacher.config import AGENTS, REGIONS, role_of
from gamellm.tasks.poacher.dynamics import region_name_at
from gamellm.tasks.poacher.observation import PoacherObservation
from gamellm.templates import render_file, template_text

TEMPLATES = "gamellm.tasks.poacher"


def _xy(point: np.ndarray) -> str:
    return f"({point[0]:.0f}, {point[1]:.0f}) m"


_COUNTS = {2: "Both", 3: "All three", 4: "All four"}


def _animal_line(
    name: str,
    pos: np.ndarray | None,
    seen: int | None,
    obs: PoacherObservation,
    agents: Sequence[str],
) -> str:
    if pos is None:
        return f"{name}: not perceived yet."
    dists = ", ".join(
        f"{np.linalg.norm(pos - obs.team[i]):.0f} m from the {agent}"
        for i, agent in enumerate(agents)
    )
    return (
        f"{name}: perceived at tick {seen}, now at {_xy(pos)} in region "
        f"{region_name_at(pos, obs.config)}; {dists}."
    )


def describe(obs: PoacherObservation, agents: Sequence[str] = AGENTS) -> str:
    """Perception module: the team's knowledge and history as text, from templates/scene.txt;
    `agents` are the members' names in team order (the deciding agents of the prompt)."""
    cfg = obs.config
    agents = tuple(agents)
    if len(agents) != obs.team.shape[0]:
        raise ValueError(f"{len(agents)} names for a team of {obs.team.shape[0]}")
    searched = set(obs.searched)
    history = obs.history[-6:]
    past = "; ".join(
        f"tick {h['tick']}: " + ", ".join(f"{a} {h['actions'][a]}" for a in agents) for h in history
    )
    last = history[-1]["actions"] if history else {}
    fields = {
        "tick": obs.tick,
        "map_size": f"{cfg.map_size:.0f}",
        "region_size": f"{cfg.map_size / 3:.0f}",
        "team_speed": f"{cfg.team_speed:g}",
        "poacher_speed": f"{cfg.poacher_speed:g}",
        "perception_radius": f"{cfg.perception_radius:g}",
        "searched": ", ".join(r for r in REGIONS if r in searched) or "none",
        "unsearched": ", ".join(r for r in REGIONS if r not in searched) or "none",
        "rhino": _animal_line("Rhino", obs.rhino, obs.rhino_seen_tick, obs, agents),
        "poacher": _animal_line("Poacher", obs.poacher, obs.poacher_seen_tick, obs, agents),
        "past_decisions": past or "none yet",
        "members": "\n".join(
            f"{agent}: at {_xy(obs.team[i])} in region {region_name_at(obs.team[i], cfg)}; "
            f"current action: {last.get(agent, 'none')}."
            for i, agent in enumerate(agents)
        ),
        "movers": _COUNTS[len(agents)],
        "any_agent": "either agent" if len(agents) == 2 else "any agent",
    }
    return render_file(TEMPLATES, "templates/scene.txt", **fields) + "\n"


def objective_text(agents: Sequence[str] = AGENTS) -> str:
    """The team's goal, as the planners' prompts state it (the paper's words for the default
    Responder + Drone team, `templates/objective_team.txt` naming the members of another)."""
    agents = tuple(agents)
    if agents == AGENTS:
        return template_text(TEMPLATES, "templates/objective.txt").strip()
    responders = [a for a in agents if role_of(a) == "responder"]
    drones = [a for a in agents if role_of(a) == "drone"]
    if not drones:
        drone_text = ""
    elif len(drones) == 1:
        drone_text = f" The {drones[0]} cannot secure or intercept; it only perceives."
    else:
        drone_text = f" The {_and(drones)} cannot secure or intercept; they only perceive."
    text = render_file(
        TEMPLATES, "templates/objective_team.txt", responders=_or(responders), drones=drone_text
    )
    return text.strip()


def _and(names: Sequence[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def _or(names: Sequence[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " or " + names[-1]
