// Poses a glTF character with three.js and writes what `sweepskin pose` writes, so the two can be
// compared by tests/tools/reference_test.cpp:
//
//   node pose_reference.mjs INPUT.glb|.gltf [--clip NAME|INDEX] [--time SECONDS] --out OUT.json
//
// Output: {"meshes":[{"node","node_index","mesh","primitive","positions","normals"}]} with
// world-space positions (and normals where the primitive has a NORMAL attribute) in glTF vertex
// order. Without --clip the stored node pose is used; --time is on the file's own timeline.
import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, resolve } from 'node:path';

import draco3d from 'draco3d';
import {
    AnimationMixer,
    BufferAttribute,
    BufferGeometry,
    Matrix3,
    Matrix4,
    Vector3,
} from 'three';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

import { GLB_MAGIC, joinGlb, splitGlb } from './glb.mjs';

function usage(message) {
    console.error(`pose_reference: ${message}`);
    console.error('usage: node pose_reference.mjs INPUT [--clip NAME|INDEX] [--time T] --out OUT');
    process.exit(2);
}

function parseArgs(argv) {
    const args = { input: null, clip: null, time: 0, out: null };
    for (let i = 0; i < argv.length; ++i) {
        const a = argv[i];
        const value = () => {
            if (i + 1 >= argv.length) usage(`${a} needs a value`);
            return argv[++i];
        };
        if (a === '--clip') args.clip = value();
        else if (a === '--time') args.time = Number(value());
        else if (a === '--out' || a === '-o') args.out = value();
        else if (a.startsWith('-')) usage(`unknown option ${a}`);
        else if (args.input === null) args.input = a;
        else usage(`unexpected argument ${a}`);
    }
    if (args.input === null || args.out === null) usage('INPUT and --out are required');
    if (!Number.isFinite(args.time)) usage('--time must be a finite number of seconds');
    return args;
}

// GLTFLoader decodes images through the DOM, which Node lacks, and shading is irrelevant to
// positions: drop images, textures and materials (every mesh then gets the default material).
function stripShading(json) {
    delete json.images;
    delete json.textures;
    delete json.samplers;
    delete json.materials;
    for (const mesh of json.meshes ?? [])
        for (const primitive of mesh.primitives ?? []) {
            delete primitive.material;
            delete primitive.extensions?.KHR_materials_variants;
        }
    // SWEEPSKIN_ellipsoidal_sweep stays: three must play a file carrying it as it plays the file
    // without (docs/gltf_extension.md).
    const geometryExtensions = [
        'KHR_mesh_quantization',
        'KHR_draco_mesh_compression',
        'EXT_meshopt_compression',
        'SWEEPSKIN_ellipsoidal_sweep',
    ];
    for (const key of ['extensionsUsed', 'extensionsRequired'])
        if (json[key]) json[key] = json[key].filter((e) => geometryExtensions.includes(e));
}

// An EXT_meshopt_compression fallback buffer need have no data (its views are decoded from
// another buffer): one that is marked so, or a buffer without a URI that is not the GLB's own.
function isFallback(buffer, index, glbBin) {
    if (buffer.extensions?.EXT_meshopt_compression?.fallback) return true;
    return buffer.uri === undefined && (index > 0 || glbBin === null);
}

// The bytes of a buffer: the GLB binary chunk, a data: URI, or a file beside the input; zeros for
// a fallback buffer.
function bufferBytes(buffer, index, glbBin, baseDir) {
    if (isFallback(buffer, index, glbBin)) return new Uint8Array(buffer.byteLength);
    if (buffer.uri === undefined) return glbBin;
    const data = /^data:[^,]*?(;base64)?,(.*)$/s.exec(buffer.uri);
    if (!data) {
        const file = resolve(baseDir, decodeURIComponent(buffer.uri));
        return new Uint8Array(readFileSync(file));
    }
    if (data[1]) return new Uint8Array(Buffer.from(data[2], 'base64'));
    return new TextEncoder().encode(decodeURIComponent(data[2]));
}

// GLTFLoader fetches every buffer with a URI through FileLoader, which needs browser globals
// (ProgressEvent) and cannot read relative paths in Node. Packing all buffers into the one GLB
// binary chunk avoids fetching; 4-byte padding keeps every accessor's alignment.
function packBuffers(json, glbBin, baseDir) {
    const parts = (json.buffers ?? []).map((b, i) => bufferBytes(b, i, glbBin, baseDir));
    const offsets = [];
    let total = 0;
    for (const part of parts) {
        offsets.push(total);
        total += (part.byteLength + 3) & ~3;
    }
    const bin = new Uint8Array(total);
    parts.forEach((part, i) => bin.set(part, offsets[i]));
    for (const view of json.bufferViews ?? []) {
        for (const at of [view, view.extensions?.EXT_meshopt_compression]) {
            if (!at) continue;
            at.byteOffset = (at.byteOffset ?? 0) + offsets[at.buffer];
            at.buffer = 0;
        }
    }
    json.buffers = parts.length ? [{ byteLength: total }] : undefined;
    return parts.length ? bin : null;
}

