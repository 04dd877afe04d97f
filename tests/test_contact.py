"""Edge self-contact detection (:mod:`monolayer.freeboundary.contact`) on synthetic curves,
and the stop criterion attached to a short :class:`Simulation` run."""

from __future__ import annotations

from functools import partial

import numpy as np
import pytest

from monolayer import Parameters
from monolayer.freeboundary import MeshSpec, Simulation
from monolayer.freeboundary.contact import (
    ContactStop,
    attach_contact_stop,
    segment_intersections,
)
from monolayer.freeboundary.contact import detect_contact as _detect_contact

# the synthetic curves below are built from straight pieces with right-angle corners, which
# the kink check would report; it is tested on its own in test_node_spike_is_a_kink
detect_contact = partial(_detect_contact, max_turn=None)

pytestmark = pytest.mark.filterwarnings("ignore::monolayer.ParameterRangeWarning")

W = np.pi  # half-wavelength pi/k with k = 1
H = 0.02  # point spacing of the synthetic curves ~ element size


def _line(a, b, h=H):
    a, b = np.asarray(a, float), np.asarray(b, float)
    n = max(2, int(np.ceil(np.linalg.norm(b - a) / h)) + 1)
    return np.linspace(a, b, n)[:-1]


def _arc(c, r, th0, th1, h=H):
    n = max(3, int(np.ceil(abs(th1 - th0) * r / h)) + 1)
    th = np.linspace(th0, th1, n)[:-1]
    return np.column_stack([c[0] + r * np.cos(th), c[1] + r * np.sin(th)])


def _curve(*parts, end):
    return np.vstack([*parts, np.asarray(end, float)[None, :]])


def sulcus(width, depth=0.6, top=1.0):
    """Flat edge at y = top with a slit of ``width`` and ``depth`` at x = W/2 (round bottom)."""
    xl, xr, yb = W / 2 - width / 2, W / 2 + width / 2, top - depth
    return _curve(
        _line((0, top), (xl, top)),
        _line((xl, top), (xl, yb)),
        _arc((W / 2, yb), width / 2, np.pi, 2 * np.pi),
        _line((xr, yb), (xr, top)),
        _line((xr, top), (W, top)),
        end=(W, top),
    )


def keyhole(mouth, chamber=0.4, top=1.2):
    """Two fingers bending towards each other: a narrow mouth over a wide round pocket.

    The edge comes down the left finger, around a circular pocket of radius ``chamber`` below
    the mouth and back up; with ``mouth`` wide it is an overhanging but valid edge.
    """
    c = np.array([W / 2, top - chamber - 0.1])
    half = np.arcsin(mouth / (2 * chamber))
    a0 = np.pi / 2 + half  # left lip of the mouth, going round the pocket counter-clockwise
    a1 = 2 * np.pi + np.pi / 2 - half
    lip_l = c + chamber * np.array([np.cos(a0), np.sin(a0)])
    lip_r = c + chamber * np.array([np.cos(a1), np.sin(a1)])
    return _curve(
        _line((0, top), (lip_l[0], top)),
        _line((lip_l[0], top), lip_l),
        _arc(c, chamber, a0, a1),
        _line(lip_r, (lip_r[0], top)),
        _line((lip_r[0], top), (W, top)),
        end=(W, top),
    )


def test_harmonic_edge_has_no_contact():
    x = np.linspace(0, W, 300)
    res = detect_contact(np.column_stack([x, 1 - 0.4 * np.cos(x)]), W, h=H)
    assert not res.contact and res.kind == "none"
    assert res.distance == pytest.approx(0.6, rel=1e-3)  # closest: the mirror y = 0 (image)
    assert "no edge self-contact" in res.describe(1.0)


def test_closing_sulcus_is_detected_with_location_and_arc():
    open_ = detect_contact(sulcus(0.2), W, h=H)
    assert not open_.contact
    closing = detect_contact(sulcus(0.03), W, h=H)
    assert closing.kind == "sulcus closing"
    assert closing.distance == pytest.approx(0.03, rel=1e-6)
    assert closing.x == pytest.approx(W / 2, abs=1e-9)
    assert 0.4 - 1e-9 <= closing.y <= 1.0 + 1e-9
    # the two points lie on the two walls: arc apart more than twice the depth below them
    assert closing.s2 - closing.s1 > 3 * closing.distance
    msg = closing.describe(2.5)
    assert msg.startswith("edge self-contact at t = 2.5, (x, y) = (1.571,")
    assert "sulcus closing" in msg


def test_contact_distance_option_is_absolute():
    # the same slit is a contact with a large absolute distance, not with a small one
    assert detect_contact(sulcus(0.2), W, contact_distance=0.25).kind == "sulcus closing"
    assert not detect_contact(sulcus(0.03), W, contact_distance=0.02).contact


def test_two_touching_fingers_enclose_a_pocket():
    res = detect_contact(keyhole(0.03), W, h=H)
    assert res.kind == "fingers touching"
    assert res.distance == pytest.approx(0.03, rel=2e-2)
    assert res.y == pytest.approx(1.2 - 0.1, abs=0.05)  # at the mouth, above the pocket


