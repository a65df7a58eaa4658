"""Controller elements: one table of kinds, the constructors, ``Element`` and the structure.

Every element kind is one row of :data:`ELEMENT_KINDS`: its number of parameters, which
of them are damping ratios, and its numerator and denominator polynomials (highest power
first). The response, the high-frequency gain and the transfer function all follow from
the polynomials, so a new kind is one row.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import control
import numpy as np

from .._search import check_range, log_box
from .._validate import check_in_range, check_positive
from ..lti import siso_coefficients
from ._poly import polymul, stacked_columns

__all__ = [
    "ElementKind",
    "ELEMENT_KINDS",
    "Element",
    "as_element",
    "ControllerStructure",
    "gain",
    "integrator",
    "real_pole",
    "real_zero",
    "complex_poles",
    "complex_zeros",
    "lead_lag",
    "notch",
    "high_frequency_gain",
]

Poly = tuple[np.ndarray, np.ndarray]


@dataclass(frozen=True)
class ElementKind:
    """One kind of controller element.

    Attributes
    ----------
    n_params : int
        Number of parameters (frequencies in rad/s, damping ratios).
    zeta_slots : tuple of int
        Positions of the damping ratios among the parameters (searched in ``zeta_range``;
        the others in ``corner_range``).
    polynomials : callable
        ``polynomials(p) -> (num, den)``, coefficients highest power first.
    """

    n_params: int
    zeta_slots: tuple[int, ...]
    polynomials: Callable[[Sequence[float]], Poly]

    def response(self, p: Sequence[float], s: np.ndarray) -> np.ndarray:
        """``num(s)/den(s)`` at the complex points ``s``."""
        num, den = self.polynomials(p)
        return np.polyval(num, s) / np.polyval(den, s)

    def k_hf(self, p: Sequence[float]) -> float:
        """Contribution to Horowitz's high-frequency gain: the leading-coefficient ratio."""
        num, den = self.polynomials(p)
        return float(num[0] / den[0])

    def tf(self, p: Sequence[float]) -> control.TransferFunction:
        """The element as a ``control.TransferFunction``."""
        num, den = self.polynomials(p)
        return control.tf(num, den)


def _a(*c: float) -> np.ndarray:
    return np.array(c, dtype=float)


def _quad(wn: float, zeta: float) -> np.ndarray:
    return _a(1.0, 2.0 * zeta * wn, wn**2)


ELEMENT_KINDS: dict[str, ElementKind] = {
    "gain": ElementKind(0, (), lambda p: (_a(1.0), _a(1.0))),
    "integrator": ElementKind(0, (), lambda p: (_a(1.0), _a(1.0, 0.0))),
    "differentiator": ElementKind(0, (), lambda p: (_a(1.0, 0.0), _a(1.0))),
    "real_pole": ElementKind(1, (), lambda p: (_a(1.0), _a(1.0 / p[0], 1.0))),
    "real_zero": ElementKind(1, (), lambda p: (_a(1.0 / p[0], 1.0), _a(1.0))),
    "complex_poles": ElementKind(2, (1,), lambda p: (_a(p[0] ** 2), _quad(p[0], p[1]))),
    "complex_zeros": ElementKind(2, (1,), lambda p: (_quad(p[0], p[1]) / p[0] ** 2, _a(1.0))),
    "lead_lag": ElementKind(2, (), lambda p: (_a(1.0 / p[0], 1.0), _a(1.0 / p[1], 1.0))),
    "notch": ElementKind(3, (1, 2), lambda p: (_quad(p[0], p[1]), _quad(p[0], p[2]))),
}
"""kind -> :class:`ElementKind`: the one table the constructors, :class:`Element` and
:func:`npqft.loopshape.shape_loop` read."""


# --------------------------------------------------------------------------------------
# Constructors (validated, then one table row)
# --------------------------------------------------------------------------------------


def gain(k: float) -> control.TransferFunction:
    """A pure gain ``G(s) = k``.

    Parameters
    ----------
    k : float
        The gain (finite, non-zero; negative values give a sign inversion).

    Examples
    --------
    >>> float(gain(2.5)(1j).real)
    2.5
    """
    try:
        kv = float(k)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"k must be a number, got {k!r}") from exc
    if not math.isfinite(kv) or kv == 0:
        raise ValueError(f"k must be a finite non-zero number, got {k!r}")
    return control.tf([kv], [1.0])


def integrator() -> control.TransferFunction:
    """An integrator ``1/s`` (phase -90°, -20 dB/decade, 0 dB at 1 rad/s)."""
    return ELEMENT_KINDS["integrator"].tf(())


