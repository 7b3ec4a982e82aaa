# A tests/hil/hil_run.sh --drill for the main job: records the firmware's telemetry over Fast DDS
# for the whole run (stride-record into $out/recording) and waits until the recorder has seen the
# firmware fall silent, so that the recording is complete before hil_run.sh copies the artifacts.
# shellcheck source=/dev/null
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/../comms/hil/record_drill.sh"
wait "$record_pid"
echo "recorder: status $?"
