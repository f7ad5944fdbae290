"""Every command's --help reads as written: a description, named values, no formatting debris."""

from __future__ import annotations

import argparse

import pytest

from gamellm.cli import build_parser, command_parsers


def commands() -> dict[str, argparse.ArgumentParser]:
    return command_parsers()


@pytest.mark.parametrize("name", sorted(commands()))
def test_help_text_is_clean(name: str) -> None:
    parser = commands()[name]
    text = parser.format_help()
    assert "%%" not in text and "`" not in text, text
    assert parser.description or name in ("",), f"gamellm {name}: no description"
    for action in parser._actions:
        if not action.option_strings or action.nargs == 0:
            continue
        if isinstance(action, argparse._VersionAction | argparse._HelpAction):
            continue
        assert action.help, f"gamellm {name} {action.option_strings[0]}: no help"
        assert action.metavar or action.choices, (
            f"gamellm {name} {action.option_strings[0]}: value shown as its dest; give a metavar"
        )


def test_version_flag(capsys: pytest.CaptureFixture[str]) -> None:
    from gamellm import __version__

    with pytest.raises(SystemExit) as stop:
        build_parser().parse_args(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"gamellm {__version__}"
