"""Scene files: the shipped scenes, the composition of effects, and every kind of bad input."""

import sys
import types
from pathlib import Path

import pytest
from conftest import PAPER_SCENE, FakeTable, edit, write_scene

from dragkit.errors import SpecError
from dragkit.scenes import load_scene, parse_scene

SCENES = Path(__file__).resolve().parents[1] / "scenes"

BASE = PAPER_SCENE


def write(tmp_path, text, name="scene.toml"):
    return write_scene(tmp_path, text, name)


@pytest.fixture
def fake_tables(monkeypatch):
    """Install a stand-in dragkit.tables whose load_table returns FakeTable(sign)."""
    module = types.ModuleType("dragkit.tables")
    module.sign = 1.0
    module.load_table = lambda path: FakeTable(sign=module.sign)
    monkeypatch.setitem(sys.modules, "dragkit.tables", module)
    return module


def test_brief_example_scene_loads(tmp_path):
    scene = load_scene(write(tmp_path, BASE))
    assert [p.mu for p in scene.problems] == [0.1, 0.01, 0.001]
    p = scene.problems[0]
    assert (p.M, p.m, p.k, p.c3, p.h0, p.hdot0, p.rtol) == (1.0, 8.2, 1e4, 7.4, 0.3, -0.5, 1e-10)
    assert p.law.describe().startswith("paper")


@pytest.mark.parametrize("name", ["paper-rigid", "paper-deformable", "sphere-settling"])
def test_shipped_scenes_load_and_explain(name):
    scene = load_scene(SCENES / f"{name}.toml")
    assert scene.name == name and scene.problems
    terms = {row["term"]: row["state"] for row in scene.explain()}
    assert terms["kinematics"] == terms["drag"] == "on"


def test_paper_scenes_are_the_section_4_1_runs():
    rigid, deformable = (load_scene(SCENES / f"paper-{n}.toml") for n in ("rigid", "deformable"))
    assert [p.mu for p in rigid.problems] == [1e-1, 1e-2, 1e-3, 1e-4, 1e-5]
    assert rigid.problems[0].law.c2 == 0.0 and deformable.problems[0].law.c2 == 20.0
    for p in rigid.problems + deformable.problems:
        assert (p.k, p.law.c1, p.c3, p.M, p.m, p.h0, p.hdot0, p.t_end) == (
            1e4, 0.1, 7.4, 1.0, 8.2, 0.3, -0.5, 2.0)


def test_explain_lists_what_is_off(tmp_path):
    text = edit(BASE, "spring = true", "spring = false")
    text = edit(text, "shape_coupling = true", "shape_coupling = false")
    text = edit(text, "k = 1e4", "# no k")
    rows = load_scene(write(tmp_path, text)).explain()
    off = {row["term"] for row in rows if row["state"] == "off"}
    assert off == {"spring", "shape coupling", "body force"}
    assert "spring" not in {row["term"] for row in rows if row["state"] == "on"}


def test_body_force_assembles(tmp_path):
    scene = load_scene(write(tmp_path, edit(BASE, "body_force = 0.0", "body_force = 9.2")))
    assert any(row["term"] == "body force" and row["state"] == "on" for row in scene.explain())


# A scene without [effects]: the rigid body of the far-field-free law (issue 11).
BARE = edit(edit(BASE.split("[effects]")[0], "k = 1e4\n", ""), "c2 = 20.0\nc3 = 7.4", "c2 = 0.0")


def test_an_undeclared_effect_is_off(tmp_path):
    scene = load_scene(write(tmp_path, BARE))
    effects = scene.problems[0].effects
    assert (effects.spring, effects.shape_coupling, effects.farfield, effects.body_force) == (
        False, False, False, 0.0)
    rows = {row["term"]: row for row in scene.explain()}
    for term in ("spring", "shape coupling", "far field", "body force"):
        assert rows[term]["state"] == "off" and rows[term]["declared"] is False
    assert rows["kinematics"]["declared"] is None  # not an effect


