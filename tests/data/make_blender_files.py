"""Make the glTF files that Blender itself exported, and what Blender shows for them, for tests/test_gltf_blender.py.

Run with Blender's Python module (``pip install bpy``: Python 3.11 only, ~370 MB, so not in CI)::

    python tests/data/make_blender_files.py            # writes tests/data/blender_arm.glb + blender_arm_poses.npz
    python tests/data/make_blender_files.py --character path/to/character.glb OUT_DIR
        # round trip of a file written by tpskin.write_gltf: Blender imports it, plays it, exports it again;
        # OUT_DIR gets blender_<name>.glb + blender_<name>_poses.npz (too big to ship; compare them on demand)

The arm is built here with bpy (no file from elsewhere): a capped tube of 24 rings, an armature of three bones
(upper arm, forearm, hand) under a rotated, scaled and moved parent empty, Blender's *automatic weights* (its bone
heat), limited to 4 influences and normalised so that Blender's deformation is exactly what glTF can carry, and a
36-frame clip bending the elbow to 150 degrees. The ``.npz`` holds, in glTF's axes (+Y up), Blender's evaluated
(deformed) vertices in world space at a few frames, the rest vertices, and the frames' times in the file's clip
(Blender's exporter puts frame f at f / fps seconds).
"""

import argparse
import math
from pathlib import Path

import bpy
import numpy as np

HERE = Path(__file__).resolve().parent
FPS = 24
FRAMES = (1, 7, 12, 19, 24, 30, 36)


def blender_to_gltf(points):
    """Blender is +Z up, glTF +Y up: (x, y, z) -> (x, z, -y), as Blender's exporter does."""
    points = np.asarray(points, dtype=float)
    return np.column_stack([points[:, 0], points[:, 2], -points[:, 1]])


def world_vertices(obj, evaluated=True):
    if evaluated:
        depsgraph = bpy.context.evaluated_depsgraph_get()
        obj = obj.evaluated_get(depsgraph)
    mesh = obj.to_mesh()
    local = np.array([v.co[:] for v in mesh.vertices])
    matrix = np.array(obj.matrix_world)
    obj.to_mesh_clear()
    return local @ matrix[:3, :3].T + matrix[:3, 3]


def tube(rings=24, sides=16, length=1.2, radius=0.1):
    z = np.linspace(0.0, length, rings)
    angle = np.linspace(0.0, 2 * math.pi, sides, endpoint=False)
    verts = [(radius * math.cos(a), radius * math.sin(a), h) for h in z for a in angle]
    faces = []
    for r in range(rings - 1):
        for s in range(sides):
            a, b = r * sides + s, r * sides + (s + 1) % sides
            faces.append((a, b, b + sides, a + sides))
    faces.append(tuple(reversed(range(sides))))
    faces.append(tuple((rings - 1) * sides + s for s in range(sides)))
    return verts, faces


def make_arm():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = FPS
    scene.frame_start, scene.frame_end = FRAMES[0], FRAMES[-1]

    verts, faces = tube()
    mesh = bpy.data.meshes.new("arm")
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    skin = bpy.data.objects.new("arm", mesh)
    scene.collection.objects.link(skin)

    armature = bpy.data.armatures.new("rig")
    rig = bpy.data.objects.new("rig", armature)
    scene.collection.objects.link(rig)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    parent = None
    for name, (z0, z1) in {"upper": (0.0, 0.4), "fore": (0.4, 0.8), "hand": (0.8, 1.2)}.items():
        bone = armature.edit_bones.new(name)
        bone.head, bone.tail = (0.0, 0.0, z0), (0.0, 0.0, z1)
        if parent is not None:
            bone.parent, bone.use_connect = parent, True
        parent = bone
    bpy.ops.object.mode_set(mode="OBJECT")

    # the automatic (bone heat) weights, then at most 4 influences summing to 1: what glTF carries
    bpy.ops.object.select_all(action="DESELECT")
    skin.select_set(True)
    rig.select_set(True)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.parent_set(type="ARMATURE_AUTO")
    bpy.ops.object.select_all(action="DESELECT")
    skin.select_set(True)
    bpy.context.view_layer.objects.active = skin
    bpy.ops.object.vertex_group_limit_total(group_select_mode="ALL", limit=4)
    bpy.ops.object.vertex_group_normalize_all(group_select_mode="ALL", lock_active=False)

    # a node above the skeleton: rotated, scaled, moved
    empty = bpy.data.objects.new("stand", None)
    scene.collection.objects.link(empty)
    rig.parent = empty
    empty.location = (0.3, -0.2, 0.5)
    empty.rotation_euler = (0.2, 0.0, 0.7)
    empty.scale = (1.25, 1.25, 1.25)

    poses = rig.pose.bones
    keys = {  # frame: (upper, fore, hand) rotations about the bone's own X axis (degrees) and a twist
        1: (0.0, 0.0, 0.0),
        12: (20.0, 90.0, 10.0),
        24: (35.0, 150.0, -30.0),
        36: (10.0, 60.0, 45.0),
    }
    for frame, angles in keys.items():
        for bone, degrees in zip(("upper", "fore", "hand"), angles, strict=True):
            pb = poses[bone]
            pb.rotation_mode = "QUATERNION"
            axis = (0.0, 1.0, 0.0) if bone == "hand" else (1.0, 0.0, 0.0)
            half = math.radians(degrees) / 2
            pb.rotation_quaternion = (math.cos(half), *(math.sin(half) * a for a in axis))
            pb.keyframe_insert("rotation_quaternion", frame=frame)
    return skin


