"""Direct contracts of the map's simulator view (:meth:`rdkbook.planning.maps.Map.obstacles`): the
world ends exactly at the map's edge, as the planner's configuration space says (§IV-B).

Each test names the behaviour it protects; a plausible one-line bug in :mod:`rdkbook.planning.maps`
fails one of them by name (``tools/mutate.py`` keeps that true).
"""

import math

import numpy as np
import pytest

from rdkbook.planning.lattice import RDK_FOOTPRINT
from rdkbook.planning.maps import map_from_boxes
from rdkbook.robot.controller import Segment, follow_segments
from rdkbook.robot.vehicle import Hexapod

WIDTH, HEIGHT = 2.0, 1.5
OPEN = map_from_boxes(WIDTH, HEIGHT, 0.05, ("carpet",), [], [])
CENTRE = (WIDTH / 2, HEIGHT / 2)
#: edge: (heading [rad], a point beyond the edge, the axis and the side of the footprint that meets it)
EDGES = {"east": (0.0, (WIDTH + 1.5, CENTRE[1]), 0, max, WIDTH),
         "west": (math.pi, (-1.5, CENTRE[1]), 0, min, 0.0),
         "north": (math.pi / 2, (CENTRE[0], HEIGHT + 1.5), 1, max, HEIGHT),
         "south": (-math.pi / 2, (CENTRE[0], -1.5), 1, min, 0.0)}


def drive(start, end, world=OPEN) -> Hexapod:
    """The fast controller along a line from ``start = (x, y, θ)``, without dynamics noise, until it
    touches something or gets there."""
    robot = Hexapod(np.random.default_rng(0), terrain=world.terrain_map(), obstacles=world.obstacles(), start=start,
                    noise=False)
    follow_segments(robot, [Segment(start[:2], end, "fast")], stop_on_contact=True)
    return robot


@pytest.mark.parametrize("edge", sorted(EDGES))
def test_the_world_ends_exactly_at_each_edge_of_the_map(edge):
    """Driven from the middle at an edge, the robot's first touch comes when its outline reaches the
    edge (within the few millimetres one simulation step moves it), not before and not beyond."""
    heading, beyond, axis, side, at = EDGES[edge]
    robot = drive((*CENTRE, heading), beyond)
    assert robot.contacts, f"the robot crossed the {edge} edge without touching anything"
    touch = robot.contacts[0]
    reach = side(RDK_FOOTPRINT.corners(touch.x, touch.y, touch.theta)[:, axis])
    assert abs(reach - at) <= 0.005, f"{edge} edge: first touch with the outline at {reach:.4f} m, the edge is at {at} m"


@pytest.mark.parametrize("edge", ["south", "north"])
def test_walking_along_an_edge_a_few_centimetres_inside_touches_nothing(edge):
    """The walls lie outside the map: a robot whose outline keeps 4 cm inside the edge is free."""
    y = RDK_FOOTPRINT.width / 2 + 0.04
    y = y if edge == "south" else HEIGHT - y
    robot = drive((0.3, y, 0.0), (WIDTH - 0.3, y))
    assert not robot.contacts and robot.pose[0] > WIDTH - 0.35