def real_pole(w: float) -> control.TransferFunction:
    """A real pole with unit DC gain, ``1 / (s/w + 1)``.

    Parameters
    ----------
    w : float
        Corner frequency in rad/s (> 0).

    Examples
    --------
    >>> round(float(abs(real_pole(2.0)(2j))), 6)  # -3 dB at the corner
    0.707107
    """
    return ELEMENT_KINDS["real_pole"].tf((check_positive(w, "w"),))


def real_zero(w: float) -> control.TransferFunction:
    """A real (left-half-plane) zero with unit DC gain, ``s/w + 1``.

    Parameters
    ----------
    w : float
        Corner frequency in rad/s (> 0).
    """
    return ELEMENT_KINDS["real_zero"].tf((check_positive(w, "w"),))


def _zeta(zeta: float, name: str) -> float:
    return check_in_range(zeta, name, 0.0, 10.0)


def complex_poles(wn: float, zeta: float) -> control.TransferFunction:
    """A pair of complex poles with unit DC gain, ``wn² / (s² + 2ζ wn s + wn²)``.

    Parameters
    ----------
    wn : float
        Natural frequency in rad/s (> 0).
    zeta : float
        Damping ratio in [0, 10] (below 1 the poles are complex).
    """
    p = (check_positive(wn, "wn"), _zeta(zeta, "zeta"))
    return ELEMENT_KINDS["complex_poles"].tf(p)


def complex_zeros(wn: float, zeta: float) -> control.TransferFunction:
    """A pair of complex zeros with unit DC gain, ``(s² + 2ζ wn s + wn²) / wn²``.

    Parameters
    ----------
    wn : float
        Natural frequency in rad/s (> 0).
    zeta : float
        Damping ratio in [0, 10].
    """
    p = (check_positive(wn, "wn"), _zeta(zeta, "zeta"))
    return ELEMENT_KINDS["complex_zeros"].tf(p)


def lead_lag(w_zero: float, w_pole: float) -> control.TransferFunction:
    """A lead (``w_zero < w_pole``) or lag (``w_zero > w_pole``) element with unit DC gain,
    ``(s/w_zero + 1) / (s/w_pole + 1)``.

    The maximum phase lead, ``asin((r - 1)/(r + 1))`` with ``r = w_pole/w_zero``, is at the
    geometric mean ``sqrt(w_zero·w_pole)``; the high-frequency gain is ``w_pole/w_zero``.

    Parameters
    ----------
    w_zero, w_pole : float
        Zero and pole corner frequencies in rad/s (> 0).
    """
    p = (check_positive(w_zero, "w_zero"), check_positive(w_pole, "w_pole"))
    return ELEMENT_KINDS["lead_lag"].tf(p)


def notch(wn: float, zeta_num: float, zeta_den: float) -> control.TransferFunction:
    """A notch ``(s² + 2ζ_n wn s + wn²) / (s² + 2ζ_d wn s + wn²)``.

    Unit gain at DC and at high frequency; at ``wn`` the gain is ``zeta_num/zeta_den``
    (a notch when ``zeta_num < zeta_den``, a peak otherwise).

    Parameters
    ----------
    wn : float
        Centre frequency in rad/s (> 0).
    zeta_num, zeta_den : float
        Damping ratios of the zeros and of the poles (``zeta_den`` > 0).
    """
    wn = check_positive(wn, "wn")
    zn = _zeta(zeta_num, "zeta_num")
    zd = _zeta(check_positive(zeta_den, "zeta_den"), "zeta_den")
    return ELEMENT_KINDS["notch"].tf((wn, zn, zd))


def high_frequency_gain(G: control.TransferFunction) -> float:
    """Horowitz's high-frequency gain ``k_hf = lim_{s→∞} s^r G(s)``, ``r`` the pole excess.

    ``r = deg a − deg b`` is the relative degree of ``G = b(s)/a(s)``, so ``k_hf`` is the
    ratio of the leading coefficients ``|b_0/a_0|``: the constant of the asymptote
    ``|G(jω)| ≈ k_hf/ω^r`` (for ``r = 0`` simply ``|G(j∞)|``). It is *not* ``|G(j∞)|``,
    which is 0 whenever ``r > 0``. Its unit depends on ``r``, so values are only comparable
    between controllers of the same pole excess (as within one ``shape_loop`` structure).
    QFT calls the loop with the smallest ``k_hf`` that meets all bounds the optimum loop
    (Horowitz 1973): it amplifies sensor noise least.

    Examples
    --------
    >>> import control
    >>> G = control.tf([0.2279, 227.9], [19.13, 1.0, 0.0])  # r = 1
    >>> round(high_frequency_gain(G), 5)  # 0.2279 / 19.13, |G(jω)| ≈ 0.01191/ω
    0.01191
    >>> high_frequency_gain(gain(5.0) * real_zero(2.0) * real_pole(40.0) * integrator())
    100.0
    """
    num, den = siso_coefficients(G, "G")
    num = np.trim_zeros(num, "f")
    den = np.trim_zeros(den, "f")
    if num.size == 0:
        return 0.0
    return float(abs(num[0] / den[0]))


