# The paper's forward push scaled to the Unitree G1 (33.3 kg, CoM 0.69 m):
# 64 % of its own capture bound, as the biped's 120 N for 100 ms is of the
# biped's. G1's bound forward, m d sqrt(g/z) with d the half sole length
# 0.085 m, is 10.7 N s; 64 % is 6.8 N s. The scenario names the default
# parameters, so mbc run gives the controller G1's own (its robot file's
# params, config/controller-g1.yaml).
name: g1-forward-push
robot: config/robots/g1.yaml
duration_s: 6.0
clock: lockstep
stance: double
control_period_s: 0.001
pushes:
  - {start_s: 1.0, duration_s: 0.1, force_n: [68, 0, 0], body: com}
controller: {params: config/controller.yaml, strategy: linear_priority}
