"""report.html: self-contained, escaped, drawn where the robot went; and what headless Chromium shows of it.

The Chromium test keeps its report and screenshot in ``out/test-artifacts/report/`` (gitignored;
``MEIA_TEST_ARTIFACTS`` moves the parent folder). It fails, never skips, when Chromium is missing:
``make test`` installs the Debian package ``chromium`` (``scripts/setup.sh test``).
"""

from __future__ import annotations

import base64
import io
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from meia.errors import BadInput
from meia.eval.report import ROUND_COLOURS, plan_meta, world_to_pixel, write_html

REPO = Path(__file__).resolve().parents[2]
HOSTILE = '<script>alert("x")</script><img src="http://example.invalid/x.png">'
ROBOT_SAYS = "Welcome! Please follow me to table_6 by the window."
GUEST_SAYS = "Could we get two cappuccinos, please? It's a bit cold in here."
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--hide-scrollbars", "--force-device-scale-factor=1"]


def _frames(out_dir: Path, stem: str) -> list[str]:
    """A head-camera-like view (analytic RGB-D of a box) saved with the simulator's PNG writer."""
    from meia.perception.synthetic import box, render
    from meia.sim.render import save_observation

    obs = render([box(5, (4.0, 4.0, 0.4), (0.8, 0.8, 0.8))], (2.0, 4.0), 0.0)
    return save_observation(obs, out_dir, stem)


def _records(out_dir: Path) -> tuple[dict, list[dict]]:
    """Two rounds in the pipeline's record format: one served, one failed (hostile text, bad frames)."""
    f1 = _frames(out_dir, "r001_seat_head")
    f2 = _frames(out_dir, "r002_need_head")[:1]
    base = {"split": "train", "seconds": 41.5, "model_calls": 0, "tokens": 0}
    r1 = {**base, "round": 1, "id": "r001", "success": True, "group": ["guest_1", "guest_2"], "wish": "window",
          "table": "table_6", "seated_ok": True, "needs_met": 2, "needs_total": 2, "questions_correct": 1,
          "questions_total": 1, "anomalies_handled": 1, "anomalies_total": 1, "failures": [], "path_m": 23.4,
          "dialogue": [{"speaker": "robot", "text": ROBOT_SAYS, "t": 3.0},
                       {"speaker": "guest_1", "text": GUEST_SAYS, "t": 20.5},
                       {"speaker": "robot", "text": "Two cappuccinos and a warmer room. Coming up.", "t": 22.0},
                       {"speaker": "guest_2", "text": "Where can I charge my phone?", "t": 30.0},
                       {"speaker": "robot", "text": "The phone charger is on the bar, 6.1 m ahead of you.", "t": 31.0}],
          "plans": [{"request": "two cappuccinos to table_6",
                     "steps": [{"skill": "navigate", "args": {"target": "coffee_machine"}, "ok": True, "reason": None},
                               {"skill": "make_coffee", "args": {"kind": "cappuccino"}, "ok": True, "reason": None},
                               {"skill": "place", "args": {"table": "table_6"}, "ok": True, "reason": None}]}],
          "trajectory": [[2.0, 0.8], [2.0, 3.0], [6.5, 4.7], [7.2, 6.4], [3.0, 11.9], [7.5, 6.4]],
          "guests_xy": [["guest_1", 8.5, 7.3], ["guest_2", 9.3, 6.4]], "frames": f1,
          "answers": [{"question": {"guest": 1, "kind": "where", "text": "Where can I charge my phone?"},
                       "answer": {"text": "The phone charger is on the bar.", "target": "phone_charger"},
                       "asker": "guest_2", "error": None}],
          "notes": ["waiting spot: near the door, clear of the tables"]}
    r2 = {**base, "round": 2, "id": "r002", "success": False, "group": ["guest_3"], "wish": None, "table": "table_1",
          "seated_ok": True, "needs_met": 0, "needs_total": 1, "questions_correct": 0, "questions_total": 0,
          "anomalies_handled": 0, "anomalies_total": 0, "path_m": 9.8, "failures": ["need n2 not met: " + HOSTILE],
          "dialogue": [{"speaker": "guest_3", "text": HOSTILE, "t": 5.0},
                       {"speaker": "robot", "text": "Sorry, what would you like?", "t": 6.0}],
          "plans": [{"request": HOSTILE, "steps": [{"skill": "navigate", "args": {"target": "bar"}, "ok": False,
                                                   "reason": "path blocked <b>by</b> a chair"}],
                     "error": "gave up after 2 re-plans"}],
          "trajectory": [[2.0, 0.8], [3.0, 2.2], "not a point", [4.0, 2.2]],
          "guests_xy": [["guest_3", 4.5, 2.3]], "frames": f2 + ["r002_gone_rgb.png", "../../etc/passwd"]}
    summary = {"benchmark": "pipeline-v1", "model": "builtin", "rounds": 2, "esr": 0.5, "split": "train"}
    return summary, [r1, r2]


