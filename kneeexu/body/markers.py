"""Model markers of the anthropometric body: Plug-in Gait's lower-body and full-body set with
the extras the source added (medial knee and ankle, fifth metatarsal, toe tip), placed from the
body's landmarks in the build pose.

Placement: Plug-in Gait's anatomical descriptions (Vicon Plug-in Gait reference guide), with the
skin and marker-base offsets as fractions of stature (a 14 mm marker on skin adds about 10 mm
to the bony landmark). These are the *model's* markers; a scale step moves them to a subject's
static trial. Names follow Plug-in Gait (``R``/``L`` prefix).
"""

from __future__ import annotations

import numpy as np

from ..virtual_lab.localizer import Localizer
from .model import BodyModel

_SIDE = {"R": ("_r", 1.0), "L": ("_l", -1.0)}


def marker_set(model: BodyModel) -> list[Localizer]:
    """One :class:`Localizer` per segment carrying markers, marker positions in its frame."""
    lm = {k: np.asarray(v, float) for k, v in model.landmarks.items()}
    H = lm["VERT"][1]
    seg = model.segments
    placed: dict[str, dict[str, np.ndarray]] = {}

    def put(segment, name, at):
        placed.setdefault(segment, {})[name] = np.asarray(at, float) - np.asarray(seg[segment].origin)

    mh, xyph, supr = lm["MHIP"], lm["XYPH"], lm["SUPR"]
    put("upper_torso", "C7", supr + H * np.array([-0.075, 0.050, 0.0]))
    put("upper_torso", "CLAV", supr + H * np.array([0.030, 0.0, 0.0]))
    put("upper_torso", "STRN", xyph + H * np.array([0.065, 0.0, 0.0]))
    put("lower_torso", "T10", xyph + H * np.array([-0.080, 0.0, 0.0]))
    for p, (s, z) in _SIDE.items():
        put("pelvis", p + "ASI", mh + H * np.array([0.040, 0.060, 0.075 * z]))
        put("pelvis", p + "PSI", mh + H * np.array([-0.075, 0.075, 0.028 * z]))
        hjc, kjc, ajc = lm["HJC" + s], lm["KJC" + s], lm["AJC" + s]
        put("thigh" + s, p + "THI", hjc + 0.6 * (kjc - hjc) + H * np.array([0.0, 0.0, 0.045 * z]))
        put("thigh" + s, p + "KNE", kjc + H * np.array([0.0, 0.0, 0.036 * z]))
        put("thigh" + s, p + "KNM", kjc + H * np.array([0.0, 0.0, -0.036 * z]))
        put("shank" + s, p + "TIB", kjc + 0.6 * (ajc - kjc) + H * np.array([0.0, 0.0, 0.034 * z]))
        put("shank" + s, p + "ANK", ajc + H * np.array([0.0, 0.0, 0.026 * z]))
        put("shank" + s, p + "MED", ajc + H * np.array([0.0, 0.006, -0.024 * z]))
        heel, mtp, tip = lm["HEEL" + s], lm["MTP" + s], lm["TTIP" + s]
        put("rear_foot" + s, p + "HEE", heel + H * np.array([-0.006, 0.022, 0.0]))
        sole_mtp = np.array([mtp[0], 0.0, mtp[2]])
        put("rear_foot" + s, p + "TOE", sole_mtp + H * np.array([0.0, 0.024, 0.004 * z]))
        put("rear_foot" + s, p + "MT5", sole_mtp + H * np.array([-0.012, 0.012, 0.030 * z]))
        put("toes" + s, p + "TTP", tip + H * np.array([-0.008, 0.014, 0.0]))
        vert = lm["VERT"]
        put("head_neck", p + "FHD", vert + H * np.array([0.055, -0.045, 0.035 * z]))
        put("head_neck", p + "BHD", vert + H * np.array([-0.060, -0.050, 0.035 * z]))
        sjc, ejc, wjc, met = lm["SJC" + s], lm["EJC" + s], lm["WJC" + s], lm["MET3" + s]
        put("scapula" + s, p + "SHO", sjc + H * np.array([0.0, 0.022, 0.012 * z]))
        put("upper_arm" + s, p + "UPA", sjc + 0.55 * (ejc - sjc) + H * np.array([0.0, 0.0, 0.030 * z]))
        put("upper_arm" + s, p + "ELB", ejc + H * np.array([-0.008, 0.0, 0.026 * z]))
        put("forearm" + s, p + "FRM", ejc + 0.55 * (wjc - ejc) + H * np.array([0.0, 0.0, 0.024 * z]))
        put("forearm" + s, p + "WRA", wjc + H * np.array([0.016, 0.0, 0.006 * z]))
        put("forearm" + s, p + "WRB", wjc + H * np.array([-0.016, 0.0, 0.006 * z]))
        put("hand" + s, p + "FIN", met + H * np.array([0.0, 0.0, 0.010 * z]))
    put("scapula_r", "RBAK", np.asarray(seg["scapula_r"].origin) + np.asarray(seg["scapula_r"].com)
        + H * np.array([-0.025, 0.0, 0.0]))
    return [Localizer(f"{name}_markers", name, {k: tuple(v) for k, v in pts.items()})
            for name, pts in placed.items()]


def markers_from_sites(model: BodyModel) -> list[Localizer]:
    """A model's ``marker:<name>`` sites (an OpenSim model's markers) as one
    :class:`Localizer` per segment."""
    placed: dict[str, dict] = {}
    for key, site in model.sites.items():
        if key.startswith("marker:"):
            placed.setdefault(site.segment, {})[key[len("marker:"):]] = site.point
    return [Localizer(f"{name}_markers", name, pts) for name, pts in placed.items()]
