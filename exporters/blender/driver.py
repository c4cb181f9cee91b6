# shadecheck's fixed Blender driver (exporters/blender/driver.py).
#
# The same text for every scene: it reads scene *data* written by
# `shadecheck export blender` (format "shadecheck-blender/1") with Python's
# json module and never executes anything from it. Scene strings are kept only
# as custom properties; every Blender name is generated here (SC_*).
#
#   blender -b --factory-startup --disable-autoexec --python-exit-code 1 \
#       -P driver.py -- [--threads N] [--save-blend FILE] [--no-render] OUTDIR DATA.json...
#
# For each DATA.json (one or more scenes in one Blender process, so start-up is
# paid once) it builds the scene, renders the ambient term and each light on
# its own (Cycles picks one light at random per sample: docs/blender.md, "The
# mapping, fact by fact") into OUTDIR/<scene>/<term>.exr (32-bit float,
# scene-linear), and writes OUTDIR/<scene>/result.json with the Blender
# version and render times. The caller adds the term images.
#
# Facts the mapping rests on (docs/blender.md, "The mapping, fact by fact";
# the exporter computes the numbers):
#   point light, radius 0: pixel = Kd*P*C*cos/(4 pi^2 d^2)  -> energy 4 pi^2 Ip
#   sun, angle 0:          pixel = Kd*S*C*cos/pi            -> strength pi Ip
#   Light Falloff "Constant" = strength * d^2, "Linear" = strength * d
#   Emission seen by a camera ray: pixel = colour * strength
#   1 sample goes through the pixel centre; no bounces, no denoising.
import json
import math
import os
import sys
import time

import bpy

FORMAT = "shadecheck-blender/1"


def fail(message):
    sys.stderr.write("shadecheck driver: error: " + message + "\n")
    sys.stderr.flush()
    sys.exit(2)


def parse_args(argv):
    args = argv[argv.index("--") + 1:] if "--" in argv else []
    opts = {"threads": 0, "save_blend": "", "render": True, "out": "", "data": []}
    k = 0
    while k < len(args):
        a = args[k]
        if a == "--threads" and k + 1 < len(args):
            opts["threads"] = int(args[k + 1])
            k += 2
        elif a == "--save-blend" and k + 1 < len(args):
            opts["save_blend"] = args[k + 1]
            k += 2
        elif a == "--no-render":
            opts["render"] = False
            k += 1
        elif not opts["out"]:
            opts["out"] = a
            k += 1
        else:
            opts["data"].append(a)
            k += 1
    if not opts["out"] or not opts["data"]:
        fail("expected OUTDIR and at least one DATA.json after --, got %r" % (args,))
    return opts


# --- settings ---------------------------------------------------------------

def deterministic_settings(scene, data, threads):
    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x = int(data["image"]["width"])
    r.resolution_y = int(data["image"]["height"])
    r.resolution_percentage = 100
    r.pixel_aspect_x = 1.0
    r.pixel_aspect_y = 1.0
    r.film_transparent = False
    r.use_border = False
    r.dither_intensity = 0.0
    r.use_persistent_data = False
    if threads > 0:
        r.threads_mode = "FIXED"
        r.threads = threads
    c = scene.cycles
    c.device = "CPU"
    c.samples = 1                     # sample 0: the filter offset is the pixel centre
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.pixel_filter_type = "BOX"      # forces width 1
    c.seed = 0
    c.use_animated_seed = False
    c.max_bounces = 0
    c.diffuse_bounces = 0
    c.glossy_bounces = 0
    c.transmission_bounces = 0
    c.volume_bounces = 0
    c.transparent_max_bounces = 0
    c.light_sampling_threshold = 0.0  # no random termination of light samples
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.use_fast_gi = False
    c.blur_glossy = 0.0
    c.caustics_reflective = False
    c.caustics_refractive = False
    c.direct_light_sampling_type = "NEXT_EVENT_ESTIMATION"
    c.film_exposure = 1.0
    for vl in scene.view_layers:
        vl.cycles.use_denoising = False
        vl.use_pass_z = True
    v = scene.view_settings
    v.view_transform = "Standard"
    v.look = "None"
    v.exposure = 0.0
    v.gamma = 1.0
    s = r.image_settings
    s.file_format = "OPEN_EXR"
    s.color_depth = "32"
    s.color_mode = "RGB"
    s.exr_codec = "ZIP"
    r.use_file_extension = True


