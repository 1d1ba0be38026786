"""Typed exceptions of varistiff.

Every error names the offending ``parameter``, its ``value`` and, where one exists, the
valid range ``valid_min``/``valid_max``. All derive from :class:`VaristiffError`, itself a
``ValueError``, so ``except ValueError`` keeps working.
"""

from __future__ import annotations


class VaristiffError(ValueError):
    """Base class of varistiff errors."""

    def __init__(
        self,
        message: str,
        parameter: str | None = None,
        value: float | None = None,
        valid_min: float | None = None,
        valid_max: float | None = None,
    ) -> None:
        super().__init__(message)
        self.parameter = parameter
        self.value = value
        self.valid_min = valid_min
        self.valid_max = valid_max


class ParameterError(VaristiffError):
    """A parameter is non-finite, of the wrong sign, or outside its valid range."""


class InfeasibleError(VaristiffError):
    """A torque/stiffness request outside the element's feasible envelope.

    For a stiffness request, ``valid_min``/``valid_max`` give the feasible stiffness
    interval (N m/rad) at the requested torque.
    """


class ConvergenceError(VaristiffError):
    """A numerical iteration did not converge within its budget.

    For an external solver (the throw's IPOPT), ``status`` is its return status (e.g.
    ``"Maximum_Iterations_Exceeded"``) and ``iterations`` the iterations it took (over all
    starts); both None for the core's own iterations. ``value`` is the smallest constraint
    violation reached, where there is one.
    """

    def __init__(
        self,
        message: str,
        parameter: str | None = None,
        value: float | None = None,
        valid_min: float | None = None,
        valid_max: float | None = None,
        *,
        status: str | None = None,
        iterations: int | None = None,
    ) -> None:
        super().__init__(message, parameter, value, valid_min, valid_max)
        self.status = status
        self.iterations = iterations


class SimulationError(VaristiffError):
    """A simulation diverged or left the model's domain; ``partial`` holds what was computed."""

    partial = None


class UrdfError(VaristiffError):
    """A robot description (URDF) that cannot be loaded.

    ``element`` names the link or joint at fault (or the file), ``problem`` says what is
    wrong, ``kind`` is a short machine-readable tag (e.g. ``"missing_inertial"``,
    ``"non_positive_mass"``, ``"unsupported_joint_type"``, ``"not_a_tree"``, ``"file"``).
    """

    def __init__(
        self,
        message: str,
        element: str | None = None,
        problem: str | None = None,
        kind: str | None = None,
    ) -> None:
        super().__init__(message, parameter=element)
        self.element = element
        self.problem = problem
        self.kind = kind


class ResourceError(VaristiffError):
    """A run would need more memory than allowed (``value``: the estimate in bytes,
    ``valid_max``: the limit), or its log buffer could not be allocated. See
    docs/reliability.md for the limit and the remedies (shorter duration, ``log_rate``,
    streaming the log to a file)."""


class MissingDependencyError(VaristiffError, ImportError):
    """An optional dependency is not installed (``parameter``: the package, e.g.
    ``"pyarrow"``); the message names the extra that installs it."""


class SimulationInterrupted(KeyboardInterrupt):
    """A run stopped by Ctrl-C (SIGINT) or ``RunControl.cancel()``. ``result`` (also
    ``partial_result``) holds what was computed until then: a
    :class:`~varistiff.results.joint.SimulationResult`, a list of them for a batch, or the
    partial study of :func:`varistiff.studies.robustness.study`."""

    def __init__(self, message: str, result=None) -> None:
        super().__init__(message)
        self.result = result

    @property
    def partial_result(self):
        """The same object as ``result``: what was computed before the interruption."""
        return self.result
