# The paper's forward push scaled to TALOS (90.3 kg, CoM 0.92 m): 64 % of its
# own capture bound, as the biped's 120 N for 100 ms is of the biped's.
# TALOS's bound forward, m d sqrt(g/z) with d the half sole length 0.10 m, is
# 29.5 N s (mbc envelope --robot config/robots/talos.yaml); 64 % is 18.9 N s.
name: talos-forward-push
robot: config/robots/talos.yaml
duration_s: 6.0
clock: lockstep
stance: double
control_period_s: 0.001
pushes:
  - {start_s: 1.0, duration_s: 0.1, force_n: [189, 0, 0], body: com}
controller: {params: config/controller.yaml, strategy: linear_priority}
