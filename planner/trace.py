"""Trace files: a plan's whole event stream as JSON Lines, standing alone (docs/EVENTS.md "Traces").

Line 1 is the header: the format and protocol versions, the map itself
(occupancy and inflated cells as packed bits in base64, and the resolution),
start, goal, algorithm, options and the package version. Every further line is
one event, ``{"type": "NodeOpened", "cell": [3, 4], ...}``, in stream order,
``PlanFinished`` last. A name ending in ``.gz`` is written gzipped; reading
recognises gzip by its magic bytes, whatever the name.

``load_trace`` checks everything it reads: the header's fields, each event's
fields, the stream against the protocol on the header's map
(:class:`~planner.protocol.ProtocolChecker`), and the size of each line. Any
problem raises :class:`~planner.errors.TraceError` naming the line and the field.
Only JSON and gzip from the standard library are used: map file formats are
``maps``'s business.
"""

from __future__ import annotations

import base64
import binascii
import dataclasses
import gzip
import json
import math
import zlib
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np
import numpy.typing as npt

from planner.errors import PlannerError, PluginError, TraceError
from planner.events import (
    EVENTS_VERSION,
    Event,
    PlanFinished,
    SearchFinished,
    SearchStarted,
    SearchStatus,
)
from planner.grid import Cell, GridMap, as_cell
from planner.plan import result_from_events, search
from planner.protocol import EVENT_TYPES, ProtocolChecker
from planner.query import Query
from planner.replay import post_search_events
from planner.result import PlanResult

FORMAT = "iastar-trace"
"""The header's ``format`` field."""

TRACE_VERSION = 1
"""The header's ``version`` field: the layout of the file (header and line encoding)."""

MAX_LINE_BYTES = 16 * 2**20
"""The longest line ``load_trace`` reads (16 MiB, the header's map included): longer is refused."""

MAP_ENCODING = "packbits-base64"
"""How the header stores a boolean layer: ``numpy.packbits`` of the ``[y, x]`` array in
row-major order (row 0 = the bottom row, bit order big), then base64."""

_GZIP_MAGIC = b"\x1f\x8b"


@dataclass(frozen=True, eq=False)
class Trace:
    """A loaded trace file.

    Attributes
    ----------
    grid : GridMap
        The map the search ran on (from the header).
    start, goal : Cell
        S and G.
    algorithm : str
        The name the events were recorded under (it need not be registered here).
    options : dict
        The options it ran with (JSON values only).
    events : tuple of Event
        The whole stream, ``SearchStarted`` to ``PlanFinished``.
    package_version : str
        The version of iastar that wrote the file ("unknown" when it could not tell).
    time_s : float or None
        The planning time the writer measured, if it gave one.
    """

    grid: GridMap
    start: Cell
    goal: Cell
    algorithm: str
    options: dict[str, Any]
    events: tuple[Event, ...]
    package_version: str = "unknown"
    time_s: float | None = None
    events_version: int = EVENTS_VERSION
    header: Mapping[str, Any] = field(default_factory=dict)

    def result(self) -> PlanResult:
        """The :class:`PlanResult` the events describe (record, paths, measures), no search run.

        ``metrics.time_s`` is the writer's time when the header has one, else ``nan``;
        ``engine`` is ``"trace"``; ``log`` holds the search events and ``query`` the
        header's map, S, G, algorithm and options (unchecked: the algorithm need not be
        registered here), so ``planner.Replay.from_result`` steps through it.
        """
        query = Query(self.grid, self.start, self.goal, self.algorithm, dict(self.options))
        result = result_from_events(
            self.algorithm,
            self.grid,
            self.events,
            self.options,
            log=True,
            engine="trace",
            query=query,
        )
        time_s = math.nan if self.time_s is None else self.time_s
        metrics = dataclasses.replace(result.metrics, time_s=time_s)
        return dataclasses.replace(result, metrics=metrics)


