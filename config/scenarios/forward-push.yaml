# Double support on flat, still ground; a 120 N forward push for 100 ms at the
# robot's centre of mass, as in the paper (body: com = the whole robot's CoM at
# the push's start, carried by the trunk that holds it; body: torso would push
# at the trunk's own CoM, about 0.24 m higher).
name: forward-push
duration_s: 6.0
clock: lockstep
stance: double
control_period_s: 0.001
pushes:
  - {start_s: 1.0, duration_s: 0.1, force_n: [120, 0, 0], body: com}
controller: {params: config/controller.yaml, strategy: linear_priority}
