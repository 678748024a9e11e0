"""The knee as a part: a scenario and a knee geometry in, a :class:`~.model.KneeModel` out
(bodies, ligament bundles, meniscus wedges and joints, contact pairs), no Exudyn here.
:mod:`.geometry` loads a knee's surfaces, :mod:`.bundles` its ligament lines, :mod:`.menisci`
the wedges and their joints, :mod:`.contacts` the contact pairs, :mod:`.describe` joins them."""

from .describe import (DEFAULT_QUADRICEPS, LENHART_QUADRICEPS, SOURCE_BUNDLES, body_poses,
                       describe_knee, lenhart_bundle_report, ligament_lengths,
                       meniscus_joint_table, meniscus_markdown)
from .model import KneeModel, QuadricepsLine, ToneLine

__all__ = ["DEFAULT_QUADRICEPS", "LENHART_QUADRICEPS", "SOURCE_BUNDLES", "KneeModel",
           "QuadricepsLine", "ToneLine", "body_poses", "describe_knee", "lenhart_bundle_report",
           "ligament_lengths", "meniscus_joint_table", "meniscus_markdown"]
