"""A viser client on a real socket, speaking the wire format a browser does, for hostile tests.

It connects with ``websockets`` (subprotocol ``viser-v<version>``, an ``Origin``
header like a browser's), sends msgpack maps exactly as viser's client encodes
them, and decodes every frame the server sends
(``[u64 msgpack length][u64 zstd length][zstd msgpack][binary buffers]``) into
message dicts, timestamped, so a test can ask what this tab was told and when.
Nothing here goes through viser's Python client code: the server sees a tab.
"""

from __future__ import annotations

import threading
import time
import uuid as uuid_module
from collections import deque
from collections.abc import Callable
from typing import Any

import msgspec
import viser
import zstandard
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

SUBPROTOCOL = f"viser-v{viser.__version__}"

Received = tuple[float, dict[str, Any]]


def decode_frame(frame: bytes) -> list[dict[str, Any]]:
    """The messages in one server frame (binary buffers left as placeholders)."""
    raw_length = int.from_bytes(frame[0:8], "little")
    zstd_length = int.from_bytes(frame[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(
        frame[16 : 16 + zstd_length], max_output_size=raw_length
    )
    payload = msgspec.msgpack.decode(inner)
    return list(payload["messages"])


class RawClient:
    """One tab: ``RawClient(url)`` connects and (by default) registers with a camera message.

    ``keep`` bounds how many messages it remembers each way (all by default).
    """

    def __init__(
        self,
        url: str,
        *,
        origin: str | None = "same",
        register: bool = True,
        keep: int | None = None,
    ) -> None:
        ws_url = url.replace("http://", "ws://")
        headers: dict[str, str] = {}
        if origin == "same":
            origin = url.rstrip("/")
        if origin is not None:
            headers["Origin"] = origin
        self.connection: ClientConnection = connect(
            ws_url,
            subprotocols=[SUBPROTOCOL],  # type: ignore[list-item]
            additional_headers=headers,
            max_size=None,
            open_timeout=10,
            compression=None,
        )
        # Everything heard and said, or the last ``keep`` (a long soak need not hold them all).
        self.received: deque[Received] = deque(maxlen=keep)
        self.sent: deque[Received] = deque(maxlen=keep)
        self.close_code: int | None = None
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()
        if register:
            self.send_camera()

    # -- receiving ---------------------------------------------------------------------------------

    def _read(self) -> None:
        try:
            for frame in self.connection:
                if isinstance(frame, bytes):
                    now = time.monotonic()
                    messages = decode_frame(frame)
                    with self._lock:
                        self.received.extend((now, message) for message in messages)
        except ConnectionClosed:
            pass
        finally:
            self.close_code = self.connection.close_code or -1

    @property
    def open(self) -> bool:
        """Whether the server still has this tab connected."""
        return self.close_code is None

    def messages(self, kind: str | None = None, since: float = 0.0) -> list[dict[str, Any]]:
        """Messages received (of type ``kind``) at or after ``since`` (``time.monotonic()``)."""
        with self._lock:
            return [
                m for t, m in self.received if t >= since and (kind is None or m["type"] == kind)
            ]

    def wait_for(
        self,
        predicate: Callable[[dict[str, Any]], bool],
        *,
        since: float = 0.0,
        timeout: float = 5.0,
    ) -> float | None:
        """Seconds from ``since`` until a message matching ``predicate`` arrived, or ``None``."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self._lock:
                for t, message in self.received:
                    if t >= since and predicate(message):
                        return t - since
            if not self.open:
                return None
            time.sleep(0.005)
        return None

    def notifications(self, since: float = 0.0) -> list[tuple[str, str]]:
        """(title, body) of every notification shown to this tab."""
        shown = []
        for message in self.messages("NotificationShowMessage", since):
            props = message.get("props", message)
            shown.append((str(props.get("title", "")), str(props.get("body", ""))))
        return shown

    def gui_values(self, uuid: str, since: float = 0.0) -> list[Any]:
        """Every value the server told this tab for control ``uuid``."""
        return [
            m["updates"]["value"]
            for m in self.messages("GuiUpdateMessage", since)
            if m["uuid"] == uuid and "value" in m["updates"]
        ]

    def shown_value(self, uuid: str) -> tuple[bool, Any]:
        """What this tab's control ``uuid`` shows: the latest value it was told or set itself.

        Returns ``(False, None)`` when neither happened since the tab connected.
        """
        with self._lock:
            events = [
                (t, m["updates"]["value"])
                for t, m in [*self.received, *self.sent]
                if m["type"] == "GuiUpdateMessage" and m["uuid"] == uuid and "value" in m["updates"]
            ]
        if not events:
            return False, None
        return True, max(events, key=lambda event: event[0])[1]

    # -- sending -----------------------------------------------------------------------------------

    def send(self, message: dict[str, Any]) -> float:
        """Send one message map as viser's client does; returns the send time."""
        now = time.monotonic()
        with self._lock:
            self.sent.append((now, message))
        self.connection.send(msgspec.msgpack.encode(message))
        return now

    def send_raw(self, frame: bytes | str) -> float:
        """Send a frame as is (malformed input)."""
        now = time.monotonic()
        self.connection.send(frame)
        return now

    def send_camera(self, **overrides: Any) -> float:
        """A camera report (the first one registers the tab)."""
        message: dict[str, Any] = {
            "type": "ViewerCameraMessage",
            "wxyz": [1.0, 0.0, 0.0, 0.0],
            "position": [5.0, 5.0, 20.0],
            "fov": 1.0,
            "near": 0.01,
            "far": 1000.0,
            "image_height": 400,
            "image_width": 640,
            "look_at": [5.0, 5.0, 0.0],
            "up_direction": [0.0, 0.0, 1.0],
        }
        message.update(overrides)
        return self.send(message)

    def update(self, uuid: str, **updates: Any) -> float:
        """A GUI update message for control ``uuid``."""
        return self.send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": updates})

    def press(self, uuid: str) -> float:
        """Click a button."""
        return self.update(uuid, value=True)

    def click(self, origin: Any, direction: Any, screen: Any = ((0.5, 0.5),)) -> float:
        """A scene click with the given ray."""
        return self.send(
            {
                "type": "ScenePointerMessage",
                "event_type": "click",
                "ray_origin": origin,
                "ray_direction": direction,
                "screen_pos": screen,
                "modifier": None,
            }
        )

    def start_upload(self, button_uuid: str, filename: str, size: int, part_count: int) -> str:
        """Announce an upload; returns its transfer id."""
        transfer = uuid_module.uuid4().hex
        self.send(
            {
                "type": "FileTransferStartUpload",
                "source_component_uuid": button_uuid,
                "transfer_uuid": transfer,
                "filename": filename,
                "mime_type": "application/octet-stream",
                "part_count": part_count,
                "size_bytes": size,
            }
        )
        return transfer

    def upload_part(self, button_uuid: str, transfer: str, index: int, content: bytes) -> float:
        """Send one part of an upload."""
        return self.send(
            {
                "type": "FileTransferPart",
                "source_component_uuid": button_uuid,
                "transfer_uuid": transfer,
                "part_index": index,
                "content": content,
            }
        )

    def upload(self, button_uuid: str, filename: str, content: bytes, part: int = 2**20) -> float:
        """Upload a whole file in parts of ``part`` bytes; returns when the last part went."""
        parts = [content[i : i + part] for i in range(0, len(content), part)]
        transfer = self.start_upload(button_uuid, filename, len(content), len(parts))
        sent = time.monotonic()
        for index, chunk in enumerate(parts):
            sent = self.upload_part(button_uuid, transfer, index, chunk)
        return sent

    def close(self) -> None:
        """Close the tab."""
        self.connection.close()
        self._thread.join(timeout=5)
