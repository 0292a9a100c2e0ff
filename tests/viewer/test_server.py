"""The viewer's server driven the way a browser drives it, without a browser (issue 4).

Each test starts a real ``ViserServer`` on a free port around a real
``Session`` and feeds it the messages a tab sends (GUI updates, clicks,
rectangle selections, drags, uploads) through ``viewer_clients``
(tests/viewer/viewer_clients.py); then it checks what the scene holds against
what the planner computes on its own.
"""

from __future__ import annotations

import itertools
import math
import threading
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
import viser
from viewer_clients import SyntheticClient, scene_node_names, wait_until

import planner
from planner.grid import GridMap
from viewer import layers
from viewer.app import ViewerApp
from viewer.scene import line_color
from viewer.session import Session

# 20 × 12 map: a wall with a gap, so paths turn and smoothing has work to do.
WIDTH, HEIGHT = 20, 12
START, GOAL = (1, 1), (18, 10)


def _wall_grid() -> GridMap:
    occupancy = np.zeros((HEIGHT, WIDTH), dtype=bool)
    occupancy[0:9, 9] = True  # wall at x = 9 from the bottom, open above y = 8
    occupancy[5, 3:7] = True
    return GridMap(occupancy)


@pytest.fixture
def app() -> Iterator[ViewerApp]:
    session = Session(grid=_wall_grid(), start=START, goal=GOAL)
    viewer_app = ViewerApp(port=0, session=session)
    try:
        yield viewer_app
    finally:
        viewer_app.stop()


@pytest.fixture
def client(app: ViewerApp) -> SyntheticClient:
    return SyntheticClient.connect(
        app.server, position=(WIDTH / 2, HEIGHT / 2, 30.0), look_at=(WIDTH / 2, HEIGHT / 2, 0.0)
    )


def _cloud_colors(app: ViewerApp) -> np.ndarray:
    return app.scene.cell_colors().reshape(HEIGHT, WIDTH, 3)


def _count_color(colors: np.ndarray, name: str) -> int:
    return int(np.all(colors == np.array(layers.COLORS[name], dtype=np.uint8), axis=-1).sum())


def _segments_polyline(handle: object) -> np.ndarray:
    """The vertices of a polyline drawn as consecutive segments (N, 2, 3) → (N+1, 2)."""
    points = np.asarray(handle.points, dtype=np.float64)  # type: ignore[attr-defined]
    return np.concatenate([points[:, 0, :2], points[-1:, 1, :2]])


# -- what is drawn ------------------------------------------------------------------------------


def test_scene_holds_map_and_plan_that_planner_computes(app: ViewerApp) -> None:
    grid = _wall_grid()
    expected = planner.plan(grid, START, GOAL, "ia-star")
    names = scene_node_names(app.server)
    assert "/map/cells/t0_0" in names and "/map/obstacles/t0_0" in names
    for name in (
        "/map/grid",
        "/map/axes",
        "/paths/raw",
        "/paths/smoothed",
        "/markers/start",
        "/markers/goal",
        "/markers/start/label",
    ):
        assert name in names, f"{name} missing from {sorted(names)}"
    # One point per cell (no node per cell), obstacles exactly at the occupied cells' centres.
    assert app.scene.cell_count() == WIDTH * HEIGHT
    boxes = app.scene.obstacle_centers()
    drawn = {(int(x), int(y)) for x, y in np.floor(boxes[:, :2]).astype(int)}
    ys, xs = np.nonzero(grid.occupancy)
    assert drawn == set(zip(xs.tolist(), ys.tolist(), strict=True))
    # The smoothed path's vertices are the planner's own path.
    smoothed = _segments_polyline(app.scene.handle("/paths/smoothed"))
    np.testing.assert_allclose(smoothed, expected.path, atol=1e-5)
    # Every raw-path dash lies on the planner's raw grid path (within a cell of a raw cell).
    dashes = np.asarray(app.scene.handle("/paths/raw").points, dtype=np.float64)[:, :, :2]
    centres = (np.asarray(expected.raw_path, dtype=np.float64) + 0.5).reshape(-1, 2)
    nearest = np.min(
        np.linalg.norm(dashes.reshape(-1, 1, 2) - centres.reshape(1, -1, 2), axis=-1), axis=1
    )
    assert nearest.max() <= math.sqrt(2) / 2 + 1e-6
    start = np.asarray(app.scene.handle("/markers/start").position)
    np.testing.assert_allclose(start[:2], (1.5, 1.5))
    # The measures table shows the planner's counts.
    assert f"| {expected.metrics.expanded} |" in app.gui.measures_text.content


