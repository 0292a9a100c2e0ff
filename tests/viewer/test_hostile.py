"""A hostile tab on a real socket: each message the viewer must refuse, sent to a real server.

Every test drives a real ``ViewerApp`` on 127.0.0.1 through :mod:`raw_client`
(real websocket, real msgpack, a browser's Origin), and checks what a user of
another tab would see: still connected, the same state as the server, a plain
action answered within a second, and no traceback in the server's log.
"""

from __future__ import annotations

import base64
import logging
import math
import os
import socket
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, ClassVar

import pytest
from raw_client import SUBPROTOCOL, RawClient
from websockets.exceptions import InvalidStatus

from viewer import wire
from viewer.app import ViewerApp

ANSWER_S = 1.0
"""How soon a plain action from another tab must be answered after a hostile message."""


# -- fixtures --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def app() -> Iterator[ViewerApp]:
    viewer = ViewerApp(port=0)
    yield viewer
    viewer.stop()


@pytest.fixture
def tabs(app: ViewerApp) -> Iterator[tuple[RawClient, RawClient]]:
    """A hostile tab and a bystander, both registered."""
    hostile, bystander = RawClient(app.url), RawClient(app.url)
    assert wait(lambda: len(app.server.get_clients()) >= 2)
    yield hostile, bystander
    hostile.close()
    bystander.close()


class _Tracebacks(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.DEBUG)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        if record.exc_info or "Traceback" in record.getMessage():
            self.records.append(record)


@pytest.fixture(autouse=True)
def no_traceback(capfd: pytest.CaptureFixture[str]) -> Iterator[None]:
    """Fail the test if the server logged or printed a traceback while it ran."""
    handler = _Tracebacks()
    logging.getLogger().addHandler(handler)
    try:
        yield
        time.sleep(0.2)  # let the server's threads finish what the last message started
    finally:
        logging.getLogger().removeHandler(handler)
    err = capfd.readouterr().err
    assert "Traceback" not in err, err
    assert not handler.records, [r.getMessage() for r in handler.records]


class _Opens:
    """Every path the process opens while ``watching`` (a ``sys`` audit hook; hooks stay)."""

    watching = False
    paths: ClassVar[list[str]] = []

    @classmethod
    def hook(cls, event: str, args: tuple[Any, ...]) -> None:
        if cls.watching and event == "open" and isinstance(args[0], (str, bytes, Path)):
            cls.paths.append(str(args[0]))


sys.addaudithook(_Opens.hook)


@pytest.fixture
def opened() -> Iterator[list[str]]:
    _Opens.paths = []
    _Opens.watching = True
    yield _Opens.paths
    _Opens.watching = False


# -- helpers ---------------------------------------------------------------------------------------


def wait(predicate: Any, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.01)
    return False


def control(app: ViewerApp, label: str) -> Any:
    """The shared GUI control labelled ``label`` (or ``label (unit)``)."""
    for handle in app.server.gui._gui_input_handle_from_uuid.values():
        text = getattr(handle, "label", None) or ""
        if text == label or text.startswith(label + " ("):
            return handle
    raise KeyError(label)


def uuid(app: ViewerApp, label: str) -> str:
    return str(control(app, label)._impl.uuid)


def assert_plain_action_answers(app: ViewerApp, tab: RawClient) -> None:
    """``tab`` moves the timeline back, then presses Step; the server must answer within 1 s.

    The answer is the Timeline moving past where it stood when Step was pressed.
    """
    timeline = uuid(app, "Timeline")
    tab.update(timeline, value=0)
    wait(lambda: app.session.cursor == 0, timeout=3.0)  # unless playback moves on at once
    app.wait_rendered()
    stood = app.session.cursor
    sent = tab.press(uuid(app, "Step"))
    took = tab.wait_for(
        lambda m: (
            m["type"] == "GuiUpdateMessage"
            and m["uuid"] == timeline
            and isinstance(m["updates"].get("value"), (int, float))
            and m["updates"]["value"] > stood
        ),
        since=sent,
        timeout=10.0,
    )
    assert took is not None, "Step was never answered"
    assert took < ANSWER_S, f"Step took {took:.2f} s to answer"


