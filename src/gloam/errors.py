"""Exception types. Every mistake a user can make raises a :class:`GloamError`;
the CLI prints its one-line message and exits with code 2."""

from __future__ import annotations


class GloamError(Exception):
    """Base class of the errors caused by the user's input or machine setup."""


class SceneError(GloamError):
    """A scene file or scene object is invalid (names the file and the key path)."""


class GLUnavailableError(GloamError):
    """No usable OpenGL 3.3 core context could be created."""


class OutputError(GloamError):
    """An output path cannot be written (unknown format, missing folder)."""


class ShaderCompileError(RuntimeError):
    """A GLSL program failed to compile or link: a bug in gloam, not user input.

    The message carries the failing source lines with context."""


class GLStateError(RuntimeError):
    """The GL recorded an error during a pass (checked with ``GLOAM_DEBUG=1``):
    a bug in gloam, not user input. The message names the pass."""


class GloamWarning(UserWarning):
    """Something in the input is likely a mistake, but gloam can still render it
    (a scene without lights, a camera inside an object). Shown once per message;
    the CLI prints it as one ``gloam: warning: ...`` line on stderr."""


def warn(message: str) -> None:
    """Issue a :class:`GloamWarning` (shown once per distinct message)."""
    import warnings

    warnings.warn(message, GloamWarning, stacklevel=3)
