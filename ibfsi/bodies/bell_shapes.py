"""Registry entries of the jellyfish bodies: the 3D ``bell``, its 2D axial
``bell_section`` and the 2D margin ``ring`` (geometry in :mod:`ibfsi.bodies.bell` and
:mod:`ibfsi.bodies.section`; probes in :mod:`ibfsi.bodies.bell_probes`)."""

from __future__ import annotations

import math

from ..keys import Key
from . import bell, section
from .registry import BODY_SHAPES, BodyShape

RADIUS = Key("float", None, "bell: horizontal semi-axis r of the exumbrellar ellipsoid (the margin "
             "radius when margin_cut = 0, the widest radius otherwise); ring mean radius", unit="m", gt=0)
BELL_KEYS = {
    "radius": RADIUS,
    "height": Key("float", None, "bell: vertical semi-axis of the exumbrellar ellipsoid (the apex height "
                  "above the margin when margin_cut = 0)", unit="m", gt=0),
    "margin_cut": Key("float", None, "bell: the margin plane's depth below the ellipse's centre, fraction "
                      "of the vertical semi-axis (height), < 1; default 0: the hemi-ellipsoid cut at its "
                      "equator; 1/3 with height = 1.5 radius: the Hoover & Miller (2015) bell "
                      "(ibfsi.bodies.bell)", min=0),
    "apex_thickness": Key("float", None, "bell: mesoglea thickness at the apex", unit="m", gt=0),
    "margin_thickness": Key("float", None, "bell: mesoglea thickness at the margin", unit="m", gt=0),
    "muscle_fraction": Key("float", None, "bell: muscle band extent from the margin, fraction of the arc "
                           "to the apex", gt=0, max=1),
    "rim": Key("str", None, "bell: the margin's end, a flat annulus or rounded inside it (the last "
               "t_m / 2 of the arc; ibfsi.bodies.bell); default flat", choices=bell.RIMS),
}
THICKNESS = Key("float", None, "ring: radial wall thickness", unit="m", gt=0)


def bell_semi_axis(b) -> float:
    """The exumbrella's vertical semi-axis H (``body.height``, default 0.6 r)."""
    return b.height if b.height is not None else bell.HEIGHT_RATIO * b.radius


def bell_height(b) -> float:
    """The bell's vertical size, apex above the margin plane: H (1 + margin_cut)."""
    if not b.margin_cut:
        return bell_semi_axis(b)
    return bell_semi_axis(b) * (1.0 + b.margin_cut)


def _bell_check(b, err):
    if b.margin_cut is not None and b.margin_cut >= 1:
        err("margin_cut", f"{b.margin_cut:g} must be < 1 (at 1 the margin closes on the axis)")
    if b.radius is None:
        return
    r = b.radius
    for key in ("height", "apex_thickness", "margin_thickness"):
        v = getattr(b, key)
        if v is not None and v > 2 * r:
            err(key, f"{v:g} m is implausibly large for a bell of radius {r:g} m")
    ht = bell_semi_axis(b)
    at = b.apex_thickness if b.apex_thickness is not None else bell.APEX_THICKNESS_RATIO * r
    if at >= ht:
        err("apex_thickness", f"must be smaller than the bell height ({ht:g} m)")


def _wall(b) -> dict:
    return dict(radius=b.radius, height=b.height, apex_thickness=b.apex_thickness,
                margin_thickness=b.margin_thickness, rim=b.rim or "flat",
                margin_cut=b.margin_cut if b.margin_cut is not None else 0.0)


def bell_meridian(b, c, h):
    """The meridional half (R >= 0) of the bell's axial section: the same profile, taper and
    muscle band as the 3D bell (``section.bell_section`` cuts it from ``bell.py``), the apex on the
    axis; ``c`` = (0, z_c) places the margin plane as the 3D bell's centre does."""
    from ..solid.axisymmetric import meridional_half

    return meridional_half(section.bell_section(center=(0.0, float(c[1])), **_bell_kw(b, h)))


def _bell_kw(b, h):
    kw = dict(_wall(b), h=h)
    if b.muscle_fraction is not None:
        kw["muscle_fraction"] = b.muscle_fraction
    return kw


BODY_SHAPES.register(BodyShape(
    name="ring", dim=2, doc="the margin ring seen from above (the reduced 2D resonance mode)",
    keys={"radius": RADIUS, "thickness": THICKNESS}, required=("radius", "thickness"),
    build=lambda b, c, h: section.ring(radius=b.radius, thickness=b.thickness, h=h, center=tuple(c)),
    extent=lambda b: None if b.radius is None or b.thickness is None else b.radius + b.thickness / 2,
    fibres=True, probes=("ring", "wave_speed"), volume=lambda b: 2 * math.pi * b.radius * b.thickness))
BODY_SHAPES.register(BodyShape(
    name="bell_section", dim=2, doc="the bell's axial cross-section (2D, forward swimming)",
    keys=BELL_KEYS, required=("radius",), height=bell_height, extent=lambda b: b.radius,
    build=lambda b, c, h: section.bell_section(center=tuple(c), **_bell_kw(b, h)),
    fibres=True, azimuthal=False, probes=("bell",), check=_bell_check,
    volume=lambda b: 2 * bell.meridional_area_analytic(**_wall(b))))
BODY_SHAPES.register(BodyShape(
    name="bell", dim=3, doc="the 3D jellyfish bell (Hoover et al. 2021)",
    keys=BELL_KEYS, required=("radius",), height=bell_height, extent=lambda b: b.radius,
    build=lambda b, c, h: bell.bell_3d(center=tuple(c), **_bell_kw(b, h)),
    fibres=True, probes=("bell", "wave_speed"), check=_bell_check,
    meridian=lambda b, c, h: bell_meridian(b, c, h), meridian_probes=("bell_axisymmetric",),
    meridian_area=lambda b: bell.meridional_area_analytic(**_wall(b)),
    volume=lambda b: bell.shell_volume_analytic(**_wall(b))))
