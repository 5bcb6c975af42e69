"""Detection on rendered frames (a known homography from table mm to px): within 3 mm of the truth."""
import numpy as np
import pytest

from redarm.errors import InputError
from redarm.vision.calibration import THESIS_WORLD_MM, Calibration
from redarm.vision.detection import Detector, parse_hsv_range
from redarm.vision.locate import Locator
from redarm.vision.render import BLUE_BGR, GREEN_BGR, Look, Square, close_camera, render, thesis_camera

LOOKS = [Look(), Look(noise_sigma=8, seed=1), Look(blur_px=1.5), Look(gain=0.6, gradient=0.5, seed=2),
         Look(gain=1.3, gradient=-0.4, noise_sigma=5, blur_px=1.0, seed=3)]
SPOTS = [(340, 0), (290, 20), (270, 110), (350, -100), (150, -250), (420, 300)]


def _locator(camera, **kw):
    return Locator(Calibration(camera.image_points(), THESIS_WORLD_MM), Detector(**kw))


@pytest.mark.parametrize("camera", [thesis_camera(), close_camera()], ids=["thesis-camera", "close-camera"])
def test_centre_within_3_mm_with_noise_blur_light_and_a_distractor(camera):
    loc = _locator(camera)
    worst = 0.0
    for k, look in enumerate(LOOKS):
        for x, y in SPOTS:
            scene = [Square(x, y, 31), Square(x, y + 120 if y < 100 else y - 120, 40, BLUE_BGR if k % 2 else GREEN_BGR)]
            found = loc.locate(render(camera, scene, look))
            assert len(found) == 1, (look, x, y, found)
            err = np.hypot(found[0].x_mm - x, found[0].y_mm - y)
            worst = max(worst, err)
            assert err < 3.0, (look, x, y, err)
            assert 29 < found[0].side_mm < 36, found[0].side_mm  # footprint: the 31 mm square, a little more with blur
    print(f"worst centre error {worst:.2f} mm")


def test_largest_only_and_every_region(arm):
    cam = close_camera()
    frame = render(cam, [Square(300, 0, 50), Square(150, 200, 30), Square(250, -250, 20)], Look(noise_sigma=4))
    every = _locator(cam).locate(frame)
    assert [round(o.side_mm / 10) for o in every] == [5, 3, 2]  # largest first
    one = _locator(cam, largest_only=True).locate(frame)
    assert len(one) == 1 and abs(one[0].x_mm - 300) < 3
    small = _locator(cam, min_area_px=10_000).locate(frame)
    assert small == []


def test_other_colour_ranges_and_empty_frames():
    cam = close_camera()
    frame = render(cam, [Square(300, 0, 31), Square(200, -150, 40, BLUE_BGR)])
    blue = _locator(cam, hsv_range=parse_hsv_range("blue")).locate(frame)
    assert len(blue) == 1 and np.hypot(blue[0].x_mm - 200, blue[0].y_mm + 150) < 3
    assert _locator(cam).locate(render(cam, [], Look(noise_sigma=8))) == []


def test_hsv_range_parsing():
    assert parse_hsv_range("red") == parse_hsv_range(None) and len(parse_hsv_range("red")) == 2  # hue wraps
    assert parse_hsv_range("0,100,100,10,255,255;170,100,100,179,255,255") == (((0, 100, 100), (10, 255, 255)),
                                                                                ((170, 100, 100), (179, 255, 255)))
    for bad in ("purple", "1,2,3", "10,0,0,5,255,255", "0,0,0,200,255,255"):
        with pytest.raises(InputError):
            parse_hsv_range(bad)
    with pytest.raises(InputError, match="BGR"):
        Detector().detect(np.zeros((10, 10), np.uint8))
