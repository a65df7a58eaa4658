"""Plant uncertainty templates on the Nichols chart, §5.3, §7.4, §7.6 and §10.3.2.

A template is the set of plant frequency responses P_i(jω) of the LTIE set at one design
frequency, with a nominal point P_0(jω). The thesis takes the convex hull of the point cloud
(Quickhull, MATLAB ``convhull``) as the template boundary; here :class:`scipy.spatial.ConvexHull`
(Qhull, the same algorithm) is used in Nichols coordinates (phase in degrees, magnitude in dB).

Nominal plant choices:

- ``"centroid"`` — the centre of gravity of the template, §7.6. The thesis shows the nominal
  on the Nyquist plot of the templates (Fig. 7.6, drawn with ``convhull`` in the complex plane),
  so the default is the *area centroid of the convex hull of the points in the complex
  plane*. ``"centroid_nichols"`` takes the area centroid of the Nichols-coordinate hull instead.
- ``"circle"`` — the centre of the minimum enclosing circle of the points in the complex plane
  (§5.3, §10.3.2), computed with Welzl's algorithm (E. Welzl, "Smallest enclosing disks",
  LNCS 555, 1991).
- an integer — the response of that record.

Phases use one consistent branch across frequencies: the nominal locus is unwrapped along
frequency and shifted so that its phase at the lowest frequency lies in ``(branch_deg - 360,
branch_deg]``; every point of a template is then placed within ±180° of its nominal
(``phase(P_0) + angle(P_i/P_0)``), which is the per-record unwrapping along frequency wherever
the records stay within half a turn of the nominal (always the case for a usable template).

Package layout: :class:`Template`, :class:`TemplateSet` (``_template.py``); building them
from responses, an :class:`npqft.ident.FRFSet`, any parametric family
(:func:`templates_from_family`, e.g. ``P = k a/(s(s + a))``), a list of models
(:func:`templates_from_models`) or the Eq. (5.5) teaching example
(:func:`parametric_templates`) in ``_build.py``; interval plants (coefficient boxes, their
Kharitonov vertex and segment templates, :func:`templates_from_interval`,
:func:`interval_rectangles`) and plant lists from a family of transfer functions
(:func:`plant_models`, for :func:`npqft.verify.check_design`) in ``_interval.py``; hulls and
nominal points in ``_geometry.py``; estimator uncertainty (confidence discs of
local-smoothing estimates, :func:`confidence_radius`, :func:`inflate_templates`, Chapter 11)
in ``_uncertainty.py``.
"""

from __future__ import annotations

from ._build import (
    parametric_templates,
    templates_from_family,
    templates_from_frfset,
    templates_from_models,
    templates_from_responses,
)
from ._geometry import hull_centroid, min_enclosing_circle, nichols_coordinates
from ._interval import interval_rectangles, plant_models, templates_from_interval
from ._template import Template, TemplateSet
from ._uncertainty import confidence_radius, inflate_templates

__all__ = [
    "Template",
    "TemplateSet",
    "templates_from_frfset",
    "templates_from_responses",
    "templates_from_family",
    "templates_from_models",
    "parametric_templates",
    "templates_from_interval",
    "interval_rectangles",
    "plant_models",
    "min_enclosing_circle",
    "hull_centroid",
    "nichols_coordinates",
    "confidence_radius",
    "inflate_templates",
]


def _plant_set(plants, freqs=None, *, name: str = "plants"):
    """Private alias of :func:`npqft.ident._frf._plant_set` (kept for the other stages).

    Returns ``(freqs, response, templates_or_None)``; new code uses
    :func:`npqft.ident.as_plant_set`.
    """
    from ..ident._frf import _plant_set as impl

    return impl(plants, freqs, name=name)
