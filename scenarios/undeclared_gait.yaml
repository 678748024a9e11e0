# The gait-level undeclared-effect cases' subject (kneeexu/experiments/gait_loop_cases.py,
# benchmarks/invivo_undeclared.py) and the in-vivo loop's short form: JW's og1 model over his
# right loading response, 1.65-1.95 s (heel strike at 1.68 s; the first 0.1 s settles the body
# onto its feet). The benchmark widens the window.
extends: gait_normal_jw.yaml
name: undeclared_gait
description: JW's og1 loading response, the subject of the gait-level undeclared-effect cases.
experiment:
  start_time: 1.65 s
  end_time: 1.95 s
