"""Exceptions raised by quadpave.

The compiled core raises these classes by name, so they are defined in Python (some need
two bases, which Rust-defined exceptions cannot have).

* :class:`InvalidDomainError` (a :class:`ValueError`): the input is at fault — a bad domain
  (crossing edges, odd boundary node count, ...), a file that cannot be parsed, an invalid
  option. The message says where (file:line:column, loop, edge, coordinate).
* :class:`FileError` / :class:`MissingFileError`: a file cannot be read or written; also
  :class:`OSError` (and :class:`FileNotFoundError`) with ``errno`` and ``filename`` set.
* :class:`MeshingError` (a :class:`RuntimeError`): quadpave failed on a valid input. That
  is a bug; please report it with the input.
* :class:`MeshTimeoutError` (a :class:`MeshingError` and a :class:`TimeoutError`): the
  ``timeout`` given to :func:`quadpave.mesh` ran out.
"""

from __future__ import annotations

from typing import Optional

__all__ = [
    "QuadpaveError",
    "InvalidDomainError",
    "FileError",
    "MissingFileError",
    "MeshingError",
    "MeshTimeoutError",
]


class QuadpaveError(Exception):
    """Base class of every quadpave exception."""


class InvalidDomainError(QuadpaveError, ValueError):
    """The input (domain, file content, option) is invalid; the message says where.

    For parse errors of an input file, ``file``, ``line`` and ``column`` (1-based, 0 when
    unknown) are set as well.
    """

    file: Optional[str] = None
    line: Optional[int] = None
    column: Optional[int] = None


class FileError(OSError, InvalidDomainError):
    """A file could not be read or written (``errno``, ``strerror``, ``filename`` set)."""


class MissingFileError(FileError, FileNotFoundError):
    """An input file does not exist."""


class MeshingError(QuadpaveError, RuntimeError):
    """quadpave failed on a valid input (an internal error: please report it)."""


class MeshTimeoutError(MeshingError, TimeoutError):
    """Meshing was cancelled because the ``timeout`` ran out."""
