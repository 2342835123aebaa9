#!/usr/bin/env bash
# The Debian packages as CPack builds them from this build tree: each holds its programs,
# each its unit, its configuration (a conffile) and its maintainer scripts, and
# dpkg-shlibdeps found their library dependencies.
# Usage: package_contents.sh BUILD_DIR WORKDIR
set -u
build=$1 work=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"
cpack --config "$build/CPackConfig.cmake" -B "$work" > "$work/cpack.txt" 2>&1 ||
  { cat "$work/cpack.txt"; fail "cpack failed"; }
appliance=$(ls "$work"/bodybooth-appliance_*.deb 2> /dev/null | head -1)
host=$(ls "$work"/bodybooth-host_*.deb 2> /dev/null | head -1)
[ -n "$appliance" ] || fail "no bodybooth-appliance package"
[ -n "$host" ] || fail "no bodybooth-host package"
dpkg-deb -c "$appliance" > "$work/appliance.txt"
for f in ./usr/sbin/bodyboothd ./usr/bin/bodybooth-appliance ./usr/lib/systemd/system/bodyboothd.service \
         ./usr/lib/systemd/system/bodybooth-screen.service ./usr/share/bodybooth/screen/index.html \
         ./usr/share/bodybooth/screen/poses/joint.svg ./etc/bodybooth/bodyboothd.yaml; do
  grep -q " $f\$" "$work/appliance.txt" || fail "$f is not in $(basename "$appliance")"
done
dpkg-deb -c "$host" > "$work/host.txt"
for f in ./usr/bin/bodybooth-host ./usr/bin/bodybooth-certs ./usr/lib/systemd/system/bodybooth-host.service \
         ./usr/share/bodybooth/web/index.html ./usr/share/bodybooth/web/console.js \
         ./usr/share/bodybooth/web/vendor/three/build/three.module.js \
         ./etc/bodybooth/host.yaml; do
  grep -q " $f\$" "$work/host.txt" || fail "$f is not in $(basename "$host")"
done
dpkg-deb -e "$host" "$work/host-control"
grep -qx /etc/bodybooth/host.yaml "$work/host-control/conffiles" || fail "host.yaml is not a conffile"
sh -n "$work/host-control/postinst" || fail "the host's postinst does not parse"
dpkg-deb -I "$appliance" > "$work/appliance-info.txt"
grep -q "Depends:.*libopencv-imgproc" "$work/appliance-info.txt" || fail "no library dependencies"
grep -q "Depends:.*adduser" "$work/appliance-info.txt" || fail "adduser is not a dependency"
dpkg-deb --ctrl-tarfile "$appliance" | tar -t > "$work/control.txt"
for f in conffiles postinst prerm postrm; do
  grep -q "^./$f$" "$work/control.txt" || fail "no $f in the control files"
done
dpkg-deb -e "$appliance" "$work/control"
grep -qx /etc/bodybooth/bodyboothd.yaml "$work/control/conffiles" || fail "the configuration is not a conffile"
sh -n "$work/control/postinst" || fail "postinst does not parse"
echo "packages: $(basename "$appliance") $(basename "$host")"
