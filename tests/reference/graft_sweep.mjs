// Carries the SWEEPSKIN_ellipsoidal_sweep extension of one .glb over into another, as a tool that
// keeps unknown extensions through a rewrite of the file would, for tests/tools/gltf_sweep_test.cpp:
//
//   node graft_sweep.mjs FROM.glb TO.glb OUT.glb
//
// OUT is TO with FROM's extension and its payload appended to TO's binary chunk as a new buffer
// view; the extension's fingerprint stays FROM's, so sweepskin must refuse OUT where TO's nodes or
// vertex data differ from FROM's.
import { readFileSync, writeFileSync } from 'node:fs';

import { joinGlb, splitGlb } from './glb.mjs';

const NAME = 'SWEEPSKIN_ellipsoidal_sweep';

if (process.argv.length !== 5) {
    console.error('usage: node graft_sweep.mjs FROM.glb TO.glb OUT.glb');
    process.exit(2);
}
const [fromPath, toPath, outPath] = process.argv.slice(2);
const from = splitGlb(new Uint8Array(readFileSync(fromPath)));
const to = splitGlb(new Uint8Array(readFileSync(toPath)));
const extension = from.json.extensions?.[NAME];
if (!extension) {
    console.error(`graft_sweep: ${fromPath} carries no ${NAME}`);
    process.exit(2);
}
const view = from.json.bufferViews[extension.bufferView];
const payload = from.bin.subarray(view.byteOffset ?? 0, (view.byteOffset ?? 0) + view.byteLength);

const offset = (to.json.buffers[0].byteLength + 3) & ~3;
const bin = new Uint8Array(offset + payload.byteLength);
bin.set(to.bin.subarray(0, to.json.buffers[0].byteLength));
bin.set(payload, offset);
to.json.buffers[0].byteLength = bin.byteLength;
to.json.bufferViews.push({ buffer: 0, byteOffset: offset, byteLength: payload.byteLength });
to.json.extensions = { ...to.json.extensions, [NAME]: { ...extension, bufferView: to.json.bufferViews.length - 1 } };
to.json.extensionsUsed = [...(to.json.extensionsUsed ?? []), NAME];
writeFileSync(outPath, new Uint8Array(joinGlb(to.json, bin)));
