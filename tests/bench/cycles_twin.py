# The benchmark scene (tests/bench/bench_scene.yaml) for Blender's Cycles, to compare
# Spindle's path integrator with it (tests/bench/bench_path.sh). The meshes of each frame
# are Spindle's own, placed (`spindle export-mesh SCENE --frame F --ground-size S`); the
# camera, light, sky and materials are set up here as the scene file has them.
#   blender --background --factory-startup --python cycles_twin.py -- \
#     --obj-pattern DIR/frame_%d.obj --frames 1,2,3 --samples 16 --bounces 2 \
#     --size 640 360 --threads 2 --out DIR/cycles_%04d.exr --json times.json [--seed N]
#     [--materials twin|glass-gold|coated]
# --materials: `twin` (the default) is the first materials' model as tests/bench/bench_path.sh
# compares it; `glass-gold` and `coated` are tests/bench/bench_materials.sh's OpenPBR
# scenes in Principled BSDF terms (OPENPBR below).
import json
import math
import sys
import time

import bpy
from mathutils import Vector

args = sys.argv[sys.argv.index("--") + 1:]


def arg(name, count=1, default=None):
    if name not in args:
        return default
    i = args.index(name)
    values = args[i + 1:i + 1 + count]
    return values[0] if count == 1 else values


obj_pattern = arg("--obj-pattern")
frames = [int(f) for f in arg("--frames").split(",")]
samples = int(arg("--samples", default="16"))
bounces = int(arg("--bounces", default="2"))
width, height = (int(v) for v in arg("--size", 2, ["640", "360"]))
threads = int(arg("--threads", default="2"))
out_pattern = arg("--out")
json_path = arg("--json")
seed = int(arg("--seed", default="0"))
materials_mode = arg("--materials", default="twin")

# bench_scene.yaml, as Cycles sees it.
CAMERA = {"position": (11, -15, 9), "look_at": (-1.2, 0, 2.6), "fov": 35}
LIGHT = {"position": (6, -4, 14), "intensity": 500}
SKY = {"top": (0.35, 0.5, 0.8), "bottom": (0.8, 0.85, 0.9)}
# Material name: (specular weight, roughness); the colours come from the MTL file.
GLOSS = {"clay": (0.2, 0.4), "glaze": (0.6, 0.15)}

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.engine = "CYCLES"
cycles = scene.cycles
cycles.device = "CPU"
cycles.samples = samples
cycles.seed = seed
cycles.use_adaptive_sampling = False
cycles.use_denoising = False
cycles.max_bounces = bounces
cycles.diffuse_bounces = bounces
cycles.glossy_bounces = bounces
cycles.transmission_bounces = bounces
cycles.volume_bounces = 0
cycles.transparent_max_bounces = 0
cycles.sample_clamp_direct = 0
cycles.sample_clamp_indirect = 0  # Spindle's render.clamp is off too
cycles.blur_glossy = 0  # "Filter Glossy" (1 by default) blurs caustics: Spindle has no such filter
scene.render.threads_mode = "FIXED"
scene.render.threads = threads
scene.render.resolution_x, scene.render.resolution_y = width, height
scene.render.resolution_percentage = 100
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.view_settings.view_transform = "Standard"

camera_data = bpy.data.cameras.new("camera")
camera_data.sensor_fit = "VERTICAL"
camera_data.lens_unit = "FOV"
camera_data.angle = math.radians(CAMERA["fov"])
camera = bpy.data.objects.new("camera", camera_data)
camera.location = CAMERA["position"]
camera.rotation_mode = "QUATERNION"
camera.rotation_quaternion = (Vector(CAMERA["look_at"]) - Vector(CAMERA["position"])).to_track_quat("-Z", "Y")
scene.collection.objects.link(camera)
scene.camera = camera

# A point light of intensity I (W/sr) is a Blender point light of 4πI watts.
light_data = bpy.data.lights.new("light", type="POINT")
light_data.energy = 4 * math.pi * LIGHT["intensity"]
light_data.shadow_soft_size = 0
light = bpy.data.objects.new("light", light_data)
light.location = LIGHT["position"]
scene.collection.objects.link(light)

