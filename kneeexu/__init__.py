"""kneeexu: a subject-specific human body with an anatomical knee, on Exudyn.

Internal unit system: millimetre, tonne, second, newton (see :mod:`kneeexu.units`).
Descriptions (anatomy, tissues, knee) never import Exudyn; only the builder and the
experiments that drive a built model do.
"""

__version__ = "0.1.0"
