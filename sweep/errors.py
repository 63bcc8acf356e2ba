"""Errors of the sweep layer that are not bad input (bad input raises ``ValueError``)."""


class SweepError(RuntimeError):
    """A sweep could not go on: its store cannot be written or is in use, its scheduler does
    not answer or has no workers. The message names the path or address, says what was
    tried and what is kept, and how to go on."""
