# Marker-driven IK on the embedded default: the source's subject by the de Leva 1996
# regression with the generated default knee as its right knee, walking the project's normative
# gait filmed by the virtual lab. The knee's tissues, contacts and solver settings are the
# passive-flexion scenario's (one description of the default knee).
extends: knee_passive_flexion.yaml
name: gait_ik
description: >
  Anthropometric source subject (female, 159.5 cm, 59 kg) with the default anatomical right
  knee and a spherical left knee (as the source); normative walk (Perry & Burnfield keypoints),
  virtual lab at 200 Hz with 0.3 mm noise and dropouts; marker bushings 10 N/mm, 1 N*s/mm as
  the source; floor contact and gravity on.
body:
  model: anthropometric
  height: 159.5 cm
  mass: 59 kg
  sex: female
  knees: {right: anatomical, left: spherical}
# The whole walking body's Newton settings (the knee alone keeps its 1e-4 and its modified-
# Newton Jacobian updates): at 1e-4 the forward dynamics of gait_normal_anatomical.yaml failed
# at 0.75 s (h = 1 ms) and 0.89 s (0.5 ms) and completed at 0.25 ms (78 s); the IK took 2965
# steps for 1.1 s (39 s). With 1e-3 and a new Jacobian every step both complete at 1 ms on the
# first attempt, the FD's knee within 0.7 deg RMS of the 0.25 ms run (docs/gait_fd.md).
# Full Newton: on the knee in the walking body the second iteration on a step's first
# Jacobian diverged at most steps, so modified Newton spent five or six iterations and three
# Jacobians a step. Full Newton needs about 2.8 of each: one cycle of IK 63.7 -> 39.9 s and of
# forward dynamics 71.8 -> 38.8 s, the knee 8.0 deg RMS from the IK either way
# (docs/gait_fd.md). The implant knee (gait_ik_jw.yaml) is faster with modified Newton.
solver:
  newton_rel_tol: 1.0e-3
  jacobian_update_per_step: true
  newton: full
experiment:
  kind: gait_ik
  walk: {cycle_time: 1.1 s, cycles: 2, sink: 3 mm}
  lab: {rate: 200 Hz, noise_sd: 0.3 mm, dropout_rate: "0.1 1/s", dropout_duration: 0.05 s}
  marker_stiffness: 10 N/mm
  marker_damping: 1 N*s/mm
  max_gap: 0.2 s
  lowpass: 12 Hz
  lead_in: 0.1 s
  step: 1 ms
  record_rate: 100 Hz
