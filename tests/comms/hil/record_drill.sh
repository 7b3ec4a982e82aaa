# A tests/hil/hil_run.sh --drill that records the firmware's telemetry for the whole run:
# stride-record into $out/recording, until 5 s after the firmware falls silent. Sourced by
# hil_run.sh (which defines $bin, $out, $config and at_fw); also what dds_drill.sh starts with.
# For the README's picture, after the run:
#   stride-plot $out/recording --ground-truth $out/ground_truth.csv --out walk.png
"$bin/stride-record" --config "$config" --out "$out/recording" --idle-exit 5 \
  >"$out/record.log" 2>&1 &
record_pid=$!
