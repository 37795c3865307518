"""The documentation site's pages (docs/*.md, built by ``make docs``): every Python example runs as
written, the scene file format's example is the one of ``help(Scene.from_file)`` and a valid scene
file, the API reference covers the package, and the README's links lead to pages that exist."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from helpers import documented_scene_file, write_shelf_mesh

import basepose

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = sorted(DOCS.glob("*.md"))


def blocks(page: Path, language: str) -> list[str]:
    """The fenced code blocks of ``language`` on ``page``, in order, each after as many empty
    lines as precede it on the page (so that a traceback names the page's line)."""
    text = page.read_text()
    found = re.finditer(rf"^```{language}\n(.*?)^```", text, flags=re.DOTALL | re.MULTILINE)
    return ["\n" * text.count("\n", 0, m.start(1)) + m[1] for m in found]


EXAMPLES = {page.stem: blocks(page, "python") for page in PAGES if blocks(page, "python")}


def run_page(name: str) -> list[dict[str, object]]:
    """Runs the page's examples in order in one namespace, as a reader would paste them one after
    the other; the namespace after each block."""
    page = DOCS / f"{name}.md"
    names: dict[str, object] = {"__name__": f"docs_{name}"}
    after = []
    for code in EXAMPLES[name]:
        exec(compile(code, str(page), "exec"), names)
        after.append(dict(names))
    return after


def test_the_guide_pages_have_python_examples() -> None:
    for name in ("index", "robots", "maps", "scenes", "collisions", "choices", "batches", "view"):
        assert name in EXAMPLES, name


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_the_examples_of_a_page_run(name: str) -> None:
    run_page(name)


def test_the_collision_and_view_examples_show_no_self_collision() -> None:
    """A newcomer's first collision query and first 3D view load the shipped robot with its SRDF,
    as the robots page recommends: no two of its links overlap there (without the matrix the
    primitive shapes of PR2's arm and AMIGO's shoulder do, in red)."""

    def shows(code: str) -> bool:
        return "robot.collisions(q, scene" in code or "basepose.view(" in code

    shown = 0
    for name, codes in EXAMPLES.items():
        if not any(shows(code) for code in codes):
            continue
        for code, names in zip(codes, run_page(name), strict=True):
            if not shows(code):
                continue
            shown += 1
            assert "srdf=basepose.shipped_srdf(" in code, name
            robot = names["robot"]
            assert isinstance(robot, basepose.Robot)
            if "basepose.view(" in code:
                q, scene = names["solution"].q, names["table"].solids  # type: ignore[attr-defined]
            else:
                q, scene = names["q"], names["scene"]
            overlapping = [c for c in robot.collisions(q, scene) if not c.obstacle and c.distance < 0]  # type: ignore[arg-type]
            assert not overlapping, (name, [(c.a, c.b, c.distance) for c in overlapping])
    assert shown >= 2


def test_the_scenes_page_shows_the_example_file_of_help(tmp_path: Path) -> None:
    """The first YAML block of the scenes page is the example of ``Scene.from_file``'s docstring,
    and it loads (tests/test_scene.py checks what it means)."""
    (page_example, *_) = blocks(DOCS / "scenes.md", "yaml")
    assert page_example.strip("\n") + "\n" == documented_scene_file()
    write_shelf_mesh(tmp_path)
    scene = basepose.Scene.from_yaml(page_example, package_dirs=[tmp_path])
    assert scene.names == ["table", "shelf"]


def test_the_api_reference_documents_every_public_name() -> None:
    api = (DOCS / "api.md").read_text()
    documented = set(re.findall(r"^\.\. auto\w+:: basepose\.(\w+)", api, flags=re.MULTILINE))
    public = {name for name in basepose.__all__ if not name.startswith("_")}
    assert public <= documented, sorted(public - documented)


def test_every_page_is_in_the_site() -> None:
    index = (DOCS / "index.md").read_text()
    for page in PAGES:
        if page.stem != "index":
            assert re.search(rf"^{page.stem}$", index, flags=re.MULTILINE), page.name


@pytest.mark.parametrize("document", ["README.md", *(f"docs/{page.name}" for page in PAGES)])
def test_relative_links_lead_to_files_that_exist(document: str) -> None:
    """The README's links to the docs pages (and the pages' to each other, to REPRODUCTION.md and
    BENCHMARKS.md, and to their figures) read on GitHub: each names a file of the repository and,
    with ``#anchor``, a heading of it."""
    path = ROOT / document
    for target in re.findall(r"\]\(([^)\s]+)\)", path.read_text()):
        if re.match(r"[a-z]+://", target):
            continue
        file, _, anchor = target.partition("#")
        linked = (path.parent / file).resolve() if file else path
        assert linked.is_file(), (document, target)
        if anchor:
            headings = re.findall(r"^#+ (.*)$", linked.read_text(), flags=re.MULTILINE)
            assert anchor in {github_anchor(h) for h in headings}, (document, target)


def github_anchor(heading: str) -> str:
    """The anchor GitHub (and the site's MyST) gives a Markdown heading."""
    text = re.sub(r"[^\w\- ]", "", heading.strip().lower().replace("`", ""))
    return text.replace(" ", "-")
