#!/bin/bash
# stride-canlog against can-utils' candump on the same bus, at a rate candump keeps up with: every
# frame in both logs, in the same order, the same text, kernel stamps within 1 ms. Run where vcan0
# exists (inside toolchain/vcan-run).
#   canlog_matches_candump.sh BIN_DIR
set -uo pipefail
bin="$1"
d="$(mktemp -d /dev/shm/canlog.XXXXXX)"
trap 'rm -rf "$d"' EXIT
candump -L -d vcan0 >"$d/candump.log" 2>"$d/candump.err" &
c=$!
"$bin/stride-canlog" vcan0 >"$d/canlog.log" 2>"$d/canlog.err" &
s=$!
sleep 0.5  # both listening before the first frame
# Every kind of frame: classic and FD, 11- and 29-bit ids, remote, empty, FD with BRS and ESI,
# then a random mix.
for f in 123#R 1FFFFFFF#R7 000# 7FF#0011223344556677 12345678#DEADBEEF 123##0 \
         123##1112233445566778899AABBCCDDEEFF 00000ABC##3A5 7FF##2FF; do
  cansend vcan0 "$f" || { echo "cansend $f failed"; exit 1; }
done
cangen vcan0 -m -g 1 -n 1000 || { echo "cangen failed"; exit 1; }
sleep 0.3
kill -INT "$c"
kill -TERM "$s"
wait "$c" "$s"
cat "$d/canlog.err"
/usr/bin/python3 - "$d/candump.log" "$d/canlog.log" <<'PY'
import sys
def frames(path):
    out = []
    for line in open(path):
        p = line.split()
        if len(p) == 3 and p[0].startswith("("):
            out.append((float(p[0][1:-1]), p[1], p[2]))
    return out
a, b = frames(sys.argv[1]), frames(sys.argv[2])
print("candump %d frames, stride-canlog %d frames" % (len(a), len(b)))
bad = 0
if len(a) != 1009 or len(b) != len(a):
    print("FAIL: expected 1009 frames in both logs")
    bad += 1
for k, (x, y) in enumerate(zip(a, b)):
    if x[1:] != y[1:] or abs(x[0] - y[0]) > 1e-3:
        print("FAIL: frame %d differs: candump %s, stride-canlog %s" % (k, x, y))
        bad += 1
        if bad > 5:
            break
worst = max((abs(x[0] - y[0]) for x, y in zip(a, b)), default=0.0)
print("largest stamp difference %.0f us" % (worst * 1e6))
sys.exit(1 if bad else 0)
PY
