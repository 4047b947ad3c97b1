"""Geometry in case files is checked before anything is allocated (issue 12, item 5): probes,
names, the wave maker's depth, the damping zone, polygons (shapely's validity), the initial
water, the stones' fill and walls against their boxes; every problem in one message, each
naming its key and the value given.  These tests only parse (no Taichi)."""
import pytest

from tisim import runtime
from tisim.case import load_case, packaged_scenes
from tisim.options import CaseError

SQUARE = [[4.0, 0.0], [6.0, 0.0], [6.0, 2.6], [4.0, 2.6]]
BOWTIE = [[4.0, 0.0], [6.0, 2.6], [6.0, 0.0], [4.0, 2.6]]  # edges cross at (5, 1.3)


def problems(case, overrides=None, quick=False) -> list[str]:
    with pytest.raises(CaseError) as err:
        load_case(case, quick=quick, overrides=overrides)
    return err.value.problems


def one(case, overrides=None) -> str:
    got = problems(case, overrides)
    assert len(got) == 1, "expected exactly one problem:\n" + "\n".join(got)
    return got[0]


@pytest.mark.parametrize("quick", [False, True])
@pytest.mark.parametrize("name", packaged_scenes())
def test_every_packaged_case_passes_the_geometry_checks(name, quick):
    case = load_case(name, quick=quick)
    assert case.options.models, f"{name} (quick={quick}) loads with a model"


def test_probe_outside_the_flume_is_refused():
    msg = one("dam_break", {"flume": {"probes": [{"name": "wall", "x": 99.0, "z": 0.001}]}})
    assert msg == ("flume.probes[0].x: got 99 m (probe 'wall'); a probe must lie inside the flume, "
                   "0 < x < 0.40005 m"), msg
    msg = one("dam_break", {"flume": {"probes": [{"name": "wall", "x": 0.0, "z": 0.001}]}})
    assert msg.startswith("flume.probes[0].x: got 0 m"), f"a probe on the wave-maker end is not inside: {msg}"
    got = problems("still_tank", {"flume": {"probes": [{"name": "high", "x": 2.0, "z": 3.5},
                                                        {"name": "low", "x": 2.0, "z": -0.1}]}})
    assert got == ["flume.probes[0].z: got 3.5 m (probe 'high'); a probe must lie inside the flume, 0 <= z <= 3 m",
                   "flume.probes[1].z: got -0.1 m (probe 'low'); a probe must lie inside the flume, 0 <= z <= 3 m"], got
    # on the bottom (the default z = 0 of an eta gauge) and on the lid are inside
    load_case("still_tank", overrides={"flume": {"probes": [{"name": "eta", "x": 2.0}, {"name": "lid", "x": 2.0, "z": 3.0}]}})


def test_duplicate_probe_names_are_refused_naming_both():
    msg = one("still_tank", {"flume": {"probes": [{"name": "a", "x": 1.0}, {"name": "b", "x": 2.0},
                                                  {"name": "a", "x": 3.0}]}})
    assert msg == ("flume.probes[2].name: got 'a', the name of probes[0] too; probe names must differ "
                   "(each names a group in the results file)"), msg


def test_duplicate_porous_zone_names_are_refused():
    zone = {"polygon": SQUARE, "porosity": 0.45}
    msg = one("still_tank", {"flume": {"porous": [dict(zone, name="rubble"), dict(zone, name="rubble")]}})
    assert msg == ("flume.porous[1].name: got 'rubble', the name of porous[0] too; porous zone names must differ "
                   "([coupling].porous_zone picks a zone by its name)"), msg


def test_wave_maker_depth_must_be_the_still_water_depth():
    msg = one("revetment_waves", {"flume": {"waves": {"depth": 20.0}}})
    assert msg == ("flume.waves.depth: got 20 m; the still water at the wave maker is 22.1 m deep (water.level 0 m "
                   "above z_min = -22.1 m); give 22.1 m or 0 (the default takes it)"), msg
    load_case("revetment_waves", overrides={"flume": {"waves": {"depth": 22.1}}})  # the same depth, given
    msg = one("revetment_waves", {"flume": {"waves": {"depth": 40.0}}})
    assert msg.startswith("flume.waves.depth: got 40 m, deeper than the flume (z -22.1..8.9 m, 31 m)"), msg


