#!/usr/bin/env bash
# The link under faults, over real TLS on loopback, bounded in time. Two booths upload to one
# host: booth-1 (bodyboothd scanning the replayed sample on scripted presses) through a proxy
# that cuts connections mid-frame, booth-2 (bodyboothd with scan packages dropped into its
# spool) directly. For CHAOS seconds the host is killed with SIGKILL and restarted at random,
# booth-1 is killed with SIGKILL (while it scans, processes and spools) and restarted, and
# clients without a certificate, with a foreign CA's, or sending garbage connect. Then the
# faults stop and the spools drain. Checked: every scan the booths spooled is in the host's
# store exactly once (one directory, one index row) and intact; nothing half-written is left;
# and booth-2's link never dropped except when the host itself was killed.
#
# With STORE_FAULTS=1 (as root; CTest's run sets it, with WORKERS=1) the host's store is a
# tmpfs in a private mount namespace, filled to the last byte or made unwritable (the host
# runs without the capability to override permissions) for a few seconds at random as well;
# with WORKERS=N the host also reconstructs, and every scan must end `done`. The host's resident memory is sampled
# throughout and must stay under MAX_RSS_MB (200). The soak, 300 scans and more:
#   STORE_FAULTS=1 WORKERS=1 tests/cli/link_faults.sh ... WORK 240
#
# Usage: link_faults.sh BODYBOOTH_HOST BODYBOOTHD BODYBOOTH_APPLIANCE BODYBOOTH_CERTS SAMPLE WORK [CHAOS [SEED]]
set -u
host=$1 daemon=$2 appliance=$3 certs=$4 sample=$5 work=$6 chaos=${7:-60} seed=${8:-1}
store_faults=${STORE_FAULTS:-0} workers=${WORKERS:-0} max_rss_mb=${MAX_RSS_MB:-200}
if [ "$store_faults" = 1 ] && [ -z "${BODYBOOTH_FAULTS_NS:-}" ]; then
  if [ "$(id -u)" -eq 0 ]; then
    BODYBOOTH_FAULTS_NS=1 exec unshare --mount --propagation private bash "$0" "$@"
  fi
  echo "link_faults.sh: the store's faults need root (a mount namespace): left out" >&2
  store_faults=0
