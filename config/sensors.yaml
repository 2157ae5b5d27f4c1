# The simulated sensors of mbc-sim (docs/simulator.md, Sensors), published on
# MBC_SENSORS every control period. mbc-sim reads this file by default;
# --sensors FILE reads another, --sensor-preset NAME picks a preset,
# --sensor-seed N replaces the seed. Every key is required unless marked
# optional; unknown keys are errors.
#
# The `realistic` figures are of the order of the datasheets of:
#   IMU: a tactical-grade MEMS IMU of the ADIS16470 / 3DM-GX5 class (gyro
#        rate noise density 0.008 deg/s/sqrt(Hz), in-run bias stability
#        8 deg/h; accelerometer velocity random walk 0.037 m/s/sqrt(h),
#        in-run bias stability 13 ug);
#   encoders: 17-bit absolute joint encoders (131072 counts per turn), the
#        joint rates as from differencing them over one 1 ms period;
#   force/torque: an ATI Mini58-class 6-axis sensor at each ankle.
# They are orders of magnitude, not one part's calibration sheet.

preset: realistic      # the preset used [-]
seed: 1                # seed of every noise stream [-] (optional, default 1)

imu:
  link: torso          # URDF link the IMU is fixed to [-]
  xyz_m: [0.0, 0.0, 0.20]   # IMU origin in the link frame [m] (optional, default 0)
  rpy_rad: [0.0, 0.0, 0.0]  # IMU axes in the link frame, URDF roll pitch yaw [rad] (optional)

# The force/torque sensors sit in each foot link's frame at its ankle joint
# (the joint's centre): the wrench the foot exerts on the leg, torque about
# that point, then force, foot axes.

presets:
  # No noise and no bias; the encoders keep their 17-bit resolution.
  - name: ideal
    gyro:
      noise_density: 0.0       # white noise [rad/s/sqrt(Hz)]
      bias: 0.0                # initial bias, std per axis [rad/s]
      bias_random_walk: 0.0    # bias random walk [rad/s^2/sqrt(Hz)] = [rad/s/sqrt(s)]
    accelerometer:
      noise_density: 0.0       # white noise [m/s^2/sqrt(Hz)]
      bias: 0.0                # initial bias, std per axis [m/s^2]
      bias_random_walk: 0.0    # bias random walk [m/s^3/sqrt(Hz)] = [m/s^2/sqrt(s)]
    encoder:
      counts_per_rev: 131072   # counts per revolution, 0 = not quantised [-]
      noise_rad: 0.0           # white noise before quantisation, std [rad]
    joint_rate:
      noise_rad_s: 0.0         # white noise per sample, std [rad/s]
    force_torque:
      force_noise_n: 0.0       # white noise per sample, std per axis [N]
      torque_noise_nm: 0.0     # white noise per sample, std per axis [N m]
      force_bias_n: 0.0        # bias, drawn once per run, std per axis [N]
      torque_bias_nm: 0.0      # bias, drawn once per run, std per axis [N m]

  # Datasheet figures of the classes named above.
  - name: realistic
    gyro:
      noise_density: 1.4e-4    # 0.008 deg/s/sqrt(Hz) [rad/s/sqrt(Hz)]
      bias: 1.7e-3             # 0.1 deg/s left after start-up calibration [rad/s]
      bias_random_walk: 4.0e-6 # 8 deg/h in-run stability over ~100 s [rad/s^2/sqrt(Hz)]
    accelerometer:
      noise_density: 6.2e-4    # 0.037 m/s/sqrt(h) [m/s^2/sqrt(Hz)]
      bias: 0.05               # about 5 mg after calibration [m/s^2]
      bias_random_walk: 1.3e-5 # 13 ug in-run stability over ~100 s [m/s^3/sqrt(Hz)]
    encoder:
      counts_per_rev: 131072   # 17 bit [-]
      noise_rad: 2.0e-5        # under half a count (4.8e-5 rad) [rad]
    joint_rate:
      noise_rad_s: 0.02        # one count over 1 ms, differenced: 4.8e-5 / sqrt(6) / 1e-3 [rad/s]
    force_torque:
      force_noise_n: 0.25      # [N]
      torque_noise_nm: 0.01    # [N m]
      force_bias_n: 1.0        # offset left after taring, drift [N]
      torque_bias_nm: 0.03     # [N m]

  # Three times every noise, bias and random-walk figure of `realistic`
  # (the same encoder resolution), for comparisons.
  - name: noisy3x
    gyro:
      noise_density: 4.2e-4    # [rad/s/sqrt(Hz)]
      bias: 5.1e-3             # [rad/s]
      bias_random_walk: 1.2e-5 # [rad/s^2/sqrt(Hz)]
    accelerometer:
      noise_density: 1.86e-3   # [m/s^2/sqrt(Hz)]
      bias: 0.15               # [m/s^2]
      bias_random_walk: 3.9e-5 # [m/s^3/sqrt(Hz)]
    encoder:
      counts_per_rev: 131072   # [-]
      noise_rad: 6.0e-5        # [rad]
    joint_rate:
      noise_rad_s: 0.06        # [rad/s]
    force_torque:
      force_noise_n: 0.75      # [N]
      torque_noise_nm: 0.03    # [N m]
      force_bias_n: 3.0        # [N]
      torque_bias_nm: 0.09     # [N m]
