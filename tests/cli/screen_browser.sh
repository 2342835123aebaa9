#!/usr/bin/env bash
# The subject's screen in a real browser against real processes on loopback: a host
# (`bodybooth-host serve`, calibrated from the sample's cube) and bodyboothd on the replay
# camera (the sample) with its screen on any free port and a scripted button press a few
# seconds after it starts; Chromium (tests/clients/screen_check.mjs) opens the screen first
# and follows the scan through the three poses to the model the host made of it (its
# preview and measurements, sent back to the booth). Screenshots in WORKDIR. Every wait is
# bounded.
#
# Usage: screen_browser.sh BODYBOOTH_HOST BODYBOOTHD BODYBOOTH_CERTS SAMPLE_DIR ASSETS_DIR CLIENTS_DIR WORKDIR
set -u
host=$1 daemon=$2 certs=$3 sample=$4 assets=$5 clients=$6 work=$7
rm -rf "$work" && mkdir -p "$work"
work=$(cd "$work" && pwd)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done; }
trap cleanup EXIT
. "$(dirname "$0")/lib.sh"

make_pki "$certs"
calibrate_sample "$host" "$sample"
host_yaml
BODYBOOTH_LOG='*=info' "$host" serve --config "$work/host.yaml" > "$work/serve.out" 2> "$work/serve.log" &
pids+=($!)
wait_for 20 test -s "$work/host.port" || fail "the host did not start"

cat > "$work/bodyboothd.yaml" << YAML
appliance_id: booth-1
spool_dir: $work/spool
$(uplink_yaml)
cameras: {backend: replay, replay_dir: $sample}
gpio: {backend: script, presses_ms: [6000]}
scan: {countdown_ms: 1500}
screen: {listen: 127.0.0.1, port: 0, port_file: $work/screen.port, assets: $assets}
YAML
BODYBOOTH_LOG='*=info' timeout 200 "$daemon" --config "$work/bodyboothd.yaml" \
  > "$work/booth.out" 2> "$work/booth.log" &
pids+=($!)
wait_for 10 grep -q "^screen on " "$work/booth.out" || fail "bodyboothd did not start its screen"
port=$(cat "$work/screen.port")
grep -q "^screen on http://127.0.0.1:$port/" "$work/booth.out" || fail "no screen line: $(cat "$work/booth.out")"
node "$clients/screen_check.mjs" "http://127.0.0.1:$port" "$work" > "$work/browser.out" \
  2> "$work/browser.log" || { cat "$work/browser.out"; fail "the browser check"; }
cat "$work/browser.out"
grep -q "^spooled " "$work/booth.out" || fail "the scan was not spooled: $(cat "$work/booth.out")"
for shot in tpose joint arms_side done retry; do
  [ -s "$work/screen_$shot.png" ] || fail "no screenshot of $shot"
done
echo "the subject's screen followed the scan in Chromium; screenshots in $work"
