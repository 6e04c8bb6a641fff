"""The run's bookkeeping: samples, the minimum gap, rebound and restitution (records.py).

``History`` turns accepted states into :class:`~.records.Sample` rows (full-body
energies: meridian values times ``geometry_factor``) and keeps what the result needs:
h_min and t_min (refined by the parabola through the three samples around the smallest
one), the interface at h_min, the profiles at the snapshot times, and the centre-of-mass
speed when the gap first comes back up through its initial value (the restitution).
"""

from __future__ import annotations

from dataclasses import astuple, dataclass, field, fields

import numpy as np

from .records import Sample

SAMPLE_FIELDS = tuple(f.name for f in fields(Sample))
# what h_min and t_min are in every file of a run (run.json, the series' header, Fig. 2's table)
H_MIN_DEFINITION = ("the vertex of the parabola through the lowest sample of h and its two "
                    "neighbours (the lowest sample where there is no vertex between them); the "
                    "series' h column holds the samples")


@dataclass
class History:
    """Everything recorded so far (plain data: it goes into the checkpoints)."""

    gap0: float
    speed0: float  # |incoming centre-of-mass speed| at the initial gap
    energy0: float  # full-body initial energy
    samples: list[Sample] = field(default_factory=list)
    profile_at_h_min: np.ndarray | None = None
    profiles: dict[float, np.ndarray] = field(default_factory=dict)
    restitution: float | None = None
    steps: int = 0
    remeshes: int = 0
    rejected: int = 0
    # the rejected steps by cause: a StepError's (newton, solve, geometry, mesh), "unresolved"
    # (the mesher could not resolve the gap at that dt) and "growth" (the step changed the
    # gap or the predicted shape by more than the step control allows)
    rejected_by: dict[str, int] = field(default_factory=dict)
    seconds: float = 0.0
    cost: dict[str, float] = field(default_factory=lambda: {"mesh": 0.0, "assembly": 0.0,
                                                            "solve": 0.0})
    refinements: list[dict] = field(default_factory=list)  # RunResult.refinements so far

    def add(self, sample: Sample, profile: np.ndarray) -> bool:
        """Record an accepted step; True if it is the new minimum of the gap."""
        previous = self.samples[-1] if self.samples else None
        self.samples.append(sample)
        lowest = sample.h <= min(s.h for s in self.samples)
        if lowest:
            self.profile_at_h_min = profile
        if (self.restitution is None and previous is not None and self.past_minimum
                and previous.h < self.gap0 <= sample.h):
            weight = (self.gap0 - previous.h) / (sample.h - previous.h)
            outgoing = previous.w_c + weight * (sample.w_c - previous.w_c)
            self.restitution = float(outgoing / self.speed0) if self.speed0 > 0 else None
        return lowest

    @property
    def past_minimum(self) -> bool:
        return bool(self.samples) and self.samples[-1].h > min(s.h for s in self.samples)

    def minimum(self) -> tuple[float, float]:
        """(h_min, t_min): the smallest sample, refined by the parabola through its neighbours."""
        h = np.array([s.h for s in self.samples])
        t = np.array([s.t for s in self.samples])
        k = int(np.argmin(h))
        if 0 < k < h.size - 1:
            (t0, t1, t2), (h0, h1, h2) = t[k - 1: k + 2], h[k - 1: k + 2]
            # the parabola's vertex (divided differences)
            d01, d12 = (h1 - h0) / (t1 - t0), (h2 - h1) / (t2 - t1)
            c = (d12 - d01) / (t2 - t0)
            if c > 0:
                t_min = 0.5 * (t0 + t1) - d01 / (2 * c)
                if t0 <= t_min <= t2:
                    h_min = h0 + d01 * (t_min - t0) + c * (t_min - t0) * (t_min - t1)
                    return float(min(h_min, h1)), float(t_min)
        return float(h[k]), float(t[k])

    def rebound(self) -> bool:
        """The centre of mass moves up after t_min (by more than 1 % of the incoming speed)."""
        _, t_min = self.minimum()
        after = [s.w_c for s in self.samples if s.t > t_min]
        return bool(after) and max(after) > 0.01 * self.speed0

    def table(self) -> np.ndarray:
        """The samples as a (steps, fields) array (for checkpoints)."""
        return samples_table(self.samples)


