#!/usr/bin/env bash
# systemd-analyze verify on the units as shipped, with ExecStart pointed at the built binary
# (verify needs it to exist). systemd-analyze exits 0 on a value it ignores: its output must
# be empty too.
# Usage: systemd_verify.sh UNIT BINARY WORKDIR
set -u
unit=$1 binary=$2 work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v systemd-analyze > /dev/null || fail "systemd-analyze is not installed (.ci/install-deps)"
rm -rf "$work" && mkdir -p "$work"
name=$(basename "$unit")
sed -E "s|^ExecStart=[^ ]+|ExecStart=$binary|" "$unit" > "$work/$name"
systemd-analyze verify "$work/$name" > "$work/out.txt" 2>&1
status=$?
cat "$work/out.txt"
[ "$status" -eq 0 ] || fail "systemd-analyze verify exited with $status"
[ ! -s "$work/out.txt" ] || fail "systemd-analyze verify printed warnings"
echo "$name verifies"
