#!/bin/sh
# /init of the HIL VM (busybox sh, PID 1), written by tests/hil/run. Loads the modules, makes
# the booth's GPIO chip with gpio-sim (named lines: both camera triggers, the button, three
# LEDs) and two vimc cameras, runs the backends' test and then bodyboothd on the real
# backends, and prints "HIL-RESULT <check> PASS|FAIL" for the host; then powers off.
export PATH=/usr/sbin:/usr/bin:/sbin:/bin
export LIBCAMERA_LOG_LEVELS='*:ERROR'
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev 2> /dev/null
mount -t tmpfs tmpfs /tmp
mount -t tmpfs tmpfs /run
say() { echo "HIL $(cut -d' ' -f1 /proc/uptime) $*"; }
result() { echo "HIL-RESULT $1 $2"; }
check() { if [ "$2" = 0 ]; then result "$1" PASS; else result "$1" FAIL; fi; }
wait_for() {  # tenths of a second, command...
  n=$1; shift
  while [ "$n" -gt 0 ]; do "$@" && return 0; sleep 0.1; n=$((n - 1)); done
  return 1
}
say "init: kernel $(uname -r)"

while read -r ko; do
  args=""
  case "$ko" in */vimc.ko) args="cameras=2" ;; esac
  insmod "$ko" $args || say "insmod $ko failed"
done < /etc/modules.list
mount -t configfs configfs /sys/kernel/config

# The booth's GPIO chip.
cfg=/sys/kernel/config/gpio-sim/booth
mkdir -p $cfg/bank0
echo 8 > $cfg/bank0/num_lines
for l in 0:cam0-trigger 1:cam1-trigger 2:button 3:led-ready 4:led-busy 5:led-error; do
  mkdir $cfg/bank0/line${l%%:*}
  echo "${l#*:}" > $cfg/bank0/line${l%%:*}/name
done
echo 1 > $cfg/live
SYS=/sys/devices/platform/$(cat $cfg/dev_name)/$(cat $cfg/bank0/chip_name)
echo pull-up > $SYS/sim_gpio2/pull   # the button, released
say "gpio-sim chip $(cat $cfg/bank0/chip_name) at $SYS"
# udev, as on the board: libcamera 0.0.3 takes only devices udev has initialised, and learns
# from udev's events that a camera went away or came back.
/usr/lib/systemd/systemd-udevd --daemon --resolve-names=never
udevadm trigger --action=add --subsystem-match=media --subsystem-match=video4linux
udevadm settle --timeout=60
say "media devices: $(ls /dev/media* | tr '\n' ' ')"

# ---- the backends
HIL_GPIO_SYSFS=$SYS /hil/appliance_hil_test > /tmp/backends.txt 2>&1
rc=$?
sed 's/^/  /' /tmp/backends.txt | grep -E 'OK \]|FAILED|Failure|Expected|Which|Value of|front|skew|error' | head -60
grep -E '^\[ +(OK|FAILED) +\] [A-Za-z]+\.[A-Za-z]+ ' /tmp/backends.txt | while read -r _ status _ name _; do
  [ "$status" = OK ] && result "$name" PASS || result "$name" FAIL
done
check backends "$rc"

# ---- bodyboothd on the real backends
cat > /tmp/booth.yaml << YAML
appliance_id: hil-booth
spool_dir: /tmp/spool
cameras: {backend: libcamera, width: 636, height: 480, lock_exposure: false}
gpio: {backend: libgpiod, button: button, trigger_front: cam0-trigger, trigger_side: cam1-trigger,
       led_ready: led-ready, led_busy: led-busy, led_error: led-error}
scan: {countdown_ms: 200, capture_timeout_ms: 10000, max_skew_ms: 100, max_retries: 0}
YAML
# As systemd's Restart=on-failure does for the unit: start it again when it exits on a
# camera fault (status 75).
supervise() {
  while :; do
    BODYBOOTH_LOG='*=info' /hil/bodyboothd --config /tmp/booth.yaml >> /tmp/daemon.out 2>> /tmp/daemon.log &
    echo $! > /tmp/daemon.pid
    wait $!
    rc=$?
    echo "exit $rc" >> /tmp/daemon.exits
    [ "$rc" = 75 ] || return $rc
  done
}
supervise &
supervisor=$!
daemon_alive() { kill -0 "$(cat /tmp/daemon.pid)" 2> /dev/null; }