# -- encoding events ------------------------------------------------------------------------------
def _cell_out(value: Cell) -> list[int]:
    return [int(value[0]), int(value[1])]


def _float_out(value: float) -> float | str:
    number = float(value)
    return number if math.isfinite(number) else str(number)  # "inf", "-inf", "nan"


Codec = tuple[Callable[[Any], Any], Callable[[Any], Any]]


def _float_in(value: Any) -> float:
    if isinstance(value, str) and value in ("inf", "-inf", "nan"):
        return float(value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f'a number (or "inf", "-inf", "nan"); got {value!r}')
    return float(value)


def _int_in(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"an integer; got {value!r}")
    return value


def _bool_in(value: Any) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"true or false; got {value!r}")
    return value


def _str_in(value: Any) -> str:
    if not isinstance(value, str):
        raise ValueError(f"a string; got {value!r}")
    return value


def _cell_in(value: Any) -> Cell:
    if not isinstance(value, list) or len(value) != 2:
        raise ValueError(f"a cell [x, y] of two integers; got {value!r}")
    return (_int_in(value[0]), _int_in(value[1]))


def _point_in(value: Any) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise ValueError(f"a point [x, y] in metres; got {value!r}")
    return (_float_in(value[0]), _float_in(value[1]))


def _status_in(value: Any) -> SearchStatus:
    try:
        return SearchStatus(value)
    except ValueError:
        names = ", ".join(repr(s.value) for s in SearchStatus)
        raise ValueError(f"one of {names}; got {value!r}") from None


def _optional(codec: Codec) -> Codec:
    out, into = codec
    return (
        lambda v: None if v is None else out(v),
        lambda v: None if v is None else into(v),
    )


def _sequence(codec: Codec) -> Codec:
    out, into = codec

    def decode(value: Any) -> tuple[Any, ...]:
        if not isinstance(value, list):
            raise ValueError(f"a list; got {type(value).__name__}")
        return tuple(into(item) for item in value)

    return (lambda v: [out(item) for item in v], decode)


_CELL: Codec = (_cell_out, _cell_in)
_POINT: Codec = (lambda v: [_float_out(v[0]), _float_out(v[1])], _point_in)
_FLOAT: Codec = (_float_out, _float_in)
FIELD_CODECS: dict[str, Codec] = {
    "Cell": _CELL,
    "Cell | None": _optional(_CELL),
    "Point": _POINT,
    "Point | None": _optional(_POINT),
    "float": _FLOAT,
    "float | None": _optional(_FLOAT),
    "int": (int, _int_in),
    "bool": (bool, _bool_in),
    "str": (str, _str_in),
    "SearchStatus": (lambda v: v.value, _status_in),
    "tuple[Cell, ...]": _sequence(_CELL),
    "tuple[Point, ...]": _sequence(_POINT),
}
"""How each field type of the event dataclasses (their annotations) is written and read."""

EVENTS_BY_NAME: dict[str, type] = {t.__name__: t for t in EVENT_TYPES}


def _codecs(event_type: type) -> list[tuple[str, Codec]]:
    pairs = []
    for item in dataclasses.fields(event_type):
        annotation = item.type if isinstance(item.type, str) else getattr(item.type, "__name__", "")
        codec = FIELD_CODECS.get(annotation)
        if codec is None:
            raise TypeError(
                f"{event_type.__name__}.{item.name} has type {annotation!r}, which trace files "
                "cannot hold yet; add it to planner.trace.FIELD_CODECS."
            )
        pairs.append((item.name, codec))
    return pairs


def encode_event(event: Event) -> dict[str, Any]:
    """The JSON object of one event (``type`` first, then its fields).

    Examples
    --------
    >>> from planner.events import NodeOpened
    >>> encode_event(NodeOpened((3, 4), 1.0, 2.5, 3.5, None))
    {'type': 'NodeOpened', 'cell': [3, 4], 'g': 1.0, 'h': 2.5, 'f': 3.5, 'parent': None}
    """
    obj: dict[str, Any] = {"type": type(event).__name__}
    for name, (out, _) in _codecs(type(event)):
        obj[name] = out(getattr(event, name))
    return obj


