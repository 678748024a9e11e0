# The same walk with a hinge right knee: the fast case, and the gait benchmark's comparison.
extends: gait_ik.yaml
name: gait_ik_hinge
body:
  knees: {right: hinge}
# Without the knee's contacts the modified-Newton Jacobian holds: updating it every step made
# the forward dynamics slower (4.6 -> 7.5 s wall for one cycle), with no retry either way.
# So does modified Newton: one Jacobian serves many steps.
solver:
  jacobian_update_per_step: false
  newton: modified