press() { echo pull-down > $SYS/sim_gpio2/pull; sleep 0.3; echo pull-up > $SYS/sim_gpio2/pull; }
wait_for 900 grep -q 'bodyboothd ready' /tmp/daemon.log
check daemon-starts $?
wait_for 300 sh -c "[ \"\$(cat $SYS/sim_gpio3/value)\" = 1 ]"
check daemon-led-ready $?
press
wait_for 1800 grep -qE '^(failed|spooled)' /tmp/daemon.out
check daemon-scan-ends $?
line=$(grep -E '^(failed|spooled)' /tmp/daemon.out | head -1)
say "scan: $line"
dir=$(echo "$line" | cut -d' ' -f2)
echo "$line" | grep -q '^failed .*no subject'
check daemon-no-subject $?
[ -f "$dir/manifest.json" ] && [ "$(ls "$dir"/raw/*.jpg 2> /dev/null | wc -l)" -ge 4 ]
check daemon-keeps-raw-captures $?
wait_for 50 sh -c "[ \"\$(cat $SYS/sim_gpio5/value)\" = 1 ]"
check daemon-led-error $?
daemon_alive
check daemon-keeps-running $?

# ---- a camera that goes away, and comes back
echo vimc.1 > /sys/bus/platform/drivers/vimc/unbind
say "side camera unbound"
sleep 1
press
wait_for 1800 grep -q 'the booth cannot scan' /tmp/daemon.log
check daemon-reports-missing-camera $?
grep 'the booth cannot scan' /tmp/daemon.log | head -1 | sed 's/^/  /'
echo vimc.1 > /sys/bus/platform/drivers/vimc/bind
udevadm settle --timeout=60
say "side camera bound again"
wait_for 900 grep -q 'the hardware is back' /tmp/daemon.log
check daemon-recovers $?
daemon_alive
check daemon-still-running $?
say "daemon exits: $(cat /tmp/daemon.exits 2> /dev/null | tr '\n' ' ')"

# ---- cameras that refuse the configuration (a size vimc does not give, an exposure lock it
# cannot make), then the configuration mended; SIGHUP applies each
reconfigure() {
  sed "s/^cameras: .*/cameras: {backend: libcamera, $1}/" /tmp/booth.yaml > /tmp/booth.new
  mv /tmp/booth.new /tmp/booth.yaml
  kill -HUP "$(cat /tmp/daemon.pid)"
}
cp /tmp/booth.yaml /tmp/booth.orig
reconfigure 'width: 640, height: 480, lock_exposure: false'
wait_for 900 grep -q 'cannot scan: front camera .*refuses 640x480-RGB888 (it would deliver 636x480' /tmp/daemon.log
check daemon-reports-refused-size $?
grep 'refuses 640x480' /tmp/daemon.log | head -1 | sed 's/^/  /'
wait_for 50 sh -c "[ \"\$(cat $SYS/sim_gpio3/value)\$(cat $SYS/sim_gpio5/value)\" = 01 ]"
check daemon-led-error-refused $?
reconfigure 'width: 636, height: 480, lock_exposure: true'
wait_for 900 grep -q 'cannot scan: front camera .*refuses to lock its exposure' /tmp/daemon.log
check daemon-reports-refused-control $?
grep 'refuses to lock' /tmp/daemon.log | head -1 | sed 's/^/  /'
cp /tmp/booth.orig /tmp/booth.yaml
kill -HUP "$(cat /tmp/daemon.pid)"
wait_for 900 sh -c "[ \$(grep -c 'the hardware is back' /tmp/daemon.log) -ge 2 ]"
check daemon-recovers-from-refusal $?
wait_for 300 sh -c "[ \"\$(cat $SYS/sim_gpio3/value)\$(cat $SYS/sim_gpio5/value)\" = 10 ]"
check daemon-led-ready-again $?
daemon_alive
check daemon-running-after-refusals $?

kill -TERM "$(cat /tmp/daemon.pid)"
wait $supervisor
check daemon-stops-cleanly $?
grep -vE '^\[' /tmp/daemon.log | tail -25 | sed 's/^/  daemon: /'
echo "HIL-DONE"
sync
poweroff -f
