"""Links (segments) against axis-aligned square obstacles, with a clipping reference."""
import numpy as np
import pytest

from redarm.errors import InputError
from redarm.geometry import THESIS_OBSTACLE, config_collides, parse_obstacle, segments_hit_squares

SQ = np.array([[0.0, 0.0, 2.0]])  # the square [-1, 1] x [-1, 1]


def _clip_reference(p0, p1, lo, hi) -> bool:
    """Liang-Barsky: does the closed segment meet the closed box?"""
    t0, t1 = 0.0, 1.0
    d = p1 - p0
    for k in range(2):
        if d[k] == 0:
            if p0[k] < lo[k] or p0[k] > hi[k]:
                return False
            continue
        a, b = (lo[k] - p0[k]) / d[k], (hi[k] - p0[k]) / d[k]
        t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
        if t0 > t1:
            return False
    return True


@pytest.mark.parametrize("p0,p1,hit", [
    ((-2, 0), (2, 0), True),      # straight through
    ((-2, 1), (2, 1), True),      # along the top edge
    ((-2, 1.0001), (2, 1.0001), False),
    ((1, 2), (2, 1), False),      # passes the corner outside
    ((0, 2), (2, 0), True),       # touches the corner (1, 1) exactly
    ((0.5, 0.5), (0.5, 0.5), True),  # a point inside (a zero-length link)
    ((3, 3), (3, 3), False),
    ((0.2, 0.2), (0.3, 0.1), True),  # wholly inside
    ((1, -5), (1, 5), True),      # along the right edge
])
def test_hand_cases(p0, p1, hit):
    assert bool(segments_hit_squares(np.array(p0, float), np.array(p1, float), SQ)[0]) is hit


def test_against_clipping_reference():
    rng = np.random.default_rng(5)
    p0 = rng.uniform(-3, 3, (4000, 2))
    p1 = rng.uniform(-3, 3, (4000, 2))
    got = segments_hit_squares(p0, p1, SQ)[:, 0]
    want = np.array([_clip_reference(a, b, np.array([-1, -1]), np.array([1, 1])) for a, b in zip(p0, p1)])
    assert np.array_equal(got, want)


def test_arm_against_the_thesis_obstacle():
    # theta1 = atan2(90, 195): link 1 aims at the square's centre and ends inside it
    aim = np.arctan2(90, 195)
    assert config_collides([aim, 0, 0, 0], [THESIS_OBSTACLE])
    assert not config_collides([-np.pi / 2, 0, 0, 0], [THESIS_OBSTACLE])
    many = config_collides(np.array([[aim, 0, 0, 0], [-1.0, 0, 0, 0]]), [THESIS_OBSTACLE, (0, -300, 10)])
    assert many.tolist() == [True, False]
    assert not config_collides([aim, 0, 0, 0], []).any()


@pytest.mark.parametrize("text", ["1,2", "a,b,c", "1,2,0", "1,2,-3", "nan,1,2", "1,inf,2"])
def test_bad_obstacles(text):
    with pytest.raises(InputError):
        parse_obstacle(text)


def test_margin_grows_the_square():
    p0, p1 = np.array([-2.0, 1.5]), np.array([2.0, 1.5])
    assert not segments_hit_squares(p0, p1, SQ)[0]
    assert segments_hit_squares(p0, p1, SQ, margin_mm=0.5)[0]
    assert not segments_hit_squares(p0, p1, SQ, margin_mm=0.49)[0]
