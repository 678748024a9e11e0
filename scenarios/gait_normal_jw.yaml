# JW's walk og1 with his implant knee: the IK of gait_ik_jw.yaml, then the forward dynamics as
# gait_normal_lenhart.yaml (joint PIDs with our derivative, his right leg's 44 muscles by PID on
# their IK lengths, the stabiliser, the floor predicting the force per foot). The tibial
# contact force is read in the implant's tray frame beside what his implant measured
# (docs/invivo_jw.md). A scenario that changes experiment.kind replaces the experiment block,
# hence the trial keys again.
extends: gait_ik_jw.yaml
name: gait_normal_jw
description: JW's og1 on the anthropometric body with his implant knee, IK then forward dynamics.
experiment:
  kind: gait_fd
  trial: shared:gc4_jw/jw_ngait_og1.c3d
  grf: shared:gc4_jw/jw_ngait_og1.c3d   # his plates, each given to the foot over it
  static_window: [1.93 s, 1.97 s]
  left_window: [2.46 s, 2.50 s]
  subject_mass: 65.7 kg
  implant_loads: shared:gc4_jw/JW_ngait_og1_contact_loads.csv
  lab_up: z
  lab_forward: -x
  skin_sink: 10 mm
  marker_map:
    aliases: {RASI: RAsis, LASI: LAsis, RPSI: RPsis, LPSI: LPsis, RSHO: RShoulder,
              LSHO: LShoulder, RHEE: RHeel, LHEE: LHeel, RTTP: RToe, LTTP: LToe}
    unused: [C7, CLAV, STRN, T10, RTHI, LTHI, RKNE, LKNE, RKNM, LKNM, RTIB, LTIB, RANK,
             LANK, RMED, LMED, RTOE, LTOE, RMT5, LMT5, RFHD, LFHD, RBHD, LBHD, RUPA, LUPA,
             RELB, LELB, RFRM, LFRM, RWRA, LWRA, RWRB, LWRB, RFIN, LFIN, RBAK]
    register:
      {RThighSuperior: thigh_r, RThighInferior: thigh_r, RThighLateral: thigh_r,
       LThighSuperior: thigh_l, LThighInferior: thigh_l, LThighLateral: thigh_l,
       RShankSuperior: shank_r, RShankInferior: shank_r, RShankLateral: shank_r,
       LShankSuperior: shank_l, LShankInferior: shank_l, LShankLateral: shank_l,
       RMidfootMedial: rear_foot_r, RMidfootLateral: rear_foot_r,
       RMidfootSuperior: rear_foot_r, RHindfoot: rear_foot_r, LMidfootMedial: rear_foot_l,
       LMidfootLateral: rear_foot_l, LMidfootSuperior: rear_foot_l, LHindfoot: rear_foot_l,
       RToeMedial: toes_r, RToeLateral: toes_r, LToeMedial: toes_l, LToeLateral: toes_l,
       Sacral: pelvis, Lumbar: lower_torso, Thoracic: lower_torso, Neck: upper_torso,
       Sternum: upper_torso, Xiphoid: upper_torso, RElbow: upper_arm_r, LElbow: upper_arm_l,
       RRadius: forearm_r, RUlna: forearm_r, LRadius: forearm_l, LUlna: forearm_l}
    ignore: [RPatella, LPatella, RShoulderCenter, LShoulderCenter, Oglobal, Xglobal, Yglobal,
             Zglobal, RWrist, LWrist]
  marker_stiffness: 10 N/mm
  marker_damping: 1 N*s/mm
  lowpass: 6 Hz
  start_time: 1.5 s
  end_time: 2.9 s
  step: 1 ms
  # His EMG (the C3D's analog channels, taken as his right, implanted leg's) and the model
  # muscles each electrode sees. dud: no muscle.
  emg:
    semimem: semimem_r
    bifeml: bflh_r
    vasmed: vasmed_r
    vaslat: vaslat_r
    rf: recfem_r
    medgas: gasmed_r
    latgas: gaslat_r
    tfl: tfl_r
    tibant: tibant_r
    peronl: perlong_r
    soleus: soleus_r
    addmag: addmagProx_r+addmagMid_r+addmagDist_r+addmagIsch_r
    gmax: glmax1_r+glmax2_r+glmax3_r
    gmed: glmed1_r+glmed2_r+glmed3_r
    sartorius: sart_r
  fd:
    joints: {d: 1000 N*mm*s/deg}
