"""Hostile input: documents and files built to crash, hang or exhaust memory are refused with a
typed error. Each case that could take the interpreter down runs in a child process with a memory
cap, so that a regression fails the test instead of killing the test run."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import basepose

TWO_LINKS = """<robot name="t">
  <link name="root"/><link name="tip"/>
  <joint name="j" type="revolute">
    <parent link="root"/><child link="tip"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"""


def run_isolated(code: str, memory_gb: float = 2.0) -> subprocess.CompletedProcess[str]:
    """Runs ``code`` in a fresh interpreter limited to ``memory_gb`` of address space."""
    prelude = textwrap.dedent(
        f"""
        import resource
        limit = int({memory_gb} * 2**30)
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        import numpy as np
        import basepose
        """
    )
    return subprocess.run(
        [sys.executable, "-c", prelude + textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_a_urdf_nested_15000_deep_is_a_urdf_error_not_a_segfault(tmp_path: Path) -> None:
    deep = "<robot name='x'>" + "<a>" * 15_000 + "</a>" * 15_000 + "</robot>"
    path = tmp_path / "deep.urdf"
    path.write_text(deep)
    result = run_isolated(
        f"""
        for source in (open({str(path)!r}).read(), {str(path)!r}):
            try:
                basepose.Robot.from_urdf(source, "tip")
            except basepose.UrdfError as error:
                print("refused:", error)
        """
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.count("nest more than 256 levels") == 2, result.stdout


def test_a_yaml_alias_bomb_is_a_map_file_error(tmp_path: Path) -> None:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 10)]
    lines += ["image: map.pgm", "resolution: 0.05", "origin: [0, 0, 0]", "negate: 0"]
    lines += ["occupied_thresh: 0.65", "free_thresh: 0.2"]
    yaml = tmp_path / "bomb.yaml"
    yaml.write_text("\n".join(lines) + "\n")
    assert len(yaml.read_bytes()) < 1000
    result = run_isolated(
        f"""
        try:
            basepose.Costmap.from_ros_map({str(yaml)!r})
        except basepose.MapFileError as error:
            print("refused:", error)
        """
    )
    assert result.returncode == 0, result.stderr
    assert "aliases" in result.stdout and "bomb.yaml" in result.stdout, result.stdout


def test_a_grid_beyond_the_cell_cap_is_refused_before_it_is_copied() -> None:
    grid = np.zeros((20_000, 20_000), dtype=bool)  # 400 M cells; numpy's zeros are not touched yet
    with pytest.raises(basepose.CostmapError, match="20000 x 20000 cells, more than the 268435456"):
        basepose.Costmap.from_array(grid, 0.05)
    with pytest.raises(basepose.CostmapError, match="more than"):
        basepose.Costmap.from_array(np.zeros((20_000, 20_000), dtype=np.int8), 0.05)


def test_a_grid_that_does_not_fit_in_memory_is_an_out_of_memory_error() -> None:
    # 256 M cells is within the cap; its distance transform needs about 4 GB, more than the 1.5 GB
    # the child process may have.
    result = run_isolated(
        """
        grid = np.zeros((16_000, 16_000), dtype=bool)
        try:
            basepose.Costmap.from_array(grid, 0.05)
        except basepose.OutOfMemoryError as error:
            print("refused:", error)
        """,
        memory_gb=1.5,
    )
    assert result.returncode == 0, result.stderr
    assert "out of memory: the distance transform needs" in result.stdout, result.stdout


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs named pipes")
def test_fifos_and_devices_are_refused_naming_what_they_are(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(basepose.FileReadError, match="FIFO"):
        basepose.Robot.from_urdf(fifo, "tip")
    with pytest.raises(basepose.FileReadError, match="FIFO"):
        basepose.Costmap.from_ros_map(fifo)
    (tmp_path / "map.yaml").write_text(
        "image: pipe\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n"
    )
    with pytest.raises(basepose.FileReadError, match="pipe: it is a FIFO"):
        basepose.Costmap.from_ros_map(tmp_path / "map.yaml")
    with pytest.raises(basepose.FileReadError, match="a device"):
        basepose.Robot.from_urdf("/dev/zero", "tip")
    with pytest.raises(basepose.FileReadError, match="a directory"):
        basepose.Robot.from_urdf(tmp_path, "tip")


def test_urdf_leniency_is_gone() -> None:
    without_limit = TWO_LINKS.replace('<limit lower="-1" upper="1" effort="1" velocity="1"/>', "")
    with pytest.raises(basepose.UrdfError, match='joint "j" is revolute but has no <limit'):
        basepose.Robot.from_urdf(without_limit, "tip")
    twice = TWO_LINKS.replace('<link name="tip"/>', '<link name="tip"/><link name="tip"/>')
    with pytest.raises(basepose.UrdfError, match='two links named "tip"'):
        basepose.Robot.from_urdf(twice, "tip")


def test_ctrl_c_stops_a_long_batch_and_a_long_solve_promptly() -> None:
    """SIGINT during a batch of 200,000 unreachable targets (minutes of work) or one solve of 10^8
    iterations raises KeyboardInterrupt within seconds; before, the batch ran to its end."""
    result = run_isolated(
        """
        import os, signal, threading, time
        robot = basepose.Robot.from_urdf(basepose.shipped_urdf("amigo"), "amigo/grippoint_left")
        high = np.eye(4)
        high[:3, 3] = [0.5, 0.0, 1.9]  # above the arm's reach, within its height bounds: never converges
        calls = {
            "batch": lambda: basepose.solve_many(robot, np.repeat(high[None], 200_000, axis=0), threads=2),
            "solve": lambda: basepose.solve(
                robot, high, options=basepose.SolverOptions(max_iterations=10**8, max_restarts=0)
            ),
        }
        for name, call in calls.items():
            threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
            start = time.perf_counter()
            try:
                call()
                print(name, "finished")
            except KeyboardInterrupt:
                print(name, "interrupted after", round(time.perf_counter() - start, 1), "s")
        """,
        memory_gb=4.0,
    )
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert len(lines) == 2 and all("interrupted after" in line for line in lines), result.stdout
    assert all(float(line.split()[-2]) < 20.0 for line in lines), result.stdout


def test_a_progress_callback_that_raises_stops_the_batch_and_raises(amigo) -> None:
    targets = np.repeat(amigo.fk(amigo.mid_configuration())[None], 2000, axis=0)
    seen: list[int] = []

    def progress(done: int, total: int) -> None:
        seen.append(done)
        raise RuntimeError(f"stop at {done}/{total}")

    with pytest.raises(RuntimeError, match="stop at"):
        basepose.solve_many(amigo, targets, progress=progress)
    assert len(seen) == 1
    with pytest.raises(RuntimeError, match="stop at"):
        basepose.solve_many(amigo, targets[:3], progress=progress)  # the inline path of small batches


def test_arguments_of_the_wrong_type_are_input_errors_naming_them(amigo) -> None:
    target = amigo.fk(amigo.mid_configuration())
    cases = {
        r"max_iterations is 18446744073709551616, but must be an integer in 0..=100000000": lambda: (
            basepose.SolverOptions(max_iterations=2**64)
        ),
        r"max_iterations must be an integer, got 10.5 \(float\)": lambda: basepose.SolverOptions(
            max_iterations=10.5
        ),
        r"threads is 1180591620717411303424, but must be an integer in 1..=1024": lambda: basepose.solve_many(
            amigo, target[None], threads=2**70
        ),
        r"threads is -1, but must be an integer in 1..=1024": lambda: basepose.solve_many(
            amigo, target[None], threads=-1
        ),
        r"threads is 0, but must be an integer in 1..=1024": lambda: basepose.solve_many(
            amigo, target[None], threads=0
        ),
        r"robot must be a basepose.Robot, got 'amigo'": lambda: basepose.solve("amigo", target),
        r"costmap must be a basepose.Costmap or None, got 3": lambda: basepose.solve(
            amigo, target, costmap=3
        ),
        r"options must be a basepose.SolverOptions": lambda: basepose.solve(amigo, target, options={"dt": 1}),
        r"path_or_xml must be a path .* got bytes \(decode bytes first\)": lambda: basepose.Robot.from_urdf(
            b"<robot/>", "tip"
        ),
        r"weights must be one positive number per DoF \(a 1-D array\), got the single number 2$": lambda: (
            basepose.SolverOptions(weights=2.0)
        ),
        r"q must be an array of numbers, got None": lambda: amigo.fk(None),
    }
    for match, call in cases.items():
        with pytest.raises(basepose.InputError, match=match):
            call()


def test_huge_numbers_are_named_shortly(amigo) -> None:
    far = np.eye(4)
    far[0, 3] = 1e300
    with pytest.raises(basepose.InputError, match=r"it is 1\.000e300 m from the origin"):
        basepose.solve(amigo, far)
    q0 = amigo.mid_configuration()
    q0[4] = 1e300
    with pytest.raises(basepose.InputError) as info:
        basepose.solve(amigo, amigo.fk(amigo.mid_configuration()), q0)
    assert "1e300" in str(info.value) and len(str(info.value)) < 200, str(info.value)


#: Characters a terminal acts on: clear the screen, set the window title, carriage return, the
#: C1 control sequence introducer, next line, and the right-to-left override.
TERMINAL_CONTROLS = "\x1b[2J\x1b]0;owned\x07\r\x9b31m\x85\u202e"


def assert_no_controls(text: str) -> None:
    raw = sorted({c for c in text if not c.isprintable() and c != "\n"})
    assert not raw, f"raw {raw} in {text!r}"


@pytest.mark.filterwarnings("ignore:.*overlap whatever the chain does:basepose.BaseposeWarning")
def test_the_cli_prints_the_control_characters_of_user_given_text_escaped(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Link, joint and obstacle names from files, and paths, are printed with their control and
    format characters written as a repr writes them (``\\x1b``), in results and in errors."""
    from basepose import cli

    # XML allows C1 controls and format characters in names, not C0 ones.
    tip, joint = "amigo/grip\x9b2J\u202epoint", "torso\x85joint"
    text = basepose.shipped_urdf("amigo").read_text(encoding="utf-8")
    urdf = tmp_path / "amigo.urdf"
    urdf.write_text(text.replace("amigo/grippoint_left", tip).replace("torso_joint", joint), encoding="utf-8")
    obstacle = "table" + TERMINAL_CONTROLS
    scene = basepose.Scene()
    pose = np.eye(4)
    pose[:3, 3] = [1.0, 0.0, 0.35]
    scene.add_box(obstacle, [0.6, 1.2, 0.7], pose)
    scene_file = tmp_path / "table.yaml"
    scene.to_file(scene_file)
    target = ["0.95", "0.1", "0.8", "0", "0.70710678118654752", "0", "0.70710678118654752"]
    argv = ["solve", "--urdf", str(urdf), "--tip", tip, "--target", *target, "--scene", str(scene_file)]
    assert cli.main(argv) in (0, 1)
    out = capsys.readouterr().out
    assert_no_controls(out)
    assert "  amigo/grip\\x9b2J\\u202epoint " in out and "    torso\\x85joint " in out
    assert "table\\x1b[2J\\x1b]0;owned\\x07\\r\\x9b31m\\x85\\u202e" in out  # the closest pair
    assert cli.main([*argv, "--target", *target]) in (0, 1)  # two candidates
    out = capsys.readouterr().out
    assert_no_controls(out)
    assert "amigo/grip\\x9b2J\\u202epoint / target 1" in out
    # Errors that quote a path.
    folder = tmp_path / ("views" + TERMINAL_CONTROLS)
    assert cli.main([*argv, "--view", str(folder / "v.html")]) == 2
    err = capsys.readouterr().err
    assert_no_controls(err)
    assert err.startswith("basepose: --view ") and "views\\x1b[2J" in err
    assert cli.main([*argv[:-1], str(folder / "missing.yaml")]) == 2
    err = capsys.readouterr().err
    assert_no_controls(err)
    assert "views\\x1b[2J" in err
    # basepose batch's report of its map and its file.
    out_file = tmp_path / ("r" + TERMINAL_CONTROLS + ".npz")
    batch = ["batch", "--urdf", str(urdf), "--tip", tip, "--spacing", "1", "--heights", "0.8"]
    assert cli.main([*batch, "--out", str(out_file)]) == 0
    out = capsys.readouterr().out
    assert_no_controls(out)
    assert "r\\x1b[2J" in out and out_file.is_file()


