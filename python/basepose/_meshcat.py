"""The drawing commands of :mod:`basepose.viewer` in meshcat's format, and the page that plays them.

meshcat-python describes three.js objects (geometry, material, pose) as msgpack messages that its
browser viewer (``meshcat/viewer/dist/main.min.js``, shipped in the wheel) replays. This module
builds those messages without meshcat's ZMQ server: :class:`Drawing` collects them, and
:func:`page` writes one HTML file with the viewer's JavaScript and every message inlined, so the
file needs neither a server nor the network.
"""

from __future__ import annotations

import base64
import html
import io
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

import basepose

#: The message naming the extra when meshcat is missing.
MISSING = "the 3D view needs meshcat: pip install 'basepose[view]' (or meshcat and pillow)"

#: three.js's NearestFilter: costmap cells stay sharp when magnified.
_NEAREST = 1003


def meshcat() -> Any:
    """The ``meshcat`` package, or ImportError naming the ``view`` extra. Importing it imports its
    ZMQ server too, which basepose does not use: pyzmq's warning that its event loop is deprecated
    is silenced."""
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", category=DeprecationWarning, module=r"zmq\..*")
            warnings.filterwarnings("ignore", category=DeprecationWarning, message=r"zmq\.eventloop")
            import meshcat  # type: ignore[import-untyped]
            import meshcat.geometry  # type: ignore[import-untyped]
    except ImportError as error:
        raise ImportError(MISSING) from error
    return meshcat


def _rx90() -> np.ndarray:
    """Turns three.js's y axis (that of its cylinders) onto z (that of basepose's)."""
    turn = np.eye(4)
    turn[1:3, 1:3] = [[0.0, -1.0], [1.0, 0.0]]
    return turn


def _translation(offset: Sequence[float] | np.ndarray) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = offset
    return matrix