def test_explain_says_what_was_declared(tmp_path):
    text = edit(BASE, "body_force = 0.0\n", "")
    rows = {row["term"]: row for row in load_scene(write(tmp_path, text)).explain()}
    assert rows["far field"]["state"] == "on" and rows["far field"]["declared"] is True
    assert rows["body force"]["state"] == "off" and rows["body force"]["declared"] is False


@pytest.mark.parametrize("old, new, key, words", [
    # a parameter that only an undeclared effect would use
    ("farfield = true\n", "", "drag.c3", "used only by the far field"),
    ("shape_coupling = true\n", "", "drag.c2", "acts only through the shape coupling"),
    ("spring = true\n", "shape_coupling = false\n", "body.k", "used only by the spring"),
    # a contradiction is refused, not resolved silently
    ("spring = true", "spring = false", "effects.shape_coupling", "needs the spring"),
])
def test_parameters_of_undeclared_effects_and_contradictions(tmp_path, old, new, key, words):
    text = edit(BASE, old, new)
    if key == "body.k":  # no spring: the coupling must be off, so c2 is not the first problem
        text = edit(text, "shape_coupling = true\n", "")
    path = write(tmp_path, text)
    with pytest.raises(SpecError) as caught:
        load_scene(path)
    assert caught.value.key == key and words in str(caught.value), str(caught.value)


@pytest.mark.parametrize("old, new, key, words", [
    ("M = 1.0", "M = -1.0", "body.M", "must be > 0"),
    ("m = 8.2", "m = 0", "body.m", "must be > 0"),
    ("k = 1e4", "k = -1e4", "body.k", "must be > 0"),
    ("mu = [0.1, 0.01, 0.001]", "mu = [0.1, -0.01]", "fluid.mu", "entry [1] = -0.01"),
    ("mu = [0.1, 0.01, 0.001]", "mu = -0.1", "fluid.mu", "> 0"),
    ("mu = [0.1, 0.01, 0.001]", "mu = []", "fluid.mu", "non-empty"),
    ("body_force = 0.0", "body_force = 0.0\ngravity = 9.81", "effects.gravity", "unknown key"),
    ('law = "paper"', 'law = "stokes"', "drag.law", "must be one of"),
    ("c1 = 0.1", "c1 = -0.1", "drag.c1", ">= 0"),
    ("c1 = 0.1", 'c1 = "0.1"', "drag.c1", "must be a number"),
    ("c1 = 0.1", "c1 = nan", "drag.c1", "finite"),
    ("spring = true", "spring = 1", "effects.spring", "true or false"),
    ("rtol = 1e-10", "rtol = 1e-15", "run.rtol", ">= 1e-13"),
    ("t_end = 2.0", "t_end = 2.0\nh_ref = 0.5", "run.h_ref", "<= initial.h"),
    ("c3 = 7.4", "c3 = 0.0", "effects.farfield", "drag.c3 is 0"),
    ("k = 1e4", "", "body.k", "required"),
    ("[initial]", "[initial]\nhh = 1", "initial.hh", "allowed here: h, hdot, xi, xidot"),
    ("t_end = 2.0", "t_end = 2.0\nmax_evaluations = 10", "run.max_evaluations", ">= 1000"),
])
def test_bad_input_names_file_and_key(tmp_path, old, new, key, words):
    path = write(tmp_path, edit(BASE, old, new))
    with pytest.raises(SpecError) as caught:
        load_scene(path)
    assert caught.value.key == key and Path(caught.value.path) == path
    assert str(path) in str(caught.value) and f"`{key}`" in str(caught.value)
    assert words in str(caught.value)


