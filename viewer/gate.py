"""The gate: every websocket handshake and every message from a browser is checked first.

viser trusts its browser. It applies any attribute an update message names,
re-broadcasts a GUI value to every other tab *before* any application callback
can refuse it, buffers upload parts a client announces without limit, and
crashes a connection's handler on a frame it cannot decode. A web page or a
program on the same machine can send all of these. So :func:`install_gate`
puts one :class:`Gate` in front of viser's own handling (through
:mod:`viewer.wire`), and nothing reaches viser that the gate has not checked:

* **handshake**: the websocket Origin must be the viewer's own page or one
  given with ``--allow-origin`` (:mod:`viewer.origin`); otherwise HTTP 403;
* **shape**: a frame must be a msgpack map naming a message type a viser
  browser sends, with exactly that type's fields, each of its declared type,
  numbers finite and of sane magnitude, strings and lists of bounded length;
* **GUI values**: an update may change only ``value`` (any other attribute is
  ignored and logged once), of a control that exists, is enabled, and declares
  that value: a number within the slider's or number field's ``min``/``max``
  (whole for whole-number controls), a dropdown or button-group value among
  its options, a checkbox ``True``/``False``, text of bounded length. A control
  built from a planner ``ParamInfo`` declares bounds within the ``ParamInfo``'s
  (``viewer.controls``), so checking its props checks the planner's bounds;
* **camera and pointer**: finite rays with a non-zero direction, screen points
  where a screen is, one point per click and two per rectangle;
* **uploads**: a plain file name, an announced size and part count within
  :mod:`viewer.uploads`' limits, parts that stay within what was announced;
  a refused upload's buffered parts are freed, and so are a closed tab's;
* **order**: nothing but a camera message before viser has registered the tab.

A refused message changes nothing: the sender gets a notification (when it is
a registered tab), a refused GUI value is reset on the sender's screen to the
value every other tab shows, and the other tabs see nothing at all.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import threading
import typing
from collections.abc import Callable, Iterable
from http import HTTPStatus
from typing import Any

import msgspec
import viser
from viser import _messages
from websockets.asyncio.server import ServerConnection
from websockets.http11 import Request, Response

from viewer import wire
from viewer.crossing import CrossedValues
from viewer.origin import Origin, OriginPolicy
from viewer.uploads import MAX_UPLOAD_BYTES, UploadLedger, UploadRefused
from viewer.wire import ClientInput

LOG = logging.getLogger("viewer.gate")

MAX_TEXT_CHARS = 1000
"""Longest text a text field accepts from a browser."""

MAX_STRING_CHARS = 4096
"""Longest string in any other message field (names, ids, file types)."""

MAX_SEQUENCE = 64
"""Longest list in a message (a camera, a ray and a rectangle need a few numbers)."""

MAX_MAGNITUDE = 1e12
"""Largest absolute number a browser may send for a coordinate or a setting without bounds."""

MAX_WHOLE = 2**53
"""Largest absolute whole number: beyond it a browser's numbers are no longer exact."""

MAX_FRAME_BYTES = MAX_UPLOAD_BYTES + 2**16
"""Largest websocket frame read at all (a whole upload in one part, plus its header)."""

_SINGLE_HEADERS = ("Upgrade", "Accept-Encoding", "Origin", "Host")
"""Request headers that must appear at most once."""


class Refused(Exception):
    """A refused message: ``notice`` is shown to its sender, ``reset`` is the control to reset."""

    def __init__(self, notice: str, *, title: str = "Input refused", reset: Any = None) -> None:
        super().__init__(notice)
        self.notice = notice
        self.title = title
        self.reset = reset


class _Quiet(Exception):
    """A message dropped without telling the sender (malformed or not for this server).

    ``kind`` names the rule it broke; the log has one line per kind, not per message.
    """

    def __init__(self, text: str, kind: str | None = None) -> None:
        super().__init__(text)
        self.kind = kind or text


