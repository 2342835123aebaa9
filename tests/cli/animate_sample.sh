#!/usr/bin/env bash
# The sample's tracked angles drive its model: the animated VRML is read by an independent
# VRML97 reader (view3dscene's tovrmlx3d, which exits 0 even on errors: its stderr must be
# empty), has one interpolator and two ROUTEs per arm joint, a posed overlay per frame, DEF-named
# viewpoints, and untinted textures beside it. animation.glb passes Khronos' glTF-Validator
# and animates the six arm joints over the frames' times; three.js in Chromium plays it.
# Usage: animate_sample.sh BODYBOOTH_HOST SCANDIR CAMERAS ANGLES FRAMES WORKDIR
set -u
host=$1 scan=$2 cameras=$3 angles=$4 frames=$5 work=$6
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work"
"$host" animate --scan "$scan" --cameras "$cameras" --angles "$angles" --video "$frames" \
  --out "$work" || fail "animate exited with $?"
wrl="$work/animation.wrl"
[ -s "$wrl" ] || fail "no $wrl"
tovrmlx3d "$wrl" --encoding classic > /dev/null 2> "$work/reader.txt" || fail "tovrmlx3d failed"
[ ! -s "$work/reader.txt" ] || { cat "$work/reader.txt"; fail "tovrmlx3d complained"; }
[ "$(grep -c 'OrientationInterpolator {' "$wrl")" -eq 6 ] || fail "not 6 interpolators"
[ "$(grep -c '^ROUTE ' "$wrl")" -eq 12 ] || fail "not 12 ROUTEs"
[ "$(ls "$work/posed" | wc -l)" -eq "$(ls "$frames" | wc -l)" ] || fail "not one overlay per frame"
# The textures are beside the animation, named relative to it: the directory moved elsewhere
# still has every one.
grep -q '^DEF front Viewpoint' "$wrl" && grep -q '^DEF side Viewpoint' "$wrl" ||
  fail "the viewpoints have no DEF names"
moved="$work.moved"
rm -rf "$moved" && cp -r "$work" "$moved"
urls=$(grep -o 'ImageTexture { url "[^"]*"' "$moved/animation.wrl" | sed 's/.*url "\(.*\)"/\1/')
[ -n "$urls" ] || fail "no textures in the animation"
for u in $urls; do
  case "$u" in */*) fail "texture url $u is not a file beside the animation" ;; esac
  [ -s "$moved/$u" ] || fail "texture $u is not beside the moved animation"
done
if grep -B1 'ImageTexture' "$wrl" | grep -q 'diffuseColor 0.80'; then fail "a texture is tinted"; fi
rm -rf "$moved"
glb="$work/animation.glb"
node "$(dirname "$0")/../clients/validate_gltf.mjs" "$glb" || fail "glTF-Validator rejects $glb"
summary=$(node -e '
  const b = require("fs").readFileSync(process.argv[1]);
  const doc = JSON.parse(b.subarray(20, 20 + b.readUInt32LE(12)).toString());
  const a = doc.animations[0];
  const t = doc.accessors[a.samplers[0].input];
  console.log(a.channels.length, t.count, t.max[0].toFixed(2), doc.skins[0].joints.length);
' "$glb") || fail "cannot read $glb"
n=$(ls "$frames" | wc -l)
last=$(awk -v n="$n" 'BEGIN { printf "%.2f", (n - 1) / 25 }')
[ "$summary" = "6 $n $last 16" ] ||
  fail "animation.glb: channels, keys, last time, joints are \"$summary\", expected \"6 $n $last 16\""
# three.js plays it in Chromium: the arms are elsewhere at 0.8 s (frame 20) than at 0.
renders=$(node "$(dirname "$0")/../clients/render_gltf.mjs" --glb "$glb" --cameras "$cameras" \
  --camera front --silhouette --scale 0.5 --time 0 --time 0.8 --out "$work/three") ||
  fail "three.js could not render $glb"
echo "$renders"
changed=$(echo "$renders" | tail -1 | sed 's/.*"changed":\([0-9.]*\).*/\1/')
awk -v c="$changed" 'BEGIN { exit !(c > 0.05) }' ||
  fail "three.js shows the body hardly moved between 0 and 0.8 s (changed $changed)"
echo "animation behaves"
