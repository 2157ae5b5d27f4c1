# A ship's deck under both feet: each plate rolls +-5 deg about its own
# centre at 0.5 Hz and sways 0.3 m side to side (5 s period), the two terms
# summed; the turning starts at its fastest, the translation at rest at a
# turning point. The robot starts moving with its plates (initial:
# with_supports). One of the rotating-support targets of docs/results.md,
# "Moving ground"; ridden with the shipped parameters.
name: deck-roll-sway
duration_s: 12.0
clock: lockstep
stance: double
control_period_s: 0.001
initial: with_supports
plates:
  left:
    friction: 0.8
    motion:
      - {roll_amplitude_deg: 5, period_s: 2.0, phase_deg: 0}
      - {axis: [0, 1, 0], amplitude_m: 0.3, period_s: 5.0, phase_deg: 90}
  right:
    friction: 0.8
    motion:
      - {roll_amplitude_deg: 5, period_s: 2.0, phase_deg: 0}
      - {axis: [0, 1, 0], amplitude_m: 0.3, period_s: 5.0, phase_deg: 90}
controller: {params: config/controller.yaml, strategy: linear_priority}