@pytest.fixture(scope="module")
def small_plan(tmp_path_factory):
    """A real floor plan from the image memory: three analytic views of boxes fused, saved labelled."""
    from meia.perception.image_memory import EnvironmentalImageMemory
    from meia.perception.synthetic import box, render

    eim = EnvironmentalImageMemory(bounds=(0.0, 10.0, 0.0, 8.0))
    boxes = [box(1, (4.5, 3.0, 0.4), (1.0, 1.0, 0.8), (40, 160, 40)), box(2, (6.0, 5.0, 0.4), (0.8, 0.8, 0.8))]
    for xy, yaw in (((2.0, 3.0), 0.0), ((8.0, 4.0), np.pi), ((5.0, 1.0), np.pi / 2)):
        eim.update(render(boxes, xy, yaw))
    d = tmp_path_factory.mktemp("plan")
    plan = eim.save_labeled_floor_plan(d / "floor_plan_labeled.png",
                                       [{"id": 1, "name": "table_1", "position": (4.5, 3.0, 0.8)}], scale=2)
    return eim, plan


def _data_uris(text: str) -> list[tuple[str, str]]:
    """(tag, uri) of every src= / href= in the page."""
    return re.findall(r'<(\w+)[^>]*?\s(?:src|href)="([^"]*)"', text)


def _png(uri: str) -> Image.Image:
    assert uri.startswith("data:image/png;base64,"), uri[:60]
    img = Image.open(io.BytesIO(base64.b64decode(uri.split(",", 1)[1], validate=True)))
    img.load()
    assert img.format == "PNG"
    return img


