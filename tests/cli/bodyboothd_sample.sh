#!/usr/bin/env bash
# bodyboothd as an operator runs it, on the replay camera (the bundled sample) and scripted
# button presses: two scans are spooled; a broken configuration sent with SIGHUP between
# them is reported and the daemon keeps serving with the old one; SIGTERM stops an idle
# daemon cleanly; a bounded run whose scan never reaches the host exits 1. Every wait is
# bounded by `timeout`.
# Usage: bodyboothd_sample.sh BODYBOOTHD SAMPLE_DIR WORKDIR BODYBOOTH_CERTS
set -u
daemon=$1 sample=$2 work=$3 certs=$4
fail() { echo "FAIL: $*" >&2; [ -f "$work/log.txt" ] && cat "$work/log.txt" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"
config() {  # presses, scans
  cat > "$work/bodyboothd.yaml" <<YAML
appliance_id: test-booth
spool_dir: $work/spool
cameras: {backend: replay, replay_dir: $sample}
gpio: {backend: script, presses_ms: [$1]}
scan: {countdown_ms: 100, idle_refresh_ms: 500}
exit_after_scans: $2
YAML
}
config "300, 4000" 2
BODYBOOTH_LOG='*=info' timeout 120 "$daemon" --config "$work/bodyboothd.yaml" \
  > "$work/out.txt" 2> "$work/log.txt" &
pid=$!
# After the first scan, break the file and ask for a reload.
for _ in $(seq 1 600); do grep -q "^spooled" "$work/out.txt" 2>/dev/null && break; sleep 0.1; done
grep -q "^spooled" "$work/out.txt" || fail "no first scan"
echo "bogus_key: 1" >> "$work/bodyboothd.yaml"
kill -HUP "$pid"
wait "$pid"
status=$?
[ "$status" -eq 0 ] || fail "bodyboothd exited with $status"
[ "$(grep -c '^spooled' "$work/out.txt")" -eq 2 ] || fail "not two scans spooled"
grep -q "reload failed, keeping the running configuration" "$work/log.txt" ||
  fail "the broken reload was not reported"
for d in $(awk '/^spooled/ {print $2}' "$work/out.txt"); do
  [ -s "$d/manifest.json" ] || fail "$d has no manifest"
  [ -s "$d/front_mask.png" ] || fail "$d has no front mask"
done
[ -z "$(ls -A "$work/spool" | grep '^\.incoming' || true)" ] || fail "a half-written scan was left"

# An idle daemon stops on SIGTERM.
config "" 0
timeout 60 "$daemon" --config "$work/bodyboothd.yaml" > /dev/null 2>> "$work/log.txt" &
pid=$!
sleep 1
kill -TERM "$pid"
wait "$pid"
status=$?
[ "$status" -eq 0 ] || fail "SIGTERM: exit status $status"

# A bounded run whose scan cannot be delivered (no host listens) says so and exits 1.
"$certs" ca "$work/pki" > /dev/null && "$certs" booth "$work/pki" test-booth > /dev/null ||
  fail "bodybooth-certs"
cat > "$work/undelivered.yaml" << YAML
appliance_id: test-booth
spool_dir: $work/spool-undelivered
cameras: {backend: replay, replay_dir: $sample}
gpio: {backend: script, presses_ms: [300]}
scan: {countdown_ms: 100}
uplink: {host: 127.0.0.1, port: 9, ca: $work/pki/ca.crt, cert: $work/pki/test-booth.crt,
         key: $work/pki/test-booth.key, drain_ms: 1500}
exit_after_scans: 1
YAML
BODYBOOTH_LOG='*=info' timeout 120 "$daemon" --config "$work/undelivered.yaml" > /dev/null \
  2> "$work/undelivered.log"
status=$?
[ "$status" -eq 1 ] || fail "an undelivered bounded run exited with $status"
grep -q "1 scans not delivered stay in the spool" "$work/undelivered.log" ||
  fail "undelivered: $(tail -3 "$work/undelivered.log")"
if grep -q "every scan delivered" "$work/undelivered.log"; then fail "said every scan was delivered"; fi

# A configuration that does not validate is refused with its line.
printf 'spool_dir: /tmp/x\nscan: {countdwn_ms: 5}\n' > "$work/bad.yaml"
if "$daemon" --config "$work/bad.yaml" 2> "$work/bad.txt"; then fail "accepted a bad config"; fi
grep -q "bad.yaml:2: unknown key \"scan.countdwn_ms\"" "$work/bad.txt" || { cat "$work/bad.txt"; fail "bad message"; }
echo "bodyboothd behaves"
