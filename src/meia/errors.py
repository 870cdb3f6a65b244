"""Errors shared by every layer.

`BadInput` is what a user can fix (unknown name, bad seed, malformed file); the
CLI turns it into exit code 2 with its message as one line on stderr.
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
