# Each foot on its own plate, pitched +10 and -10 deg, each translating along
# its own surface x axis (0.5 m amplitude, 5 s period). Phase 90 deg starts
# each plate at rest (at +0.5 m along its axis), so the robot's initial state,
# at rest, matches the plates.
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