def matrix(rows):
    from mathutils import Matrix
    return Matrix([tuple(float(x) for x in row) for row in rows])


def add_camera(scene, cam):
    data = bpy.data.cameras.new("SC_Camera")
    data.sensor_fit = "VERTICAL"
    # Cycles' sample lands 0.25/511 px off the pixel centre; the exporter
    # computes the shift that moves it back.
    data.shift_x = float(cam.get("shift_x", 0.0))
    data.shift_y = float(cam.get("shift_y", 0.0))
    data.clip_start = float(cam["clip_start"])
    data.clip_end = float(cam["clip_end"])
    if cam["type"] == "ORTHO":
        data.type = "ORTHO"
        data.ortho_scale = float(cam["ortho_height"])  # spans the image height (vertical fit)
    else:
        data.type = "PERSP"
        data.angle_y = float(cam["angle_y"])
    obj = bpy.data.objects.new("SC_Camera", data)
    obj.matrix_world = matrix(cam["matrix_world"])
    scene.collection.objects.link(obj)
    scene.camera = obj


# --- world: the background, seen by camera rays in the ambient pass only ------

def add_world(scene, data):
    world = bpy.data.worlds.new("SC_World")
    scene.world = world
    world.use_nodes = True
    nt = world.node_tree
    nt.nodes.clear()
    bg = nt.nodes.new("ShaderNodeBackground")
    bg.inputs["Color"].default_value = tuple(float(x) for x in data["background"]) + (1.0,)
    on = nt.nodes.new("ShaderNodeValue")
    on.name = "sc_ambient_on"
    lp = nt.nodes.new("ShaderNodeLightPath")
    gate = nt.nodes.new("ShaderNodeMath")
    gate.operation = "MULTIPLY"
    nt.links.new(lp.outputs["Is Camera Ray"], gate.inputs[0])
    nt.links.new(on.outputs[0], gate.inputs[1])
    nt.links.new(gate.outputs[0], bg.inputs["Strength"])
    out = nt.nodes.new("ShaderNodeOutputWorld")
    nt.links.new(bg.outputs[0], out.inputs["Surface"])
    vis = world.cycles_visibility
    vis.camera = True
    vis.diffuse = False
    vis.glossy = False
    vis.transmission = False
    vis.scatter = False
    world.cycles.sampling_method = "NONE"
    world.cycles.max_bounces = 0
    return on


# --- materials ----------------------------------------------------------------

class MaterialNodes:
    """The per-pass inputs of one material's node tree."""

    def __init__(self):
        self.ambient_on = None
        self.light_point = None   # CombineXYZ: the point light's position (point passes)
        self.light_dir = None     # CombineXYZ: toward a sun (sun passes), else 0
        self.is_point = None      # Value: 1 for a point light pass, 0 for a sun


def vmath(nt, op, a, b=None):
    n = nt.nodes.new("ShaderNodeVectorMath")
    n.operation = op
    nt.links.new(a, n.inputs[0])
    if b is not None:
        nt.links.new(b, n.inputs[1])
    return n


def fmath(nt, op, a, b=None):
    n = nt.nodes.new("ShaderNodeMath")
    n.operation = op
    n.use_clamp = False
    for k, v in enumerate((a, b)):
        if v is None:
            continue
        if isinstance(v, (int, float)):
            n.inputs[k].default_value = float(v)
        else:
            nt.links.new(v, n.inputs[k])
    return n.outputs[0]


