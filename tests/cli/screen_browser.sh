#!/usr/bin/env bash
# The subject's screen in a real browser against a real bodyboothd on loopback: the daemon on
# the replay camera (the sample) with its screen on any free port and a scripted button press
# a few seconds after it starts; Chromium (tests/clients/screen_check.mjs) opens the screen
# first and follows the scan through the three poses to its result. Screenshots in WORKDIR.
# Every wait is bounded.
#
# Usage: screen_browser.sh BODYBOOTHD SAMPLE_DIR ASSETS_DIR CLIENTS_DIR WORKDIR
set -u
daemon=$1 sample=$2 assets=$3 clients=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
work=$(cd "$work" && pwd)
pid=""
cleanup() { [ -n "$pid" ] && kill "$pid" 2> /dev/null; }
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/*.log; do echo "--- $f" >&2; tail -20 "$f" >&2; done
  exit 1
}

cat > "$work/bodyboothd.yaml" << YAML
appliance_id: booth-1
spool_dir: $work/spool
cameras: {backend: replay, replay_dir: $sample}
gpio: {backend: script, presses_ms: [6000]}
scan: {countdown_ms: 1500}
screen: {listen: 127.0.0.1, port: 0, port_file: $work/screen.port, assets: $assets}
YAML
BODYBOOTH_LOG='*=info' timeout 200 "$daemon" --config "$work/bodyboothd.yaml" \
  > "$work/booth.out" 2> "$work/booth.log" &
pid=$!
for _ in $(seq 1 100); do [ -s "$work/screen.port" ] && break; sleep 0.1; done
[ -s "$work/screen.port" ] || fail "bodyboothd did not start its screen"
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
