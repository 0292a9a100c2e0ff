"""Shared by ``concurrency.py`` and ``soak.py``: tabs on real sockets making random, valid edits.

Each tab is a :class:`raw_client.RawClient` (the hostile-client tests' real
websocket client); :func:`random_edit` sends one action a user could make
(seek, step, brush, edit mode, a click on a cell, a checkbox, colouring,
undo/redo), reading the controls' ranges from a :class:`Panel` snapshot, and
:func:`mismatches` lists every control a tab shows with a value other than the
server's. :class:`ServedViewer` runs the viewer in a process of its own, so
that what is measured of it (its memory) is the server's alone, not its tabs'.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import random
import sys
import threading
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any, NamedTuple

import viser

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "viewer"))
from raw_client import RawClient

from viewer import wire
from viewer.app import ViewerApp

__all__ = [
    "Panel",
    "RawClient",
    "ServedViewer",
    "TracebackCounter",
    "controls",
    "mismatches",
    "panel",
    "random_edit",
    "rss_mb",
]


class TracebackCounter(logging.Handler):
    """Counts log records that carry a traceback (any logger)."""

    def __init__(self) -> None:
        super().__init__(logging.DEBUG)
        self.count = 0

    def emit(self, record: logging.LogRecord) -> None:
        if record.exc_info or "Traceback" in record.getMessage():
            self.count += 1


def rss_mb() -> float:
    """This process's resident memory in MB (Linux ``/proc``)."""
    with open("/proc/self/statm", encoding="ascii") as statm:
        pages = int(statm.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def controls(app: ViewerApp) -> dict[str, Any]:
    """The shared GUI's input controls by label (the first of a label wins)."""
    found: dict[str, Any] = {}
    for handle in list(app.server.gui._gui_input_handle_from_uuid.values()):
        found.setdefault(str(getattr(handle, "label", "")), handle)
    return found


class Control(NamedTuple):
    """What a tab needs to know of one control to send it a valid value."""

    uuid: str
    min: float | None
    max: float | None
    options: tuple[str, ...]
    value: Any


class Panel(NamedTuple):
    """A picklable snapshot of the shared panel and the map's size, taken on the server."""

    controls: dict[str, Control]
    width: int
    height: int
    resolution: float


def panel(app: ViewerApp) -> Panel:
    """The panel of ``app`` now (its controls by label, and the current grid's size)."""
    table = {
        label: Control(
            str(handle._impl.uuid),
            getattr(handle, "min", None),
            getattr(handle, "max", None),
            tuple(getattr(handle, "options", ())),
            handle.value,
        )
        for label, handle in controls(app).items()
    }
    grid = app.session.grid
    return Panel(table, grid.width, grid.height, float(grid.resolution))


def random_edit(rng: random.Random, now: Panel, tab: RawClient) -> str:
    """Send one random valid action from ``tab``, given the panel ``now``; returns its kind."""
    by_label = now.controls
    kind = rng.choice(
        ["seek", "step", "brush", "mode", "click", "click", "click", "checkbox", "colour", "undo"]
    )
    if kind == "seek":
        timeline = by_label["Timeline"]
        tab.update(timeline.uuid, value=rng.randint(int(timeline.min), int(timeline.max)))
    elif kind == "step":
        tab.press(by_label["Step"].uuid)
    elif kind == "brush":
        brush = by_label["Brush size"]
        tab.update(brush.uuid, value=rng.randint(int(brush.min), int(brush.max)))
    elif kind == "mode":
        mode = by_label["Edit mode"]
        tab.update(mode.uuid, value=rng.choice(mode.options[:3]))  # inspect, add, erase
    elif kind == "click":
        x, y = rng.randrange(now.width), rng.randrange(now.height)
        res = now.resolution
        tab.click([(x + 0.5) * res, (y + 0.5) * res, 50.0], [0.0, 0.0, -1.0])
    elif kind == "checkbox":
        name = rng.choice(["Safety band", "Robot footprint", "Follow search"])
        tab.update(by_label[name].uuid, value=rng.random() < 0.5)
    elif kind == "colour":
        colour = by_label["Colour by"]
        tab.update(colour.uuid, value=rng.choice(colour.options))
    else:
        tab.press(by_label[rng.choice(["Undo", "Redo"])].uuid)
    return kind


def mismatches(app: ViewerApp, tabs: list[RawClient]) -> list[tuple[str, Any, Any]]:
    """(label, shown, server's) for every control some tab shows differently from the server."""
    wrong = []
    for handle in list(app.server.gui._gui_input_handle_from_uuid.values()):
        expected = handle.value
        if isinstance(
            handle, (viser.GuiButtonHandle, viser.GuiButtonGroupHandle, viser.GuiUploadButtonHandle)
        ):
            continue  # buttons show no value (a button group's is its last click)
        for tab in tabs:
            heard, shown = tab.shown_value(str(handle._impl.uuid))
            if heard and isinstance(expected, tuple):
                shown = tuple(shown)
            if heard and shown != expected:
                wrong.append((str(handle.label), shown, expected))
    return wrong


class ServedViewer:
    """A viewer in a child process on 127.0.0.1, asked over a pipe what the harness needs.

    Its tabs (:class:`RawClient`) live in the caller's process, so the child's
    resident memory is the server's alone. Calls are safe from several threads.
    """

    def __init__(self) -> None:
        spawn = multiprocessing.get_context("spawn")  # a fresh interpreter: no inherited threads
        self._pipe, child = spawn.Pipe()
        self._process = spawn.Process(target=_serve, args=(child,), daemon=True)
        self._process.start()
        child.close()
        self._lock = threading.Lock()
        self.url: str = self._ask("url")

    def _ask(self, what: str, *args: Any) -> Any:
        with self._lock:
            self._pipe.send((what, args))
            ok, answer = self._pipe.recv()
        if not ok:
            raise RuntimeError(f"the viewer process failed on {what!r}: {answer}")
        return answer

    def panel(self) -> Panel:
        """The panel and the map's size now."""
        answer: Panel = self._ask("panel")
        return answer

    def rss_mb(self) -> float:
        """The server process's resident memory in MB."""
        return float(self._ask("rss_mb"))

    def settle(self, timeout: float) -> None:
        """Wait until the server has drawn everything asked of it."""
        self._ask("settle", timeout)

    def held_upload_bytes(self) -> int:
        """Bytes of unfinished uploads the server still holds."""
        return int(self._ask("held_upload_bytes"))

    def tracebacks(self) -> int:
        """Log records with a traceback the server wrote so far."""
        return int(self._ask("tracebacks"))

    def stop(self) -> None:
        """Stop the viewer and its process (idempotent)."""
        if self._process.is_alive():
            with contextlib.suppress(EOFError, OSError):  # the child died already
                self._ask("stop")
            self._process.join(timeout=30)
        if self._process.is_alive():
            self._process.kill()

    def __enter__(self) -> ServedViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def _serve(pipe: Connection) -> None:
    """The child of :class:`ServedViewer`: run a viewer and answer the harness until "stop"."""
    tracebacks = TracebackCounter()
    logging.getLogger().addHandler(tracebacks)
    app = ViewerApp(port=0)
    answers: dict[str, Any] = {
        "url": lambda: app.url,
        "panel": lambda: panel(app),
        "rss_mb": rss_mb,
        "settle": lambda timeout: app.wait_rendered(timeout=timeout),
        "held_upload_bytes": lambda: wire.buffered_upload_bytes(app.server),
        "tracebacks": lambda: tracebacks.count,
    }
    try:
        while True:
            what, args = pipe.recv()
            if what == "stop":
                pipe.send((True, None))
                return
            try:
                pipe.send((True, answers[what](*args)))
            except Exception as error:  # the harness shows it; the viewer keeps serving
                pipe.send((False, f"{type(error).__name__}: {error}"))
    finally:
        app.stop()
