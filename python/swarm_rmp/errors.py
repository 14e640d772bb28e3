"""The exceptions swarm_rmp raises, each with the message the ``swarm-rmp`` command prints.

Every one is a :class:`SwarmRmpError`; each is also the built-in exception its kind fits, so
that ``except ValueError`` catches bad input as it would anywhere else in Python.

>>> import swarm_rmp
>>> try:
...     swarm_rmp.Scenario.builtin("no-such-scenario")
... except swarm_rmp.InputError as e:
...     print(str(e).split(":")[0])
invalid scenario name
"""


class SwarmRmpError(Exception):
    """Anything swarm_rmp refuses or fails at.

    ``partial``: where ``Scenario.run`` failed after keeping states beyond its start (a run
    that diverged, a metric that became singular), the :class:`RunResult` of the run up to its
    failure — its states, its summary with the error under ``"failure"``, its viewer — as
    ``swarm-rmp run`` writes them; otherwise ``None``.
    """

    partial = None


class InputError(SwarmRmpError, ValueError):
    """Bad input: a malformed scenario (its key and line named), an argument of the wrong
    shape or value, a robot index out of range, a NaN in a state."""


class SimulationError(SwarmRmpError, RuntimeError):
    """A run that failed: a singular metric, an untrusted centralized solve, a diverging
    integration (the step and robot named)."""


class DeviceError(SwarmRmpError, RuntimeError):
    """No GPU adapter, or a GPU that failed."""


class FileError(SwarmRmpError, OSError):
    """A file that could not be read or written (its path named)."""
