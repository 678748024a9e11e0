# The source's own setup: the generated default knee as the right knee, inside the body, driven
# with the right leg by its 44 muscles (PID on their IK lengths); the knee part computes its
# contact, menisci and ligaments at every step (its loads are not reported yet: the knee's
# passive envelope comes first, docs/knee_laxity_envelope.md). Measured: one cycle completes
# (at h/2 after a failed first attempt, 263 s wall) but the knee buckles under its muscles
# (18 deg RMS from the IK): the body's quadriceps insert on the shank, not on the knee part's
# patella (docs/gait_fd.md). Work in progress, hence not the default.
extends: gait_ik.yaml
name: gait_normal_anatomical
description: normative walk, IK then forward dynamics with the anatomical right knee.
experiment:
  kind: gait_fd
  walk: {cycles: 1.0}