def test_step_and_reset_colour_the_search_as_the_record_says(
    app: ViewerApp, client: SyntheticClient
) -> None:
    record = planner.plan(_wall_grid(), START, GOAL, "ia-star").record
    builds = app.scene.map_builds
    client.press(app.gui.reset)
    assert app.session.cursor == 0
    for _ in range(3):
        client.press(app.gui.step)
    client.press(app.gui.step10)
    assert app.session.cursor == 13
    assert app.wait_rendered()
    open_cells, closed_cells = record.sets_after(13)
    colors = _cloud_colors(app)
    current = app.session.frame().current
    assert current is not None
    # The current node is drawn in its own colour; the other closed cells in "closed".
    assert _count_color(colors, "closed") == len(closed_cells) - 1
    assert _count_color(colors, "open") == len(open_cells)
    assert "step 13 of" in app.gui.progress.content
    assert app.gui.timeline.value == 13
    # Stepping never rebuilds obstacle geometry.
    assert app.scene.map_builds == builds
    client.set_value(app.gui.timeline, 5)
    assert app.session.cursor == 5
    client.press(app.gui.run_to_end)
    assert app.session.cursor == app.session.timeline_length


def test_inspect_click_maps_the_ray_to_the_cell_and_draws_the_chain(
    app: ViewerApp, client: SyntheticClient
) -> None:
    record = planner.plan(_wall_grid(), START, GOAL, "ia-star").record
    target = next(
        (x, y)
        for y in range(HEIGHT)
        for x in range(WIDTH)
        if (entry := record.at((x, y))) is not None
        and (entry.expansion_index or 0) > 5
        and record.parent_chain((x, y))
    )
    # An oblique ray from a camera up and to the left, through the cell's centre on the floor.
    centre = np.array([target[0] + 0.5, target[1] + 0.5, 0.0])
    origin = centre + np.array([-7.0, -3.0, 15.0])
    client.click(tuple(origin), tuple(centre - origin))
    info = app.session.inspected
    assert info is not None and info.cell == target
    assert info.state == "closed"
    entry = record.at(target)
    assert entry is not None and info.expansion_index == entry.expansion_index
    assert app.wait_rendered()
    chain = app.scene.handle("/search/chain")
    assert len(chain.points) == len(record.parent_chain(target)) - 1
    assert f"#{info.expansion_index}" in app.gui.inspect_text.content


def test_click_on_a_block_top_picks_that_block(app: ViewerApp, client: SyntheticClient) -> None:
    # A steep ray that passes over obstacle (9, 3)'s top before reaching the floor at (10, 3).
    top = layers.OBSTACLE_HEIGHT
    hit = np.array([9.9, 3.5, top])
    direction = np.array([1.0, 0.0, -2.0])
    client.click(tuple(hit - 5 * direction), tuple(direction))
    info = app.session.inspected
    assert info is not None and info.cell == (9, 3) and info.state == "obstacle"


# -- editing --------------------------------------------------------------------------------------


def test_paint_click_replans_redraws_and_undoes(app: ViewerApp, client: SyntheticClient) -> None:
    builds = app.scene.map_builds
    client.choose(app.gui.edit_mode, "Add obstacles")
    assert app.session.edit_mode == "add"
    client.click_point(9.5, 10.5)  # closes the gap in the wall above y = 8
    client.click_point(9.5, 11.5)
    grid = app.session.grid
    assert grid.occupancy[10, 9] and grid.occupancy[11, 9]
    expected = planner.plan(grid, START, GOAL, "ia-star")
    assert app.session.result.raw_path == expected.raw_path
    assert app.wait_rendered()
    assert builds < app.scene.map_builds <= builds + 2  # edits may share one redraw
    assert len(app.scene.obstacle_centers()) == int(grid.occupancy.sum())
    client.press(app.gui.undo)
    client.press(app.gui.undo)
    assert not app.session.grid.occupancy[10, 9]
    assert app.wait_rendered()
    count = int(_wall_grid().occupancy.sum())
    assert len(app.scene.obstacle_centers()) == count
    client.press(app.gui.redo)
    assert app.session.grid.occupancy[10, 9]


def test_shift_drag_rectangle_paints_the_cells_under_it(
    app: ViewerApp, client: SyntheticClient
) -> None:
    client.choose(app.gui.edit_mode, "Add obstacles")
    # The browser reports its camera after the server framed the map: straight down from 30 m.
    client.send_camera((WIDTH / 2, HEIGHT / 2, 30.0), (WIDTH / 2, HEIGHT / 2, 0.0))
    camera = client.handle.camera
    np.testing.assert_allclose(camera.position, (WIDTH / 2, HEIGHT / 2, 30.0))
    height = float(camera.position[2])
    half_h = height * math.tan(camera.fov / 2)
    half_w = half_h * camera.aspect
    u0, v0, u1, v1 = 0.62, 0.45, 0.80, 0.70  # lower right, clear of S and G
    # Independent oracle: a camera straight down maps screen (u, v) to world linearly.
    x0, x1 = WIDTH / 2 + (2 * u0 - 1) * half_w, WIDTH / 2 + (2 * u1 - 1) * half_w
    y1, y0 = HEIGHT / 2 - (2 * v0 - 1) * half_h, HEIGHT / 2 - (2 * v1 - 1) * half_h
    expected = {
        (x, y)
        for y in range(HEIGHT)
        for x in range(WIDTH)
        if x0 < x + 0.5 < x1 and y0 < y + 0.5 < y1
    }
    assert expected, "the rectangle should cover some cells"
    before = app.session.grid.occupancy.copy()
    client.rect_select((u0, v0), (u1, v1), modifier="shift")
    after = app.session.grid.occupancy
    ys, xs = np.nonzero(after & ~before)
    assert set(zip(xs.tolist(), ys.tolist(), strict=True)) == expected - {
        (x, y) for y, x in zip(*np.nonzero(before), strict=True)
    }
    assert client.notifications() == []
    client.press(app.gui.undo)  # one rectangle, one undo step
    assert np.array_equal(app.session.grid.occupancy, before)