def install_gate(server: viser.ViserServer, *, allow_origins: Iterable[Origin | str] = ()) -> Gate:
    """Check every handshake and message ``server`` receives from now on; returns the gate.

    Call it right after creating the server (``viewer.app.ViewerApp`` does).

    Raises
    ------
    viewer.origin.OriginError
        An ``allow_origins`` entry is not an origin URL.
    viewer.wire.WireError
        viser is not the pinned version.
    """
    gate = Gate(server, OriginPolicy(allow_origins))
    wire.hook(server, on_handshake=gate.check_handshake, on_frame=gate.filter)
    wire.on_disconnect(server, gate.forget_client)
    wire.route_upload_acks(server)
    wire.after_gui_update(server, gate.after_update)
    return gate


class Gate:
    """The checks themselves; :func:`install_gate` wires one to a server.

    Parameters
    ----------
    server : viser.ViserServer
        The server whose GUI declares what values are allowed.
    origins : OriginPolicy
        Which pages may connect.
    uploads : UploadLedger, optional
        The upload limits (the defaults of :mod:`viewer.uploads`).
    """

    def __init__(
        self,
        server: viser.ViserServer,
        origins: OriginPolicy,
        uploads: UploadLedger | None = None,
    ) -> None:
        self.server = server
        self.origins = origins
        self.uploads = uploads or UploadLedger()
        self.crossing = CrossedValues()
        self._logged: set[str] = set()
        self._introduced: set[int] = set()  # tabs whose first camera message passed
        self._lock = threading.Lock()
        self.refusals = 0
        """How many messages were refused (quietly or not) since the gate went in."""

    # -- the two entry points ---------------------------------------------------------------------

    def check_handshake(self, connection: ServerConnection, request: Request) -> Response | None:
        """An HTTP 403 for a websocket handshake from a page not allowed; ``None`` otherwise.

        Called for every HTTP request; one that repeats a header viser reads as one
        value gets HTTP 400 (viser would fail on it with a traceback).
        """
        if any(len(request.headers.get_all(name)) > 1 for name in _SINGLE_HEADERS):
            self._log_once("headers", "refused an HTTP request that repeats a header")
            return connection.respond(HTTPStatus.BAD_REQUEST, "A header is repeated.\n")
        upgrade = request.headers.get_all("Upgrade")
        if not any(value.lower() == "websocket" for value in upgrade):
            return None  # the page and its assets: viser serves them
        origins = request.headers.get_all("Origin")
        hosts = request.headers.get_all("Host")
        if len(hosts) != 1:
            why: str | None = "a handshake without a Host header"
        else:
            why = self.origins.refusal(
                origins[0] if origins else None, hosts[0], bound_port=self.server.get_port()
            )
        if why is None:
            connection.protocol.max_message_size = MAX_FRAME_BYTES
            return None
        self._log_once(f"origin:{why}", f"refused a websocket: {why}")
        return connection.respond(
            HTTPStatus.FORBIDDEN,
            "This viewer accepts connections only from its own page "
            "(start it with --allow-origin URL to add another).\n",
        )

    def filter(self, client_id: int, frame: bytes | str) -> bytes | None:
        """The frame viser may handle (maybe with ignored attributes removed), or ``None``."""
        try:
            return self._check(client_id, frame)
        except Refused as refusal:
            self._refuse(client_id, refusal)
        except _Quiet as quiet:
            self._log_once(
                f"quiet:{quiet.kind}", f"dropped a message from tab {client_id}: {quiet}"
            )
        except Exception as error:  # a gap in the checks: drop the message, keep serving
            LOG.warning(
                "dropped a message from tab %s that the gate could not check (%s: %s)",
                client_id,
                type(error).__name__,
                error,
            )
        with self._lock:
            self.refusals += 1
        return None

    def forget_client(self, client_id: int) -> None:
        """Free what a closed tab's unfinished uploads hold."""
        self._introduced.discard(client_id)
        for transfer in self.uploads.forget_client(client_id):
            wire.drop_upload(self.server, client_id, transfer)

    # -- checking ---------------------------------------------------------------------------------

    def _check(self, client_id: int, frame: bytes | str) -> bytes | None:
        if not isinstance(frame, bytes):
            raise _Quiet("a text frame (viser speaks binary msgpack)")
        try:
            mapping = msgspec.msgpack.decode(frame)
        except msgspec.DecodeError:
            raise _Quiet("bytes that are not msgpack") from None
        if not isinstance(mapping, dict):
            raise _Quiet("msgpack that is not a map")
        kind = mapping.get("type")
        rule = _RULES.get(kind) if isinstance(kind, str) else None
        if rule is None:
            raise _Quiet(
                f"a message of type {str(kind)[:80]!r}, which browsers do not send", "type"
            )
        message_cls, semantic = rule
        is_camera = message_cls is _messages.ViewerCameraMessage
        if not is_camera and client_id not in self._introduced:
            raise _Quiet(f"{kind} before the tab's first camera message", "order")
        _check_fields(message_cls, mapping)
        replacement = semantic(self, client_id, mapping)
        if is_camera:
            self._introduced.add(client_id)  # viser registers the tab on this message
        return frame if replacement is None else msgspec.msgpack.encode(replacement)

    def _gui_update(self, client_id: int, mapping: dict[str, Any]) -> dict[str, Any] | None:
        updates: dict[str, Any] = mapping["updates"]
        handle = wire.gui_handle(self.server, client_id, mapping["uuid"])
        if handle is None:
            raise _Quiet("a value for a control that does not exist")
        ignored = sorted(str(name)[:40] for name in updates if name != "value")
        for name in ignored:
            self._log_once(
                f"attr:{name}" if hasattr(handle._impl, name) else "attr:?",
                f"ignored attribute {name!r} in a GUI update from a browser "
                "(browsers may change only a control's value)",
            )
        if "value" not in updates:
            raise _Quiet("a GUI update without a value")
        value = updates["value"]
        label = _label(handle)
        if handle.disabled:
            raise Refused(f"{label} is disabled right now.", reset=handle)
        problem = value_problem(handle, value)
        if problem is not None:
            raise Refused(problem, reset=handle)
        if ignored:
            return {"type": mapping["type"], "uuid": mapping["uuid"], "updates": {"value": value}}
        return None

    def _camera(self, client_id: int, mapping: dict[str, Any]) -> None:
        if not 0.0 < mapping["fov"] < math.pi:
            raise _Quiet("a camera field of view outside (0, pi)")
        if not 0.0 < mapping["near"] < mapping["far"]:
            raise _Quiet("camera clip planes that are not 0 < near < far")
        if not (0 <= mapping["image_height"] <= 2**15 and 0 <= mapping["image_width"] <= 2**15):
            raise _Quiet("a camera image size outside 0..32768")
        if _norm(mapping["wxyz"]) < 1e-9:
            raise _Quiet("a camera orientation that is all zeros")

    def _pointer(self, client_id: int, mapping: dict[str, Any]) -> None:
        points = mapping["screen_pos"]
        wanted = 1 if mapping["event_type"] == "click" else 2
        if len(points) != wanted:
            raise _Quiet(f"a {mapping['event_type']} with {len(points)} screen points", "points")
        _screen_points(points)
        if mapping["event_type"] == "click":
            _ray(mapping["ray_origin"], mapping["ray_direction"])

    def _node_click(self, client_id: int, mapping: dict[str, Any]) -> None:
        _instance(mapping["instance_index"])
        _ray(mapping["ray_origin"], mapping["ray_direction"])
        _screen_points([mapping["screen_pos"]])

    def _node_drag(self, client_id: int, mapping: dict[str, Any]) -> None:
        _instance(mapping["instance_index"])
        _screen_points([mapping["start_screen_pos"], mapping["end_screen_pos"]])

    def _upload_start(self, client_id: int, mapping: dict[str, Any]) -> None:
        handle = wire.gui_handle(self.server, client_id, mapping["source_component_uuid"])
        if not isinstance(handle, viser.GuiUploadButtonHandle):
            raise _Quiet("an upload for a control that is not an upload button")
        if handle.disabled:
            raise Refused(f"{_label(handle)} is disabled right now.", title="Upload refused")
        try:
            self.uploads.start(
                client_id,
                mapping["transfer_uuid"],
                mapping["filename"],
                mapping["size_bytes"],
                mapping["part_count"],
            )
        except UploadRefused as error:
            raise Refused(str(error), title="Upload refused") from None

    def _upload_part(self, client_id: int, mapping: dict[str, Any]) -> None:
        transfer = mapping["transfer_uuid"]
        try:
            self.uploads.part(client_id, transfer, mapping["part_index"], len(mapping["content"]))
        except KeyError:
            raise _Quiet("a part of an upload that was not started or was refused") from None
        except UploadRefused as error:
            self.uploads.forget(transfer)
            wire.drop_upload(self.server, client_id, transfer)
            raise Refused(str(error), title="Upload refused") from None

    def _never(self, client_id: int, mapping: dict[str, Any]) -> None:
        raise _Quiet(f"{mapping['type']}, which this viewer never asks for", mapping["type"])

    def _accept(self, client_id: int, mapping: dict[str, Any]) -> None:
        return None

    # -- answering --------------------------------------------------------------------------------

    def _refuse(self, client_id: int, refusal: Refused) -> None:
        self._log_once(
            f"refused:{refusal.notice}", f"refused from tab {client_id}: {refusal.notice}"
        )
        client = wire.registered(self.server, client_id)
        if client is None:
            return
        if refusal.reset is not None:
            # Put the sender's control back where every other tab (and the server) has it.
            self._send_value(client_id, refusal.reset)
        client.add_notification(refusal.title, refusal.notice, auto_close_seconds=8.0, color="red")

    def after_update(self, client_id: int, uuid: str) -> None:
        """A GUI value from ``client_id`` was applied: if it crossed another tab's, show it to all.

        Sent to every tab, the sender included, in the one stream viser sends every tab's
        changes in, so it arrives after the value it overrode (a message to the sender
        alone travels in another stream, and could arrive before it).
        """
        if self.crossing.crossed(client_id, uuid):
            handle = wire.shared_gui_handle(self.server, uuid)
            if handle is not None and not isinstance(
                handle, (viser.GuiButtonHandle, viser.GuiUploadButtonHandle)
            ):
                wire.broadcast(self.server, _value_message(handle))

    def _send_value(self, client_id: int, handle: wire.ClientInput) -> None:
        """Show ``client_id`` the value the server (and every other tab) has for ``handle``."""
        if isinstance(handle, (viser.GuiButtonHandle, viser.GuiUploadButtonHandle)):
            return  # a button shows no value
        wire.send_to_client(self.server, client_id, _value_message(handle))

    def _log_once(self, key: str, text: str) -> None:
        with self._lock:
            if key in self._logged or len(self._logged) >= 10_000:
                return
            self._logged.add(key)
        LOG.warning("%s", text)


