// Writes compressed copies of the glTF fixtures, as characters are published for the web, for the
// tests of compressed loading (tests/tools/compressed_test.cpp, reference_test.cpp):
//
//   node compress_fixtures.mjs DATA_DIR OUT_DIR
//
// For every DATA_DIR/NAME.glb or .gltf: OUT_DIR/NAME.draco.glb (gltf-pipeline -d, Draco with its
// default quantization: positions 11 bits, normals 8, texture coordinates 10, weights 8) and
// OUT_DIR/NAME.meshopt.glb (gltfpack -cc -kn: EXT_meshopt_compression with its filters on
// KHR_mesh_quantization attributes, positions 14 bits, normals 8, animations resampled at 30 Hz);
// a .gltf fixture's meshopt copy is a .gltf with its buffers in files beside it.
import { existsSync, mkdirSync, readFileSync, readdirSync, renameSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { basename, extname, join, resolve } from 'node:path';

import { pack } from 'gltfpack';

const { gltfToGlb } = createRequire(import.meta.url)('gltf-pipeline');

// A 1x1 PNG.
const PIXEL =
    'data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAQAAAC1HAwCAAAAC0lEQVR42mNkYAAAAAYAAjCB0C8AAAAASUVORK5CYII=';

// Written under a temporary name and renamed, so a test never sees half a file.
function writeAtomically(path, bytes) {
    writeFileSync(`${path}.part`, bytes);
    renameSync(`${path}.part`, path);
}

// gltf-pipeline fails on an image file it cannot read, and kenney_character's texture is not
// shipped with it: such images become a pixel (shading is nothing to sweepskin).
function replaceMissingImages(gltf, dir) {
    for (const image of gltf.images ?? [])
        if (image.uri && !image.uri.startsWith('data:'))
            if (!existsSync(resolve(dir, decodeURIComponent(image.uri)))) image.uri = PIXEL;
}

// A GLB's JSON with its BIN chunk as a data URI (gltf-pipeline's own glbToGltf already reads the
// images).
function glbAsGltf(bytes) {
    const json = JSON.parse(bytes.subarray(20, 20 + bytes.readUInt32LE(12)).toString('utf8'));
    const binAt = 20 + bytes.readUInt32LE(12);
    if (json.buffers?.length && json.buffers[0].uri === undefined) {
        const bin = bytes.subarray(binAt + 8, binAt + 8 + bytes.readUInt32LE(binAt));
        json.buffers[0].uri = `data:application/octet-stream;base64,${bin.toString('base64')}`;
    }
    return json;
}

async function draco(input, output) {
    const dir = resolve(input, '..');
    const bytes = readFileSync(input);
    const gltf = extname(input) === '.glb' ? glbAsGltf(bytes) : JSON.parse(bytes.toString('utf8'));
    replaceMissingImages(gltf, dir);
    const { glb } = await gltfToGlb(gltf, { dracoOptions: {}, resourceDirectory: dir });
    writeAtomically(output, glb);
}

async function meshopt(input, output) {
    // gltfpack reads and writes through these; a .gltf output also writes its .bin beside it.
    // -kn keeps the named nodes, as for a character whose bones are posed by the application:
    // without it gltfpack drops bones that carry no weight (RobotExpressive's LowerLegL_end),
    // and the baker would end the leg elsewhere.
    await pack(['-cc', '-kn', '-i', input, '-o', output], {
        read: (path) => readFileSync(path),
        write: (path, data) => writeAtomically(path, data),
    });
}

async function main() {
    const [dataDir, outDir] = process.argv.slice(2);
    if (!dataDir || !outDir) {
        console.error('usage: node compress_fixtures.mjs DATA_DIR OUT_DIR');
        process.exit(2);
    }
    mkdirSync(outDir, { recursive: true });
    for (const file of readdirSync(dataDir).sort()) {
        const ext = extname(file);
        if (ext !== '.glb' && ext !== '.gltf') continue;
        const input = join(dataDir, file);
        const stem = join(outDir, basename(file, ext));
        await draco(input, `${stem}.draco.glb`);
        await meshopt(input, `${stem}.meshopt${ext}`);
        console.log(`compressed ${file}`);
    }
}

main().catch((error) => {
    console.error(`compress_fixtures: ${error?.stack ?? error}`);
    process.exit(1);
});
