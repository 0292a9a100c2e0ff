"""Ctrl-C in the middle of a bench run, as a user at a terminal would press it."""

from __future__ import annotations

import subprocess
import sys

CLI_WITH_CTRL_C = [
    sys.executable, "-c",
    "import runpy, signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
    "runpy.run_module('iastar.cli', run_name='__main__', alter_sys=True)",
]  # fmt: skip
"""The CLI in a child that handles Ctrl-C even when the tests were started with SIGINT ignored
(a shell's background job): the signal's disposition would otherwise pass to the child."""


def wait_for_first_chunk(process: subprocess.Popen[str], suite: str = "movingai") -> list[str]:
    """Read ``process``'s stderr until its first progress line for ``suite``; returns the lines.

    Stderr must be a text pipe, where the bench prints a plain line per finished
    chunk. Raises ``AssertionError`` if the run ends (or closes stderr) before one.
    """
    assert process.stderr is not None, "start the bench with stderr=subprocess.PIPE, text=True"
    heard: list[str] = []
    for text in process.stderr:
        heard.append(text)
        if text.startswith(suite) and " queries (" in text:
            return heard
    raise AssertionError(f"no progress line before the run ended: {''.join(heard)}")
