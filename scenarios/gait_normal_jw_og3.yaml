# JW's second walk, og3: the trial the in-vivo loop holds out (fitted on og1, scored here).
# The same body, knee, controllers and marker map as og1 (gait_normal_jw.yaml, extended); its
# own clock: right heel strike at 2.066 s (plate 2), the right single support with the knee
# near extension at 2.31-2.35 s, the left's at 2.88-2.92 s, the implant's record 2.06-3.19 s.
extends: gait_normal_jw.yaml
name: gait_normal_jw_og3
description: JW's og3 on the anthropometric body with his implant knee, IK then forward dynamics.
experiment:
  trial: shared:gc4_jw/jw_ngait_og3.c3d
  grf: shared:gc4_jw/jw_ngait_og3.c3d   # his plates, each given to the foot over it
  static_window: [2.31 s, 2.35 s]
  left_window: [2.88 s, 2.92 s]
  implant_loads: shared:gc4_jw/JW_ngait_og3_contact_loads.csv
  start_time: 1.9 s
  end_time: 3.3 s