def decode_event(obj: Any, line: int) -> Event:
    """The event of one JSON object, or ``TraceError`` naming the line and the field."""
    if not isinstance(obj, dict):
        raise TraceError(f"line {line}: an event must be a JSON object; got {obj!r:.60}.")
    kind = obj.get("type")
    event_type = EVENTS_BY_NAME.get(kind) if isinstance(kind, str) else None
    if event_type is None:
        raise TraceError(
            f"line {line}: field 'type' is {kind!r:.60}, not an event type of protocol version "
            f"{EVENTS_VERSION} ({', '.join(EVENTS_BY_NAME)})."
        )
    codecs = _codecs(event_type)
    extra = sorted(set(obj) - {"type"} - {name for name, _ in codecs})
    if extra:
        raise TraceError(f"line {line}: {kind} has no field {extra[0]!r}.")
    values: dict[str, Any] = {}
    for name, (_, into) in codecs:
        if name not in obj:
            raise TraceError(f"line {line}: {kind} lacks the field {name!r}.")
        try:
            values[name] = into(obj[name])
        except ValueError as error:
            raise TraceError(f"line {line}: {kind} field {name!r} must be {error}.") from None
    event: Event = event_type(**values)
    return event


# -- the map --------------------------------------------------------------------------------------
def encode_layer(layer: npt.NDArray[np.bool_]) -> str:
    """A boolean ``[y, x]`` layer as :data:`MAP_ENCODING` text.

    Examples
    --------
    >>> encode_layer(np.array([[True, False, False], [False, False, True]]))
    'hA=='
    """
    return base64.b64encode(np.packbits(layer.reshape(-1)).tobytes()).decode("ascii")


def decode_layer(text: Any, shape: tuple[int, int], name: str) -> npt.NDArray[np.bool_]:
    """The inverse of :func:`encode_layer`, or ``TraceError`` naming the header field."""
    if not isinstance(text, str):
        raise TraceError(f"line 1: header field 'map.{name}' must be a base64 string.")
    try:
        packed = base64.b64decode(text.encode("ascii"), validate=True)
    except (binascii.Error, UnicodeEncodeError):
        raise TraceError(f"line 1: header field 'map.{name}' is not valid base64.") from None
    cells = shape[0] * shape[1]
    if len(packed) != (cells + 7) // 8:
        raise TraceError(
            f"line 1: header field 'map.{name}' holds {len(packed)} bytes, but a "
            f"{shape[1]}×{shape[0]} map needs {(cells + 7) // 8}."
        )
    bits = np.unpackbits(np.frombuffer(packed, dtype=np.uint8))[:cells]
    return bits.astype(np.bool_).reshape(shape)


def _package_version() -> str:
    import importlib.metadata  # only a trace writer needs it: kept out of ``import planner``

    try:
        return importlib.metadata.version("iastar")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def _jsonable_options(options: Mapping[str, Any]) -> dict[str, Any]:
    kept: dict[str, Any] = {}
    for name, value in options.items():
        finite = not isinstance(value, float) or math.isfinite(value)
        if (value is None or isinstance(value, (bool, int, float, str))) and finite:
            kept[name] = value
    return kept


def header_for(
    grid: GridMap,
    started: SearchStarted,
    options: Mapping[str, Any],
    *,
    time_s: float | None = None,
) -> dict[str, Any]:
    """The header object of a trace of ``started``'s search on ``grid``."""
    inflated = None if grid.inflated is None else encode_layer(grid.inflated)
    return {
        "format": FORMAT,
        "version": TRACE_VERSION,
        "events_version": EVENTS_VERSION,
        "package_version": _package_version(),
        "algorithm": started.algorithm,
        "start": _cell_out(started.start),
        "goal": _cell_out(started.goal),
        "options": _jsonable_options(options),
        "time_s": None if time_s is None or not math.isfinite(time_s) else float(time_s),
        "map": {
            "width": grid.width,
            "height": grid.height,
            "resolution": grid.resolution,
            "encoding": MAP_ENCODING,
            "occupancy": encode_layer(grid.occupancy),
            "inflated": inflated,
        },
    }


