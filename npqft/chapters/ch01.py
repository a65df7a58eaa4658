"""Chapter 1 (introduction): aims, contributions and publications mapped to the book's pages.

==============================  ==========================================================
Name                            What
==============================  ==========================================================
:data:`SCHEMA`                  the notebook's parameters (``fast``, ``output_dir``)
:data:`PAGES`                   chapter key -> (title, page of the book, npqft modules)
:data:`OBJECTIVES`,             §1.1 objectives, §1.3 contributions and the publications
:data:`CONTRIBUTIONS`,          of the Statement of Originality, each with the chapters it
:data:`PUBLICATIONS`            maps to
:func:`mapping_markdown`        one of those lists as a Markdown table with page links
:data:`STATUS`,                 each chapter's page: reproduced or stand-in data
:func:`status_markdown`
:func:`strategy_figure`         Fig. 1.1 redrawn as the npqft data flow
:func:`summary`,                ``ch01_summary.json`` and the comparison rows (the counts
:func:`comparison_rows`         the thesis prints)
==============================  ==========================================================
"""

from __future__ import annotations

from typing import Any

from ._params import Schema, run_params

__all__ = [
    "SCHEMA",
    "PAGES",
    "OBJECTIVES",
    "CONTRIBUTIONS",
    "PUBLICATIONS",
    "STATUS",
    "mapping_markdown",
    "status_markdown",
    "strategy_figure",
    "summary",
    "comparison_rows",
]

SCHEMA = Schema("ch01", [*run_params("small, quick run (used by the tests; same page)")])

#: chapter key -> (title, book page (book/_toc.yml), npqft modules)
PAGES: dict[str, tuple[str, str, str]] = {
    "ch01": ("Introduction", "ch01_introduction", "—"),
    "ch02": ("Background", "ch02_background", "npqft.ident (parametric), npqft.lti"),
    "ch03": ("NP identification", "ch03_np_identification", "npqft.ident"),
    "ch04": ("Driveline model", "ch04_driveline_model", "npqft.plants.driveline"),
    "ch05": ("Quantitative feedback design", "ch05_quantitative_feedback_design",
             "npqft.templates, specs, bounds, loopshape, prefilter"),
    "ch06": ("Idle speed by parameter space", "ch06_idle_speed_parameter_space",
             "npqft.paramspace, plants.engine"),
    "ch07": ("NP QFT on the driveline model", "ch07_simulation_driveline_npqft",
             "npqft.ident, templates, bounds, nmp, loopshape, prefilter, verify"),
    "ch08": ("Experimental setup", "ch08_experimental_setup", "npqft.io, preprocess"),
    "ch09": ("NP QFT on the driveline rig", "ch09_experimental_driveline_npqft",
             "npqft.ident, templates, nmp, loopshape, verify"),
    "ch10": ("Electronic throttle", "ch10_electronic_throttle_npqft", "npqft.plants.throttle"),
    "ch11": ("Extensions", "ch11_extensions", "npqft.codesign, nmp (non-uniform DHT)"),
    "design": ("Design from data", "design_from_data", "npqft (the whole chain)"),
}  # fmt: skip

#: §1.1, the four objectives (sub-tasks) and the chapters that carry them out
OBJECTIVES: list[tuple[str, tuple[str, ...]]] = [
    ("A driveline model with the clutch and the backlash in their realistic position",
     ("ch04",)),
    ("Extend low-order parameter-space design to NP data; validate on IC-engine idle speed",
     ("ch06",)),
    ("Combine NP identification with QFT, on the model and on a test rig", ("ch07", "ch09")),
    ("Validate on other powertrain systems, e.g. the electronic throttle", ("ch10",)),
]  # fmt: skip

