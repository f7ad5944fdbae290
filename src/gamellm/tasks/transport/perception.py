"""The transport perception module (paper §3.1.2): the team's knowledge as text, and the goal.

`describe(observation)` fills `templates/scene.txt` (the goal, the frames used, every room and
whether it was explored, the objects found and not yet delivered, the agents, the recent
events); with `options` it appends each agent's lettered legal actions (`templates/options.txt`).
Built from the observation only, so it states nothing the agents have not seen.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from gamellm.tasks.transport.frames import FramesModel
from gamellm.tasks.transport.observation import DELIVERED_, HELD, INSIDE, TransportObservation
from gamellm.templates import render_file

TEMPLATES = "gamellm.tasks.transport"


def option_letter(i: int) -> str:
    """A, B, ..., Z, AA, AB, ... for option `i`."""
    letters = ""
    i += 1
    while i:
        i, r = divmod(i - 1, 26)
        letters = chr(65 + r) + letters
    return letters


def format_options(labels: Sequence[str]) -> str:
    """Lettered option lines: 'A. go to <Kitchen> (5000)'."""
    return "\n".join(f"  {option_letter(i)}. {lab}" for i, lab in enumerate(labels))


def describe(
    obs: TransportObservation,
    options: Mapping[str, Sequence[str]] | None = None,
    history: int = 8,
) -> str:
    """The perception text of an observation (and of the legal actions, if given)."""
    house = obs.house
    looks = obs.looks or tuple(int(e) for e in obs.explored)

    def seen(i: int) -> str:
        if not obs.explored[i]:
            return "not explored yet"
        if obs.full_information or not looks[i]:
            return "explored"
        return f"explored (looked around {looks[i]} time{'s' if looks[i] > 1 else ''})"

    rooms = "\n".join(
        f"- {r.name}: {seen(i)}" + (" (the bed is here)" if i == house.bed_room else "")
        for i, r in enumerate(house.rooms)
    )
    objects = []
    for it in obs.items:
        if it.where == DELIVERED_:
            continue
        kind = "target" if it.target else "container"
        if it.where == INSIDE and it.container is not None:
            state = f"inside <{obs.item(it.container).name}>"
        elif it.where == HELD and it.holder is not None:
            state = f"held by {house.agents[it.holder]}"
        else:
            state = f"in {house.rooms[it.room].name}"
        objects.append(f"- {kind} <{it.name}> ({it.id}): {state}")
    agents = []
    for a in obs.agents:
        held = []
        for h in a.held:
            it = obs.item(h)
            text = f"<{it.name}> ({it.id})"
            if it.contents:
                text += " containing " + ", ".join(f"<{obs.item(c).name}>" for c in it.contents)
            held.append(text)
        doing = "idle" if a.action is None else f"busy: {obs.label(a.action)}"
        agents.append(
            f"- {a.name}: in {house.rooms[a.room].name}, holding "
            f"{', '.join(held) if held else 'nothing'}; {doing}"
        )
    past = [
        f"- frame {f}: {who} {lab} ({out})" for f, who, lab, out in obs.events if out != "started"
    ][-history:]
    names = [a.name for a in obs.agents]
    if len(names) == 1:
        team = f"{names[0]} works alone"
    else:  # "Alice and Bob share one plan"; "Alice, Bob and Carol share one plan"
        team = f"{', '.join(names[:-1])} and {names[-1]} share one plan"
    text = render_file(
        TEMPLATES,
        "templates/scene.txt",
        team=team,
        goal=house.goal,
        frames=obs.frame,
        max_frames=house.frames.max_frames,
        delivered=obs.delivered,
        total=house.n_targets,
        rooms=rooms,
        objects="\n".join(objects) or "- none found yet",
        agents="\n".join(agents),
        history="\n".join(past) or "- nothing yet",
    )
    if options is not None:
        block = "\n".join(f"{name}:\n" + format_options(labels) for name, labels in options.items())
        text += "\n\n" + render_file(TEMPLATES, "templates/options.txt", options=block)
    return text + "\n"


def objective_text(frames: FramesModel) -> str:
    """The team's goal for the prompts, from templates/objective.txt."""
    return render_file(
        TEMPLATES,
        "templates/objective.txt",
        max_frames=frames.max_frames,
        frames_per_metre=f"{frames.frames_per_metre:g}",
    )
