"""The answer in 3D, in a web browser: :func:`view` draws it with meshcat (``pip install basepose[view]``).

:func:`view` returns a :class:`View`: the robot's collision shapes at the solution (and, faded, at
the start of a recorded solve), the scene's obstacles, the costmap as a floor image, the target
frame, the base's path, the straight approach of a solve with ``approach=`` (the tip's segment
and the robot faded at the pre-grasp pose), the candidates of a :class:`basepose.Choice` and the
closest collision pairs. :meth:`View.save_html` writes it as one self-contained HTML file (meshcat's viewer and the
drawing inlined: no server, no network); :meth:`View.show` serves that page on localhost.

>>> import basepose
>>> robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
>>> basepose.view(robot).save_html("amigo.html")  # doctest: +SKIP
"""

from __future__ import annotations

import html
import http.server
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

import basepose
from basepose import _meshcat

__all__ = ["BACKGROUND", "COLOURS", "FLOOR_COLOURS", "View", "view"]

#: The colours (0xRRGGBB) of what a view draws.
COLOURS: dict[str, int] = {
    "robot": 0x2F6FD0,
    "obstacle": 0xD9822B,
    "path": 0x1E9E4A,
    "chosen": 0x1E9E4A,
    "candidate": 0xE0B000,
    "failed": 0x8C8C8C,
    "overlap": 0xE02020,
    "near": 0xF08C00,
    "approach": 0x8E44AD,
}
#: The floor image's colours (R, G, B): free, inflated (the base centre may not be there), occupied.
FLOOR_COLOURS = ((226, 234, 242), (244, 190, 170), (60, 60, 60))
#: The background, a vertical gradient (R, G, B): top, bottom.
BACKGROUND = ((250, 250, 250), (196, 200, 206))
#: The opacity of the robot at the start configuration.
START_OPACITY = 0.25
#: Closest pairs drawn: at most this many, within this distance (m); the nearest is drawn anyway.
PAIRS, PAIR_MARGIN = 5, 0.1
#: The closest pairs whose distance is written beside them (the nearest first); the legend names
#: every pair drawn.
LABELLED = 3
#: A distance label's square (m; its text, about 0.05 m high, sits just above the centre) and the
#: height (m) by which a label is raised above another that is closer than the square's side.
LABEL_SIZE, LABEL_STEP = 0.2, 0.09
#: The vertical field of view of the camera (deg).
FOV = 45.0


def _hex(colour: int) -> str:
    return f"#{colour:06x}"


def _part(name: str) -> str:
    """A link or obstacle name as one part of a meshcat path."""
    return name.replace("/", "|") or "_"


