"""The one exception family of the host tools: expected failures, printed as one line by the CLI."""


class RedarmError(Exception):
    """An expected failure with a message a user can act on (bad input, unreachable target...)."""


class InputError(RedarmError):
    """A bad argument: NaN, out of range, malformed."""


class UnreachableError(RedarmError):
    """A target no configuration within the limits can reach."""
