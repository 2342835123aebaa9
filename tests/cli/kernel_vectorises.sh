#!/usr/bin/env bash
# Checks that GCC vectorises the first loop of a function: compiles SOURCE exactly as the
# build does (its compile_commands.json entry) with -fopt-info-vec-optimized and looks for
# the loop's line in the report. The segmentation kernel's speed depends on it, and a
# harmless-looking change (a select between two boolean masks) once made it scalar, 5×
# slower, with every test still passing.
#
# Usage: kernel_vectorises.sh BUILD_DIR SOURCE FUNCTION [PATTERN]
#   PATTERN: what the report must say of the loop (default "loop vectorized")
set -euo pipefail
build=$1 source=$2 function=$3 pattern=${4:-loop vectorized}
fail() { echo "FAIL: $*" >&2; exit 1; }
command=$(python3 - "$build/compile_commands.json" "$source" << 'PY'
import json, shlex, sys
for entry in json.load(open(sys.argv[1])):
    if entry["file"] == sys.argv[2]:
        args = shlex.split(entry["command"])
        out, skip = [], False
        for a in args:
            if skip:
                skip = False
                continue
            if a in ("-o", "-MT", "-MF"):
                skip = True
                continue
            if a == "-MD":
                continue
            out.append(a)
        print(" ".join(shlex.quote(a) for a in out + ["-o", "/dev/null", "-fopt-info-vec-optimized"]))
        break
PY
)
[ -n "$command" ] || fail "$source is not in $build/compile_commands.json"
start=$(grep -n "^[^/]*[ *]$function(" "$source" | head -1 | cut -d: -f1)
[ -n "$start" ] || fail "no function $function in $source"
loop=$(awk -v s="$start" 'NR > s && /for \(/ { print NR; exit }' "$source")
[ -n "$loop" ] || fail "no loop in $function"
report=$(cd "$build" && eval "$command" 2>&1) || fail "the compiler failed: $report"
echo "$report" | grep -q "$(basename "$source"):$loop:[0-9]*: optimized: $pattern" ||
  fail "$function's loop ($source:$loop) is not reported as \"$pattern\": $(echo "$report" | grep ":$loop:" || echo "nothing")"
echo "$function: $(echo "$report" | grep ":$loop:" | sed 's/.*optimized: //' | sort -u | tr '\n' ';')"
