"""Two tabs that change one control at once both end up showing what the server kept."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from raw_client import RawClient
from test_hostile import control, uuid, wait

from viewer.app import ViewerApp
from viewer.crossing import CROSSING_S, CrossedValues


class _Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_a_value_crosses_only_another_tabs_recent_one() -> None:
    clock = _Clock()
    crossing = CrossedValues(clock)
    assert not crossing.crossed(1, "a")  # the first value of a control crosses nothing
    assert not crossing.crossed(1, "a")  # one tab dragging a slider: its own values
    clock.now += 0.1
    assert crossing.crossed(2, "a")  # another tab, a moment later
    assert not crossing.crossed(3, "b")  # another control
    clock.now += CROSSING_S
    assert not crossing.crossed(1, "a")  # long after tab 2's value arrived everywhere


def test_many_controls_are_forgotten_once_quiet() -> None:
    clock = _Clock()
    crossing = CrossedValues(clock)
    for index in range(2000):
        crossing.crossed(1, f"c{index}")
        clock.now += CROSSING_S / 100
    assert len(crossing._last) <= 1024 + 100
    clock.now += 0.01
    assert crossing.crossed(2, "c1999")  # the recent ones are kept


def _last_told(tab: RawClient, control_uuid: str) -> object:
    """The last value the server sent ``tab`` for a control (``None`` if none yet)."""
    values = tab.gui_values(control_uuid)
    return values[-1] if values else None


@pytest.fixture(scope="module")
def app() -> Iterator[ViewerApp]:
    viewer = ViewerApp(port=0)
    yield viewer
    viewer.stop()


def test_tabs_setting_one_checkbox_at_once_agree_with_the_server(app: ViewerApp) -> None:
    first, second = RawClient(app.url), RawClient(app.url)
    try:
        assert wait(lambda: len(app.server.get_clients()) >= 2)
        box = control(app, "Safety band")
        box_uuid = uuid(app, "Safety band")
        for round_ in range(20):
            value = round_ % 2 == 0
            # Sent back to back: each value is still on its way to the other tab when that
            # tab sends its own, as when two people click within a moment.
            first.update(box_uuid, value=value)
            second.update(box_uuid, value=not value)

            def agree() -> bool:
                shown = {first.shown_value(box_uuid), second.shown_value(box_uuid)}
                told = {_last_told(first, box_uuid), _last_told(second, box_uuid)}
                return shown == {(True, box.value)} and told == {box.value}

            assert wait(agree, timeout=5.0), (
                f"round {round_}: server {box.value}, tabs show "
                f"{first.shown_value(box_uuid)[1]} and {second.shown_value(box_uuid)[1]}, were "
                f"last told {_last_told(first, box_uuid)} and {_last_told(second, box_uuid)}"
            )
    finally:
        first.close()
        second.close()
