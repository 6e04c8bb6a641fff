"""Table specs (dragkit.tables.spec): the TOML format, its defaults and its error messages."""

import tomllib

import pytest

from dragkit.errors import SpecError
from dragkit.tables.spec import EXAMPLE, load_spec, parse_spec


def spec_file(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_the_example_of_the_issue(tmp_path):
    spec = load_spec(spec_file(tmp_path, EXAMPLE))
    assert (spec.name, spec.dim, spec.rtol) == ("powerlaw-demo", 3, 1e-5)
    assert spec.points() == [(0.0, 0.01), (0.0, 0.02), (1.0, 0.01), (1.0, 0.02)]
    assert spec.family(1.0).params() == {"kind": "power", "alpha": 2.0, "gamma": 0.5,
                                         "width": 0.5}
    assert spec.as_dict()["grid"] == {"xi": [0.0, 1.0], "h": [0.01, 0.02]}
    assert spec.text == EXAMPLE


def test_spaced_grids_are_rounded_to_12_digits():
    text = EXAMPLE.replace("h = [0.01, 0.02]", "h_min = 1e-4\nh_max = 10\nn = 41").replace(
        "xi = [0.0, 1.0]", "xi_min = -0.01\nxi_max = 0.01\nn_xi = 9")
    spec = parse_spec(tomllib.loads(text))
    assert len(spec.h) == 41 and spec.h[8] == 1e-3 and spec.h[-1] == 10.0  # exact decades
    assert spec.xi == (-0.01, -0.0075, -0.005, -0.0025, 0.0, 0.0025, 0.005, 0.0075, 0.01)


def test_list_family_takes_its_xi_from_the_bodies():
    spec = parse_spec(tomllib.loads(
        'name = "sphere"\ndim = 3\n[family]\nkind = "list"\n[[family.bodies]]\nxi = 0.0\n'
        'kind = "sphere"\nradius = 2.0\n[grid]\nh = [0.1]\n'))
    assert spec.xi == (0.0,) and spec.family(0.0).params() == {"kind": "sphere", "radius": 2.0}


def test_exponent_family_gets_the_dimension_of_the_spec():
    spec = parse_spec(tomllib.loads(
        'name = "d1"\ndim = 2\n[family]\nkind = "exponent"\np0 = 1.5\np1 = 20.0\n'
        '[grid]\nxi = [0.01]\nh = [0.1]\n'))
    assert spec.family(0.01).alpha == pytest.approx(1.7 / 1.3)  # N = 2: alpha = p/(3-p)


@pytest.mark.parametrize("change, key, message", [
    (("dim = 3", 'dim = "3"'), "dim", "must be 2 or 3; got '3'"),
    (("alpha0 = 1.0", "alpha0 = true"), "family.alpha0", "must be a number; got True"),
    (('kind = "linear"', 'kind = "spline"'), "family.kind", "must be one of exponent, linear"),
    (("width = 0.5", "width = 0.5\nwidht = 1"), "family.widht",
     "unknown key; allowed here: kind, alpha0, alpha1"),
    (("[grid]", "[grid]\nstep = 2"), "grid.step", "unknown key"),
    (("h = [0.01, 0.02]", "h = []"), "grid.h", "is empty"),
    (("h = [0.01, 0.02]", "h = [0.01, -0.02]"), "grid.h[1]", "must be > 0; got -0.02"),
    (("h = [0.01, 0.02]", "h = [0.01, 0.01]"), "grid.h", "repeats 0.01"),
    (("h = [0.01, 0.02]", "h_min = 0.01"), "grid", "go together; missing h_max, n"),
    (("rtol = 1e-5", "rtol = 0.5"), "rtol", "must be <= 0.1; got 0.5"),
    (('name = "powerlaw-demo"', 'name = "../x"'), "name", "must be a file name"),
    (("alpha1 = 1.0", "alpha1 = -2.0"), "family", "no valid body at xi = 1"),
    (("xi = [0.0, 1.0]", ""), "grid.xi", "required for a linear or exponent family"),
    # a grid of 1e8 gaps hung in validation; 1e21 gave numpy's "Maximum allowed size exceeded"
    (("h = [0.01, 0.02]", "h_min = 0.01\nh_max = 0.1\nn = 100000000"), "grid.n",
     "must be <= 100000; got 100000000"),
    (("h = [0.01, 0.02]", "h_min = 0.01\nh_max = 0.1\nn = 60000"), "grid",
     "60000 gaps x 2 xi = 120000 points; a table holds at most 100000"),
])
def test_errors_name_the_file_and_the_key(tmp_path, change, key, message):
    path = spec_file(tmp_path, EXAMPLE.replace(*change))
    with pytest.raises(SpecError) as caught:
        load_spec(path)
    assert caught.value.key == key
    assert str(caught.value).startswith(f"{path}: key `{key}`: ")
    assert message in str(caught.value)


def test_every_problem_is_reported(tmp_path):
    path = spec_file(tmp_path, EXAMPLE.replace("dim = 3", "dim = 4").replace(
        "h = [0.01, 0.02]", "h = [-1.0]").replace("alpha0 = 1.0", ""))
    with pytest.raises(SpecError) as caught:
        load_spec(path)
    text = str(caught.value)
    for key in ("dim", "grid.h[0]", "family.alpha0"):
        assert f"`{key}`" in text
    assert "(and 2 more" in text


def test_list_family_errors():
    base = 'name = "s"\ndim = 3\n[family]\nkind = "list"\n[[family.bodies]]\nxi = 0.0\n'
    with pytest.raises(SpecError, match=r"`family.bodies\[0\]`: a sphere body takes radius"):
        parse_spec(tomllib.loads(base + 'kind = "sphere"\nalpha = 2.0\n[grid]\nh = [0.1]\n'))
    with pytest.raises(SpecError, match="`grid.xi`: the list family has no body at xi = 1"):
        parse_spec(tomllib.loads(base + 'kind = "sphere"\n[grid]\nh = [0.1]\nxi = [1.0]\n'))


def test_unreadable_and_malformed_files(tmp_path):
    with pytest.raises(SpecError, match=r"missing\.toml: spec file not found"):
        load_spec(tmp_path / "missing.toml")
    with pytest.raises(SpecError, match="cannot read the spec file"):
        load_spec(tmp_path)  # a directory
    with pytest.raises(SpecError, match=r"s\.toml: not valid TOML: .*line 1"):
        load_spec(spec_file(tmp_path, "name = \n"))
