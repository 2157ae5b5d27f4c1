# Balance controller parameters (mbc-controller, mbc inspect tick).
# Every value is checked at start-up; unknown keys are errors.
# Equation numbers are those of Lee & Goswami, momentum-based balance control.

control_period_s: 0.001         # controller tick period [s]
default_friction: 0.8           # friction coefficient under a foot when none is given [-]

momentum:                       # desired momentum rates, Eq. (3)-(4), world axes
  gamma11: [40, 30, 20]         # CoM velocity gain Gamma11 [1/s] (paper: 40, 40, 20)
  gamma12: [40, 30, 3]          # CoM position gain Gamma12 [1/s^2] (paper: 8, 8, 3; its slow pole, 5 s, left a push's CoM error above 1 cm for 5 s)
  gamma21: [20, 20, 20]         # angular momentum gain Gamma21 [1/s]
  com_height_m: null            # desired CoM height above the mid-point of the loaded soles [m]; null = as at start
  support_velocity_cutoff_hz: 5 # first-order low-pass on the mean sole velocity (the desired CoM velocity) [Hz]
  reference: sole_midpoint      # desired CoM: sole_midpoint = over the loaded soles' mid-point (paper); lipm = leaning into the measured support acceleration, fed forward (controller.md) [-]
  support_acceleration_cutoff_hz: 1 # two first-order low-passes on the differentiated foot velocities (lipm, follow_support) [Hz]

forces:                         # foot forces, Eq. (9)-(11)
  w: 0.5                        # weight of the angular term in Eq. (9) (paper: 0.1; with 0.1 the feet on opposite +-10 deg inclines slid apart) [-]
  w_yaw: 5.0                    # weight of its vertical (yaw) row; the CoPs can only make yaw by torsion; null = w [-]
  epsilon: 0.01                 # weight of the force magnitudes in Eq. (9) [-]
  regularize: force             # what epsilon penalises: force = each foot's force f_i; rho = the pyramid magnitudes (paper) [-]
  nnls_max_iterations: 60       # Lawson-Hanson iteration cap [-]

cop:                            # foot CoP and normal moment, Eq. (12)-(13)
  epsilon: 0.01                 # weight of eta - eta_d in Eq. (13) [-]
  solver: ceres                 # ceres | active_set
  margin_m: 0.0                 # keep the CoP this far inside the sole edges [m]
  torsion_radius_m: 0.05        # |tau_n| <= mu f_z r; the paper's |tau_n| < mu f_z lacks the length r [m]

strategy: 0.0                   # Fig. 4: 0 = linear momentum priority (paper), 1 = angular priority [-]

joint_accelerations:            # Eq. (14)-(15)
  w: 0.97                       # weight of the momentum objective against the posture objective [-]
  foot_kp: 400                  # kp of Eq. (15) [1/s^2]
  foot_kd: 0                     # kd of Eq. (15) [1/s]; 0: a loaded foot is damped by its support, and damping its rocking through the constraint drove a 67 Hz limit cycle
  foot_reference: fixed         # a loaded foot's desired motion: fixed = its reference orientation, at rest (paper); follow_support = its own filtered motion (controller.md) [-]
  posture_kp: 100               # desired joint accelerations theta_dd_d = kp (theta_d - theta) - kd theta_dot [1/s^2]
  posture_kd: 20                # [1/s]

torques:                        # Eq. (16)-(17), per unit of joint-space inertia: Gamma = gamma diag(M(q))
  gamma_p: 100                  # on integrated theta_a - theta [1/s^2]
  gamma_d: 20                   # on integrated theta_dot_a - theta_dot [1/s]
  tracking_limit_rad: 0.1       # the integrated theta_a stays within this of theta (anti-windup) [rad]

contact:
  debounce_s: 0.0               # a contact flag must disagree this long before the support changes (0 = at once) [s]

safety:
  stale_period_s: 0.02          # state older than this enters the damping safe mode [s]
  damping_nms_per_rad: 5.0      # joint damping in safe mode [N m s/rad]
  hold_stiffness_nm_per_rad: 500  # --state estimated, until the estimate starts: joint PD to the first measured posture [N m/rad]
  hold_damping_nms_per_rad: 10  # and its damping, hips and knees [N m s/rad]
  hold_ankle_damping_nms_per_rad: 1  # ankles: more chatters, the loaded foot rocking on its support [N m s/rad]