const DRACO_TYPES = {
    Float32Array: 'DT_FLOAT32',
    Int8Array: 'DT_INT8',
    Int16Array: 'DT_INT16',
    Int32Array: 'DT_INT32',
    Uint8Array: 'DT_UINT8',
    Uint16Array: 'DT_UINT16',
    Uint32Array: 'DT_UINT32',
};

// Copies `count` values of a TypedArray type out of the decoder's heap, where `fill` writes them.
function fromHeap(draco, TypedArray, count, fill) {
    const bytes = count * TypedArray.BYTES_PER_ELEMENT;
    const at = draco._malloc(bytes);
    try {
        fill(bytes, at);
        return new TypedArray(draco.HEAPU8.buffer, at, count).slice();
    } finally {
        draco._free(at);
    }
}

// What GLTFLoader asks of a DRACOLoader, decoded with the draco3d package in this thread: three's
// DRACOLoader decodes in Web Workers, which Node lacks. `attributeIDs` maps three's attribute
// names to Draco's unique ids and `attributeTypes` to the accessors' TypedArray names.
class DracoDecoder {
    constructor(draco) {
        this.draco = draco;
    }

    preload() {
        return this;
    }

    decodeDracoFile(buffer, onLoad, attributeIDs, attributeTypes, colorSpace, onError) {
        const draco = this.draco;
        const decoder = new draco.Decoder();
        const mesh = new draco.Mesh();
        try {
            const array = new Int8Array(buffer);
            const status = decoder.DecodeArrayToMesh(array, array.byteLength, mesh);
            if (!status.ok() || mesh.ptr === 0) throw new Error(`Draco: ${status.error_msg()}`);
            const geometry = new BufferGeometry();
            for (const [name, id] of Object.entries(attributeIDs)) {
                const TypedArray = globalThis[attributeTypes[name]];
                const attribute = decoder.GetAttributeByUniqueId(mesh, id);
                const size = attribute.num_components();
                const values = fromHeap(draco, TypedArray, mesh.num_points() * size, (bytes, at) =>
                    decoder.GetAttributeDataArrayForAllPoints(
                        mesh,
                        attribute,
                        draco[DRACO_TYPES[TypedArray.name]],
                        bytes,
                        at,
                    ),
                );
                geometry.setAttribute(name, new BufferAttribute(values, size));
            }
            const index = fromHeap(draco, Uint32Array, mesh.num_faces() * 3, (bytes, at) =>
                decoder.GetTrianglesUInt32Array(mesh, bytes, at),
            );
            geometry.setIndex(new BufferAttribute(index, 1));
            onLoad(geometry);
        } catch (error) {
            onError(error);
        } finally {
            draco.destroy(mesh);
            draco.destroy(decoder);
        }
    }
}

async function loadGltf(path) {
    const bytes = new Uint8Array(readFileSync(path));
    const isGlb =
        bytes.byteLength >= 12 && new DataView(bytes.buffer).getUint32(0, true) === GLB_MAGIC;
    const { json, bin } = isGlb
        ? splitGlb(bytes)
        : { json: JSON.parse(new TextDecoder().decode(bytes)), bin: null };
    stripShading(json);
    const packed = packBuffers(json, bin, dirname(path));
    const loader = new GLTFLoader().setMeshoptDecoder(MeshoptDecoder);
    if (json.extensionsUsed?.includes('KHR_draco_mesh_compression'))
        loader.setDRACOLoader(new DracoDecoder(await draco3d.createDecoderModule({})));
    const gltf = await loader.parseAsync(joinGlb(json, packed), '');
    return { gltf, json };
}

// glTF clips are chosen by name first, then by index, as `sweepskin pose --clip` does.
function findClip(json, nameOrIndex) {
    const animations = json.animations ?? [];
    const byName = animations.findIndex((a) => a.name === nameOrIndex);
    if (byName >= 0) return byName;
    const index = /^\d+$/.test(nameOrIndex) ? Number(nameOrIndex) : -1;
    return index < animations.length ? index : -1;
}

function applyClip(gltf, index, time) {
    const mixer = new AnimationMixer(gltf.scene);
    const action = mixer.clipAction(gltf.animations[index]);
    action.play();
    // A zero-step update evaluates every track at exactly action.time, unwrapped; each track's
    // interpolant then holds its first key before the first time and its last after the last,
    // which is the clamping glTF asks for (a looping mixer.setTime would wrap the time instead).
    action.time = time;
    mixer.update(0);
}

