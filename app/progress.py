"""One progress display for every long command (capture, soak, report, bench, tune), on rich.

On a terminal (the stream is a TTY and ``TERM`` is not ``dumb``) a job is one line redrawn in
place, a bar and a text (rich's ``Live``, at most every :data:`REDRAW_EVERY` seconds); when the
job ends its last state stays on screen as a line, and lines said meanwhile (:meth:`Display.say`)
are printed above the bar. In a file or a pipe the same text is written as plain lines: at most
one every :data:`PLAIN_EVERY` seconds, and the job's last one always, so a CI log never holds a
carriage return or a cursor code. ``quiet``: nothing at all (errors are the caller's to print).

The layers below the CLI report through callbacks (:class:`noisefx.capture.frames.Progress`, a
sweep's ``progress(i, n, label)``); the CLI makes one :class:`Display` per command.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, TextIO

if TYPE_CHECKING:
    from rich.live import Live

PLAIN_EVERY = 5.0      # seconds between plain lines in a file or pipe
REDRAW_EVERY = 0.1     # seconds between redraws on a terminal
BAR_WIDTH = 30


def clock_text(seconds: float) -> str:
    """``seconds`` as ``M:SS`` (``H:MM:SS`` from an hour): an ETA or a duration."""
    seconds = max(0, round(seconds))
    h, rest = divmod(seconds, 3600)
    return f"{h}:{rest // 60:02d}:{rest % 60:02d}" if h else f"{rest // 60}:{rest % 60:02d}"


def rate_text(label: str, done: int, total: int, seconds: float, unit: str,
              detail: str = "") -> str:
    """``label done/total [detail] 12.3 ms/unit ETA 0:06``: ``done`` of ``total`` units took
    ``seconds`` (the caller's measurement: a summary that prints the same ``seconds / done``
    shows the same number)."""
    per = seconds / max(done, 1)
    extra = f" {detail}" if detail else ""
    return (f"{label} {done}/{total}{extra} {per * 1000:.1f} ms/{unit} "
            f"ETA {clock_text(per * (total - done))}")


def on_terminal(stream: TextIO) -> bool:
    """Whether ``stream`` is a terminal that can redraw a line (a TTY, ``TERM`` not dumb)."""
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty()) and os.environ.get("TERM", "") != "dumb"


class Display:
    """Progress and notes on ``stream`` (stderr by default): see the module.

    ``live``: redraw in place (default: :func:`on_terminal`); ``every``: seconds between plain
    lines; ``clock``: seconds (tests give a fake one)."""

    def __init__(self, stream: TextIO | None = None, *, quiet: bool = False,
                 live: bool | None = None, every: float = PLAIN_EVERY,
                 clock: Callable[[], float] = time.perf_counter) -> None:
        self.stream = stream if stream is not None else sys.stderr
        self.quiet = quiet
        self.live = on_terminal(self.stream) if live is None else live
        self.every, self.clock = every, clock
        self._last = clock()            # plain: the time of the last line (or of the start)
        self._drawn = -math.inf         # live: the time of the last redraw
        self._live: Live | None = None

    def show(self, fraction: float, text: str, final: bool = False) -> None:
        """The job is ``fraction`` done and reads ``text``; ``final``: its last update (drawn
        always; on a terminal it then stays as a line and the next job starts a new bar)."""
        if self.quiet:
            return
        now = self.clock()
        if self.live:
            if final or now - self._drawn >= REDRAW_EVERY:
                self._drawn = now
                self._redraw(fraction, text)
            if final:
                self._stop()
        elif final or now - self._last >= self.every:
            self._last = now
            self._write(text)

    def say(self, text: str) -> None:
        """One line (above the bar on a terminal); nothing when quiet."""
        if not self.quiet:
            self.warn(text)

    def warn(self, text: str) -> None:
        """One line (above the bar on a terminal) that ``quiet`` does not silence: what went
        wrong but was mended, e.g. a damaged snapshot replayed."""
        if self._live is not None:
            from rich.text import Text  # only on a terminal: a log never pays for rich

            self._live.console.print(Text(text), soft_wrap=True)
        else:
            self._write(text)

    def close(self) -> None:
        """Stop redrawing (the bar's last state stays on its line); safe to call twice."""
        self._stop()

    def _write(self, text: str) -> None:
        self.stream.write(text + "\n")
        self.stream.flush()

    def _redraw(self, fraction: float, text: str) -> None:
        # only on a terminal: a log (and every test's subprocess) never pays for importing rich
        from rich.console import Console
        from rich.live import Live
        from rich.progress_bar import ProgressBar
        from rich.table import Table
        from rich.text import Text

        grid = Table.grid(padding=(0, 1))
        grid.add_row(ProgressBar(total=1.0, completed=min(max(fraction, 0.0), 1.0),
                                 width=BAR_WIDTH), Text(text, no_wrap=True, overflow="ellipsis"))
        if self._live is None:
            console = Console(file=self.stream, force_terminal=True, highlight=False)
            # prints to stdout and stderr go above the bar too, when they share the terminal
            stdout_too = on_terminal(sys.stdout) and sys.stdout is not self.stream
            self._live = Live(grid, console=console, auto_refresh=False,
                              redirect_stdout=stdout_too,
                              redirect_stderr=self.stream is sys.stderr)
            self._live.start()
        self._live.update(grid, refresh=True)

    def _stop(self) -> None:
        if self._live is not None:
            live, self._live = self._live, None
            live.stop()
