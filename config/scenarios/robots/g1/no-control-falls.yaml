# As g1/forward-push.yaml, but the controller sends zero torque: G1 must fall
# (a link other than the soles touches the ground) and the run must say so.
name: g1-no-control-falls
robot: config/robots/g1.yaml
duration_s: 6.0
clock: lockstep
stance: double
control_period_s: 0.001
pushes:
  - {start_s: 1.0, duration_s: 0.1, force_n: [68, 0, 0], body: com}
controller: {params: config/controller.yaml, strategy: linear_priority, mode: zero_torque}
