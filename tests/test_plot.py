"""Tests of npqft.plot: each plot draws what it is given (data read back from the axes)."""

from __future__ import annotations

import numpy as np
import pytest


def test_time_and_band_plots_draw_what_they_are_given():
    import matplotlib

    matplotlib.use("Agg")
    from npqft import plot as nplot

    t = np.linspace(0, 2, 50)
    resp = np.vstack([1 - np.exp(-k * t) for k in (1.0, 2.0, 3.0)])
    fig, ax = nplot.plot_envelope_responses(t, resp, 1 + 0 * t + 0.1, 1 - np.exp(-0.5 * t))
    assert len(ax.lines) == 5  # three responses and two envelopes
    np.testing.assert_allclose(ax.lines[1].get_ydata(), resp[1])
    fig, ax = nplot.plot_step_responses(t, None, t, 0 * t)
    assert len(ax.lines) == 2
    fig, ax = nplot.plot_disturbance_responses(t, resp, np.exp(-t), symmetric=True)
    np.testing.assert_allclose(ax.lines[-1].get_ydata(), -np.exp(-t))
    w = np.logspace(-1, 1, 10)
    fig, ax = nplot.plot_magnitude_band(w, 0 * w, -w, curves={"F": (w, -w / 2)})
    np.testing.assert_allclose(ax.lines[2].get_ydata(), -w / 2)
    with pytest.raises(ValueError, match=r"responses must have 50 samples per row like t"):
        nplot.plot_envelope_responses(t, resp[:, :10])
    with pytest.raises(ValueError, match="upper must have 50 samples like t, got 3"):
        nplot.plot_envelope_responses(t, resp, [1, 2, 3])
    with pytest.raises(ValueError, match="upper_db is required"):
        nplot.plot_magnitude_band(w, None, None)
    import matplotlib.pyplot as plt

    plt.close("all")


def test_plot_disturbance_construction_draws_the_data():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from npqft import plot as nplot

    t = np.linspace(0.0, 3.0, 31)
    fam = [(1.0, 2.0), (2.0, 3.0)]
    y = np.array([np.exp(-a * t) * np.cos(b * t) for a, b in fam])
    step = np.exp(-t) * np.cos(2 * t)
    fig, axes = nplot.plot_disturbance_construction(t, y, fam, step)
    left = {ln.get_label(): ln.get_ydata() for ln in axes[0].get_lines()}
    assert set(left) == {"e^{-t} cos(2t)", "e^{-t}", "-e^{-t}"}
    np.testing.assert_allclose(left["e^{-t}"], np.exp(-t))
    np.testing.assert_allclose(left["-e^{-t}"], -np.exp(-t))
    np.testing.assert_allclose(left["e^{-t} cos(2t)"], y[0])
    right = axes[1].get_lines()
    assert len(right) == 3  # two responses and the T_D step
    np.testing.assert_allclose(right[1].get_ydata(), y[1])
    labels = [ln.get_label() for ln in right]
    assert "(a, b) = (1, 2), (2, 3)" in labels and "step response of T_D(a=1, b=2)" in labels
    plt.close(fig)
    with pytest.raises(ValueError, match=r"responses must have shape \(2, 31\)"):
        nplot.plot_disturbance_construction(t, y[:1], fam, step)
    with pytest.raises(ValueError, match="params must hold at least one"):
        nplot.plot_disturbance_construction(t, y, [], step)


# --- one ax= keyword, FRF curves, templates and BoundSet ---------------------------------


@pytest.fixture
def plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    yield plt
    plt.close("all")


def test_every_plot_takes_ax(plt):
    import inspect

    from npqft import plot as nplot

    for name in nplot.__all__:
        f = getattr(nplot, name)
        if name.startswith("plot_") or name == "nichols_chart":
            assert "ax" in inspect.signature(f).parameters, name
            assert "axes" not in inspect.signature(f).parameters, name


def test_axes_keyword_is_a_deprecated_alias_of_ax(plt):
    from npqft import plot as nplot

    w = np.logspace(-1, 1, 20)
    g = 1 / (1j * w + 1)
    fig, axes = plt.subplots(2, 1)
    with pytest.warns(DeprecationWarning, match=r"plot_frf_bode\(axes=...\) is deprecated"):
        f2, a2 = nplot.plot_frf_bode((w, g), axes=axes)
    assert f2 is fig and a2 is axes
    np.testing.assert_allclose(axes[0].lines[0].get_ydata(), 20 * np.log10(np.abs(g)))
    f3, a3 = nplot.plot_frf_bode((w, g), ax=axes)
    assert f3 is fig and len(axes[0].lines) == 2
    with pytest.warns(DeprecationWarning), pytest.raises(TypeError, match="both ax and"):
        nplot.plot_frf_bode((w, g), ax=axes, axes=axes)
    t = np.linspace(0, 1, 8)
    with pytest.warns(DeprecationWarning, match="plot_windowing"):
        nplot.plot_windowing(t, np.sin(t), np.hanning(8), axes=plt.subplots(2, 1)[1])


