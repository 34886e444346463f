"""Route files: the bundled ones load; malformed or impossible input is one error naming file and field."""

import math

import numpy as np
import pytest
import yaml

from smqtool.errors import TaskError
from smqtool.planning.route_file import bundled_routes, load_route, parse_route

GOOD = {
    "name": "r",
    "points": [
        {"position": [0, 0, -1.5]},
        {"position": [1, 0, -1.5], "tolerance_m": 0.1},
        {"position": [1, 1, -1.5]},
    ],
}


def _with(**changes):
    doc = yaml.safe_load(yaml.safe_dump(GOOD))
    for path, value in changes.items():
        node = doc
        keys = path.split("__")
        for k in keys[:-1]:
            node = node[int(k)] if k.isdigit() else node[k]
        last = keys[-1]
        if value is KeyError:
            del node[last]
        elif last.isdigit():
            node[int(last)] = value
        else:
            node[last] = value
    return doc


def test_bundled_routes_load():
    names = bundled_routes()
    assert {"rectangle-route", "zigzag-route"} <= set(names)
    for n in names:
        r = load_route(n)
        assert r.name == n and len(r.points) >= 2


def test_defaults():
    r = parse_route(GOOD, "r.yaml")
    assert r.attitude == "level" and r.corridor == () and r.limits.safety == 0.1
    assert r.tolerances.tolist() == [0.0, 0.1, 0.0]
    doc = _with(points__1__tolerance_m=KeyError)
    assert parse_route(doc, "r.yaml").tolerances[1] == 0.05


def test_angles_switch_to_waypoint_attitudes():
    r = parse_route(_with(points__1__pitch_deg=10), "r.yaml")
    assert r.attitude == "waypoints" and r.points[1].ypr[1] == pytest.approx(math.radians(10))


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"name": KeyError}, "name"),
        ({"bogus": 1}, "bogus"),
        ({"points": [{"position": [0, 0, 0]}]}, "points"),
        ({"points__1__tolerance_m": -0.1}, "points[1].tolerance_m"),
        ({"points__1__tolerance_m": 1e9}, "points[1].tolerance_m"),
        ({"points__1__tolerance_m": float("nan")}, "points[1].tolerance_m"),
        ({"points__0__tolerance_m": 0.1}, "points[0].tolerance_m"),
        ({"points__2__stop": True}, "points[2].stop"),
        ({"points__1__stop": "yes"}, "points[1].stop"),
        ({"points__1__position": [1, 0]}, "points[1].position"),
        ({"points__1__position": [0, 0, -1.5]}, "points[1].position"),
        ({"points__1__pitch_deg": 95}, "points[1].pitch_deg"),
        ({"points__1__pitch_deg": 89.5}, "points[1].pitch_deg"),
        ({"points__1__yaw_deg": 10, "attitude": "level"}, "points[1]"),
        ({"attitude": "sideways"}, "attitude"),
        ({"point": "nose"}, "point"),
        ({"limits": {"safety": 0.95}}, "limits.safety"),
        ({"limits": {"max_speed_mps": 0}}, "limits.max_speed_mps"),
        ({"limits": {"max_angular_rate_dps": -1}}, "limits.max_angular_rate_dps"),
        ({"limits": {"bogus": 1}}, "limits.bogus"),
        ({"corridor": []}, "corridor"),
        ({"corridor": [{"min": [0, 0, 0], "max": [0, 1, 1]}]}, "corridor[0].max"),
        ({"corridor": [{"min": [0, 0, 0]}]}, "corridor[0].max"),
        (
            {"corridor": [{"min": [0, 0, 0], "max": [1, 1, 1]}, {"min": [2, 2, 2], "max": [3, 3, 3]}]},
            "corridor[1]",
        ),
        ({"corridor": [{"A": [[1, 0, 0]] * 4, "b": [1, 1, 1]}]}, "corridor[0].b"),
        ({"corridor": [{"A": [[0, 0, 0]] * 4, "b": [1, 1, 1, 1]}]}, "corridor[0].A"),
        ({"corridor": [{"A": [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], "b": [0, -1, 1, 1]}]}, "corridor[0]"),
    ],
)
def test_bad_routes_name_the_field(changes, field):
    with pytest.raises(TaskError) as e:
        parse_route(_with(**changes), "bad-route.yaml")
    msg = str(e.value)
    assert msg.startswith(f"bad-route.yaml: {field}:"), msg
    assert "\n" not in msg


def test_polytope_corridor_is_normalised_and_contains():
    doc = _with(corridor=[{"A": [[2, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
                           "b": [4, 1, 1, 1, 0, 3]}])  # fmt: skip
    r = parse_route(doc, "r.yaml")
    reg = r.corridor[0]
    np.testing.assert_allclose(np.linalg.norm(reg.A, axis=1), 1.0)
    assert r.in_corridor(np.array([[1.9, 0, -1], [2.1, 0, -1]])).tolist() == [True, False]
    assert reg.vertices().shape == (8, 3)


def test_unknown_route_name_lists_the_bundled():
    with pytest.raises(TaskError, match="rectangle-route"):
        load_route("no-such-route")
