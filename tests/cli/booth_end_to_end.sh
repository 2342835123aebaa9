#!/usr/bin/env bash
# The booth end to end, as an installer sets it up and an operator uses it, all on loopback:
# certificates from bodybooth-certs; the host calibrated from the sample's cube images;
# `bodybooth-host serve` started; bodyboothd on the replay camera (the sample) with a
# scripted button press scans, spools and uploads; the host stores the scan and reconstructs
# it. Then, over the host's control socket, a running booth is listed, asked for its status,
# asked to track the scanned person's joints (streamed to the host's store, checked against
# the host's own tracking of the same frames), given a parameter (a bad one and one the
# cameras refuse are refused with the reason), asked for a scan, and seen by the host to fail
# and recover when its capture goes away and comes back. Ends with
# the models, measurements and previews in the host's scan store, and prints where.
# Every wait is bounded.
#
# Usage: booth_end_to_end.sh BODYBOOTH_HOST BODYBOOTHD BODYBOOTH_CERTS SAMPLE_DIR WORKDIR
set -u
host=$1 daemon=$2 certs=$3 sample=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
work=$(cd "$work" && pwd)
server_pid=""
cleanup() { [ -n "$server_pid" ] && kill "$server_pid" 2> /dev/null; }
trap cleanup EXIT
. "$(dirname "$0")/lib.sh"
say() { echo "== $*"; }

say "certificates (bodybooth-certs): a CA, the host, booth-1"
make_pki "$certs"

say "calibrating the host from the cube images"
calibrate_sample "$host" "$sample"

host_yaml "control_socket: $work/host.sock"
say "starting the host server"
BODYBOOTH_LOG='*=info' "$host" serve --config "$work/host.yaml" > "$work/serve.out" 2> "$work/serve.log" &
server_pid=$!
wait_for 20 test -s "$work/host.port" || fail "the server did not start"
port=$(cat "$work/host.port")

booth_config() {  # presses scans
  cat > "$work/bodyboothd-$2.yaml" << YAML
appliance_id: booth-1
calibration_id: "$calibration_id"
spool_dir: $work/spool
seal_to: $work/pki/host-1.crt
cameras: {backend: replay, replay_dir: $sample}
gpio: {backend: script, presses_ms: [$1]}
scan: {countdown_ms: 100}
$(uplink_yaml)
exit_after_scans: $2
YAML
}

say "bodyboothd: a button press, a scan, spooled and uploaded"
booth_config 300 1
BODYBOOTH_LOG='*=info' timeout 120 "$daemon" --config "$work/bodyboothd-1.yaml" \
  > "$work/booth1.out" 2> "$work/booth1.log" || fail "bodyboothd exited with $?"
grep -q '^spooled .*\.sealed$' "$work/booth1.out" || fail "no scan spooled sealed: $(cat "$work/booth1.out")"
grep -q 'every scan delivered' "$work/booth1.log" || fail "the scan was not delivered"

say "a running booth over the control socket"
booth_config "" 0
# --foreground: timeout forwards every SIGHUP to the daemon (otherwise it ignores all but the
# first, having sent it to its whole process group).
BODYBOOTH_LOG='*=info' timeout --foreground 300 "$daemon" --config "$work/bodyboothd-0.yaml" \
  > "$work/booth0.out" 2> "$work/booth0.log" &
booth_pid=$!
wait_for 20 sh -c "'$host' booths --control '$work/host.sock' | grep -qx booth-1" ||
  fail "booth-1 is not listed as connected"
"$host" booth booth-1 status --control "$work/host.sock" > "$work/status.txt" || fail "status"
grep -q "booth booth-1: idle" "$work/status.txt" || fail "status: $(cat "$work/status.txt")"
say "tracking mode: the booth streams joint angles to the host as it measures them"
stored=$(ls -d "$work"/store/scans/*/ | head -1)
"$host" booth booth-1 track --scan "$stored" --frames 30 --control "$work/host.sock" \
  > "$work/track.txt" || fail "track: $(cat "$work/track.txt")"
grep -q "tracked 30 frames" "$work/track.txt" || fail "track: $(cat "$work/track.txt")"
streamed=$(ls -d "$work"/store/tracks/booth-1/*/ | head -1)
[ "$(wc -l < "${streamed}angles.csv")" -eq 181 ] || fail "streamed angles: $(wc -l < "${streamed}angles.csv") lines"
# The same frames tracked on the host from the files give the same angles.
"$host" track --scan "$stored" --background "$sample/images/background_front.jpg" \
  --video "$sample/tracking/frames" --out "$work/host-track" --no-smoothing > /dev/null ||
  fail "host track"
