"""Errors shared by every layer.

`BadInput` is what a user can fix (unknown name, bad seed, malformed file); the
CLI turns it into exit code 2 with its message as one line on stderr. `ModelFailure`
(a model that cannot be reached, refuses the key or keeps timing out) and any other
error are exit code 1; `Interrupted` (SIGINT, SIGTERM) is 130 or 143.
"""


class MeiaError(Exception):
    """Base class of the package's own errors."""


class BadInput(MeiaError, ValueError):
    """Input a user can correct: the message names the bad value and what is allowed."""


class DependencyMissing(MeiaError, ImportError):
    """An optional dependency is not installed; the message gives the install command."""


def require(module: str, extra: str):
    """Import `module` or raise `DependencyMissing` naming the extra that provides it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:  # pragma: no cover - exercised only without extras
        raise DependencyMissing(
            f"{module} is not installed; install it with: pip install 'meia[{extra}]'"
        ) from exc


class ModelFailure(MeiaError):
    """The model could not be reached, refused the key or kept timing out: the run failed (exit code 1)."""


class Interrupted(BaseException):
    """SIGINT or SIGTERM arrived; raised by the CLI's signal handlers (a BaseException, so that code which
    records an episode's `Exception` as its result does not swallow it). `code` is the exit code: 130 for
    SIGINT, 143 for SIGTERM (128 + the signal number)."""

    def __init__(self, signum: int):
        import signal

        self.signum = int(signum)
        self.name = signal.Signals(signum).name
        self.code = 128 + self.signum
        super().__init__(f"interrupted by {self.name}")
