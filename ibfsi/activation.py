"""Muscle activation: time profiles and travelling activation waves (pure NumPy).

Active fibre tension on muscle elements (Hoover et al., PNAS 2021: a
circumferential stress along the subumbrellar margin, magnitude proportional
to the bell stiffness, applied as a bidirectional wave from one pacemaker):

    T_e(t) = T_max * sum_k a(t - k P - t_on(theta_e))   (muscle elements; 0 elsewhere)

with ``a`` a time profile (:func:`pulse` or :func:`step`), ``P`` the cycle
period, ``k = 0 .. cycles-1`` and ``t_on`` the local onset (:func:`activation_time`):

* ``uniform``:       ``t_on = 0`` everywhere;
* ``bidirectional``: ``t_on = tau |wrap(theta - theta_p)| / pi`` with wrap to
  (-pi, pi] — two waves leave the pacemaker at ``theta_p`` and meet on the
  far side at ``t = tau`` (the passage time; activation wave speed
  ``c_a = r pi / tau``);
* ``sector``:        ``t_on = 0`` within ``|wrap(theta - theta_p)| <= sector_fraction * pi``
  (so the sector covers ``sector_fraction`` of the circle; the paper's
  wave-speed test uses 1/8 of the margin) and never (``+inf``) outside.

2D bell section: the same azimuth rule as 3D, with ``theta`` = 0 on the +x half
and pi on the -x half of the section (the azimuths of the two half-planes of
the 3D bell that the section cuts), so the whole muscle band of the pacemaker's
half fires at 0 and the other half at ``tau`` — exactly what the 3D bell's
elements at those two azimuths do (there is no margin-to-apex wave along the
meridian in 3D, so there is none in 2D either).  The pacemaker must then be at
0 or pi.  ``sector`` in 2D: the whole pacemaker-side muscle band.

Defaults of the class (our choices, the paper's SI values are not available here):
``passage_time = 10**-0.4 s`` (the paper's Fig. 1 run, near the material wave
speed of the nu_ref bell), ``rise = hold = release = 0.1 s`` (the shipped bell
cases instead read every value from the paper's description of Fig. 1: rise 0.1 s,
no hold, release 0.25 s, the tension abating while the margin expands back),
``period = 2 s`` (the paper's repeated-cycle study), ``cycles = 1``,
``t_max = 100 Pa`` (T / nu_ref = 1; cases should scale it with nu as the paper does).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from math import inf, pi
from typing import Any, Callable, Mapping

import numpy as np

from .keys import Key
from .registry import Registry


def smoothstep(x):
    """C1 ramp ``3x^2 - 2x^3`` on [0, 1], 0 below, 1 above."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def _ramp(t, duration):
    t = np.asarray(t, dtype=float)
    if duration > 0:
        with np.errstate(invalid="ignore"):
            return smoothstep(t / duration)
    return (t >= 0).astype(float)


def pulse(t, rise: float, hold: float, release: float):
    """Smooth pulse: 0 for t < 0, C1 rise 0 -> 1 over ``rise``, 1 for ``hold``,
    C1 release 1 -> 0 over ``release``, then 0 (zero-length phases jump)."""
    t = np.asarray(t, dtype=float)
    t1 = rise + hold
    down = 1.0 - _ramp(t - t1, release) if release > 0 else (t < t1).astype(float)
    return _ramp(t, rise) * down


def step(t, rise: float):
    """Sustained activation: 0 for t < 0, C1 rise 0 -> 1 over ``rise``, then 1."""
    return _ramp(t, rise)


def wrap_angle(x):
    """Wrap angles to (-pi, pi]."""
    return pi - np.mod(pi - np.asarray(x, dtype=float), 2 * pi)


@dataclass(frozen=True)
class ActivationPattern:
    """One ``activation.pattern``: the onset rule ``onset(theta, activation) -> t_on`` (+inf =
    never), when the first wave reaches the far side, the keys it owns, and whether it needs
    a body with an azimuth about a vertical axis (``needs_azimuth``)."""

    name: str
    doc: str
    onset: Callable[[np.ndarray, "Activation"], np.ndarray]
    far_side_time: Callable[["Activation"], float]
    keys: dict[str, Key] = field(default_factory=dict)
    needs_azimuth: bool = False
    finite_onsets: bool = True       # False: some elements never fire (their onset is +inf)
    axisymmetric: bool = False       # the onsets do not depend on the azimuth (axisymmetric geometry)


