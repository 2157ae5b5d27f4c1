# PAL Robotics TALOS (90 kg), talos_reduced.urdf of the example-robot-data
# package (PyPI), which scripts/install-deps.sh installs into mbc's virtual
# environment; ${ROBOT_DATA} is its robots folder unless set (docs/model.md).
name: talos
urdf: "${ROBOT_DATA}/talos_data/robots/talos_reduced.urdf"
legs:
  left:
    joints: [leg_left_1_joint, leg_left_2_joint, leg_left_3_joint, leg_left_4_joint, leg_left_5_joint, leg_left_6_joint]
    # The URDF's left_sole_link, 0.107 m below the ankle; the foot is 0.20 x 0.13 m.
    sole: {link: leg_left_6_link, xyz: [0.0, 0.0, -0.107], rpy: [0, 0, 0], size_m: [0.20, 0.13]}
  right:
    joints: [leg_right_1_joint, leg_right_2_joint, leg_right_3_joint, leg_right_4_joint, leg_right_5_joint, leg_right_6_joint]
    sole: {link: leg_right_6_link, xyz: [0.0, 0.0, -0.107], rpy: [0, 0, 0], size_m: [0.20, 0.13]}
# [rad]; arms a little out and bent at the elbow; every other joint (torso,
# head, wrists, grippers) is locked at 0.
locked: {arm_left_2_joint: 0.2, arm_right_2_joint: -0.2, arm_left_4_joint: -0.6, arm_right_4_joint: -0.6}
push_body: torso_2_link
imu: {link: imu_link}                  # the URDF's IMU frame (on the trunk, locked to the base)
knee_rad: 0.4