// Node index and (mesh, primitive) of every drawable three.js object. A glTF mesh with several
// primitives becomes a Group on the node holding one Mesh per primitive.
function glTFIndices(parser, object) {
    const own = parser.associations.get(object);
    if (!own || own.meshes === undefined || own.primitives === undefined) return null;
    const node = own.nodes ?? parser.associations.get(object.parent)?.nodes;
    return node === undefined ? null : { node, mesh: own.meshes, primitive: own.primitives };
}

// The matrix that takes vertex i of a mesh to world space. For a SkinnedMesh three draws
// matrixWorld · bindMatrixInverse · Σ w·(bone.matrixWorld · boneInverse) · bindMatrix; attached
// mode keeps bindMatrixInverse = matrixWorld⁻¹, so the mesh node's own transform cancels, as glTF
// requires.
function vertexMatrix(mesh, i, out) {
    if (!mesh.isSkinnedMesh) return out.copy(mesh.matrixWorld);
    const index = mesh.geometry.getAttribute('skinIndex');
    const weight = mesh.geometry.getAttribute('skinWeight');
    const blended = new Matrix4().set(0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0);
    const joint = new Matrix4();
    for (let k = 0; k < 4; ++k) {
        const w = weight.getComponent(i, k);
        if (w === 0) continue;
        const b = index.getComponent(i, k);
        joint.multiplyMatrices(mesh.skeleton.bones[b].matrixWorld, mesh.skeleton.boneInverses[b]);
        for (let e = 0; e < 16; ++e) blended.elements[e] += w * joint.elements[e];
    }
    return out
        .multiplyMatrices(mesh.matrixWorld, mesh.bindMatrixInverse)
        .multiply(blended)
        .multiply(mesh.bindMatrix);
}

// Positions come from three's own getVertexPosition (morph targets, then the bone transform).
// Normals use the inverse transpose of the vertex matrix, the convention sweepskin documents:
// three's shader skins a normal with the blended matrix itself, which is exact only while the
// blended matrix is a similarity and differs by tens of degrees where joints of different
// rotations blend, so comparing against it would test the convention rather than the code.
function posedPrimitive(mesh) {
    const position = mesh.geometry.getAttribute('position');
    const normal = mesh.geometry.getAttribute('normal');
    // glTF morph targets are displacements, which GLTFLoader marks as morphTargetsRelative.
    const morphNormals = mesh.geometry.morphTargetsRelative
        ? mesh.geometry.morphAttributes.normal
        : null;
    const influences = mesh.morphTargetInfluences ?? [];
    const positions = new Array(position.count * 3);
    const normals = normal ? new Array(position.count * 3) : null;
    const p = new Vector3();
    const n = new Vector3();
    const delta = new Vector3();
    const matrix = new Matrix4();
    const normalMatrix = new Matrix3();
    for (let i = 0; i < position.count; ++i) {
        mesh.getVertexPosition(i, p);
        p.applyMatrix4(mesh.matrixWorld).toArray(positions, 3 * i);
        if (!normals) continue;
        n.fromBufferAttribute(normal, i);
        for (let t = 0; morphNormals && t < morphNormals.length; ++t)
            if (influences[t])
                n.add(delta.fromBufferAttribute(morphNormals[t], i).multiplyScalar(influences[t]));
        normalMatrix.getNormalMatrix(vertexMatrix(mesh, i, matrix));
        n.applyMatrix3(normalMatrix).normalize().toArray(normals, 3 * i);
    }
    return { positions, normals };
}

async function main() {
    const args = parseArgs(process.argv.slice(2));
    const { gltf, json } = await loadGltf(args.input);
    if (args.clip !== null) {
        const index = findClip(json, args.clip);
        if (index < 0) usage(`${args.input} has no clip named or numbered '${args.clip}'`);
        applyClip(gltf, index, args.time);
    }
    // glTF rotations are unit quaternions, but files round them (SimpleSkin keys (0, 0, 0.707,
    // 0.707)) and three composes a matrix from a LINEAR or STEP result as it is, which scales and
    // skews by up to 3e-4 there. Normalize, as sweepskin does and as three itself does for
    // CUBICSPLINE rotations.
    gltf.scene.traverse((object) => object.quaternion.normalize());
    gltf.scene.updateMatrixWorld(true);

    const meshes = [];
    gltf.scene.traverse((object) => {
        if (!object.isMesh) return;
        const ids = glTFIndices(gltf.parser, object);
        if (!ids) return;
        const { positions, normals } = posedPrimitive(object);
        const entry = {
            node: json.nodes[ids.node].name ?? '',
            node_index: ids.node,
            mesh: ids.mesh,
            primitive: ids.primitive,
            positions,
        };
        if (normals) entry.normals = normals;
        meshes.push(entry);
    });
    meshes.sort((a, b) => a.node_index - b.node_index || a.primitive - b.primitive);
    writeFileSync(args.out, `${JSON.stringify({ meshes })}\n`);
}

main().catch((error) => {
    console.error(`pose_reference: ${error?.stack ?? error}`);
    process.exit(1);
});
