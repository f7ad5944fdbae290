"""The motion template of the two-stage cost tuner and its prompt files (package data).

Stage 1 (motion descriptor) fills a Language-to-Rewards-style template: one block per car, one
slot per line, `[NUM: default]` or `{CHOICE: [a, b, ...]}`. The model answers the slots as JSON
(`{car: {slot: value}}`) against a schema built from the template, so decoding can be constrained;
the answer is rendered back into the template's sentences, and an answer that leaves any slot
unfilled is rejected and re-asked. Stage 2 (cost tuner) turns that description into parameters.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from typing import Any

from gamellm.errors import InputError
from gamellm.templates import render_file, template_text

PROMPTS = "gamellm.design.tuning"

_NUM = re.compile(r"\[NUM:\s*([^\]]*)\]")
_CHOICE = re.compile(r"\{CHOICE:\s*\[([^\]]*)\]\}")
_ANY_SLOT = re.compile(r"\[NUM:[^\]]*\]|\{CHOICE:[^}]*\}")
#: the words of the `place` slot (a car's place from the front at the end of the drive)
PLACES = ("first", "second", "third", "fourth", "fifth", "sixth", "seventh", "eighth")


def places(count: int) -> tuple[str, ...]:
    """The `place` slot's options for `count` cars: first, second, ..., then 9th, 10th, ..."""
    return tuple(PLACES[i] if i < len(PLACES) else _ordinal(i + 1) for i in range(count))


def place_index(word: str) -> int | None:
    """The place a `place` word names, 0 for first; None for a word that names none."""
    if word in PLACES:
        return PLACES.index(word)
    digits = word[:-2]
    if digits.isdigit() and int(digits) > len(PLACES) and _ordinal(int(digits)) == word:
        return int(digits) - 1
    return None


def _ordinal(n: int) -> str:
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def load_template(name: str) -> str:
    """The text of the tuner's prompt file `name` (e.g. "tune_system.txt")."""
    return template_text(PROMPTS, f"prompts/{name}")


def fill(name: str, **values: Any) -> str:
    """Render the tuner's prompt file `name` (strict: see `gamellm.templates`)."""
    return render_file(PROMPTS, f"prompts/{name}", **values)


def _data_lines(text: str) -> list[str]:
    return [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]


@dataclass(frozen=True)
class Slot:
    """One slot of the motion template: its key, sentence, kind and (for choices) options."""

    key: str
    sentence: str  # with <car> already replaced; still holds the slot marker
    kind: str  # "num" or "choice"
    options: tuple[str, ...] = ()

    def render(self, value: Any) -> str:
        text = str(value) if self.kind == "choice" else f"{float(value):g}"
        marker = _NUM if self.kind == "num" else _CHOICE
        return marker.sub(lambda _m: text, self.sentence, count=1)


