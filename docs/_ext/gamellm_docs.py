"""Directives that build the reference parts of the site from the code itself, so they cannot
drift from it:

- ``gamellm-cli COMMAND``: a command's usage, description and options, from its argparse parser;
  a command of `gamellm.cli.build_parser` without such a directive on the site is a warning.
- ``gamellm-schema NAME``: a file format's JSON Schema (from `gamellm.schemas`) and a table of
  its fields; a format without such a directive is a warning.
- ``gamellm-benchmarks FILE``: the JSON lines a benchmark printed (``benchmarks/results/``), one
  table per kind of line, under the stamp the recorder wrote (date, commit, CPU, load).
- ``gamellm-run``: runs a ``gamellm`` command at build time in a scratch folder and shows the
  command with what it printed; an unexpected exit status is a warning.

The site is built with warnings as errors, so each of these checks fails the build. The
Python domain is Sphinx's own with a quick answer for names that match no documented object
(`IndexedPythonDomain`): the API pages' type hints ask for thousands of those.
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
import typing
from pathlib import Path
from typing import Any, ClassVar

from docutils import nodes
from docutils.parsers.rst import directives
from sphinx.application import Sphinx
from sphinx.domains.python import PythonDomain
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

# the repository: scripts/build_docs.sh builds from a copy of docs/ and says where it is
ROOT = Path(os.environ.get("GAMELLM_REPO_ROOT", Path(__file__).resolve().parents[2])).resolve()
RESULTS = ROOT / "benchmarks" / "results"
logger = logging.getLogger(__name__)


# ---------------------------------------------------------------------------------------------
# The command line


def _commands() -> dict[str, argparse.ArgumentParser]:
    from gamellm.cli import command_parsers

    return command_parsers()


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def _option_rows(parser: argparse.ArgumentParser) -> list[str]:
    rows = ["| option | value | meaning |", "| --- | --- | --- |"]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction | argparse._HelpAction):
            continue
        if action.option_strings:
            name = ", ".join(f"`{o}`" for o in action.option_strings)
        else:
            name = f"`{action.metavar or action.dest}`"
        if action.nargs == 0:
            value = ""
        elif action.choices:
            value = " \\| ".join(f"`{c}`" for c in action.choices)
        else:
            value = f"`{action.metavar or action.dest.upper()}`"
        meaning = action.help or ""
        if meaning == argparse.SUPPRESS:
            continue
        if "%(" in meaning:
            meaning = meaning % {"default": action.default, "prog": parser.prog}
        if action.required and action.option_strings:
            meaning += " (required)"
        rows.append(f"| {name} | {_cell(value)} | {_cell(meaning)} |")
    return rows


class CliDirective(SphinxDirective):
    """``gamellm-cli COMMAND``: the generated reference of one command."""

    required_arguments = 0
    optional_arguments = 8
    final_argument_whitespace = False

    def run(self) -> list[nodes.Node]:
        name = " ".join(self.arguments)
        commands = _commands()
        if name not in commands:
            known = ", ".join(sorted(n for n in commands if n))
            raise self.error(f"gamellm-cli: unknown command {name!r} (known: {known})")
        self.env.gamellm_cli_documented = getattr(self.env, "gamellm_cli_documented", set())
        self.env.gamellm_cli_documented.add(name)
        parser = commands[name]
        usage = parser.format_usage().removeprefix("usage: ").strip()
        lines = ["```text", usage, "```", ""]
        if parser.description:
            lines += [_cell(parser.description), ""]
        lines += _option_rows(parser)
        if parser.epilog:
            lines += ["", "```text", parser.epilog.strip(), "```"]
        return self.parse_text_to_nodes("\n".join(lines))


# ---------------------------------------------------------------------------------------------
# File formats


def _schemas() -> dict[str, Any]:
    try:
        import gamellm.cli.schema  # noqa: F401  (registers every format the command lists)
        from gamellm.schemas import formats
    except ImportError as exc:
        logger.warning("the file formats cannot be documented: %s", exc)
        return {}
    return formats()


def _type_of(prop: dict[str, Any]) -> str:
    if "enum" in prop:
        return " \\| ".join(f"`{json.dumps(v)}`" for v in prop["enum"])
    if "const" in prop:
        return f"`{json.dumps(prop['const'])}`"
    kind = prop.get("type")
    if isinstance(kind, list):
        return " or ".join(kind)
    if kind == "array" and isinstance(prop.get("items"), dict):
        return f"array of {_type_of(prop['items'])}"
    if kind:
        return str(kind)
    for key in ("oneOf", "anyOf"):
        if key in prop:
            return " or ".join(_type_of(p) for p in prop[key])
    if "$ref" in prop:
        return f"`{prop['$ref'].rsplit('/', 1)[-1]}`"
    return "any"


def _bounds(prop: dict[str, Any]) -> str:
    parts = []
    for key, sign in (("minimum", "≥"), ("exclusiveMinimum", ">"), ("maximum", "≤")):
        if key in prop:
            parts.append(f"{sign} {prop[key]}")
    if "exclusiveMaximum" in prop:
        parts.append(f"< {prop['exclusiveMaximum']}")
    if "default" in prop:
        parts.append(f"default `{json.dumps(prop['default'])}`")
    return ", ".join(parts)


class SchemaDirective(SphinxDirective):
    """``gamellm-schema NAME``: a format's fields and its full JSON Schema."""

    required_arguments = 1

    def run(self) -> list[nodes.Node]:
        name = self.arguments[0]
        schemas = _schemas()
        if name not in schemas:
            known = ", ".join(schemas)
            raise self.error(f"gamellm-schema: unknown format {name!r} (known: {known})")
        self.env.gamellm_schemas_documented = getattr(self.env, "gamellm_schemas_documented", set())
        self.env.gamellm_schemas_documented.add(name)
        schema = schemas[name].build()
        lines = []
        if schema.get("description"):
            lines += [_cell(schema["description"]), ""]
        props = schema.get("properties") or {}
        if props:
            required = set(schema.get("required", ()))
            lines += ["| field | type | required | bounds | meaning |", "|" + " --- |" * 5]
            for key, prop in props.items():
                lines.append(
                    f"| `{key}` | {_cell(_type_of(prop))} | {'yes' if key in required else ''} | "
                    f"{_cell(_bounds(prop))} | {_cell(prop.get('description', ''))} |"
                )
            lines.append("")
        lines += [
            f"The JSON Schema (`gamellm schema {name}`):",
            "",
            "```json",
            json.dumps(schema, indent=2),
            "```",
        ]
        return self.parse_text_to_nodes("\n".join(lines))


