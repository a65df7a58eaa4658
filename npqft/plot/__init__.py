"""Pictures: Nichols charts, Bode, Nyquist, time responses inside envelopes.

Plots take values and never compute designs. Figure size, fonts and colours come from
one style file (``npqft.mplstyle``), applied on import; notebooks never set them.

Submodules by kind of picture (all re-exported here):

- ``_frf``: spectra, frequency-response estimates, coherence (Chapter 3).
- ``_plant``: plant characteristics and simulated responses (Chapter 4).
- ``_nichols``: Nichols chart, M-contours, templates, bounds, loops (Chapter 5).
- ``_spec``: template Nyquist plots, tracking/disturbance specs on a Bode plot (Chapter 5).
- ``_time``: time responses inside time-domain envelopes.
- ``_diagram``: block diagrams of the thesis (``block_diagram`` with ``Block``, ``Sum``,
  ``Point``, ``Arrow``; Fig. 3.1, 3.2, 4.3, 5.11, 7.1).
"""

from ._diagram import *  # noqa: F403
from ._frf import *  # noqa: F403
from ._nichols import *  # noqa: F403
from ._plant import *  # noqa: F403
from ._spec import *  # noqa: F403
from ._style import COLORS as COLORS
from ._style import STYLE_FILE as STYLE_FILE
from ._style import figure_and_axes as figure_and_axes
from ._style import new_figure as new_figure
from ._style import use_style as use_style
from ._time import *  # noqa: F403

use_style()

from . import _diagram, _frf, _nichols, _plant, _spec, _style, _time  # noqa: E402

__all__ = sorted(
    set(_diagram.__all__)
    | set(_frf.__all__)
    | set(_nichols.__all__)
    | set(_plant.__all__)
    | set(_spec.__all__)
    | set(_time.__all__)
    | set(_style.__all__)
)
