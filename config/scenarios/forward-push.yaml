# Double support on flat, still ground; a 120 N forward push for 100 ms at the
# trunk's centre of mass (point_m omitted = the body's lumped CoM: torso, head
# and arms, 0.2347 m above the torso origin).
name: forward-push
duration_s: 6.0
clock: lockstep
stance: double
control_period_s: 0.001
pushes:
  - {start_s: 1.0, duration_s: 0.1, force_n: [120, 0, 0], body: torso}
controller: {params: config/controller.yaml, strategy: linear_priority}
