"""The 3-D pages in a real browser: headless Chromium opens them, off line, without errors."""

from __future__ import annotations

import html
import io
import json
import os
import re

import numpy as np
import pytest
from _browser import CHROMIUM, Browser
from PIL import Image

import dynsim
from dynsim.evaluation.compare import compare
from dynsim.evaluation.report import write_report
from dynsim.geometry.animation import animation_html
from dynsim.geometry.pages import report_page
from dynsim.specs.task import parse_task

browser = pytest.mark.skipif(CHROMIUM is None and not os.environ.get("CI"),
                             reason="chromium is not installed (CI must run these)")

CANVAS = "JSON.stringify(document.querySelector('#meshcat-pane canvas').getBoundingClientRect())"


def canvas_pixels(page) -> np.ndarray:
    """The screenshot's pixels inside the viewer's canvas, (h, w, 3)."""
    rect = json.loads(page.values["canvas"])
    image = np.asarray(Image.open(io.BytesIO(page.screenshot)).convert("RGB"), dtype=float)
    top, left = int(rect["top"]) + 1, int(rect["left"])
    return image[top:top + int(rect["height"]) - 2, left:left + int(rect["width"])]


def drawn_scene(pixels: np.ndarray) -> tuple[float, float]:
    """(fraction of sky-blue pixels, fraction of others): the background and the objects."""
    r, b = pixels[..., 0], pixels[..., 2]
    sky = (b - r > 60) & (b > 120)
    return float(sky.mean()), float((~sky).mean())


@pytest.fixture(scope="module")
def report(tmp_path_factory, robot_by_name):
    """`compare` on the default task for the UR5, with figures and 3-D views."""
    result = compare("default", [robot_by_name("ur5")])
    return result, write_report(result, tmp_path_factory.mktemp("views") / "out")


@browser
def test_pages_open_in_a_browser(report):
    result, out = report
    animation = out / "robots" / "ur5" / "animation.html"
    assert not re.search(r"<script src=|<link |src=\"http", animation.read_text())
    with Browser() as chromium:
        view = chromium.open(animation, {
            "canvas": CANVAS, "duration": "viewer.animator.duration",
            "clips": "viewer.animator.actions.length",
            "slider": "viewer.animator.time_scrubber !== null"})
        page = chromium.open(out / "report.html", {
            "images": "Array.from(document.images).map(i => i.naturalWidth)",
            "links": "Array.from(document.links).map(a => a.getAttribute('href'))"})
    assert view.errors == [] and page.errors == []
    assert view.values["duration"] == pytest.approx(result.evaluations[0].motion.duration,
                                                    abs=1 / 30)
    assert view.values["clips"] >= 7 and view.values["slider"]  # links + payload, scrubber
    sky, objects = drawn_scene(canvas_pixels(view))
    assert sky > 0.2 and objects > 0.05  # WebGL drew the background and the cell
    assert len(page.values["images"]) == 4 and all(w > 0 for w in page.values["images"])
    assert page.values["links"] == ["robots/ur5/animation.html"]


def test_user_text_reaches_the_page_escaped(tmp_path, robot_by_name):
    robot = robot_by_name("puma560")
    task = parse_task({"name": "<b>cell</b>", "description": "<script>alert(1)</script> & co",
                       "speed_m_s": 0.5, "accel_m_s2": 2.0,
                       "waypoints": [{"position_m": [0.5, -0.2, 0.3], "rpy_deg": [180, 0, 0]},
                                     {"position_m": [0.5, 0.2, 0.3], "rpy_deg": [180, 0, 0]}],
                       "obstacles": [{"name": "<i>box</i>", "box_m": [0.1, 0.1, 0.1],
                                      "position_m": [1.0, 0, 0]}]}, "t.yaml")
    text = animation_html(robot, dynsim.plan(robot, task), task)
    assert "<script>alert(1)" not in text and "<b>cell" not in text
    assert html.escape("<script>alert(1)</script> & co") in text
    assert html.escape("puma560 on <b>cell</b>") in text


def test_the_report_page_escapes_its_text():
    users = [f"<u{k}>&" for k in range(8)]  # a title, a paragraph, cells, a caption, ...
    text = report_page(users[0], [users[1]], [users[2]], [[users[3], 1.5]],
                       [(users[4], b"\x89PNG")], [(users[5], 'a"b.html')], [users[6]],
                       [users[7]])
    for raw in users:
        assert raw not in text and html.escape(raw) in text
    assert 'href="a&quot;b.html"' in text and "data:image/png;base64,iVBORw==" in text