#: §1.3, the five contributions
CONTRIBUTIONS: list[tuple[str, tuple[str, ...]]] = [
    ("(a) Driveline model: backlash between a compliant clutch and compliant shafts",
     ("ch04",)),
    ("(b) NP parameter-space design, applied to idle speed", ("ch06",)),
    ("(c) The NP QFT method (tested on the model, validated on rigs)",
     ("ch07", "ch09", "ch10")),
    ("(d) DHT-based minimum-phase equivalent and all-pass phase of an NMP nominal",
     ("ch07", "ch09")),
    ("(e) New applications: driveline speed and the electronic throttle",
     ("ch07", "ch09", "ch10")),
]  # fmt: skip

#: Statement of Originality, the publications (as printed; pages "651–061" are garbled)
PUBLICATIONS: list[tuple[str, tuple[str, ...]]] = [
    ("Zhao, Abass & Shenton, IASTED CA 2009: Nonparametric design of robust linear "
     "controllers … idle control (pages printed '651–061')", ("ch06",)),
    ("Abass, Zhao & Shenton, ISMS 2010, pp. 238–243: Nonparametric driveline "
     "identification and control", ("ch07",)),
    ("Abass & Shenton, ISMS 2010, pp. 244–249: Automotive driveline modelling, "
     "inverse-simulation and compensation [172]", ("ch04", "ch11")),
    ("Abass, Dickinson & Shenton, AVEC 2010: Electronic throttle control by a NP QFT method",
     ("ch10",)),
    ("Abass & Shenton, ICARCV 2010, pp. 1316–1321: Automotive driveline control by a "
     "nonlinear NP QFT method", ("ch07", "ch09")),
]  # fmt: skip

#: chapter key -> what the page reproduces and from which data (the thesis' data are not
#: available: every measured record is replaced by a simulated stand-in from our models)
STATUS: dict[str, str] = {
    "ch02": "worked, seeded examples the survey chapter does not give (no thesis data)",
    "ch03": "the estimators on simulated records (as the thesis: simulated)",
    "ch04": "the driveline model of Table 7.1 (reproduced; Eq. 4.3 read, see the page)",
    "ch05": "the worked QFT example of the chapter (reproduced from its printed numbers)",
    "ch06": "idle-speed design on a simulated engine: **stand-in** for the rig data",
    "ch07": "the whole NP QFT design on the simulated driveline (as the thesis: simulated)",
    "ch08": "the rig, described; its signals are **stand-ins** from our models",
    "ch09": "the rig design on **stand-in** records from the driveline model",
    "ch10": "the throttle design on **stand-in** records from a throttle model",
    "ch11": "the proposed extensions carried out (not in the thesis)",
}

_COUNTS = {"objectives": (4, "§1.1"), "contributions": (5, "§1.3"),
           "publications": (5, "Statement of Originality")}  # fmt: skip


def _link(key: str) -> str:
    title, page, _ = PAGES[key]
    return f"[{key.replace('ch', 'Ch. ').replace('Ch. 0', 'Ch. ')}: {title}]({page}.ipynb)"


def mapping_markdown(items: list[tuple[str, tuple[str, ...]]], what: str) -> str:
    """A Markdown table: each item, the book pages (links) and the npqft modules.

    Examples
    --------
    >>> print(mapping_markdown(OBJECTIVES[:1], "objective").splitlines()[2])
    | 1 | A driveline model with the clutch and the backlash in their realistic position | \
[Ch. 4: Driveline model](ch04_driveline_model.ipynb) | npqft.plants.driveline |
    """
    lines = [f"| # | {what} | book pages | npqft |", "|---|---|---|---|"]
    for i, (text, keys) in enumerate(items, 1):
        pages = ", ".join(_link(k) for k in keys)
        mods = "; ".join(dict.fromkeys(PAGES[k][2] for k in keys))
        lines.append(f"| {i} | {text} | {pages} | {mods} |")
    return "\n".join(lines)


