"""Generic perception helpers: fill a text template from named fields, failing loudly.

Perception modules (paper §3.1.2) turn simulator state and history into text through template
files, so that prompts are data, not strings buried in code.
"""

from __future__ import annotations

import string
from collections.abc import Mapping
from typing import Any


def template_fields(template: str) -> set[str]:
    """The `{name}` placeholders a template uses."""
    return {name for _, name, _, _ in string.Formatter().parse(template) if name}


def render_template(template: str, fields: Mapping[str, Any]) -> str:
    """`template.format(**fields)`, but a missing or unused field is a clear KeyError."""
    wanted = template_fields(template)
    missing = sorted(wanted - set(fields))
    if missing:
        raise KeyError(f"template needs fields it was not given: {', '.join(missing)}")
    unused = sorted(set(fields) - wanted)
    if unused:
        raise KeyError(f"template does not use fields it was given: {', '.join(unused)}")
    return template.format(**fields).strip() + "\n"
