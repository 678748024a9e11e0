# The same walk with a hinge right knee: the fast case, and the gait benchmark's comparison.
extends: gait_ik.yaml
name: gait_ik_hinge
body:
  knees: {right: hinge}
