# The shipped 52 kg biped (docs/model.md): the default robot everywhere.
# Contract: ../shared/DESIGN.md, "Robot files".
name: biped
urdf: ../../models/biped.urdf          # relative to this file
legs:                                  # six joints each, hip to ankle
  left:
    joints: [l_hip_yaw, l_hip_roll, l_hip_pitch, l_knee, l_ankle_pitch, l_ankle_roll]
    # The sole frame in the ankle frame l_foot: the URDF's l_sole, 0.08 m
    # below the ankle; [length, width] of the sole box [m].
    sole: {link: l_foot, xyz: [0.02, 0, -0.08], rpy: [0, 0, 0], size_m: [0.22, 0.12]}
  right:
    joints: [r_hip_yaw, r_hip_roll, r_hip_pitch, r_knee, r_ankle_pitch, r_ankle_roll]
    sole: {link: r_foot, xyz: [0.02, 0, -0.08], rpy: [0, 0, 0], size_m: [0.22, 0.12]}
locked: {}                             # no movable joint besides the legs
push_body: torso
knee_rad: 0.4                          # [rad] knee bend of the standing posture