# --------------------------------------------------------------------------------------
# Element and the structure of a controller
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Element:
    """One element of a controller structure for :func:`npqft.loopshape.shape_loop`.

    Attributes
    ----------
    kind : str
        A key of :data:`ELEMENT_KINDS` other than ``"gain"`` (the overall gain is always
        tuned and need not be listed).
    params : tuple of float
        Initial (or, when ``fixed``, the fixed) parameters in the order of the element
        functions: frequencies in rad/s, damping ratios. ``()`` to let the search choose.
    fixed : bool
        Keep ``params`` fixed (e.g. a known high-frequency roll-off pole).

    Examples
    --------
    >>> Element("lead_lag", (1.0, 10.0)).tf().num[0][0].tolist()
    [1.0, 1.0]
    """

    kind: str
    params: tuple[float, ...] = ()
    fixed: bool = False

    def __post_init__(self) -> None:
        if self.kind not in ELEMENT_KINDS or self.kind == "gain":
            kinds = ", ".join(k for k in ELEMENT_KINDS if k != "gain")
            raise ValueError(f"Element kind must be one of {kinds}; got {self.kind!r}")
        n = ELEMENT_KINDS[self.kind].n_params
        if self.params and len(self.params) != n:
            raise ValueError(
                f"Element {self.kind!r} takes {n} parameter(s), got {len(self.params)}"
            )
        if self.fixed and len(self.params) != n:
            raise ValueError(f"a fixed Element {self.kind!r} needs its {n} parameter(s)")

    @property
    def spec(self) -> ElementKind:
        """The row of :data:`ELEMENT_KINDS`."""
        return ELEMENT_KINDS[self.kind]

    def tf(self, params: Sequence[float] | None = None) -> control.TransferFunction:
        """The element as a transfer function (with ``params`` or its own)."""
        return self.spec.tf(tuple(self.params if params is None else params))


def as_element(e: Any) -> Element:
    """An :class:`Element` from an Element, a kind string or a tuple ``(kind, *params)``.

    Examples
    --------
    >>> as_element(("real_pole", 10.0))
    Element(kind='real_pole', params=(10.0,), fixed=False)
    """
    if isinstance(e, Element):
        return e
    if isinstance(e, str):
        return Element(e)
    if isinstance(e, (tuple, list)) and e and isinstance(e[0], str):
        return Element(e[0], tuple(float(v) for v in e[1:]))
    raise TypeError(
        f"structure entries must be Element, a kind string or (kind, *params); got {e!r}"
    )