def add_material(index, m):
    """Diffuse BSDF (roughness 0, albedo/pi) whose colour is
    Kd*Od + Ks*Os*spec/(N.L), computed per light pass from the Geometry node,
    so that Cycles' own light evaluation (cos, f_att, Ip, shadow) multiplies
    both terms: exactly Ip*f_att*S*[Kd*Od*(N.L) + Ks*Os*spec]. Plus the
    ambient Ia*Ka*Od as an Emission closure seen by camera rays only."""
    mat = bpy.data.materials.new("SC_Material_%d" % index)
    mat["shadecheck_name"] = str(m.get("scene_name", ""))
    mat.use_nodes = True
    mat.cycles.sample_as_light = False
    nt = mat.node_tree
    nt.nodes.clear()
    h = MaterialNodes()
    diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Roughness"].default_value = 0.0  # Lambert (non-zero: Oren-Nayar)
    kd = tuple(float(x) for x in m["diffuse"])
    ks = tuple(float(x) for x in m["specular"])
    if max(ks) > 0:
        geo = nt.nodes.new("ShaderNodeNewGeometry")
        N, P, V = geo.outputs["Normal"], geo.outputs["Position"], geo.outputs["Incoming"]
        h.light_point = nt.nodes.new("ShaderNodeCombineXYZ")
        h.light_dir = nt.nodes.new("ShaderNodeCombineXYZ")
        h.is_point = nt.nodes.new("ShaderNodeValue")
        to_light = vmath(nt, "SUBTRACT", h.light_point.outputs[0], P)
        scaled = nt.nodes.new("ShaderNodeVectorMath")
        scaled.operation = "SCALE"
        nt.links.new(to_light.outputs[0], scaled.inputs[0])
        nt.links.new(h.is_point.outputs[0], scaled.inputs["Scale"])
        L = vmath(nt, "NORMALIZE", vmath(nt, "ADD", scaled.outputs[0],
                                         h.light_dir.outputs[0]).outputs[0]).outputs[0]
        n_dot_l = vmath(nt, "DOT_PRODUCT", N, L).outputs["Value"]
        if m["highlight"] == "blinn":
            H = vmath(nt, "NORMALIZE", vmath(nt, "ADD", L, V).outputs[0]).outputs[0]
            c = vmath(nt, "DOT_PRODUCT", N, H).outputs["Value"]
        else:
            # R = 2 N (N.L) - L
            twice = fmath(nt, "MULTIPLY", n_dot_l, 2.0)
            nn = nt.nodes.new("ShaderNodeVectorMath")
            nn.operation = "SCALE"
            nt.links.new(N, nn.inputs[0])
            nt.links.new(twice, nn.inputs["Scale"])
            R = vmath(nt, "SUBTRACT", nn.outputs[0], L).outputs[0]
            c = vmath(nt, "DOT_PRODUCT", R, V).outputs["Value"]
        spec = fmath(nt, "POWER", fmath(nt, "MAXIMUM", c, 0.0), float(m["m"]))
        # spec/(N.L); where N.L <= 0 the closure contributes nothing anyway
        k = fmath(nt, "DIVIDE", spec, fmath(nt, "MAXIMUM", n_dot_l, 1e-12))
        ks_node = nt.nodes.new("ShaderNodeCombineXYZ")
        for i in range(3):
            ks_node.inputs[i].default_value = ks[i]
        kd_node = nt.nodes.new("ShaderNodeCombineXYZ")
        for i in range(3):
            kd_node.inputs[i].default_value = kd[i]
        sp = nt.nodes.new("ShaderNodeVectorMath")
        sp.operation = "SCALE"
        nt.links.new(ks_node.outputs[0], sp.inputs[0])
        nt.links.new(k, sp.inputs["Scale"])
        colour = vmath(nt, "ADD", kd_node.outputs[0], sp.outputs[0])
        nt.links.new(colour.outputs[0], diffuse.inputs["Color"])
    else:
        diffuse.inputs["Color"].default_value = kd + (1.0,)
    emission = nt.nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = tuple(float(x) for x in m["ambient"]) + (1.0,)
    h.ambient_on = nt.nodes.new("ShaderNodeValue")
    lp = nt.nodes.new("ShaderNodeLightPath")
    nt.links.new(fmath(nt, "MULTIPLY", lp.outputs["Is Camera Ray"], h.ambient_on.outputs[0]),
                 emission.inputs["Strength"])
    add = nt.nodes.new("ShaderNodeAddShader")
    nt.links.new(diffuse.outputs[0], add.inputs[0])
    nt.links.new(emission.outputs[0], add.inputs[1])
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.target = "CYCLES"
    nt.links.new(add.outputs[0], out.inputs["Surface"])
    return mat, h