# -- writing --------------------------------------------------------------------------------------
def _events_of(
    source: PlanResult | Iterable[Event],
    grid: GridMap,
    start: object,
    goal: object,
) -> tuple[Iterable[Event], dict[str, Any], float | None]:
    if not isinstance(source, PlanResult):
        return source, {}, None
    options = dict(source.options)
    query = source.query
    if query is not None:
        start, goal = query.start, query.goal
    if start is None or goal is None:
        raise TraceError(
            "save_trace needs start= and goal= to trace a PlanResult that carries no query."
        )
    events: list[Event] | Iterable[Event] | None = None
    if source.log is not None:
        events = _stream_of_log(source, as_cell(start), as_cell(goal))
    if events is None:
        # No log, or one whose tail the result does not match: the generator, which the
        # kernel agrees with event for event.
        events = search(grid, start, goal, source.algorithm, **options)
    return events, options, source.metrics.time_s


def _stream_of_log(result: PlanResult, start: Cell, goal: Cell) -> list[Event] | None:
    """The whole stream of a result with a log: its search events between ``SearchStarted``
    and ``SearchFinished``, then its tail (the log's own, else rebuilt from the result);
    None if a rebuilt tail is not the result's (a search that ended its stream its own way)."""
    assert result.log is not None
    tail = post_search_events(result)
    final = tail[-1] if tail else None
    if not isinstance(final, PlanFinished) or not np.array_equal(
        np.asarray(final.path, dtype=np.float64).reshape(-1, 2), result.path
    ):
        return None
    head = SearchStarted(result.algorithm, start, goal, result.obstacle_rate, result.weight)
    finished = SearchFinished(
        result.status, result.raw_path, result.metrics.expanded, result.metrics.generated
    )
    return [head, *result.log.events(), finished, *tail]


def save_trace(
    events_or_result: PlanResult | Iterable[Event],
    path: str | Path,
    *,
    grid: GridMap,
    start: object = None,
    goal: object = None,
    options: Mapping[str, Any] | None = None,
    time_s: float | None = None,
) -> Path:
    """Write a plan's events to ``path`` as a trace file (gzipped when it ends in ``.gz``).

    Parameters
    ----------
    events_or_result : PlanResult or iterable of Event
        A whole stream (``planner.search(...)``, ``SearchStarted`` first), or a
        result: its ``log`` (``plan(..., log=True)``) between the ``SearchStarted``
        and ``SearchFinished`` the result implies, then its smoothing and
        ``PlanFinished``; without a log the generator is run again with its
        algorithm and options (the engines agree event for event).
    path : str or Path
        Where to write.
    grid : GridMap
        The map the search ran on (the header holds it).
    start, goal : Cell, optional
        Needed only for a ``PlanResult`` that carries no ``query``.
    options : mapping, optional
        The options the events were made with (a result brings its own).
    time_s : float, optional
        A planning time to keep in the header (a result brings its own).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    TraceError
        The stream does not start with ``SearchStarted`` or holds a non-event.

    Examples
    --------
    >>> import tempfile, planner
    >>> grid = planner.GridMap([[False] * 4] * 3)
    >>> where = Path(tempfile.mkdtemp()) / "t.jsonl"
    >>> _ = save_trace(planner.search(grid, (0, 0), (3, 2), "astar"), where, grid=grid)
    >>> load_trace(where).result().metrics.expanded
    4
    """
    path = Path(path)
    events, result_options, result_time = _events_of(events_or_result, grid, start, goal)
    given = dict(result_options if options is None else options)
    measured = result_time if time_s is None else time_s
    iterator = iter(events)
    first = next(iterator, None)
    if not isinstance(first, SearchStarted):
        raise TraceError(f"a trace starts with SearchStarted; the stream began with {first!r:.80}.")
    with _open_for_writing(path) as out:
        out.write(json.dumps(header_for(grid, first, given, time_s=measured), allow_nan=False))
        out.write("\n")
        out.write(json.dumps(encode_event(first), allow_nan=False))
        out.write("\n")
        for event in iterator:
            if not isinstance(event, EVENT_TYPES):
                raise TraceError(f"a trace holds only events; the stream yielded {event!r:.80}.")
            out.write(json.dumps(encode_event(event), allow_nan=False))
            out.write("\n")
    return path


