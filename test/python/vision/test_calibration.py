"""The thesis's calibration (ch. 4): eq. 4.4-4.5 against its published correspondences, and bad calibrations."""
import json

import numpy as np
import pytest

from redarm.errors import InputError
from redarm.vision.calibration import (THESIS_IMAGE_PX, THESIS_WORLD_MM, Calibration, load_calibration,
                                       thesis_calibration)

# Fig. 4.19: obstacle on the table (m) -> its centre in the 500 x 800 top view (px)
PUBLISHED = [((0.34, 0.0), (157, 403)), ((0.29, 0.02), (203, 380)),
             ((0.27, 0.11), (221, 288)), ((0.35, -0.10), (148, 505))]


def test_eq_4_4_4_5_is_the_thesis_formula():
    cal = thesis_calibration()
    uv = np.array([[157, 403], [0, 400], [500, 0], [37.5, 612.25]])
    x = (500.0 - uv[:, 0]) / 500 * 0.5 * 1000
    y = (400.0 - uv[:, 1]) / 400 * 0.4 * 1000
    assert np.allclose(cal.top_to_world(uv), np.stack([x, y], 1), atol=1e-9)
    assert np.allclose(cal.world_to_top(np.stack([x, y], 1)), uv, atol=1e-9)


def test_published_correspondences_and_their_honest_tolerance():
    """The published table positions are given to 0.01 m; the image points to the pixel (1 px = 1 mm
    in this top view). Eq. 4.4-4.5 gives residuals of up to 9 mm (point 3, x: 279 mm printed as
    0.27 m), more than rounding to 0.01 m (5 mm) allows: the thesis truncated toward zero. With
    truncation all eight published numbers come back exactly; so the honest tolerance is the
    truncation step, 10 mm, not a few mm."""
    cal = thesis_calibration()
    world_mm = np.array([w for w, _ in PUBLISHED]) * 1000
    got_mm = cal.top_to_world([t for _, t in PUBLISHED])
    residual = got_mm - world_mm
    assert np.allclose(np.abs(residual), [[3, 3], [7, 0], [9, 2], [2, 5]], atol=1e-9)
    assert np.all(np.abs(residual) < 10.0)  # below the 0.01 m truncation step, every coordinate
    truncated_m = np.trunc(np.round(got_mm, 6) / 10) / 100
    assert np.array_equal(truncated_m, np.array([w for w, _ in PUBLISHED]))
    rounded_m = np.round(got_mm / 10) / 100
    assert not np.array_equal(rounded_m, np.array([w for w, _ in PUBLISHED]))  # rounding does not explain them


def test_calibration_corners_map_to_the_world_points():
    cal = thesis_calibration()
    top = cal.image_to_top(THESIS_IMAGE_PX)
    assert np.allclose(top, [(0, 0), (499, 0), (499, 799), (0, 799)], atol=1e-3)
    # the thesis divides by 500 and 800 but puts its corners at 499 and 799: 1 mm short at the far side
    err = cal.image_to_world(THESIS_IMAGE_PX) - np.array(THESIS_WORLD_MM)
    assert np.abs(err).max() == pytest.approx(1.0, abs=1e-3)
    assert np.allclose(cal.world_to_image(cal.image_to_world(THESIS_IMAGE_PX)), THESIS_IMAGE_PX, atol=1e-6)


@pytest.mark.parametrize("pts, why", [
    ([(0, 0), (0, 0), (100, 100), (0, 100)], "coincide"),
    ([(0, 0), (100, 100), (200, 200), (300, 0)], "collinear"),
    ([(0, 0), (100, 100), (100, 0), (0, 100)], "convex"),
    ([(0, 0), (1, 0), (1, float("nan")), (0, 1)], "finite"),
    ([(0, 0), (1, 0)], "four"),
])
def test_degenerate_image_points_are_refused(pts, why):
    with pytest.raises(InputError, match=why):
        Calibration(pts, THESIS_WORLD_MM)


def test_world_points_must_be_a_rectangle():
    with pytest.raises(InputError, match="rectangle"):
        Calibration(THESIS_IMAGE_PX, [(500, 400), (0, 400), (0, -400), (600, -300)])


def test_file_round_trip_and_bad_files(tmp_path):
    p = tmp_path / "cal.json"
    thesis_calibration().save(p)
    doc = json.loads(p.read_text())
    assert doc["image_points"] == [list(v) for v in THESIS_IMAGE_PX] and len(doc["world_points_mm"]) == 4
    assert np.allclose(load_calibration(p).H, thesis_calibration().H)
    for text, why in [("", "empty"), ("{nope", "not JSON"), ('{"image_points": []}', "needs"),
                      ('{"image_points": [[0,0],[1,1]], "world_points_mm": [[0,0]]}', "four")]:
        p.write_text(text)
        with pytest.raises(InputError, match=why):
            load_calibration(p)
    with pytest.raises(InputError, match="cannot read"):
        load_calibration(tmp_path / "missing.json")
    with pytest.raises(InputError, match="calibration is needed"):
        load_calibration(None)


def test_the_rendered_thesis_camera_is_the_thesis_calibration():
    """The test camera `thesis_camera()` lands the four table points on the published image points,
    so detection tests on it run through exactly `--calib thesis`."""
    from redarm.vision.render import thesis_camera
    assert np.allclose(thesis_camera().image_points(), THESIS_IMAGE_PX, atol=1e-6)


def test_rendered_thesis_scene_through_calib_thesis(cli, tmp_path):
    """The whole chain on the thesis's camera: an obstacle rendered at each published table position,
    found by `redarm vision locate --calib thesis`, lands within 3 mm of that position, and its
    top-view pixel within 1.5 px of eq. 4.4-4.5's inverse (so the published top-view points differ
    from ours by the published residuals above, not by anything the camera chain adds)."""
    import cv2

    from redarm.vision.render import Look, Square, render, thesis_camera
    cal = thesis_calibration()
    for k, ((xm, ym), published_px) in enumerate(PUBLISHED):
        img = tmp_path / f"p{k}.png"
        cv2.imwrite(str(img), render(thesis_camera(), [Square(xm * 1000, ym * 1000, 31)], Look(noise_sigma=4, seed=k)))
        code, doc, _, err = cli("vision", "locate", img, "--calib", "thesis", "--json")
        assert code == 0, err
        (o,) = doc["obstacles"]
        assert np.hypot(o["x_mm"] - xm * 1000, o["y_mm"] - ym * 1000) < 3.0
        assert np.hypot(*(np.array(o["top_px"]) - cal.world_to_top([(xm * 1000, ym * 1000)])[0])) < 1.5