# ---------------------------------------------------------------------------------------------
# Benchmark results


def _value(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, dict | list):
        return "`" + json.dumps(value, separators=(",", ":")) + "`"
    return str(value)


class BenchmarksDirective(SphinxDirective):
    """``gamellm-benchmarks FILE``: the recorded JSON lines of one benchmark run, as tables."""

    required_arguments = 1
    option_spec: ClassVar[dict[str, Any]] = {"kinds": directives.unchanged}

    def run(self) -> list[nodes.Node]:
        path = RESULTS / f"{self.arguments[0]}.jsonl"
        self.env.note_dependency(str(path))
        if not path.exists():
            raise self.error(f"gamellm-benchmarks: no recorded results {path.relative_to(ROOT)}")
        stamp: dict[str, Any] = {}
        groups: dict[str, list[dict[str, Any]]] = {}
        for number, text in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if not text.strip():
                continue
            try:
                line = json.loads(text)
            except json.JSONDecodeError as exc:
                raise self.error(f"{path.name}:{number}: not JSON ({exc})") from None
            if "stamp" in line:
                stamp = line["stamp"]
                continue
            kind = str(line.get("benchmark") or line.get("bench") or "")
            if not kind:  # lines without a name: one table per shape of line
                kind = "lines with " + ", ".join(list(line)[:3])
            groups.setdefault(kind, []).append(line)
        wanted = self.options.get("kinds")
        if wanted:
            groups = {k: v for k, v in groups.items() if k in wanted.split()}
        lines = []
        if stamp:
            lines += [
                f"Recorded {stamp.get('date', '?')} at commit `{stamp.get('commit', '?')}` on "
                f"{stamp.get('cpu', '?')} ({stamp.get('cores', '?')} cores), load average "
                f"{stamp.get('load_before', '?')} before and {stamp.get('load_after', '?')} after; "
                f"command `{stamp.get('command', '?')}`.",
                "",
            ]
        for kind, rows in groups.items():
            keys: list[str] = []
            for row in rows:
                keys += [k for k in row if k not in keys and k not in ("benchmark", "bench")]
            lines += [f"**{kind}**", "", "| " + " | ".join(keys) + " |"]
            lines.append("|" + " --- |" * len(keys))
            for row in rows:
                cells = (_cell(_value(row[k])) if k in row else "" for k in keys)
                lines.append("| " + " | ".join(cells) + " |")
            lines.append("")
        return self.parse_text_to_nodes("\n".join(lines))


