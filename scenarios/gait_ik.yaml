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
