#!/usr/bin/env bash
# A batch as a lab runs it: two copies of a good scan and one broken one, two jobs. The
# broken scan is reported by name and reason, the others still get their models, and the
# exit status says that not all succeeded.
# Usage: reconstruct_batch.sh BODYBOOTH_HOST SCANDIR CAMERAS WORKDIR
set -u
host=$1 scan=$2 cameras=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
cp -r "$scan" "$work/a" && cp -r "$scan" "$work/b" && cp -r "$scan" "$work/broken"
sed -i 's/"skullbase"/"skull_base_renamed"/' "$work/broken/manifest.json"
"$host" reconstruct "$work/a" "$work/broken" "$work/b" --cameras "$cameras" --jobs 2 \
  > "$work/out.txt" 2> "$work/err.txt"
status=$?
cat "$work/out.txt"
fail() { echo "FAIL: $*" >&2; exit 1; }
[ "$status" -eq 1 ] || fail "exit status $status, expected 1"
grep -q "^FAILED $work/broken: front view: no joint \"skullbase\"" "$work/out.txt" ||
  fail "the broken scan is not reported with its reason"
grep -q "^3 scans: 2 reconstructed, 1 failed" "$work/out.txt" || fail "no summary line"
for d in a b; do
  [ -s "$work/$d/model.wrl" ] || fail "$d has no model"
  [ -s "$work/$d/measurements.json" ] || fail "$d has no measurements"
done
[ ! -e "$work/broken/model.wrl" ] || fail "the broken scan has a model"
echo "batch behaves"
