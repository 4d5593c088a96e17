"""Errors meant for people: the CLI prints their message as one line and exits non-zero."""


class UserError(Exception):
    """Bad input from the user (scenario, option value, file); the message says what to do."""


class ScenarioError(UserError):
    """A scenario, network or demand file that cannot be used."""


def one_line(error: BaseException) -> str:
    """An error's message on one line (SUMO's and XML parsers' span several)."""
    return " ".join(str(error).split())
