"""FSI scene files (model = "fsi"): the shipped scenes, defaults, every refusal, --explain rows."""

import tomllib
from pathlib import Path

import pytest

from dragkit.errors import SpecError
from dragkit.fsi.control.records import FSIParameters
from dragkit.fsi.io.scene import load_scene, parse, parse_scene

SCENES = Path(__file__).resolve().parents[1] / "scenes"

BASE = {
    "model": "fsi", "dim": 2, "title": "t",
    "body": {"shape": "circle", "radius": 0.2, "rho": 1001.0, "G": 5e4},
    "fluid": {"mu": [0.1], "rho": 1.0},
    "container": {"kind": "box", "width": 0.8, "height": 0.8},
    "initial": {"gap": 0.3, "velocity": -0.5},
    "run": {"t_end": 1.2},
}


def changed(section, key, value):
    data = {k: dict(v) if isinstance(v, dict) else v for k, v in BASE.items()}
    if section is None:
        data[key] = value
    else:
        data.setdefault(section, {})[key] = value
    return data


def test_the_paper_scene_is_the_papers_run():
    # paper §4.2: R = 0.2, centre 0.5 above the bottom, 0.5 m/s down, box 0.8, the materials
    (p,) = load_scene(SCENES / "fsi-paper.toml").parameters
    assert (p.dim, p.radius, p.gap0, p.velocity0) == (2, 0.2, 0.3, -0.5)
    assert (p.rho_s, p.G, p.nu, p.rho_f, p.mu) == (1001.0, 5e4, None, 1.0, 0.1)
    assert (p.container, p.width, p.height, p.t_end) == ("box", 0.8, 0.8, 1.2)
    assert (p.fluid_inertia, p.body_force) == (False, 0.0)


@pytest.mark.parametrize("name, dim, mus, resolution", [
    ("fsi-sweep.toml", 2, [0.1, 0.03, 0.01, 3e-3, 1e-3, 3e-4], 1),
    ("fsi-sweep-3d.toml", 3, [0.1, 0.03, 0.01, 3e-3, 1e-3], 1),
    ("fsi-coarse.toml", 2, [0.1], 0),
])
def test_shipped_scenes_load(name, dim, mus, resolution):
    scene = load_scene(SCENES / name)
    assert [p.mu for p in scene.parameters] == mus
    assert {(p.dim, p.resolution) for p in scene.parameters} == {(dim, resolution)}


def test_parse_gives_one_parameter_set_per_viscosity():
    runs = parse(changed("fluid", "mu", [0.1, 0.0, 1e-3]))
    assert all(isinstance(p, FSIParameters) for p in runs)
    assert [p.mu for p in runs] == [0.1, 0.0, 1e-3]  # 0 = vacuum is allowed
    assert parse(changed("fluid", "mu", 0.05))[0].mu == 0.05  # a single number


def test_undeclared_effects_are_off_and_declared_ones_on():
    (p,) = parse(BASE)
    assert (p.fluid_inertia, p.body_force) == (False, 0.0)
    data = changed("effects", "fluid_inertia", True)
    data["effects"]["body_force"] = 9.81
    (p,) = parse(data)
    assert (p.fluid_inertia, p.body_force) == (True, 9.81)


def test_run_options_reach_the_parameters():
    (p,) = parse(BASE)
    assert (p.stop_after_restitution, p.surface_growth, p.surface_size) == (False, None, None)
    data = changed("run", "surface_growth", 0.03)
    data["run"]["stop_after_restitution"] = True
    data["run"]["surface_size"] = 2e-4
    data["run"]["damping"] = 0.05
    data["run"]["gap_fraction"] = 0.05
    data["run"]["geometry_tol"] = 1e-4
    (p,) = parse(data)
    assert (p.stop_after_restitution, p.surface_growth, p.surface_size) == (True, 0.03, 2e-4)
    assert p.damping == 0.05 and parse(BASE)[0].damping == 0.0
    assert p.gap_fraction == 0.05 and parse(BASE)[0].gap_fraction is None
    assert p.geometry_tol == 1e-4 and parse(BASE)[0].geometry_tol is None


def test_half_space_and_compressible_variant():
    data = changed("container", "kind", "half-space")
    data["container"] = {"kind": "half-space"}
    data["body"]["nu"] = 0.3
    (p,) = parse(data)
    assert (p.container, p.width, p.height, p.nu) == ("half-space", None, None, 0.3)