def _open_for_writing(path: Path) -> IO[str]:
    if path.name.endswith(".gz"):
        return gzip.open(path, "wt", encoding="utf-8", compresslevel=6)
    return open(path, "w", encoding="utf-8")


# -- reading --------------------------------------------------------------------------------------
def _open_text(path: Path) -> IO[bytes]:
    raw = open(path, "rb")  # noqa: SIM115 - returned to the caller's with-block
    if raw.read(2) == _GZIP_MAGIC:
        raw.seek(0)
        return gzip.GzipFile(fileobj=raw, mode="rb")  # type: ignore[return-value]
    raw.seek(0)
    return raw


def _lines(stream: IO[bytes], limit: int) -> Iterator[tuple[int, bytes]]:
    number = 0
    while True:
        try:
            line = stream.readline(limit + 1)
        except (EOFError, zlib.error, gzip.BadGzipFile, OSError) as error:
            raise TraceError(
                f"line {number + 1}: the file is truncated or corrupt ({error}); write it again."
            ) from None
        if not line:
            return
        number += 1
        if len(line) > limit:
            raise TraceError(
                f"line {number} is longer than the {limit:,}-byte limit of trace lines "
                "(planner.trace.MAX_LINE_BYTES)."
            )
        if not line.endswith(b"\n"):
            raise TraceError(
                f"line {number}: the file is truncated (its last line has no end); write it again."
            )
        yield number, line


def _json(line: bytes, number: int) -> Any:
    try:
        return json.loads(line)
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise TraceError(f"line {number}: not valid JSON ({error}).") from None


def _read_header(obj: Any) -> tuple[GridMap, Cell, Cell, str, dict[str, Any], dict[str, Any]]:
    if not isinstance(obj, dict):
        raise TraceError("line 1: the header must be a JSON object.")
    if obj.get("format") != FORMAT:
        raise TraceError(
            f"line 1: header field 'format' is {obj.get('format')!r:.60}, not {FORMAT!r}: "
            "this is not an iastar trace file."
        )
    if obj.get("version") != TRACE_VERSION:
        raise TraceError(
            f"line 1: header field 'version' is {obj.get('version')!r:.30}; this iastar reads "
            f"trace version {TRACE_VERSION}. Write the trace again with this version."
        )
    events_version = obj.get("events_version")
    if (
        isinstance(events_version, bool)
        or not isinstance(events_version, int)
        or not 1 <= events_version <= EVENTS_VERSION
    ):
        raise TraceError(
            f"line 1: header field 'events_version' is {events_version!r:.30}; this iastar "
            f"speaks event protocol versions 1 to {EVENTS_VERSION}."
        )
    description = obj.get("map")
    if not isinstance(description, dict):
        raise TraceError("line 1: header field 'map' must be an object.")
    width, height = description.get("width"), description.get("height")
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise TraceError(f"line 1: header field 'map.{name}' must be an integer ≥ 1.")
    assert isinstance(width, int) and isinstance(height, int)
    if width * height > 8 * MAX_LINE_BYTES:
        raise TraceError(f"line 1: header field 'map' is {width}×{height} cells, over the limit.")
    if description.get("encoding") != MAP_ENCODING:
        raise TraceError(
            f"line 1: header field 'map.encoding' is {description.get('encoding')!r:.40}; "
            f"expected {MAP_ENCODING!r}."
        )
    shape = (height, width)
    occupancy = decode_layer(description.get("occupancy"), shape, "occupancy")
    inflated_text = description.get("inflated")
    inflated = None if inflated_text is None else decode_layer(inflated_text, shape, "inflated")
    try:
        grid = GridMap(occupancy, description.get("resolution", 1.0), inflated=inflated)
    except PlannerError as error:
        raise TraceError(f"line 1: header field 'map': {error}") from None
    cells: list[Cell] = []
    for role in ("start", "goal"):
        try:
            cell = _cell_in(obj.get(role))
        except ValueError as error:
            raise TraceError(f"line 1: header field {role!r} must be {error}.") from None
        if not grid.is_free(cell):
            raise TraceError(f"line 1: header field {role!r} {cell} is not a free cell of the map.")
        cells.append(cell)
    algorithm = obj.get("algorithm")
    if not isinstance(algorithm, str) or not algorithm:
        raise TraceError("line 1: header field 'algorithm' must be a non-empty string.")
    options = obj.get("options", {})
    if not isinstance(options, dict):
        raise TraceError("line 1: header field 'options' must be an object.")
    return grid, cells[0], cells[1], algorithm, options, obj


