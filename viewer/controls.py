"""Panel controls built from declarations: a planner's ``ParamInfo`` becomes a viser control.

:class:`ParamControls` builds one control per declared option, generically
(choices → dropdown, bool → checkbox, numbers → slider, or a number field when
the range is open or too fine), so any registered algorithm's options appear
by declaration alone. :class:`Sync` copies values from the session back into
controls without overwriting a tab's newer input.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any, TypeAlias

import viser

from planner.grid import GridMap
from planner.params import ParamInfo

ParamHandle: TypeAlias = (
    viser.GuiCheckboxHandle
    | viser.GuiDropdownHandle[str]
    | viser.GuiSliderHandle[float]
    | viser.GuiSliderHandle[int]
    | viser.GuiNumberHandle[float]
    | viser.GuiNumberHandle[int]
)
"""A control made for one option."""

InputHandle: TypeAlias = ParamHandle | viser.GuiTextHandle
"""Any control whose value the panel keeps in step with the session."""

PARAM_LABELS: dict[str, str] = {
    "heuristic": "Heuristic",
    "corner_cutting": "Corner cutting",
    "use_weight": "Weight w = 1 − ln P",
    "child_rules": "Child rules",
    "smoothing": "Smoothing",
    "per_node_p": "Per-node P",
    "route": "Route",
    "clearance": "Clearance",
    "k": "k",
    "D": "D",
    "weight": "Weight w",
    "seed": "Seed",
    "iterations": "Iterations",
    "ants": "Ants",
    "alpha": "α (pheromone)",
    "beta": "β (heuristic)",
    "rho": "ρ (evaporation)",
    "q": "Q (deposit)",
    "max_steps": "Max steps per ant",
}
"""Option name → control label (the option's own name when it is not listed)."""

MAX_SLIDER_STOPS = 5000
"""A numeric option with more stops than this gets a number field, not a slider."""


class Sync:
    """Assigns session values to controls, once per change, never over a tab's newer input."""

    def __init__(self) -> None:
        self._shown: dict[str, Any] = {}
        self._key_by_handle: dict[int, str] = {}
        self._forced: set[str] = set()
        self.changed_at = 0.0
        """When the session last changed (``time.time()``); newer inputs are on their way."""

    def show(self, key: str, handle: InputHandle, value: Any) -> None:
        """Show ``value`` in ``handle`` unless it already shows it or a tab just changed it."""
        self._key_by_handle[id(handle)] = key
        if key in self._forced:
            self._forced.discard(key)
        elif key in self._shown and self._shown[key] == value:
            return
        elif handle.update_timestamp > self.changed_at:
            return  # a tab's newer value is on its way to the session
        assign(handle, value)
        self._shown[key] = value

    def forget(self, handle: object) -> None:
        """Re-assign this one control at the next sync (its refused value must not stay)."""
        key = self._key_by_handle.get(id(handle))
        if key is not None:
            self._forced.add(key)

    def drop(self, prefix: str) -> None:
        """Forget what the controls whose key starts with ``prefix`` showed (they were rebuilt)."""
        for key in [key for key in self._shown if key.startswith(prefix)]:
            del self._shown[key]


class ParamControls:
    """The controls of one algorithm's declared options, inside one folder.

    Parameters
    ----------
    gui : viser.GuiApi
        Where to build.
    folder : viser.GuiFolderHandle
        The folder the controls go in.
    key : str
        A prefix for :class:`Sync` keys (``"param"``, ``"compare"``).
    on_change : callable
        ``on_change(event, name)`` runs when a tab changes option ``name``.
    """

    def __init__(
        self,
        gui: viser.GuiApi,
        folder: viser.GuiFolderHandle,
        key: str,
        on_change: Callable[[viser.GuiEvent[Any], str], None],
    ) -> None:
        self._gui = gui
        self._folder = folder
        self._key = key
        self._on_change = on_change
        self.handles: dict[str, ParamHandle] = {}
        self._built_for: tuple[str | None, float | None] = (None, None)

    def rebuild_if_needed(
        self,
        algorithm: str | None,
        params: tuple[ParamInfo, ...],
        options: Mapping[str, Any],
        grid: GridMap,
        sync: Sync,
    ) -> None:
        """Rebuild the controls when the algorithm or the cell size changed."""
        wanted = (algorithm, float(grid.resolution))
        if wanted == self._built_for:
            return
        for handle in self.handles.values():
            handle.remove()
        self.handles = {}
        sync.drop(f"{self._key}:")
        with self._folder:
            for info in params:
                if info.default is None and info.name != "D":
                    continue  # derived or "no limit" options (max_expansions): batch knobs
                handle = make_control(self._gui, info, options.get(info.name), grid)
                self.handles[info.name] = handle
                handle.on_update(self._callback(info.name))
        self._built_for = wanted

    def show(self, options: Mapping[str, Any], grid: GridMap, sync: Sync) -> None:
        """Show ``options`` in the controls."""
        for name, handle in self.handles.items():
            value = options.get(name)
            if value is None and name == "D":
                value = 0.8 * grid.resolution  # D = None means 0.8·res (Eq. 13's default)
            if value is not None:
                sync.show(f"{self._key}:{name}", handle, value)

    def _callback(self, name: str) -> Callable[[viser.GuiEvent[Any]], None]:
        return lambda event: self._on_change(event, name)


def make_control(gui: viser.GuiApi, info: ParamInfo, value: Any, grid: GridMap) -> ParamHandle:
    """One control for ``info``: dropdown, checkbox, slider or number field."""
    label = PARAM_LABELS.get(info.name, info.name)
    hint = info.doc or None
    if info.kind == "bool":
        return gui.add_checkbox(label, bool(value), hint=hint)
    if info.kind == "choice":
        choices = tuple(info.choices)
        initial = value if isinstance(value, str) and value in choices else choices[0]
        return gui.add_dropdown(label, choices, initial_value=initial, hint=hint)
    low, high, step = slider_range(info, grid)
    if value is None:
        value = 0.8 * grid.resolution if info.name == "D" else low if low is not None else 0
    if info.name == "D":
        radius = float(grid.robot_radius)
        label = f"D (m, > r = {radius:.3f})"
        hint = f"Safety distance; must exceed the robot radius r = res/√2 = {radius:.3f} m"
    elif info.unit:
        label = f"{label} ({info.unit})"
    if low is None or high is None or (high - low) / step > MAX_SLIDER_STOPS:
        return gui.add_number(
            label,
            _typed(info, value),
            min=None if low is None else _typed(info, low),
            max=None if high is None else _typed(info, high),
            step=_typed(info, step),
            hint=hint,
        )
    marks: tuple[tuple[float, str], ...] | None = (
        ((low, f"{low:g}"), (high, f"{high:g}")) if info.name == "D" else None
    )
    return gui.add_slider(
        label,
        _typed(info, low),
        _typed(info, high),
        _typed(info, step),
        _typed(info, min(max(value, low), high)),
        marks=marks,
        hint=hint,
    )


def slider_range(info: ParamInfo, grid: GridMap) -> tuple[Any, Any, Any]:
    """``(low, high, step)`` of a numeric option's control (``None`` where unbounded)."""
    step = info.step if info.step is not None else (1 if info.kind == "int" else 0.01)
    low = info.minimum
    high = info.maximum
    if info.name == "D":
        # D is in metres: on fine maps (ROS, 0.05 m cells) the step shrinks with the cell, so
        # the default 0.8·res and the bound r = res/√2 both fall on slider stops.
        step = step * min(1.0, float(grid.resolution))
        radius = float(grid.robot_radius)
        low = round(math.floor(radius / step + 1.0 + 1e-9) * step, 10)  # first stop above r
        high = high if high is not None else round(max(4.0 * grid.resolution, low + step), 10)
    elif low is not None and info.exclusive_min:
        low = round(low + step, 10)
    if info.name == "k" and high is None:
        high = 10.0
    return low, high, step


def assign(handle: InputHandle, value: Any) -> None:
    """Set a control's value, converted to its type and clamped to its range."""
    current = handle.value
    target: Any = handle  # each handle type declares its own value type; the cases below match it
    if isinstance(current, bool):
        target.value = bool(value)
    elif isinstance(current, (int, float)) and not isinstance(value, str):
        low = getattr(handle, "min", None)
        high = getattr(handle, "max", None)
        number = float(value)
        if low is not None and high is not None:
            number = min(max(number, float(low)), float(high))
        target.value = type(current)(number)
    else:
        target.value = value


def _typed(info: ParamInfo, value: Any) -> Any:
    return round(value) if info.kind == "int" else float(value)
