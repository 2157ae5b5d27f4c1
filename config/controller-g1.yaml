# config/controller.yaml for the Unitree G1 (config/robots/g1.yaml names it
# as its `params`): a softer posture hold (mbc-controller --state estimated,
# until the estimate has started and settled). The biped's 500 N m/rad and
# 10 N m s/rad at 1 kHz chattered on G1's light links: joint rates of
# 65 rad/s, which the estimator refused as saturated encoders, so that the
# estimate never started and the robot fell at 3.4 s of forward-push.
extends: controller.yaml

safety:
  hold_stiffness_nm_per_rad: 100       # [N m/rad]
  hold_damping_nms_per_rad: 2          # hips and knees [N m s/rad]
  hold_ankle_damping_nms_per_rad: 0.2  # ankles [N m s/rad]