cmp <(cut -d, -f2- "${streamed}angles.csv") <(head -181 "$work/host-track/angles.csv" | cut -d, -f2-) ||
  fail "the streamed angles differ from the host's own tracking of the same frames"
"$host" booth booth-1 set segmentation.chroma_threshold 9.5 --control "$work/host.sock" \
  > /dev/null || fail "set a parameter"
if "$host" booth booth-1 set segmentation.chroma_threshold banana --control "$work/host.sock" \
  2> "$work/bad-set.txt"; then fail "a bad parameter was accepted"; fi
grep -q "segmentation.chroma_threshold" "$work/bad-set.txt" || fail "bad parameter: $(cat "$work/bad-set.txt")"
# A valid value the hardware refuses (no capture there): refused, the booth keeps scanning.
if "$host" booth booth-1 set cameras.replay_dir "$work/no-such-capture" --control "$work/host.sock" \
  2> "$work/hw-set.txt"; then fail "a value the cameras refuse was accepted"; fi
grep -q "refused: .*no-such-capture.*the previous value is kept" "$work/hw-set.txt" ||
  fail "refused by the hardware: $(cat "$work/hw-set.txt")"
"$host" booth booth-1 status --control "$work/host.sock" | grep -q "chroma_threshold: 9.5" ||
  fail "the parameter is not in the running configuration"
"$host" booth booth-1 scan --control "$work/host.sock" > "$work/scan.txt" || fail "scan: $(cat "$work/scan.txt")"
grep -q "^spooled" "$work/scan.txt" || fail "scan: $(cat "$work/scan.txt")"

say "a device fault reaches the host: the capture goes away, then comes back (SIGHUP)"
sed "s|replay_dir: $sample|replay_dir: $work/gone|" "$work/bodyboothd-0.yaml" > "$work/bodyboothd-0.faulty"
mv "$work/bodyboothd-0.yaml" "$work/bodyboothd-0.saved"
mv "$work/bodyboothd-0.faulty" "$work/bodyboothd-0.yaml"
kill -HUP "$booth_pid"
booth_state() { "$host" booth booth-1 status --control "$work/host.sock" | grep "^booth booth-1:"; }
wait_for 20 sh -c "'$host' booth booth-1 status --control '$work/host.sock' | grep -q 'hardware error: replay camera: no capture $work/gone'" ||
  fail "the host does not see the fault: $(booth_state)"
mv "$work/bodyboothd-0.saved" "$work/bodyboothd-0.yaml"
kill -HUP "$booth_pid"
wait_for 20 sh -c "'$host' booth booth-1 status --control '$work/host.sock' | grep -q '^booth booth-1: idle'" ||
  fail "the booth did not recover: $(booth_state)"

say "waiting for the host to reconstruct both scans"
done_both() { [ "$("$host" scans --control "$work/host.sock" | grep -c ' done ')" -eq 2 ]; }
wait_for 120 done_both || fail "not reconstructed: $("$host" scans --control "$work/host.sock")"
# Made by booth-1 with the host's calibration, delivered by booth-1: nothing flagged.
if "$host" scans --control "$work/host.sock" | grep -q flagged; then
  fail "flagged: $("$host" scans --control "$work/host.sock")"
fi
# Erasing a scan the store does not have says so; a reload (SIGHUP) keeps the host serving.
if "$host" scans erase 00000000-0000-4000-8000-000000000000 --control "$work/host.sock" \
  2> "$work/erase.err"; then
  fail "erasing an unknown scan succeeded"
fi
grep -q "no scan 00000000-0000-4000-8000-000000000000 in the store" "$work/erase.err" ||
  fail "erase: $(cat "$work/erase.err")"
kill -HUP "$server_pid"
wait_for 10 grep -q "reload: TLS files read again" "$work/serve.log" || fail "no reload on SIGHUP"
done_both || fail "after the reload: $("$host" scans --control "$work/host.sock")"
kill -TERM "$booth_pid"
wait "$booth_pid" || fail "bodyboothd (control) exited with $?"
kill -TERM "$server_pid"
wait "$server_pid" || fail "the server exited with $?"
server_pid=""
[ -z "$(ls -A "$work/spool" | grep -v '^rejected$' || true)" ] || fail "the spool is not empty"

echo
for d in "$work"/store/scans/*/; do
  for f in model.wrl measurements.json preview_model_front.png preview_iou_front.png; do
    [ -s "$d$f" ] || fail "$d$f is missing"
  done
  echo "model: ${d}model.wrl"
  echo "       ${d}measurements.json, ${d}preview_*.png"
done
echo "tracked angles: ${streamed}angles.csv (streamed by the booth)"
echo "scan index: $work/store/index.sqlite (bodybooth-host scans --control SOCKET lists it)"
echo "the booth end to end works"
