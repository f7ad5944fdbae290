"""How plug-ins are found: one rule for every kind (tasks, solution concepts).

A plug-in is an object at an import path `module:attribute`, known by a name. It is declared in
one of two ways, both written `name = module:attribute`:

- a package declares it as an entry point of the kind's group (`gamellm.tasks`,
  `gamellm.concepts`): `poacher = "gamellm.tasks.poacher.task:TASK"`;
- an environment variable of the kind ($GAMELLM_TASKS, $GAMELLM_CONCEPTS) names it without
  installing anything: comma-separated `name=module:attribute` entries, e.g.
  `GAMELLM_CONCEPTS=egalitarian=egalitarian_concept:EGALITARIAN`.

The name comes first, so that a plug-in is known (listed, named in a message) before it is
imported. Where both declare a name, the environment wins. An entry that is not of this form is
skipped with one line that says so and shows the right form.
"""

from __future__ import annotations

import importlib
import os
import re
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any

from gamellm.errors import InputError

FORM = "name=module:attribute"
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")
_PATH = re.compile(r"[A-Za-z_][\w.]*:[A-Za-z_][\w.]*")


def import_object(path: str, what: str) -> Any:
    """The object at import path `module:attribute` (InputError naming `what` otherwise)."""
    if not _PATH.fullmatch(path):
        raise InputError(f"{what}: expected module:attribute, got {path!r}")
    module, _, attribute = path.partition(":")
    try:
        obj: Any = importlib.import_module(module)
        for part in attribute.split("."):
            obj = getattr(obj, part)
    except Exception as exc:  # a plug-in's import can fail in any way; name it, do not crash
        raise InputError(f"{what}: cannot import {path} ({type(exc).__name__}: {exc})") from None
    return obj


@dataclass(frozen=True)
class PluginKind:
    """One kind of plug-in: what it is called, its entry-point group, its environment variable."""

    kind: str
    group: str
    env_var: str

    def declared(self) -> dict[str, str]:
        """Every declared plug-in of this kind, name -> import path (the environment first)."""
        found = dict(self._from_env()[0])
        for point in entry_points(group=self.group):
            found.setdefault(point.name, point.value)
        return found

    def origin(self, name: str) -> str:
        """Where the plug-in `name` was declared, for messages: "$VAR name" or "entry point
        name"."""
        if name in self._from_env()[0]:
            return f"${self.env_var} {name}"
        return f"entry point {name}"

    def problems(self) -> list[str]:
        """One line for each entry of the environment variable that is not `name=module:attr`,
        with the entry as it should be written."""
        return [
            f"${self.env_var}: {entry!r} is not {FORM}; skipped (write {self._suggest(entry)})"
            for entry in self._from_env()[1]
        ]

    def _from_env(self) -> tuple[dict[str, str], list[str]]:
        """The well-formed entries of the environment variable, and the others."""
        found: dict[str, str] = {}
        bad: list[str] = []
        for raw in os.environ.get(self.env_var, "").split(","):
            entry = raw.strip()
            if not entry:
                continue
            name, sep, path = (part.strip() for part in entry.partition("="))
            if sep and _NAME.fullmatch(name) and _PATH.fullmatch(path):
                found[name] = path
            else:
                bad.append(entry)
        return found, bad

    def _suggest(self, entry: str) -> str:
        """`entry` in the right form, named by the object's own `name` where it has one."""
        if _PATH.fullmatch(entry):
            try:
                name = getattr(import_object(entry, self.kind), "name", None)
            except InputError:
                name = None
            if isinstance(name, str) and _NAME.fullmatch(name):
                return f"{name}={entry}"
            return f"NAME={entry}, NAME being the {self.kind}'s name"
        return f"{FORM}, e.g. mine=mypkg.{self.kind}s:MINE"