# ---------------------------------------------------------------------------------------------
# Executed command examples


def _log_time(docname: str, command: str, seconds: float) -> None:
    """One JSON line per example command in $GAMELLM_DOCS_TIMES, to see what the build spends."""
    path = os.environ.get("GAMELLM_DOCS_TIMES")
    if path:
        with open(path, "a", encoding="utf-8") as out:
            row = {"doc": docname, "command": command, "s": round(seconds, 2)}
            out.write(json.dumps(row) + "\n")


def _scratch(app: Sphinx) -> Path:
    folder = getattr(app, "gamellm_scratch", None)
    if folder is None:
        folder = Path(tempfile.mkdtemp(prefix="gamellm-docs-"))
        (folder / "examples").symlink_to(ROOT / "examples")
        app.gamellm_scratch = folder
    return folder


class RunDirective(SphinxDirective):
    """``gamellm-run``: each content line is a command, run in order in one scratch folder.

    ``:server:`` starts llama.cpp's OpenAI-compatible server on the embedded model for the
    block and replaces ``$PORT`` in the commands with its port; ``:env: NAME=VALUE ...`` sets
    environment variables (``{root}`` is the repository root); ``:image: PATH`` shows a figure
    the commands wrote.
    """

    has_content = True
    option_spec: ClassVar[dict[str, Any]] = {
        "returncode": directives.nonnegative_int,
        "lines": directives.nonnegative_int,
        "timeout": directives.positive_int,
        "hide-output": directives.flag,
        "image": directives.unchanged,
        "alt": directives.unchanged,
        "server": directives.flag,
        "env": directives.unchanged,
    }

    def run(self) -> list[nodes.Node]:
        if self.env.app.builder.name == "doctest":  # the commands run once, in the HTML build
            return []
        folder = _scratch(self.env.app)
        env = {
            **os.environ,
            "MPLBACKEND": "Agg",
            "GAMELLM_CACHE_DIR": str(folder / "cache"),
            "COLUMNS": "100",
            "NO_COLOR": "1",
        }
        env.pop("GAMELLM_MODEL", None)
        for item in self.options.get("env", "").split():
            name, sep, value = item.partition("=")
            if not sep:
                raise self.error(f"gamellm-run: :env: expects NAME=VALUE, got {item!r}")
            env[name] = value.replace("{root}", str(ROOT))
        if "server" in self.options:
            if str(ROOT) not in sys.path:  # the repository's devtools (not part of gamellm)
                sys.path.insert(0, str(ROOT))
            from devtools.serve import EmbeddedServer

            env["OPENAI_API_KEY"] = "dummy"
            server = EmbeddedServer(n_ctx=4096)
            with server:
                shown = self._run_all(folder, env, server.port)
        else:
            shown = self._run_all(folder, env, None)
        block = nodes.literal_block("\n".join(shown), "\n".join(shown))
        block["language"] = "console"
        out: list[nodes.Node] = [block]
        for image in self.options.get("image", "").split():
            out.append(self._image(folder / image))
        return out

    def _run_all(self, folder: Path, env: dict[str, str], port: int | None) -> list[str]:
        expected = self.options.get("returncode", 0)
        keep = self.options.get("lines", 25)
        shown: list[str] = []
        for command in self.content:
            if not command.strip():
                continue
            if port is not None:
                command = command.replace("$PORT", str(port))
            argv = shlex.split(command)
            if argv[0] != "gamellm":
                raise self.error(f"gamellm-run: only gamellm commands are run, got {command!r}")
            argv = [sys.executable, "-m", "gamellm", *argv[1:]]
            started = time.monotonic()
            try:
                done = subprocess.run(
                    argv,
                    cwd=folder,
                    env=env,
                    capture_output=True,
                    text=True,
                    timeout=self.options.get("timeout", 600),
                    check=False,
                )
            except subprocess.TimeoutExpired:
                raise self.error(f"gamellm-run: {command!r} did not finish in time") from None
            _log_time(self.env.docname, command, time.monotonic() - started)
            output = (done.stdout + done.stderr).rstrip().splitlines()
            if done.returncode != expected:
                logger.warning(
                    "gamellm-run: %r exited %d, expected %d:\n%s",
                    command,
                    done.returncode,
                    expected,
                    "\n".join(output[-30:]),
                    location=(self.env.docname, self.lineno),
                )
            shown.append(f"$ {command}")
            if "hide-output" not in self.options:
                if len(output) > keep:
                    output = [*output[:keep], f"... ({len(output) - keep} more lines)"]
                shown += output
        return shown

    def _image(self, made: Path) -> nodes.Node:
        """A figure the commands wrote, embedded in the page as a data URI: the build writes
        nothing into the source tree, and the figure needs no file beside the page."""
        if not made.exists():
            raise self.error(f"gamellm-run: the commands wrote no {made.name}")
        kinds = {".png": "image/png", ".svg": "image/svg+xml", ".jpg": "image/jpeg"}
        kind = kinds.get(made.suffix.lower())
        if kind is None:
            raise self.error(f"gamellm-run: cannot show {made.name} (png, svg or jpg)")
        data = base64.b64encode(made.read_bytes()).decode("ascii")
        return nodes.image(uri=f"data:{kind};base64,{data}", alt=self.options.get("alt", made.name))


