"""The package's public surface: __all__ is complete and every name in it exists."""

from __future__ import annotations

import basepose
import basepose._basepose as native


def test_all_names_exist() -> None:
    for name in basepose.__all__:
        assert hasattr(basepose, name), name


def test_every_native_public_name_is_exported() -> None:
    public = {name for name in dir(native) if not name.startswith("_")}
    assert public <= set(basepose.__all__), public - set(basepose.__all__)


def test_py_typed_ships() -> None:
    from importlib.resources import files

    assert files("basepose").joinpath("py.typed").is_file()
    assert files("basepose").joinpath("_basepose.pyi").is_file()


def test_the_shipped_models_are_real_files_in_the_package() -> None:
    """A symlinked folder is not copied into a wheel: the models must live in the package."""
    from importlib.resources import files

    data = files("basepose").joinpath("data")
    for name in basepose.SHIPPED_ROBOTS:
        path = basepose.shipped_urdf(name)
        assert path.is_file() and not path.is_symlink(), path
        assert data.joinpath(f"{name}.urdf").is_file()


def test_the_shipped_map_is_what_tools_make_map_writes(tmp_path) -> None:
    """The example map is the project's own: regenerating it gives the committed bytes."""
    import subprocess
    import sys
    from pathlib import Path

    tool = Path(__file__).resolve().parents[1] / "tools" / "make_map.py"
    subprocess.run([sys.executable, str(tool), "--out", str(tmp_path)], check=True, capture_output=True)
    for name in basepose.SHIPPED_MAPS:
        shipped = basepose.shipped_map(name)
        assert shipped.read_bytes() == (tmp_path / f"{name}.yaml").read_bytes()
        assert (shipped.parent / f"{name}.pgm").read_bytes() == (tmp_path / f"{name}.pgm").read_bytes()
        assert basepose.Costmap.from_ros_map(shipped).width == 200
    try:
        basepose.shipped_map("nowhere")
    except basepose.InputError as error:
        assert "room" in str(error)
    else:
        raise AssertionError("an unknown map name must be refused")


def test_the_stub_carries_the_native_docstrings() -> None:
    """The stub's docstrings are the native objects' (tools/stub_docs.py writes them)."""
    import subprocess
    import sys
    from pathlib import Path

    tool = Path(__file__).resolve().parents[1] / "tools" / "stub_docs.py"
    result = subprocess.run([sys.executable, str(tool), "--check"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_help_documents_every_argument_of_solve() -> None:
    import inspect

    doc = inspect.getdoc(basepose.solve) or ""
    for name in inspect.signature(basepose.solve).parameters:
        assert f"{name}:" in doc, name
    for section in ("Args:", "Returns:", "Raises:"):
        assert section in doc


def test_the_readme_commands_install_no_system_packages() -> None:
    """`make demo` and `make test` run as a normal user: what they run, as `make -n` prints it,
    calls neither a system package manager nor sudo (CI's .ci/run installs the browser)."""
    import re
    import shutil
    import subprocess
    from pathlib import Path

    make = shutil.which("make")
    assert make is not None, "make is on PATH: the README's commands are make targets"
    root = Path(__file__).resolve().parent.parent
    forbidden = re.compile(r"\b(apt-get|apt|dnf|yum|sudo)\b")
    for target in ("demo", "test"):
        # -B: every recipe, as on a fresh clone; -n: printed, not run.
        dry = subprocess.run(
            [make, "-n", "-B", target], cwd=root, capture_output=True, text=True, check=True
        ).stdout
        assert "pytest" in dry or target == "demo", dry[-2000:]
        offending = [line for line in dry.splitlines() if forbidden.search(line)]
        assert not offending, (target, offending)


def test_importing_basepose_leaves_the_viewer_until_it_is_used() -> None:
    import subprocess
    import sys

    code = (
        "import sys, basepose; assert 'basepose.viewer' not in sys.modules; "
        "basepose.view; assert 'basepose.viewer' in sys.modules; "
        "assert basepose.View.__module__ == 'basepose.viewer'"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
