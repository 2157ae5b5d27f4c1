# The paper's leftward single-support push scaled to TALOS: 80 % of its own
# capture bound on one foot, m (w/2) sqrt(g/z) with w the sole width 0.13 m:
# 19.2 N s, so 15.3 N s. (The paper's 100 N for 100 ms is 98 % of the
# biped's.)
name: talos-lateral-push-single-support
robot: config/robots/talos.yaml
duration_s: 6.0
clock: lockstep
stance: left
control_period_s: 0.001
pushes:
  - {start_s: 1.0, duration_s: 0.1, force_n: [0, 153, 0], body: com}
controller: {params: config/controller.yaml, strategy: linear_priority}
