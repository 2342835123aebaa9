# Blender (background mode) imports a model.glb and an animation.glb with its own glTF
# importer, reports what it made of them as one JSON line, and renders the animation at its
# first frame and at the frame where the body reaches highest (Cycles on the CPU, a
# transparent background, a camera in front of the body) to PREFIX_rest.png and
# PREFIX_posed.png, with the rendered body's top row in each.
#
# blender -b --factory-startup --python blender_check.py -- MODEL.glb ANIMATION.glb PREFIX
import json
import sys

import bpy
import numpy
from mathutils import Vector

# Debian 12's Blender 3.4 importer still says numpy.bool, which Debian 12's numpy 1.24 no
# longer has (it was an alias of bool): the alias is put back for the importer.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

model, animation, prefix = sys.argv[sys.argv.index("--") + 1:]


def load(path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)
    armatures = [o for o in bpy.data.objects if o.type == "ARMATURE"]
    meshes = [o for o in bpy.data.objects if o.type == "MESH"]
    skinned = [m for m in meshes
               if any(mod.type == "ARMATURE" and mod.object in armatures for mod in m.modifiers)]
    return armatures, meshes, skinned


def top(mesh):
    """The highest point of the evaluated (posed) mesh, in world metres (Blender: Z up)."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = mesh.evaluated_get(depsgraph)
    data = evaluated.to_mesh()
    z = max((evaluated.matrix_world @ v.co).z for v in data.vertices)
    evaluated.to_mesh_clear()
    return z


report = {}
armatures, meshes, skinned = load(model)
report["model"] = {
    "armatures": len(armatures),
    "meshes": len(meshes),
    "skinned_meshes": len(skinned),
    "bones": sorted(b.name for b in armatures[0].data.bones) if armatures else [],
    "vertex_groups": len(skinned[0].vertex_groups) if skinned else 0,
    "materials_with_texture": sum(
        1 for m in bpy.data.materials if m.node_tree and
        any(n.type == "TEX_IMAGE" and n.image for n in m.node_tree.nodes)),
}

armatures, meshes, skinned = load(animation)
scene = bpy.context.scene
actions = list(bpy.data.actions)
report["animation"] = {"armatures": len(armatures), "skinned_meshes": len(skinned),
                       "actions": len(actions)}
if armatures and skinned and actions:
    body = skinned[0]
    first, last = (int(f) for f in actions[0].frame_range)
    scene.frame_set(first)
    rest_top = top(body)
    # The frame where the body reaches highest: the arms raised.
    best, best_top = first, rest_top
    for f in range(first, last + 1):
        scene.frame_set(f)
        z = top(body)
        if z > best_top:
            best, best_top = f, z
    report["animation"].update({"frames": [first, last], "top_m_first": round(rest_top, 3),
                                "highest_frame": best, "top_m_highest": round(best_top, 3)})
    # A camera 3.3 m in front of the body (glTF's +Z forward is Blender's -Y), at chest height.
    centre = sum((body.matrix_world @ Vector(c) for c in body.bound_box), Vector()) / 8
    camera = bpy.data.objects.new("front", bpy.data.cameras.new("front"))
    scene.collection.objects.link(camera)
    camera.location = (centre.x, centre.y - 6.0, 1.1)
    camera.rotation_euler = (1.5708, 0, 0)
    camera.data.lens = 50
    scene.camera = camera
    light = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    light.rotation_euler = (0.8, 0, 0.3)
    scene.collection.objects.link(light)
    world = bpy.data.worlds.new("world")
    world.color = (0.6, 0.6, 0.6)
    scene.world = world
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 8
    scene.cycles.use_denoising = False  # Debian builds Cycles without OpenImageDenoise
    scene.render.film_transparent = True
    scene.render.resolution_x, scene.render.resolution_y = 320, 400
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGBA"
    for name, frame in (("rest", first), ("posed", best)):
        scene.frame_set(frame)
        scene.render.filepath = f"{prefix}_{name}.png"
        bpy.ops.render.render(write_still=True)
        # The rendered body's highest image row (0 = the top), read back from the file.
        image = bpy.data.images.load(scene.render.filepath)
        w, h = image.size
        alpha = numpy.array(image.pixels[:]).reshape(h, w, 4)[:, :, 3]
        rows = numpy.nonzero(alpha.max(axis=1) > 0.5)[0]  # Blender's rows run bottom-up
        report["animation"][f"render_top_row_{name}"] = int(h - 1 - rows.max()) if len(rows) else -1
print("BODYBOOTH " + json.dumps(report))
