"""Every command line the README shows: each option it names exists on that command, each concrete
example parses, and the quick ones run (the long ones, demo and the protocols, run in their own
tests and in the benchmarks)."""

import re
import shlex
from pathlib import Path

import pytest

from pipeline.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]


def _readme_commands() -> list[str]:
    """The README's `grasp-transfer ...` lines in its sh blocks, continuation lines joined, comments cut."""
    text = (ROOT / "README.md").read_text()
    lines = []
    for block in re.findall(r"```sh\n(.*?)```", text, re.S):
        joined = re.sub(r"\n\s+(?=\[|--)", " ", block)  # a synopsis continued on the next line
        for line in joined.splitlines():
            line = re.sub(r"\s+#.*$", "", line).strip()
            if line.startswith("grasp-transfer "):
                lines.append(line)
    return lines


def _subcommands():
    parser = build_parser()
    action = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return action.choices


COMMANDS = _readme_commands()


def test_the_readme_shows_every_command():
    shown = {line.split()[1] for line in COMMANDS}
    assert set(_subcommands()) - shown <= {"bench-batch"}, set(_subcommands()) - shown


@pytest.mark.parametrize("line", COMMANDS)
def test_every_option_the_readme_names_exists(line):
    name = line.split()[1]
    sub = _subcommands()[name]
    known = {s for a in sub._actions for s in a.option_strings}
    named = set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", line))
    assert named <= known, (line, named - known)


CONCRETE = [line for line in COMMANDS if not re.search(r"[\[(]|\b[A-Z]{2,}\b", line)]


@pytest.mark.parametrize("line", CONCRETE)
def test_every_concrete_example_parses(line):
    args = build_parser().parse_args(shlex.split(line)[1:])
    assert callable(args.func)


@pytest.mark.parametrize(
    "argv",
    [
        ["hands"],
        ["demos", "--hand", "dlr_hand_2"],
        ["objects", "--json", "-"],
        ["bench-fk", "--n", "20", "--n-drake", "5", "--repeats", "1"],
    ],
)
def test_the_quick_commands_run(argv, capsys):
    assert main(argv) == 0
    assert capsys.readouterr().out.strip()


@pytest.mark.parametrize("line", [c for c in CONCRETE if "--scenario-text" in c])
def test_the_scenario_text_of_an_example_is_a_valid_scenario(line):
    from pipeline.scenario import load_scenario

    args = build_parser().parse_args(shlex.split(line)[1:])
    load_scenario(args.scenario, args.scenario_text)  # unknown keys or bad values raise


@pytest.mark.slow
@pytest.mark.parametrize("line", [c for c in CONCRETE if c.split()[1] == "plan"])
def test_the_readme_plan_examples_run(line, tmp_path, monkeypatch):
    import json

    monkeypatch.chdir(tmp_path)
    assert main(shlex.split(line)[1:]) == 0
    assert json.loads((tmp_path / "plan.json").read_text())["clusters"]