class View:
    """A drawing of a base-pose answer in 3D, made by :func:`view`.

    ``focus`` and ``eye`` (map frame, m) are where the camera looks and where it stands;
    :meth:`set_camera` moves it. The view orbits around ``focus`` (drag), pans (right drag) and
    zooms (wheel); meshcat's controls (top right) hide or show each part.
    """

    def __init__(
        self,
        drawing: _meshcat.Drawing,
        title: str,
        legend: str,
        bounds: np.ndarray,
        azimuth: float,
        labels: list[tuple[str, str, np.ndarray]],
    ) -> None:
        self._drawing = drawing
        self.title = title
        self._legend = legend
        self._labels = labels
        low, high = bounds
        self.focus = (low + high) / 2
        radius = max(0.5, float(np.linalg.norm(high - low)) / 2)
        direction = np.array([np.cos(azimuth), np.sin(azimuth), 0.6])
        self.eye = self.focus + radius / np.sin(np.radians(FOV / 2)) * direction / np.linalg.norm(direction)
        self._server: http.server.ThreadingHTTPServer | None = None
        self._page: tuple[tuple[float, ...], str] | None = None

    def set_camera(self, eye: Sequence[float], focus: Sequence[float] | None = None) -> View:
        """Puts the camera at ``eye`` looking at ``focus`` (both (3,), map frame; ``focus``
        unchanged if None), z up. Returns the view.

        Raises:
            InputError: A point that is not 3 finite numbers, or ``eye`` on or straight above
                ``focus``.
        """
        new_focus = self.focus if focus is None else _point(focus, "focus")
        new_eye = _point(eye, "eye")
        if np.linalg.norm((new_eye - new_focus)[:2]) < 1e-6:
            raise basepose.InputError(
                f"the camera at {new_eye.tolist()} must not be on or straight above its focus {new_focus.tolist()}"
            )
        self.focus, self.eye = new_focus, new_eye
        return self

    def _messages(self) -> list[bytes]:
        """The drawing, its labels turned to the camera, then the camera: meshcat's camera looks at the origin, so the drawing is
        shifted by ``-focus`` and the camera put at ``eye - focus`` (three.js's y-up frame)."""
        camera = _meshcat.Drawing()
        for path, text, centre in self._labels:
            towards = self.eye - centre
            camera.label(path, text, centre, LABEL_SIZE, float(np.arctan2(towards[1], towards[0])))
        camera.transform("basepose", _shift(-self.focus))
        offset = self.eye - self.focus
        where = "/Cameras/default/rotated/<object>"
        camera.property(where, "position", [offset[0], offset[2], -offset[1]], absolute=True)
        camera.property(where, "fov", FOV, absolute=True)
        camera.property(where, "far", 50.0 * float(np.linalg.norm(offset)), absolute=True)
        camera.property("/Axes", "visible", False, absolute=True)
        camera.property("/Grid", "visible", False, absolute=True)
        camera.property("/Background", "top_color", [c / 255 for c in BACKGROUND[0]], absolute=True)
        camera.property("/Background", "bottom_color", [c / 255 for c in BACKGROUND[1]], absolute=True)
        return self._drawing.messages + camera.messages

    def html(self) -> str:
        """The view as one self-contained HTML page (meshcat's viewer and the drawing inlined).

        Raises:
            ImportError: A meshcat whose viewer basepose cannot keep link and obstacle names apart
                from JavaScript's own members (see ``_meshcat._NO_PROTOTYPE``).
        """
        camera = (*self.eye, *self.focus)
        if self._page is None or self._page[0] != camera:
            self._page = (camera, _meshcat.page(self.title, self._legend, self._messages()))
        return self._page[1]

    def save_html(self, path: str | Path) -> Path:
        """Writes :meth:`html` to ``path`` and returns the path; it opens in any browser, offline.

        Raises:
            FileNotFoundError: The folder of ``path`` does not exist.
        """
        path = Path(path)
        if not path.parent.is_dir():
            raise FileNotFoundError(
                f"cannot write the view to {path}: the folder {path.parent} does not exist"
            )
        path.write_text(self.html(), encoding="utf-8")
        return path

    def show(self, port: int = 0, *, block: bool = False) -> str:
        """Serves the page on ``http://127.0.0.1:port/`` (``port`` 0: a free one) from a background
        thread, prints the address and returns it; ``block`` serves until Ctrl-C. :meth:`close`
        stops the server.
        """
        self.close()
        page = self.html().encode("utf-8")

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_GET(self) -> None:  # noqa: N802 - the name http.server calls
                self.send_response(200)
                self.send_header("Content-Type", "text/html; charset=utf-8")
                self.send_header("Content-Length", str(len(page)))
                self.end_headers()
                self.wfile.write(page)

            def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - http.server's name
                pass

        server = http.server.ThreadingHTTPServer(("127.0.0.1", port), Handler)
        self._server = server
        url = f"http://127.0.0.1:{server.server_address[1]}/"
        print(f"basepose view: {url}", flush=True)
        if block:
            try:
                server.serve_forever()
            except KeyboardInterrupt:
                pass
            finally:
                self.close()
        else:
            threading.Thread(target=server.serve_forever, name="basepose-view", daemon=True).start()
        return url

    def close(self) -> None:
        """Stops the server of :meth:`show`, if one runs."""
        if self._server is not None:
            self._server.shutdown()
            self._server.server_close()
            self._server = None


def _point(value: Any, name: str) -> np.ndarray:
    point = np.asarray(value, dtype=float)
    if point.shape != (3,) or not np.all(np.isfinite(point)):
        raise basepose.InputError(f"{name} must be 3 finite numbers (x, y, z), got {value!r}")
    return point


def _shift(offset: np.ndarray) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = offset
    return matrix