@dataclass(frozen=True)
class MotionTemplate:
    """The motion-description template instantiated for a scenario's cars and lanes."""

    cars: tuple[str, ...]
    slots: dict[str, tuple[Slot, ...]]  # car -> its slots, in template order
    lines: tuple[str, ...] = ()  # the template's "slot | sentence" lines, with <car> kept

    def text(self) -> str:
        """The template as the model sees it, once for all cars: "slot | sentence" lines, the
        sentences without the car's name (each is said of every car) and [NUM] slots without
        their default (no value is suggested)."""
        return "\n".join(_NUM.sub("[NUM]", ln.replace("<car> ", "")) for ln in self.lines)

    def schema(self) -> dict[str, Any]:
        """JSON Schema of a stage-1 answer: every car, every slot, nothing else."""
        props: dict[str, Any] = {}
        for car in self.cars:
            car_props: dict[str, Any] = {}
            for slot in self.slots[car]:
                if slot.kind == "num":
                    car_props[slot.key] = {"type": "number"}
                else:
                    car_props[slot.key] = {"type": "string", "enum": list(slot.options)}
            props[car] = {
                "type": "object",
                "properties": car_props,
                "required": [s.key for s in self.slots[car]],
                "additionalProperties": False,
            }
        return {
            "type": "object",
            "properties": props,
            "required": list(self.cars),
            "additionalProperties": False,
        }

    def validate(self, data: Any) -> dict[str, dict[str, Any]]:
        """Check an answer slot by slot (the hook behind the schema); ValueError re-asks."""
        if not isinstance(data, dict):
            raise ValueError("the answer must be a JSON object mapping car names to slot values")
        extra = sorted(set(data) - set(self.cars))
        if extra:
            raise ValueError(
                f"unknown car(s) {', '.join(extra)}; the cars are {', '.join(self.cars)}"
            )
        out: dict[str, dict[str, Any]] = {}
        for car in self.cars:
            values = data.get(car)
            if not isinstance(values, dict):
                raise ValueError(f"{car}: missing; fill in every slot of {car}'s template")
            unknown = sorted(set(values) - {s.key for s in self.slots[car]})
            if unknown:
                raise ValueError(f"{car}: unknown slot(s) {', '.join(unknown)}")
            out[car] = {}
            for slot in self.slots[car]:
                out[car][slot.key] = _slot_value(car, slot, values.get(slot.key))
        return out

    def render(self, values: dict[str, dict[str, Any]]) -> str:
        """The filled-in description; raises ValueError if any slot marker is left."""
        lines = [s.render(values[car][s.key]) for car in self.cars for s in self.slots[car]]
        text = "\n".join(lines)
        left = _ANY_SLOT.findall(text)
        if left:
            raise ValueError(f"the description still has unfilled slots: {', '.join(left)}")
        return text


def _slot_value(car: str, slot: Slot, value: Any) -> Any:
    where = f"{car}.{slot.key}"
    if value is None:
        raise ValueError(f"{where}: unfilled slot; give a value")
    if slot.kind == "num":
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{where}: must be a number")
        if not math.isfinite(float(value)):
            raise ValueError(f"{where}: must be a finite number")
        return float(value)
    if not isinstance(value, str) or _ANY_SLOT.search(value):
        raise ValueError(f"{where}: unfilled slot; choose one of {', '.join(slot.options)}")
    if value not in slot.options:
        raise ValueError(f"{where}: {value!r} is not one of {', '.join(slot.options)}")
    return value


def motion_template(
    cars: list[str], lanes: list[str], name: str = "motion_template.txt"
) -> MotionTemplate:
    """Instantiate the motion template file for these cars and lanes."""
    text = load_template(name).replace("<lanes>", ", ".join(lanes))
    raw = _data_lines(text.replace("<places>", ", ".join(places(len(cars)))))
    slots: dict[str, tuple[Slot, ...]] = {}
    for car in cars:
        row: list[Slot] = []
        for line in raw:
            key, sep, sentence = line.partition("|")
            if not sep:
                raise InputError(f"prompt file {name}: line {line!r} lacks 'slot | sentence'")
            sentence = sentence.strip().replace("<car>", car)
            key = key.strip()
            if _NUM.search(sentence):
                row.append(Slot(key, sentence, "num"))
            elif m := _CHOICE.search(sentence):
                options = tuple(o.strip() for o in m.group(1).split(",") if o.strip())
                row.append(Slot(key, sentence, "choice", options))
            else:
                raise InputError(f"prompt file {name}: line {line!r} has no slot")
        slots[car] = tuple(row)
    lines = tuple(" | ".join(part.strip() for part in line.partition("|")[::2]) for line in raw)
    return MotionTemplate(tuple(cars), slots, lines)


def param_meanings(name: str = "cost_params.txt") -> dict[str, str]:
    """Parameter name -> meaning, from the prompt data file."""
    out: dict[str, str] = {}
    for line in _data_lines(load_template(name)):
        key, _, meaning = line.partition("|")
        out[key.strip()] = meaning.strip()
    return out


def compact_json(value: Any) -> str:
    """A {car: {...}} mapping as one tight JSON line per car: few tokens, in the answers' format
    (keeps the history small for small models); anything else as JSON."""
    if isinstance(value, dict):
        return "\n".join(f"{k}: {json.dumps(v, separators=(',', ':'))}" for k, v in value.items())
    return json.dumps(value)
