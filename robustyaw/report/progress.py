"""Progress of a report run on stderr: one weighted bar on a terminal, plain lines otherwise.

The bar's share of each task is its measured CPU time in a default run
(:data:`robustyaw.study.TASK_WEIGHTS`); it shows the running tasks and the elapsed time,
never a remaining-time guess. When stderr is not a terminal (a log file, CI), each
finished task is one plain line. :meth:`TerminalProgress.interrupted` ends the current
line first, so the interrupt message stands on its own line.
"""

from __future__ import annotations

import sys
import threading
import time
from typing import TextIO

from robustyaw.study import TASK_WEIGHTS, ProgressEvents

__all__ = ["TerminalProgress", "RENDER_WEIGHT"]

#: Measured CPU seconds of rendering the three documents of a default run.
RENDER_WEIGHT = 17.0


class TerminalProgress(ProgressEvents):
    """Weighted progress of a study, then of the rendering.

    Parameters
    ----------
    stream : file, optional
        Default ``sys.stderr``.
    tty : bool, optional
        Force terminal (bar) or plain-line mode; default ``stream.isatty()``.
    """

    def __init__(self, stream: TextIO | None = None, tty: bool | None = None) -> None:
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty() if tty is None else tty
        self.total = sum(TASK_WEIGHTS.values()) + RENDER_WEIGHT
        self.done = 0.0
        self.running: list[str] = []
        self.t0 = time.perf_counter()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._dirty = False  # a bar is on the current line
        self._thread: threading.Thread | None = None
        if self.tty:
            self._thread = threading.Thread(target=self._refresh, daemon=True)
            self._thread.start()

    # ------------------------------------------------------------------ events
    def started(self, name: str) -> None:
        with self._lock:
            self.running.append(name)
            self._draw()

    def finished(self, outcome) -> None:
        with self._lock:
            if outcome.name in self.running:
                self.running.remove(outcome.name)
            self.done += TASK_WEIGHTS.get(outcome.name, 0.0)
            if not self.tty:
                state = "done" if outcome.ok else "no result"
                extra = f" in {outcome.wall_s:.1f} s" if outcome.ok else f" ({outcome.reason})"
                self._line(f"robustyaw: {outcome.name.replace('_', ' ')} {state}{extra}")
            self._draw()

    def tick(self) -> None:
        with self._lock:
            self._draw()

    def phase(self, name: str) -> None:
        """A step outside the study (e.g. rendering the documents) starts."""
        with self._lock:
            self.running = [name]
            if not self.tty:
                self._line(f"robustyaw: {name}")
            self._draw()

    def close(self) -> None:
        """Stop refreshing and clear the bar."""
        self._stop.set()
        with self._lock:
            if self.tty and self._dirty:
                self.stream.write("\r\x1b[2K")
                self.stream.flush()
                self._dirty = False

    def interrupted(self) -> None:
        """End the bar's line so that the next message starts on a new line."""
        self._stop.set()
        with self._lock:
            if self._dirty:
                self.stream.write("\n")
                self.stream.flush()
                self._dirty = False

    # ------------------------------------------------------------------ drawing
    def _line(self, text: str) -> None:
        if self._dirty:
            self.stream.write("\n")
            self._dirty = False
        self.stream.write(f"{text} [{time.perf_counter() - self.t0:.0f} s elapsed]\n")
        self.stream.flush()

    def _draw(self) -> None:
        if not self.tty or self._stop.is_set():
            return
        frac = min(1.0, self.done / self.total)
        width = 24
        fill = int(round(frac * width))
        names = ", ".join(n.replace("_", " ") for n in self.running) or "..."
        text = (f"robustyaw [{'#' * fill}{'.' * (width - fill)}] {100 * frac:3.0f} %  "
                f"{time.perf_counter() - self.t0:4.0f} s  {names}")
        self.stream.write("\r\x1b[2K" + text[:110])
        self.stream.flush()
        self._dirty = True

    def _refresh(self) -> None:
        while not self._stop.wait(1.0):
            with self._lock:
                self._draw()
