"""Progress of long jobs on stderr, on a terminal and off it (tqdm underneath).

One :class:`Progress` serves ``tlp evaluate`` (episodes), ``tlp campaign`` (runs),
``tlp train`` (reference evaluations, then timesteps) and ``tlp simulate --progress``:

* on a terminal, tqdm's bar (done/total, rate, elapsed and remaining time), redrawn in place;
* elsewhere (stderr redirected to a file or a pipe, CI logs), the same text as one plain
  line every ``interval`` seconds and at the end, so that a log shows the job is alive and
  how long it has left: ``tlp evaluate: 3/20 episodes [00:41<03:52, 13.7 s/episode]``.

``enabled=False`` (``--no-progress``) prints nothing.
"""

from __future__ import annotations

import sys
from typing import IO, Any

__all__ = ["Progress"]

#: seconds between two lines when stderr is not a terminal
LINE_INTERVAL = 10.0


class _Lines:
    """A file for tqdm that turns its in-place redraws into whole lines."""

    def __init__(self, stream: IO[str]) -> None:
        self.stream = stream

    def write(self, text: str) -> None:
        line = text.replace("\r", "").rstrip()
        if line:
            self.stream.write(line + "\n")

    def flush(self) -> None:
        self.stream.flush()


class Progress:
    """A progress report of ``total`` units of work.

    Parameters
    ----------
    label : str
        What is running, first on every line (``"tlp evaluate"``).
    total : int
        Units of work in all (episodes, runs, timesteps).
    unit : str
        The unit's name (``"episode"``, ``"run"``, ``"step"``).
    done : int
        Units already done before this start (a resumed campaign).
    enabled : bool, optional
        False prints nothing; None (default) and True print, as a bar on a terminal and
        as lines elsewhere.
    stream : file, optional
        Where to write (default ``sys.stderr``).
    interval : float
        Seconds between two lines off a terminal [s].
    """

    def __init__(self, label: str, total: int, unit: str = "it", *, done: int = 0,
                 enabled: bool | None = None, stream: IO[str] | None = None,
                 interval: float = LINE_INTERVAL) -> None:
        self.enabled = enabled is not False
        self.total = int(total)
        self.done = int(done)
        self._bar: Any = None
        self._out = sys.stderr if stream is None else stream
        if not self.enabled:
            return
        from tqdm import tqdm

        out = self._out
        terminal = bool(getattr(out, "isatty", lambda: False)())
        self._bar = tqdm(total=self.total, initial=self.done, desc=label, unit=unit,
                         file=out if terminal else _Lines(out), dynamic_ncols=terminal,
                         ascii=not terminal, mininterval=0.1 if terminal else interval,
                         maxinterval=max(interval, 10.0), leave=True,
                         bar_format=None if terminal else
                         "{desc}: {n_fmt}/{total_fmt} {unit}s ({percentage:.0f} %) "
                         "[{elapsed} elapsed, {remaining} left, {rate_fmt}]{postfix}")

    def update(self, n: int = 1, **postfix: Any) -> None:
        """Count ``n`` more units done; ``postfix`` (e.g. ``failed=2``) is shown after."""
        self.done += n
        if self._bar is not None:
            if postfix:
                self._bar.set_postfix(postfix, refresh=False)
            self._bar.update(n)

    def write(self, message: str) -> None:
        """Print a line above the bar (or between the lines)."""
        if self._bar is not None:
            self._bar.write(message, file=self._out)

    def close(self) -> None:
        """Print the last state and end the bar."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
