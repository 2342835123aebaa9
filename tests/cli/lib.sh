# What the command-line scripts that set up a booth on loopback share; sourced after `work`
# is set (the script's directory for its files and logs).

# Says what failed, shows the end of every log in $work, and stops the script.
fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/*.log; do echo "--- $f" >&2; tail -20 "$f" >&2; done
  exit 1
}

# wait_for SECONDS COMMAND...: true once COMMAND succeeds, polled every 0.1 s.
wait_for() {
  local n=$(($1 * 10)); shift
  for _ in $(seq 1 "$n"); do "$@" && return 0; sleep 0.1; done
  return 1
}

# make_pki CERTS_SCRIPT: a CA, the host's certificate and booth-1's in $work/pki.
make_pki() {
  "$1" ca "$work/pki" > /dev/null && "$1" host "$work/pki" host-1 > /dev/null &&
    "$1" booth "$work/pki" booth-1 > /dev/null || fail "bodybooth-certs"
}

# calibrate_sample HOST SAMPLE: $work/cameras.json from the sample's cube images; sets
# calibration_id to the id it prints.
calibrate_sample() {
  "$1" calibrate --cube "$2/calib/cube_marks.json" --front "$2/images/cube_front.jpg" \
    --side "$2/images/cube_side.jpg" --out "$work/cameras.json" > "$work/calibrate.log" ||
    fail "calibrate"
  calibration_id=$(sed -n 's/^calibration_id: \([^ ]*\).*/\1/p' "$work/calibrate.log")
  [ -n "$calibration_id" ] || fail "calibrate printed no calibration_id"
}

# host_yaml [MORE_YAML]: $work/host.yaml for host-1 on loopback, any free port (in
# $work/host.port), the store in $work/store, one worker; MORE_YAML appended.
host_yaml() {
  cat > "$work/host.yaml" << YAML
host_id: host-1
listen: 127.0.0.1
port: 0
port_file: $work/host.port
store_dir: $work/store
cameras: $work/cameras.json
tls: {ca: $work/pki/ca.crt, cert: $work/pki/host-1.crt, key: $work/pki/host-1.key}
workers: 1
${1:-}
YAML
}

# uplink_yaml: bodyboothd.yaml's uplink section for booth-1 to the host of $work/host.port.
uplink_yaml() {
  cat << YAML
uplink:
  host: 127.0.0.1
  port: $(cat "$work/host.port")
  ca: $work/pki/ca.crt
  cert: $work/pki/booth-1.crt
  key: $work/pki/booth-1.key
  heartbeat_ms: 500
YAML
}