ACTIVATION_PATTERNS: Registry[ActivationPattern] = Registry("activation", "activation.pattern")

PACEMAKER = Key("float", 0.0, "azimuth of the pacemaker / sector centre", unit="rad", min=-2 * pi, max=2 * pi)
ACTIVATION_PATTERNS.register(ActivationPattern(
    "uniform", "every muscle element at once", onset=lambda theta, a: np.zeros_like(theta),
    far_side_time=lambda a: 0.0, axisymmetric=True))
ACTIVATION_PATTERNS.register(ActivationPattern(
    "bidirectional", "two waves from the pacemaker meet on the far side after passage_time",
    onset=lambda theta, a: a.passage_time * np.abs(wrap_angle(theta - a.pacemaker_angle)) / pi,
    far_side_time=lambda a: float(a.passage_time),
    keys={"passage_time": Key("float", 0.1, "bidirectional: time tau for the waves to reach theta = pi",
                              unit="s", gt=0),
          "pacemaker_angle": PACEMAKER}))
ACTIVATION_PATTERNS.register(ActivationPattern(
    "sector", "a sector of the margin about the pacemaker, at once (the wave-speed test)",
    onset=lambda theta, a: np.where(np.abs(wrap_angle(theta - a.pacemaker_angle))
                                    <= a.sector_fraction * pi * (1 + 1e-12), 0.0, inf),
    far_side_time=lambda a: inf, needs_azimuth=True, finite_onsets=False,
    keys={"pacemaker_angle": PACEMAKER,
          "sector_fraction": Key("float", 0.125, "sector pattern: fraction of the margin circle stressed",
                                 gt=0, max=1)}))


def activation_time(theta, pattern: str = "bidirectional", passage_time: float = 10**-0.4,
                    pacemaker_angle: float = 0.0, sector_fraction: float = 1 / 8) -> np.ndarray:
    """Onset time ``t_on`` of each element (see the module docstring); ``+inf`` = never."""
    return Activation(pattern=pattern, passage_time=passage_time, pacemaker_angle=pacemaker_angle,
                      sector_fraction=sector_fraction).onset(theta)