# the share of the radius beyond which a lowest point is at the rim, not on the axis
RIM_X = 0.05


def minima_by_mechanism(samples: list[Sample], radius: float) -> dict:
    """The axis (dimple centre) gap and the rim minimum, each with its time (issue 29):

    h_axis, t_axis   the lowest gap on the axis over the run (a sample)
    h_rim, t_rim,    the lowest gap of the samples whose lowest point lies more than
    x_rim            RIM_X R from the axis, with that distance (None: never off the axis)
    x_min            the distance from the axis of the lowest point at the lowest sample
    """
    out = dict.fromkeys(("h_axis", "t_axis", "h_rim", "t_rim", "x_rim", "x_min"))
    if not samples:
        return out
    lowest = min(samples, key=lambda s: s.h)
    out["x_min"] = lowest.x_min
    axis = [s for s in samples if np.isfinite(s.h_axis)]
    if axis:
        best = min(axis, key=lambda s: s.h_axis)
        out |= {"h_axis": best.h_axis, "t_axis": best.t}
    rim = [s for s in samples if s.x_min > RIM_X * radius]
    if rim:
        best = min(rim, key=lambda s: s.h)
        out |= {"h_rim": best.h, "t_rim": best.t, "x_rim": best.x_min}
    return out


NECK_PLATEAU = 0.97  # of the largest x_min: the neck's outermost position, the flat's rim
WIGGLE_DEGREE = 3  # the smooth trend of the gap within the plateau (its fall and rise)
TREND_POINTS = 1001  # where the trend is lowest: to 1e-3 of the plateau


def neck_plateau(t: np.ndarray, h: np.ndarray, x_min: np.ndarray,
                 w_c: np.ndarray | None = None) -> dict:
    """When the lowest point's distance from the axis (the neck, ``x_min``) first reached
    NECK_PLATEAU of its largest value and when it last left it: the span in which the neck
    sits at the rim of the flat, between the contact's spreading and its retraction, and how
    the gap ``h`` rings in it (samples at times ``t``; empty where the lowest point never
    leaves the axis):

    neck_arrival, neck_departure   the span; a rim minimum at the arrival comes as the edge
                                   arrives, the turning gap (:func:`.regime.turning_gap`)
                                   assumes one near its middle, where the edge turns
    neck_dips                      the gap's local minima in the span (1: a smooth fall
                                   and rise)
    neck_wiggle                    the RMS distance of its samples from a cubic in t (the
                                   trend of its fall and rise), over the lowest of them
    neck_trend_lowest              where in the span that trend is lowest (0 the arrival,
                                   1 the departure)

    and, given the centre of mass's vertical velocity ``w_c`` at the same times, when the
    ball turns (the largest compression, where w_c first rises through zero; linear between
    samples), which is when the turning gap assumes the neck is thinnest:

    neck_turn                      where in the span the ball turns (0 the arrival)
    neck_at_turn                   the gap there (linear between samples) over the span's
                                   lowest sample: 1 where the neck is thinnest at the turn,
                                   above 1 where it thinned on after it or had opened by then

    The undamped ball rings: at low viscosity the rim's minimum is the deepest of several
    dips, and the wiggle about the trend decides which dip wins and by how much, which is
    why it enters the ladder's noise (:func:`dragkit.fsi.io.ladder.noise_floor`).
    """
    t, h, x_min = (np.asarray(a, dtype=float) for a in (t, h, x_min))
    if not x_min.size or x_min.max() <= 0:
        return {}
    near = np.flatnonzero(x_min >= NECK_PLATEAU * x_min.max())
    found = {"neck_arrival": float(t[near[0]]), "neck_departure": float(t[near[-1]])}
    span = slice(near[0], near[-1] + 1)
    if w_c is not None and (turn := _turn(t, np.asarray(w_c, dtype=float))) is not None:
        width = found["neck_departure"] - found["neck_arrival"]
        found["neck_turn"] = float((turn - found["neck_arrival"]) / width) if width > 0 else None
        found["neck_at_turn"] = float(np.interp(turn, t, h) / h[span].min())
    t, h = t[span], h[span]
    if t.size > WIGGLE_DEGREE + 1:
        fit = np.polynomial.Polynomial.fit(t, h, WIGGLE_DEGREE)
        found["neck_dips"] = int(np.sum((h[1:-1] < h[:-2]) & (h[1:-1] < h[2:])))
        found["neck_wiggle"] = float(np.sqrt(np.mean((h - fit(t)) ** 2)) / h.min())
        share = np.linspace(0.0, 1.0, TREND_POINTS)
        found["neck_trend_lowest"] = float(share[np.argmin(fit(t[0] + share * (t[-1] - t[0])))])
    return found


