#!/bin/bash
# The `stride` command line without CAN: bad inputs exit 2 with the key in the message before any
# bus is opened; --check accepts the shipped configs and scripts; a missing interface exits 1.
#   cli_test.sh STRIDE ROBOT_DIR SCRIPTS_DIR WORK_DIR
set -uo pipefail
stride="$1" robot_dir="$2" scripts="$3" work="$4"
mkdir -p "$work"
fail=0
expect() {  # expect STATUS REGEX -- ARGS...
  local want="$1" regex="$2"; shift 3
  local out rc
  out="$("$stride" "$@" 2>&1)"; rc=$?
  if [[ $rc -ne $want ]] || ! grep -qE -- "$regex" <<<"$out"; then
    echo "FAIL: stride $* -> status $rc (want $want), output:"; echo "$out" | head -20
    echo "  (wanted /$regex/)"
    fail=1
  else
    echo "ok: stride $* -> $rc: $(grep -E -m1 -- "$regex" <<<"$out")"
  fi
}
# A copy of robot.yaml with the URDF path made absolute, then broken in one place.
base="$work/robot.yaml"
sed "s|^urdf: robot.urdf|urdf: $robot_dir/robot.urdf|" "$robot_dir/robot.yaml" >"$base"
sed 's/^  arm_probe_timeout_s: 0.2$/  arm_probe_timeout_s: -0.2/' "$base" >"$work/bad_probe.yaml"
sed 's/^    l_knee: 5.0$/    l_knee: 9.0/' "$base" >"$work/bad_kd.yaml"
sed 's/^  tilt_max_rad: 0.8$/  tilt_max_rad: 0.8\n  tilt_mx_rad: 0.8/' "$base" >"$work/bad_key.yaml"
sed 's/^loop_rate_hz: 500$/loop_rate_hz: 2000/' "$base" >"$work/bad_load.yaml"
sed 's/l_knee: 2.18,/l_knee: 2.6,/' "$base" >"$work/bad_lowered.yaml"
sed 's/l_knee: 2.18,/l_kne: 2.15,/' "$base" >"$work/bad_lowered_joint.yaml"
sed 's/^  support_fade_s: 6.0$/  support_fade_s: -1/' "$base" >"$work/bad_fade.yaml"
{ cat "$base"; echo "gantry: {bus: left_hip, id: 0x001}"; } >"$work/bad_gantry_id.yaml"
{ cat "$base"; echo "gantry: {bus: ceiling, id: 0x060}"; } >"$work/bad_gantry_bus.yaml"
printf 'commands:\n  - {t_s: 1, cmd: arm}\n  - {t_s: 2, cmd: walk_velocity, args: {vx_mps: fast}}\n' >"$work/bad_script.yaml"

expect 2 "bad_probe\.yaml:[0-9]+: supervisor\.arm_probe_timeout_s: must be in \(0, 60\]" -- --config "$work/bad_probe.yaml"
expect 2 "supervisor\.damping_kd\.l_knee: must be in \(0, 5\]" -- --config "$work/bad_kd.yaml"
expect 2 "supervisor\.tilt_mx_rad" -- --config "$work/bad_key.yaml"
expect 2 "supervisor\.lowered_posture\.l_knee: must be in \[0, 2\.2\]" -- --config "$work/bad_lowered.yaml"
expect 2 "supervisor\.lowered_posture\.l_kne: unknown joint" -- --config "$work/bad_lowered_joint.yaml"
expect 2 "supervisor\.support_fade_s: must be in" -- --config "$work/bad_fade.yaml"
expect 2 "buses\[0\].*budget" -- --config "$work/bad_load.yaml"
expect 2 "bad_script\.yaml:3: commands\[1\]\.args\.vx_mps: expected a number" -- \
  --config "$base" --script "$work/bad_script.yaml"
expect 2 "gantry\.id: id 0x001 on bus 'left_hip' is already used" -- --config "$work/bad_gantry_id.yaml"
expect 2 "gantry\.bus.*unknown bus 'ceiling'" -- --config "$work/bad_gantry_bus.yaml"
expect 2 "no such file|cannot|No such" -- --config "$work/missing.yaml"
expect 2 "unknown controller 'dance'" -- --config "$base" --controller dance
expect 2 "unknown argument '--fast'" -- --config "$base" --fast
expect 2 "--buses names 1 interfaces, the config has 4 buses" -- --config "$base" --buses vcan0
for cfg in "$robot_dir"/robot*.yaml; do
  expect 0 "controller posture_hold" -- --config "$cfg" --check
done
for s in "$scripts"/*.yaml; do
  expect 0 "script .*$(basename "$s")" -- --config "$base" --script "$s" --check
done
expect 0 "controller walking, takes walking commands, reports falls" -- \
  --config "$base" --controller walking --check
# No such interface here (a kernel without CAN, or no can0..3): a run-time failure, exit 1.
expect 1 "stride: bus left_hip: SocketCanBus: nocan0" -- --config "$base" \
  --buses nocan0,nocan1,nocan2,nocan3
# An override is held to the config's own rules: one interface per bus, a name Linux can have.
expect 2 "stride: --buses: 'nocan0' is named twice" -- --config "$base" \
  --buses nocan0,nocan0,nocan2,nocan3
expect 2 "stride: --buses: 'can_with_a_long_name' is not an interface name" -- --config "$base" \
  --buses can_with_a_long_name,nocan1,nocan2,nocan3
exit $fail