# -- value rules, read from the control's declared props ----------------------------------------


def value_problem(handle: ClientInput, value: Any) -> str | None:
    """Why ``value`` is not one ``handle`` declares, or ``None`` when it is.

    Generic over viser's input handles: the rule comes from the control's own
    props (``min``/``max``, ``options``, its value's type), never from its label.
    """
    label = _label(handle)
    shown = _shown(value)
    if isinstance(handle, viser.GuiButtonHandle):
        return None if isinstance(value, bool) else f"{label} is a button; got {shown}."
    if isinstance(handle, viser.GuiUploadButtonHandle):
        return f"{label} takes a file upload, not a value."
    if isinstance(handle, viser.GuiCheckboxHandle):
        return None if isinstance(value, bool) else f"{label} must be on or off; got {shown}."
    if isinstance(handle, (viser.GuiDropdownHandle, viser.GuiButtonGroupHandle)):
        options = tuple(handle.options)
        if isinstance(value, str) and value in options:
            return None
        listed = ", ".join(repr(o) for o in options[:12]) + (", ..." if len(options) > 12 else "")
        return f"{label} must be one of {listed}; got {shown}."
    if isinstance(handle, viser.GuiTextHandle):
        if not isinstance(value, str):
            return f"{label} takes text; got {shown}."
        if len(value) > MAX_TEXT_CHARS:
            return f"{label} takes at most {MAX_TEXT_CHARS} characters; got {len(value)}."
        return None
    if isinstance(handle, (viser.GuiSliderHandle, viser.GuiNumberHandle)):
        return _number_problem(label, value, handle.value, handle.min, handle.max)
    if isinstance(handle, viser.GuiMultiSliderHandle):
        return _numbers_problem(label, value, handle.value, handle.min, handle.max)
    if isinstance(handle, (viser.GuiVector2Handle, viser.GuiVector3Handle)):
        return _numbers_problem(label, value, handle.value, handle.min, handle.max)
    if isinstance(handle, (viser.GuiRgbHandle, viser.GuiRgbaHandle)):
        return _numbers_problem(label, value, handle.value, 0, 255)
    return f"{label} cannot be set from the browser."


