"""Text templates shipped as package data: one loader and one syntax for every prompt and scene.

Templates use `string.Template` placeholders (`$name` or `${name}`), so JSON braces in a prompt
need no escaping. Rendering is strict: a placeholder without a value, or a value the template
does not use, is a `TemplateError` naming them (a template and its code cannot drift apart
silently). The template text and every value are stripped of surrounding white space.
"""

from __future__ import annotations

import functools
import string
from collections.abc import Mapping
from importlib import resources
from typing import Any


class TemplateError(KeyError):
    """A template and the values given to it do not match (a bug, not a user mistake)."""


@functools.cache
def template_text(package: str, name: str) -> str:
    """The text of template file `name` in `package`'s data (e.g. "gamellm.design", "prompts/x")."""
    return resources.files(package).joinpath(name).read_text(encoding="utf-8")


def placeholders(text: str) -> set[str]:
    """The placeholder names a template text uses."""
    return {
        named or braced
        for _, named, braced, _ in string.Template.pattern.findall(text)
        if named or braced
    }


def render(text: str, values: Mapping[str, Any], source: str = "template") -> str:
    """Fill `text`'s placeholders with `values` (strictly: see the module docstring)."""
    wanted = placeholders(text)
    missing = sorted(wanted - set(values))
    if missing:
        raise TemplateError(f"{source}: no value for {', '.join(missing)}")
    unused = sorted(set(values) - wanted)
    if unused:
        raise TemplateError(f"{source}: does not use {', '.join(unused)}")
    filled = {key: str(value).strip() for key, value in values.items()}
    return string.Template(text.strip()).substitute(filled)


def render_file(package: str, name: str, **values: Any) -> str:
    """Load template file `name` of `package` and render it with `values`."""
    return render(template_text(package, name), values, source=f"{package}:{name}")
