"""Tracking (identities, velocity, appear/disappear) and the `redarm vision` commands on rendered data."""
import json

import cv2
import numpy as np
import pytest

from redarm.vision.calibration import THESIS_WORLD_MM
from redarm.vision.render import BLUE_BGR, Look, Square, close_camera, render, write_video
from redarm.vision.tracking import Tracker


class _O:
    def __init__(self, x, y, side=31.0):
        self.x_mm, self.y_mm, self.side_mm = x, y, side


def test_tracker_velocity_and_events():
    tr = Tracker(max_missed=1)
    ev = tr.update([_O(300, 0)], 0.0)
    assert [e["event"] for e in ev] == ["appear"]
    for k in range(1, 6):
        assert tr.update([_O(300, 10 * k)], 0.1 * k) == []
    t = tr.visible()[0]
    assert t.id == 1 and abs(t.vy_mm_s - 100) < 1e-6 and abs(t.vx_mm_s) < 1e-6
    tr.update([_O(100, -200)], 0.6)  # outside the gate: a new obstacle, the old one missed once
    assert len(tr.tracks) == 2 and len(tr.squares()) == 2 and len(tr.visible()) == 1
    ev = tr.update([_O(100, -200)], 0.7)
    assert [(e["event"], e["id"]) for e in ev] == [("disappear", 1)]


@pytest.fixture
def scene(tmp_path):
    cam = close_camera()
    cal = tmp_path / "cal.json"
    path = [(250 + 4 * k, -60 + 8 * k) for k in range(12)]
    frames = [render(cam, [Square(x, y, 31), Square(150, 250, 40, BLUE_BGR)], Look(noise_sigma=4, blur_px=0.8, seed=k))
              for k, (x, y) in enumerate(path)]
    frames += [render(cam, [Square(150, 250, 40, BLUE_BGR)], Look(noise_sigma=4, seed=99))] * 4  # it leaves
    return cam, cal, path, frames


def test_calibrate_from_images_then_locate(cli, scene, tmp_path):
    cam, cal, path, frames = scene
    shots = []
    for i, (x, y) in enumerate(THESIS_WORLD_MM):
        p = tmp_path / f"corner{i}.png"
        cv2.imwrite(str(p), render(cam, [Square(x, y, 31)], Look(noise_sigma=3, seed=i)))
        shots.append(p)
    code, doc, _, err = cli("vision", "calibrate", "--from-images", *shots, "-o", cal, "--json")
    assert code == 0, err
    assert np.abs(np.array(doc["image_points"]) - cam.image_points()).max() < 1.0  # px
    img = tmp_path / "one.png"
    cv2.imwrite(str(img), frames[3])
    code, doc, _, err = cli("vision", "locate", img, "--calib", cal, "--json", "--save-annotated", tmp_path / "a.png")
    assert code == 0, err
    (o,) = doc["obstacles"]
    assert np.hypot(o["x_mm"] - path[3][0], o["y_mm"] - path[3][1]) < 3.0
    assert cv2.imread(str(tmp_path / "a.png")).shape[0] == frames[3].shape[0]


def test_track_video_and_images(cli, scene, tmp_path):
    cam, cal, path, frames = scene
    from redarm.vision.calibration import Calibration
    Calibration(cam.image_points(), THESIS_WORLD_MM).save(cal)
    video = tmp_path / "run.avi"
    write_video(video, frames, fps=10)
    code, _, out, err = cli("vision", "track", "--video", video, "--calib", cal, "--save-annotated", tmp_path / "ann")
    assert code == 0, err
    recs = [json.loads(l) for l in out.splitlines()]
    assert len(recs) == len(frames) and len(list((tmp_path / "ann").glob("*.png"))) == len(frames)
    assert recs[0]["events"][0]["event"] == "appear"
    mid = recs[6]["obstacles"][0]
    assert abs(mid["vx_mm_s"] - 40) < 8 and abs(mid["vy_mm_s"] - 80) < 8  # 4 and 8 mm per 0.1 s frame
    for rec, (x, y) in zip(recs, path):
        o = rec["obstacles"][0]  # MJPG compression on top of noise and blur: still within 3 mm
        assert np.hypot(o["x_mm"] - x, o["y_mm"] - y) < 3.0
    assert any(e["event"] == "disappear" for r in recs[12:] for e in r["events"])
    folder = tmp_path / "imgs"
    folder.mkdir()
    for i, f in enumerate(frames[:3]):
        cv2.imwrite(str(folder / f"{i:03d}.png"), f)
    code, _, out, err = cli("vision", "track", "--images", folder, "--calib", cal, "--fps", "10")
    assert code == 0 and [json.loads(l)["t_s"] for l in out.splitlines()] == [0.0, 0.1, 0.2]


@pytest.mark.parametrize("argv, why", [
    (["vision", "track", "--camera", "7", "--calib", "thesis"], "no camera"),
    (["vision", "track", "--video", "/nonexistent.avi", "--calib", "thesis"], "no video"),
    (["vision", "track", "--calib", "thesis"], "exactly one"),
    (["vision", "locate", "/nonexistent.png", "--calib", "thesis"], "cannot read"),
    (["vision", "calibrate", "--points", "0,0", "100,100", "200,200", "300,0", "-o", "/tmp/x.json"], "collinear"),
    (["vision", "locate", "/nonexistent.png"], "calibration is needed"),
])
def test_bad_input_is_one_line(cli, argv, why, tmp_path):
    code, _, out, err = cli(*argv)
    assert code == 2 and why in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_unreadable_video_and_empty_folder(cli, tmp_path):
    bad = tmp_path / "bad.avi"
    bad.write_bytes(b"not a video at all" * 100)
    code, _, _, err = cli("vision", "track", "--video", bad, "--calib", "thesis")
    assert code == 2 and "video" in err and len(err.strip().splitlines()) == 1
    (tmp_path / "empty").mkdir()
    code, _, _, err = cli("vision", "track", "--images", tmp_path / "empty", "--calib", "thesis")
    assert code == 2 and "no images" in err


def test_show_without_a_gui_says_so(cli, tmp_path):
    cv2.imwrite(str(tmp_path / "a.png"), render(close_camera(), [Square(300, 0)]))
    code, _, out, err = cli("vision", "track", "--images", tmp_path, "--calib", "thesis", "--show")
    if code == 0:
        pytest.skip("this OpenCV has a GUI")
    assert code == 2 and "--show needs" in err and out == ""
