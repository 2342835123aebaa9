#!/usr/bin/env bash
# Builds an arm64 Debian 12 sysroot for cross-compiling the appliance, reproducibly from
# Debian's own packages: debootstrap resolves and downloads the appliance's -dev packages
# for arm64 (--foreign: nothing runs), every .deb is unpacked with dpkg-deb, the
# update-alternatives links that linking needs are made, and absolute symlinks are
# rewritten as relative ones (the cross linker would follow them into the host's /lib).
# The host never gets a foreign dpkg architecture: arm64 OpenCV cannot be co-installed.
#
#   tests/arm64/make-sysroot.sh SYSROOT     (as root, or with sudo available)
set -euo pipefail
sysroot=${1:?usage: make-sysroot.sh SYSROOT}
cache=${ARM64_DEB_CACHE:-/var/cache/bodybooth/arm64-debs}
suite=bookworm
packages=libopencv-dev,libjpeg-dev,libeigen3-dev,nlohmann-json3-dev,libcli11-dev,libgtest-dev,libgmock-dev,libyaml-cpp-dev,libsystemd-dev,libprotobuf-dev,libboost-dev,libssl-dev,libgpiod-dev,libcamera-dev,libsqlite3-dev,pkg-config

say() { printf '[%(%H:%M:%S)T] make-sysroot: %s\n' -1 "$*" >&2; }
sudo=""; [ "$(id -u)" -eq 0 ] || sudo=sudo

# The Debian mirror this machine already uses for $suite main (deb822 or one-line sources).
mirror=$(
  { for f in /etc/apt/sources.list.d/*.sources; do [ -f "$f" ] && cat "$f" && echo; done; } |
    awk -v s="$suite" 'BEGIN { RS = ""; FS = "\n" }
      { u = ""; ok = 0; m = 0
        for (i = 1; i <= NF; i++) {
          if ($i ~ /^URIs:/) { u = $i; sub(/^URIs:[ \t]*/, "", u); sub(/ .*/, "", u) }
          if ($i ~ /^Suites:/ && (" " $i " ") ~ (" " s " ")) ok = 1
          if ($i ~ /^Components:/ && $i ~ /(^| )main( |$)/) m = 1 }
        if (u != "" && ok && m) { print u; exit } }'
)
if [ -z "$mirror" ]; then
  mirror=$(sed -e 's/#.*//' -e 's/\[[^]]*\]//' /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null |
    awk -v s="$suite" '$1 == "deb" && $3 == s { print $2; exit }')
fi
[ -n "$mirror" ] || { echo "make-sysroot: no Debian mirror for $suite main in /etc/apt" >&2; exit 1; }
say "mirror $mirror"

case "$(realpath -m "$sysroot")" in / | /usr | /tmp | /var | /home | /root) echo "refusing $sysroot" >&2; exit 1 ;; esac
$sudo rm -rf --one-file-system "$sysroot"
$sudo mkdir -p "$sysroot" "$cache"
say "debootstrap --foreign (resolve and download)"
$sudo debootstrap --arch=arm64 --variant=minbase --foreign --cache-dir="$cache" \
  --include="$packages" "$suite" "$sysroot" "$mirror" > /dev/null
say "unpacking $(wc -l < "$sysroot/debootstrap/debpaths") packages"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
: > "$work/alternatives"
while read -r _ deb; do
  dpkg-deb --fsys-tarfile "$sysroot$deb" | $sudo tar -C "$sysroot" --keep-directory-symlink -xf -
  # Literal `update-alternatives --install LINK NAME PATH PRIORITY` lines of the postinst.
  if dpkg-deb --ctrl-tarfile "$sysroot$deb" | tar -C "$work" -xf - ./postinst 2> /dev/null; then
    sed -e ':a' -e '/\\$/N; s/\\\n//; ta' "$work/postinst" |
      grep -o 'update-alternatives --install [^$;&|]*' |
      awk 'NF >= 6 && $6 ~ /^[0-9]+$/ { print $6, $3, $4, $5 }' >> "$work/alternatives" || true
    rm -f "$work/postinst"
  fi
done < "$sysroot/debootstrap/debpaths"
sort -k3,3 -k1,1nr "$work/alternatives" | awk '!seen[$3]++' |
  while read -r _ link _ path; do
    if [ -e "$sysroot$path" ] && [ ! -e "$sysroot$link" ]; then
      $sudo mkdir -p "$(dirname "$sysroot$link")"
      $sudo ln -s "$(realpath -m --relative-to="$(dirname "$sysroot$link")" "$sysroot$path")" "$sysroot$link"
    fi
  done
n=0
while IFS= read -r -d '' link; do
  target=$(readlink "$link")
  case "$target" in /*) ;; *) continue ;; esac
  $sudo ln -snf "$(realpath -m --relative-to="$(dirname "$link")" "$sysroot$target")" "$link"
  n=$((n + 1))
done < <(find "$sysroot" -xdev -type l -print0)
say "rewrote $n absolute symlinks"
$sudo rm -rf "$sysroot"/usr/share/doc/* "$sysroot"/usr/share/man/* "$sysroot"/var/cache/apt/archives/*.deb
# What it was made from, for the record.
(cd "$sysroot/debootstrap" 2> /dev/null && awk '{ print $1 }' debpaths) | sort > "$work/list" || true
$sudo cp "$work/list" "$sysroot/bodybooth-packages.txt" 2> /dev/null || true
say "done: $(du -sh "$sysroot" | cut -f1) in $sysroot"
