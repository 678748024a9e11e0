# How her walk depends on her body's mass: lenhart2015.osim's 62 kg, her plates' 73.4 kg (their
# mean vertical force over whole strides) and points between and beyond, the segments scaled to
# each (experiment.subject_mass), the muscles unchanged. IK then forward dynamics per point.
#   python scenarios/sweep.py scenarios/sweep_lenhart_mass.yaml
sweep:
  name: sweep_lenhart_mass
  description: >-
    overground_17 on her MRI knee at 62 (the .osim's), 66, 70, 73.4 (her plates') and 77 kg:
    does she walk, and how far is her force from her plates.
  base: gait_normal_lenhart.yaml
  points:
    - {name: osim_62kg, set: {experiment.subject_mass: 62 kg}}
    - {name: m66kg, set: {experiment.subject_mass: 66 kg}}
    - {name: m70kg, set: {experiment.subject_mass: 70 kg}}
    - {name: plates_73_4kg, set: {}}
    - {name: m77kg, set: {experiment.subject_mass: 77 kg}}
  outputs: [completed, fell, solved_until, plates_weight_ratio, grf_stance_rms_r_vertical,
            grf_stance_rms_l_vertical, grf_stance_rms_r_anterior, grf_rms_r_vertical,
            toe_off_error_r, fd_ik_rms_knee_flex_r, fd_ik_rms_hip_flex_r, fd_wall]