def assert_consistent(app: ViewerApp, *tabs: RawClient, timeout: float = 5.0) -> None:
    """Every tab is connected and soon shows the server's value for every control it heard of."""

    def mismatches() -> list[tuple[str, Any, Any]]:
        wrong = []
        for handle in list(app.server.gui._gui_input_handle_from_uuid.values()):
            expected = handle.value
            if hasattr(expected, "content") or (isinstance(expected, bool) and expected is False):
                continue  # an upload's file, a button's idle state
            for tab in tabs:
                heard, shown = tab.shown_value(handle._impl.uuid)
                if heard and isinstance(expected, tuple):
                    shown = tuple(shown)
                if heard and shown != expected and not handle.label.startswith(("Step", "Play")):
                    wrong.append((handle.label, shown, expected))
        return wrong

    for tab in tabs:
        assert tab.open, f"a tab was disconnected (close code {tab.close_code})"
    wait(lambda: not mismatches(), timeout)
    assert not mismatches()


# -- finding 1: a huge number drops every other tab ------------------------------------------------


@pytest.mark.parametrize("label", ["Width", "Height", "Seed"])
@pytest.mark.parametrize("value", [1e308, -1e308, math.inf, math.nan, 2**63, 3.5])
def test_out_of_range_number_is_refused_for_the_sender_only(
    app: ViewerApp, tabs: tuple[RawClient, RawClient], label: str, value: float
) -> None:
    hostile, bystander = tabs
    handle = control(app, label)
    before = handle.value
    sent = hostile.update(handle._impl.uuid, value=value)
    assert hostile.wait_for(lambda m: m["type"] == "NotificationShowMessage", since=sent)
    assert handle.value == before
    assert hostile.gui_values(handle._impl.uuid, since=sent) == [before]  # reset for the sender
    assert bystander.gui_values(handle._impl.uuid, since=sent) == []  # nothing for the others
    title, body = hostile.notifications(since=sent)[-1]
    assert title == "Input refused" and label in body
    latecomer = RawClient(app.url)
    try:
        assert latecomer.wait_for(lambda m: True, timeout=5.0) is not None
        assert_plain_action_answers(app, bystander)
        assert_consistent(app, hostile, bystander, latecomer)
    finally:
        latecomer.close()


# -- finding 6: attributes other than value --------------------------------------------------------


@pytest.mark.parametrize(
    ("label", "attribute", "junk"),
    [("Undo", "update_cb", []), ("Play", "props", {}), ("Brush size", "update_cb", [])],
)
def test_attributes_other_than_value_are_ignored(
    app: ViewerApp,
    tabs: tuple[RawClient, RawClient],
    caplog: pytest.LogCaptureFixture,
    label: str,
    attribute: str,
    junk: Any,
) -> None:
    hostile, bystander = tabs
    handle = control(app, label)
    callbacks = list(handle._impl.update_cb)
    props = handle._impl.props
    with caplog.at_level(logging.WARNING, logger="viewer.gate"):
        hostile.update(handle._impl.uuid, **{attribute: junk})
        hostile.update(handle._impl.uuid, **{attribute: junk})
        time.sleep(0.3)
    assert handle._impl.update_cb == callbacks and handle._impl.props is props
    assert callbacks, f"{label} has no callbacks to protect"
    logged = [r for r in caplog.records if repr(attribute) in r.getMessage()]
    assert len(logged) <= 1  # once per process, not once per message
    assert_plain_action_answers(app, bystander)
    assert_consistent(app, hostile, bystander)


def test_value_with_an_extra_attribute_is_applied_without_it(
    app: ViewerApp, tabs: tuple[RawClient, RawClient]
) -> None:
    hostile, bystander = tabs
    brush = control(app, "Brush size")
    new = 2 if brush.value != 2 else 3
    sent = hostile.update(brush._impl.uuid, value=new, update_cb=[], props={})
    assert wait(lambda: app.session.brush == new)
    assert brush._impl.update_cb and brush._impl.props is not None
    assert bystander.wait_for(
        lambda m: m["type"] == "GuiUpdateMessage" and m["uuid"] == brush._impl.uuid, since=sent
    )
    echoed = bystander.messages("GuiUpdateMessage", since=sent)
    assert all(set(m["updates"]) == {"value"} for m in echoed if m["uuid"] == brush._impl.uuid)


