#!/usr/bin/env bash
# The install, end to end: cmake --install into a temporary prefix and the .deb unpacked with
# dpkg-deb -x must both hold every file; each installed program answers --version and --help;
# systemd-analyze verify accepts the installed unit; the installed ahrsd, on an installed
# emulator, answers ahrsctl info. A file missing from the install fails here.
#   install_test.sh BUILD_DIR CROSS_FIRMWARE(ON|OFF)
set -euo pipefail
build=$1
cross=${2:-OFF}
tmp=$(mktemp -d /tmp/ahrs_install_test.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "install_test: $*" >&2; exit 1; }

programs=(ahrsd ahrsctl magcal ahrs-emu)
# Every file, relative to the prefix (/usr for the .deb; etc/ is beside it there).
expected=(
  bin/ahrsd bin/ahrsctl bin/magcal bin/ahrs-emu
  share/doc/ahrsbench/PROTOCOL.md share/doc/ahrsbench/CONTROL.md share/doc/ahrsbench/README.md
  share/man/man8/ahrsd.8.gz share/man/man1/ahrsctl.1.gz share/man/man1/magcal.1.gz
  share/man/man1/ahrs-emu.1.gz
  lib/systemd/system/ahrsd.service lib/sysusers.d/ahrsbench.conf
  lib/udev/rules.d/70-ahrsbench.rules
)
[ "$cross" = ON ] && expected+=(share/ahrsbench/firmware/mps2/firmware.elf)

check_tree() {  # PREFIX ETC
  for f in "${expected[@]}"; do [ -f "$1/$f" ] || fail "missing $1/$f"; done
  [ -f "$2/ahrsd.conf" ] || fail "missing $2/ahrsd.conf"
  for p in "${programs[@]}"; do [ -x "$1/bin/$p" ] || fail "$1/bin/$p is not executable"; done
  # Each man page has the written section as well as the --help part.
  # (Captured first: grep -q leaving early would give zcat SIGPIPE, and pipefail a failure.)
  for m in "$1"/share/man/man*/*.gz; do
    page=$(zcat "$m")
    grep -q '^\.SH "EXIT STATUS"\|^\.SH FILES' <<<"$page" || fail "$m: no written section"
    grep -q '^\.SH OPTIONS\|^\.SH DESCRIPTION' <<<"$page" || fail "$m: no --help part"
  done
}

# 1. cmake --install into a temporary prefix.
prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" >/dev/null
check_tree "$prefix" "$prefix/etc"
for p in "${programs[@]}"; do
  out=$("$prefix/bin/$p" --version) || fail "$p --version failed"
  [[ $out == "$p "[0-9]* ]] || fail "$p --version printed '$out'"
  help=$("$prefix/bin/$p" --help) || fail "$p --help failed"
  grep -q -i "usage" <<<"$help" || fail "$p --help printed no usage"
done
grep -q "^ExecStart=$prefix/bin/ahrsd --config $prefix/etc/ahrsd.conf " \
  "$prefix/lib/systemd/system/ahrsd.service" || fail "the unit does not run the installed ahrsd"

# 2. systemd-analyze verify on the installed unit. It needs no running systemd; --man=no: man
# pages are checked above (the man program may not be installed).
if ! verify=$(systemd-analyze verify --man=no "$prefix/lib/systemd/system/ahrsd.service" 2>&1); then
  fail "systemd-analyze verify: $verify"
fi
[ -z "$verify" ] || fail "systemd-analyze verify warned: $verify"

# 3. The installed ahrsd on the installed emulator, and ahrsctl info through it.
"$prefix/bin/ahrs-emu" --link "$tmp/emu0" --serial INSTALL01 >"$tmp/emu.out" 2>"$tmp/emu.err" &
pids+=($!)
for _ in $(seq 300); do [ -e "$tmp/emu0" ] && break; sleep 0.1; done
[ -e "$tmp/emu0" ] || fail "ahrs-emu made no link: $(cat "$tmp/emu.err")"
"$prefix/bin/ahrsd" --config "$prefix/etc/ahrsd.conf" --port "$tmp/emu0" --socket "$tmp/ahrsd.sock" \
  --data-dir "$tmp/data" >"$tmp/ahrsd.out" 2>&1 &
pids+=($!)
info=""
for _ in $(seq 600); do  # up to 60 s on a loaded machine
  if info=$("$prefix/bin/ahrsctl" --socket "$tmp/ahrsd.sock" info 2>&1); then break; fi
  info=""
  sleep 0.1
done
[ -n "$info" ] || fail "ahrsctl info never answered; ahrsd said: $(tail -5 "$tmp/ahrsd.out")"
grep -q "INSTALL01" <<<"$info" || fail "ahrsctl info does not show the board: $info"
# The emulator boots uncalibrated: an export is refused with the reason, exit 1.
set +e
out=$("$prefix/bin/ahrsctl" --socket "$tmp/ahrsd.sock" calibration --format px4 2>&1)
code=$?
set -e
[ "$code" = 1 ] && grep -q "has no calibration to export" <<<"$out" ||
  fail "calibration --format px4 on an uncalibrated board: exit $code, '$out'"

# 4. The .deb: built by cpack, unpacked with dpkg-deb -x, the same files under /usr and /etc.
cpack --config "$build/CPackConfig.cmake" -B "$tmp/pkg" >"$tmp/cpack.log" 2>&1 ||
  fail "cpack failed: $(tail -20 "$tmp/cpack.log")"
deb=$(ls "$tmp"/pkg/*.deb)
dpkg-deb -x "$deb" "$tmp/root"
check_tree "$tmp/root/usr" "$tmp/root/etc"
grep -q "^ExecStart=/usr/bin/ahrsd --config /etc/ahrsd.conf " \
  "$tmp/root/usr/lib/systemd/system/ahrsd.service" || fail "the .deb's unit does not run /usr/bin/ahrsd"
depends=$(dpkg-deb -f "$deb" Depends)
for d in libserialport systemd udev libc6; do
  grep -q "$d" <<<"$depends" || fail "the .deb does not depend on $d: $depends"
done
dpkg-deb -I "$deb" conffiles | grep -qx /etc/ahrsd.conf || fail "/etc/ahrsd.conf is not a conffile"
"$tmp/root/usr/bin/magcal" --version >/dev/null || fail "the .deb's magcal does not run"
echo "install_test: ok ($(basename "$deb"), ${#expected[@]} files + ahrsd.conf)"