@dataclass(frozen=True)
class Activation:
    """Active-tension schedule ``T(t, element)``; see the module docstring.

    ``sustained=True`` uses :func:`step` (rise, then hold forever; one cycle
    only) instead of :func:`pulse`.  ``cycles=None`` repeats indefinitely
    every ``period``.  Successive pulses of one element must not overlap:
    ``rise + hold + release <= period``.
    """

    pattern: str = "bidirectional"
    t_max: float = 100.0
    passage_time: float = 10**-0.4
    pacemaker_angle: float = 0.0
    rise: float = 0.1
    hold: float = 0.1
    release: float = 0.1
    period: float | None = 2.0
    cycles: int | None = 1
    sector_fraction: float = 1 / 8
    sustained: bool = False
    extra: Mapping[str, Any] = field(default_factory=dict)   # other keys a pattern owns (below)

    def __getattr__(self, name):
        """A pattern's own key that is not a field above (a pattern registered elsewhere) is
        read from ``extra``: ``a.slope`` for a pattern whose keys include ``slope``."""
        extra = self.__dict__.get("extra") or {}
        if name in extra:
            return extra[name]
        raise AttributeError(f"Activation has no attribute {name!r}")

    def __post_init__(self):
        if self.pattern not in ACTIVATION_PATTERNS:
            raise ValueError(f"activation.pattern: {self.pattern!r} is not one of "
                             f"{', '.join(ACTIVATION_PATTERNS.names())}")
        if min(self.rise, self.hold, self.release) < 0 or self.passage_time < 0:
            raise ValueError("activation: rise, hold, release and passage_time must be >= 0")
        if not 0 < self.sector_fraction <= 1:
            raise ValueError("activation.sector_fraction: must be in (0, 1]")
        if self.cycles is not None and int(self.cycles) < 1:
            raise ValueError("activation.cycles: must be >= 1 (or None for unlimited)")
        if self.repeats:
            if self.sustained:
                raise ValueError("activation: a sustained activation cannot repeat (cycles must be 1)")
            if self.period is None or self.period <= 0:
                raise ValueError("activation.period: must be > 0 when cycles != 1")
            if self.duration > self.period:
                raise ValueError("activation: rise + hold + release exceeds the period")

    @property
    def repeats(self) -> bool:
        return self.cycles is None or int(self.cycles) > 1

    @property
    def duration(self) -> float:
        """Length of one local pulse (inf when sustained)."""
        return inf if self.sustained else self.rise + self.hold + self.release

    def far_side_time(self) -> float:
        """When the (first) activation wave reaches the far side: tau for
        ``bidirectional``, 0 for ``uniform``, inf for ``sector`` (never)."""
        return ACTIVATION_PATTERNS[self.pattern].far_side_time(self)

    def end_time(self) -> float:
        """Time after which no element is active any more (inf if never ends)."""
        if self.sustained or self.cycles is None:
            return inf
        last_onset = self.far_side_time() if ACTIVATION_PATTERNS[self.pattern].finite_onsets else 0.0
        return (int(self.cycles) - 1) * (self.period or 0.0) + last_onset + self.duration

    def onset(self, theta) -> np.ndarray:
        return ACTIVATION_PATTERNS[self.pattern].onset(np.asarray(theta, dtype=float), self)

    def profile(self, t_local):
        if self.sustained:
            return step(t_local, self.rise)
        return pulse(t_local, self.rise, self.hold, self.release)

    def level(self, t: float, t_on) -> np.ndarray:
        """Activation level a in [0, 1] at time t for elements with onset t_on."""
        tl = float(t) - np.asarray(t_on, dtype=float)
        if self.repeats:
            with np.errstate(invalid="ignore"):
                k = np.floor(tl / self.period)
            k = np.maximum(k, 0.0) if self.cycles is None else np.clip(k, 0.0, int(self.cycles) - 1)
            k = np.where(np.isfinite(k), k, 0.0)
            tl = tl - k * self.period
        return self.profile(tl)

    def tension(self, t: float, theta, muscle_mask) -> np.ndarray:
        """(n_el,) fibre tension [Pa]: ``T_max a(t - t_on)`` on muscle elements, 0 elsewhere."""
        t_on = self.onset(theta)
        return self.t_max * self.level(t, t_on) * np.asarray(muscle_mask, dtype=bool)

    def bind(self, body) -> "BoundActivation":
        """Precompute onsets for a body's :class:`~ibfsi.bodies.geometry.BodyData` (its
        ``theta`` and ``muscle``; a mesh's ``body_data``).  On the 2D bell section
        (``body.kind == "bell_section"``) the pacemaker must sit on a margin (0 or pi)."""
        if body.kind == "bell_section" and self.pattern != "uniform":
            p = abs(float(wrap_angle(self.pacemaker_angle)))
            if min(p, abs(p - pi)) > 1e-9:
                raise ValueError("activation.pacemaker_angle: on the 2D bell section it must be 0 or pi "
                                 f"(a margin), got {self.pacemaker_angle:g}")
        t_on = self.onset(body.theta)
        return BoundActivation(self, t_on, np.asarray(body.muscle, dtype=bool))


@dataclass(frozen=True)
class BoundActivation:
    """An :class:`Activation` with the onsets of one body precomputed: ``T = bound(t)``."""

    activation: Activation
    t_on: np.ndarray
    muscle: np.ndarray

    def __call__(self, t: float) -> np.ndarray:
        return self.activation.t_max * self.activation.level(t, self.t_on) * self.muscle


def from_section(a, t_max: float) -> "Activation":
    """The :class:`Activation` of a case's ``[activation]`` section: the profile keys every
    pattern shares, and the pattern's own keys (its registry entry's ``keys``) as fields where
    :class:`Activation` has one and in ``extra`` otherwise, so a new pattern's keys need no
    edit here or in the builder."""
    own = ACTIVATION_PATTERNS[a.pattern].keys
    names = {f.name for f in fields(Activation)}
    known = {k: getattr(a, k) for k in own if k in names}
    extra = {k: getattr(a, k) for k in own if k not in names}
    return Activation(pattern=a.pattern, t_max=t_max, rise=a.rise, hold=a.hold, release=a.release,
                      period=a.period, cycles=a.cycles, sustained=a.profile == "step",
                      extra=extra, **known)

