# Each foot on its own plate, pitched +10 and -10 deg, each translating 1 m
# back and forth along its own surface x axis (0.5 m amplitude about the
# nominal stance, 5 s period). Phase 90 deg starts each plate at rest, 0.5 m
# forward along its axis (the left foot 8.7 cm below, the right 8.7 cm above
# the nominal sole height), so the robot's initial state, at rest, matches the
# plates; the feet's heights swap sides every half period.
name: moving-plates
duration_s: 10.0
clock: lockstep
stance: double
control_period_s: 0.001
plates:
  left:  {roll_deg: 0, pitch_deg: 10, friction: 0.8,
          motion: {axis: [1, 0, 0], amplitude_m: 0.5, period_s: 5.0, phase_deg: 90}}
  right: {roll_deg: 0, pitch_deg: -10, friction: 0.6,
          motion: {axis: [1, 0, 0], amplitude_m: 0.5, period_s: 5.0, phase_deg: 90}}
controller: {params: config/controller.yaml, strategy: linear_priority}
