"""The terminal streams the CLI prints to: their failures never stop a stage (issue 25).

Results are written first and the terminal last, so a run whose terminal goes
away must still finish and keep its exit code. :class:`TerminalStream` stands
between rich and ``sys.stdout`` / ``sys.stderr`` (looked up at each write, so
test runners that swap them still capture the output):

* a character the stream's encoding cannot show (``PYTHONIOENCODING=ascii``,
  a C locale) is written as ``?``, never raises ``UnicodeEncodeError``;
* a full stdout (``> /dev/full``), a closed pipe (``| head``) or a closed file
  stops the output of that stream only: the error is remembered in
  :attr:`TerminalStream.lost`, the rest of the output is dropped, and the
  file descriptor is pointed at ``/dev/null`` so that the interpreter's own
  flush at exit does not fail either. ``cli.main.main`` then says once, on
  the other stream, that the output was lost and the results are complete.
"""

from __future__ import annotations

import errno
import os
import sys
from typing import TextIO

__all__ = ["TerminalStream"]


class TerminalStream:
    """A text stream over ``sys.<name>`` whose encoding and write errors are absorbed."""

    def __init__(self, name: str) -> None:
        if name not in ("stdout", "stderr"):
            raise ValueError(f"name must be 'stdout' or 'stderr', got {name!r}")
        self.name = name
        #: The error that stopped this stream's output (None while it works).
        self.lost: OSError | ValueError | None = None

    @property
    def stream(self) -> TextIO | None:
        return getattr(sys, self.name)

    @property
    def encoding(self) -> str:
        return getattr(self.stream, "encoding", None) or "utf-8"

    def _fail(self, exc: OSError | ValueError) -> None:
        self.lost = exc
        stream = self.stream
        real = getattr(sys, f"__{self.name}__", None)
        if stream is real and real is not None:
            try:                                   # the interpreter flushes sys.stdout at exit: let that succeed
                devnull = os.open(os.devnull, os.O_WRONLY)
                os.dup2(devnull, real.fileno())
                os.close(devnull)
            except (OSError, ValueError):
                pass

    def write(self, text: str) -> int:
        if self.lost is None and self.stream is None:     # started with the descriptor closed (``>&-``)
            self.lost = OSError(errno.EBADF, f"{self.name} is closed")
        if self.lost is None:
            try:
                try:
                    self.stream.write(text)
                except UnicodeEncodeError:
                    enc = self.encoding
                    self.stream.write(text.encode(enc, "replace").decode(enc, "replace"))
            except (OSError, ValueError) as exc:  # ENOSPC, EPIPE, EIO; ValueError: I/O on a closed file
                self._fail(exc)
        return len(text)

    def flush(self) -> None:
        if self.lost is None and self.stream is not None:
            try:
                self.stream.flush()
            except (OSError, ValueError) as exc:
                self._fail(exc)

    def isatty(self) -> bool:
        try:
            return self.lost is None and self.stream.isatty()
        except (OSError, ValueError, AttributeError):
            return False

    def fileno(self) -> int:
        return self.stream.fileno()
