# The MRI knee's own subject (Lenhart 2015 / Smith 2019; ../shared/data/jam_healthy_knee): her
# overground walk on lenhart2015.osim, scaled to her static trial first, with her MRI knee
# inside in place of the .osim's right knee and patella. The left knee keeps the .osim's
# flexion (its coupled rotations and translations frozen: a hinge). Floor contact on, the force
# per foot set beside her plates. The knee part is knee_passive_flexion_lenhart_literature.yaml's
# (smith2019's strains at the contact pose, posterior capsule, posterior oblique and
# popliteofibular strands), whose tissue sections this extends: on the source rule (l0 = imaging
# length, no posterior strands) this IK fails after four attempts at t = 0.46 s; with them it
# completes (docs/gait_fd.md, the Lenhart walk).
extends: knee_passive_flexion_lenhart_literature.yaml
name: gait_ik_lenhart
description: overground_17 on lenhart2015.osim, scaled to static1, marker bushings as the source.
body:
  model: osim
  osim: shared:jam_healthy_knee/lenhart2015.osim
  osim_knee: knee_r
  osim_patella: patella_r
  # Skin under her feet (no sole in the .osim: heights from the trial, kneeexu.body.osim_feet).
  # 50 g skin parts, of the order of a heel fat pad: the 5 g default needs ~0.1 ms steps once
  # the contact is a centimetre deep.
  skin: {mass: 50 g}
# Full Newton (a new Jacobian at every iteration; the knee's 1e-4 tolerance kept): with her
# plates' weight her IK and forward dynamics each complete at 1 ms on the first attempt,
# 141 s and 168 s; with modified Newton the forward dynamics needed h/8, 605 s
# (docs/gait_fd.md).
solver:
  newton: full
experiment:
  kind: gait_ik
  trial: shared:jam_healthy_knee/overground_17.trc
  static: shared:jam_healthy_knee/static1.trc
  # Her weight by her plates: their mean vertical force over whole strides with every step
  # on them, 719-720 N (the forward dynamics' report). Her mass is not stated with the data;
  # lenhart2015.osim's segments sum to 62.0 kg, 18 % lighter (docs/gait_fd.md, "Her plates
  # weigh her").
  subject_mass: 73.4 kg
  grf: shared:jam_healthy_knee/overground_17_grf.mot
  external_loads: shared:jam_healthy_knee/overground_17_ext_loads.xml
  floor: true
  marker_map:
    ignore: [L.Scapula]  # on the trial, not on the model
  marker_stiffness: 10 N/mm
  marker_damping: 1 N*s/mm
  lowpass: 6 Hz
  step: 1 ms
