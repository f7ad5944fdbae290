"""Stop-the-Poacher's public model: the park, the agents, the action catalogue, the outcomes.

Everything here is known to the team before an episode starts (and to any planner): the map,
the speeds, the perception radius, the regions and the actions. What is hidden — where the
Rhino and the Poacher are — is only in the simulator's state (`dynamics.BatchState`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gamellm.errors import InputError

AGENTS: tuple[str, ...] = ("Responder", "Drone")  # the default team (`--team responder,drone`)
#: the roles a team member may have: only a responder can intercept the Poacher or secure the
#: Rhino; a drone only perceives
ROLES: tuple[str, ...] = ("responder", "drone")
DEFAULT_TEAM: tuple[str, ...] = ("responder", "drone")
MIN_TEAM, MAX_TEAM = 2, 4
REGIONS: tuple[str, ...] = ("C", "N", "NE", "E", "SE", "S", "SW", "W", "NW")
# (column west->east, row south->north) of each region in the 3×3 grid.
REGION_GRID: dict[str, tuple[int, int]] = {
    "C": (1, 1),
    "N": (1, 2),
    "NE": (2, 2),
    "E": (2, 1),
    "SE": (2, 0),
    "S": (1, 0),
    "SW": (0, 0),
    "W": (0, 1),
    "NW": (0, 2),
}
GO_RHINO = len(REGIONS)  # action code 9
GO_POACHER = len(REGIONS) + 1  # action code 10
N_ACTIONS = len(REGIONS) + 2
ACTION_LABELS: tuple[str, ...] = (
    *(f"explore {r}" for r in REGIONS),
    "go to Rhino",
    "go to Poacher",
)
ACTION_CODE: dict[str, int] = {label: i for i, label in enumerate(ACTION_LABELS)}

RUNNING, POACHED, INTERCEPTED, SECURED = 0, 1, 2, 3
OUTCOME_NAMES: dict[int, str] = {
    RUNNING: "running",
    POACHED: "poached",
    INTERCEPTED: "intercepted",
    SECURED: "secured",
}
SUCCESS_OUTCOMES: tuple[str, ...] = ("intercepted", "secured")
RHINO, POACHER = 0, 1  # index into `detected`


def parse_team(text: str) -> tuple[str, ...]:
    """The roles of a `--team` value ("responder,responder,drone"); ValueError says what is
    wrong (2 to 4 members of the known roles, at least one responder)."""
    roles = tuple(part.strip().lower() for part in text.split(","))
    unknown = [r for r in roles if r not in ROLES]
    if unknown:
        raise ValueError(
            f"unknown role {unknown[0]!r} in {text!r} (a comma list of {' / '.join(ROLES)})"
        )
    if not MIN_TEAM <= len(roles) <= MAX_TEAM:
        raise ValueError(f"expected {MIN_TEAM} to {MAX_TEAM} members, got {len(roles)} ({text!r})")
    if "responder" not in roles:
        raise ValueError(f"needs at least one responder, got {text!r}")
    return roles


def team_names(roles: tuple[str, ...]) -> tuple[str, ...]:
    """The agents' names: a role that occurs once keeps its name ("Responder", "Drone"); a
    repeated role is numbered in team order ("Responder 1", "Responder 2")."""
    names = []
    for i, role in enumerate(roles):
        title = role.capitalize()
        if roles.count(role) == 1:
            names.append(title)
        else:
            names.append(f"{title} {roles[: i + 1].count(role)}")
    return tuple(names)


def role_of(agent: str) -> str:
    """The role of an agent named by `team_names` ("Responder 2" -> "responder")."""
    role = agent.split()[0].lower()
    if role not in ROLES:
        raise ValueError(f"{agent!r} is not a Stop-the-Poacher team member's name")
    return role


def responder_mask(agents: tuple[str, ...] | list[str]) -> np.ndarray:
    """(N,) bool: which of `agents` (in team order) are responders."""
    return np.array([role_of(a) == "responder" for a in agents], dtype=bool)


@dataclass(frozen=True)
class PoacherConfig:
    """Map, speeds and perception; the defaults are the calibrated values (see the docs).

    Lengths are metres, speeds metres per tick (one tick is one second).
    """

    map_size: float = 300.0
    cells_per_region: int = 4
    team_speed: float = 4.0
    poacher_speed: float = 1.8
    perception_radius: float = 66.0
    capture_radius: float = 2.0
    max_ticks: int = 2000

    def __post_init__(self) -> None:
        checks = {
            "map_size": self.map_size > 0,
            "cells_per_region": self.cells_per_region >= 1,
            "team_speed": self.team_speed > 0,
            "poacher_speed": 0 < self.poacher_speed < self.team_speed,
            "perception_radius": self.perception_radius > 0,
            # Capture is checked after both moved: the radius must exceed the Poacher's step.
            "capture_radius": self.poacher_speed < self.capture_radius < self.perception_radius,
            "max_ticks": self.max_ticks > 0,
        }
        for name, ok in checks.items():
            if not ok:
                raise InputError(f"PoacherConfig.{name}={getattr(self, name)!r} is out of range")
