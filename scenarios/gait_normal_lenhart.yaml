# The gait simulation on the MRI knee's own subject (Lenhart 2015 / Smith 2019;
# ../shared/data/jam_healthy_knee): her overground_17 walk on lenhart2015.osim scaled to her
# static trial, her MRI knee part as the right knee (gait_ik_lenhart.yaml), the IK then the
# forward dynamics: joint PIDs (the source's P and I, our derivative as in gait_normal.yaml),
# her right leg's 44 muscles by PID on their IK lengths, the stabiliser, the floor predicting
# the force per foot beside her plates (never applied). A scenario that changes
# experiment.kind replaces the experiment block, hence the trial keys again.
# Measured (docs/gait_fd.md, "Her plates weigh her"): she walks her whole 2.57 s, vertical force
# 0.37 BW RMS over her stances on the plates; right toe-off -10 ms. At lenhart2015.osim's 62 kg
# she fell at 1.73 s (the pelvis 30° from its IK orientation) after her right knee opened
# laterally in single stance; with the source's derivative it failed at 0.1 s.
extends: gait_ik_lenhart.yaml
name: gait_normal_lenhart
description: overground_17 on lenhart2015.osim with her MRI knee, IK then forward dynamics.
experiment:
  kind: gait_fd
  trial: shared:jam_healthy_knee/overground_17.trc
  static: shared:jam_healthy_knee/static1.trc
  subject_mass: 73.4 kg  # her plates' weight of her, as in gait_ik_lenhart.yaml
  grf: shared:jam_healthy_knee/overground_17_grf.mot
  external_loads: shared:jam_healthy_knee/overground_17_ext_loads.xml
  floor: true
  marker_map:
    ignore: [L.Scapula]  # on the trial, not on the model
  marker_stiffness: 10 N/mm
  marker_damping: 1 N*s/mm
  lowpass: 6 Hz
  step: 1 ms
  fd:
    joints: {d: 1000 N*mm*s/deg}
