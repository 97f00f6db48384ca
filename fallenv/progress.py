"""Progress of long work: a bar with its rate and time left on a terminal, quiet otherwise.

``Stage("optimal: search 1/1 (60 falls)", total=13)`` is a context manager whose ``advance``
moves the bar. On a terminal (the stream's ``isatty``) it draws tqdm's bar (rate, elapsed, time
left) on standard error; elsewhere (a log file, CI, a test) it draws nothing, and the callers
print one line per stage when it ends, as they did before. tqdm comes with the ``[train]`` extra;
without it there is no bar either.
"""

from __future__ import annotations

import sys
from types import TracebackType
from typing import IO, Any


class Stage:
    """One stage of ``total`` units of work (``advance(n)`` after each ``n``)."""

    def __init__(self, desc: str, total: int, unit: str = "it", stream: IO[str] | None = None):
        self.desc, self.total, self.unit = desc, int(total), unit
        self.stream = sys.stderr if stream is None else stream
        self.done = 0
        self._bar: Any = None

    def __enter__(self) -> Stage:
        if _is_terminal(self.stream):
            try:
                from tqdm import tqdm
            except ImportError:  # the base install: no bar
                return self
            self._bar = tqdm(total=self.total, desc=self.desc, unit=self.unit, file=self.stream,
                             dynamic_ncols=True, leave=False)  # fmt: skip
        return self

    def advance(self, n: int = 1) -> None:
        """``n`` more units done."""
        self.done += n
        if self._bar is not None:
            self._bar.update(n)

    def write(self, line: str) -> None:
        """Print ``line`` to standard output, above the bar while there is one."""
        if self._bar is not None:
            self._bar.write(line, file=sys.stdout)
            sys.stdout.flush()
        else:
            print(line, flush=True)

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _is_terminal(stream: IO[str]) -> bool:
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stream
        return False
