"""Stop-the-Poacher's perception module (paper §3.1.2): the team's knowledge and history as text.

The scene template (`templates/scene.txt`) states positions, regions, what has been searched,
what has been perceived (with ticks and distances) and the recent decisions; an animal's position
appears only once perceived. The objective is `templates/objective.txt`.
"""

from __future__ import annotations

import numpy as np

from gamellm.tasks.poacher.config import AGENTS, REGIONS
from gamellm.tasks.poacher.dynamics import region_name_at
from gamellm.tasks.poacher.observation import PoacherObservation
from gamellm.templates import render_file, template_text

TEMPLATES = "gamellm.tasks.poacher"


def _xy(point: np.ndarray) -> str:
    return f"({point[0]:.0f}, {point[1]:.0f}) m"


def _animal_line(
    name: str, pos: np.ndarray | None, seen: int | None, obs: PoacherObservation
) -> str:
    if pos is None:
        return f"{name}: not perceived yet."
    dists = ", ".join(
        f"{np.linalg.norm(pos - obs.team[i]):.0f} m from the {agent}"
        for i, agent in enumerate(AGENTS)
    )
    return (
        f"{name}: perceived at tick {seen}, now at {_xy(pos)} in region "
        f"{region_name_at(pos, obs.config)}; {dists}."
    )


def describe(obs: PoacherObservation) -> str:
    """Perception module: the team's knowledge and history as text, from poacher_scene.txt."""
    cfg = obs.config
    searched = set(obs.searched)
    history = obs.history[-6:]
    past = "; ".join(
        f"tick {h['tick']}: " + ", ".join(f"{a} {h['actions'][a]}" for a in AGENTS) for h in history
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
        "rhino": _animal_line("Rhino", obs.rhino, obs.rhino_seen_tick, obs),
        "poacher": _animal_line("Poacher", obs.poacher, obs.poacher_seen_tick, obs),
        "past_decisions": past or "none yet",
    }
    for i, agent in enumerate(AGENTS):
        key = agent.lower()
        fields[f"{key}_position"] = _xy(obs.team[i])
        fields[f"{key}_region"] = region_name_at(obs.team[i], cfg)
        fields[f"{key}_last"] = last.get(agent, "none")
    return render_file(TEMPLATES, "templates/scene.txt", **fields) + "\n"


def objective_text() -> str:
    """The team's goal, as the planners' prompts state it."""
    return template_text(TEMPLATES, "templates/objective.txt").strip()