# -- finding 3 and 8: choices only -----------------------------------------------------------------


def test_map_dropdown_refuses_a_path_and_reads_nothing(
    app: ViewerApp, tabs: tuple[RawClient, RawClient], tmp_path: Path, opened: list[str]
) -> None:
    hostile, bystander = tabs
    secret = tmp_path / "secret.txt"
    secret.write_text("....\n.##.\n....\n")
    opened.clear()
    grid_before = app.session.grid.blocked.copy()
    paths = (str(secret), "../../etc/passwd", "/etc/hostname", str(tmp_path))
    for value in paths:
        sent = hostile.update(uuid(app, "Map"), value=value)
        assert hostile.wait_for(lambda m: m["type"] == "NotificationShowMessage", since=sent)
    sent = hostile.press(uuid(app, "Download map"))
    assert hostile.wait_for(lambda m: m["type"] == "FileTransferStartDownload", since=sent)
    assert (app.session.grid.blocked == grid_before).all()
    assert not [p for p in opened if str(tmp_path) in p or p.endswith(("passwd", "hostname"))]
    assert_plain_action_answers(app, bystander)
    assert_consistent(app, hostile, bystander)


@pytest.mark.parametrize("label", ["Edit mode", "Colour by", "Algorithm", "Format"])
@pytest.mark.parametrize("value", ["no such choice", "", 7, None, ["a"], "x" * 5000])
def test_unknown_choices_are_refused_plainly(
    app: ViewerApp, tabs: tuple[RawClient, RawClient], label: str, value: Any
) -> None:
    hostile, bystander = tabs
    handle = control(app, label)
    before = handle.value
    sent = hostile.update(handle._impl.uuid, value=value)
    assert hostile.wait_for(lambda m: m["type"] == "NotificationShowMessage", since=sent)
    assert handle.value == before
    assert bystander.gui_values(handle._impl.uuid, since=sent) == []
    assert_consistent(app, hostile, bystander)


def test_checkbox_takes_only_booleans(app: ViewerApp, tabs: tuple[RawClient, RawClient]) -> None:
    hostile, bystander = tabs
    handle = control(app, "Safety band")
    before = handle.value
    for value in (1, "yes", None, 0.0):
        sent = hostile.update(handle._impl.uuid, value=value)
        assert hostile.wait_for(lambda m: m["type"] == "NotificationShowMessage", since=sent)
    assert handle.value is before
    assert_consistent(app, hostile, bystander)


# -- finding 5: k below its bound ------------------------------------------------------------------


@pytest.mark.parametrize("k", [1e-4, 1e-6, 1e-320, 0.0, -1.0])
def test_k_below_its_bound_is_refused_and_nothing_freezes(
    app: ViewerApp, tabs: tuple[RawClient, RawClient], k: float
) -> None:
    hostile, bystander = tabs
    handle = control(app, "k")
    before = handle.value
    sent = hostile.update(handle._impl.uuid, value=k)
    assert hostile.wait_for(lambda m: m["type"] == "NotificationShowMessage", since=sent)
    assert handle.value == before
    assert app.session.options.get("k") == before
    assert_plain_action_answers(app, bystander)


# -- camera, pointer, drag -------------------------------------------------------------------------


BAD_RAYS = [
    ([math.nan, 0.0, 10.0], [0.0, 0.0, -1.0]),
    ([0.0, 0.0, 10.0], [math.inf, 0.0, -1.0]),
    ([0.0, 0.0, 10.0], [0.0, 0.0, 0.0]),
    ([0.0, 0.0], [0.0, 0.0, -1.0]),
    ([0.0, 0.0, 10.0, 1.0], [0.0, 0.0, -1.0]),
    (None, None),
    ("ray", [0.0, 0.0, -1.0]),
    ([1e308, 1e308, 1e308], [0.0, 0.0, -1.0]),
]


@pytest.mark.parametrize(("origin", "direction"), BAD_RAYS)
def test_bad_click_rays_are_dropped(
    app: ViewerApp, tabs: tuple[RawClient, RawClient], origin: Any, direction: Any
) -> None:
    hostile, bystander = tabs
    revision = app.session.revision
    before = app.gate.refusals
    hostile.click(origin, direction)
    assert wait(lambda: app.gate.refusals > before)
    assert app.session.revision == revision
    assert_plain_action_answers(app, bystander)
    assert_consistent(app, hostile, bystander)