@pytest.mark.parametrize("old, new, key, words", [
    # each was an internal error (OverflowError) of the solver's scales, or (h = 1e-300) a
    # negative count of probe points
    ("hdot = -0.5", "hdot = -1e300", None, "is inf: not a positive double"),
    ("xi = 0.0", "xi = 1e300", None, "is inf: not a positive double"),
    ("h = 0.3", "h = 1e300", None, "is inf: not a positive double"),
    ("h = 0.3", "h = 1e-300", "drag", "failed at h = 1e-300"),
])
def test_initial_states_beyond_a_double_are_bad_input(tmp_path, old, new, key, words):
    path = write(tmp_path, edit(BASE, old, new))
    with pytest.raises(SpecError) as caught:
        load_scene(path)
    assert caught.value.key == key and words in str(caught.value)


def test_several_errors_are_all_reported(tmp_path):
    text = edit(edit(BASE, "M = 1.0", "M = -1.0"), "t_end = 2.0", "t_end = 0")
    first, second = r"body\.M`: must be > 0; got -1\.0\. ", r"\(and 1 more: key `run\.t_end`"
    with pytest.raises(SpecError, match=first + second):
        load_scene(write(tmp_path, text))


def test_not_toml_and_missing_file(tmp_path):
    with pytest.raises(SpecError, match="not valid TOML"):
        load_scene(write(tmp_path, "x = ["))
    with pytest.raises(SpecError, match="not found"):
        load_scene(tmp_path / "nothere.toml")


TABLE = edit(BASE, 'law = "paper"\nc1 = 0.1\nc2 = 20.0', 'law = "table"\nfile = "drag.npz"')


def test_missing_table_file(tmp_path, fake_tables):
    with pytest.raises(SpecError) as caught:
        load_scene(write(tmp_path, TABLE))
    assert caught.value.key == "drag.file" and "drag.npz" in str(caught.value)
    assert "does not exist" in str(caught.value)


def test_table_law_with_a_table(tmp_path, fake_tables):
    (tmp_path / "drag.npz").write_bytes(b"")
    scene = load_scene(write(tmp_path, TABLE))
    assert scene.problems[0].law.h_range == (1e-4, 10.0)


def test_table_returning_negative_values_is_refused_at_load(tmp_path, fake_tables):
    (tmp_path / "drag.npz").write_bytes(b"")
    fake_tables.sign = -1.0
    with pytest.raises(SpecError) as caught:
        load_scene(write(tmp_path, TABLE))
    assert caught.value.key == "drag.file" and "returned D = -" in str(caught.value)


def test_parse_scene_from_a_dict_without_a_file():
    scene = parse_scene({"body": {"M": 1, "m": 1}, "fluid": {"mu": 0.1},
                         "drag": {"law": "d2"}, "initial": {"h": 0.3, "hdot": -0.5},
                         "run": {"t_end": 1.0}, "effects": {"spring": False}})
    assert scene.name == "scene" and scene.problems[0].effects.farfield is False
    with pytest.raises(SpecError, match=r"^spec: key `drag\.law`"):
        parse_scene({"body": {"M": 1, "m": 1}, "fluid": {"mu": 0.1}, "drag": {},
                     "initial": {"h": 0.3, "hdot": -0.5}, "run": {"t_end": 1.0}})


def test_every_scene_law_of_the_registry_has_its_section():
    # one registry: the [drag] sections are built from dragkit.ode.laws.LAWS
    from dragkit.ode.laws import LAWS
    from dragkit.scenes import DRAG_SECTIONS

    assert set(DRAG_SECTIONS) == {name for name, entry in LAWS.items() if entry.scene}
    for name, section in DRAG_SECTIONS.items():
        assert set(section.model_fields) == {"law", "c3", *LAWS[name].parameters}


@pytest.mark.parametrize("path", [None, 3.0, ["scene.toml"]])
def test_a_scene_path_that_is_not_a_path_is_bad_input(path):
    from dragkit.errors import InputError

    with pytest.raises(InputError, match="must be given as a path"):  # TypeError before
        load_scene(path)


def test_an_unknown_scene_model_is_refused(tmp_path):
    with pytest.raises(SpecError) as caught:
        load_scene(write(tmp_path, 'model = "granular"\n' + BASE))
    assert caught.value.key == "model" and "'reduced'" in str(caught.value)