def test_shift_drag_in_inspect_mode_is_refused_with_a_notification(
    app: ViewerApp, client: SyntheticClient
) -> None:
    before = app.session.grid.occupancy.copy()
    client.rect_select((0.1, 0.1), (0.9, 0.9))
    assert np.array_equal(app.session.grid.occupancy, before)
    assert [n.title for n in client.notifications()] == ["Action refused"]
    assert "Add obstacles" in client.notifications()[0].body


def test_dragging_start_snaps_to_cell_centres_and_moves_s(
    app: ViewerApp, client: SyntheticClient
) -> None:
    client.drag("/markers/start", [(1.5, 1.5, 0.1), (2.2, 2.9, 0.1), (4.3, 7.8, 0.1)])
    assert app.session.start == (4, 7)
    assert app.wait_rendered()
    position = np.asarray(app.scene.handle("/markers/start").position)
    np.testing.assert_allclose(position[:2], (4.5, 7.5), atol=1e-6)
    assert planner.plan(app.session.grid, (4, 7), GOAL, "ia-star").raw_path == (
        app.session.result.raw_path
    )


def test_dragging_goal_onto_an_obstacle_is_refused_and_snaps_back(
    app: ViewerApp, client: SyntheticClient
) -> None:
    client.drag("/markers/goal", [(18.5, 10.5, 0.1), (9.5, 4.5, 0.1)])  # (9, 4) is wall
    assert app.session.goal == GOAL
    notes = client.notifications()
    assert [n.title for n in notes] == ["Edit refused"]
    assert "(9, 4)" in notes[0].body
    assert app.wait_rendered()
    position = np.asarray(app.scene.handle("/markers/goal").position)
    np.testing.assert_allclose(position[:2], (18.5, 10.5), atol=1e-6)


# -- bad input through the GUI -------------------------------------------------------------------


def test_start_on_obstacle_is_refused_with_a_notification(
    app: ViewerApp, client: SyntheticClient
) -> None:
    revision = app.session.revision
    client.choose(app.gui.edit_mode, "Set start")
    client.click_point(9.5, 2.5)
    assert app.session.start == START
    notes = client.notifications()
    assert len(notes) == 1 and notes[0].title == "Edit refused"
    assert "(9, 2)" in notes[0].body
    assert app.session.revision == revision + 1  # only the mode change


def test_d_below_r_is_refused_and_the_slider_snaps_back(
    app: ViewerApp, client: SyntheticClient
) -> None:
    slider = app.gui.params["D"]
    assert slider.min > app.session.grid.robot_radius  # the bound is shown on the slider
    assert "0.707" in slider.label
    options = dict(app.session.options)
    client.set_value(slider, 0.5)
    assert app.session.options == options
    notes = client.notifications()
    assert notes and notes[-1].title == "Option refused"
    assert "0.707" in notes[-1].body
    assert app.wait_rendered()
    assert slider.value == pytest.approx(0.8)
    client.set_value(slider, 1.2)  # a good value is taken and replans
    assert app.session.options["D"] == pytest.approx(1.2)
    expected = planner.plan(app.session.grid, START, GOAL, "ia-star", D=1.2)
    np.testing.assert_allclose(app.session.result.path, expected.path)


def test_upload_that_is_not_a_map_is_refused_and_the_map_kept(
    app: ViewerApp, client: SyntheticClient
) -> None:
    before = app.session.grid
    client.upload(app.gui.upload, "notes.txt", b"this is not\x00 a map \xff\xfe")
    assert app.session.grid == before
    notes = client.notifications()
    assert [n.title for n in notes] == ["Map not loaded"]
    assert "notes.txt" in notes[0].body