@pytest.mark.parametrize(
    "overrides",
    [
        {"fov": math.nan},
        {"fov": 0.0},
        {"position": [math.inf, 0.0, 0.0]},
        {"wxyz": [0.0, 0.0, 0.0, 0.0]},
        {"wxyz": [1.0, 0.0]},
        {"image_height": 1e308},
        {"image_width": -5},
        {"near": 10.0, "far": 1.0},
        {"look_at": "here"},
    ],
)
def test_bad_camera_messages_are_dropped(
    app: ViewerApp, tabs: tuple[RawClient, RawClient], overrides: dict[str, Any]
) -> None:
    hostile, bystander = tabs
    before = app.gate.refusals
    hostile.send_camera(**overrides)
    assert wait(lambda: app.gate.refusals > before)
    camera = app.server.get_clients()[max(app.server.get_clients())].camera
    assert all(math.isfinite(v) for v in camera.position)
    assert_plain_action_answers(app, bystander)


@pytest.mark.parametrize(
    "message",
    [
        {"type": "ScenePointerMessage", "event_type": "rect-select", "ray_origin": None,
         "ray_direction": None, "screen_pos": [[0.1, 0.1]], "modifier": "shift"},
        {"type": "ScenePointerMessage", "event_type": "rect-select", "ray_origin": None,
         "ray_direction": None, "screen_pos": [[0.1, math.nan], [0.5, 0.5]], "modifier": "shift"},
        {"type": "ScenePointerMessage", "event_type": "double-click", "ray_origin": None,
         "ray_direction": None, "screen_pos": [[0.1, 0.1]], "modifier": None},
        {"type": "ScenePointerMessage", "event_type": "click", "ray_origin": [0.0, 0.0, 1.0],
         "ray_direction": [0.0, 0.0, -1.0], "screen_pos": [[0.1, 0.1]], "modifier": "hyper"},
        {"type": "SceneNodeDragMessage", "phase": "update", "name": "/markers/start",
         "instance_index": None, "start_position": [0.0, 0.0, 0.0],
         "start_screen_pos": [0.5, 0.5], "end_position": [math.nan, 0.0, 0.0],
         "end_screen_pos": [0.5, 0.5], "button": "left", "modifier": None},
        {"type": "SceneNodeDragMessage", "phase": "sideways", "name": "/markers/start",
         "instance_index": None, "start_position": [0.0, 0.0, 0.0],
         "start_screen_pos": [0.5, 0.5], "end_position": [1.0, 0.0, 0.0],
         "end_screen_pos": [0.5, 0.5], "button": "left", "modifier": None},
        {"type": "SceneNodeClickMessage", "name": "/map/cells", "instance_index": -1,
         "ray_origin": [0.0, 0.0, 1.0], "ray_direction": [0.0, 0.0, -1.0],
         "screen_pos": [0.5, 0.5], "modifier": None},
    ],
)  # fmt: skip
def test_bad_pointer_and_drag_messages_are_dropped(
    app: ViewerApp, tabs: tuple[RawClient, RawClient], message: dict[str, Any]
) -> None:
    hostile, bystander = tabs
    revision = app.session.revision
    before = app.gate.refusals
    hostile.send(message)
    assert wait(lambda: app.gate.refusals > before)
    assert app.session.revision == revision
    assert_plain_action_answers(app, bystander)


# -- malformed frames ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "frame",
    [
        "text, not binary",
        b"\xc1\xc1\xc1",
        b"\x93\x01\x02\x03",  # a msgpack list
        b"\x81\xa4type\xa6Nobody",  # an unknown message type
        b"\x82\xa4type\xb0GuiUpdateMessage\xa4uuid\xa1x",  # a field missing
    ],
)
def test_malformed_frames_are_dropped_without_a_traceback(
    app: ViewerApp, tabs: tuple[RawClient, RawClient], frame: bytes | str
) -> None:
    hostile, bystander = tabs
    before = app.gate.refusals
    hostile.send_raw(frame)
    assert wait(lambda: app.gate.refusals > before)
    assert hostile.open and bystander.open
    assert_plain_action_answers(app, bystander)


