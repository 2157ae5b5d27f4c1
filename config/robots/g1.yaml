# Unitree G1 (33 kg, 29 DoF), g1_29dof_rev_1_0.urdf of the example-robot-data
# package (PyPI), which scripts/install-deps.sh installs into mbc's virtual
# environment; ${ROBOT_DATA} is its robots folder unless set (docs/model.md).
name: g1
urdf: "${ROBOT_DATA}/g1_description/urdf/g1_29dof_rev_1_0.urdf"
legs:
  left:
    joints: [left_hip_pitch_joint, left_hip_roll_joint, left_hip_yaw_joint, left_knee_joint, left_ankle_pitch_joint, left_ankle_roll_joint]
    # The rectangle of the URDF's four contact spheres under the foot
    # (x from -0.05 to 0.12, y +-0.025..0.03, 0.035 below the ankle-roll frame).
    sole: {link: left_ankle_roll_link, xyz: [0.035, 0.0, -0.035], rpy: [0, 0, 0], size_m: [0.17, 0.06]}
  right:
    joints: [right_hip_pitch_joint, right_hip_roll_joint, right_hip_yaw_joint, right_knee_joint, right_ankle_pitch_joint, right_ankle_roll_joint]
    sole: {link: right_ankle_roll_link, xyz: [0.035, 0.0, -0.035], rpy: [0, 0, 0], size_m: [0.17, 0.06]}
# [rad]; elbows bent; waist, shoulders and wrists are locked at 0.
locked: {left_elbow_joint: 0.3, right_elbow_joint: 0.3}
push_body: torso_link
imu: {link: imu_in_pelvis}             # the URDF's pelvis IMU frame
knee_rad: 0.4
params: ../controller-g1.yaml            # a softer posture hold (see there)
