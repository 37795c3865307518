"""Every Python example in README.md runs as written."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
EXAMPLES = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.DOTALL)


def test_the_readme_has_python_examples() -> None:
    assert len(EXAMPLES) >= 2


@pytest.mark.parametrize("code", EXAMPLES, ids=[f"example-{i}" for i in range(len(EXAMPLES))])
def test_readme_example_runs(code: str) -> None:
    exec(compile(code, str(README), "exec"), {"__name__": "readme_example"})


def test_the_collision_and_view_examples_show_no_self_collision() -> None:
    """A newcomer's first collision query and first 3D view load the shipped robot with its SRDF,
    as the README recommends: no two of its links overlap there (without the matrix the
    primitive shapes of PR2's arm and AMIGO's shoulder do, in red)."""
    import basepose

    shown = [code for code in EXAMPLES if "robot.collisions(" in code or "basepose.view(" in code]
    assert len(shown) >= 2
    for code in shown:
        assert "srdf=basepose.shipped_srdf(" in code
        names: dict[str, object] = {"__name__": "readme_example"}
        exec(compile(code, str(README), "exec"), names)
        robot = names["robot"]
        assert isinstance(robot, basepose.Robot)
        if "q" in names:
            q, scene = names["q"], names["scene"]
        else:
            q, scene = names["solution"].q, names["table"].solids  # type: ignore[attr-defined]
        overlapping = [c for c in robot.collisions(q, scene) if not c.obstacle and c.distance < 0]  # type: ignore[arg-type]
        assert not overlapping, [(c.a, c.b, c.distance) for c in overlapping]