def test_overhang_that_is_fine():
    pts = keyhole(0.4)
    assert not np.all(np.diff(pts[:, 0]) > 0)  # not a graph: it overhangs
    res = detect_contact(pts, W, h=H)
    assert not res.contact
    assert len(segment_intersections(pts)) == 0
    # a round finger tip is never a contact, however thin: arc/chord = pi/2 across it
    bump = _curve(
        _line((0, 1), (W / 2 - 0.03, 1)),
        _arc((W / 2, 1), 0.03, np.pi, 0, h=0.003),
        _line((W / 2 + 0.03, 1), (W, 1)),
        end=(W, 1),
    )
    assert not detect_contact(bump, W, h=H).contact
    # but a thin finger, 0.02 wide and one unit long, is a neck pinching (inside the tissue)
    finger = _curve(
        _line((0, 1), (W / 2 - 0.01, 1)),
        _line((W / 2 - 0.01, 1), (W / 2 - 0.01, 2)),
        _arc((W / 2, 2), 0.01, np.pi, 0, h=0.002),
        _line((W / 2 + 0.01, 2), (W / 2 + 0.01, 1)),
        _line((W / 2 + 0.01, 1), (W, 1)),
        end=(W, 1),
    )
    res = detect_contact(finger, W, h=H)
    assert res.kind == "neck pinching" and 1.0 <= res.y <= 2.0


def test_crossing_is_a_self_intersection():
    pts = sulcus(0.05)
    # push the right wall of the slit through the left wall
    right = (pts[:, 0] > W / 2 + 0.01) & (pts[:, 1] < 0.95)
    pts[right, 0] -= 0.1
    pairs = segment_intersections(pts)
    assert len(pairs) >= 1 and np.all(pairs[:, 1] - pairs[:, 0] > 1)
    res = detect_contact(pts, W, h=H)
    assert res.kind == "self-intersection" and res.distance == 0.0
    assert res.n_intersections == len(pairs)
    assert abs(res.x - (W / 2 - 0.025)) < 0.02
    # a crossing of the mirror line x = 0 and a point below y = 0
    beyond = sulcus(0.2)
    beyond[5, 0] = -0.01
    assert detect_contact(beyond, W).kind == "mirror crossing"


def test_vectorised_intersections_match_brute_force(rng):
    from monolayer.freeboundary.edge import EdgeCurve

    for _ in range(5):
        pts = np.column_stack([np.sort(rng.uniform(0, W, 60)), 0.5 + rng.uniform(0, 1, 60)])
        pts[:, 0] += rng.normal(0, 0.3, 60)  # random zig-zags that may cross
        pts[0, 0], pts[-1, 0] = 0.0, W
        brute = EdgeCurve(pts, W).self_intersects()
        assert (len(segment_intersections(pts)) > 0) == brute


def test_mirror_contacts():
    # a retracting edge reaching the midline y = 0
    x = np.linspace(0, W, 300)
    low = detect_contact(np.column_stack([x, 0.03 + 0.5 * (1 - np.cos(x))]), W, h=H)
    assert low.kind == "mirror y=0" and low.x == pytest.approx(0.0, abs=1e-9)
    # an overhang curling back onto the side mirror x = 0
    curl = _curve(
        _line((0, 1.0), (0.5, 1.0)),
        _arc((0.5, 1.25), 0.25, -np.pi / 2, np.pi / 2),
        _line((0.5, 1.5), (0.015, 1.5)),
        _arc((0.015, 1.75), 0.25, -np.pi / 2, -np.pi / 2 - 1e-9),
        end=(0.015, 1.52),
    )
    curl = np.vstack([curl, _line((0.015, 1.52), (W, 1.52)), [[W, 1.52]]])
    res = detect_contact(curl, W, h=H)
    assert res.kind == "mirror x=0" and res.distance == pytest.approx(0.015, rel=1e-6)


def test_node_spike_is_a_kink():
    x = np.linspace(0, W, 300)
    smooth = np.column_stack([x, 1 - 0.3 * np.cos(x)])
    res = _detect_contact(smooth, W, h=H)
    assert res.kind == "none" and res.max_turn < 2.0
    spiky = smooth.copy()
    spiky[150, 1] += 0.02  # one node out by about two spacings
    res = _detect_contact(spiky, W, h=H)
    assert res.kind == "kink" and res.max_turn > 45.0
    assert res.x == pytest.approx(x[150]) and "node-scale spike" in res.describe(1.0)
    assert _detect_contact(spiky, W, h=H, max_turn=None).kind == "none"


# --- the stop criterion on a short run --------------------------------------------------------
COARSE = MeshSpec(0.15, 0.3)


def test_simulation_stops_on_contact_and_continues_on_request():
    params = Parameters(1, 0.1, 0)
    # no false positive on a harmonic edge; the check runs after every step
    sim = Simulation(params, k=1.0, amplitude=0.02, mesh=COARSE)
    stop = attach_contact_stop(sim)
    res = sim.run(0.3)
    assert res.status == 0 and stop.last is not None and not stop.last.contact
    # a deep trough (amplitude 0.4: the edge is 0.6 above y = 0) and a contact distance of
    # 0.7: the criterion fires at the first accepted step with the mirror diagnosis
    sim = Simulation(params, k=1.0, amplitude=0.4, mesh=COARSE)
    sim.add_stop_condition("contact", ContactStop(contact_distance=0.7))
    res = sim.run(0.3)
    assert res.status == 1 and sim.n_steps == 1
    assert res.message.startswith(f"edge self-contact at t = {res.t:.6g}, (x, y) = (0,")
    assert "mirror y=0" in res.message
    # the user asked to continue: recorded, not stopped
    sim = Simulation(params, k=1.0, amplitude=0.4, mesh=COARSE)
    stop = attach_contact_stop(sim, contact_distance=0.7, continue_on_contact=True)
    res = sim.run(0.3)
    assert res.status == 0 and len(stop.events) == 1 and stop.events[0][1].kind == "mirror y=0"