def test_unexpected_fields_and_unrequested_types_are_dropped(
    app: ViewerApp, tabs: tuple[RawClient, RawClient]
) -> None:
    hostile, bystander = tabs
    before = app.gate.refusals
    hostile.send({"type": "GuiUpdateMessage", "uuid": uuid(app, "Width"), "updates": {"value": 9},
                  "excluded_self_client": 5})  # fmt: skip
    hostile.send({"type": "ShareUrlRequest"})  # would publish the viewer on a public relay
    hostile.send({"type": "NotificationShowMessage", "uuid": "x", "props": {}})
    assert wait(lambda: app.gate.refusals >= before + 3)
    assert control(app, "Width").value != 9
    assert app.server._share_tunnel is None
    assert_plain_action_answers(app, bystander)


def test_nothing_but_a_camera_message_before_registration(app: ViewerApp) -> None:
    early = RawClient(app.url, register=False)
    try:
        before = app.gate.refusals
        width = control(app, "Width")
        old = width.value
        early.update(width._impl.uuid, value=old + 1 if old < 1024 else old - 1)
        assert wait(lambda: app.gate.refusals > before)
        assert width.value == old
    finally:
        early.close()


# -- finding 7 and 8: uploads ----------------------------------------------------------------------


@pytest.mark.parametrize("name", ["..", ".", "", "x" * 300, "../../x.txt", "a/b.txt", "a\\b.map",
                                  "bad\x00name.txt"])  # fmt: skip
def test_bad_upload_names_are_refused_plainly(
    app: ViewerApp, tabs: tuple[RawClient, RawClient], name: str
) -> None:
    hostile, bystander = tabs
    sent = hostile.upload(uuid(app, "Upload map"), name, b"....\n.#..\n....\n")
    assert hostile.wait_for(lambda m: m["type"] == "NotificationShowMessage", since=sent)
    title, body = hostile.notifications(since=sent)[-1]
    assert title == "Upload refused"
    assert "/tmp" not in body and "iastar-upload" not in body
    assert wire.buffered_upload_bytes(app.server) == 0
    assert_plain_action_answers(app, bystander)


def test_upload_announcing_too_many_parts_or_bytes_is_refused_at_once(
    app: ViewerApp, tabs: tuple[RawClient, RawClient]
) -> None:
    hostile, bystander = tabs
    button = uuid(app, "Upload map")
    for size, parts in ((2**20, 10**7), (10**12, 10**6), (64 * 2**20, 64), (10, 0), (-1, 1)):
        sent = time.monotonic()
        transfer = hostile.start_upload(button, "big.txt", size, parts)
        for index in range(3):
            hostile.upload_part(button, transfer, index, b"x" * 2**18)
        if size >= 0:
            assert hostile.wait_for(lambda m: m["type"] == "NotificationShowMessage", since=sent)
        time.sleep(0.1)
        assert wire.buffered_upload_bytes(app.server) == 0
    assert_plain_action_answers(app, bystander)


def test_parts_beyond_the_announced_size_drop_the_upload(
    app: ViewerApp, tabs: tuple[RawClient, RawClient]
) -> None:
    hostile, bystander = tabs
    button = uuid(app, "Upload map")
    transfer = hostile.start_upload(button, "lies.txt", 1000, 3)
    sent = hostile.upload_part(button, transfer, 0, b"x" * 900)
    assert wait(lambda: wire.buffered_upload_bytes(app.server) == 900)
    hostile.upload_part(button, transfer, 1, b"x" * 900)
    assert hostile.wait_for(lambda m: m["type"] == "NotificationShowMessage", since=sent)
    assert wait(lambda: wire.buffered_upload_bytes(app.server) == 0)
    assert app.gate.uploads.in_flight() == 0
    assert_plain_action_answers(app, bystander)


def test_partial_upload_is_freed_when_the_tab_closes(app: ViewerApp) -> None:
    tab = RawClient(app.url)
    button = uuid(app, "Upload map")
    transfer = tab.start_upload(button, "half.txt", 3 * 2**20, 3)
    tab.upload_part(button, transfer, 0, b"." * 2**20)
    assert wait(lambda: wire.buffered_upload_bytes(app.server) == 2**20)
    tab.close()
    assert wait(lambda: wire.buffered_upload_bytes(app.server) == 0)
    assert wait(lambda: app.gate.uploads.in_flight() == 0)


