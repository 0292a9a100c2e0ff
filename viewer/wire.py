"""The two hooks into viser 1.1.1's websocket server that the gate needs, and nothing else.

viser gives an application no say over its handshake or its incoming
messages: the ``websockets`` server it runs is local to its server thread, and
an incoming GUI value is applied and re-broadcast to every other tab before any
application callback runs. Without forking viser, this module reaches the one
object that decides both, the ``websockets`` ``Server``, and replaces two of
its callables:

* ``Server.process_request``, which ``websockets`` calls for every HTTP request
  (the page and the websocket handshake): :func:`hook` runs the given
  ``on_handshake`` first, so a refused handshake never reaches viser;
* each accepted connection's ``recv``, which viser's message consumer awaits for
  every frame: the given ``on_frame`` sees the raw bytes first and decides what,
  if anything, viser receives.

It also frees what viser keeps for an upload the gate abandons
(:func:`drop_upload`), and sends viser's upload acknowledgements to the
uploading tab alone (:func:`route_upload_acks`): viser broadcasts them into
the buffer it replays to every new tab, under a key that is new for every part
of every upload, so they would pile up there for as long as the server runs
(and show one tab's upload progress in every other). :func:`after_gui_update`
calls back once viser has applied (and broadcast) a GUI value.

In the package, this module alone touches viser's private attributes (the
tests' ``tests/viewer/viewer_clients.py`` does too); ``pyproject.toml`` pins
``viser==1.1.1`` for that reason.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
from collections.abc import Awaitable, Callable
from typing import Any

import viser
from viser import _messages
from viser._messages import FileTransferPartAck
from websockets.asyncio.server import Server, ServerConnection
from websockets.http11 import Request, Response

ClientInput = (
    viser.GuiInputHandle[Any]
    | viser.GuiButtonHandle
    | viser.GuiUploadButtonHandle
    | viser.GuiButtonGroupHandle
    | viser.GuiDropdownHandle[Any]
)
"""Every viser handle a browser can send a value or a file to."""

FrameFilter = Callable[[int, bytes | str], bytes | None]
"""``on_frame(client_id, frame)``: the bytes viser should receive, or ``None`` to drop the frame."""

HandshakeCheck = Callable[[ServerConnection, Request], Response | None]
"""``on_handshake(connection, request)``: a refusal to send instead, or ``None`` to go on."""


class WireError(RuntimeError):
    """viser's server is not shaped as this module expects (another viser version)."""


def hook(
    server: viser.ViserServer,
    *,
    on_handshake: HandshakeCheck,
    on_frame: FrameFilter,
    timeout: float = 5.0,
) -> None:
    """Put ``on_handshake`` and ``on_frame`` in front of ``server``'s own handling.

    Runs on the server's event loop, so no handshake is half-way through while
    the hooks go in; a connection already open (one opened between the server's
    start and this call) is closed, so every tab that stays connected was checked.

    Raises
    ------
    WireError
        The ``websockets`` server could not be found (a viser other than 1.1.1).
    """
    websock = server._websock_server
    loop = websock._background_event_loop
    if loop is None:
        raise WireError("viser's websocket server is not running")

    async def install() -> None:
        ws_server = _find_websockets_server()
        original = ws_server.process_request

        def process_request(connection: ServerConnection, request: Request) -> Any:
            refusal = on_handshake(connection, request)
            if refusal is not None:
                return refusal
            if any(v.lower() == "websocket" for v in request.headers.get_all("Upgrade")):
                _gate_connection(connection, websock, on_frame)
            return original(connection, request) if original is not None else None

        ws_server.process_request = process_request
        for connection in tuple(websock._live_connections.values()):
            await connection.close(1008, "reconnect")

    future = asyncio.run_coroutine_threadsafe(install(), loop)
    try:
        future.result(timeout)
    except concurrent.futures.TimeoutError:
        raise WireError("viser's event loop did not answer") from None


def _find_websockets_server() -> Server:
    """The ``websockets`` server viser's ``start_server`` coroutine is serving with.

    viser keeps it only as the local ``serve_future`` of that coroutine (what
    ``async with websockets.asyncio.server.serve(...)`` gives), which runs as a
    task on the server's event loop for the server's whole life.
    """
    for task in asyncio.all_tasks():
        frame = getattr(task.get_coro(), "cr_frame", None)
        serving = frame.f_locals.get("serve_future") if frame is not None else None
        if isinstance(serving, Server):
            return serving
    raise WireError("viser's websockets server was not found (is viser 1.1.1 installed?)")


def _gate_connection(connection: ServerConnection, websock: Any, on_frame: FrameFilter) -> None:
    """Make ``connection.recv`` hand viser only the frames ``on_frame`` lets through."""
    receive: Callable[[], Awaitable[bytes | str]] = connection.recv
    client_id: int | None = None

    async def recv(*args: Any, **kwargs: Any) -> bytes:
        nonlocal client_id
        while True:
            frame = await receive()
            if client_id is None:
                # viser registers the connection under its id before it reads a frame.
                client_id = next(
                    (cid for cid, conn in websock._live_connections.items() if conn is connection),
                    -1,
                )
            passed = on_frame(client_id, frame)
            if passed is not None:
                return passed

    connection.recv = recv  # type: ignore[method-assign,assignment]