def _check_q(robot: basepose.Robot, q: np.ndarray, what: str) -> None:
    if q.shape != (robot.dof,):
        raise basepose.InputError(
            f"{what} has {q.size} joint values but {robot.name} to {robot.tip_link} has {robot.dof} "
            f"({', '.join(robot.joint_names)}): is it a solution of another robot?"
        )


def _floor(costmap: basepose.Costmap) -> np.ndarray:
    """The costmap as an RGB image, row 0 the highest y: free, inflated, occupied (at most 2048
    pixels a side: larger maps keep every k-th cell)."""
    step = max(1, -(-max(costmap.width, costmap.height) // 2048))
    ox, oy = costmap.origin
    r = costmap.resolution
    xs = ox + (np.arange(0, costmap.width, step) + 0.5) * r
    ys = oy + (np.arange(0, costmap.height, step) + 0.5) * r
    gx, gy = np.meshgrid(xs, ys)
    free = costmap.is_free(gx.ravel(), gy.ravel()).reshape(gx.shape)
    occupied = (costmap.occupied | costmap.unknown)[::step, ::step]
    kind = np.where(occupied, 2, np.where(free, 0, 1))
    return np.asarray(FLOOR_COLOURS, dtype=np.uint8)[kind][::-1]


def _points(shapes: list[basepose.PosedShape]) -> np.ndarray:
    from basepose.plot.collision import shape_points

    return np.concatenate([shape_points(s) for s in shapes]) if shapes else np.zeros((0, 3))


def _base_marker(
    drawing: _meshcat.Drawing, path: str, pose: np.ndarray, colour: int, size: float, opacity: float = 1.0
) -> None:
    """A disc at the base pose ``(x, y, theta)`` with a bar along its heading."""
    material = drawing.material(colour, opacity)
    x, y, theta = (float(v) for v in pose)
    disc = np.eye(4)
    disc[:3, 3] = (x, y, 0.01)
    drawing.put(f"{path}/disc", drawing.g.Cylinder(0.01, size), material, disc @ _meshcat._rx90())
    tip = (x + 2.5 * size * np.cos(theta), y + 2.5 * size * np.sin(theta), 0.012)
    drawing.rod(f"{path}/heading", (x, y, 0.012), tip, 0.2 * size, material)


def _frame(
    drawing: _meshcat.Drawing, path: str, pose: np.ndarray, length: float, opacity: float = 1.0
) -> None:
    """A frame's x, y and z axes as red, green and blue rods."""
    origin = pose[:3, 3]
    for i, colour in enumerate((0xE02020, 0x20B040, 0x2050E0)):
        end = origin + length * pose[:3, i]
        drawing.rod(f"{path}/{'xyz'[i]}", origin, end, length / 25, drawing.material(colour, opacity))


def view(
    robot: basepose.Robot,
    solution: basepose.Solution | basepose.Choice | None = None,
    *,
    scene: basepose.Scene | None = None,
    costmap: basepose.Costmap | None = None,
    target: Any = None,
    candidates: Sequence[basepose.Candidate] | None = None,
) -> View:
    """Draws a base-pose answer in 3D (meshcat, in a web browser).

    Args:
        robot: The robot; drawn by its collision shapes (meshes by their convex hulls).
        solution: A ``Solution`` of ``robot``: the robot at ``q`` and, if it was solved with
            ``SolverOptions(record=True)``, faded at the start with the base's path from there;
            with an ``approach_path``, the tip's path along it and the robot faded (violet) at its
            first row, the pre-grasp configuration. A
            ``Choice`` (with ``candidates``): every candidate's base pose, the chosen one marked
            and its robot drawn. None: the robot at its mid configuration.
        scene: Obstacles, drawn with the closest collision pairs (segments between their witness
            points, with the distance); without a scene the closest self-collision pairs.
        costmap: Drawn as the floor: free, inflated (the base centre may not stand there) and
            occupied cells.
        target: The tip's goal, a (4, 4) pose, drawn as a frame (with a ``Choice``, each
            candidate's target is drawn).
        candidates: The candidates the ``Choice`` was solved from, in its order.

    Returns:
        View: ``save_html(path)`` writes it, ``show()`` serves it.

    Raises:
        ImportError: meshcat is not installed (``pip install 'basepose[view]'``).
        InputError: A solution of another robot (a different number of joints), an empty scene, a
            bad target, a ``Choice`` without its candidates (or candidates without a ``Choice``),
            or an argument of the wrong type.
        UrdfError: The robot has no collision model.
    """
    drawing = _meshcat.Drawing()
    if not isinstance(robot, basepose.Robot):
        raise basepose.InputError(f"robot must be a basepose.Robot, got {type(robot).__name__}")
    if scene is not None and not isinstance(scene, basepose.Scene):
        raise basepose.InputError(f"scene must be a basepose.Scene or None, got {type(scene).__name__}")
    if scene is not None and len(scene) == 0:
        raise basepose.InputError("the scene has no obstacles: pass scene=None to draw none")
    if costmap is not None and not isinstance(costmap, basepose.Costmap):
        raise basepose.InputError(f"costmap must be a basepose.Costmap or None, got {type(costmap).__name__}")
    goal = None
    if target is not None:
        try:
            goal = np.asarray(target, dtype=float)
        except (TypeError, ValueError) as error:
            raise basepose.InputError(
                f"target must be a (4, 4) array of numbers, got {target!r:.80}"
            ) from error
        if goal.shape != (4, 4):
            raise basepose.InputError(f"target must be a finite (4, 4) pose, got shape {goal.shape}")
        if not np.all(np.isfinite(goal)):
            raise basepose.InputError("target must be a finite (4, 4) pose, but it holds NaN or infinity")

    lines: list[str] = []
    labels: list[tuple[str, str, np.ndarray]] = []
    points: list[np.ndarray] = []
    shown, q = robot, None
    start = None
    if isinstance(solution, basepose.Choice):
        if candidates is None or len(candidates) != len(solution):
            given = "none" if candidates is None else str(len(candidates))
            raise basepose.InputError(
                f"a Choice of {len(solution)} candidates needs those candidates (candidates=...), got {given}"
            )
        points.append(_candidates(drawing, solution, list(candidates), lines))
        if solution.best is not None and solution.best_solution is not None:
            shown, q = candidates[solution.best].robot, solution.best_solution.q
            _check_q(shown, q, "the chosen solution")
    elif candidates is not None:
        raise basepose.InputError(
            "candidates are drawn with the Choice solved from them: pass solution=choice"
        )
    elif isinstance(solution, basepose.Solution):
        q = solution.q
        _check_q(robot, q, "the solution")
        state = "converged" if solution.converged else f"not converged ({html.escape(solution.status)})"
        lines.append(f"<b>{html.escape(robot.name)}</b> to {html.escape(robot.tip_link)}: {state}")
        if solution.base_pose is not None:
            x, y, theta = solution.base_pose
            lines.append(f"base x {x:.3f} m, y {y:.3f} m, theta {np.degrees(theta):.1f} deg")
        trace = solution.trace
        if trace is not None and len(trace["q"]) > 0:
            start = np.asarray(trace["q"][0], dtype=float)
            if solution.base_pose is not None:
                path = np.vstack([np.asarray(trace["q"])[:, :3], solution.q[:3]])
                points.append(_path(drawing, path))
                _base_marker(drawing, "basepose/path/start", path[0], COLOURS["path"], 0.05, START_OPACITY)
        if solution.approach_path is not None and len(solution.approach_path) > 1:
            points.append(_approach(drawing, robot, solution.approach_path))
            lines.append(
                f'<span class="swatch" style="background:{_hex(COLOURS["approach"])}"></span>'
                f"approach: {len(solution.approach_path)} configurations along the tip's straight "
                "segment, from the pre-grasp pose (faded)"
            )
    elif solution is not None:
        raise basepose.InputError(
            f"solution must be a basepose.Solution, a basepose.Choice or None, got {type(solution).__name__}"
        )
    if q is None and not isinstance(solution, basepose.Choice):
        q = robot.mid_configuration()
        lines.append(f"<b>{html.escape(robot.name)}</b> at its mid configuration")

    if q is not None:
        shapes = shown.collision_shapes(q)
        material = drawing.material(COLOURS["robot"])
        for i, shape in enumerate(shapes):
            drawing.shape(f"basepose/robot/{_part(shape.name)}/{i}", shape, material)
        points.append(_points(shapes))
        if shown.base == "planar":
            _base_marker(drawing, "basepose/robot_base", q[:3], COLOURS["robot"], 0.05)
    if start is not None:
        faded = drawing.material(COLOURS["robot"], START_OPACITY)
        for i, shape in enumerate(robot.collision_shapes(start)):
            drawing.shape(f"basepose/start/{_part(shape.name)}/{i}", shape, faded)
    if scene is not None:
        obstacles = scene.shapes()
        material = drawing.material(COLOURS["obstacle"])
        for i, shape in enumerate(obstacles):
            drawing.shape(f"basepose/obstacles/{_part(shape.name)}/{i}", shape, material)
        points.append(_points(obstacles))
    if goal is not None:
        _frame(drawing, "basepose/target", goal, 0.15)
        points.append(goal[None, :3, 3])
    if q is not None and shown.has_collision_model:
        _pairs(drawing, shown, q, scene, lines, labels)
    if costmap is not None:
        drawing.image("basepose/floor", _floor(costmap), costmap.extent, 0.0)
        lines.append(
            "floor: "
            + ", ".join(
                f'<span class="swatch" style="background:rgb{c}"></span>{n}'
                for c, n in zip(FLOOR_COLOURS, ("free", "inflated", "occupied"), strict=True)
            )
        )
    everything = (
        np.concatenate([p for p in points if len(p)]) if any(len(p) for p in points) else np.zeros((1, 3))
    )
    bounds = np.array([everything.min(axis=0), everything.max(axis=0)])
    # Seen from the left of the base, a little behind it.
    azimuth = float(q[2]) + np.radians(110.0) if q is not None and shown.base == "planar" else -np.pi / 2
    return View(drawing, f"basepose: {robot.name}", "<br>".join(lines), bounds, azimuth, labels)


def _path(drawing: _meshcat.Drawing, path: np.ndarray) -> np.ndarray:
    """The base's path (N, 3 of x, y, theta) as rods on the floor, steps under 1 cm merged."""
    kept = [path[0]]
    for pose in path[1:]:
        if np.linalg.norm(pose[:2] - kept[-1][:2]) >= 0.01:
            kept.append(pose)
    if len(kept) == 1 or np.linalg.norm(path[-1][:2] - kept[-1][:2]) > 0:
        kept.append(path[-1])
    material = drawing.material(COLOURS["path"])
    floor = [(p[0], p[1], 0.015) for p in kept]
    for i in range(len(floor) - 1):
        drawing.rod(f"basepose/path/{i}", floor[i], floor[i + 1], 0.008, material)
    return np.array(floor)


def _approach(drawing: _meshcat.Drawing, robot: basepose.Robot, path: np.ndarray) -> np.ndarray:
    """A solution's approach path: the tip's positions joined by rods and the robot faded at the
    pre-grasp configuration (the first row); returns the points drawn."""
    tips = np.array([robot.fk(row)[:3, 3] for row in path])
    material = drawing.material(COLOURS["approach"])
    for i in range(len(tips) - 1):
        drawing.rod(f"basepose/approach/tip/{i}", tips[i], tips[i + 1], 0.004, material)
    faded = drawing.material(COLOURS["approach"], START_OPACITY)
    shapes = robot.collision_shapes(path[0])
    for i, shape in enumerate(shapes):
        drawing.shape(f"basepose/approach/pre_grasp/{_part(shape.name)}/{i}", shape, faded)
    return np.vstack([tips, _points(shapes)])


def _candidates(
    drawing: _meshcat.Drawing,
    choice: basepose.Choice,
    candidates: list[basepose.Candidate],
    lines: list[str],
) -> np.ndarray:
    """Every candidate's base pose (the chosen one green and larger) and target; their points."""
    points = []
    for i, (candidate, solution) in enumerate(zip(candidates, choice.solutions, strict=True)):
        chosen = i == choice.best
        _frame(drawing, f"basepose/candidates/{i}/target", candidate.target, 0.15 if chosen else 0.08)
        points.append(candidate.target[:3, 3])
        if solution is None or solution.base_pose is None:
            continue
        _check_q(candidate.robot, solution.q, f"the solution of candidate {i}")
        colour = COLOURS["chosen"] if chosen else COLOURS["candidate" if solution.converged else "failed"]
        _base_marker(
            drawing, f"basepose/candidates/{i}/base", solution.base_pose, colour, 0.08 if chosen else 0.05
        )
        points.append(np.array([solution.base_pose[0], solution.base_pose[1], 0.0]))
    key = [
        f'<span class="swatch" style="background:{_hex(COLOURS[k])}"></span>{n}'
        for k, n in (("chosen", "chosen"), ("candidate", "converged"), ("failed", "not converged"))
    ]
    best = "none converged" if choice.best is None else f"candidate {choice.best} chosen"
    lines.append(f"<b>{len(candidates)} candidates</b>, {best}: " + " ".join(key))
    return np.array(points).reshape(-1, 3)


#: How far the view looks for the nearest obstacle and the nearest own pair of the legend (m).
NEAREST_REACH = 10.0


def _pairs(
    drawing: _meshcat.Drawing,
    robot: basepose.Robot,
    q: np.ndarray,
    scene: basepose.Scene | None,
    lines: list[str],
    labels: list[tuple[str, str, np.ndarray]],
) -> None:
    """The closest checked pairs at ``q`` as segments between their witness points, each named
    with its distance in the legend (red where they overlap); the distance of the ``LABELLED``
    nearest is also written above its segment (drawn by the view, facing its camera), a label
    raised above another that would cover it, with a leader down to its segment. The nearest pair
    is drawn whatever its distance."""
    contacts = sorted(robot.collisions(q, scene, margin=PAIR_MARGIN), key=lambda c: c.distance)[:PAIRS]
    nearest = robot.min_distance(q, scene)
    if not contacts and nearest is not None:
        contacts = [nearest]
    placed: list[np.ndarray] = []
    for i, contact in enumerate(contacts):
        colour = COLOURS["overlap" if contact.distance < 0 else "near"]
        material = drawing.material(colour, lit=False)
        a, b = contact.point_a, contact.point_b
        drawing.rod(f"basepose/pairs/{i}/segment", a, b, 0.004, material)
        drawing.ball(f"basepose/pairs/{i}/a", a, 0.012, material)
        drawing.ball(f"basepose/pairs/{i}/b", b, 0.012, material)
        text = f"{1e3 * contact.distance:.1f} mm"
        if i < LABELLED:
            middle = (np.asarray(a) + np.asarray(b)) / 2
            centre = _label_place(middle + [0.0, 0.0, 0.05], placed)
            placed.append(centre)
            labels.append((f"basepose/pairs/{i}/label", text, centre))
            if centre[2] - middle[2] > 0.06:
                drawing.rod(f"basepose/pairs/{i}/leader", middle, centre - [0.0, 0.0, 0.01], 0.002, material)
        lines.append(
            f'<span class="swatch" style="background:{_hex(colour)}"></span>'
            f"{html.escape(contact.a)} / {html.escape(contact.b)}: {text}"
        )
    if scene is not None:
        # The clearance to the furniture and the robot's own nearest pair, apart: the nearest of
        # all is often two links that sit close in every configuration.
        everything = robot.collisions(q, scene, margin=NEAREST_REACH)
        for label, among in (
            ("nearest obstacle", [c for c in everything if c.b in scene]),
            ("nearest own pair", [c for c in everything if c.b not in scene]),
        ):
            if among:
                c = min(among, key=lambda c: c.distance)
                lines.append(
                    f"<b>{label}</b>: {html.escape(c.a)} / {html.escape(c.b)}: {1e3 * c.distance:.1f} mm"
                )


def _label_place(centre: np.ndarray, placed: list[np.ndarray]) -> np.ndarray:
    """``centre`` raised until it is ``LABEL_STEP`` above or below every label in ``placed`` closer
    than ``LABEL_SIZE`` to it in the ground plane, so that no label covers another."""
    centre = centre.copy()
    moved = True
    while moved:
        moved = False
        for other in placed:
            near = np.hypot(*(centre - other)[:2]) < LABEL_SIZE
            if near and abs(centre[2] - other[2]) < LABEL_STEP - 1e-9:
                centre[2] = other[2] + LABEL_STEP
                moved = True
    return centre
