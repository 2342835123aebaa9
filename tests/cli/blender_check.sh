#!/usr/bin/env bash
# Blender imports the sample's model.glb and animation.glb with its own glTF importer: one
# armature with the 16 H-Anim joints as bones, one skinned mesh with a vertex group per joint
# and its texture, one action; the frame where the body reaches highest has the arms raised
# above the head, in the scene and in a render of it.
# Usage: blender_check.sh MODEL.glb ANIMATION.glb WORKDIR
set -u
model=$1 animation=$2 work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v blender > /dev/null || fail "blender is not installed (.ci/install-deps installs it)"
rm -rf "$work" && mkdir -p "$work"
blender -b --factory-startup --python "$(dirname "$0")/../clients/blender_check.py" -- \
  "$model" "$animation" "$work/render" > "$work/blender.log" 2>&1 ||
  { tail -20 "$work/blender.log"; fail "blender exited with $?"; }
line=$(grep '^BODYBOOTH ' "$work/blender.log" | sed 's/^BODYBOOTH //')
[ -n "$line" ] || { tail -20 "$work/blender.log"; fail "blender's check printed no report"; }
echo "$line"
python3 - "$line" <<'PY' || fail "Blender's reading of the models is not what they hold"
import json, sys
r = json.loads(sys.argv[1])
m, a = r["model"], r["animation"]
bones = ["HumanoidRoot", "l_ankle", "l_elbow", "l_hip", "l_knee", "l_shoulder", "l_wrist",
         "r_ankle", "r_elbow", "r_hip", "r_knee", "r_shoulder", "r_wrist", "sacroiliac",
         "skullbase", "vl5"]
checks = [
    (m["armatures"] == 1, "one armature"),
    (m["meshes"] == 1 and m["skinned_meshes"] == 1, "one skinned mesh"),
    (m["bones"] == bones, "the H-Anim joints as bones"),
    (m["vertex_groups"] == 16, "a vertex group per joint"),
    (m["materials_with_texture"] == 1, "one textured material"),
    (a["actions"] == 1 and a["skinned_meshes"] == 1, "one action on one skinned mesh"),
    (a["top_m_highest"] - a["top_m_first"] > 0.15, "the arms raised above the head"),
    (a["render_top_row_rest"] - a["render_top_row_posed"] > 10, "the render shows it"),
]
bad = [what for ok, what in checks if not ok]
for what in bad:
    print("not so:", what)
sys.exit(1 if bad else 0)
PY
echo "Blender reads the models"