def client_connection(server: viser.ViserServer, client_id: int) -> Any:
    """The open websocket of ``client_id``, or ``None`` (for closing a hostile connection)."""
    return server._websock_server._live_connections.get(client_id)


def close_connection(server: viser.ViserServer, client_id: int, reason: str) -> None:
    """Close one client's websocket (policy violation), from any thread."""
    connection = client_connection(server, client_id)
    loop = server._websock_server._background_event_loop
    if connection is None or loop is None:
        return
    asyncio.run_coroutine_threadsafe(connection.close(1008, reason[:120]), loop)


def shared_gui_handle(server: viser.ViserServer, uuid: str) -> ClientInput | None:
    """The GUI input handle ``uuid`` names in the GUI every tab shares, or ``None``."""
    handle = server.gui._gui_input_handle_from_uuid.get(uuid)
    if handle is None or handle._impl.removed:
        return None
    return handle  # type: ignore[return-value]


def gui_handle(server: viser.ViserServer, client_id: int, uuid: str) -> ClientInput | None:
    """The GUI input handle ``uuid`` names, in the shared GUI or that client's own, or ``None``."""
    handle = server.gui._gui_input_handle_from_uuid.get(uuid)
    if handle is None:
        client = server._connected_clients.get(client_id)
        if client is not None:
            handle = client.gui._gui_input_handle_from_uuid.get(uuid)
    if handle is None or handle._impl.removed:
        return None
    return handle  # type: ignore[return-value]


def registered(server: viser.ViserServer, client_id: int) -> viser.ClientHandle | None:
    """The client's handle once viser has registered it (after its first camera message)."""
    return server._connected_clients.get(client_id)


def after_gui_update(server: viser.ViserServer, callback: Callable[[int, str], None]) -> None:
    """Call ``callback(client_id, uuid)`` after viser has applied and broadcast a GUI value.

    viser runs a message type's handlers in the order they were registered, each to its
    end, and its own GUI handler was registered when the server was made.
    """
    server._websock_server.register_handler(
        _messages.GuiUpdateMessage,
        lambda client_id, message: callback(client_id, message.uuid),
    )


def on_disconnect(server: viser.ViserServer, callback: Callable[[int], None]) -> None:
    """Call ``callback(client_id)`` when any websocket closes, registered with viser or not."""
    server._websock_server.on_client_disconnect(lambda connection: callback(connection.client_id))


def broadcast(server: viser.ViserServer, message: Any) -> None:
    """Queue one viser message for every client, in the stream of viser's own broadcasts."""
    server._websock_server.queue_message(message)


def send_to_client(server: viser.ViserServer, client_id: int, message: Any) -> None:
    """Queue one viser message for one client only."""
    client = server._connected_clients.get(client_id)
    if client is not None:
        client._websock_connection.queue_message(message)


def drop_upload(server: viser.ViserServer, client_id: int, transfer_uuid: str) -> None:
    """Free what viser buffered for one upload (both the shared and the client's GUI)."""
    server.gui._current_file_upload_states.pop(transfer_uuid, None)
    client = server._connected_clients.get(client_id)
    if client is not None:
        client.gui._current_file_upload_states.pop(transfer_uuid, None)


def buffered_upload_bytes(server: viser.ViserServer) -> int:
    """Bytes viser holds for unfinished uploads, over every GUI (for tests and benchmarks)."""
    states = list(server.gui._current_file_upload_states.values())
    for client in list(server._connected_clients.values()):
        states.extend(client.gui._current_file_upload_states.values())
    return sum(len(part) for state in states for part in list(state["parts"].values()))


class _AcksToUploader:
    """viser's shared-GUI message interface, with upload acks sent to their uploader only."""

    def __init__(self, server: viser.ViserServer, interface: Any) -> None:
        self._server = server
        self._interface = interface

    def queue_message(self, message: Any) -> None:
        if not isinstance(message, FileTransferPartAck):
            self._interface.queue_message(message)
            return
        # viser queues the ack while it handles the part, before it forgets the transfer.
        state = self._server.gui._current_file_upload_states.get(message.transfer_uuid)
        if state is not None:
            send_to_client(self._server, state["client_id"], message)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._interface, name)


def route_upload_acks(server: viser.ViserServer) -> None:
    """Send the shared GUI's upload acknowledgements to the uploading tab, not to every tab."""
    gui = server.gui
    if not isinstance(gui._websock_interface, _AcksToUploader):
        # A stand-in, not a WebsockServer: it forwards every other call to the real one.
        gui._websock_interface = _AcksToUploader(server, gui._websock_interface)  # type: ignore[assignment]


def buffered_acks(server: viser.ViserServer) -> int:
    """Upload acknowledgements in the buffer replayed to new tabs (for tests and benchmarks)."""
    buffer = server._websock_server._broadcast_buffer
    with buffer.buffer_lock:
        return sum(isinstance(m, FileTransferPartAck) for m in buffer.message_from_id.values())