def test_wave_maker_depth_over_an_obstacle_at_the_maker():
    """A step under the wave maker raises its bed: the depth is the water over the step."""
    step = {"obstacles": [{"name": "step", "polygon": [[-5.0, -22.1], [10.0, -22.1], [10.0, -20.0], [-5.0, -20.0]]}]}
    load_case("wave_calibration", overrides={"flume": dict(step, waves={"depth": 20.0})})
    msg = one("wave_calibration", {"flume": dict(step, waves={"depth": 22.1})})
    assert msg.startswith("flume.waves.depth: got 22.1 m; the still water at the wave maker is 20 m deep") \
        and "z = -20 m" in msg, msg
    msg = one("wave_calibration", {"flume": step})
    assert msg.startswith("flume.waves.depth: got 0 (the default: water.level - z_min = 22.1 m); "
                          "the still water at the wave maker is 20 m deep"), msg


def test_damping_zone_must_begin_inside_the_flume_and_cover_a_cell():
    msg = one("wave_calibration", {"flume": {"damping": {"x_start": 400.0}}})
    assert msg == ("flume.damping.x_start: got 400 m; the damping zone must begin inside the flume and cover at "
                   "least one cell centre: 0 < x_start < 399.5 m (x_max - dx/2)"), msg
    assert one("wave_calibration", {"flume": {"damping": {"x_start": -10.0}}}).startswith(
        "flume.damping.x_start: got -10 m;"), "a zone beginning before the wave maker is refused"
    msg = one("wave_calibration", {"flume": {"damping": {"width": 0.5}}})
    assert msg.startswith("flume.damping.width: got 0.5 m, less than one cell (dx = 1 m)"), msg


def test_porous_zone_must_be_a_simple_polygon_with_an_area_overlapping_the_flume():
    msg = one("still_tank", {"flume": {"porous": [{"name": "rubble", "polygon": BOWTIE}]}})
    assert msg == ("flume.porous[0].polygon: got [[4.0, 0.0], [6.0, 2.6], [6.0, 0.0], [4.0, 2.6]]; not a simple "
                   "polygon: Self-intersection[5 1.3] (its edges may not cross or touch; list the corners in "
                   "order around it)"), msg
    msg = one("still_tank", {"flume": {"porous": [{"name": "flat", "polygon": [[1.0, 1.0], [2.0, 1.0], [3.0, 1.0]]}]}})
    assert msg == ("flume.porous[0].polygon: got [[1.0, 1.0], [2.0, 1.0], [3.0, 1.0]]; the polygon has zero area "
                   "(its points lie on one line)"), msg
    msg = one("still_tank", {"flume": {"porous": [{"name": "away", "polygon": [[14.0, 0.0], [16.0, 0.0], [16.0, 2.0]]}]}})
    assert msg == ("flume.porous[0].polygon: got [[14.0, 0.0], [16.0, 0.0], [16.0, 2.0]]; the porous zone 'away' "
                   "lies wholly outside the flume (x 0..10 m, z 0..3 m); it must overlap the flume"), msg
    # partly outside is fine (a zone taller than the flume, as porous_dam_break's)
    load_case("still_tank", overrides={"flume": {"porous": [{"polygon": [[4.0, -1.0], [6.0, -1.0], [6.0, 9.0], [4.0, 9.0]]}]}})


def test_obstacles_must_be_valid_inside_the_flume_and_leave_water():
    msg = one("still_tank", {"flume": {"obstacles": [{"name": "block", "polygon": BOWTIE}]}})
    assert msg.startswith("flume.obstacles[0].polygon: got [[4.0, 0.0], [6.0, 2.6], [6.0, 0.0], [4.0, 2.6]]; "
                          "not a simple polygon: Self-intersection[5 1.3]"), msg
    msg = one("still_tank", {"flume": {"obstacles": [{"name": "block", "polygon": [[20.0, 0.0], [21.0, 0.0], [21.0, 1.0]]}]}})
    assert "flume.obstacles[0].polygon: got [[20.0, 0.0], [21.0, 0.0], [21.0, 1.0]]; the obstacle 'block' lies " \
           "wholly outside the flume" in msg, msg
    # two obstacles that together fill the water's part of the tank
    halves = [{"polygon": [[-1.0, -1.0], [5.0, -1.0], [5.0, 2.5], [-1.0, 2.5]]},
              {"polygon": [[5.0, -1.0], [11.0, -1.0], [11.0, 2.5], [5.0, 2.5]]}]
    msg = one("still_tank", {"flume": {"obstacles": halves}})
    assert msg == ("flume.obstacles: the 2 obstacles cover all the initial water (20 m^2 below water.level and in "
                   "water.regions); no water is left to move (0 m^2 after the obstacles)"), msg


