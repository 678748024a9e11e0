# The residual loop at gait level: JW's og1 forward dynamics with his implant knee against
# the forces his implant measured, the effect found there applied unchanged to og3 and scored
# blind (docs/invivo_jw.md). Candidates are the gait-level effects of kneeexu/effects.py
# (co-contraction, muscle PID gains, the pelvis stabiliser), the retained PCL's reference strain
# (prestrain_cruciates: the implant keeps no ACL), insert compliance as the contact's modulus,
# the implant's medial-lateral placement and the clock between the C3D and the implant's
# record. Marker offsets and plate registration would change the IK, which the loop
# holds fixed (kneeexu/experiments/gait_model.py); the plates are never applied.
name: invivo_loop
description: the in-vivo loop on JW's implant forces, fitted on og1, scored on og3.
geometry:
  knee: gc4_jw
experiment:
  kind: invivo_loop
  fit: gait_normal_jw.yaml
  held_out: gait_normal_jw_og3.yaml
  loop:
    candidates: [co_contraction, muscle_gains, stabiliser, prestrain_cruciates,
                 contact_stiffness, implant_ml_offset, clock_offset]
    channels: [tray_medial, tray_lateral, tray_total]
    # σ per channel [N]: on og3 the implant's load cells and its processed contact loads
    # differ by 47 N RMS in total (docs/implant_knee.md), the measurement's own uncertainty.
    noise: {tray_medial: 47.0, tray_lateral: 47.0, tray_total: 47.0}
    refine_top: 2
    max_iterations: 4
    restarts: 2
    workers: 2
