#!/usr/bin/env bash
# The operator's console in a real browser against real processes on loopback: the host
# calibrated from the sample's cube; `bodybooth-host users add` for an operator and an admin
# (passwords on stdin); `bodybooth-host serve` with its console (`web:`, any free port);
# bodyboothd on the replay camera (the sample), connected and idle; then Chromium
# (tests/clients/console_check.mjs) logs in, starts a scan, finds it done, reads its page and
# erases it. The host's certificate is the only one Chromium is told to trust (its key's
# SHA-256 pinned). Screenshots in WORKDIR. Every wait is bounded.
#
# PART: scans (the booths live, a scan, its page, its erasure) or tuning (the tuning page).
#
# Usage: console_browser.sh BODYBOOTH_HOST BODYBOOTHD BODYBOOTH_CERTS SAMPLE_DIR ASSETS_DIR CLIENTS_DIR WORKDIR PART
set -u
host=$1 daemon=$2 certs=$3 sample=$4 assets=$5 clients=$6 work=$7 part=$8
rm -rf "$work" && mkdir -p "$work"
work=$(cd "$work" && pwd)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2> /dev/null; done; }
trap cleanup EXIT
. "$(dirname "$0")/lib.sh"

make_pki "$certs"
calibrate_sample "$host" "$sample"
host_yaml "control_socket: $work/host.sock
web: {listen: 127.0.0.1, port: 0, port_file: $work/web.port, assets: $assets}"
mkdir -p "$work/store"
echo "operator password" | "$host" users add operator-1 --role operator --config "$work/host.yaml" \
  > "$work/users.log" || fail "users add operator-1"
echo "admin password" | "$host" users add admin-1 --role admin --config "$work/host.yaml" \
  >> "$work/users.log" || fail "users add admin-1"
grep -q "operator password" "$work/store/users" && fail "a password is stored in the clear"

BODYBOOTH_LOG='*=info' "$host" serve --config "$work/host.yaml" > "$work/serve.out" 2> "$work/serve.log" &
pids+=($!)
wait_for 20 test -s "$work/host.port" || fail "the server did not start"
wait_for 20 grep -q "^console on " "$work/serve.out" || fail "the server did not start its console"
grep -q "^console on https://127.0.0.1:$(cat "$work/web.port")/" "$work/serve.out" ||
  fail "serve did not say where its console is: $(cat "$work/serve.out")"

cat > "$work/bodyboothd.yaml" << YAML
appliance_id: booth-1
calibration_id: "$calibration_id"
spool_dir: $work/spool
seal_to: $work/pki/host-1.crt
cameras: {backend: replay, replay_dir: $sample}
gpio: {backend: script, presses_ms: []}
scan: {countdown_ms: 100}
$(uplink_yaml)
YAML
BODYBOOTH_LOG='*=info' timeout 400 "$daemon" --config "$work/bodyboothd.yaml" \
  > "$work/booth.out" 2> "$work/booth.log" &
pids+=($!)
wait_for 20 sh -c "'$host' booths --control '$work/host.sock' | grep -qx booth-1" ||
  fail "booth-1 did not connect"

spki=$(openssl x509 -in "$work/pki/host-1.crt" -pubkey -noout | openssl pkey -pubin -outform der |
  openssl dgst -sha256 -binary | base64)
node "$clients/console_check.mjs" "https://127.0.0.1:$(cat "$work/web.port")" "$spki" "$work" "$part" \
  > "$work/browser.out" 2> "$work/browser.log" || { cat "$work/browser.out"; fail "the browser check"; }
cat "$work/browser.out"
id=$(sed -n 's/^ok: //p' "$work/browser.out")
[ -n "$id" ] || fail "the browser check did not finish"
shots="login booths scans scan calibration"
if [ "$part" = scans ]; then
  [ ! -e "$work/store/scans/$id" ] || fail "scan $id is still in the store"
  grep -q "user admin-1 erased scan $id" "$work/serve.log" || fail "the erasure is not in the host's log"
else
  grep -q "parameter set by the host: segmentation.chroma_threshold = 30" "$work/booth.log" ||
    fail "the booth did not log the applied parameter"
  shots=tuning
fi
for shot in $shots; do
  [ -s "$work/console_$shot.png" ] || fail "no screenshot of the $shot page"
done
echo "console pages checked in Chromium; screenshots in $work"
