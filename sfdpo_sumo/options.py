"""Settings as dataclass fields, and the command line generated from them.

Each setting is written once, as a field of a config dataclass (train.trainer.TrainConfig, the
commands' options in cli.py): its default, its help, its bounds and choices. `add_options` turns
the fields into argparse options (`--steps-per-iteration` for `steps_per_iteration`; KEY=VALUE
pairs for dict fields such as `--set` and `--algo-set`), `from_args` builds the dataclass back from
the parsed arguments, and `check` applies the same bounds to a dataclass made in code.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import types
import typing
from collections.abc import Callable, Sequence
from typing import Any

from sfdpo_sumo.errors import UserError


def option(
    default: Any,
    help: str,
    *,
    minimum: int | None = None,
    choices: Sequence[str] | None = None,
    flag: str | None = None,
    positional: bool | str = False,
    required: bool = False,
    metavar: str | None = None,
) -> Any:
    """A dataclass field that is also a command-line option. A dict default means KEY=VALUE pairs
    (values read as JSON where they parse, else as text); a list default, a flag that may be repeated
    (each time one more element). positional: an argument, not an option (True: one; "*" or "+": a
    list field's nargs). metavar: the value's name in --help."""
    metadata = {
        "help": help,
        "minimum": minimum,
        "choices": choices,
        "flag": flag,
        "positional": positional,
        "required": required,
        "metavar": metavar,
    }
    if isinstance(default, dict | list):
        return dataclasses.field(default_factory=lambda: type(default)(default), metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def _options(cls: type) -> list[tuple[dataclasses.Field, Any]]:
    hints = typing.get_type_hints(cls)
    return [(f, hints[f.name]) for f in dataclasses.fields(cls) if "help" in f.metadata]


def flag_of(f: dataclasses.Field) -> str:
    return f.metadata["flag"] or "--" + f.name.replace("_", "-")


def _default(f: dataclasses.Field) -> Any:
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return f.default


def _int_at_least(minimum: int | None) -> Callable[[str], int]:
    """argparse type: a whole number (>= minimum), with a message that says so."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if minimum is not None and value < minimum:
            raise argparse.ArgumentTypeError(f"{text!r} must be >= {minimum}")
        return value

    return parse


def _scalar(hint: Any) -> Any:
    """The type of `X | None`, or the hint itself."""
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        (inner,) = [a for a in typing.get_args(hint) if a is not type(None)]
        return inner
    return hint


def add_options(parser: argparse.ArgumentParser, cls: type) -> None:
    """One argparse option per field of `cls` made with `option`, its help ending in its default."""
    for f, hint in _options(cls):
        default, meta = _default(f), f.metadata
        kind = _scalar(hint)
        help_text = meta["help"]
        if typing.get_origin(kind) is dict:
            parser.add_argument(flag_of(f), dest=f.name, nargs="*", default=[], metavar="KEY=VALUE", help=help_text)
            continue
        if kind is bool:
            parser.add_argument(flag_of(f), dest=f.name, action="store_true", help=help_text)
            continue
        if typing.get_origin(kind) is list and not meta["positional"]:  # a flag that may be repeated
            (element,) = typing.get_args(kind)
            parser.add_argument(
                flag_of(f),
                dest=f.name,
                action="append",
                type=element,
                default=[],
                required=meta["required"],
                metavar=meta["metavar"],
                help=help_text + " (may be repeated)",
            )
            continue
        parse: Callable[[str], Any] = _int_at_least(meta["minimum"]) if kind is int else kind
        if meta["positional"]:
            is_list = typing.get_origin(kind) is list
            element = typing.get_args(kind)[0] if is_list else kind
            nargs = str(meta["positional"]) if is_list else None
            parser.add_argument(f.name, nargs=nargs, type=element, help=help_text)
            continue
        if default not in (None, "") and not meta["required"]:
            help_text += f" (default: {default})"
        parser.add_argument(
            flag_of(f),
            dest=f.name,
            type=parse,
            default=default,
            choices=meta["choices"],
            required=meta["required"],
            metavar=meta["metavar"],
            help=help_text,
        )


def option_value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def pairs(items: Sequence[str], flag: str) -> dict[str, Any]:
    """KEY=VALUE strings as a dict, values read as JSON where they parse."""
    options = {}
    for pair in items:
        if "=" not in pair:
            raise UserError(f"{flag} expects KEY=VALUE, got {pair!r}")
        key, value = pair.split("=", 1)
        options[key.strip()] = option_value(value)
    return options


def from_args(cls: type, args: argparse.Namespace, **overrides: Any) -> Any:
    """The dataclass `cls` from parsed arguments (KEY=VALUE lists become dicts)."""
    values = {}
    for f, hint in _options(cls):
        value = getattr(args, f.name)
        if typing.get_origin(_scalar(hint)) is dict:
            value = pairs(value, flag_of(f))
        values[f.name] = value
    return cls(**{**values, **overrides})


def check(instance: Any) -> None:
    """The fields' bounds and choices, for a dataclass made in code (argparse checks them for the CLI)."""
    for f, _ in _options(type(instance)):
        value, meta = getattr(instance, f.name), f.metadata
        if meta["minimum"] is not None and value < meta["minimum"]:
            raise UserError(f"{flag_of(f)} must be >= {meta['minimum']}, got {value}")
        if meta["choices"] is not None and value not in meta["choices"]:
            raise UserError(f"{flag_of(f)} must be one of {', '.join(meta['choices'])}, got {value!r}")


def check_typed(config_class: type, values: dict[str, Any], flag: str) -> None:
    """KEY=VALUE settings of a config dataclass (a method's PPO config): every key one of its fields,
    every value of the field's type, else one line that names the field, its type and its default."""
    hints = typing.get_type_hints(config_class)
    fields = {f.name: f for f in dataclasses.fields(config_class)}
    for key, value in values.items():
        if key not in fields:
            raise UserError(f"{flag}: unknown key {key!r}; known: {', '.join(fields)}")
        if not _fits(value, hints[key]):
            raise UserError(
                f"{flag} {key}={json.dumps(value)}: {config_class.__name__}.{key} is {_type_name(hints[key])} "
                f"(default {json.dumps(_default(fields[key]))})"
            )


def _fits(value: Any, hint: Any) -> bool:
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        return any(_fits(value, option) for option in typing.get_args(hint))
    if hint is type(None):
        return value is None
    if hint is bool:
        return isinstance(value, bool)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if hint is float:
        return isinstance(value, int | float) and not isinstance(value, bool)
    if hint is str:
        return isinstance(value, str)
    if typing.get_origin(hint) is tuple:  # tuple[int, ...]: a JSON list
        (element, *_) = typing.get_args(hint)
        return isinstance(value, list | tuple) and all(_fits(v, element) for v in value)
    return True


def _type_name(hint: Any) -> str:
    if isinstance(hint, types.UnionType) or typing.get_origin(hint) is typing.Union:
        return " or ".join(_type_name(a) for a in typing.get_args(hint))
    if hint is type(None):
        return "null"
    if typing.get_origin(hint) is tuple:
        return f"a list of {_type_name(typing.get_args(hint)[0])}"
    return {bool: "true or false", int: "a whole number", float: "a number", str: "text"}.get(hint, str(hint))


def describe(config_class: type) -> str:
    """One line per field of a config dataclass: name=default (for --help)."""
    return ", ".join(f"{f.name}={json.dumps(_default(f))}" for f in dataclasses.fields(config_class))


__all__ = ["add_options", "check", "check_typed", "describe", "from_args", "option", "pairs"]
