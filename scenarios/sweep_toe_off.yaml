# Where the ground reaction force goes wrong at toe-off (the source's model was right except
# there, and it suspected its spherical left knee): JW's og1 walk (IK then forward dynamics,
# gait_normal_jw.yaml) with one suspect changed per point, scored against his plates per stance
# phase (pre-swing ends at toe-off) and by each foot's toe-off time (docs/gait_fd.md).
#   python scenarios/sweep.py scenarios/sweep_toe_off.yaml
sweep:
  name: sweep_toe_off
  description: >-
    JW og1, IK then FD: the left knee a hinge instead of a ball, the toe joint three times
    stiffer or softer, the skin parts under the feet three times stiffer, the right leg's
    muscle PIDs four times stiffer, its hip flexors (iliacus, psoas) 1.5 and 2 times stronger.
  base: gait_normal_jw.yaml
  points:
    - {name: as_shipped}
    - {name: left_knee_hinge, set: {body.knees.left: hinge}}
    - {name: toe_x3, set: {body.toe.stiffness: 900 N*mm/deg}}
    - {name: toe_div3, set: {body.toe.stiffness: 100 N*mm/deg}}
    - {name: skin_x3, set: {body.skin.stiffness: 300 N/mm}}
    - {name: muscle_gains_x4, set: {experiment.fd.muscles.full_force_error: 0.5 mm}}
    # The iliacus sits at its maximum force through pre-swing: the hip flexors stronger.
    - name: hip_flexors_x1_5
      set: {experiment.fd.muscles.strength: {iliacus_r: 1.5, psoas_r: 1.5}}
    - {name: hip_flexors_x2, set: {experiment.fd.muscles.strength: {iliacus_r: 2, psoas_r: 2}}}
  # The right foot's: the run (1.5-2.9 s) holds no whole left stance on the plates.
  outputs: [completed, toe_off_error_r, grf_rms_r_pre-swing_vertical,
            grf_rms_r_pre-swing_anterior, grf_rms_r_vertical, grf_rms_r_anterior,
            grf_rms_r_terminal_stance_vertical, grf_rms_r_loading_response_vertical]