def test_frf_curves_from_sets_pairs_and_frfs(plt):
    from npqft import plot as nplot
    from npqft.ident import FRFSet

    w = np.logspace(-1, 1, 10)
    resp = np.array([k / (1j * w + 1) for k in (1.0, 2.0, 3.0)])
    fig, axes = nplot.plot_frf_bode([FRFSet(w, resp), (w, resp[0])])
    assert len(axes[0].lines) == 4  # three records of the set and the pair
    np.testing.assert_allclose(axes[0].lines[2].get_ydata(), 20 * np.log10(np.abs(resp[2])))
    with pytest.raises(ValueError, match="true must be one FRF"):
        nplot.plot_frf_bode((w, resp[0]), true=FRFSet(w, resp))
    with pytest.raises(ValueError, match="has 10 frequencies but 3 response values"):
        nplot.plot_frf_bode((w, resp[0, :3]))


def test_plot_templates_of_an_frfset_warns(plt):
    from npqft import plot as nplot
    from npqft.ident import FRFSet
    from npqft.templates import templates_from_frfset

    w = np.array([1.0, 2.0])
    fs = FRFSet(w, np.array([k / (1j * w + 1) for k in (1.0, 2.0, 3.0)]))
    with pytest.warns(DeprecationWarning, match="templates_from_frfset"):
        nplot.plot_templates(fs)
    ax = nplot.plot_templates(templates_from_frfset(fs))
    assert ax.lines


def test_plot_bounds_reads_the_freqs_of_a_boundset(plt):
    from npqft import bounds as B
    from npqft import plot as nplot
    from npqft.templates import Template

    t1, t2 = Template(1.0, [1.0 + 0j, 2.0 + 0j], 1.0), Template(3.0, [0.5 + 0j, 1.0 + 0j], 1.0)
    bset = B.BoundSet([{"stability": B.stability(t1, 1.2)}, {"stability": B.stability(t2, 1.2)}])
    ax = nplot.plot_bounds(bset)
    assert [a.get_text() for a in ax.texts] == ["1", "3"]
    ax2 = nplot.plot_bounds(bset, labels=False)
    assert not ax2.texts
    with pytest.warns(DeprecationWarning, match="label_freqs"):
        ax3 = nplot.plot_bounds(list(bset), label_freqs=False)
    assert not ax3.texts
    with pytest.raises(TypeError, match="unexpected keyword"):
        nplot.plot_bounds(bset, label=False)


def test_plot_tracking_bode_evaluates_models_with_lti_freqresp(plt):
    import control

    from npqft import plot as nplot

    w = np.logspace(-1, 1, 30)
    tu = control.tf([1.0], [0.5, 1.0])
    tl = control.tf([1.0], [2.0, 1.0])
    ax = nplot.plot_tracking_bode(w, tu, tl)
    np.testing.assert_allclose(ax.lines[0].get_ydata(), -10 * np.log10(1 + (0.5 * w) ** 2))
    # a discrete model is evaluated at z = exp(j w dt): 1/(1 - 0.5) at w = 0 -> 6.02 dB
    wd = np.array([0.0, 1.0])
    dz = control.tf([1.0], [1.0, -0.5], 0.1)
    ax = nplot.plot_tracking_bode(wd, dz, tl)
    z = np.exp(1j * wd * 0.1)
    np.testing.assert_allclose(ax.lines[0].get_ydata(), 20 * np.log10(np.abs(1 / (z - 0.5))))
    # responses given as arrays are drawn as they are
    h = tl(1j * w)
    ax = nplot.plot_tracking_bode(w, h, h)
    np.testing.assert_allclose(ax.lines[1].get_ydata(), 20 * np.log10(np.abs(h)))


def test_plot_disturbance_construction_into_given_axes(plt):
    from npqft import plot as nplot

    t = np.linspace(0.0, 3.0, 31)
    y = np.exp(-t)[None, :] * np.cos(2 * t)
    fig, axes = plt.subplots(1, 2)
    f2, a2 = nplot.plot_disturbance_construction(t, y, [(1.0, 2.0)], y[0], ax=axes)
    assert f2 is fig and axes[0].lines
    with pytest.raises(ValueError, match="ax must be two Axes"):
        nplot.plot_disturbance_construction(t, y, [(1.0, 2.0)], y[0], ax=[axes[0]])