def export(glb):
    """Blender's glTF exporter with its defaults (+Y up, every action sampled), no materials."""
    bpy.ops.object.select_all(action="SELECT")
    bpy.ops.export_scene.gltf(
        filepath=str(glb),
        export_format="GLB",
        export_animations=True,
        export_skins=True,
        export_yup=True,
        export_materials="NONE",
    )


def record(skin, glb, npz):
    scene = bpy.context.scene
    export(glb)
    scene.frame_set(scene.frame_start)
    rest = blender_to_gltf(world_vertices(skin, evaluated=False))
    posed = []
    for frame in FRAMES:
        scene.frame_set(frame)
        posed.append(blender_to_gltf(world_vertices(skin)))
    np.savez_compressed(
        npz,
        rest=rest.astype(np.float32),
        posed=np.array(posed, dtype=np.float32),
        seconds=np.array([f / FPS for f in FRAMES]),  # Blender's exporter writes frame f at f / fps
        blender=np.array(bpy.app.version_string),
    )
    print(f"wrote {glb} ({glb.stat().st_size} bytes) and {npz}")


def round_trip(path, out):
    """Import a file, play each of its actions in Blender, export it again (every action, sampled)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = FPS
    bpy.ops.import_scene.gltf(filepath=str(path))
    skins = [o for o in scene.objects if o.type == "MESH" and o.find_armature()]
    if len(skins) != 1:
        raise SystemExit(f"expected one skinned mesh in {path}, found {len(skins)}")
    skin = skins[0]
    rig = skin.find_armature()
    name = Path(path).stem
    glb = out / f"blender_{name}.glb"
    export(glb)
    record = {"rest": blender_to_gltf(world_vertices(skin, evaluated=False)).astype(np.float32)}
    data = rig.animation_data
    for track in data.nla_tracks:
        track.mute = True
    for action in bpy.data.actions:
        for bone in (
            rig.pose.bones
        ):  # a channel an action does not key must not keep the last action's value
            bone.location, bone.scale = (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)
            bone.rotation_quaternion, bone.rotation_euler = (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        data.action = action
        if action.slots:
            data.action_slot = action.slots[0]
        start, end = (int(round(f)) for f in action.frame_range)
        end = int(math.floor(action.frame_range[1]))  # the exporter samples whole frames up to here
        frames = np.unique(np.linspace(start, end, 7).round().astype(int))
        posed = []
        for frame in frames:
            scene.frame_set(int(frame))
            posed.append(blender_to_gltf(world_vertices(skin)))
        record[f"posed/{action.name}"] = np.array(posed, dtype=np.float32)
        record[f"seconds/{action.name}"] = frames / FPS
    np.savez_compressed(out / f"blender_{name}_poses.npz", **record)
    print(f"wrote {glb} and its poses for {len(bpy.data.actions)} actions")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--character", type=Path, help="a .glb written by tpskin.write_gltf to round-trip"
    )
    parser.add_argument("out", type=Path, nargs="?", default=HERE)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    if args.character:
        round_trip(args.character, args.out)
    else:
        record(make_arm(), args.out / "blender_arm.glb", args.out / "blender_arm_poses.npz")