BAD = [  # (section, key, value, dotted key in the message, a fragment of the message)
    ("body", "colour", "red", "body.colour", "unknown key; allowed here: shape, radius"),
    ("effects", "gravity", 9.81, "effects.gravity",
     "allowed here: fluid_inertia, fluid_convection, body_force"),
    (None, "extra", 1, "extra", "unknown key"),
    ("initial", "gap", 0.0, "initial.gap", "touches or overlaps the wall"),
    ("initial", "gap", -0.1, "initial.gap", "must be > 0"),
    ("container", "width", 0.4, "container.width", "does not fit"),
    ("container", "height", 0.65, "container.height", "lid"),
    ("body", "rho", 0.0, "body.rho", "must be > 0"),
    ("body", "rho", -1001.0, "body.rho", "must be > 0"),
    ("body", "G", 0.0, "body.G", "must be > 0"),
    ("body", "G", -5e4, "body.G", "must be > 0"),
    ("body", "radius", -0.2, "body.radius", "must be > 0"),
    ("body", "nu", 0.5, "body.nu", "must be < 0.5"),
    ("body", "nu", -1.0, "body.nu", "must be > -1"),
    ("body", "shape", "square", "body.shape", "must be 'circle'"),
    ("fluid", "rho", -1.0, "fluid.rho", "must be >= 0"),
    ("fluid", "mu", [0.1, -0.01], "fluid.mu", "entry [1] = -0.01"),
    ("fluid", "mu", [0.1, 0.1], "fluid.mu", "repeats"),
    ("fluid", "mu", [], "fluid.mu", "non-empty"),
    ("effects", "fluid_inertia", "yes", "effects.fluid_inertia", "true or false"),
    ("effects", "fluid_convection", 1, "effects.fluid_convection", "true or false"),
    ("run", "resolution", 4, "run.resolution", "must be <= 3"),
    # 1e-300 underflowed dt^2 (ZeroDivisionError); 1e300 made every step "too small"
    ("run", "t_end", 1e-300, "run.t_end", "times the ball's shear-wave time"),
    ("run", "t_end", 1e300, "run.t_end", "must lie in [2.83e-08, 2.83e+07]"),
    ("run", "resolution", -1, "run.resolution", "must be >= 0"),
    ("run", "resolution", 1.5, "run.resolution", "integer"),
    ("run", "surface_growth", 0.0, "run.surface_growth", "must be > 0"),
    ("run", "surface_growth", 2.0, "run.surface_growth", "must be <= 1"),
    ("run", "surface_size", 0.0, "run.surface_size", "must be > 0"),
    ("run", "surface_size", 0.1, "run.surface_size", "at most the ball mesh's largest edge"),
    ("run", "gap_fraction", 0.0, "run.gap_fraction", "must be > 0"),
    ("run", "gap_fraction", 0.6, "run.gap_fraction", "must be <= 0.5"),
    ("run", "geometry_tol", 0.0, "run.geometry_tol", "must be > 0"),
    ("run", "geometry_tol", 0.1, "run.geometry_tol", "must be <= 0.05"),
    ("run", "damping", -0.1, "run.damping", "must be >= 0"),
    ("run", "damping", 0.3, "run.damping", "must be <= 0.25"),
    ("run", "damping", "a lot", "run.damping", "number"),
    ("run", "stop_after_restitution", "yes", "run.stop_after_restitution", "true or false"),
    ("run", "t_end", 0.0, "run.t_end", "must be > 0"),
    ("run", "frames", [0.5, 2.0], "run.frames", "after run.t_end"),
    ("run", "frames", [0.5, 0.4], "run.frames", "strictly increasing"),
    ("container", "kind", "sphere", "container.kind", "must be one of box, half-space"),
    (None, "dim", 4, "dim", "must be 2 or 3"),
    (None, "model", "reduced", "model", "must be 'fsi'"),
]


@pytest.mark.parametrize("section, key, value, where, fragment", BAD,
                         ids=[f"{b[3]}={b[2]!r}" for b in BAD])