def test_a_good_upload_still_loads(app: ViewerApp, tabs: tuple[RawClient, RawClient]) -> None:
    hostile, bystander = tabs
    revision = app.session.revision
    hostile.upload(uuid(app, "Upload map"), "tiny.txt", b"......\n.##...\n......\n......\n")
    assert wait(lambda: app.session.revision > revision)
    assert app.session.grid.shape in ((4, 6), (6, 4))
    assert_plain_action_answers(app, bystander)
    assert_consistent(app, hostile, bystander)


def test_upload_acks_reach_the_uploader_only_and_do_not_pile_up(
    app: ViewerApp, tabs: tuple[RawClient, RawClient]
) -> None:
    """viser broadcasts each part's ack into the buffer every new tab is sent, one key per part."""
    uploader, bystander = tabs
    button = uuid(app, "Upload map")
    parts = 0
    for n in range(3):
        revision = app.session.revision
        content = b"......\n.##...\n......\n" + b"......\n" * n
        uploader.upload(button, f"tiny{n}.txt", content, part=8)  # several parts each
        parts += -(-len(content) // 8)
        assert wait(lambda revision=revision: app.session.revision > revision)
    assert wait(lambda: len(uploader.messages("FileTransferPartAck")) == parts)
    last = uploader.messages("FileTransferPartAck")[-1]
    assert last["transferred_bytes"] == last["total_bytes"]
    assert bystander.messages("FileTransferPartAck") == []
    assert wire.buffered_acks(app.server) == 0
    newcomer = RawClient(app.url)
    try:
        assert wait(lambda: newcomer.messages("GuiUpdateMessage"))  # the replay has come
        assert newcomer.messages("FileTransferPartAck") == []
    finally:
        newcomer.close()


def test_upload_error_does_not_show_server_paths(
    app: ViewerApp, tabs: tuple[RawClient, RawClient]
) -> None:
    hostile, _ = tabs
    sent = hostile.upload(uuid(app, "Upload map"), "broken.png", b"not a png at all")
    assert hostile.wait_for(lambda m: m["type"] == "NotificationShowMessage", since=sent)
    _, body = hostile.notifications(since=sent)[-1]
    assert "broken.png" in body
    assert "/tmp" not in body and "iastar-upload" not in body, body


# -- finding 2: the origin -------------------------------------------------------------------------


@pytest.mark.parametrize(
    "origin",
    ["http://evil.example", "http://127.0.0.1:1", "null", None, "http://127.0.0.1.evil.example"],
)
def test_foreign_origins_get_403(app: ViewerApp, origin: str | None) -> None:
    with pytest.raises(InvalidStatus) as refused:
        RawClient(app.url, origin=origin)
    assert refused.value.response.status_code == 403


@pytest.mark.parametrize("alias", ["localhost", "127.0.0.1", "[::1]"])
def test_loopback_names_count_as_one_origin(app: ViewerApp, alias: str) -> None:
    tab = RawClient(app.url, origin=f"http://{alias}:{app.port}")
    try:
        assert tab.wait_for(lambda m: True) is not None and tab.open
    finally:
        tab.close()


def handshake_status(port: int, headers: list[tuple[str, str]]) -> int:
    """The HTTP status a hand-written websocket handshake gets (headers sent exactly as given)."""
    request = "GET / HTTP/1.1\r\n" + "".join(f"{k}: {v}\r\n" for k, v in headers) + "\r\n"
    with socket.create_connection(("127.0.0.1", port), timeout=10) as sock:
        sock.sendall(request.encode("latin-1"))
        status_line = sock.makefile("rb").readline().decode("latin-1")
    return int(status_line.split()[1])


def upgrade_headers(host: str, origin: str | None) -> list[tuple[str, str]]:
    headers = [
        ("Host", host),
        ("Upgrade", "websocket"),
        ("Connection", "Upgrade"),
        ("Sec-WebSocket-Key", base64.b64encode(os.urandom(16)).decode()),
        ("Sec-WebSocket-Version", "13"),
        ("Sec-WebSocket-Protocol", SUBPROTOCOL),
    ]
    return headers + ([("Origin", origin)] if origin is not None else [])


def test_handshake_by_hand_sees_the_same_rules(app: ViewerApp) -> None:
    own = f"127.0.0.1:{app.port}"
    assert handshake_status(app.port, upgrade_headers(own, f"http://{own}")) == 101
    assert handshake_status(app.port, upgrade_headers(own, "http://evil.example")) == 403


def test_a_rebound_domain_is_refused(app: ViewerApp) -> None:
    """DNS rebinding: the page's own domain resolves to 127.0.0.1, so Origin matches Host."""
    name = f"rebind.example:{app.port}"
    assert handshake_status(app.port, upgrade_headers(name, f"http://{name}")) == 403


@pytest.mark.parametrize("repeated", ["Host", "Origin", "Upgrade"])
def test_repeated_headers_are_refused_without_a_traceback(app: ViewerApp, repeated: str) -> None:
    own = f"127.0.0.1:{app.port}"
    headers = upgrade_headers(own, f"http://{own}")
    headers += [(k, v) for k, v in headers if k == repeated]
    assert handshake_status(app.port, headers) in (400, 403)


def test_allow_origin_adds_one_and_holds_under_all_interfaces() -> None:
    viewer = ViewerApp(port=0, host="0.0.0.0", allow_origins=["http://trusted.example:9999"])
    try:
        url = f"http://127.0.0.1:{viewer.port}"
        RawClient(url, origin="http://trusted.example:9999").close()
        RawClient(url).close()
        for origin in ("http://evil.example", "http://trusted.example:9998", None):
            with pytest.raises(InvalidStatus):
                RawClient(url, origin=origin)
    finally:
        viewer.stop()


# -- finding 4: a ROS YAML naming an image anywhere ---------------------------------------------


@pytest.mark.parametrize("image", ["/etc/hostname", "../../../../etc/hostname", "map.pgm"])
def test_ros_yaml_upload_reads_no_image_from_disk(
    app: ViewerApp, tabs: tuple[RawClient, RawClient], opened: list[str], image: str
) -> None:
    hostile, bystander = tabs
    yaml = f"image: {image}\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
    yaml += "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    sent = hostile.upload(uuid(app, "Upload map"), "map.yaml", yaml.encode())
    assert hostile.wait_for(lambda m: m["type"] == "NotificationShowMessage", since=sent)
    _, body = hostile.notifications(since=sent)[-1]
    assert "zip" in body and "map.yaml" in body, body
    assert not [p for p in opened if p.endswith(("hostname", "map.pgm"))], opened
    assert_plain_action_answers(app, bystander)


# -- planner options: the declared bounds the gate enforces lie within ParamInfo's --------------


def test_every_option_control_declares_bounds_within_its_param_info(app: ViewerApp) -> None:
    """So the gate's generic check of a control's props also enforces the planner's bounds."""
    import planner

    algorithm = app.session.algorithm
    checked = 0
    try:
        for name in planner.ALGORITHMS:
            app.session.set_algorithm(name)
            app.wait_rendered()
            assert wait(lambda: app.gui.params.keys() <= {p.name for p in app.session.params})
            infos = {info.name: info for info in app.session.params}
            for option, handle in app.gui.params.items():
                info = infos[option]
                if info.kind == "choice":
                    assert set(handle.options) <= set(info.choices), (name, option)
                elif info.kind in ("int", "float"):
                    if info.minimum is not None:
                        assert handle.min is not None, (name, option)
                        assert handle.min >= info.minimum, (name, option)
                        if info.exclusive_min:
                            assert handle.min > info.minimum, (name, option)
                    if info.maximum is not None:
                        assert handle.max is not None and handle.max <= info.maximum
                checked += 1
    finally:
        app.session.set_algorithm(algorithm)
        app.wait_rendered()
    assert checked > 5


def test_a_frame_over_the_size_limit_closes_only_its_own_tab(
    app: ViewerApp, tabs: tuple[RawClient, RawClient]
) -> None:
    from viewer.gate import MAX_FRAME_BYTES

    hostile, bystander = tabs
    hostile.send_raw(b"\x00" * (MAX_FRAME_BYTES + 1))
    assert wait(lambda: not hostile.open)
    assert hostile.close_code == 1009  # "message too big", from the websocket layer
    assert bystander.open
    assert_plain_action_answers(app, bystander)