# --- lights -------------------------------------------------------------------

def falloff_tree(light, f):
    """strength(d) in the light's node tree; Cycles divides by d^2 itself.
    none: d^2. quadratic: min(d^2/(c1 + c2 d + c3 d^2), d^2)."""
    model = f["model"]
    if model == "inverse_square":
        light.use_nodes = False
        return
    light.use_nodes = True
    nt = light.node_tree
    nt.nodes.clear()
    lf = nt.nodes.new("ShaderNodeLightFalloff")
    lf.inputs["Strength"].default_value = 1.0
    lf.inputs["Smooth"].default_value = 0.0
    d = lf.outputs["Linear"]     # strength * d
    d2 = lf.outputs["Constant"]  # strength * d^2
    if model == "none":
        strength = d2
    else:
        den = fmath(nt, "ADD", fmath(nt, "MULTIPLY", d2, float(f["c3"])),
                    fmath(nt, "ADD", fmath(nt, "MULTIPLY", d, float(f["c2"])), float(f["c1"])))
        strength = fmath(nt, "MINIMUM", fmath(nt, "DIVIDE", d2, den), d2)
    em = nt.nodes.new("ShaderNodeEmission")
    em.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    nt.links.new(strength, em.inputs["Strength"])
    out = nt.nodes.new("ShaderNodeOutputLight")
    nt.links.new(em.outputs[0], out.inputs["Surface"])


def add_light(scene, index, l):
    if l["type"] == "SUN":
        data = bpy.data.lights.new("SC_Light_%d" % index, "SUN")
        data.angle = 0.0
        data.energy = float(l["strength"])
    else:
        data = bpy.data.lights.new("SC_Light_%d" % index, "POINT")
        data.shadow_soft_size = 0.0
        data.energy = float(l["energy"])
        falloff_tree(data, l["falloff"])
    data.color = tuple(float(x) for x in l["color"])
    data.cycles.cast_shadow = bool(l["cast_shadow"])
    data.cycles.use_multiple_importance_sampling = False
    data.cycles.max_bounces = 0
    obj = bpy.data.objects.new("SC_Light_%d" % index, data)
    obj.matrix_world = matrix(l["matrix_world"])
    scene.collection.objects.link(obj)
    return obj


# --- geometry -----------------------------------------------------------------

def add_object(scene, index, o, materials):
    v = o["vertices"]
    t = o["triangles"]
    verts = [(v[k], v[k + 1], v[k + 2]) for k in range(0, len(v), 3)]
    faces = [(t[k], t[k + 1], t[k + 2]) for k in range(0, len(t), 3)]
    mesh = bpy.data.meshes.new("SC_Mesh_%d" % index)
    mesh.from_pydata(verts, [], faces)
    for mi in o["materials"]:
        mesh.materials.append(materials[int(mi)])
    slots = o.get("triangle_slots") or []
    if slots:
        mesh.polygons.foreach_set("material_index", [int(s) for s in slots])
    smooth = bool(o["smooth"]) and len(o["normals"]) == len(v)
    mesh.polygons.foreach_set("use_smooth", [smooth] * len(faces))
    if smooth:
        n = o["normals"]
        mesh.use_auto_smooth = True
        mesh.auto_smooth_angle = math.pi
        mesh.normals_split_custom_set_from_vertices(
            [(n[k], n[k + 1], n[k + 2]) for k in range(0, len(n), 3)])
    mesh.update()
    obj = bpy.data.objects.new("SC_Object_%d" % index, mesh)
    obj["shadecheck_subject"] = "objects[%d]" % index
    obj.cycles.shadow_terminator_offset = 0.0
    # 0 except for tessellated analytic spheres, whose facets would otherwise
    # shadow their neighbours near the terminator (the native sphere is smooth).
    obj.cycles.shadow_terminator_geometry_offset = float(o.get("terminator_offset", 0.0))
    scene.collection.objects.link(obj)


