"""A virtual gait lab: synthetic measured marker data from a truth model.

Units: positions mm, time s, rates Hz (as everywhere in kneeexu). No Exudyn here: the lab
consumes body poses, however they were produced.
"""

from kneeexu.virtual_lab.gaps import GapRecord, bridge_gaps
from kneeexu.virtual_lab.lab import LabRecording, marker_trajectories, record
from kneeexu.virtual_lab.localizer import Localizer, localizer_cluster, misplaced
from kneeexu.virtual_lab.realism import Realism, apply_realism
from kneeexu.virtual_lab.rigid_fit import fit_rigid, fit_track

__all__ = ["GapRecord", "LabRecording", "Localizer", "Realism", "apply_realism", "bridge_gaps",
           "fit_rigid", "fit_track", "localizer_cluster", "marker_trajectories", "misplaced",
           "record"]