def status_markdown() -> str:
    """A Markdown table: each chapter's page and what it reproduces (reproduced or stand-in).

    Examples
    --------
    >>> status_markdown().splitlines()[0]
    '| chapter | page | what the page reproduces, and from which data |'
    """
    lines = ["| chapter | page | what the page reproduces, and from which data |",
             "|---|---|---|"]  # fmt: skip
    lines += [f"| {k} | {_link(k)} | {v} |" for k, v in STATUS.items()]
    return "\n".join(lines)


def strategy_figure() -> Any:
    """Fig. 1.1, "the strategy of control problem solution", redrawn as the npqft data flow.

    Identification (records → FRF set → templates), control design (bounds → loop shaping →
    prefilter) and test (verification on the plant), each box naming its npqft package.
    """
    from .. import plot as nplot

    fig, ax = nplot.new_figure(figsize=(10, 2.8))
    stages = [
        ("records u, y\n(npqft.io)", "identification"),
        ("FRF set\n(npqft.ident)", "identification"),
        ("templates\n(npqft.templates)", "identification"),
        ("bounds\n(npqft.bounds)", "control design"),
        ("loop G\n(npqft.loopshape)", "control design"),
        ("prefilter F\n(npqft.prefilter)", "control design"),
        ("verification\n(npqft.verify)", "test"),
    ]
    colors = {"identification": "#dbe9f6", "control design": "#fde2c8", "test": "#d9f0d3"}
    for i, (text, group) in enumerate(stages):
        x = 1.4 * i
        ax.add_patch(_box(x, colors[group]))
        ax.text(x + 0.55, 0.5, text, ha="center", va="center", fontsize=8)
        if i:
            ax.annotate("", xy=(x, 0.5), xytext=(x - 0.3, 0.5),
                        arrowprops={"arrowstyle": "->", "lw": 1.2})  # fmt: skip
    for group, (a, b) in {"identification": (0, 2), "control design": (3, 5),
                          "test": (6, 6)}.items():  # fmt: skip
        ax.text(1.4 * (a + b) / 2 + 0.55, 1.05, group, ha="center", fontsize=9, weight="bold")
    ax.annotate("", xy=(0.55, 0.05), xytext=(1.4 * 6 + 0.55, 0.05),
                arrowprops={"arrowstyle": "->", "lw": 0.8, "ls": "--",
                            "connectionstyle": "bar,fraction=-0.08"})  # fmt: skip
    ax.text(1.4 * 3 + 0.55, -0.55, "not met: new experiment or new specifications",
            ha="center", fontsize=7)  # fmt: skip
    ax.set_xlim(-0.2, 1.4 * 6 + 1.3)
    ax.set_ylim(-0.7, 1.25)
    ax.axis("off")
    return fig


def _box(x: float, color: str) -> Any:
    """A rounded box of the flow diagram at ``x`` (1.1 wide, 0.2–0.8 high)."""
    from matplotlib.patches import FancyBboxPatch

    return FancyBboxPatch((x, 0.2), 1.1, 0.6, boxstyle="round,pad=0.03", fc=color, ec="0.3")


def summary() -> dict:
    """``ch01_summary.json``: the counts and the chapter each item maps to.

    Examples
    --------
    >>> s = summary()
    >>> s["n_objectives"], s["n_contributions"], s["n_publications"]
    (4, 5, 5)
    """
    lists = {"objectives": OBJECTIVES, "contributions": CONTRIBUTIONS,
             "publications": PUBLICATIONS}  # fmt: skip
    out: dict[str, Any] = {f"n_{k}": len(v) for k, v in lists.items()}
    out.update({k: [{"item": t, "chapters": list(c)} for t, c in v] for k, v in lists.items()})
    out["pages"] = {k: v[1] for k, v in PAGES.items()}
    return out


def comparison_rows() -> list:
    """The counts of §1.1, §1.3 and the publications against the printed ones."""
    from .. import report

    s = summary()
    return [
        report.compare(
            f"number of {k} ({src})", n, s[f"n_{k}"], "", "listed on this page", rel=False
        )  # fmt: skip
        for k, (n, src) in _COUNTS.items()
    ]