# --- depth cue in the compositor ----------------------------------------------

def add_depth_cue(scene, dc):
    """I' = f*I + g*I_dc with, from the Z pass (view-axis depth),
    s = s_near + (s_far - s_near)*clamp((z - near)/(far - near), 0, 1),
    mask = z < 1e9 (background: Z reads 1e10), f = 1 + mask*(s - 1),
    g = mask*(1 - s) in the ambient pass only (so the sum has it once)."""
    scene.use_nodes = True
    scene.render.use_compositing = True
    nt = scene.node_tree
    nt.nodes.clear()
    rl = nt.nodes.new("CompositorNodeRLayers")
    z = rl.outputs["Depth"]

    def cm(op, a, b, clamp=False):
        n = nt.nodes.new("CompositorNodeMath")
        n.operation = op
        n.use_clamp = clamp
        for k, x in enumerate((a, b)):
            if isinstance(x, (int, float)):
                n.inputs[k].default_value = float(x)
            else:
                nt.links.new(x, n.inputs[k])
        return n.outputs[0]

    near, far = float(dc["near"]), float(dc["far"])
    s_near, s_far = float(dc["s_near"]), float(dc["s_far"])
    t = cm("MULTIPLY", cm("SUBTRACT", z, near), 1.0 / (far - near), clamp=True)
    s = cm("ADD", cm("MULTIPLY", t, s_far - s_near), s_near)
    mask = cm("LESS_THAN", z, 1e9)
    f = cm("ADD", cm("MULTIPLY", mask, cm("SUBTRACT", s, 1.0)), 1.0)
    g = cm("MULTIPLY", mask, cm("SUBTRACT", 1.0, s))
    scaled = nt.nodes.new("CompositorNodeMixRGB")
    scaled.blend_type = "MULTIPLY"
    scaled.use_clamp = False
    scaled.inputs[0].default_value = 1.0
    nt.links.new(rl.outputs["Image"], scaled.inputs[1])
    nt.links.new(f, scaled.inputs[2])
    dc_term = nt.nodes.new("CompositorNodeMixRGB")
    dc_term.blend_type = "MULTIPLY"
    dc_term.use_clamp = False
    dc_term.inputs[0].default_value = 1.0
    dc_term.inputs[1].default_value = tuple(float(x) for x in dc["color"]) + (1.0,)
    nt.links.new(g, dc_term.inputs[2])
    add = nt.nodes.new("CompositorNodeMixRGB")
    add.name = "sc_depth_cue_colour"
    add.blend_type = "ADD"
    add.use_clamp = False
    nt.links.new(scaled.outputs[0], add.inputs[1])
    nt.links.new(dc_term.outputs[0], add.inputs[2])
    comp = nt.nodes.new("CompositorNodeComposite")
    comp.use_alpha = False
    nt.links.new(add.outputs[0], comp.inputs["Image"])
    return add


# --- one scene ------------------------------------------------------------------

class Built:
    def __init__(self):
        self.world_on = None
        self.materials = []   # MaterialNodes
        self.lights = []      # (object, data dict)
        self.depth_cue = None


