"""Case files: every problem reported at once, word for word, before anything is allocated."""
import pytest

from tisim import runtime
from tisim.case import load_case, packaged_scenes
from tisim.options import CaseError, to_toml

BAD = '''
[run]
end_tme = 5.0
progress = "bars"
[stones]
diameter = -0.3
density = "heavy"
domain = { x = [0.0, 10.0], z = [5.0, 1.0] }
fill = { region = [[0,0],[1,0]] , spacing = 0.5 }
[stones.contact]
frction = 0.5
restitution = 1.5
clip_tensile = 1
[stones.integration]
max_neighbours = 8.5
'''

EXPECTED = [
    "run.end_tme: unknown key; did you mean 'run.end_time'?",
    "run.end_time: missing required key (simulated time to stop at) (unit: s)",
    "run.progress: got 'bars'; allowed: 'auto', 'bar', 'log', 'none'; did you mean 'bar'?",
    "stones.diameter: got -0.3; must be > 0 (unit: m)",
    "stones.density: got 'heavy' (string); expected a number (unit: kg/m^3)",
    "stones.domain.z: got [5.0, 1.0]; expected z_min < z_max (unit: m)",
    "stones.fill.region: got 2 entries; expected at least 3",
    "stones.fill.spacing: got 0.5; must be >= 1 and <= 3",
    "stones.contact.frction: unknown key; did you mean 'stones.contact.friction'?",
    "stones.contact.restitution: got 1.5; must be > 0 and <= 1",
    "stones.contact.clip_tensile: got 1 (integer); expected true or false",
    "stones.integration.max_neighbours: got 8.5 (number); expected an integer",
]


def test_every_problem_is_reported_word_for_word():
    before = runtime.allocated_fields()
    with pytest.raises(CaseError) as err:
        load_case(BAD)
    assert err.value.problems == EXPECTED, "case-file messages changed:\n" + "\n".join(err.value.problems)
    assert str(err.value).startswith("case text has 12 problems:")
    assert runtime.allocated_fields() == before, "validation must not allocate Taichi fields"


def test_missing_sections_and_unknown_section():
    with pytest.raises(CaseError) as err:
        load_case("[run]\nend_time = 1.0\n[stone]\ndiameter = 0.3\n")
    assert err.value.problems == ["stone: unknown key; did you mean 'stones'?"]
    with pytest.raises(CaseError) as err:
        load_case("[run]\nend_time = 1.0\n")
    assert err.value.problems == ["the case declares no model: add a [flume] or a [stones] section"]
    with pytest.raises(CaseError) as err:
        load_case("[run]\nend_time = 1.0\n[stones]\ndiameter = 0.3\n")
    assert err.value.problems == [
        "stones.domain: missing required key (box the stones stay in)",
        "stones.fill: missing required key (initial placement)",
    ]


def test_time_step_above_the_stable_limit_is_refused_before_the_run():
    text = '''
[run]
end_time = 1.0
[stones]
domain = { x = [0.0, 1.0], z = [0.0, 1.0] }
fill = { region = [[0,0],[1,0],[1,1],[0,1]] }
integration = { dt = 0.01 }
'''
    with pytest.raises(CaseError) as err:
        load_case(text)
    assert err.value.problems == [
        "stones.integration.dt: got 0.01; above the stable limit 0.001954 s of this contact law "
        "(Kn, Ks, smallest stone); use dt <= 0.001954 or 0 for the automatic step (unit: s)"]


def test_not_toml_and_missing_file():
    with pytest.raises(CaseError) as err:
        load_case("[run\nend_time = 1\n")
    assert err.value.problems[0].startswith("not valid TOML:")
    from tisim.errors import InputFileError

    with pytest.raises(InputFileError, match="no_such_case.toml: no such case file or packaged case"):
        load_case("no_such_case.toml")


@pytest.mark.parametrize("name", packaged_scenes())
def test_packaged_scenes_validate_and_round_trip(name):
    case = load_case(name)
    assert case.options.run.description, f"{name}: a packaged case says what it is (run.description)"
    again = load_case(to_toml(case.options))
    assert again.options == case.options, "options -> TOML -> options must be the identity"
    quick = load_case(name, quick=True)
    assert quick.options.run.end_time <= case.options.run.end_time