# ---------------------------------------------------------------------------------------------


def _check_complete(app: Sphinx, env: Any) -> None:
    """Every command and every file format is documented somewhere on the site."""
    documented = getattr(env, "gamellm_cli_documented", set())
    for name in sorted(set(_commands()) - documented - {""}):
        logger.warning("gamellm %s has no gamellm-cli reference on the site", name)
    formats = getattr(env, "gamellm_schemas_documented", set())
    for name in sorted(set(_schemas()) - formats):
        logger.warning("file format %r has no gamellm-schema reference on the site", name)


def _merge(app: Sphinx, env: Any, docnames: Any, other: Any) -> None:
    for attr in ("gamellm_cli_documented", "gamellm_schemas_documented"):
        merged = getattr(env, attr, set()) | getattr(other, attr, set())
        setattr(env, attr, merged)


def _cleanup(app: Sphinx, exception: Exception | None) -> None:
    folder = getattr(app, "gamellm_scratch", None)
    if folder is not None:
        shutil.rmtree(folder, ignore_errors=True)


def _first_argument(text: str) -> str:
    """`T` of the annotation text `Annotated[T, ...]`."""
    depth = 0
    start = len("Annotated[")
    for index in range(start, len(text)):
        char = text[index]
        if char in "([{":
            depth += 1
        elif char in ")]}":
            depth -= 1
        elif char == "," and depth == 0:
            return text[start:index].strip()
    return text


def _without_metadata(render: Any) -> Any:
    def plain(annotation: Any, *args: Any, **kwargs: Any) -> Any:
        if typing.get_origin(annotation) is typing.Annotated:
            annotation = typing.get_args(annotation)[0]
        elif isinstance(annotation, str) and annotation.startswith("Annotated["):
            annotation = _first_argument(annotation)
        return render(annotation, *args, **kwargs)

    return plain


def _render_annotated_as_their_type() -> None:
    """Show `Annotated[T, ...]` as `T` in the API pages. The metadata of a format's or a
    knob's field (pydantic's FieldInfo, its constraints, a Knob) is rendered by its repr, which
    the page would read as type names; the ranges and flags are on the formats and CLI pages."""
    import sphinx.util.typing as sphinx_typing

    originals = [sphinx_typing.stringify_annotation, sphinx_typing.restify]
    replacements = {id(f): _without_metadata(f) for f in originals}
    for module in list(sys.modules.values()):
        if not getattr(module, "__name__", "").startswith("sphinx"):
            continue
        for name in ("stringify_annotation", "restify"):
            found = getattr(module, name, None)
            if found is not None and id(found) in replacements:
                setattr(module, name, replacements[id(found)])