def _turn(t: np.ndarray, w_c: np.ndarray) -> float | None:
    """When ``w_c`` first rises through zero (linear between samples), None if it never does."""
    rising = np.flatnonzero((w_c[:-1] < 0.0) & (w_c[1:] >= 0.0))
    if not rising.size:
        return None
    i = rising[0]
    return float(t[i] - w_c[i] * (t[i + 1] - t[i]) / (w_c[i + 1] - w_c[i]))


IMPACT_GAP = 0.1  # the impact restitution is taken at this gap, in units of R


def restitution_at(samples: list[Sample], gap: float, t_min: float) -> float | None:
    """The centre of mass's outgoing over incoming speed where h crosses ``gap`` going up after
    ``t_min`` and going down before it (linear between samples); None without both.

    At the initial gap (the run's ``restitution``) it includes the bulk drag of both legs;
    at a small gap (IMPACT_GAP R, :func:`impact_restitution`) it measures the impact itself,
    as the experiments' restitution does (Joseph et al. 2001, Gondret et al. 2002).
    """
    def crossing(pairs, downward: bool):
        for a, b in pairs:
            if (a.h > gap >= b.h) if downward else (a.h < gap <= b.h):
                weight = (gap - a.h) / (b.h - a.h)
                return a.w_c + weight * (b.w_c - a.w_c)
        return None

    before = [(a, b) for a, b in zip(samples, samples[1:]) if b.t <= t_min]
    after = [(a, b) for a, b in zip(samples, samples[1:]) if a.t >= t_min]
    incoming, outgoing = crossing(before[::-1], True), crossing(after, False)
    if incoming is None or outgoing is None or incoming >= 0:
        return None
    return float(outgoing / -incoming)


def impact_restitution(samples: list[Sample], radius: float, t_min: float) -> float | None:
    """:func:`restitution_at` the gap IMPACT_GAP R."""
    return restitution_at(samples, IMPACT_GAP * radius, t_min)


def samples_table(samples: list[Sample]) -> np.ndarray:
    """Samples as a (steps, fields) float array, columns in SAMPLE_FIELDS order."""
    return np.array([astuple(s) for s in samples], dtype=float).reshape(-1, len(SAMPLE_FIELDS))


def samples_from(table: np.ndarray) -> list[Sample]:
    """The samples of :func:`samples_table`'s array; ValueError if its shape is not one."""
    table = np.asarray(table, dtype=float)
    if table.ndim != 2 or table.shape[1] != len(SAMPLE_FIELDS):
        raise ValueError(f"a table of samples has {len(SAMPLE_FIELDS)} columns; got shape "
                         f"{table.shape}")
    kinds = {f.name: f.type for f in fields(Sample)}
    return [Sample(**{name: (int(v) if kinds[name] in (int, "int") else float(v))
                      for name, v in zip(SAMPLE_FIELDS, row)}) for row in table]
