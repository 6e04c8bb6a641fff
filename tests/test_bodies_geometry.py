"""The new bodies without FEM: spheroid, flat and profile shapes, the profile format and
its validator, the outline pieces, and the exact references (Oberbeck, Brenner 1962, Stefan)."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from dragkit.errors import InputError
from dragkit.geometry import (
    EllipseArc,
    FlatBody,
    PowerBody,
    Profile,
    Segment,
    Sphere,
    Spheroid,
    make_body,
    read_profile,
)
from dragkit.lubrication import body_lubrication_drag, near_contact_drag, stefan_drag
from dragkit.reference import brenner_drag, brenner_wall_correction, oberbeck_drag


def circle_points(n, R=1.0):
    t = np.linspace(-np.pi / 2, np.pi / 2, n)
    x, z = R * np.cos(t), R * (1 + np.sin(t))
    x[0] = x[-1] = z[0] = 0.0
    return x, z


def write_csv(path, x, z, header="x,z", comments=("# a test profile",)):
    lines = [*comments, header, *(f"{float(a)!r},{float(b)!r}" for a, b in zip(x, z))]
    path.write_text("\n".join(lines) + "\n")
    return path


# --- spheroid ---------------------------------------------------------------------------
def test_spheroid_profile_and_local_law():
    body = Spheroid(a=2.0, b=0.5)
    x = np.array([1e-8, 0.3, 1.0, 1.9])
    # Source: the ellipse (x/a)^2 + ((z - b)/b)^2 = 1 solved for the lower branch.
    assert_allclose(body.profile(x), 0.5 - 0.5 * np.sqrt(1 - (x / 2) ** 2), rtol=1e-9,
                    atol=1e-16)
    assert body.local_law == (1.0, 0.5 / 8.0)  # gamma = b / (2 a^2)
    assert (body.half_width, body.height) == (2.0, 1.0)
    eps = 1e-7  # the slope is the derivative of the profile
    assert_allclose(body.slope(1.0), (body.profile(1 + eps) - body.profile(1 - eps)) / 2e-7,
                    rtol=1e-7)


def test_spheroid_with_equal_axes_is_the_sphere():
    # a = b uses the very circle of Sphere, so meshes and drags coincide
    assert Spheroid(a=1.5, b=1.5).outline == Sphere(1.5).outline
    x = np.linspace(0, 1.4, 9)
    assert_allclose(Spheroid(a=1.5, b=1.5).profile(x), Sphere(1.5).profile(x), rtol=1e-15)


@pytest.mark.parametrize("a, b", [(1.0, 0.05), (0.05, 1.0), (1.0, 2.0)])
def test_ellipse_piece_places_points_on_the_curve(a, b):
    piece = EllipseArc(centre=b, a=a, b=b, start=-math.pi / 2, stop=math.pi / 2).lifted(0.1)
    t = np.linspace(-1.5, 1.5, 11)
    x, z = piece.point(t)
    px, pz = piece.project(x * 1.001, z + 1e-4)
    assert_allclose((px / a) ** 2 + ((pz - b - 0.1) / b) ** 2, 1.0, rtol=1e-14)
    mx, mz = piece.midpoint(np.vstack([x[:-1], z[:-1]]), np.vstack([x[1:], z[1:]]))
    assert_allclose(mx, a * np.cos(0.5 * (t[:-1] + t[1:])), rtol=1e-13, atol=1e-15)
    # the distance is the Euclidean one (Newton's nearest point): a point on the normal
    nx, nz = np.cos(t[3]) / a, np.sin(t[3]) / b
    scale = 0.01 / math.hypot(nx, nz)
    assert_allclose(piece.distance(x[3] + nx * scale, z[3] + nz * scale), 0.01, rtol=1e-9)
    # the curvature radius of an ellipse at the end of the a axis is b^2 / a
    assert_allclose(piece.lifted(-0.1).curvature_radius(2 * a, b), b * b / a, rtol=1e-12)


@pytest.mark.parametrize("kwargs", [{"a": 0.0, "b": 1.0}, {"a": 1.0, "b": -2.0}])
def test_spheroid_refuses_non_positive_semi_axes(kwargs):
    with pytest.raises(InputError, match="must be a finite number > 0"):
        Spheroid(**kwargs)


# --- flat -------------------------------------------------------------------------------
def test_flat_body_shape_is_exactly_as_documented():
    body = FlatBody(a=0.5, r_edge=0.1)
    bottom, edge, dome = body.outline
    assert isinstance(bottom, Segment) and (bottom.x0, bottom.x1) == (0.0, 0.5)
    assert_allclose(edge.point(edge.start), (0.5, 0.0), atol=1e-15)
    assert_allclose(edge.point(edge.stop), dome.point(dome.start), atol=1e-15)  # joint
    assert_allclose(dome.point(dome.stop), (0.0, 0.7), atol=1e-15)  # top on the axis
    x = np.array([0.0, 0.25, 0.5, 0.55, 0.59])
    assert_allclose(body.profile(x), [0, 0, 0, 0.1 - math.sqrt(0.01 - 0.0025),
                                      0.1 - math.sqrt(0.01 - 0.0081)],
                    rtol=1e-12, atol=1e-17)
    assert body.contact_radius == 0.5 and body.lower_joints == (0.5,)


def test_flat_lubrication_tends_to_stefan():
    # Source: Stefan's law is the Reynolds drag of the constant gap h on [0, a]; the rounded
    # edge adds the region within sqrt(2 r h) of x = a, a relative O(sqrt(r h)/a) excess.
    body = FlatBody(a=0.5, r_edge=0.1)
    for dim in (2, 3):
        excess = [body_lubrication_drag(body, h, dim).value / stefan_drag(h, 0.5, dim) - 1
                  for h in (1e-4, 1e-6, 1e-8)]
        assert all(e > 0 for e in excess) and excess[2] < 1e-2
        # the excess falls like sqrt(h): 10x per two decades
        assert_allclose(excess[0] / excess[1], 10.0, rtol=0.1)
        assert near_contact_drag(body, 1e-4, dim) == stefan_drag(1e-4, 0.5, dim)


# --- profile ----------------------------------------------------------------------------
def test_profile_of_a_circle_is_the_sphere_to_its_sampling_accuracy():
    x, z = circle_points(129)
    body = Profile(x=tuple(x), z=tuple(z))
    grid = np.linspace(0, 0.95, 500)
    error = np.abs(body.profile(grid) - Sphere(1.0).profile(grid)).max()
    # Source: clamped cubic-spline interpolation errors O(spacing^4): 5.8e-9 measured with
    # the spacing pi/128; the curvature at the axis is only O(spacing^2) (gamma below).
    assert error < 1e-8
    assert_allclose(body.local_law[1], 0.5, rtol=1e-4)
    assert body.shape.smoothness == "C2"
    # even about the axis: z' = 0 and x'' = 0 at both ends
    assert abs(body.shape.dz(0.0)) < 1e-15 and abs(body.shape.ddx(body.shape.T)) < 1e-12


def test_profile_local_law_is_that_of_the_sampled_shape():
    # data sampled from psi = 0.5 x^3 (a power body, alpha = 2): the spline's own quadratic
    # term vanishes, so the law comes from the first points; a sphere's is quadratic
    body = PowerBody(alpha=2.0, gamma=0.5, width=0.5)
    x = np.concatenate([np.linspace(0, 0.5, 51), 0.5 * np.ones(1)])[:-1]
    graph, arc = body.outline
    angles = np.linspace(arc.start, arc.stop, 40)[1:]
    profile = Profile(x=tuple(np.concatenate([x, arc.radius * np.cos(angles[:-1]), [0.0]])),
                      z=tuple(np.concatenate([0.5 * x**3, arc.centre + arc.radius
                                              * np.sin(angles)])))
    assert_allclose(profile.local_law, (2.0, 0.5), rtol=1e-9)
    assert_allclose(Profile(*(tuple(v) for v in circle_points(129))).local_law, (1.0, 0.5),
                    rtol=1e-4)


def test_profile_sampling_error_falls_with_the_spacing_squared():
    # The estimate follows the O(spacing^2) curvature error at the axis (near contact).
    coarse = Profile(*(tuple(v) for v in circle_points(33))).sampling_error(1e-4, 3)
    fine = Profile(*(tuple(v) for v in circle_points(129))).sampling_error(1e-4, 3)
    assert 8 < coarse / fine < 32


def test_profile_of_a_flat_body_falls_back_to_the_c1_spline():
    # a C^2 spline through a flat bottom rings below the wall; the Akima spline stays flat
    body = FlatBody(a=0.5, r_edge=0.1)
    x = np.concatenate([np.linspace(0, 0.5, 11), 0.5 + 0.1 * np.sin(np.linspace(0, 1.5, 12))[1:],
                        0.6 * np.cos(np.linspace(0, np.pi / 2, 12))])
    z = np.concatenate([np.zeros(11), 0.1 - 0.1 * np.cos(np.linspace(0, 1.5, 12))[1:],
                        0.1 + 0.6 * np.sin(np.linspace(0, np.pi / 2, 12))])
    keep = np.concatenate([[True], np.hypot(np.diff(x), np.diff(z)) > 1e-9])
    profile = Profile(x=tuple(x[keep]), z=tuple(z[keep]))
    assert profile.shape.smoothness == "C1"
    assert np.all(profile.profile(np.linspace(0, 0.5, 50)) == 0.0)
    # a flat start is a contact disk: Stefan's law is its asymptote, exponent -3
    assert profile.contact_radius == 0.5 and profile.local_law == (math.inf, 0.0)
    assert near_contact_drag(profile, 1e-6, 3) == stefan_drag(1e-6, 0.5, 3)
    assert body.profile(0.55) == pytest.approx(float(profile.profile(0.55)), rel=2e-2)


def test_profile_file_round_trip(tmp_path):
    x, z = circle_points(17)
    path = write_csv(tmp_path / "snap.csv", x, z, header="x,z,extra",
                     comments=("# written by a test", "# second comment"))
    path.write_text(path.read_text().replace("\n0.0,0.0\n", "\n0.0,0.0,1\n"))
    rx, rz = read_profile(path)
    assert_allclose(rx, x) and assert_allclose(rz, z)
    body = make_body("profile", file=path)
    assert body.name == "snap" and len(body.x) == 17
    again = make_body(**body.params())  # params carry the points: tables rebuild the body
    assert again.x == body.x and again.z == body.z
    assert make_body("profile", points=(x, z)).x == body.x


BAD_PROFILES = {
    "too few": ((0, 1, 0), (0, 1, 2), "at least 4 points"),
    "nan": ((0, 0.5, np.nan, 0), (0, 0.2, 1, 2), "point 2 .* not finite"),
    "negative x": ((0, 0.5, -1, 0.5, 0), (0, 0.2, 1, 1.5, 2), "point 2 .* x < 0"),
    "start off axis": ((0.1, 0.5, 1, 0), (0, 0.2, 1, 2), "first point must be the bottom"),
    "end off axis": ((0, 0.5, 1, 0.2), (0, 0.2, 1, 2), "last point must be the top"),
    # below the bottom point is a dimple on the lower surface (test_bodies_dimple.py), not above
    "below off the lower surface": ((0, 0.5, 1, 0.9, 0), (0, 0.2, 1, -0.1, 2),
                                    "point 3 .* not on the lower surface"),
    "top below the bottom": ((0, 0.5, 1, 0.5, 0), (1, 1.2, 2, 2.5, 0.5),
                             "last point must be the top point"),
    "unsorted": ((0, 0.9, 0.3, 1, 0), (0, 0.3, 0.02, 1, 2), "not single-valued near the wall"),
    "crossing": ((0, 1, 1.2, 0.2, 1.5, 0), (0, 0.2, 1, 0.5, 0.6, 2), "intersects itself"),
    "coinciding": ((0, 0.5, 0.5, 1, 0), (0, 0.2, 0.2, 1, 2), "points 1 and 2 coincide"),
}


@pytest.mark.parametrize("case", sorted(BAD_PROFILES))
def test_bad_profiles_are_refused_naming_the_point(case):
    x, z, message = BAD_PROFILES[case]
    with pytest.raises(InputError, match=message):
        Profile(x=tuple(x), z=tuple(z))


def test_bad_profile_files(tmp_path):
    x, z = circle_points(9)
    with pytest.raises(InputError, match="missing z"):
        read_profile(write_csv(tmp_path / "a.csv", x, z, header="x,y"))
    bad = write_csv(tmp_path / "b.csv", x, z)
    bad.write_text(bad.read_text().replace("\n0.0,0.0\n", "\n0.0,zero\n"))
    with pytest.raises(InputError, match="line 3: expected two numbers"):
        read_profile(bad)
    with pytest.raises(InputError, match="cannot read the profile"):
        read_profile(tmp_path / "missing.csv")
    huge = tmp_path / "d.csv"  # 3e5 points took 1.6 GB and 80 s to prepare a mesh
    huge.write_text("x,z\n" + "0.5,0.5\n" * 100_001)
    with pytest.raises(InputError, match="at most 100000 points; got 100001"):
        Profile(*read_profile(huge))
    binary = tmp_path / "c.csv"
    binary.write_bytes(bytes(range(256)))  # was an internal error (UnicodeDecodeError)
    with pytest.raises(InputError, match="not UTF-8 text"):
        read_profile(binary)


def test_make_body_knows_the_new_kinds():
    assert make_body("spheroid", a=1.0, b=0.5).params() == {"kind": "spheroid", "a": 1.0,
                                                             "b": 0.5}
    assert make_body("flat", a=0.5, r_edge=0.1).label() == "a=0.5 r_edge=0.1"
    with pytest.raises(InputError, match="exactly one of `file`"):
        make_body("profile")
    for kind in ([], {}, None):  # a TypeError (unhashable) before
        with pytest.raises(InputError, match="`body` must be one of"):
            make_body(kind)
    with pytest.raises(InputError, match="takes a, b"):
        make_body("spheroid", a=1.0, radius=2.0)


# --- references -------------------------------------------------------------------------
def test_oberbeck_limits_and_values():
    # Sphere (a = b): Stokes' 6 pi a; broadside disk (b -> 0): 16 a (Happel & Brenner 4-26).
    assert oberbeck_drag(2.0, 2.0) == 6 * math.pi * 2.0
    assert_allclose(oberbeck_drag(1.0, 1e-8), 16.0, rtol=1e-7)
    for b in (1 - 1e-6, 1 + 1e-6):  # the series branch joins the sphere smoothly
        assert_allclose(oberbeck_drag(1.0, b), 6 * math.pi * (4 + b) / 5, rtol=1e-11)
    # Tabulated correction factors F / (6 pi a) (Happel & Brenner Table 4-26.1 style values,
    # recomputed from the closed forms): oblate b/a = 0.5: 0.9053; prolate b/a = 2: 1.2039.
    assert_allclose(oberbeck_drag(1.0, 0.5) / (6 * math.pi), 0.90530526, rtol=1e-7)
    assert_allclose(oberbeck_drag(0.5, 1.0) / (3 * math.pi), 1.20394099, rtol=1e-7)
    # needle (b >> a): F -> 4 pi b / (ln(2b/a) - 1/2) (slender-body limit)
    assert_allclose(oberbeck_drag(1.0, 1e6) / (4 * math.pi * 1e6 / (math.log(2e6) - 0.5)),
                    1.0, rtol=1e-2)


def test_brenner_wall_correction_recovers_lorentz_from_the_exact_sphere():
    # The fit that the FEM test uses, applied to Brenner's exact sphere drag (k = R = 1):
    # D/F_inf - 1 = c1/d + c2/d^2 + c3/d^3 over d = 10..50 recovers c1 = 9/8 to 2e-4
    # (measured 1.125224; 1.125463 over d = 8..40).
    d = np.array([10.0, 15.0, 22.0, 33.0, 50.0])
    ratio = np.array([brenner_drag(di - 1.0) for di in d]) / (6 * math.pi) - 1
    c1 = np.linalg.lstsq(np.stack([1 / d, 1 / d**2, 1 / d**3], 1), ratio, rcond=None)[0][0]
    assert_allclose(c1, 9 / 8, rtol=4e-4)
    assert_allclose(brenner_wall_correction(6 * math.pi, 1e8), 1 + 9 / 8e8, rtol=1e-15)


def test_power_body_joint_is_a_lubrication_breakpoint():
    assert PowerBody(alpha=2.0).lower_joints == (0.5,)