def _napoleon_leaves_attributes_alone(app: Sphinx) -> None:
    """Napoleon reads an attribute docstring's first line "A: B" as type A, description B. The
    fields' docstrings are sentences ("When the run started: ..."), never inline types, and
    their types come from the annotations; so napoleon's handler skips attributes and data."""
    listeners = app.events.listeners.get("autodoc-process-docstring", [])
    for index, listener in enumerate(listeners):
        handler = listener.handler
        if getattr(handler, "__module__", "") != "sphinx.ext.napoleon":
            continue

        def skipping(app: Sphinx, what: str, *args: Any, _inner: Any = handler) -> None:
            if what not in ("attribute", "data", "property"):
                _inner(app, what, *args)

        listeners[index] = listener._replace(handler=skipping)


def _skip_parametrized_models(
    app: Sphinx, what: str, name: str, obj: Any, skip: bool, options: Any
) -> bool | None:
    """A module-level alias of a parametrized generic model (`RunRecord[Any]`, `RootModel[...]`)
    is the generic class again under another name: documented once, where it is defined."""
    metadata = getattr(obj, "__pydantic_generic_metadata__", None)
    if isinstance(obj, type) and metadata and metadata.get("origin") is not None:
        return True
    return None


class IndexedPythonDomain(PythonDomain):
    """Sphinx's Python domain, told at once when a name matches no documented object at all.

    A cross-reference that no exact lookup resolves (`int`, `Path`, a numpy type in a hint)
    makes Sphinx scan every documented name for one that ends in it, and the API pages' type
    hints ask that thousands of times. Once every page is read (`_index_last_parts`), the
    domain holds the last dotted part of each documented name; a name whose last part is not
    among them can match nothing, by exact lookup or by the scan, and gets no match at once.
    Every other name is looked up by Sphinx as before."""

    last_parts: frozenset[str] | None = None

    def find_obj(
        self,
        env: Any,
        modname: str,
        classname: str,
        name: str,
        type: str | None,
        searchmode: int = 0,
    ) -> list[Any]:
        parts = self.last_parts
        if parts is not None and name.removesuffix("()").rsplit(".", 1)[-1] not in parts:
            return []
        return super().find_obj(env, modname, classname, name, type, searchmode)


def _index_last_parts(app: Sphinx, env: Any) -> None:
    """The documented names are final once every page is read and merged: index them."""
    domain = env.get_domain("py")
    if isinstance(domain, IndexedPythonDomain):
        domain.last_parts = frozenset(name.rsplit(".", 1)[-1] for name in domain.objects)


def _forget_last_parts(app: Sphinx, env: Any, *args: Any) -> None:
    """Pages are about to be read again: documented names may come and go."""
    domain = env.get_domain("py")
    if isinstance(domain, IndexedPythonDomain):
        domain.last_parts = None


def setup(app: Sphinx) -> dict[str, Any]:
    _render_annotated_as_their_type()
    app.connect("builder-inited", lambda app: _render_annotated_as_their_type())
    app.connect("builder-inited", _napoleon_leaves_attributes_alone)
    # one scratch folder made before a parallel read forks, so every reader shares it (and the
    # embedded model's answer cache in it) and the main process removes it at the end
    app.connect("builder-inited", _scratch)
    app.connect("autodoc-skip-member", _skip_parametrized_models)
    app.add_directive("gamellm-cli", CliDirective)
    app.add_directive("gamellm-schema", SchemaDirective)
    app.add_directive("gamellm-benchmarks", BenchmarksDirective)
    app.add_directive("gamellm-run", RunDirective)
    app.connect("env-check-consistency", _check_complete)
    app.connect("env-merge-info", _merge)
    app.connect("build-finished", _cleanup)
    app.add_domain(IndexedPythonDomain, override=True)
    app.connect("env-before-read-docs", _forget_last_parts)
    app.connect("env-updated", _index_last_parts)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
