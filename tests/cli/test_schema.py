"""`gamellm schema`: the list, one schema, every schema written to a folder, unknown names; and
every registered schema is a valid draft 2020-12 schema with a title and a description on the
document, every field and every definition."""

from __future__ import annotations

import json
import subprocess
import sys
from typing import Any

import pytest
from jsonschema import Draft202012Validator

from gamellm.cli import main
from gamellm.cli.schema import formats, schema  # the command registers every format
from gamellm.typed import DRAFT

NAMES = [
    "game",
    "scenario",
    "params",
    "run",
    "episode-record",
    "decision-record",
    "summary",
    "power",
    "tuning-round",
    "suite",
    "suite-summary",
    "sweep",
    "bank",
    "probe-answer",
    "probe-summary",
    "factored-game",
    "studio-check",
    "studio-tuning",
    "studio-open",
    "studio-design",
    "studio-edit",
    "studio-feedback",
]


def walk(schema: Any, path: str = "#") -> list[tuple[str, dict[str, Any]]]:
    """Every subschema of `schema` that is an object, with its JSON pointer-like path."""
    found: list[tuple[str, dict[str, Any]]] = []
    if isinstance(schema, dict):
        found.append((path, schema))
        for key, value in schema.items():
            if key in ("properties", "$defs", "patternProperties"):
                for name, sub in value.items():
                    found.extend(walk(sub, f"{path}/{key}/{name}"))
            elif key in ("items", "additionalProperties", "not", "if", "then", "else"):
                found.extend(walk(value, f"{path}/{key}"))
            elif key in ("anyOf", "oneOf", "allOf", "prefixItems"):
                for i, sub in enumerate(value):
                    found.extend(walk(sub, f"{path}/{key}/{i}"))
    return found


def test_every_format_is_registered():
    assert list(formats()) == NAMES


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.slow
def test_each_schema_is_valid_and_described_throughout(name):
    built = schema(name)
    Draft202012Validator.check_schema(built)
    assert built["$schema"] == DRAFT and built["$id"] == f"gamellm:{name}"
    named = 0
    for path, sub in walk(built):
        parts = path.split("/")
        if "if" in parts:  # the condition of a conditional part names no field
            continue
        if path == "#" or (len(parts) > 2 and parts[-2] in ("properties", "$defs")):
            assert sub.get("title") and sub.get("description"), f"{name}: {path}"
            named += 1
    assert named >= 1 + len(built.get("properties", {}))  # the document and each field


def test_the_scenario_schema_refines_expect_with_the_tuning_conditions():
    scenario = schema("scenario")
    expect = scenario["properties"]["expect"]
    valid = Draft202012Validator({"$schema": DRAFT, "$defs": scenario["$defs"], **expect})
    assert valid.is_valid({"overtake": {"who": "Green", "whom": "Red"}})
    assert not valid.is_valid({"overtake": {"who": "Green"}})


def test_the_list_names_every_format_once(capsys):
    assert main(["schema"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in out] == NAMES
    assert all(len(line.split(None, 1)) == 2 for line in out)


def test_one_schema_is_printed_as_indented_json(capsys):
    assert main(["schema", "scenario"]) == 0
    text = capsys.readouterr().out
    assert json.loads(text) == schema("scenario")
    assert text.startswith('{\n  "$schema"')


def test_out_writes_every_schema_or_the_one_named(tmp_path, capsys):
    assert main(["schema", "--out", str(tmp_path / "all")]) == 0
    written = sorted(p.name for p in (tmp_path / "all").iterdir())
    assert written == sorted(f"{name}.schema.json" for name in NAMES)
    for name in NAMES:
        text = (tmp_path / "all" / f"{name}.schema.json").read_text(encoding="utf-8")
        assert json.loads(text) == schema(name)
    assert main(["schema", "game", "--out", str(tmp_path / "one")]) == 0
    assert [p.name for p in (tmp_path / "one").iterdir()] == ["game.schema.json"]
    assert capsys.readouterr().out == ""


def test_an_unknown_name_is_exit_2_with_one_line(capsys):
    assert main(["schema", "games"]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and captured.out == ""
    assert "'games'" in lines[0] and all(name in lines[0] for name in NAMES)


@pytest.mark.slow
def test_the_studio_request_formats_need_no_studio_extra():
    code = (
        "import sys\nsys.modules['fastapi'] = None\nsys.modules['uvicorn'] = None\n"
        "from gamellm.cli import main\nsys.exit(main(['schema', 'studio-tuning']))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["$id"] == "gamellm:studio-tuning"