fi
RANDOM=$seed
rm -rf "$work" && mkdir -p "$work"
work=$(cd "$work" && pwd)
pids=()
cleanup() { for p in "${pids[@]}" $(jobs -p); do kill -9 "$p" 2> /dev/null; done; }
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/*.log; do echo "--- $f" >&2; tail -8 "$f" >&2; done
  exit 1
}
say() { printf '[%(%H:%M:%S)T] faults: %s\n' -1 "$*"; }
wait_for() {  # seconds, command...
  local n=$(($1 * 10)); shift
  for _ in $(seq 1 "$n"); do "$@" && return 0; sleep 0.1; done
  return 1
}

pki=$work/pki
for args in "ca $pki" "host $pki host-1" "booth $pki booth-1" "booth $pki booth-2" \
            "ca $work/other" "booth $work/other booth-2"; do
  "$certs" $args > /dev/null || fail "bodybooth-certs $args"
done
# A scan package for booth-2's spool: the sample processed, with its raw captures (~4 MB).
"$appliance" process --capture "$sample" --out "$work/template" > /dev/null || fail "process"
mkdir -p "$work/template/raw" && cp "$sample"/images/*_front.jpg "$sample"/images/*_side.jpg "$work/template/raw/"
template_id=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["scan_id"])' "$work/template/manifest.json")
mkdir -p "$work/store"
run_host=("$host")
if [ "$store_faults" = 1 ]; then
  mount -t tmpfs -o size=6g tmpfs "$work/store" || fail "cannot mount the store's tmpfs"
  run_host=(setpriv --inh-caps=-dac_override,-dac_read_search,-fowner
            --bounding-set=-dac_override,-dac_read_search,-fowner -- "$host")
fi
if [ "$workers" -gt 0 ]; then
  "$host" calibrate --cube "$sample/calib/cube_marks.json" --front "$sample/images/cube_front.jpg" \
    --side "$sample/images/cube_side.jpg" --out "$work/cameras.json" > /dev/null || fail "calibrate"
fi

# The host: store only (workers 0), on a port fixed after the first start.
host_config() {
  cat > "$work/host.yaml" << YAML
host_id: host-1
listen: 127.0.0.1
port: $1
port_file: $work/host.port
store_dir: $work/store
tls: {ca: $pki/ca.crt, cert: $pki/host-1.crt, key: $pki/host-1.key}
workers: $workers
$([ "$workers" -gt 0 ] && echo "cameras: $work/cameras.json")
textured: false
idle_timeout_ms: 3000
retry_first_ms: 500
retry_max_ms: 4000
YAML
}
host_starts=0
start_host() {
  host_starts=$((host_starts + 1))
  BODYBOOTH_LOG='*=info' "${run_host[@]}" serve --config "$work/host.yaml" > /dev/null 2> "$work/host-$host_starts.log" &
  host_pid=$!
}
host_config 0
start_host
wait_for 20 test -s "$work/host.port" || fail "the host did not start"
port=$(cat "$work/host.port")
host_config "$port"

python3 "$(dirname "$0")/cutting_proxy.py" "$work/proxy.port" "$port" 0.5 $((chaos + 200)) "$seed" \
  > "$work/proxy.out" 2>&1 &
pids+=($!)
wait_for 20 test -s "$work/proxy.port" || fail "the proxy did not start"

booth_config() {  # booth port presses
  cat > "$work/$1.yaml" << YAML
appliance_id: $1
spool_dir: $work/spool-$1
cameras: {backend: replay, replay_dir: $sample}
gpio: {backend: script, presses_ms: [$3]}
scan: {countdown_ms: 50}
uplink:
  host: 127.0.0.1
  port: $2
  ca: $pki/ca.crt
  cert: $pki/$1.crt
  key: $pki/$1.key
  heartbeat_ms: 300
  idle_timeout_ms: 3000
  ack_timeout_ms: 10000
  backoff_min_ms: 50
  backoff_max_ms: 1000
YAML
}
booth1_runs=0
start_booth1() {  # presses
  booth1_runs=$((booth1_runs + 1))
  booth_config booth-1 "$(cat "$work/proxy.port")" "$1"
  BODYBOOTH_LOG='*=info' "$daemon" --config "$work/booth-1.yaml" > "$work/booth1-$booth1_runs.out" \
    2> "$work/booth1-$booth1_runs.log" &
  booth1_pid=$!
}
booth_config booth-2 "$port" ""
BODYBOOTH_LOG='*=info' "$daemon" --config "$work/booth-2.yaml" > /dev/null 2> "$work/booth2.log" &
booth2_pid=$!
pids+=($booth2_pid)
start_booth1 "300, 2300, 4300, 6300, 8300, 10300, 12300"

spool2() {  # one package into booth-2's spool, as the session spools it
  local id
  id=$(cat /proc/sys/kernel/random/uuid)
  cp -r "$work/template" "$work/spool-booth-2/.incoming-$id"
  sed -i "s/$template_id/$id/" "$work/spool-booth-2/.incoming-$id/manifest.json"
  mv "$work/spool-booth-2/.incoming-$id" "$work/spool-booth-2/$id"
  echo "$id" >> "$work/booth2.ids"
}
garbage() {  # a client that should be refused; the server must go on
  case $((RANDOM % 3)) in
    0) head -c 3000 /dev/urandom | timeout 3 openssl s_client -quiet -connect "127.0.0.1:$port" \
         -CAfile "$pki/ca.crt" > /dev/null 2>&1 ;;
    1) head -c 3000 /dev/urandom | timeout 3 openssl s_client -quiet -connect "127.0.0.1:$port" \
         -CAfile "$pki/ca.crt" -cert "$work/other/booth-2.crt" -key "$work/other/booth-2.key" > /dev/null 2>&1 ;;
    2) head -c 3000 /dev/urandom | timeout 3 openssl s_client -quiet -connect "127.0.0.1:$port" \
         -CAfile "$pki/ca.crt" -cert "$pki/booth-1.crt" -key "$pki/booth-1.key" > /dev/null 2>&1 ;;
  esac
  return 0
}

store_dirs() { find "$work/store" -mindepth 0 -type d; }
store_fault() {  # the store full or unwritable for a few seconds, in the background
  if [ $((RANDOM % 2)) -eq 0 ]; then
    fallocate -l "$(df --output=avail -B1 "$work/store" | tail -1)" "$work/store/filler" 2> /dev/null
    sleep "$((2 + RANDOM % 3))"
    rm -f "$work/store/filler"
  else
    store_dirs | xargs chmod u-w
    sleep "$((2 + RANDOM % 3))"
    store_dirs | xargs chmod u+w
  fi
}
max_rss=0
sample_rss() {
  local kb
  kb=$(ps -o rss= -p "$host_pid" 2> /dev/null | tr -d ' ')
  [ -n "$kb" ] && [ "$kb" -gt "$max_rss" ] && max_rss=$kb
  return 0
}

say "faults for $chaos s (seed $seed)$([ "$store_faults" = 1 ] && echo ", the store failing too")"
mkdir -p "$work/spool-booth-2"
host_kills=0 booth_kills=0 garbage_clients=0 store_faults_made=0
end=$((SECONDS + chaos))
next_host_kill=$((SECONDS + 5 + RANDOM % 10))
next_booth_kill=$((SECONDS + 3 + RANDOM % 8))
next_store_fault=$((SECONDS + 4 + RANDOM % 6))
while [ "$SECONDS" -lt "$end" ]; do
  spool2
  sample_rss
  if [ "$store_faults" = 1 ] && [ "$SECONDS" -ge "$next_store_fault" ]; then
    store_fault &
    fault_pid=$!
    store_faults_made=$((store_faults_made + 1))
    next_store_fault=$((SECONDS + 8 + RANDOM % 8))
  fi
  if [ $((RANDOM % 3)) -eq 0 ]; then garbage & garbage_clients=$((garbage_clients + 1)); fi
  if [ "$SECONDS" -ge "$next_host_kill" ]; then
    kill -9 "$host_pid"; wait "$host_pid" 2> /dev/null
    host_kills=$((host_kills + 1))
    sleep 0.$((RANDOM % 10))
    start_host
    next_host_kill=$((SECONDS + 8 + RANDOM % 12))
  fi
  if [ "$SECONDS" -ge "$next_booth_kill" ]; then
    kill -9 "$booth1_pid"; wait "$booth1_pid" 2> /dev/null
    booth_kills=$((booth_kills + 1))
    start_booth1 "200, 2200, 4200, 6200, 8200, 10200"
    next_booth_kill=$((SECONDS + 4 + RANDOM % 8))
  fi
  sleep 0.$((5 + RANDOM % 5))
done
[ -z "${fault_pid:-}" ] || wait "$fault_pid"  # the last store fault is over
say "faults stop: $host_kills host kills, $booth_kills booth kills, $store_faults_made store faults, $garbage_clients bad clients; draining"
wait_for 10 kill -0 "$host_pid" || fail "the host is not running"
# booth-1 finishes its presses; then both spools must empty.
kill -9 "$booth1_pid"; wait "$booth1_pid" 2> /dev/null
start_booth1 ""
pids+=($booth1_pid)
spooled() { ls "$work/spool-booth-1" "$work/spool-booth-2" 2> /dev/null | grep -cE '^[0-9a-f]{8}-'; }
wait_for 120 sh -c "[ \"\$(ls '$work/spool-booth-1' '$work/spool-booth-2' 2>/dev/null | grep -cE '^[0-9a-f]{8}-')\" -eq 0 ]" ||
  fail "$(spooled) scans still in the spools after 120 s"
say "spools empty; checking the store"
if [ "$workers" -gt 0 ]; then
  unfinished() { sqlite3 "$work/store/index.sqlite" "SELECT count(*) FROM scans WHERE status != 'done'"; }
  for _ in $(seq 1 600); do
    sample_rss
    [ "$(unfinished)" -eq 0 ] && break
    sleep 1
  done
  [ "$(unfinished)" -eq 0 ] ||
    fail "not every scan is done: $(sqlite3 "$work/store/index.sqlite" "SELECT status, count(*), max(error) FROM scans GROUP BY status")"
fi

kill -TERM "$booth1_pid" "$booth2_pid" "$host_pid"
wait "$host_pid" 2> /dev/null
cat "$work"/booth1-*.out | awk '/^spooled/ {print $2}' | xargs -r -n1 basename > "$work/booth1.ids"
python3 - "$work" "$template_id" << 'PY' || fail "the store check"
import json, os, sqlite3, sys
work, template_id = sys.argv[1], sys.argv[2]
scans = os.path.join(work, "store", "scans")
stored = set(os.listdir(scans))
db = sqlite3.connect(os.path.join(work, "store", "index.sqlite"))
rows = db.execute("SELECT scan_id, booth_id FROM scans").fetchall()
ids = [r[0] for r in rows]
problems = []
if len(ids) != len(set(ids)) or set(ids) != stored:
    problems.append(f"index {len(ids)} rows / {len(set(ids))} ids against {len(stored)} directories")
booth2 = set(open(os.path.join(work, "booth2.ids")).read().split())
booth1 = set(open(os.path.join(work, "booth1.ids")).read().split())
for missing in sorted((booth1 | booth2) - stored):
    problems.append(f"scan {missing} was spooled but is not on the host")
by_booth = dict(rows)
for i in sorted(stored):
    d = os.path.join(scans, i)
    m = json.load(open(os.path.join(d, "manifest.json")))
    if m["scan_id"] != i:
        problems.append(f"{i}: its manifest names {m['scan_id']}")
    if i in booth2:
        template = os.path.join(work, "template")
        for root, _, files in os.walk(template):
            for f in files:
                rel = os.path.relpath(os.path.join(root, f), template)
                if rel == "manifest.json":
                    continue
                mine = os.path.join(d, rel)
                if not os.path.exists(mine) or open(mine, "rb").read() != open(os.path.join(root, f), "rb").read():
                    problems.append(f"{i}: {rel} differs from what booth-2 spooled")
    elif by_booth.get(i) != "booth-1":
        problems.append(f"{i}: from {by_booth.get(i)!r}, which spooled no such scan")
    for view in m["views"].values():
        mask = os.path.join(d, view["mask"]) if view.get("mask") else None
        if mask and not open(mask, "rb").read().endswith(b"IEND\xaeB`\x82"):
            problems.append(f"{i}: {view['mask']} is truncated")
    for f in os.listdir(d):
        if f.endswith(".jpg") and not open(os.path.join(d, f), "rb").read().endswith(b"\xff\xd9"):
            problems.append(f"{i}: {f} is truncated")
left = os.listdir(os.path.join(work, "store", ".incoming"))
if left:
    problems.append(f"half-written packages left: {left}")
for root, _, files in os.walk(scans):
    for f in files:
        if f.endswith(".tmp"):
            problems.append(f"a temporary left: {os.path.join(root, f)}")
for p in problems:
    print("  " + p)
print(f"  {len(stored)} scans on the host ({len(booth1 & stored)} booth-1 scans seen spooled, "
      f"{len(booth2)} booth-2), each once and intact" if not problems else "", end="")
print()
sys.exit(1 if problems else 0)
PY
[ "$(wc -l < "$work/booth2.ids")" -ge 40 ] || fail "fewer than 40 booth-2 scans were spooled"
total=$(ls "$work/store/scans" | wc -l)
[ "$total" -ge 50 ] || fail "only $total scans in all"
booth2_links=$(cat "$work"/host-*.log | grep -c "booth booth-2 connected")
[ "$booth2_links" -le "$host_starts" ] ||
  fail "booth-2 connected $booth2_links times with $host_starts host starts: other booths' faults dropped its link"
cuts=$(cat "$work/proxy.port.cuts" 2> /dev/null || echo 0)
interrupted=$(ls "$work/spool-booth-1/interrupted" 2> /dev/null | wc -l)
[ "$host_kills" -ge 1 ] && [ "$booth_kills" -ge 1 ] && [ "$cuts" -ge 1 ] ||
  fail "not every fault happened: $host_kills host kills, $booth_kills booth kills, $cuts cuts"
[ "$max_rss" -le $((max_rss_mb * 1024)) ] || fail "the host's resident memory reached $((max_rss / 1024)) MB"
say "the host's resident memory peaked at $((max_rss / 1024)) MB (sampled each half second)"
say "$total scans stored exactly once and intact$([ "$workers" -gt 0 ] && echo ", every one done"), through $store_faults_made store faults, $host_kills host kills, $booth_kills booth kills ($interrupted scans interrupted and set aside), $cuts connections cut mid-stream and $garbage_clients bad clients; booth-2 connected $booth2_links times for $host_starts host starts"