def load_trace(path: str | Path, *, max_line_bytes: int = MAX_LINE_BYTES) -> Trace:
    """Read and check a trace file (plain or gzipped JSON Lines).

    Raises
    ------
    TraceError
        Naming the line and field: a truncated or corrupt file, another format
        or version, bad JSON, a missing, unknown or ill-typed field, a line over
        ``max_line_bytes``, or events that contradict the header's map, start
        and goal or break the protocol (docs/EVENTS.md).
    OSError
        The file cannot be opened.
    """
    path = Path(path)
    with _open_text(path) as stream:
        lines = _lines(stream, max_line_bytes)
        first = next(lines, None)
        if first is None:
            raise TraceError(f"{path}: line 1: the file is empty; a trace starts with its header.")
        try:
            grid, start, goal, algorithm, options, header = _read_header(_json(first[1], 1))
        except TraceError as error:
            raise TraceError(f"{path}: {error}") from None

        def where(position: int, kind: str) -> str:
            return f"line {position + 2} ({kind})"

        checker = ProtocolChecker(grid, start, goal, where=where)
        events: list[Event] = []
        try:
            for number, line in lines:
                event = decode_event(_json(line, number), number)
                checker.check(event)
                if isinstance(event, SearchStarted) and event.algorithm != algorithm:
                    raise TraceError(
                        f"line {number}: SearchStarted field 'algorithm' is {event.algorithm!r}, "
                        f"but the header says {algorithm!r}."
                    )
                events.append(event)
            if not checker.done:
                raise TraceError(
                    f"the file is truncated: it ends after line {len(events) + 1} without "
                    "PlanFinished."
                )
        except PluginError as error:
            raise TraceError(f"{path}: {error}") from None
        except TraceError as error:
            raise TraceError(f"{path}: {error}") from None
    time_s = header.get("time_s")
    return Trace(
        grid=grid,
        start=start,
        goal=goal,
        algorithm=algorithm,
        options=dict(options),
        events=tuple(events),
        package_version=str(header.get("package_version", "unknown")),
        time_s=float(time_s) if isinstance(time_s, (int, float)) and time_s is not True else None,
        events_version=int(header["events_version"]),
        header=header,
    )


__all__ = [
    "FORMAT",
    "MAP_ENCODING",
    "MAX_LINE_BYTES",
    "TRACE_VERSION",
    "Trace",
    "decode_event",
    "encode_event",
    "load_trace",
    "save_trace",
]
