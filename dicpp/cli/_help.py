"""Help texts without the docstrings' markup: what ``--help`` prints is plain text.

The commands' descriptions come from their modules' docstrings, written for the API
pages in reStructuredText and numpydoc: double backticks around literals, roles such as
``:func:`...```, single backticks around references. A terminal shows them verbatim, so
`plain_text` takes them off, and `plain_help` makes every parser of a command (its
subcommands' too) print its description, epilog and option help through it.

Examples
--------
>>> plain_text("The ``dicpp`` command: see `dicpp.cli.world` and :func:`~dicpp.world.load`.")
'The dicpp command: see dicpp.cli.world and load.'
>>> plain_text("Usage::")
'Usage:'
"""

from __future__ import annotations

import argparse
import re

__all__ = ["PlainHelpFormatter", "plain_help", "plain_text"]

# :func:`x`, :py:meth:`x`, :class:`~a.b` (the tilde shows only the last name)
_ROLE = re.compile(r":(?:[a-z]+:)?[a-z]+:`(~?)([^`]+)`")
_LITERAL = re.compile(r"``(.+?)``")
_REFERENCE = re.compile(r"`(~?)([^`]+)`_{0,2}")
_STRONG = re.compile(r"\*\*([^*]+)\*\*")


def _name(m: re.Match) -> str:
    tilde, target = m.group(1), m.group(2)
    return target.rsplit(".", 1)[-1] if tilde else target


def plain_text(text: str) -> str:
    """``text`` without reStructuredText roles, literals, references and strong emphasis.

    A literal block's ``::`` becomes one colon. Anything else is left as it is.

    Examples
    --------
    >>> plain_text(":py:class:`dicpp.Environment` and `~dicpp.errors.InputError`_")
    'dicpp.Environment and InputError'
    >>> plain_text("**no** markup, a * b and 2`s left")
    'no markup, a * b and 2`s left'
    """
    text = _ROLE.sub(_name, text)
    text = _LITERAL.sub(r"\1", text)
    text = _REFERENCE.sub(_name, text)
    text = _STRONG.sub(r"\1", text)
    return re.sub(r"(\S)::(\s|$)", r"\1:\2", text)


class PlainHelpFormatter(argparse.HelpFormatter):
    """argparse's formatter, with `plain_text` applied to descriptions, epilogs and help."""

    def _format_text(self, text: str) -> str:
        return super()._format_text(plain_text(text))

    def _expand_help(self, action: argparse.Action) -> str:
        return plain_text(super()._expand_help(action))


def plain_help(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """``parser`` and every subcommand parser below it print their help as plain text.

    Returns ``parser``.
    """
    parser.formatter_class = PlainHelpFormatter
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                plain_help(sub)
    return parser
