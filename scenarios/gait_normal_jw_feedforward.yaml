# JW's og1 as gait_normal_jw.yaml, with the controllers' feed-forward from inverse dynamics:
# the moments his IK motion needs under his plates, the right leg's share by static
# optimisation, the rest to the torque-driven joints, the PIDs correcting on top
# (experiment.fd.feedforward, docs/gait_feedforward.md). Still blind of his implant's force; no
# longer blind of his plates, whose force shaped the feed-forward (never applied).
# Measured: tray-frame total 518 N RMS over the stance (1109 N without), medial 380 N
# (855 N), lateral 298 N (359 N); right knee tracked to 4.5 deg RMS (6.9 deg).
extends: gait_normal_jw.yaml
name: gait_normal_jw_feedforward
description: JW's og1 with his implant knee, forward dynamics with an inverse-dynamics feed-forward.
experiment:
  fd:
    feedforward: {kind: inverse_dynamics}
