# config/controller.yaml with the moving-ground references (docs/controller.md,
# "Moving ground"): the desired CoM leans into the support acceleration the
# feet measure, with that acceleration fed forward, and a loaded foot follows
# its own filtered motion. Not the default: see the measurements there.
extends: controller.yaml

momentum:
  reference: lipm               # [-]

joint_accelerations:
  foot_reference: follow_support # [-]
