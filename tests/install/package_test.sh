#!/bin/bash
# The .deb as a robot would get it: staged with the install rules at prefix /usr, packed by the
# build's CPack config, unpacked into a scratch root, and run from there.
#   package_test.sh BUILD_DIR WORK_DIR
# cpack's own install step first builds `all` (its preinstall target), which inside ctest would
# rebuild binaries other tests are running; so the tree is staged with `cmake --install` (what
# cpack runs after that build) and handed to cpack as an installed directory.
set -uo pipefail
build="$1" work="$2"
rm -rf "$work" && mkdir -p "$work"
fail=0
check() {  # check DESCRIPTION COMMAND...
  local what="$1"; shift
  if "$@" >"$work/out.txt" 2>&1; then
    echo "ok: $what"
  else
    echo "FAIL: $what (status $?):"; head -30 "$work/out.txt"; fail=1
  fi
}

DESTDIR="$work/stage" cmake --install "$build" --prefix /usr >"$work/install.log" 2>&1 ||
  { echo "FAIL: cmake --install"; tail -20 "$work/install.log"; exit 1; }
cpack --config "$build/CPackConfig.cmake" -B "$work/out" -D CPACK_INSTALL_CMAKE_PROJECTS= \
  -D "CPACK_INSTALLED_DIRECTORIES=$work/stage;/" >"$work/cpack.log" 2>&1 ||
  { echo "FAIL: cpack"; tail -20 "$work/cpack.log"; exit 1; }
debs=("$work"/out/stride_*_"$(dpkg --print-architecture)".deb)
[[ ${#debs[@]} -eq 1 && -f ${debs[0]} ]] || { echo "FAIL: no single stride_*.deb in $work/out"; exit 1; }
deb="${debs[0]}"
echo "package: $(basename "$deb")"
root="$work/root"
dpkg-deb -x "$deb" "$root" || { echo "FAIL: dpkg-deb -x"; exit 1; }

for f in usr/bin/stride usr/bin/stride-sim usr/bin/stride-config-check usr/bin/stride-echo \
         usr/bin/stride-record usr/bin/stride-cmd usr/bin/stride-plot; do
  check "$f executable" test -x "$root/$f"
done
for f in etc/stride/robot.yaml usr/lib/systemd/system/stride.service usr/lib/sysusers.d/stride.conf \
         usr/share/stride/robots/stride_biped/robot.urdf usr/share/stride/robots/stride_biped/sim.yaml \
         usr/share/stride/scripts/stand.yaml; do
  check "$f in the package" test -s "$root/$f"
done
unit="$root/usr/lib/systemd/system/stride.service"
for line in 'Type=notify' 'User=stride' 'Restart=on-failure' 'LimitMEMLOCK=infinity' \
            'ExecStart=/usr/bin/stride --config /etc/stride/robot.yaml --controller walking'; do
  check "unit has $line" grep -qF -- "$line" "$unit"
done
check "unit has WatchdogSec" grep -qE '^WatchdogSec=[1-9]' "$unit"
check "unit has LimitRTPRIO" grep -qE '^LimitRTPRIO=[1-9]' "$unit"
check "unit never arms" bash -c "! grep -q -- '--arm' '$unit'"
check "sysusers creates stride" grep -qE '^u stride ' "$root/usr/lib/sysusers.d/stride.conf"
check "robot.yaml is a conffile" bash -c \
  "dpkg-deb --ctrl-tarfile '$deb' | tar -xO ./conffiles | grep -qx /etc/stride/robot.yaml"
check "Depends names the libraries" bash -c "dpkg-deb -f '$deb' Depends | grep -q libyaml-cpp"
check "postinst is executable" bash -c "dpkg-deb --ctrl-tarfile '$deb' | tar -tv ./postinst | grep -q '^-rwx'"

# The installed executable and config, run from the scratch root (no LD_LIBRARY_PATH: the package
# carries no libraries of its own).
stride="$root/usr/bin/stride"
check "stride --help" "$stride" --help
check "stride --check of the installed /etc/stride/robot.yaml (the unit's command)" \
  "$stride" --config "$root/etc/stride/robot.yaml" --controller walking --check
grep -q "urdf $root/usr/share/stride/robots/stride_biped/robot.urdf" "$work/out.txt" ||
  { echo "FAIL: the installed config does not use the installed URDF:"; cat "$work/out.txt"; fail=1; }
check "stride --check with an installed script" \
  "$stride" --config "$root/etc/stride/robot.yaml" --script "$root/usr/share/stride/scripts/stand.yaml" --check
check "stride-config-check of the installed config" \
  "$root/usr/bin/stride-config-check" "$root/etc/stride/robot.yaml"
# A broken installed config must be refused (exit 2), or the checks above prove nothing.
sed 's/^loop_rate_hz: .*/loop_rate_hz: -1/' "$root/etc/stride/robot.yaml" >"$root/etc/stride/bad.yaml"
"$stride" --config "$root/etc/stride/bad.yaml" --check >"$work/out.txt" 2>&1
rc=$?
if [[ $rc -eq 2 ]]; then echo "ok: a broken config exits 2"; else echo "FAIL: a broken config exits $rc"; fail=1; fi
exit $fail