def test_upload_of_a_map_too_large_is_refused(app: ViewerApp, client: SyntheticClient) -> None:
    before = app.session.grid
    # A Moving AI header announcing 5000 × 5000 cells: refused before any array is built.
    header = b"type octile\nheight 5000\nwidth 5000\nmap\n" + b"." * 5000 + b"\n"
    client.upload(app.gui.upload, "huge.map", header)
    assert app.session.grid == before
    notes = client.notifications()
    assert [n.title for n in notes] == ["Map not loaded"]
    assert "5000" in notes[0].body


def test_upload_of_a_good_map_replaces_it_and_download_round_trips(
    app: ViewerApp, client: SyntheticClient
) -> None:
    import maps

    text = b"type octile\nheight 4\nwidth 6\nmap\n......\n.@@@..\n......\n......\n"
    client.upload(app.gui.upload, "small.map", text)
    grid = app.session.grid
    assert grid.shape == (4, 6)
    assert grid.occupancy[2, 1:4].all() and int(grid.occupancy.sum()) == 3
    assert app.wait_rendered()
    assert app.scene.cell_count() == 24
    client.set_value(app.gui.export_format, "map")
    client.press(app.gui.download)
    downloads = client.downloads()
    assert len(downloads) == 1 and downloads[0].filename.endswith(".map")
    assert downloads[0].content.replace(b"\r\n", b"\n").rstrip() == text.rstrip()
    # The uploaded map is the Map list's own last entry, which is no library name.
    name = str(app.session.loaded.name)
    assert name not in maps.library_names()
    assert tuple(app.gui.map_choice.options) == (*maps.library_names(), name)
    assert app.gui.map_choice.value == name