def test_the_mesh_cache_gives_the_same_meshes_and_survives_corruption(tmp_path, monkeypatch,
                                                                       robot_by_name):
    from dynsim.geometry import animation

    robot = robot_by_name("ur5")
    task = dynsim.load_task("default")
    monkeypatch.setenv("DYNSIM_CACHE", str(tmp_path))
    animation._mesh_file.cache_clear()
    animation_html(robot, dynsim.plan(robot, task), task)  # reads the mesh files, stores them
    stored = sorted((tmp_path / "meshes").glob("*.npz"))
    assert len(stored) >= 6  # one per mesh file of the UR5's links
    files = sorted(str(p) for p in (robot.urdf_path.parents[1] / "meshes" / "ur5").rglob(
        "*.dae"))[:3]  # three of the UR5's own, stored above
    fresh = {path: animation._read_mesh_file(path) for path in files}  # from the files

    def check():  # what _mesh_file gives (from the cache) is what the files give
        animation._mesh_file.cache_clear()
        for path in files:
            got = animation._mesh_file(path)
            assert len(got) == len(fresh[path])
            for (m, c), (m0, c0) in zip(got, fresh[path], strict=True):
                assert np.array_equal(m.vertices, m0.vertices) and c == c0
                assert np.array_equal(m.faces, m0.faces)

    with monkeypatch.context() as m:  # from the cache alone: the files are not read
        m.setattr(animation, "_read_mesh_file", lambda path: pytest.fail(f"read {path}"))
        check()
    for entry in stored:
        entry.write_bytes(b"not a zip")  # corrupt entries are read again from their files
    check()
    assert sorted((tmp_path / "meshes").glob("*.npz")) == stored  # the same entries ...
    assert sum(p.read_bytes()[:2] == b"PK" for p in stored) == len(files)  # ... stored again
    animation._mesh_file.cache_clear()


def test_the_animation_moves_the_payload_with_the_flange(monkeypatch, robot_by_name):
    import umsgpack

    from dynsim.geometry import animation

    robot, task = robot_by_name("ur5"), dynsim.load_task("default")
    motion = dynsim.plan(robot, task)
    sent = {}
    monkeypatch.setattr(animation, "viewer_page",
                        lambda title, text, facts, commands: sent.setdefault("c", commands))
    animation.animation_html(robot, motion, task)
    clips = next(c for c in map(umsgpack.unpackb, sent["c"]) if c["type"] == "set_animation")
    clip = next(a["clip"] for a in clips["animations"] if a["path"].endswith("robot/payload"))
    tracks = {t["name"]: [k["value"] for k in t["keys"]] for t in clip["tracks"]}
    frames = np.arange(len(tracks[".position"])) / animation.FPS
    q = np.column_stack([np.interp(frames, motion.t, motion.q[:, j]) for j in range(6)])
    flange = motion.base @ robot.forward_kinematics(q)  # the hand path's FK, in the cell
    x, y, z, w = np.array(tracks[".quaternion"]).T  # three.js order
    rot = np.stack([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]).transpose(2, 0, 1)
    assert len(frames) > 100
    assert np.abs(np.array(tracks[".position"]) - flange[:, :3, 3]).max() < 1e-9
    assert np.abs(rot - flange[:, :3, :3]).max() < 1e-9


def test_the_page_commands_are_the_bytes_meshcat_packs(monkeypatch, robot_by_name):
    """The page's drawing commands are packed by msgpack's C extension: byte for byte what
    meshcat's own packer (umsgpack) gives, meshes (typed arrays) and the animation too."""
    import umsgpack

    from dynsim.geometry import animation

    commands = []

    class Keeping(animation._Recorder):
        def send(self, command):
            commands.append(command.lower())
            super().send(command)

    robot, task = robot_by_name("ur5"), dynsim.load_task("default")
    sent = {}
    monkeypatch.setattr(animation, "_Recorder", Keeping)
    monkeypatch.setattr(animation, "viewer_page",
                        lambda title, text, facts, packed: sent.setdefault("c", packed))
    animation.animation_html(robot, dynsim.plan(robot, task), task)
    assert sent["c"] == [umsgpack.packb(c) for c in commands]
    kinds = {c["type"] for c in commands}
    assert {"set_object", "set_transform", "set_animation"} <= kinds
    assert any(isinstance(v, umsgpack.Ext) for c in commands for v in _leaves(c))  # meshes


def _leaves(value):
    if isinstance(value, dict):
        for v in value.values():
            yield from _leaves(v)
    elif isinstance(value, list):
        for v in value:
            yield from _leaves(v)
    else:
        yield value
