#!/usr/bin/env python3
"""The C API from Python's ctypes: a clip posed through libsweepskin_c.so matches `sweepskin pose`
to 1e-5 of the character's height, with the sweep and with a shape control, and errors come back
as statuses with a sentence.

Usage: test_capi.py LIBSWEEPSKIN_C SWEEPSKIN_BINARY ASSET.sweep
"""
import ctypes as C
import json
import os
import subprocess
import sys
import tempfile

OK, INVALID_HANDLE, FILE_ERROR = 0, 2, 3
DEFORMER_SWEEP = 2
CLIP, TIME = 0, 0.6


class AssetInfo(C.Structure):
    _fields_ = [("struct_size", C.c_size_t), ("vertex_count", C.c_size_t),
                ("joint_count", C.c_uint32), ("clip_count", C.c_uint32),
                ("limb_count", C.c_uint32), ("has_tangents", C.c_int32), ("height", C.c_float)]


class VertexFormat(C.Structure):
    _fields_ = [("struct_size", C.c_size_t), ("stride", C.c_size_t), ("position", C.c_size_t),
                ("normal", C.c_size_t), ("tangent", C.c_size_t)]


class InstanceDesc(C.Structure):
    _fields_ = [("struct_size", C.c_size_t), ("deformer", C.c_int), ("format", VertexFormat)]


class LimbControls(C.Structure):
    _fields_ = [("struct_size", C.c_size_t), ("scale", C.c_float), ("scale_x", C.c_float),
                ("scale_y", C.c_float), ("muscle", C.c_float)]


def bind(lib):
    p = C.c_void_p
    signatures = {
        "sweepskin_version": ([], C.c_char_p),
        "sweepskin_last_error": ([], C.c_char_p),
        "sweepskin_asset_load_file": ([C.c_char_p, C.POINTER(p)], C.c_int),
        "sweepskin_asset_destroy": ([p], C.c_int),
        "sweepskin_asset_info_init": ([C.POINTER(AssetInfo)], None),
        "sweepskin_asset_get_info": ([p, C.POINTER(AssetInfo)], C.c_int),
        "sweepskin_asset_find_limb": ([p, C.c_char_p, C.POINTER(C.c_uint32)], C.c_int),
        "sweepskin_instance_desc_init": ([C.POINTER(InstanceDesc)], None),
        "sweepskin_instance_create": ([p, C.POINTER(InstanceDesc), C.POINTER(p)], C.c_int),
        "sweepskin_instance_destroy": ([p], C.c_int),
        "sweepskin_instance_pose_clip": ([p, C.c_uint32, C.c_float], C.c_int),
        "sweepskin_limb_controls_init": ([C.POINTER(LimbControls)], None),
        "sweepskin_instance_set_limb_controls": ([p, C.c_uint32, C.POINTER(LimbControls)],
                                                 C.c_int),
        "sweepskin_scratch_create": ([p, C.POINTER(p)], C.c_int),
        "sweepskin_scratch_destroy": ([p], C.c_int),
        "sweepskin_instance_update": ([p, p], C.c_int),
        "sweepskin_instance_deform": ([p, p, p, C.c_size_t, C.c_size_t, C.c_size_t], C.c_int),
    }
    for name, (args, result) in signatures.items():
        f = getattr(lib, name)
        f.argtypes, f.restype = args, result


def check(lib, status, what):
    if status != OK:
        raise AssertionError(f"{what}: status {status}: {lib.sweepskin_last_error().decode()}")


