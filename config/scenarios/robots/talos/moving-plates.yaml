# The paper's moving plates, unchanged, under TALOS: each foot on its own
# plate, pitched +10 and -10 deg, each translating 0.5 m about the nominal
# stance along its own surface x axis every 5 s, from rest (config/scenarios/
# moving-plates.yaml).
name: talos-moving-plates
robot: config/robots/talos.yaml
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
