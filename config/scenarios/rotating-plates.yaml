# A ship deck under each foot: each plate pitches +-5 deg about its own centre
# at 0.5 Hz and heaves 3 cm along its normal with a 3 s period, the two terms
# summed. The robot starts moving with its plates (initial: with_supports):
# at t = 0 each plate is turning at its fastest and rising, and the soles,
# the CoM and the legs' joints move consistently with them.
name: rotating-plates
duration_s: 8.0
clock: lockstep
stance: double
control_period_s: 0.001
initial: with_supports
plates:
  left:
    friction: 0.8
    motion:
      - {pitch_amplitude_deg: 5, period_s: 2.0, phase_deg: 0}
      - {axis: [0, 0, 1], amplitude_m: 0.03, period_s: 3.0, phase_deg: 0}
  right:
    friction: 0.8
    motion:
      - {pitch_amplitude_deg: 5, period_s: 2.0, phase_deg: 0}
      - {axis: [0, 0, 1], amplitude_m: 0.03, period_s: 3.0, phase_deg: 0}
controller: {params: config/controller.yaml, strategy: linear_priority}
