# Parameters of the floating-base state estimator (docs/estimation.md): the
# contact-aided invariant EKF of Hartley et al. (IJRR 2020) with IMU biases.
# Every key is optional (the value shown is the built-in default); unknown
# keys are errors. Noise figures are continuous-time densities; the defaults
# match the `realistic` preset of config/sensors.yaml.

imu:
  link: torso                 # URDF link the IMU is fixed to; must be welded to the base [-]
  xyz_m: [0.0, 0.0, 0.20]     # IMU origin in that link's frame [m]
  rpy_rad: [0.0, 0.0, 0.0]    # IMU axes in that link's frame, URDF roll pitch yaw [rad]

noise:
  gyro_noise_density: 1.4e-4              # white noise [rad/s/sqrt(Hz)]
  accelerometer_noise_density: 6.2e-4     # white noise [m/s^2/sqrt(Hz)]
  gyro_bias_random_walk: 4.0e-6           # [rad/s^2/sqrt(Hz)]
  accelerometer_bias_random_walk: 1.3e-5  # [m/s^3/sqrt(Hz)]
  foot_velocity_noise_density: 2.0e-3     # slip of a foot in contact [m/s/sqrt(Hz)]
  encoder_noise_rad: 3.0e-5               # joint angle, std, quantisation included [rad]
  kinematics_noise_m: 1.0e-4              # model error of the ankle position, std per axis [m]
  sole_tilt_noise_rad: 1.0e-2             # a loaded sole's tilt on a support whose normal is known, std; 0: not measured [rad]

initial:                      # the start: its uncertainty (Reset and the quiet start), and when it comes
  roll_pitch_std_rad: 0.02    # [rad]
  yaw_std_rad: 1.0e-3         # [rad]
  velocity_std_m_s: 0.05      # [m/s]
  position_std_m: 1.0e-3      # [m]
  gyro_bias_std_rad_s: 2.0e-3           # [rad/s]
  accelerometer_bias_std_m_s2: 0.05     # [m/s^2]
  yaw_rad: 0.0                # yaw of the IMU frame at the quiet start [rad]
  quiet_s: 0.03               # without Reset, the filter starts after a foot has been in contact and
                              # the IMU quiet (the two keys below) this long, tilt from the mean specific force [s]
  max_specific_force_error_m_s2: 0.5  # quiet: the specific force's norm within this of g [m/s^2]
  max_gyro_rad_s: 0.2         # quiet: the angular rate's norm below this [rad/s]
  quiet_roll_pitch_std_rad: 0.05    # the quiet start's roll and pitch std (a swaying robot's mean specific force) [rad]
  support_roll_pitch_std_rad: 0.005 # on moving supports: the start's roll and pitch std, from a sole flat on its support [rad]
  settled_roll_pitch_std_rad: 0.0087  # usable once the roll and pitch std are below this (0.5 deg; 0: at once) [rad]

contact:                      # Schmitt trigger on each ankle's normal force
  on_threshold_n: 20.0        # contact starts at a normal force >= this [N]
  off_threshold_n: 10.0       # and ends at <= this; must be below on_threshold_n [N]
  min_dwell_s: 0.0            # a change needs its condition held this long [s]

limits:
  max_dt_s: 0.02              # longest accepted sample interval [s]
  max_gyro_rad_s: 35.0        # a larger angular rate is rejected [rad/s]
  max_specific_force_m_s2: 160.0  # a larger specific force is rejected [m/s^2]
  nis_gate: 30.66             # chi-square(3) at 1 - 1e-6: a larger innovation is not applied,
                              # the foot taken to have slipped (one false alarm in 10^6 updates) [-]
  sole_tilt_gate: 27.63       # chi-square(2) at 1 - 1e-6: a sole tilted more on its support is not read [-]
  max_no_contact_s: 0.5       # unhealthy after this long with no foot in contact [s]

checks:                       # sensor faults and the filter's own health (docs/estimation.md, Failure modes)
  frozen_samples: 10          # a gyro, accelerometer or F/T reading bit-identical this many samples
                              # in a row is frozen (all zeros excepted; encoders not checked); 0: off [-]
  gyro_full_scale_rad_s: 34.9           # saturated at or over this on any axis (2000 deg/s) [rad/s]
  accelerometer_full_scale_m_s2: 156.9  # (16 g) [m/s^2]
  force_full_scale_n: 2800.0            # each ankle force axis [N]
  torque_full_scale_nm: 120.0           # each ankle torque axis [N m]
  encoder_full_scale_rad: 3.14159       # a joint angle at or beyond this: the end of the encoder's range [rad]
  joint_rate_full_scale_rad_s: 50.0     # [rad/s]
  max_rejected_s: 0.02        # rejected samples in a row for longer: the estimate unusable until a restart [s]
  max_roll_pitch_std_rad: 0.1 # covariance check: unusable while the roll or pitch std is above this [rad]
  max_velocity_std_m_s: 0.5   # and while a base velocity std is above this [m/s]
  max_consecutive_gated: 10   # innovation check: unusable while a foot's update is gated this many times in a row [-]
