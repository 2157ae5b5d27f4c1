# The paper's parameter values (Lee & Goswami, Sec. IV: Gamma11, Gamma12,
# Gamma21, w = 0.1, epsilon = 0.01 in (9) and (13)), everything else as in
# config/controller.yaml. The baseline of the comparisons in docs/results.md.
extends: controller.yaml

momentum:
  gamma11: [40, 40, 20]         # CoM velocity gain Gamma11 [1/s]
  gamma12: [8, 8, 3]            # CoM position gain Gamma12 [1/s^2]
  gamma21: [20, 20, 20]         # angular momentum gain Gamma21 [1/s]

forces:
  w: 0.1                        # weight of the angular term in Eq. (9) [-]
  w_yaw: null                   # weight of its vertical (yaw) row; null = w [-]
  epsilon: 0.01                 # weight of the force magnitudes in Eq. (9) [-]
  regularize: rho               # what epsilon penalises: the pyramid magnitudes rho (paper) [-]

cop:
  epsilon: 0.01                 # weight of eta - eta_d in Eq. (13) [-]