def c_api_pose(lib, path, scale_limb=None):
    """Positions and normals of every vertex, 6 floats each, after the clip."""
    asset, instance, scratch = C.c_void_p(), C.c_void_p(), C.c_void_p()
    check(lib, lib.sweepskin_asset_load_file(path.encode(), C.byref(asset)), "load")
    try:
        info = AssetInfo()
        lib.sweepskin_asset_info_init(C.byref(info))
        check(lib, lib.sweepskin_asset_get_info(asset, C.byref(info)), "info")
        desc = InstanceDesc()
        lib.sweepskin_instance_desc_init(C.byref(desc))
        desc.deformer = DEFORMER_SWEEP
        check(lib, lib.sweepskin_instance_create(asset, C.byref(desc), C.byref(instance)),
              "instance")
        check(lib, lib.sweepskin_scratch_create(asset, C.byref(scratch)), "scratch")
        if scale_limb:
            limb = C.c_uint32()
            check(lib, lib.sweepskin_asset_find_limb(asset, scale_limb.encode(), C.byref(limb)),
                  "limb")
            controls = LimbControls()
            lib.sweepskin_limb_controls_init(C.byref(controls))
            controls.scale = 1.2
            check(lib, lib.sweepskin_instance_set_limb_controls(instance, limb, C.byref(controls)),
                  "controls")
        check(lib, lib.sweepskin_instance_pose_clip(instance, CLIP, TIME), "pose")
        check(lib, lib.sweepskin_instance_update(instance, scratch), "update")
        out = (C.c_float * (6 * info.vertex_count))()
        check(lib, lib.sweepskin_instance_deform(instance, scratch, out, C.sizeof(out), 0,
                                                 info.vertex_count), "deform")
        return list(out), info.height
    finally:
        lib.sweepskin_scratch_destroy(scratch)
        lib.sweepskin_instance_destroy(instance)
        lib.sweepskin_asset_destroy(asset)


def tool_pose(tool, path, extra):
    """The same from `sweepskin pose`, its meshes' arrays joined in the asset's vertex order."""
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "pose.json")
        subprocess.run([tool, "pose", path, "--mode", "sweep", "--clip", str(CLIP), "--time",
                        str(TIME), "--out", out] + extra, check=True)
        with open(out) as f:
            meshes = json.load(f)["meshes"]
    vertices = []
    for m in meshes:
        p, n = m["positions"], m["normals"]
        for v in range(len(p) // 3):
            vertices += p[3 * v:3 * v + 3] + n[3 * v:3 * v + 3]
    return vertices


def largest_differences(a, b):
    assert len(a) == len(b), f"{len(a)} floats against {len(b)}"
    positions = max(abs(a[i] - b[i]) for i in range(len(a)) if i % 6 < 3)
    normals = max(abs(a[i] - b[i]) for i in range(len(a)) if i % 6 >= 3)
    return positions, normals


def main():
    library, tool, path = sys.argv[1:4]
    lib = C.CDLL(library)
    bind(lib)
    assert lib.sweepskin_version().decode().count(".") == 2
    failures = 0
    for limb, extra in [(None, []), ("arm_left", ["--scale", "arm_left=1.2"])]:
        ours, height = c_api_pose(lib, path, limb)
        theirs = tool_pose(tool, path, extra)
        positions, normals = largest_differences(ours, theirs)
        verdict = positions <= 1e-5 * height and normals <= 1e-5
        print(f"pose {' '.join(extra) or '(plain)'}: largest difference {positions:.3g} "
              f"({positions / height:.3g} of the height), normals {normals:.3g}: "
              f"{'ok' if verdict else 'FAILED'}")
        failures += not verdict
    plain, _ = c_api_pose(lib, path)
    scaled, _ = c_api_pose(lib, path, "arm_left")
    if plain == scaled:
        print("the scale control changed nothing: FAILED")
        failures += 1

    asset = C.c_void_p()
    status = lib.sweepskin_asset_load_file(b"/no/such/file.sweep", C.byref(asset))
    message = lib.sweepskin_last_error().decode()
    if status != FILE_ERROR or not message.startswith("/no/such/file.sweep"):
        print(f"a missing file gave {status}, '{message}': FAILED")
        failures += 1
    if lib.sweepskin_instance_update(C.c_void_p(0), C.c_void_p(0)) != INVALID_HANDLE:
        print("a null instance was not INVALID_HANDLE: FAILED")
        failures += 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