@dataclass(frozen=True)
class ControllerStructure:
    """A controller ``G = k·Π E_i`` and its log10 search box (``x[0] = log10 |k|``).

    Built by :meth:`parse`; ``slots[i]`` maps the parameters of element ``i`` to positions
    of ``x`` (``-1``: fixed). ``sign`` is the sign of ``k`` (−1 for a negative-gain plant).
    """

    elements: tuple[Element, ...]
    slots: tuple[tuple[int, ...], ...]
    lo: np.ndarray
    hi: np.ndarray
    x0: np.ndarray
    corner_range: tuple[float, float]
    gain_range: tuple[float, float]
    zeta_range: tuple[float, float]
    sign: float = 1.0

    @classmethod
    def parse(
        cls,
        structure: Sequence[Any],
        corner_range: tuple[float, float],
        gain_range: tuple[float, float],
        zeta_range: tuple[float, float],
        sign: float = 1.0,
    ) -> ControllerStructure:
        """Elements from ``structure`` and the search box from the table's ``zeta_slots``."""
        elems = tuple(as_element(e) for e in structure)
        ranges = {
            "corner_range": check_range(corner_range, "corner_range"),
            "gain_range": check_range(gain_range, "gain_range"),
            "zeta_range": check_range(zeta_range, "zeta_range"),
        }
        box = [ranges["gain_range"]]
        x0 = [math.log10(math.sqrt(ranges["gain_range"][0] * ranges["gain_range"][1]))]
        slots = []
        for e in elems:
            pos = []
            for j in range(e.spec.n_params):
                if e.fixed:
                    pos.append(-1)
                    continue
                rg = ranges["zeta_range" if j in e.spec.zeta_slots else "corner_range"]
                start = e.params[j] if e.params else math.sqrt(rg[0] * rg[1])
                box.append(rg)
                x0.append(math.log10(min(max(start, rg[0]), rg[1])))
                pos.append(len(box) - 1)
            slots.append(tuple(pos))
        lo, hi = log_box(box)
        return cls(
            elems, tuple(slots), lo, hi, np.array(x0), ranges["corner_range"],
            ranges["gain_range"], ranges["zeta_range"], float(sign),
        )  # fmt: skip

    @property
    def n_integrators(self) -> int:
        """Integrators minus differentiators (the type the controller adds)."""
        kinds = [e.kind for e in self.elements]
        return kinds.count("integrator") - kinds.count("differentiator")

    def gain_of(self, x: np.ndarray) -> float:
        """The signed overall gain ``k``."""
        return self.sign * 10.0 ** float(x[0])

    def params_of(self, x: np.ndarray) -> list[tuple[float, ...]]:
        """The parameters of every element at the search point ``x``."""
        return [
            tuple(e.params[j] if p < 0 else 10.0 ** float(x[p]) for j, p in enumerate(pos))
            for e, pos in zip(self.elements, self.slots, strict=True)
        ]

    def element_polynomials(self, x: np.ndarray) -> list[Poly]:
        """``(num, den)`` of every element at ``x`` (computed once per search point by
        :class:`~npqft.loopshape.ShapingCost` and passed to the methods below)."""
        return [
            e.spec.polynomials(p) for e, p in zip(self.elements, self.params_of(x), strict=True)
        ]

    def response(
        self, x: np.ndarray, s: np.ndarray, polys: Sequence[Poly] | None = None
    ) -> np.ndarray:
        """``G`` at the complex points ``s`` (product of the element responses,
        ``num_i(s)/den_i(s)`` as :meth:`ElementKind.response`)."""
        polys = self.element_polynomials(x) if polys is None else polys
        g = np.full(s.shape, self.gain_of(x), complex)
        if not polys:
            return g
        # every num and den in one Horner pass (np.polyval of a coefficient matrix, leading
        # zeros padded: the same numbers as one np.polyval per polynomial)
        v = np.polyval(stacked_columns([c for nd in polys for c in nd]), s[..., None])
        for i in range(len(polys)):
            g = g * (v[..., 2 * i] / v[..., 2 * i + 1])
        return g

    def log_k_hf(self, x: np.ndarray, polys: Sequence[Poly] | None = None) -> float:
        """``log10 k_hf`` of ``G`` (the shaping objective)."""
        polys = self.element_polynomials(x) if polys is None else polys
        k = 10.0 ** float(x[0])
        for num, den in polys:
            k *= abs(float(num[0] / den[0]))
        return math.log10(k)

    def polynomials(self, x: np.ndarray, polys: Sequence[Poly] | None = None) -> Poly:
        """Numerator and denominator of ``G`` (highest power first)."""
        polys = self.element_polynomials(x) if polys is None else polys
        gn, gd = np.array([self.gain_of(x)]), np.array([1.0])
        for en, ed in polys:
            gn, gd = polymul(gn, en), polymul(gd, ed)
        return gn, gd

    def controller(self, x: np.ndarray) -> control.TransferFunction:
        """``G`` as a transfer function (the product of the element transfer functions)."""
        g = control.tf([self.gain_of(x)], [1.0])
        for e, p in zip(self.elements, self.params_of(x), strict=True):
            g = g * e.tf(p)
        return g

    def tuned(self, x: np.ndarray) -> tuple:
        """``((kind, params), ...)`` at ``x``."""
        return tuple(
            (e.kind, tuple(float(v) for v in p))
            for e, p in zip(self.elements, self.params_of(x), strict=True)
        )

    def range_of(self, kind: str, j: int) -> tuple[str, tuple[float, float]]:
        """Name and value of the search range of parameter ``j`` of ``kind``."""
        if j in ELEMENT_KINDS[kind].zeta_slots:
            return "zeta_range", self.zeta_range
        return "corner_range", self.corner_range
