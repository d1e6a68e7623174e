"""Helpers shared by the command modules."""

from __future__ import annotations

import json
from typing import Any

import typer
from typer.core import TyperGroup

from ..jsonable import to_jsonable

__all__ = ["new_group", "print_json"]


class WholeHelpGroup(TyperGroup):
    """A command group whose command list shows each command's whole first sentence.

    click cuts a command's short help to what fits the rest of one line (about 45
    characters) and ends it with "..."; here it is wrapped onto further lines instead.
    """

    def format_commands(self, ctx: Any, formatter: Any) -> None:
        rows = []
        for name in self.list_commands(ctx):
            command = self.get_command(ctx, name)
            if command is not None and not command.hidden:
                rows.append((name, command.get_short_help_str(limit=10_000)))
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


def new_group(help_text: str) -> typer.Typer:
    """A typer group configured like the main program (plain errors, no completion)."""
    return typer.Typer(
        cls=WholeHelpGroup,
        help=help_text,
        add_completion=False,
        no_args_is_help=True,
        pretty_exceptions_enable=False,
        rich_markup_mode=None,
    )


def print_json(payload: dict[str, Any]) -> None:
    """Print one JSON object on stdout (numpy values converted; inf as the string "inf")."""
    typer.echo(json.dumps(to_jsonable(payload)))
