"""Sphinx configuration of the gamellm documentation (MyST Markdown sources, built offline)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))
# scripts/build_docs.sh builds from a copy of docs/ and says where the repository is
REPO = Path(os.environ.get("GAMELLM_REPO_ROOT", HERE.parent)).resolve()

import gamellm  # noqa: E402

project = "gamellm"
author = "gamellm developers"
copyright = "2026, gamellm developers"
release = gamellm.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.doctest",
    "sphinx.ext.mathjax",
    "gamellm_docs",
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "README.md"]
templates_path = ["_templates"]

myst_enable_extensions = ["colon_fence", "dollarmath", "amsmath", "deflist", "attrs_inline"]
myst_heading_anchors = 3

# The API reference: one page per module, generated from the docstrings (Google style).
autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {
    "members": True,
    "show-inheritance": True,
    "ignore-module-all": True,
    "undoc-members": True,
}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_format = "short"
napoleon_google_docstring = True
napoleon_numpy_docstring = False

# Broken cross-references are errors; names from other projects cannot be resolved offline.
nitpicky = True
nitpick_ignore_regex = [
    (r"py:.*", r"(numpy|np|scipy|matplotlib|yaml|pydantic|gymnasium|pettingzoo|rich|openai)\..*"),
    (r"py:.*", r"(NDArray|ArrayLike|Any|Self|TypeAlias|Callable|Iterable|Iterator|Mapping)"),
    (r"py:.*", r"(Sequence|MutableMapping|TextIO|Path|Fraction|Decimal|Lock|Random|Generator)"),
    (r"py:.*", r"(collections\.abc|typing|pathlib|fractions|decimal|threading|random)\..*"),
    (r"py:.*", r"(argparse|concurrent|sqlite3|json|datetime|dataclasses|enum|abc)\..*"),
    (r"py:.*", r"(os|stat|io)\..*"),
    (r"py:class", r"(np\.\w+|numpy\.\w+)"),
    # type aliases and private helpers that have no page of their own
    (r"py:class", r"([\w.]+\.)?(FloatArray|IntArray|IntMatrix|PromptAdapter|Reply|T)"),
    (r"py:class", r"([\w.]+\.)?(one_or_many|Seed|HORIZON_RANGE|Edge|Amount|Side|Label)"),
    (r"py:class", r"([\w.]+\.)?(ActionList|PairedComparison|Interval|Template)"),
    (r"py:class", r"_thread\.allocate_lock"),
    (r"py:class", r"(collections\.Counter|.*\._\w+)"),
    # the web and cluster libraries, and pydantic's field constraints as autodoc renders them
    (r"py:.*", r"(fastapi|starlette|uvicorn|annotated_types|asyncio|socket|types|ray)\..*"),
    (r"py:class", r"ASGIApp|(max_length|min_length|le|ge|lt|gt)=.*"),
    # pydantic's bases, type variables, and generic models as parametrized (no page of their own)
    (r"py:.*", r"(pydantic_core\.[\w.]+|BaseModel|RootModel\w*|Field|FieldInfo)"),
    (r"py:(class|obj)", r"([\w.]+\.)?[A-Z]"),
    (r"py:(class|obj)", r"[\w.]+\[.*\]"),
]
# an attribute named `type` (two classes have one) is not what a `type[...]` hint means
suppress_warnings = ["ref.python"]

html_theme = "furo"
html_title = f"gamellm {release}"

doctest_global_setup = f"""
import os
os.environ.setdefault("MPLBACKEND", "Agg")
ROOT = {str(REPO)!r}  # the repository root, for examples that live in the test suite
"""
