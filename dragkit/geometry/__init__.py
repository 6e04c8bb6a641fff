"""Bodies near a plane wall: lower-surface profiles, gap functions, outlines (numpy, scipy).

Every body is symmetric about the axis x = 0 (N = 2: the plane of symmetry;
N = 3: the axis of rotation) and its lowest point lies on that axis, except a
``profile`` with a dimple (lowest point at x = ``lowest_x`` > 0, a ring in N = 3).
Coordinates are (x, z) in the meridian half-plane x >= 0, with the wall at
z = 0. A body is described at height h = 0; ``gap(x, h)`` shifts it.

Profile and gap (paper §2.3, eqs. eq:drag1 and gh+):

    psi(x)    = height of the lower surface above the lowest point (psi >= 0),
    g(x; h)   = h + psi(x)   for 0 <= x <= lower_width.

Bodies (``make_body(kind, **params)``)
--------------------------------------
sphere (radius)           :class:`Sphere`: psi = R - sqrt(R^2 - x^2); N = 2 a circular cylinder
power (alpha, gamma, width)  :class:`PowerBody`: gamma x^(1+alpha) for x <= w, a tangent arc above
spheroid (a, b)           :class:`Spheroid`: semi-axes a (horizontal), b (vertical);
                          N = 2 an elliptic cylinder
flat (a, r_edge)          :class:`FlatBody`: a flat bottom of radius a, edges rounded with
                          r_edge, a dome of radius a + r_edge on top
profile (file | points)   :class:`Profile`: the spline through the points of the half outline

Modules: :mod:`.pieces` (the outline curves), :mod:`.spline` (the profile's
spline), :mod:`.body` (the interface), one module per body kind.
"""

from __future__ import annotations

from ..errors import InputError
from .body import Body
from .classic import PowerBody, Sphere
from .flat import FlatBody
from .pieces import Arc, EllipseArc, Graph, Segment
from .points import check_points, read_profile
from .profile import Profile
from .spheroid import Spheroid
from .spline import SplineCurve

__all__ = [
    "BODIES", "Arc", "Body", "EllipseArc", "FlatBody", "Graph", "PowerBody", "Profile",
    "Segment", "Sphere", "Spheroid", "SplineCurve", "check_points", "make_body", "read_profile",
]

BODIES = {"sphere": Sphere, "power": PowerBody, "spheroid": Spheroid, "flat": FlatBody,
          "profile": Profile}


def make_body(kind: str, **params) -> Body:
    """Build a body by name: ``make_body("sphere", radius=1)``, ``make_body("power", alpha=2)``,
    ``make_body("spheroid", a=1, b=0.5)``, ``make_body("flat", a=0.5, r_edge=0.1)``,
    ``make_body("profile", file="shape.csv")`` or ``make_body("profile", points=(x, z))``.

    Parameters that are None take their defaults; unknown names raise InputError.
    """
    if not isinstance(kind, str) or kind not in BODIES:
        raise InputError(f"`body` must be one of {', '.join(sorted(BODIES))}; got {kind!r}.")
    given = {k: v for k, v in params.items() if v is not None}
    if kind == "profile":
        return _make_profile(**given)
    cls = BODIES[kind]
    allowed = {f for f in cls.__dataclass_fields__ if f != "kind"}
    unknown = sorted(set(given) - allowed)
    if unknown:
        raise InputError(
            f"The {kind} body takes {', '.join(sorted(allowed))}; got also {', '.join(unknown)}."
        )
    return cls(**given)


def _make_profile(file=None, points=None, x=None, z=None, name: str = "", **unknown) -> Profile:
    if unknown:
        raise InputError(f"The profile body takes file, or points=(x, z) (or x and z), and "
                         f"name; got also {', '.join(sorted(unknown))}.")
    if points is not None:
        if x is not None or z is not None or len(points) != 2:
            raise InputError("give the profile's points as points=(x, z), two sequences.")
        x, z = points
    sources = [file is not None, x is not None or z is not None]
    if sum(sources) != 1:
        raise InputError("the profile body needs exactly one of `file` (a CSV with columns "
                         "x,z) or `points` = (x, z).")
    if file is not None:
        return Profile.from_file(file)
    if x is None or z is None:
        raise InputError("the profile body needs both x and z.")
    return Profile(x=tuple(x), z=tuple(z), name=name)
