# Close the loop on measured knee kinematics: the Lenhart knee driven by the
# dynamic-MRI experiments of its own subject (passive, inertial and elastic loading, cyclic
# flexion 5-45 deg at 0.5 Hz; ../shared/data/jam_healthy_knee), compared with the measured
# tibiofemoral and patellofemoral Grood-Suntay kinematics; the residual loop then looks for the
# effect the model lacks. Knee, tissues and solver as in the Lenhart passive-flexion scenario.
extends: knee_passive_flexion_lenhart.yaml
name: dynamic_mri_loop
description: >-
  Lenhart knee, flexion and shank load from kfec_*.mot, supine gravity; residuals against the
  dynamic-MRI kinematics, attribution over the candidate effects, refit, before/after report.
# smith2019.osim's zero-load lengths (that model's calibration of this very subject) instead of
# the source's imaging-length rule: with every bundle slack at the imaging pose the knee has no
# rotational stiffness near extension, and the loaded conditions snap through in internal
# rotation (+10 -> -10 deg in 20 ms) and fail at t = 1.0-1.5 s (measured).
ligaments:
  l0_rule: smith2019
# The relaxed leg's tone in place of the source's quadriceps tone (4 x 7.5 N): every
# knee-crossing muscle of smith2019.osim at 2 % activation, the hip flexed 20 deg, as
# jam-resources simulates this subject's passive condition ("all muscles to 2% activation to
# represent passive state", with muscle physiology; exampleValidationHealthyKnee.m); the ankle
# as the .mot holds it. Each at its current length with its passive force (Thelen 2003 curves,
# rigid tendon, straight lines without wraps: kneeexu/knee/tone.py). The loaded conditions
# keep the same tone; the flexion driver carries their load (docs/knee_passive_envelope.md).
knee:
  quadriceps: {force_per_line: 0 N}
  muscle_tone:
    law: hill_rigid_tendon
    hip_flexion: 20 deg
    ankle_flexion: -20 deg
    muscles: {recfem_r: 0.02, vasmed_r: 0.02, vaslat_r: 0.02, vasint_r: 0.02,
              bflh_r: 0.02, bfsh_r: 0.02, semimem_r: 0.02, semiten_r: 0.02,
              grac_r: 0.02, sart_r: 0.02, tfl_r: 0.02, gaslat_r: 0.02, gasmed_r: 0.02}
experiment:
  kind: dynamic_mri
  conditions: [passive, inertia, elastic]
  condition: passive
  settle_time: 0.4 s
  flexion_ramp: 0.5 s
  # The measured frames span t = 1.45 ... 3.5 s (one 2 s cycle, kneeexu.io.dynamic_mri).
  end_time: 3.6 s
  loop:
    # Model effects and comparison effects (kneeexu/effects.py). The frame offset is left out:
    # the measured frames are the model's own bodies (same MRI), so a constant offset of every
    # coordinate would only absorb what the loop should explain.
    candidates: [prestrain_cruciates, prestrain_collaterals, prestrain_patellar_tendon,
                 prestrain_retinacula, contact_stiffness, quadriceps_tone, flexor_tone,
                 femoral_cartilage_thickness, capsule_and_corners, shank_rotation_restraint,
                 tibial_load, clock_offset]
    channels: [tibia_adduction, tibia_internal_rotation, tibia_lateral, tibia_anterior,
               tibia_proximal, patella_flexion, patella_tilt_medial, patella_lateral,
               patella_anterior, patella_proximal]
    # The frames are binned over many cycles: their frame-to-frame jitter (0.1-0.7 mm/deg
    # from second differences) understates the registration error. Our assumption, not the
    # data set's: at least 0.5 mm and 1 deg per coordinate.
    noise_floor_length: 0.5 mm
    noise_floor_angle: 1 deg
    # The run of the closing note (results 2026-12-13) used 0.05 and 2 refined candidates;
    # the default is 0.1 per parameter, under which its three selections score 0.13, 0.32
    # and 0.57 on the same held-out shares (>= 0.1): the same effects.
    penalty: 0.05
    threshold: 0.1
    significance: 5
    refine_top: 2
    max_iterations: 6
    max_effects: 2
    workers: 2