def run_cli(*args: str, stdin: int | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "basepose.cli", *args], capture_output=True, text=True, timeout=120
    )


def test_cli_errors_never_show_a_traceback(tmp_path: Path) -> None:
    urdf = str(basepose.shipped_urdf("amigo"))
    target = ["1.5", "0", "0.8", "0", "0", "0", "1"]
    # Repeated --free accumulates: x and yaw free, as one --free x yaw.
    both = run_cli(
        "solve",
        "--urdf",
        urdf,
        "--tip",
        "amigo/grippoint_left",
        "--target",
        *target,
        "--free",
        "x",
        "--free",
        "yaw",
        "--json",
    )
    once = run_cli(
        "solve",
        "--urdf",
        urdf,
        "--tip",
        "amigo/grippoint_left",
        "--target",
        *target,
        "--free",
        "x",
        "yaw",
        "--json",
    )
    assert both.returncode == 0 and json.loads(both.stdout)["q"] == json.loads(once.stdout)["q"]
    only_yaw = run_cli(
        "solve",
        "--urdf",
        urdf,
        "--tip",
        "amigo/grippoint_left",
        "--target",
        *target,
        "--free",
        "yaw",
        "--json",
    )
    assert json.loads(only_yaw.stdout)["q"] != json.loads(both.stdout)["q"]
    # A directory and a FIFO as --urdf say what they are.
    directory = run_cli("solve", "--urdf", str(tmp_path), "--tip", "x", "--target", *target)
    assert directory.returncode == 2 and "it is a directory" in directory.stderr
    assert "Traceback" not in directory.stderr
    # An --out that cannot be a folder.
    bad_out = run_cli("reproduce", "--out", "/etc/passwd/x")
    assert bad_out.returncode == 2 and bad_out.stderr.startswith("basepose: "), bad_out.stderr
    assert "Traceback" not in bad_out.stderr
    # A reader that goes away (`| head -c 10`).
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "basepose.cli",
            "solve",
            "--urdf",
            urdf,
            "--tip",
            "amigo/grippoint_left",
            "--target",
            *target,
            "--json",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert process.stdout is not None and process.stderr is not None
    process.stdout.close()  # nobody reads: the first write meets a closed pipe
    with process.stderr:
        stderr = process.stderr.read()
    assert process.wait(timeout=60) == 2, stderr
    assert "Traceback" not in stderr and "basepose: the output pipe was closed" in stderr
