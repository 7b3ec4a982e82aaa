# Walk to a goal on soft, slippery ground with a robot that does not match its URDF, and a drive
# that falls silent late in the run.
duration_s: 6.0
seed: 5
start: standing
walk:
  goal: {x: 1.0, y: 0.0, yaw: 0.0}
localization: {rate_hz: 10, noise_m: 0.02, noise_rad: 0.01, latency_s: 0.1}
terrain: {friction: 0.6, softness: 0.3}
mismatch:
  mass_scale: {torso: 1.10, l_thigh: 0.95}
  com_offset_m: {torso: [0.01, 0.0, 0.0]}
  joint_zero_offset_rad: {l_knee: 0.01, r_ankle_pitch: -0.01}
faults:
  - {t_s: 5.0, kind: silent, joint: r_ankle_roll}
drives:
  default: {latency_steps: 1}
ground_truth: {decimation: 5}