def build(data, threads):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.name = "SC_Scene"
    scene["shadecheck_scene"] = str(data["name"])
    deterministic_settings(scene, data, threads)
    b = Built()
    b.world_on = add_world(scene, data)
    add_camera(scene, data["camera"])
    mats = []
    for k, m in enumerate(data["materials"]):
        mat, h = add_material(k, m)
        mats.append(mat)
        b.materials.append(h)
    for k, o in enumerate(data["objects"]):
        add_object(scene, k, o, mats)
    for k, l in enumerate(data["lights"]):
        b.lights.append((add_light(scene, k, l), l))
    if data.get("depth_cue"):
        b.depth_cue = add_depth_cue(scene, data["depth_cue"])
    return scene, b


def set_pass(b, ambient, light):
    """ambient: the ambient emission, background and depth-cue colour on;
    light: the index of the one light on, or None."""
    b.world_on.outputs[0].default_value = 1.0 if ambient else 0.0
    for k, (obj, _) in enumerate(b.lights):
        obj.hide_render = (k != light)
    if b.depth_cue is not None:
        b.depth_cue.inputs[0].default_value = 1.0 if ambient else 0.0
    for h in b.materials:
        h.ambient_on.outputs[0].default_value = 1.0 if ambient else 0.0
        if h.is_point is None or light is None:
            continue
        l = b.lights[light][1]
        point = l["type"] == "POINT"
        h.is_point.outputs[0].default_value = 1.0 if point else 0.0
        for i in range(3):
            h.light_point.inputs[i].default_value = float(l["shading_point"][i]) if point else 0.0
            h.light_dir.inputs[i].default_value = 0.0 if point else float(l["toward"][i])


def render_scene(data, out_dir, threads, save_blend, do_render):
    if data.get("format") != FORMAT:
        fail("expected data format %r, got %r" % (FORMAT, data.get("format")))
    t0 = time.perf_counter()
    scene, b = build(data, threads)
    built = time.perf_counter() - t0
    result = {"format": "shadecheck-blender-result/1", "blender_version": bpy.app.version_string,
              "build_seconds": built, "terms": [], "render_seconds": 0.0}
    os.makedirs(out_dir, exist_ok=True)
    terms = data["terms"]
    if do_render:
        for k, term in enumerate(terms):
            set_pass(b, term == "ambient", None if term == "ambient" else k - 1)
            path = os.path.join(out_dir, "term%d.exr" % k)
            scene.render.filepath = path
            t = time.perf_counter()
            bpy.ops.render.render(write_still=True)
            seconds = time.perf_counter() - t
            if not os.path.exists(path):
                fail("Cycles wrote no image for term %d" % k)
            result["terms"].append({"term": term, "file": os.path.basename(path),
                                    "seconds": seconds})
            result["render_seconds"] += seconds
    if save_blend:
        # For a person: the ambient term with the first light (one light at a
        # time stays deterministic; set `hide_render` to pick another).
        set_pass(b, True, 0 if b.lights else None)
        bpy.ops.wm.save_as_mainfile(filepath=save_blend, check_existing=False, copy=True,
                                    compress=True)
    # Written under another name and renamed: once result.json exists it is
    # whole, so shadecheck may read this scene while the next one renders.
    tmp = os.path.join(out_dir, "result.json.tmp")
    with open(tmp, "w") as f:
        json.dump(result, f)
    os.replace(tmp, os.path.join(out_dir, "result.json"))


def main():
    if tuple(bpy.app.version) < (3, 4, 0):
        fail("expected Blender 3.4 or later, found %s" % bpy.app.version_string)
    opts = parse_args(sys.argv)
    multiple = len(opts["data"]) > 1
    for k, path in enumerate(opts["data"]):
        with open(path, "r", encoding="utf-8") as f:
            data = json.load(f)
        out_dir = os.path.join(opts["out"], "scene%d" % k) if multiple else opts["out"]
        render_scene(data, out_dir, opts["threads"], opts["save_blend"] if not multiple else "",
                     opts["render"])


main()
