"""How a long command says how far it is, on stderr (stdout keeps its
shape: the table, or JSON lines).

Three modes, chosen by :func:`mode_for`:

- ``"bar"`` (stderr is a terminal): one tqdm bar, ``k/N``, the outcomes so
  far and the time left. tqdm rather than rich: one small dependency
  (rich brings markdown and pygments with it), it redraws one line only
  when it has changed, and :meth:`Progress.say` prints lines above it.
- ``"lines"`` (stderr a file or a pipe, e.g. a log or CI): a plain line
  ``[k/N] reached 5 timeout 1; 12 s, about 30 s left`` every
  :data:`LINE_FRACTION` of the batch and at least every
  :data:`LINE_SECONDS`, and at the end; no carriage returns in a log.
- ``"off"`` (``--quiet``): nothing.

Per-run lines (:meth:`Progress.say`) appear only when asked (``--verbose``),
in either mode that shows anything.
"""

import collections
import os
import sys
import time

LINE_FRACTION = 0.05
"""Off a terminal: a line each time another 5 % of the runs has ended."""

LINE_SECONDS = 30.0
"""... and at least one line every 30 s while runs end."""

WIDTH = 100
"""The widest line a summary or a bar may take."""

SHORT = {"reached": "ok", "collision": "coll", "timeout": "time",
         "stuck": "stuck", "missed": "miss", "fault": "fault",
         "error": "err", "decided": "done"}
"""The outcomes as the bar's postfix shows them (it shares 100 columns
with the count and the times)."""


def mode_for(*, quiet: bool, stream=None) -> str:
    """``"off"`` when ``quiet``, ``"bar"`` on a terminal, else
    ``"lines"``."""
    stream = sys.stderr if stream is None else stream
    if quiet:
        return "off"
    return "bar" if stream.isatty() else "lines"


def fit(text: str, width: int = WIDTH) -> str:
    """``text`` cut to ``width`` columns, ending in an ellipsis when cut
    (a summary line; the whole is in the command's table files)."""
    return text if len(text) <= width else text[:width - 1] + "…"


def short_counts(counts) -> str:
    """``ok 5 time 1``: the outcomes of ``counts`` in :data:`SHORT`'s
    order, then any other, each with its count."""
    order = {o: i for i, o in enumerate(SHORT)}
    return " ".join(f"{SHORT.get(o, o)} {n}" for o, n in sorted(
        counts.items(), key=lambda kv: (order.get(kv[0], 99), kv[0])) if n)


def _terminal_size(stream) -> tuple:
    """(columns, rows) of the terminal ``stream`` writes to; 100 x 24
    for either that it reports as 0 or cannot tell."""
    try:
        size = os.get_terminal_size(stream.fileno())
    except (AttributeError, OSError, ValueError):
        return WIDTH, 24
    return size.columns or WIDTH, size.lines or 24


def _seconds(t: float) -> str:
    t = max(0.0, t)
    if t < 120:
        return f"{t:.0f} s"
    if t < 7200:
        return f"{t / 60:.0f} min"
    return f"{t / 3600:.1f} h"


class Progress:
    """The progress of ``total`` runs (None: not known) on ``stream``
    (default stderr), in ``mode`` (:func:`mode_for`); ``verbose``: also the
    per-run lines of :meth:`say`. ``what`` names the runs (``run``,
    ``world``). Use as a context manager, or :meth:`close` at the end."""

    def __init__(self, total, *, mode: str, verbose: bool = False,
                 what: str = "run", stream=None):
        if mode not in ("bar", "lines", "off"):
            raise ValueError(f"mode {mode!r}: expected bar, lines or off")
        self.total = total
        self.mode = mode
        self.verbose = verbose and mode != "off"
        self.what = what
        self.stream = sys.stderr if stream is None else stream
        self.counts = collections.Counter()
        self.done = 0
        self._began = time.perf_counter()
        self._last_line = self._began
        self._last_done = 0
        self._bar = None
        if mode == "bar":
            from tqdm import tqdm
            columns, rows = _terminal_size(self.stream)
            # The size given, not left to tqdm: a terminal that reports 0
            # rows (a pseudo-terminal nobody sized, as many IDEs and
            # `docker exec` open) makes tqdm hide the bar whole, and the
            # command looked silent until it ended.
            self._bar = tqdm(total=total, unit=what, file=self.stream,
                             ncols=min(WIDTH, columns), nrows=rows,
                             mininterval=0.2, smoothing=0.05, leave=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def update(self, outcomes=(), *, line: str = None) -> None:
        """One more run ended, with ``outcomes`` (a run's outcome, or the
        outcomes of a crossing's robots). ``line``: the run's own line,
        for runs long enough that each is news (a simulate run): off a
        terminal it is written in place of the periodic line; on one only
        when verbose."""
        self.done += 1
        self.counts.update([outcomes] if isinstance(outcomes, str)
                           else outcomes)
        if self._bar is not None:
            self._bar.set_postfix_str(short_counts(self.counts),
                                      refresh=False)
            self._bar.update(1)
            if line is not None:
                self.say(line)
        elif self.mode == "lines" and line is not None:
            self.write(line)
        elif self.mode == "lines":
            now = time.perf_counter()
            step = max(1, round((self.total or 20) * LINE_FRACTION))
            if (self.done - self._last_done >= step
                    or now - self._last_line >= LINE_SECONDS
                    or self.done == self.total):
                self._line(now)

    def running(self, text: str) -> None:
        """How far the run under way is (``text``, e.g. its simulated
        time), for runs long enough to need it (a multibody run): beside
        the counts on a bar; off a terminal a line at most every
        :data:`LINE_SECONDS`."""
        if self._bar is not None:
            counts = short_counts(self.counts)
            self._bar.set_postfix_str(f"{counts} | {text}" if counts
                                      else text)
        elif self.mode == "lines":
            now = time.perf_counter()
            if now - self._last_line >= LINE_SECONDS:
                self._last_line = now
                self.write(f"  {text}")

    def _line(self, now) -> None:
        self._last_line, self._last_done = now, self.done
        elapsed = now - self._began
        of = f"/{self.total}" if self.total is not None else ""
        counts = short_counts(self.counts)
        text = f"[{self.done}{of}] " + (f"{counts}; " if counts else "") \
            + _seconds(elapsed)
        if self.total and self.done < self.total:
            left = elapsed / self.done * (self.total - self.done)
            text += f", about {_seconds(left)} left"
        self.write(text)

    def say(self, text: str) -> None:
        """A per-run line: shown only when verbose."""
        if self.verbose:
            self.write(text)

    def write(self, text: str) -> None:
        """A line on the stream (above the bar, if there is one), unless
        the mode is off."""
        if self.mode == "off":
            return
        if self._bar is not None:
            self._bar.write(text, file=self.stream)
        else:
            print(text, file=self.stream, flush=True)

    def write_out(self, text: str) -> None:
        """A result line on stdout (a table's row as it is measured),
        clearing the bar around it when there is one: shown in every
        mode, ``--quiet`` included."""
        if self._bar is not None:
            self._bar.write(text, file=sys.stdout)
        else:
            print(text, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
