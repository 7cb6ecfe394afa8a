"""Hydra's command line with flags anywhere: `python -m carrt.run planner=rrt -m seed='range(9)'`.

Hydra 1.3 parses its command line with `parse_args`, and argparse takes positional arguments
(the overrides) only up to the first flag, so `planner=rrt -m seed=1` fails with "unrecognized
arguments: seed=1". `hydra_argv` moves every override before the flags, keeping each flag with
its value, so that flags may stand before, between or after the overrides. A flag whose value
is optional (`--info [WHAT]`) takes the next word only when it is one of its choices, so
`--info planner=rrt` asks for all the info with that override.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from hydra._internal.utils import get_args_parser


def _flags(parser: argparse.ArgumentParser) -> dict[str, argparse.Action]:
    return {option: action for action in parser._actions for option in action.option_strings}


def hydra_argv(argv: Sequence[str]) -> list[str]:
    """`argv` (without the program) with its overrides first and its flags after them."""
    flags = _flags(get_args_parser())
    overrides: list[str] = []
    options: list[str] = []
    rest: list[str] = []
    words = list(argv)
    i = 0
    while i < len(words):
        word = words[i]
        i += 1
        if word == "--":  # everything after it is positional, as argparse has it
            rest = words[i - 1 :]
            break
        name = word.split("=", 1)[0]
        if word.startswith("--") and name not in flags:  # argparse's unique abbreviations
            longer = [flag for flag in flags if flag.startswith(name)]
            if len({id(flags[flag]) for flag in longer}) == 1:
                name = longer[0]
        action = flags.get(name) if word.startswith("-") else None
        if action is None:
            overrides.append(word)
            continue
        options.append(word)
        if "=" in word or action.nargs == 0:
            continue
        if action.nargs == "?":
            if i < len(words) and action.choices is not None and words[i] in action.choices:
                options.append(words[i])
                i += 1
        elif i < len(words):  # one value, whatever it looks like
            options.append(words[i])
            i += 1
    return [*overrides, *options, *rest]