def _number_problem(
    label: str, value: Any, current: Any, low: float | None, high: float | None
) -> str | None:
    shown = _shown(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"{label} must be a number; got {shown}."
    if isinstance(value, float) and not math.isfinite(value):
        return f"{label} must be a finite number; got {shown}."
    whole = isinstance(current, int) and not isinstance(current, bool)
    if whole and isinstance(value, float) and not value.is_integer():
        return f"{label} must be a whole number; got {shown}."
    limit = MAX_WHOLE if whole else MAX_MAGNITUDE
    low = -limit if low is None else max(low, -limit)
    high = limit if high is None else min(high, limit)
    if not low <= value <= high:
        return f"{label} must be between {low:g} and {high:g}; got {shown}."
    return None


def _numbers_problem(label: str, value: Any, current: Any, low: Any, high: Any) -> str | None:
    if not isinstance(value, (list, tuple)) or len(value) != len(current):
        return f"{label} takes {len(current)} numbers; got {_shown(value)}."
    for index, (number, now) in enumerate(zip(value, current, strict=True)):
        part_low = low[index] if isinstance(low, (list, tuple)) else low
        part_high = high[index] if isinstance(high, (list, tuple)) else high
        problem = _number_problem(f"{label}[{index}]", number, now, part_low, part_high)
        if problem is not None:
            return problem
    return None


def _label(handle: ClientInput) -> str:
    label = getattr(handle, "label", None) or "This control"
    return f"{str(label)[:60]!r}"


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


# -- message shapes, read from viser's own message declarations --------------------------------


def _value_message(handle: ClientInput) -> _messages.GuiUpdateMessage:
    """The message that shows ``handle``'s current value."""
    return _messages.GuiUpdateMessage(handle._impl.uuid, {"value": handle.value})


def _check_fields(message_cls: type, mapping: dict[str, Any]) -> None:
    """Raise :class:`_Quiet` unless ``mapping`` has exactly ``message_cls``'s fields, well typed."""
    hints = _hints(message_cls)
    required, optional = _field_names(message_cls)
    names = set(mapping) - {"type"}
    missing = required - names
    extra = names - required - optional
    if missing or extra:
        raise _Quiet(
            f"{message_cls.__name__} with fields missing {sorted(missing)[:5]} "
            f"or unknown {sorted(str(e)[:40] for e in extra)[:5]}",
            f"fields:{message_cls.__name__}",
        )
    for name in names:
        if not _conforms(mapping[name], hints[name]):
            raise _Quiet(f"{message_cls.__name__}.{name} of the wrong type or out of range")


def _conforms(value: Any, annotation: Any) -> bool:
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if annotation is Any:
        return True
    if annotation is bool:
        return isinstance(value, bool)
    if annotation is float:
        return (
            isinstance(value, (int, float))
            and not isinstance(value, bool)
            and math.isfinite(value)
            and abs(value) <= MAX_MAGNITUDE
        )
    if annotation is int:
        return isinstance(value, int) and not isinstance(value, bool) and abs(value) <= MAX_WHOLE
    if annotation is str:
        return isinstance(value, str) and len(value) <= MAX_STRING_CHARS
    if annotation is bytes:
        return isinstance(value, bytes)
    if annotation is type(None):
        return value is None
    if origin is typing.Literal:
        return any(value == arg and type(value) is type(arg) for arg in args)
    if origin is typing.Union:
        return any(_conforms(value, arg) for arg in args)
    if origin is tuple:
        if not isinstance(value, (list, tuple)) or len(value) > MAX_SEQUENCE:
            return False
        if len(args) == 2 and args[1] is Ellipsis:
            return all(_conforms(item, args[0]) for item in value)
        return len(value) == len(args) and all(
            _conforms(item, arg) for item, arg in zip(value, args, strict=True)
        )
    if origin is dict:
        return (
            isinstance(value, dict)
            and len(value) <= MAX_SEQUENCE
            and all(
                isinstance(key, str) and _conforms(item, args[1]) for key, item in value.items()
            )
        )
    return False


_HINTS: dict[type, dict[str, Any]] = {}
_FIELDS: dict[type, tuple[frozenset[str], frozenset[str]]] = {}


def _hints(message_cls: type) -> dict[str, Any]:
    if message_cls not in _HINTS:
        _HINTS[message_cls] = typing.get_type_hints(message_cls)
    return _HINTS[message_cls]


def _field_names(message_cls: type) -> tuple[frozenset[str], frozenset[str]]:
    if message_cls not in _FIELDS:
        fields = dataclasses.fields(message_cls)
        has_default = {
            f.name
            for f in fields
            if f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING
        }
        _FIELDS[message_cls] = (
            frozenset(f.name for f in fields) - has_default,
            frozenset(has_default),
        )
    return _FIELDS[message_cls]


def _norm(values: Iterable[float]) -> float:
    return math.sqrt(sum(float(v) ** 2 for v in values))


def _ray(origin: Any, direction: Any) -> None:
    if origin is None or direction is None:
        raise _Quiet("a click without a ray")
    if _norm(direction) < 1e-12:
        raise _Quiet("a click ray with no direction")


def _screen_points(points: Iterable[Iterable[float]]) -> None:
    for point in points:
        if not all(-1.0 <= float(v) <= 2.0 for v in point):
            raise _Quiet("a screen position far off the screen")


def _instance(index: int | None) -> None:
    if index is not None and not 0 <= index < 2**31:
        raise _Quiet("a negative or huge instance index")


_Semantic = Callable[[Gate, int, dict[str, Any]], "dict[str, Any] | None"]

_RULES: dict[str, tuple[type, _Semantic]] = {
    cls.__name__: (cls, rule)
    for cls, rule in (
        (_messages.ViewerCameraMessage, Gate._camera),
        (_messages.ScenePointerMessage, Gate._pointer),
        (_messages.SceneNodeClickMessage, Gate._node_click),
        (_messages.SceneNodeDragMessage, Gate._node_drag),
        (_messages.TransformControlsUpdateMessage, Gate._accept),
        (_messages.TransformControlsDragStartMessage, Gate._accept),
        (_messages.TransformControlsDragEndMessage, Gate._accept),
        (_messages.GuiUpdateMessage, Gate._gui_update),
        (_messages.GuiButtonHoldMessage, Gate._accept),
        (_messages.GuiFormSubmitMessage, Gate._accept),
        (_messages.GuiFormDirtyMessage, Gate._accept),
        (_messages.CommandTriggerMessage, Gate._accept),
        (_messages.FileTransferStartUpload, Gate._upload_start),
        (_messages.FileTransferPart, Gate._upload_part),
        # Answers to requests this viewer never makes, and the share tunnel, which would
        # publish the viewer on a public relay at any tab's request.
        (_messages.GetRenderResponseMessage, Gate._never),
        (_messages.LocalStorageGetItemResponseMessage, Gate._never),
        (_messages.ShareUrlRequest, Gate._never),
        (_messages.ShareUrlDisconnect, Gate._never),
    )
}
"""The message types a viser 1.1.1 browser sends, each with its check beyond the field types."""