def test_bad_input_names_the_file_and_the_key(section, key, value, where, fragment):
    with pytest.raises(SpecError) as caught:
        parse_scene(changed(section, key, value), "x.toml")
    message = str(caught.value)
    assert message.startswith(f"x.toml: key `{where}`: "), message
    assert fragment in message and "\n" not in message


def test_a_ball_mesh_too_fine_to_build_is_refused_before_meshing():
    # a bottom edge of 1e-7 growing at 1e-9 asked for ~6e6 surface edges: 7.6 GB, then gmsh
    data = changed("run", "surface_size", 1e-7)
    data["run"]["surface_growth"] = 1e-9
    with pytest.raises(SpecError, match=r"key `run.surface_size`: .*~6.3e\+06 surface edges"):
        parse_scene(data, "x.toml")


def test_the_predicted_surface_edges_bound_the_meshes():
    from dragkit.full_model_limits import ball_surface_edges
    from dragkit.meshing.ball import ball_mesh

    # the deepest shipped scene and the default: 799 and 58 edges, predicted 1 076 and 75
    for R, dim, resolution, s0, growth in [(0.2, 3, 0, 4e-5, 0.006), (0.2, 2, 1, None, None)]:
        edges = ball_mesh(R, dim, resolution=resolution, size_bottom=s0,
                          growth=growth).lines["surface"].shape[1]
        predicted = ball_surface_edges(R, resolution, s0, growth)
        assert edges <= predicted <= 1.5 * edges


def test_fluid_inertia_needs_a_fluid_density_and_a_fluid():
    data = changed("effects", "fluid_inertia", True)
    data["fluid"]["rho"] = 0.0
    with pytest.raises(SpecError, match=r"`effects.fluid_inertia`: fluid_inertia needs a fluid"):
        parse_scene(data, "x.toml")
    data["fluid"] = {"mu": [0.1, 0.0], "rho": 1.0}
    with pytest.raises(SpecError, match=r"entry \[1\] = 0.0: fluid_inertia needs a fluid"):
        parse_scene(data, "x.toml")


def test_half_space_refuses_box_sizes():
    data = changed("container", "kind", "half-space")  # width and height still there
    with pytest.raises(SpecError, match=r"key `container.width`: unknown key; allowed here: kind"):
        parse_scene(data, "x.toml")


def test_a_missing_section_is_named():
    data = dict(BASE)
    del data["initial"]
    with pytest.raises(SpecError, match=r"key `initial`: is required"):
        parse_scene(data, "x.toml")


def test_explain_lists_every_term_with_state_and_declaration():
    rows = {row["term"]: row for row in parse_scene(BASE).explain()}
    assert {"solid inertia", "elasticity law", "fluid viscosity", "fluid inertia",
            "body force"} <= set(rows)
    assert rows["fluid inertia"] | {"detail": ""} == {"term": "fluid inertia", "state": "off",
                                                     "declared": False, "detail": ""}
    assert rows["body force"]["state"] == "off" and not rows["body force"]["declared"]
    assert rows["elasticity law"]["state"] == "on" and "neo-Hookean" in rows["elasticity law"][
        "detail"]
    data = changed("effects", "body_force", 0.0)
    assert {r["term"]: r for r in parse_scene(data).explain()}["body force"]["declared"]
    vacuum = {r["term"]: r for r in parse_scene(changed("fluid", "mu", 0.0)).explain()}
    assert vacuum["fluid viscosity"]["state"] == "off"
    assert rows["integrator damping"]["state"] == "off"
    damped = {r["term"]: r for r in parse_scene(changed("run", "damping", 0.05)).explain()}
    assert damped["integrator damping"] | {"detail": ""} == {
        "term": "integrator damping", "state": "on", "declared": True, "detail": ""}


def test_shipped_scene_files_are_valid_toml_with_the_issues_keys():
    data = tomllib.loads((SCENES / "fsi-paper.toml").read_text())
    assert set(data) >= {"model", "dim", "title", "body", "fluid", "container", "initial", "run",
                         "effects"}


def test_frames_default_to_seven_even_times_before_the_end():
    (p,) = parse(BASE)  # the driver adds frames at t_min and t_end
    assert p.snapshot_times == pytest.approx([0.15 * k for k in range(1, 8)])
    (p,) = parse(changed("run", "frames", [0.5]))
    assert p.snapshot_times == (0.5,)
