"""Uploaded and edited scenarios: validated as the CLI validates them, errors on their line."""

from __future__ import annotations

import pytest
from studio_helpers import SCENARIO

from gamellm.cli import main


@pytest.fixture
def shipped_yaml(client):
    return client.get(f"/api/scenarios/{SCENARIO}").json()["yaml"]


def check(client, text):
    return client.post("/api/scenarios/check", json={"yaml": text})


def test_a_valid_scenario_comes_back_as_the_scene_to_draw(client, shipped_yaml):
    answer = check(client, shipped_yaml)
    assert answer.status_code == 200
    scene = answer.json()["scene"]
    assert scene["name"] == SCENARIO and [p["name"] for p in scene["players"]] == ["Red", "Green"]
    assert scene["expect"] == ["Green overtakes Red on the right", "Red stays in the left lane"]


@pytest.mark.parametrize(
    ("old", "new", "field", "words"),
    [
        ("x0: [0.0, 0.1, 0.0, 0.9]", "x0: [0.0, 0.1, 0.9]", "players[1].x0", "expected 4 numbers"),
        ("radius: 0.08\n", "radius: -1\n", "players[0].radius", "greater than 0"),
        ("walls: [-0.2, 0.2]", "walls: [0.2, -0.2]", "road.walls", "lower bound"),
        ("horizon: 50", "horizon: 5000", "horizon", "less than or equal to 400"),
        ("who: Green, whom: Red", "who: Blue, whom: Red", "expect.overtake.who", "unknown player"),
    ],
)
def test_errors_are_worded_as_the_cli_words_them_and_located(
    client, shipped_yaml, tmp_path, capsys, old, new, field, words
):
    text = shipped_yaml.replace(old, new, 1)
    assert text != shipped_yaml
    answer = check(client, text)
    assert answer.status_code == 422
    detail = answer.json()["detail"]
    assert detail["field"] == "yaml" and detail["yaml_field"] == field
    assert detail["message"].startswith(f"{field}: ") and words in detail["message"]
    line = text.splitlines()[detail["line"] - 1]
    assert field.split(".")[-1].split("[")[0] in line or "- name" in line
    # the CLI says exactly the same about the same file
    path = tmp_path / "scenario.yaml"
    path.write_text(text)
    command = "tune" if field.startswith("expect") else "drive"
    args = (
        [command, str(path), "--tuner", "baseline", "--feedback", "auto"]
        if command == "tune"
        else ["drive", str(path)]
    )
    assert main(args) == 2
    assert capsys.readouterr().err.strip().endswith(detail["message"])


def test_broken_yaml_names_its_line(client):
    answer = check(client, "name: x\nroad:\n  lanes: [1, 2\n")
    detail = answer.json()["detail"]
    assert answer.status_code == 422
    assert "not valid YAML (" in detail["message"] and " at line " in detail["message"]


def test_aliases_and_too_many_cars_are_refused(client, shipped_yaml):
    aliased = shipped_yaml.replace("radius: 0.08\n", "radius: &r 0.08\n", 1).replace(
        "radius: 0.08\n", "radius: *r\n", 1
    )
    answer = check(client, aliased)
    assert (
        answer.status_code == 422
        and "aliases are not allowed" in answer.json()["detail"]["message"]
    )
    players = "players:\n" + "".join(
        f"  - {{name: C{i}, x0: [{i}.0, 0.1, 0.0, 0.5], radius: 0.05}}\n" for i in range(7)
    )
    crowded = shipped_yaml[: shipped_yaml.index("players:")] + players
    answer = check(client, crowded)
    assert answer.status_code == 422 and answer.json()["detail"]["yaml_field"] == "players"


def test_a_start_with_a_bad_yaml_is_refused_with_the_line(client, shipped_yaml, runs):
    text = shipped_yaml.replace("x0: [0.0, 0.1, 0.0, 0.9]", "x0: nothing")
    answer = client.post("/api/tuning", json={"yaml": text})
    assert answer.status_code == 422 and answer.json()["detail"]["line"] is not None
    assert list(runs.iterdir()) == []  # no half-made run folder is left behind


def test_a_hostile_scenario_name_makes_a_safe_folder_name(client, shipped_yaml, runs):
    text = shipped_yaml.replace("name: tune_force_overtake", "name: ../../x/<b>")
    view = client.post("/api/tuning", json={"yaml": text, "tuner": "baseline"}).json()
    assert view["path"].startswith("tune-x-b-") and "/" not in view["path"]
    assert (runs / view["path"] / "scenario.yaml").is_file()
