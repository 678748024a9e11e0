"""The body as parts: segments, joints, skin and sites, described without Exudyn.

:func:`describe_body` turns a scenario's ``body:`` section into a :class:`~.model.BodyModel`:
``model: anthropometric`` by the de Leva 1996 regression with ellipsoids and the source's
mean-density rule (:mod:`.anthropometric`). The knee is attached at the ``thigh_<side>/knee`` and
``shank_<side>/knee`` sites. ``python -m kneeexu.body <scenario.yaml>`` prints the segments'
masses against the regression's.
"""

from .anthropometric import describe_anthropometric, mass_report
from .model import BodyModel, Bushing, Joint, Regression, Segment, Site


def describe_body(body, name: str = "body") -> BodyModel:
    """The body of a validated ``body:`` section (:class:`kneeexu.scenario.body_schema.Body`)."""
    return describe_anthropometric(body, name=name)


__all__ = ["BodyModel", "Bushing", "Joint", "Regression", "Segment", "Site", "describe_body",
           "mass_report"]
