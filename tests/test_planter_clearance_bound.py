"""The screened beak-arm clearance (linkage.planter_clearance._wedge_frame_values, on the
synthesis's grid) against evaluating every sample."""
import numpy as np
from hypothesis import given, settings, strategies as st

from geargen.planar import triangle_segment_distance
from linkage.planter_clearance import wedge_circle
from tests.helpers import min_wedge_segment_distance, wedge_segment_distance


def _random_case(rng, N=40, M=90, length=90.0, width=45.0):
    """Wedges wandering on a circle, segments on another: many near misses and crossings."""
    t = np.linspace(0, 2 * np.pi, M, endpoint=False)
    phase = rng.uniform(0, 2 * np.pi, (N, 1))
    r1, r2 = rng.uniform(50, 200, (N, 1)), rng.uniform(50, 200, (N, 1))
    tx, ty = r1 * np.cos(t + phase), r1 * np.sin(t + phase)
    ang = rng.uniform(-np.pi, np.pi, (N, 1)) + 2.0 * t
    ux, uy = np.cos(ang), np.sin(ang)
    ax, ay = r2 * np.cos(-t), r2 * np.sin(-t)
    bx, by = ax + 150.0 * np.cos(3 * t), ay + 150.0 * np.sin(3 * t)
    return tx, ty, ux, uy, length, width, ax, ay, bx, by


def _every_sample(tx, ty, ux, uy, length, width, ax, ay, bx, by):
    mx, my = tx - length * ux, ty - length * uy
    hw = 0.5 * width
    tri = np.stack([np.stack([tx, ty], -1), np.stack([mx - hw * uy, my + hw * ux], -1),
                    np.stack([mx + hw * uy, my - hw * ux], -1)], axis=-2)
    a, b = np.stack([ax, ay], -1), np.stack([bx, by], -1)
    return triangle_segment_distance(tri, a, b).min(axis=-1)


def test_pruned_minimum_is_the_minimum_over_every_sample_bit_for_bit():
    """Pruning by the circle's bound changes nothing: the same bits as the kernel on every
    sample, and the general triangle-segment distance to rounding."""
    rng = np.random.default_rng(5)
    for length, width in ((90.0, 45.0), (20.0, 60.0), (60.0, 2.0)):
        case = _random_case(rng, length=length, width=width)
        got = min_wedge_segment_distance(*case)
        every = wedge_segment_distance(*(np.ravel(np.broadcast_to(v, case[0].shape))
                                          for v in case[:4]), length, width,
                                        *(np.ravel(np.broadcast_to(v, case[0].shape))
                                          for v in case[6:])).reshape(case[0].shape)
        assert np.array_equal(got, every.min(axis=-1))
        want = _every_sample(*case)
        assert np.allclose(got, want, rtol=0, atol=1e-9)
        assert np.array_equal(got == 0, want == 0)
        assert (want == 0).any() and (want > 0).any()          # crossings and misses both


def test_nan_rows_stay_nan_and_do_not_touch_their_neighbours():
    case = list(_random_case(np.random.default_rng(6), N=6))
    case[0] = case[0].copy()
    case[0][2] = np.nan                                        # one design without a mechanism
    got = min_wedge_segment_distance(*case)
    want = _every_sample(*case)
    assert np.isnan(got[2]) and np.allclose(np.delete(got, 2), np.delete(want, 2), rtol=0,
                                            atol=1e-9)
    alone = min_wedge_segment_distance(*(v[3:4] if np.ndim(v) else v for v in case))
    assert np.array_equal(alone, got[3:4])                     # the neighbours' bits too


@settings(max_examples=200, deadline=None)
@given(st.floats(1.0, 300.0), st.floats(0.5, 300.0))
def test_wedge_circle_holds_the_wedge_and_its_centre_is_inside(length, width):
    s, R = wedge_circle(length, width)
    hw = 0.5 * width
    corners = [(0.0, 0.0), (-length, hw), (-length, -hw)]      # tip at 0, axis along +x
    assert max(np.hypot(x + s, y) for x, y in corners) <= R * (1 + 1e-12)
    assert 0.0 < s <= length and R >= hw                       # centre on the axis, in the wedge


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**32 - 1), st.floats(1.0, 200.0), st.floats(0.5, 200.0),
       st.floats(0.0, 1.0))
def test_wedge_kernel_equals_the_general_triangle_segment_distance(seed, length, width, near):
    """The wedge-frame kernel against geargen.planar's general one: distances to rounding,
    touching (0) exactly where it touches; segments from far off to through the wedge."""
    rng = np.random.default_rng(seed)
    C = 400
    scale = 10.0 + near * 300.0
    tx, ty = rng.uniform(-scale, scale, (2, C))
    ang = rng.uniform(-np.pi, np.pi, C)
    ux, uy = np.cos(ang), np.sin(ang)
    ax, ay, bx, by = rng.uniform(-scale, scale, (4, C))
    bx[:20], by[:20] = ax[:20], ay[:20]                        # degenerate: a point
    got = wedge_segment_distance(tx, ty, ux, uy, length, width, ax, ay, bx, by)
    want = _every_sample(tx[:, None], ty[:, None], ux[:, None], uy[:, None], length, width,
                         ax[:, None], ay[:, None], bx[:, None], by[:, None])
    assert np.allclose(got, want, rtol=1e-12, atol=1e-9 * (1.0 + scale + length + width))
    far = np.abs(want) > 1e-9 * (1.0 + scale + length + width)
    assert np.all(got[~far] < 1e-6) and np.all(got[far] > 0)