def _two_dof_diagram():
    from npqft.plot import Arrow, Block, Point, Sum

    nodes = {
        "r": Point((0, 0)),
        "F": Block("$F(s)$", (1.2, 0)),
        "e": Sum((2.4, 0)),
        "G": Block("$G(s)$", (3.6, 0)),
        "P": Block("$P(s)$", (5.0, 0)),
        "s": Sum((6.2, 0)),
        "d": Point((6.2, 1.0)),
        "b": Point((7.1, 0), dot=True),
        "y": Point((8.0, 0)),
        "m": Sum((7.1, -1.2)),
        "n": Point((8.0, -1.2)),
    }
    links = [
        ("r", "F", "$r$"),
        Arrow("F", "e", sign="+"),
        ("e", "G", "$e$"),
        ("G", "P", "$u$"),
        Arrow("P", "s", sign="+"),
        Arrow("d", "s", "$d$", sign="+"),
        Arrow("s", "b", head=False),
        ("b", "y", "$y$"),
        Arrow("b", "m", sign="+"),
        Arrow("n", "m", "$n$", sign="+"),
        Arrow("m", "e", via=[(2.4, -1.2)], sign="-"),
    ]
    return nodes, links


def test_block_diagram_clips_arrows_at_outlines_and_places_signs():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, FancyArrowPatch, Rectangle

    from npqft.plot import block_diagram

    nodes, links = _two_dof_diagram()
    fig, ax = block_diagram(nodes, links)
    rects = [p for p in ax.patches if isinstance(p, Rectangle)]
    circles = [p for p in ax.patches if isinstance(p, Circle)]
    heads = [p for p in ax.patches if isinstance(p, FancyArrowPatch)]
    assert len(rects) == 3 and len(circles) == 3
    assert len(heads) == 10  # every link but the line to the branch point has a head
    # r -> F ends on the left edge of F (centre 1.2, half width 0.45); F -> e on the circle
    ends = sorted(tuple(np.round(h._posA_posB[1], 6)) for h in heads)
    assert (0.75, 0.0) in ends
    assert (round(2.4 - 0.16, 6), 0.0) in ends
    # the feedback enters e from below: it ends at the bottom of the circle
    assert (2.4, round(-0.16, 6)) in ends
    texts = {t.get_text() for t in ax.texts}
    assert {"$F(s)$", "$G(s)$", "$P(s)$", "$r$", "$e$", "$u$", "$d$", "$y$", "$n$"} <= texts
    signs = [t for t in ax.texts if t.get_text() in ("$+$", "$-$")]
    assert len(signs) == 6 and sum(t.get_text() == "$-$" for t in signs) == 1
    minus = next(t for t in signs if t.get_text() == "$-$")
    x, y = minus.get_position()
    assert x < 2.4 and y < 0  # left of the rising feedback line, below the junction
    w, h = fig.get_size_inches()
    assert w <= 6.4 + 1e-9 and h > 1.5  # book width, not a sliver
    assert ax.get_aspect() == 1.0 and not ax.axison
    plt.close("all")


def test_block_diagram_spring_links_and_validation():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from npqft.plot import Arrow, Block, Point, Sum, block_diagram

    nodes = {"a": Block("$J_1$", (0, 0)), "b": Block("$J_2$", (2, 0))}
    fig, ax = block_diagram(nodes, [Arrow("a", "b", "$k$", style="spring")])
    (line,) = ax.lines
    x, y = line.get_data()
    assert x[0] == pytest.approx(0.45) and x[-1] == pytest.approx(1.55)  # edge to edge
    assert np.ptp(y) > 0.1  # it zig-zags
    assert not [p for p in ax.patches if type(p).__name__ == "FancyArrowPatch"]
    with pytest.raises(ValueError, match=r"links\[0\] names node 'c'"):
        block_diagram(nodes, [("a", "c")])
    with pytest.raises(ValueError, match=r"enters 'b', which is not a Sum"):
        block_diagram(nodes, [Arrow("a", "b", sign="+")])
    with pytest.raises(ValueError, match=r"sign must be '\+', '-' or None"):
        block_diagram({"a": Point((0, 0)), "s": Sum((1, 0))}, [Arrow("a", "s", sign="x")])
    with pytest.raises(ValueError, match=r"nodes\['a'\].at must be an \(x, y\) pair"):
        block_diagram({"a": Point((0,))}, [])
    with pytest.raises(ValueError, match=r"links\[0\] must be an Arrow"):
        block_diagram(nodes, ["a"])
    with pytest.raises(ValueError, match="style must be signal, spring or line"):
        block_diagram(nodes, [Arrow("a", "b", style="wiggle")])
    plt.close("all")
