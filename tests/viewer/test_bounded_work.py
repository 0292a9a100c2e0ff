"""No tab can hold the others up: after a heavy upload or the heaviest allowed k, a plain
action from another tab is answered within a second (real server, real sockets).

The plain action is a change of "Edit mode"; its answer is the mode text the
server redraws for every tab, so it waits for whatever holds the session.

A 1000×1000 upload is held to the same second as every other hostile message
(:data:`test_hostile.ANSWER_S`): the text is read in one numpy pass and the
session lock is held for a tenth of a second, so the single render thread's
drawing of the new million-cell scene is what the other tab waits for
(0.15–0.3 s on a loaded 2-core machine). A freeze, as before the runner and the
bounds, lasted 20 s and more.
"""

from __future__ import annotations

import time
from collections.abc import Iterator

import numpy as np
import pytest
from raw_client import RawClient
from test_hostile import ANSWER_S, control, no_traceback, uuid, wait  # noqa: F401

from viewer.app import ViewerApp


@pytest.fixture(scope="module")
def app() -> Iterator[ViewerApp]:
    viewer = ViewerApp(port=0)
    yield viewer
    viewer.stop()


def answer_to_edit_mode(app: ViewerApp, tab: RawClient) -> float | None:
    """Seconds until ``tab`` sees the server redraw after it changes Edit mode."""
    mode = control(app, "Edit mode")
    value = next(option for option in mode.options if option != mode.value)
    sent = tab.update(mode._impl.uuid, value=value)
    return tab.wait_for(
        lambda m: m["type"] == "GuiUpdateMessage" and "_markdown" in m["updates"],
        since=sent,
        timeout=30.0,
    )


def big_map(side: int = 1000) -> bytes:
    rng = np.random.default_rng(13)
    rows = ["".join("#" if v else "." for v in row) for row in rng.random((side, side)) < 0.2]
    return ("\n".join(rows) + "\n").encode()


def test_a_heavy_upload_does_not_hold_up_another_tab(app: ViewerApp) -> None:
    heavy, bystander = RawClient(app.url), RawClient(app.url)
    try:
        assert wait(lambda: len(app.server.get_clients()) >= 2)
        content = big_map()
        sent = heavy.upload(uuid(app, "Upload map"), "big.txt", content)
        # Once the server has every byte, it parses and plans a 1000×1000 map.
        assert heavy.wait_for(
            lambda m: (
                m["type"] == "FileTransferPartAck"
                and m["transferred_bytes"] == m["total_bytes"] == len(content)
            ),
            since=sent,
        )
        # Plain actions all the while the server reads, checks and plans the new map.
        answers = []
        deadline = time.monotonic() + 60
        while app.session.grid.shape != (1000, 1000) and time.monotonic() < deadline:
            answers.append(answer_to_edit_mode(app, bystander))
            time.sleep(0.1)
        assert app.session.grid.shape == (1000, 1000)
        answers.append(answer_to_edit_mode(app, bystander))
        assert None not in answers
        slowest = max(a for a in answers if a is not None)
        assert slowest < ANSWER_S, f"a plain action waited {slowest:.2f} s ({len(answers)} tries)"
    finally:
        heavy.close()
        bystander.close()


def test_the_smallest_k_allowed_does_not_hold_up_another_tab(app: ViewerApp) -> None:
    hostile, bystander = RawClient(app.url), RawClient(app.url)
    try:
        assert wait(lambda: len(app.server.get_clients()) >= 2)
        k = control(app, "k")
        smallest = k.min
        sent = hostile.update(k._impl.uuid, value=smallest)
        time.sleep(0.05)
        took = answer_to_edit_mode(app, bystander)
        assert took is not None and took < ANSWER_S, took
        assert not hostile.notifications(since=sent)  # allowed, so planned (off the lock)
        sent = hostile.update(k._impl.uuid, value=smallest / 1000)
        assert hostile.wait_for(lambda m: m["type"] == "NotificationShowMessage", since=sent)
        took = answer_to_edit_mode(app, bystander)
        assert took is not None and took < ANSWER_S, took
    finally:
        hostile.close()
        bystander.close()
