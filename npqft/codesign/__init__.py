"""G and F chosen together against the nonlinear closed loop, and the physical floor (issue 13).

QFT (Chapters 5, 7) shapes G against bounds on ``|T|`` at a few frequencies and then fits F
to the magnitude band ``[|T_L|, |T_U|]``; neither step sees the phase of ``T`` nor the
nonlinear plant, so on the Chapter 7 driveline both the thesis' design and ours leave the
time-domain tracking envelope (§7.9). This package chooses G and F *together* against the
nonlinear closed-loop runs, with the QFT bounds kept as constraints, and computes the
excursion no controller avoids.

==========================================  ===============================================
What                                        Function
==========================================  ===============================================
the excursion no causal controller avoids   :func:`envelope_floor` → :class:`EnvelopeFloor`
(transport delay, torque restriction,
backlash traverse; extension of §7.9)
the smallest worst excursion on both       :func:`joint_floor` → :class:`JointFloor`
borders at once (trajectory optimisation
of the demand; a floor for every causal
controller, up to its tolerance)
G and F together on the nonlinear runs,     :func:`codesign` → :class:`CoDesign`
QFT loop and prefilter bounds as penalties  (``.controller``, ``.prefilter``, ``.ok``)
the search coordinates (Bode form)          :class:`BodeForm`
==========================================  ===============================================
"""

from ._design import BodeForm, CoDesign, codesign
from ._floor import EnvelopeFloor, envelope_floor
from ._follow import (
    Generated,
    ModelFollowing,
    ReferenceGenerator,
    model_following,
    reference_generator,
)
from ._joint import JointFloor, joint_floor

__all__ = [
    "envelope_floor",
    "EnvelopeFloor",
    "joint_floor",
    "JointFloor",
    "codesign",
    "CoDesign",
    "BodeForm",
    "reference_generator",
    "ReferenceGenerator",
    "Generated",
    "model_following",
    "ModelFollowing",
]
