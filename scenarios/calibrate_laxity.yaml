# Zero-load-length calibration on a laxity test (the source's chapter 2), on the
# generated default knee. The laxity test itself is synthetic: a virtual lab records a truth knee
# moved through its envelope by a virtual examiner (kneeexu.experiments.laxity_calibration).
# Knee, ligament stiffness and contact laws come from the passive-flexion scenario; only the 12
# tibiofemoral bundles and the tibiofemoral contacts take part (no patella, no menisci).
extends: knee_passive_flexion.yaml
name: calibrate_laxity
description: >-
  Virtual laxity test (flexion 0-120 deg with varus-valgus, internal-external rotation and drawer),
  recorded with misplaced localizers, skin artifact, noise and dropouts; l0 calibrated by the
  source's midpoint rule, the force-law inversion and the Illinois secant, and checked against the
  truth knee.
experiment:
  kind: laxity_calibration
  threshold: 50 N              # the source's acceptance force
  target_fraction: 0.8         # force-law and Illinois aim at 40 N: room below the threshold
  methods: [source_rule, force_law, illinois]
  max_iterations: 30
  step: 2 ms                   # the source used 10 ms in Adams; 2 ms keeps the contact Newton easy
  bushings:                    # the source's Table 2.1
    body_stiffness: 80 N/mm
    body_rotational_stiffness: 10 N*mm/deg
    equilibrium_marker_stiffness: 100 N/mm
    marker_stiffness: 10 N/mm
    marker_damping: 1 N*s/mm
  examiner:
    duration: 12 s             # the source's test lasted about 2 min; the envelope is the same
    max_flexion: 120 deg
    varus_valgus: 4 deg
    internal_external: 10 deg
    drawer: 4 mm
    thigh_swing: 15 deg
    hip_distance: 400 mm
  lab:
    rate: 100 Hz
    noise_sd: 0.3 mm
    dropout_rate: 0.2 1/s      # per marker
    dropout_duration: 50 ms
    skin_artifact: 1 mm        # follows the flexion
    misplacement: 3 mm         # localizer strap vs its place in the MRI
    misplacement_angle: 3 deg
    max_gap: 200 ms            # longer gaps stay open (that marker's bushing is off meanwhile)
    seed: 7
