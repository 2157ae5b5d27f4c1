# Standing on the left foot (right foot held a few cm above its plate); a
# 100 N leftward (+y) push for 100 ms at the robot's centre of mass (body: com),
# as in the paper.
name: lateral-push-single-support
duration_s: 6.0
clock: lockstep
stance: left
control_period_s: 0.001
pushes:
  - {start_s: 1.0, duration_s: 0.1, force_n: [0, 100, 0], body: com}
controller: {params: config/controller.yaml, strategy: linear_priority}