def test_plan_meta_maps_world_to_the_pixels_the_memory_draws_at(small_plan, tmp_path):
    eim, plan = small_plan
    meta = plan_meta(eim)
    assert meta["image_size"] == list(Image.open(plan).size)
    xy = np.array([[4.5, 3.0], [0.0, 0.0], [9.2, 7.7]])
    assert np.allclose(world_to_pixel(meta, xy), eim.world_to_image(xy, 2))
    w, h = meta["image_size"]
    assert np.allclose(world_to_pixel(meta, xy, (w // 2, h // 2)), eim.world_to_image(xy, 1))  # floor_plan.png
    from meia.perception.memory import MultimodalMemory

    mem = MultimodalMemory(image=eim)
    mem.save(tmp_path)
    assert plan_meta(mem) == meta == plan_meta(tmp_path) == plan_meta(tmp_path / "memory.json")
    with pytest.raises(BadInput):
        plan_meta(tmp_path / "nowhere")
    with pytest.raises(BadInput):
        plan_meta(42)


def test_report_is_self_contained_escaped_and_draws_the_path(small_plan, tmp_path):
    eim, plan = small_plan
    summary, rounds = _records(tmp_path)
    page = write_html(tmp_path, summary, rounds, plan, plan_meta(eim)).read_text()
    # self-contained: every resource is inline, the only links are anchors in the page
    refs = _data_uris(page)
    assert refs and all(u.startswith("data:image/png;base64,") or u.startswith("#") for _, u in refs), refs
    assert "<script" not in page and "<link" not in page and "url(" not in page
    pngs = [_png(u) for t, u in refs if u.startswith("data:")]
    assert pngs[0].size == Image.open(plan).size  # the floor plan, embedded once
    assert page.count("data:image/png") == 1 + 3 + 1  # the plan, round 1's three frames, round 2's one
    assert page.count('<use href="#floorplan"/>') == 2  # the rounds' plans re-use it
    # untrusted text is escaped everywhere it appears (dialogue, failures, plan request)
    assert page.count("&lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt;") >= 3
    assert "path blocked &lt;b&gt;by&lt;/b&gt; a chair" in page and "plan error: gave up after 2 re-plans" in page
    assert "<td>phone_charger</td>" in page and "waiting spot: near the door" in page
    # transcript, the model said honestly, metrics beside the paper's
    assert ROBOT_SAYS in page and "It&#x27;s a bit cold in here." in page
    assert 'class="msg robot"' in page and 'class="msg guest"' in page
    assert "the built-in offline reasoner" in page and "<code>builtin</code>" in page
    assert "50%" in page and "paper (GPT-4V): 95%" in page
    # frames that cannot be shown are visible notes
    assert "frame not shown: file missing</div><figcaption>r002_gone_rgb.png" in page
    assert "frame not shown: outside the output folder" in page
    assert "1 trajectory point(s) were not finite x, y" in page
    # the path is drawn where the memory puts those world points
    first = re.search(r'<polyline points="([^"]+)"[^>]*stroke="' + ROUND_COLOURS[0], page).group(1).split()
    got = np.array([[float(v) for v in p.split(",")] for p in first])
    assert np.allclose(got, eim.world_to_image(np.array(rounds[0]["trajectory"]), 2), atol=0.06)
    assert page.count('class="guest"') == 2 * 3  # overview + each round's own plan


def test_report_bad_inputs_are_bad_input(small_plan, tmp_path):
    eim, plan = small_plan
    meta = plan_meta(eim)
    summary, rounds = _records(tmp_path)
    with pytest.raises(BadInput, match="floor plan not found"):
        write_html(tmp_path, summary, rounds, tmp_path / "nope.png", meta)
    (tmp_path / "junk.png").write_text("not an image")
    with pytest.raises(BadInput, match="cannot read floor plan"):
        write_html(tmp_path, summary, rounds, tmp_path / "junk.png", meta)
    with pytest.raises(BadInput, match="plan_meta needs bounds"):
        write_html(tmp_path, summary, rounds, plan, {"bounds": [1, 0, 0, 1], "image_size": [10, 10]})
    with pytest.raises(BadInput, match="not the same memory"):
        write_html(tmp_path, summary, rounds, plan, {**meta, "image_size": [100, 900]})
    with pytest.raises(BadInput, match="list of round records"):
        write_html(tmp_path, summary, [1, 2], plan, meta)


@pytest.fixture(scope="session")
def chromium() -> str:
    """The headless browser; fails (before any slow fixture) when it is missing."""
    exe = os.environ.get("MEIA_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
    if not os.access(exe, os.X_OK):
        pytest.fail("headless Chromium not found (looked for $MEIA_CHROMIUM, chromium on PATH, /usr/bin/chromium): "
                    "`make test` installs the Debian package chromium as root (scripts/setup.sh test), "
                    "or run `sudo apt-get install chromium`")
    return exe


def _run_chromium(exe: str, profile: Path, *args: str) -> subprocess.CompletedProcess:
    cmd = [exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=180)


def _colour_pixels(img: np.ndarray, rgb, tol: int = 6) -> int:
    return int((np.abs(img.astype(int) - np.array(rgb)).max(axis=2) <= tol).sum())


def test_chromium_shows_the_floor_plan_and_the_transcript(chromium, explored, tmp_path):
    """The real explored cafe's floor plan, two rounds drawn on it, rendered by headless Chromium."""
    exe = chromium
    memory = explored[0]
    art = Path(os.environ.get("MEIA_TEST_ARTIFACTS") or REPO / "out" / "test-artifacts") / "report"
    shutil.rmtree(art, ignore_errors=True)
    art.mkdir(parents=True)
    memory.image.save_labeled_floor_plan(art / "floor_plan_labeled.png", memory.landmarks())
    summary, rounds = _records(art)
    report = write_html(art, summary, rounds, art / "floor_plan_labeled.png", plan_meta(memory))
    shot = art / "report_screenshot.png"
    url = report.resolve().as_uri()
    res = _run_chromium(exe, tmp_path / "profile-shot", f"--screenshot={shot}", "--window-size=1200,4200", url)
    assert res.returncode == 0 and shot.is_file(), f"chromium screenshot failed ({res.returncode}): {res.stderr[-800:]}"
    dom = _run_chromium(exe, tmp_path / "profile-dom", "--dump-dom", url)
    assert dom.returncode == 0 and "<main>" in dom.stdout, f"chromium --dump-dom failed: {dom.stderr[-800:]}"
    (art / "report_dom.html").write_text(dom.stdout)

    # the DOM as Chromium parsed it: the transcript's text, no script, every image an inline PNG
    text = dom.stdout
    assert ROBOT_SAYS in text and "It's a bit cold in here." in text.replace("&#x27;", "'").replace("&#39;", "'")
    assert "<script" not in text and "example.invalid" not in re.sub(r"&lt;.*?&gt;", "", text)
    imgs = re.findall(r"<img\b[^>]*>", text)
    assert len(imgs) == 4, imgs
    for tag in imgs:
        _png(re.search(r'src="([^"]+)"', tag).group(1))
    plan_uri = re.search(r'<image id="floorplan" href="([^"]+)"', text).group(1)
    assert _png(plan_uri).size == tuple(plan_meta(memory)["image_size"])
    assert text.count("frame not shown:") == 2

    # the screenshot: not blank, the floor plan's unseen grey and the robot's path colour in it,
    # the robot's chat bubbles and a failed round's badge
    img = np.asarray(Image.open(shot).convert("RGB"))
    assert img.shape[:2] == (4200, 1200)
    packed = (img[..., 0].astype(np.int32) << 16) | (img[..., 1].astype(np.int32) << 8) | img[..., 2]
    assert img.std() > 20 and len(np.unique(packed)) > 500, "screenshot looks blank"
    # the plan's commonest colour (its floor): shown by the overview (at most 900 px wide, about the PNG's
    # size) and again by each round's own plan (the PNG re-used through <use>), so well over one PNG's worth
    plan = np.asarray(Image.open(art / "floor_plan_labeled.png").convert("RGB")).reshape(-1, 3)
    cols, counts = np.unique(plan, axis=0, return_counts=True)
    floor, n_floor = cols[counts.argmax()], counts.max()
    seen = _colour_pixels(img, floor, tol=2)
    assert seen > 1.2 * n_floor, f"floor plan not visible enough: {seen} floor pixels, the PNG has {n_floor}"
    path_rgb = tuple(int(ROUND_COLOURS[0][i:i + 2], 16) for i in (1, 3, 5))
    assert _colour_pixels(img, path_rgb, tol=10) > 500, "robot trajectory not visible"
    assert _colour_pixels(img, (0x2F, 0x6F, 0xDB), tol=4) > 2_000, "robot chat bubbles not visible"
    assert _colour_pixels(img, (0xC0, 0x26, 0x2D), tol=4) > 200, "failure marks not visible"
    (art / "report_inputs.json").write_text(json.dumps({"summary": summary, "rounds": rounds}, indent=1))