def test_water_regions_must_be_polygons_and_some_water_inside_the_flume():
    msg = one("dam_break", {"flume": {"water": {"regions": [[[0.0, 0.0], [0.05, 0.1], [0.05, 0.0], [0.0, 0.1]]]}}})
    assert msg == ("flume.water.regions[0]: got [[0.0, 0.0], [0.05, 0.1], [0.05, 0.0], [0.0, 0.1]]; not a simple "
                   "polygon: Self-intersection[0.025 0.05] (its edges may not cross or touch; list the corners in "
                   "order around it)"), msg
    msg = one("dam_break", {"flume": {"water": {"regions": [[[0.0, 0.0], [0.05, 0.1]]]}}})
    assert msg == "flume.water.regions[0]: got [[0.0, 0.0], [0.05, 0.1]]; a polygon needs at least 3 points, got 2", msg
    msg = one("still_tank", {"flume": {"water": {"level": -1.0}}})
    assert msg == ("flume.water: got level -1 m and no regions; none of this water lies inside the flume "
                   "(x 0..10 m, z 0..3 m), which would start empty"), msg


def test_fill_region_must_be_simple_and_inside_the_domain():
    msg = one("column_collapse", {"stones": {"fill": {"region": [[0.0, 0.0], [5.0, 5.0], [5.0, 0.0], [0.0, 5.0]]}}})
    assert msg == ("stones.fill.region: got [[0.0, 0.0], [5.0, 5.0], [5.0, 0.0], [0.0, 5.0]]; not a simple polygon: "
                   "Self-intersection[2.5 2.5] (its edges may not cross or touch; list the corners in order around "
                   "it)"), msg
    msg = one("column_collapse", {"stones": {"fill": {"region": [[0.0, 0.0], [50.0, 0.0], [50.0, 5.0], [0.0, 5.0]]}}})
    assert msg == ("stones.fill.region[1]: got [50.0, 0.0] m, outside the domain (x -1..45 m, z -1..25 m); the fill "
                   "region must lie inside the domain, or its stones stop the run ('stone left the domain'); 2 of "
                   "its 4 points are outside"), msg
    # on the domain's edge is inside
    load_case("column_collapse", overrides={"stones": {"fill": {"region": [[-1.0, -1.0], [7.5, -1.0], [7.5, 19.6], [-1.0, 19.6]]}}})


def test_walls_and_temporary_walls_must_lie_inside_the_domain():
    got = problems("column_collapse", {"stones": {
        "walls": [{"name": "floor", "points": [[0.0, 30.0], [0.0, 0.0], [45.0, 0.0]]}],
        "settle": {"temporary_walls": [{"name": "gate", "points": [[7.5, -2.0], [7.5, 26.0]]}]}}})
    assert got == [
        "stones.walls[0].points[0]: got [0.0, 30.0] m (wall 'floor'), outside the domain (x -1..45 m, z -1..25 m); "
        "a wall's points must lie inside the domain, the box the stones stay in; 1 of its 3 points is outside",
        "stones.settle.temporary_walls[0].points[0]: got [7.5, -2.0] m (wall 'gate'), outside the domain "
        "(x -1..45 m, z -1..25 m); a wall's points must lie inside the domain, the box the stones stay in; "
        "2 of its 2 points are outside"], "\n".join(got)


def test_several_geometry_problems_are_reported_together_before_allocation():
    """Flume and stones problems of one case file in one CaseError, nothing allocated."""
    text = '''
[run]
end_time = 1.0
[flume]
x = [0.0, 10.0]
z = [0.0, 3.0]
dx = 0.1
dz = 0.05
water = { level = 2.0 }
porous = [ { name = "rubble", polygon = [[4.0, 0.0], [6.0, 2.6], [6.0, 0.0], [4.0, 2.6]] } ]
probes = [ { name = "g", x = 12.0 }, { name = "g", x = 5.0, z = 4.0 } ]
[stones]
domain = { x = [0.0, 10.0], z = [0.0, 5.0] }
fill = { region = [[1.0, 1.0], [11.0, 1.0], [11.0, 2.0], [1.0, 2.0]] }
walls = [ { points = [[0.0, 0.0], [10.0, -1.0]] } ]
'''
    before = runtime.allocated_fields()
    with pytest.raises(CaseError) as err:
        load_case(text)
    assert runtime.allocated_fields() == before, "geometry checks must not allocate Taichi fields"
    msg = str(err.value)
    assert msg.startswith("case text has 6 problems:"), msg
    for part in ("flume.probes[0].x: got 12 m", "flume.probes[1].z: got 4 m",
                 "flume.probes[1].name: got 'g', the name of probes[0] too",
                 "flume.porous[0].polygon: got [[4.0, 0.0], [6.0, 2.6], [6.0, 0.0], [4.0, 2.6]]; not a simple polygon",
                 "stones.fill.region[1]: got [11.0, 1.0] m, outside the domain",
                 "stones.walls[0].points[1]: got [10.0, -1.0] m"):
        assert part in msg, f"missing {part!r} in:\n{msg}"
