# The Grand Challenge subject JW (../shared/data/gc4_jw; Fregly et al. 2012): his overground
# walk og1 (C3D, 120 Hz, lab z up, walking towards -x) on the anthropometric body, with his
# implant knee as the right knee (knee_passive_flexion_gc4_jw.yaml's knee sections, extended).
# He has no static trial: the static fit takes a moment of his right single support with the
# knee near extension (1.93-1.97 s, the right heel still on plate 2, the left foot in swing),
# and one of his left single support for the left leg's markers. His marker set is not Plug-in
# Gait's and shows no knee or ankle landmark: the anatomical markers are aliased onto the
# model's, his thigh, shank, midfoot and toe clusters registered on their segments at those
# poses. Only what the aliased landmarks show is scaled (pelvis, shoulders, feet with shoes);
# the other segments keep the body's proportions.
# Height: 1.66 m as reported for JW (secondary sources, not confirmed: docs/invivo_jw.md); the
# scale factors the static fit finds say how far his markers differ from it. Mass: 65.7 kg
# from his standing force (../shared/data/README.md).
extends: knee_passive_flexion_gc4_jw.yaml
name: gait_ik_jw
description: JW's overground walk og1 on the anthropometric body with his implant knee, IK.
body:
  model: anthropometric
  height: 166 cm
  mass: 65.7 kg
  sex: male
  knees: {right: anatomical, left: spherical}
solver:
  newton_rel_tol: 1.0e-3
  jacobian_update_per_step: true
experiment:
  kind: gait_ik
  trial: shared:gc4_jw/jw_ngait_og1.c3d
  grf: shared:gc4_jw/jw_ngait_og1.c3d   # his plates, each given to the foot over it
  static_window: [1.93 s, 1.97 s]
  left_window: [2.46 s, 2.50 s]   # his left single support, the right foot in swing
  subject_mass: 65.7 kg
  lab_up: z
  lab_forward: -x
  marker_map:
    aliases:
      RASI: RAsis
      LASI: LAsis
      RPSI: RPsis
      LPSI: LPsis
      RSHO: RShoulder
      LSHO: LShoulder
      RHEE: RHeel
      LHEE: LHeel
      RTTP: RToe
      LTTP: LToe
    unused: [C7, CLAV, STRN, T10, RTHI, LTHI, RKNE, LKNE, RKNM, LKNM, RTIB, LTIB, RANK,
             LANK, RMED, LMED, RTOE, LTOE, RMT5, LMT5, RFHD, LFHD, RBHD, LBHD, RUPA, LUPA,
             RELB, LELB, RFRM, LFRM, RWRA, LWRA, RWRB, LWRB, RFIN, LFIN, RBAK]
    register:
      RThighSuperior: thigh_r
      RThighInferior: thigh_r
      RThighLateral: thigh_r
      LThighSuperior: thigh_l
      LThighInferior: thigh_l
      LThighLateral: thigh_l
      RShankSuperior: shank_r
      RShankInferior: shank_r
      RShankLateral: shank_r
      LShankSuperior: shank_l
      LShankInferior: shank_l
      LShankLateral: shank_l
      RMidfootMedial: rear_foot_r
      RMidfootLateral: rear_foot_r
      RMidfootSuperior: rear_foot_r
      RHindfoot: rear_foot_r
      LMidfootMedial: rear_foot_l
      LMidfootLateral: rear_foot_l
      LMidfootSuperior: rear_foot_l
      LHindfoot: rear_foot_l
      RToeMedial: toes_r
      RToeLateral: toes_r
      LToeMedial: toes_l
      LToeLateral: toes_l
      Sacral: pelvis
      Lumbar: lower_torso
      Thoracic: lower_torso
      Neck: upper_torso
      Sternum: upper_torso
      Xiphoid: upper_torso
      RElbow: upper_arm_r
      LElbow: upper_arm_l
      RRadius: forearm_r
      RUlna: forearm_r
      LRadius: forearm_l
      LUlna: forearm_l
    # On the patella (it slides on the femur), virtual or lab-frame points, the wrist centre.
    ignore: [RPatella, LPatella, RShoulderCenter, LShoulderCenter, Oglobal, Xglobal, Yglobal,
             Zglobal, RWrist, LWrist]
  # He walks in shoes: the skin under the model's feet is moved to where its lowest reach over
  # the trial is 10 mm below the floor (body.osim_feet.sink's default for .osim feet).
  skin_sink: 10 mm
  marker_stiffness: 10 N/mm
  marker_damping: 1 N*s/mm
  lowpass: 6 Hz
  start_time: 1.5 s
  end_time: 2.9 s
  step: 1 ms