class Drawing:
    """meshcat messages in the order they are replayed; paths are ``/``-separated, below ``/meshcat``."""

    def __init__(self) -> None:
        self.g = meshcat().geometry
        self.messages: list[bytes] = []

    def _send(self, command: Any) -> None:
        import umsgpack  # a dependency of meshcat

        self.messages.append(umsgpack.packb(command.lower()))

    def _path(self, path: str) -> Any:
        from meshcat.path import Path as MeshcatPath  # type: ignore[import-untyped]

        return MeshcatPath(("meshcat",)).append(path)

    def material(self, colour: int, opacity: float = 1.0, *, lit: bool = True) -> Any:
        """A Lambert (matte, lit) or basic (flat, unlit) material; below 1 ``opacity`` is transparent."""
        kind = self.g.MeshLambertMaterial if lit else self.g.MeshBasicMaterial
        return kind(color=colour, opacity=opacity, depthWrite=opacity >= 1.0)

    def put(self, path: str, geometry: Any, material: Any, pose: np.ndarray | None = None) -> None:
        """Sets the object at ``path`` to ``geometry`` in ``material``, its frame at ``pose`` (4x4)."""
        from meshcat.commands import SetObject, SetTransform  # type: ignore[import-untyped]

        self._send(SetObject(geometry, material, self._path(path)))
        if pose is not None:
            self._send(SetTransform(np.asarray(pose, dtype=float), self._path(path)))

    def transform(self, path: str, pose: np.ndarray) -> None:
        from meshcat.commands import SetTransform

        self._send(SetTransform(np.asarray(pose, dtype=float), self._path(path)))

    def property(self, path: str, key: str, value: Any, *, absolute: bool = False) -> None:
        """Sets a property of the node at ``path`` (``absolute``: a path of the viewer's own tree,
        such as ``/Grid`` or ``/Cameras/default/rotated/<object>``)."""
        from meshcat.commands import SetProperty
        from meshcat.path import Path as MeshcatPath

        where = MeshcatPath().append(path) if absolute else self._path(path)
        self._send(SetProperty(key, value, where))

    def shape(self, path: str, shape: basepose.PosedShape, material: Any) -> None:
        """A collision shape (a link's or an obstacle's) at its pose; a capsule as a cylinder and
        two spheres, a mesh as its convex hull."""
        g = self.g
        pose = np.asarray(shape.pose, dtype=float)
        dims = shape.dimensions
        if shape.kind == "box":
            self.put(path, g.Box(list(dims)), material, pose)
        elif shape.kind == "sphere":
            self.put(path, g.Sphere(dims[0]), material, pose)
        elif shape.kind == "cylinder":
            self.put(path, g.Cylinder(dims[1], dims[0]), material, pose @ _rx90())
        elif shape.kind == "capsule":
            radius, length = dims
            self.put(f"{path}/body", g.Cylinder(length, radius), material, pose @ _rx90())
            for end, z in (("top", length / 2), ("bottom", -length / 2)):
                self.put(f"{path}/{end}", g.Sphere(radius), material, pose @ _translation((0.0, 0.0, z)))
        else:
            assert shape.vertices is not None and shape.triangles is not None
            geometry = g.TriangularMeshGeometry(shape.vertices, shape.triangles)
            self.put(path, geometry, material, pose)

    def rod(
        self,
        path: str,
        a: Sequence[float] | np.ndarray,
        b: Sequence[float] | np.ndarray,
        radius: float,
        material: Any,
    ) -> None:
        """A cylinder of ``radius`` from point ``a`` to point ``b`` (map frame); nothing if they meet."""
        a_, b_ = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        axis = b_ - a_
        length = float(np.linalg.norm(axis))
        if length < 1e-9:
            return
        y = axis / length
        helper = np.array([1.0, 0.0, 0.0]) if abs(y[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
        x = np.cross(y, helper)
        x /= np.linalg.norm(x)
        pose = np.eye(4)
        pose[:3, :3] = np.column_stack([x, y, np.cross(x, y)])
        pose[:3, 3] = (a_ + b_) / 2
        self.put(path, self.g.Cylinder(length, radius), material, pose)

    def ball(self, path: str, centre: Sequence[float] | np.ndarray, radius: float, material: Any) -> None:
        self.put(path, self.g.Sphere(radius), material, _translation(centre))

    def label(
        self, path: str, text: str, centre: Sequence[float] | np.ndarray, size: float, yaw: float
    ) -> None:
        """``text`` on a vertical square of side ``size`` (m) centred at ``centre``, facing the
        horizontal direction ``yaw`` (rad); meshcat's viewer draws the letters on a canvas."""
        texture = self.g.GenericTexture(
            {"type": "_text", "text": text, "font_size": 96, "font_face": "sans-serif"}
        )
        # Its front alone (meshcat draws both sides: the back would add the text mirrored) and over
        # whatever stands before it.
        material = self.g.MeshBasicMaterial(
            map=texture, transparent=True, depthWrite=False, depthTest=False, side=0
        )
        c, s = np.cos(yaw), np.sin(yaw)
        pose = np.eye(4)
        # The square's x along the text, its y up, its z towards the reader.
        pose[:3, :3] = np.column_stack([[-s, c, 0.0], [0.0, 0.0, 1.0], [c, s, 0.0]])
        pose[:3, 3] = centre
        self.put(path, self.g.Box([size, size, 1e-4]), material, pose)

    def image(self, path: str, rgb: np.ndarray, extent: tuple[float, float, float, float], z: float) -> None:
        """An (H, W, 3) uint8 image, row 0 at the top (highest y), laid flat on ``extent``
        ``(xmin, xmax, ymin, ymax)`` at height ``z``, its pixels sharp."""
        from PIL import Image

        buffer = io.BytesIO()
        Image.fromarray(rgb, "RGB").save(buffer, format="PNG")
        texture = self.g.ImageTexture(
            self.g.PngImage(buffer.getvalue()), magFilter=_NEAREST, minFilter=_NEAREST, generateMipmaps=False
        )
        xmin, xmax, ymin, ymax = extent
        centre = ((xmin + xmax) / 2, (ymin + ymax) / 2, z - 0.0005)
        material = self.g.MeshBasicMaterial(map=texture)
        self.put(path, self.g.Box([xmax - xmin, ymax - ymin, 0.001]), material, _translation(centre))


#: The viewer keeps a scene node's children (``SceneNode``) and a control folder's subfolders
#: (dat.gui's ``GUI``) in plain objects keyed by the parts of the drawing's paths, which hold link
#: and obstacle names: a name such as ``constructor`` or ``toString`` found ``Object.prototype``'s
#: member there (dat.gui then threw "You already have a folder", which ended the replay: nothing
#: after that part was drawn) and ``__proto__`` replaced the object's prototype. The page's copy of
#: the viewer makes both objects without a prototype, so any name is only ever an own key.
_NO_PROTOTYPE = (
    ("this.children={}", "this.children=Object.create(null)"),
    ("this.__folders={}", "this.__folders=Object.create(null)"),
)


def viewer_script() -> str:
    """meshcat's browser viewer (three.js, its controls and msgpack), as shipped in its wheel, its
    tables of names made without a prototype (``_NO_PROTOTYPE``).

    Raises:
        ImportError: A meshcat whose viewer does not make those tables as basepose expects.
    """
    package = meshcat()
    root = Path(package.__file__).parent / "viewer" / "dist" / "main.min.js"
    script = root.read_text(encoding="utf-8")
    for plain, bare in _NO_PROTOTYPE:
        if script.count(plain) != 1:
            raise ImportError(
                f"the 3D view cannot use the viewer of this meshcat ({root}): it does not make "
                f"`{plain}` once, where basepose gives it no prototype; pip install 'meshcat==0.3.2'"
            )
        script = script.replace(plain, bare)
    return script


def page(title: str, legend: str, messages: Sequence[bytes]) -> str:
    """One HTML file: meshcat's viewer, a legend (HTML) over it, and ``messages`` replayed on load."""
    script = viewer_script().replace("</script", "<\\/script")
    encoded = ",\n".join(f'"{base64.b64encode(m).decode("ascii")}"' for m in messages)
    return f"""<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{html.escape(title)}</title>
<style>
body {{ margin: 0; font-family: sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#basepose-legend {{ position: absolute; left: 8px; top: 8px; max-width: 46vw; padding: 6px 9px;
  background: rgba(255, 255, 255, 0.85); border-radius: 4px; font-size: 12px; line-height: 1.35; }}
#basepose-legend .swatch {{ display: inline-block; width: 10px; height: 10px; margin-right: 4px;
  border: 1px solid #444; vertical-align: middle; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="basepose-legend">{legend}</div>
<script>
{script}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var basepose_messages = [
{encoded}
];
for (const message of basepose_messages) {{
  const text = atob(message);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
  viewer.handle_command_bytearray(bytes);
}}
</script>
</body>
</html>
"""
