#!/usr/bin/env python3
"""Checks the SWEEPSKIN_ellipsoidal_sweep object of a .glb against its JSON schema, for
tests/tools/gltf_sweep_test.cpp:

    check_extension_schema.py OUT.glb docs/gltf_extension.schema.json

Exits 0 when the file carries the extension and it is valid, 1 with the schema's complaint."""
import json
import struct
import sys

import jsonschema


def main(glb_path, schema_path):
    with open(glb_path, "rb") as f:
        glb = f.read()
    (json_length,) = struct.unpack_from("<I", glb, 12)
    doc = json.loads(glb[20 : 20 + json_length])
    extension = doc.get("extensions", {}).get("SWEEPSKIN_ellipsoidal_sweep")
    if extension is None:
        print(f"{glb_path}: carries no SWEEPSKIN_ellipsoidal_sweep")
        return 1
    with open(schema_path) as f:
        schema = json.load(f)
    try:
        jsonschema.Draft202012Validator(schema).validate(extension)
    except jsonschema.ValidationError as e:
        print(f"{glb_path}: {e.message} at {list(e.absolute_path)}")
        return 1
    if "SWEEPSKIN_ellipsoidal_sweep" in doc.get("extensionsRequired", []):
        print(f"{glb_path}: lists SWEEPSKIN_ellipsoidal_sweep in extensionsRequired")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