# The sky: bottom at and below the horizon, blending linearly to top at the zenith.
world = bpy.data.worlds.new("sky")
world.use_nodes = True
nodes, links = world.node_tree.nodes, world.node_tree.links
coords = nodes.new("ShaderNodeTexCoord")
split = nodes.new("ShaderNodeSeparateXYZ")
ramp = nodes.new("ShaderNodeMapRange")
ramp.clamp = True
mix = nodes.new("ShaderNodeMixRGB")
mix.inputs[1].default_value = (*SKY["bottom"], 1)
mix.inputs[2].default_value = (*SKY["top"], 1)
links.new(coords.outputs["Generated"], split.inputs[0])
links.new(split.outputs["Z"], ramp.inputs["Value"])
links.new(ramp.outputs["Result"], mix.inputs["Fac"])
links.new(mix.outputs["Color"], nodes["Background"].inputs["Color"])
# Cycles importance-samples the sky through a map it builds per frame (1.5 s here at its
# default 1024²); the gradient is smooth, and 256² samples it as well.
world.cycles.sampling_method = "MANUAL"
world.cycles.sample_map_resolution = 256
scene.world = world



def twin_material(material):
    """Spindle's BSDF under `path` in Cycles' nodes: (1 - s) diffuse of the colour plus s
    of a white glossy lobe of the same roughness (Spindle's Blinn-Phong exponent comes
    from alpha = roughness², as GGX's does). The importer's Principled BSDF gives way."""
    tree = material.node_tree
    colour = tree.nodes["Principled BSDF"].inputs["Base Color"].default_value[:]
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = colour
    spec, rough = GLOSS.get(material.name.split(".")[0], (0.0, 1.0))
    if spec == 0:
        tree.links.new(diffuse.outputs["BSDF"], out.inputs["Surface"])
        return
    glossy = tree.nodes.new("ShaderNodeBsdfGlossy")
    glossy.distribution = "GGX"
    glossy.inputs["Color"].default_value = (1, 1, 1, 1)
    glossy.inputs["Roughness"].default_value = rough
    mix = tree.nodes.new("ShaderNodeMixShader")
    mix.inputs["Fac"].default_value = spec
    tree.links.new(diffuse.outputs["BSDF"], mix.inputs[1])
    tree.links.new(glossy.outputs["BSDF"], mix.inputs[2])
    tree.links.new(mix.outputs["Shader"], out.inputs["Surface"])


# tests/bench/bench_materials.sh's OpenPBR materials as Blender 3.4's Principled BSDF has
# them: base colour, metallic, roughness (both take α = roughness²), IOR, transmission,
# clearcoat. Where the models differ: Principled's metal Fresnel is Schlick's from the
# base colour with no F82 tint (the gold's specular_color is left out), its clearcoat is
# a fixed IOR 1.5 white layer (OpenPBR's coat_ior 1.5 here), its dielectric specular 0.5
# is F0 = 4% (IOR 1.5); Cycles' multiscatter GGX is a random walk, Spindle's compensation
# Turquin's scaling.
OPENPBR = {
    "glass-gold": {
        "clay": {"Base Color": (1, 1, 1, 1), "Transmission": 1.0, "Roughness": 0.0, "IOR": 1.5},
        "glaze": {"Base Color": (1.0, 0.77, 0.34, 1), "Metallic": 1.0, "Roughness": 0.25},
    },
    "coated": {
        "clay": {"Base Color": (0.8, 0.75, 0.7, 1), "Roughness": 0.5, "Clearcoat": 1.0, "Clearcoat Roughness": 0.05},
        "glaze": {"Base Color": (0.2, 0.35, 0.7, 1), "Roughness": 0.4, "Clearcoat": 1.0, "Clearcoat Roughness": 0.05},
    },
}


def openpbr_material(material, mode):
    """The OpenPBR scene's material in Principled BSDF terms; the floor stays Lambert."""
    tree = material.node_tree
    name = material.name.split(".")[0]
    if name not in OPENPBR[mode]:
        return twin_material(material)
    tree.nodes.clear()
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    bsdf = tree.nodes.new("ShaderNodeBsdfPrincipled")
    bsdf.distribution = "MULTI_GGX"
    for key, value in OPENPBR[mode][name].items():
        bsdf.inputs[key].default_value = value
    tree.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])


times = []
for frame in frames:
    before = set(bpy.data.objects)
    # Spindle's world coordinates (z up) as they are.
    bpy.ops.wm.obj_import(filepath=obj_pattern % frame, forward_axis="Y", up_axis="Z")
    imported = [o for o in bpy.data.objects if o not in before]
    for o in imported:
        for slot in o.material_slots:
            if materials_mode == "twin":
                twin_material(slot.material)
            else:
                openpbr_material(slot.material, materials_mode)
    scene.frame_set(frame)
    scene.render.filepath = out_pattern % frame
    start = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    times.append(time.perf_counter() - start)
    for o in imported:
        bpy.data.objects.remove(o, do_unlink=True)

with open(json_path, "w") as f:
    json.dump({"frames": frames, "seconds": times}, f)