def test_a_burst_of_clicks_from_several_tabs_is_serialised(app: ViewerApp) -> None:
    clients = [SyntheticClient.connect(app.server) for _ in range(3)]
    clients[0].choose(app.gui.edit_mode, "Add obstacles")
    # Each tab paints its own column of free cells, all at once.
    columns = {0: 12, 1: 14, 2: 16}
    errors: list[BaseException] = []

    def paint(index: int) -> None:
        try:
            for y in range(2, 9):
                clients[index].click_point(columns[index] + 0.5, y + 0.5)
        except BaseException as error:  # pragma: no cover - reported below
            errors.append(error)

    threads = [threading.Thread(target=paint, args=(i,)) for i in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(30)
    assert not errors
    grid = app.session.grid
    for x in columns.values():
        assert grid.occupancy[2:9, x].all()
    assert int(grid.occupancy.sum()) == int(_wall_grid().occupancy.sum()) + 21
    # The plan is the planner's for the final grid, and the scene shows that grid.
    assert app.session.result.raw_path == planner.plan(grid, START, GOAL, "ia-star").raw_path
    assert app.wait_rendered()
    assert len(app.scene.obstacle_centers()) == int(grid.occupancy.sum())
    # A burst of refused clicks (obstacles on S) from every tab: each tab is told, nothing changes.
    revision, before = app.session.revision, app.session.grid

    def refused(index: int) -> None:
        for _ in range(3):
            clients[index].click_point(START[0] + 0.5, START[1] + 0.5)

    threads = [threading.Thread(target=refused, args=(i,)) for i in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(30)
    assert app.session.grid is before and app.session.revision == revision
    for tab in clients:
        notes = tab.notifications()
        assert [n.title for n in notes] == ["Edit refused"] * 3
        assert all("start S" in n.body for n in notes)
    # Twenty-one single clicks are twenty-one undo steps.
    for _ in range(21):
        app.session.undo()
    assert app.session.grid == _wall_grid()


def test_tabs_share_one_session_and_see_each_others_settings(app: ViewerApp) -> None:
    first, second = SyntheticClient.connect(app.server), SyntheticClient.connect(app.server)
    first.set_value(app.gui.algorithm, "astar")
    assert app.session.algorithm == "astar"
    assert app.wait_rendered()
    labels = {handle.label for handle in app.gui.params.values()}
    assert "Corner cutting" in labels and "Weight w" in labels
    second.set_value(app.gui.params["corner_cutting"], False)
    assert app.session.options["corner_cutting"] is False
    expected = planner.plan(_wall_grid(), START, GOAL, "astar", corner_cutting=False)
    assert app.session.result.raw_path == expected.raw_path
    first.disconnect()
    assert first.client_id not in app.server.get_clients()
    second.press(app.gui.reset)
    assert app.session.cursor == 0


def test_aco_shows_its_parameters(app: ViewerApp, client: SyntheticClient) -> None:
    client.set_value(app.gui.algorithm, "aco")
    assert app.session.algorithm == "aco"
    assert app.wait_rendered()
    names = set(app.gui.params)
    assert {"seed", "iterations", "ants", "alpha", "beta", "rho"} <= names
    assert "heuristic" not in names


def test_compare_overlays_astar_and_fills_the_table(
    app: ViewerApp, client: SyntheticClient
) -> None:
    client.set_value(app.gui.compare, "astar")
    assert app.session.compare_algorithm == "astar"
    assert app.wait_rendered()
    baseline = planner.plan(_wall_grid(), START, GOAL, "astar")
    compare = app.scene.handle("/search/compare")
    assert compare is not None and len(compare.points) == baseline.metrics.expanded
    assert "/paths/compare" in scene_node_names(app.server)
    table = app.gui.measures_text.content
    assert "| astar | ia-star | change |" in table
    assert f"| {baseline.metrics.expanded} |" in table
    client.set_value(app.gui.compare, "none")
    assert app.wait_rendered()
    assert "/search/compare" not in scene_node_names(app.server)


def test_playback_streams_at_most_twenty_frames_a_second(
    app: ViewerApp, client: SyntheticClient
) -> None:
    client.press(app.gui.reset)
    client.set_value(app.gui.speed, 100)  # expansions/s
    assert app.session.speed == 100
    renders = app.renders
    started = threading.Event()
    client.press(app.gui.play)
    assert app.session.playing
    started.set()
    assert wait_until(lambda: not app.session.playing, timeout=20)
    elapsed_renders = app.renders - renders
    steps = app.session.timeline_length
    assert app.session.cursor == steps
    # ~steps/100 seconds of playback at ≤ 20 frames per second (plus a frame or two of slack).
    assert elapsed_renders <= 20 * (steps / 100) + 5
    assert elapsed_renders >= 3


def test_random_map_and_clear_obstacles(app: ViewerApp, client: SyntheticClient) -> None:
    client.set_value(app.gui.random_width, 30)
    client.set_value(app.gui.random_height, 25)
    client.set_value(app.gui.random_density, 0.2)
    client.press(app.gui.random)
    assert app.session.grid.shape == (25, 30)
    assert app.wait_rendered()
    assert app.scene.cell_count() == 750
    client.press(app.gui.clear)
    assert not app.session.grid.occupancy.any()
    assert app.wait_rendered()
    assert len(app.scene.obstacle_centers()) == 0


def test_export_buttons_send_files(app: ViewerApp, client: SyntheticClient) -> None:
    import json

    client.press(app.gui.exports["path.json"])
    client.press(app.gui.exports["measures.json"])
    files = {d.filename.rsplit("-", 1)[-1]: d.content for d in client.downloads()}
    path = json.loads(files["path.json"])
    assert isinstance(path, dict)
    measures = json.loads(files["measures.json"])
    assert measures["run"]["expanded"] == app.session.result.metrics.expanded


def test_serve_binds_localhost_and_prints_nothing_when_not_blocking() -> None:
    import viewer

    session_app = viewer.serve(port=0, block=False)
    try:
        assert session_app.url.startswith("http://127.0.0.1:")
        assert session_app.session.loaded.name == "paper-exp1"
        assert session_app.session.result.success
        assert "/paths/smoothed" in scene_node_names(session_app.server)
    finally:
        session_app.stop()


def test_a_1000_by_1000_map_opens_and_can_be_edited(
    app: ViewerApp, client: SyntheticClient
) -> None:
    client.set_value(app.gui.random_width, 1000)
    client.set_value(app.gui.random_height, 1000)
    client.set_value(app.gui.random_density, 0.2)
    client.press(app.gui.random)
    grid = app.session.grid
    assert grid.shape == (1000, 1000)
    assert app.wait_rendered(60)
    # One point per cell, and obstacles too many for boxes are flat tops in one point cloud.
    assert app.scene.cell_count() == 1_000_000
    tiles = len(list(app.scene.tiles.tiles()))
    assert tiles == 64  # 128-cell tiles: no node per cell, a few per tile
    assert len(scene_node_names(app.server)) < 3 * tiles + 60
    count = int(grid.occupancy.sum())
    assert count > 150_000 and len(app.scene.obstacle_centers()) == count
    # Too many for boxes: flat tops in point clouds, one per tile.
    assert all(
        isinstance(h, viser.PointCloudHandle) for h in app.scene.tiles.handles("obstacles").values()
    )
    builds = app.scene.tiles.builds
    client.choose(app.gui.edit_mode, "Erase obstacles")
    ys, xs = np.nonzero(grid.occupancy)
    client.click_point(xs[0] + 0.5, ys[0] + 0.5)
    assert not app.session.grid.occupancy[ys[0], xs[0]]
    assert app.wait_rendered(60)
    assert len(app.scene.obstacle_centers()) == count - 1
    assert app.scene.tiles.builds == builds + 1  # only the edited tile's obstacles were rebuilt
    colors = app.scene.cell_colors()
    assert tuple(colors[ys[0] * 1000 + xs[0]]) != layers.COLORS["obstacle"]


def test_scene_glb_export_loads_back_in_trimesh(app: ViewerApp, client: SyntheticClient) -> None:
    import io

    import trimesh

    client.press(app.gui.exports["scene.glb"])
    (download,) = client.downloads()
    assert download.filename.endswith(".glb")
    scene = trimesh.load(io.BytesIO(download.content), file_type="glb")
    assert isinstance(scene, trimesh.Scene)
    assert len(scene.geometry) >= 3  # obstacles, paths and markers


def test_view_command_parses_and_validates_its_flags() -> None:
    import argparse

    from iastar.cli import build_parser
    from iastar.commands import view

    args = build_parser().parse_args(["view", "paper-exp1", "--port", "0"])
    assert (args.map, args.host, args.port, args.func) == ("paper-exp1", "127.0.0.1", 0, view.run)
    assert build_parser().parse_args(["view"]).map is None
    with pytest.raises(argparse.ArgumentTypeError, match="70000"):
        view._port("70000")
    with pytest.raises(argparse.ArgumentTypeError, match="'http'"):
        view._port("http")


def test_random_click_sequences_leave_the_grid_and_scene_an_oracle_predicts(
    app: ViewerApp, client: SyntheticClient
) -> None:
    from hypothesis import given, settings
    from hypothesis import strategies as st

    cells = st.tuples(st.integers(0, WIDTH - 1), st.integers(0, HEIGHT - 1))
    actions = st.lists(
        st.tuples(st.sampled_from(["Add obstacles", "Erase obstacles"]), cells, st.integers(1, 3)),
        min_size=1,
        max_size=8,
    )

    @settings(max_examples=15, deadline=None)
    @given(actions)
    def run(sequence: list[tuple[str, tuple[int, int], int]]) -> None:
        client.press(app.gui.clear)
        oracle = np.zeros((HEIGHT, WIDTH), dtype=bool)
        for mode, (x, y), brush in sequence:
            client.choose(app.gui.edit_mode, mode)
            client.set_value(app.gui.brush, brush)
            low, high = (brush - 1) // 2, brush // 2
            square = [
                (cx, cy)
                for cy in range(y - low, y + high + 1)
                for cx in range(x - low, x + high + 1)
                if 0 <= cx < WIDTH and 0 <= cy < HEIGHT
            ]
            blocked = mode == "Add obstacles"
            # The session refuses a stroke that would bury S or G; otherwise it paints the square.
            if not (blocked and (START in square or GOAL in square)):
                for cx, cy in square:
                    oracle[cy, cx] = blocked
            client.click_point(x + 0.5, y + 0.5)
        assert np.array_equal(app.session.grid.occupancy, oracle)
        assert app.wait_rendered()
        drawn = _count_color(_cloud_colors(app), "obstacle")
        assert drawn == int(oracle.sum())
        assert len(app.scene.obstacle_centers()) == int(oracle.sum())

    run()


def test_view_command_on_an_unknown_map_fails_in_one_line(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from iastar.cli import main

    assert main(["view", "no-such-map-anywhere", "--port", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("iastar view: error:")
    assert "no-such-map-anywhere" in err[0]


def test_inflated_cells_are_drawn_apart_from_obstacles() -> None:
    occupancy = _wall_grid().occupancy
    inflated = np.zeros_like(occupancy)
    inflated[0:9, 8] = True  # a band beside the wall
    grid = GridMap(occupancy, inflated=inflated)
    app = ViewerApp(port=0, session=Session(grid=grid, start=START, goal=GOAL))
    try:
        boxes = app.scene.obstacle_centers("inflated")
        assert sorted({int(x) for x in np.floor(boxes[:, 0])}) == [8] and len(boxes) == 9
        assert len(app.scene.obstacle_centers()) == int(occupancy.sum())
        colors = _cloud_colors(app)
        assert _count_color(colors, "inflated") == 9
        assert _count_color(colors, "obstacle") == int(occupancy.sum())
    finally:
        app.stop()


def test_smoothing_steps_draw_each_candidate_segment_and_its_obstacle(
    app: ViewerApp, client: SyntheticClient
) -> None:
    session = app.session
    assert session.timeline_length > session.search_steps, "IA* smooths: checks follow T"
    seen = {True: 0, False: 0}
    for t in range(session.search_steps + 1, session.timeline_length):
        client.set_value(app.gui.timeline, t)
        assert app.wait_rendered()
        segment = session.frame().segment
        assert segment is not None
        drawn = app.scene.handle("/search/segment")
        ends = np.asarray(drawn.points, dtype=np.float64)[0, :, :2]
        np.testing.assert_allclose(ends, [segment.a, segment.b], atol=1e-5)
        rgb = tuple(int(c) for c in np.asarray(drawn.colors)[0, 0])
        expected_rgb = layers.COLORS["segment_safe" if segment.safe else "segment_unsafe"]
        assert rgb == line_color(expected_rgb)  # sent linear, shown as the legend's sRGB
        box = app.scene.handle("/search/obstacle")
        if segment.obstacle is None:
            assert box is None
        else:
            centre = np.asarray(box.position)[:2]
            np.testing.assert_allclose(centre, np.asarray(segment.obstacle) + 0.5)
        seen[segment.safe] += 1
    assert seen[True] and seen[False], "the wall map has both safe and unsafe candidates"
    client.press(app.gui.run_to_end)
    assert app.wait_rendered()
    assert app.scene.handle("/search/segment") is None


def test_band_and_footprint_overlays(app: ViewerApp, client: SyntheticClient) -> None:
    client.set_value(app.gui.band, True)
    client.set_value(app.gui.footprint, True)
    assert app.session.safety_band and app.session.footprint  # the GUI went through the session
    assert app.wait_rendered()
    band = app.scene.handle("/paths/band")
    d = app.session.safety_distance
    assert band is not None and d is not None and d == pytest.approx(0.8)
    vertices = np.asarray(band.vertices, dtype=np.float64)[:, :2]
    path = app.session.result.path
    # Every band vertex lies within D of the smoothed path (and some at exactly D).
    distances = [_point_polyline_distance(v, path) for v in vertices]
    assert max(distances) <= d + 1e-4 and max(distances) >= d - 1e-3
    ring = np.asarray(app.scene.handle("/paths/footprint").points, dtype=np.float64)
    radii = np.linalg.norm(ring[:, :, :2].reshape(-1, 2) - (1.5, 1.5), axis=1)
    np.testing.assert_allclose(radii, app.session.grid.robot_radius, rtol=1e-5)
    client.set_value(app.gui.band, False)
    assert app.wait_rendered()
    assert app.scene.handle("/paths/band") is None


def _point_polyline_distance(point: np.ndarray, path: np.ndarray) -> float:
    best = math.inf
    for a, b in itertools.pairwise(path):
        ab = b - a
        t = 0.0 if not ab.any() else float(np.clip((point - a) @ ab / (ab @ ab), 0.0, 1.0))
        best = min(best, float(np.linalg.norm(point - (a + t * ab))))
    return best


@pytest.mark.parametrize("algorithm", ["dijkstra", "theta-star", "aco"])
def test_every_algorithm_draws_its_raw_path(
    app: ViewerApp, client: SyntheticClient, algorithm: str
) -> None:
    client.set_value(app.gui.algorithm, algorithm)
    assert app.session.algorithm == algorithm and app.session.result.success
    assert app.wait_rendered()
    raw = app.scene.handle("/paths/raw")
    assert raw is not None and len(raw.points) > 0
    final = _segments_polyline(app.scene.handle("/paths/smoothed"))
    np.testing.assert_allclose(final, app.session.result.path, atol=1e-5)


def test_d_slider_follows_a_fine_resolution() -> None:
    grid = GridMap(_wall_grid().occupancy, resolution=0.05)
    app = ViewerApp(port=0, session=Session(grid=grid, start=START, goal=GOAL))
    try:
        slider = app.gui.params["D"]
        radius = 0.05 / math.sqrt(2)
        assert radius < slider.min <= radius + slider.step + 1e-12
        assert slider.value == pytest.approx(0.04)  # the default 0.8·res, not clamped
        assert app.session.safety_distance == pytest.approx(0.04)
    finally:
        app.stop()


# -- speed, display settings, the background trace, stopping ------------------------------------


def test_speed_slider_is_in_expansions_per_second_with_an_as_fast_as_possible_box(
    app: ViewerApp, client: SyntheticClient
) -> None:
    client.set_value(app.gui.speed, 250)
    assert app.session.speed == 250
    assert app.wait_rendered()
    assert "250 steps/s" in app.gui.progress.content
    client.set_value(app.gui.fastest, True)
    assert app.session.speed is None
    assert app.wait_rendered()
    assert app.gui.speed.disabled and app.gui.speed.value == 250  # keeps the last speed
    assert "as fast as possible" in app.gui.progress.content
    client.set_value(app.gui.fastest, False)
    assert app.session.speed == 250  # back to what the slider shows
    assert app.wait_rendered()
    assert not app.gui.speed.disabled
    # A speed set on the session (another tab, a script) moves both controls.
    app.session.set_speed(40)
    assert app.wait_rendered()
    assert app.gui.speed.value == 40 and app.gui.fastest.value is False
    app.session.set_speed(None)
    assert app.wait_rendered()
    assert app.gui.fastest.value is True


def test_display_controls_set_the_session_and_the_scene_reads_it(
    app: ViewerApp, client: SyntheticClient
) -> None:
    session = app.session
    client.set_value(app.gui.color_mode, "g (cost from S)")
    assert session.colour_by == "g"
    assert app.wait_rendered()
    expected = layers.search_colors(session.grid, session.frame(), session.result.record, "g")
    np.testing.assert_array_equal(app.scene.cell_colors(), expected)
    state = layers.search_colors(session.grid, session.frame(), None, "state")
    assert not np.array_equal(expected, state)  # the mode shows: g is not the flat colouring
    # Driving the session directly redraws the scene and moves the controls for every tab.
    session.set_display(colour_by="state", safety_band=True, footprint=True)
    assert app.wait_rendered()
    np.testing.assert_array_equal(app.scene.cell_colors(), state)
    assert app.gui.color_mode.value == "open / closed"
    assert app.gui.band.value is True and app.gui.footprint.value is True
    assert app.scene.handle("/paths/band") is not None
    assert app.scene.handle("/paths/footprint") is not None
    session.set_display(safety_band=False, footprint=False)
    assert app.wait_rendered()
    assert app.scene.handle("/paths/band") is None and app.scene.handle("/paths/footprint") is None


def _zigzag_grid(width: int = 130) -> GridMap:
    occupancy = np.zeros((7, width), dtype=bool)
    for x in range(10, width - 5, 20):
        occupancy[0:5, x] = True  # walls from below ...
        occupancy[2:7, x + 10] = True  # ... and from above: a long weaving path
    return GridMap(occupancy)


def test_timeline_range_grows_when_the_background_smoothing_trace_arrives(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from viewer import planning

    session = Session(grid=_zigzag_grid(), start=(0, 3), goal=(129, 3))
    assert session.wait_idle()
    app = ViewerApp(port=0, session=session)
    try:
        # Hold the runner's smoothing steps, so the new plan is drawn first and they after it.
        gate = threading.Event()
        complete = planning.complete_replay

        def held(result: Any, token: Any = None) -> Any:
            replay = complete(result, token)
            gate.wait(10)
            return replay

        monkeypatch.setattr(planning, "complete_replay", held)
        session.seek(3)  # away from the end: the cursor stays where it is when the trace lands
        session.paint([(60, 0)], True)  # replan: a new long path, traced in the background
        assert len(session.result.raw_path) > planning.EAGER_SMOOTHING_CELLS
        assert app.wait_rendered()
        T = session.search_steps
        assert session.timeline_length == T + 1  # no smoothing steps yet: T, then the end
        assert app.gui.timeline.max == T + 1
        gate.set()
        assert session.wait_idle()
        assert app.wait_rendered()
        assert session.timeline_length > T + 1
        assert app.gui.timeline.max == session.timeline_length
        assert app.gui.timeline.value == session.cursor == 3
    finally:
        app.stop()


def test_stop_stops_the_sessions_background_worker() -> None:
    session = Session(grid=_zigzag_grid(), start=(0, 3), goal=(129, 3))
    app = ViewerApp(port=0, session=session)
    threads = session._runner.threads()
    assert threads  # the long path started the trace worker
    app.stop()
    assert not any(thread.is_alive() for thread in threads)
    # The session stays usable: stepping past T traces the smoothing on demand.
    session.seek(session.search_steps)
    session.step(1)
    assert session.timeline_length > session.search_steps + 1


def test_compare_options_are_built_from_that_algorithms_params(
    app: ViewerApp, client: SyntheticClient
) -> None:
    client.set_value(app.gui.compare, "astar")
    assert app.wait_rendered()
    handles = app.gui.compare_options.handles
    declared = planner.ALGORITHMS["astar"].params
    params = {p.name for p in declared if p.default is not None or p.name == "D"}
    assert set(handles) == params  # one control per declared option, by declaration alone
    client.set_value(handles["corner_cutting"], False)
    assert app.session.compare_options["corner_cutting"] is False
    expected = planner.plan(_wall_grid(), START, GOAL, "astar", corner_cutting=False)
    assert app.session.compare_result is not None
    assert app.session.compare_result.raw_path == expected.raw_path
    client.set_value(app.gui.compare, "aco")
    assert app.wait_rendered()
    aco = {p.name for p in planner.ALGORITHMS["aco"].params if p.default is not None}
    assert set(app.gui.compare_options.handles) == aco and "ants" in aco


def test_follow_search_pans_a_camera_that_lost_the_current_node(
    app: ViewerApp, client: SyntheticClient
) -> None:
    client.set_value(app.gui.follow, True)
    assert app.session.display.follow
    client.send_camera((500.0, 500.0, 40.0), (500.0, 500.0, 0.0))  # looking far off the map
    assert wait_until(lambda: abs(float(client.handle.camera.look_at[0]) - 500.0) < 1e-6)
    app.session.reset()
    app.session.set_speed(5.0)
    app.session.play()
    moved = wait_until(lambda: float(client.handle.camera.look_at[0]) < 100.0, timeout=10)
    app.session.pause()
    assert moved, "Follow search never brought the camera back to the search"
    current = app.session.frame().current
    assert current is not None
    look_at = np.asarray(client.handle.camera.look_at)
    assert np.hypot(look_at[0] - (current[0] + 0.5), look_at[1] - (current[1] + 0.5)) < 10.0
