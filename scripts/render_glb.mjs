// A tiny offline rasterizer for pictures in the docs until sweepskin has a renderer: front views
// (+z towards the camera, orthographic) of the triangles in .glb files, flat-shaded, z-buffered.
//
//   node scripts/render_glb.mjs [--z-up] OUT.png HEIGHT PANEL [PANEL...]
//
// --z-up views a Z-up file (a scan's own coordinates) from -y instead. Point primitives (a point
// cloud's torso) are drawn as dots.
// A PANEL is FILE.glb[=RRGGBB], or several joined by commas drawn together; panels stand side by
// side at one scale. Node transforms are ignored: `sweepskin export` writes its meshes at the
// origin, and a skinned mesh's stored positions are its bind pose.
import { readFileSync, writeFileSync } from 'node:fs';
import { deflateSync } from 'node:zlib';

// PNG's CRC-32 (zlib.crc32 needs Node 20.15; Debian 12 ships Node 18).
const crcTable = Array.from({ length: 256 }, (_, n) => {
    let c = n;
    for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    return c >>> 0;
});
function crc32(bytes) {
    let c = 0xffffffff;
    for (const b of bytes) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8);
    return (c ^ 0xffffffff) >>> 0;
}

const components = { 5121: [1, 'readUInt8'], 5123: [2, 'readUInt16LE'],
                     5125: [4, 'readUInt32LE'], 5126: [4, 'readFloatLE'] };

function triangles(file, color) {
    const glb = readFileSync(file), jsonLength = glb.readUInt32LE(12);
    const gltf = JSON.parse(glb.toString('utf8', 20, 20 + jsonLength));
    const bin = glb.subarray(28 + jsonLength);
    const read = (index) => {
        const a = gltf.accessors[index], view = gltf.bufferViews[a.bufferView];
        const width = { SCALAR: 1, VEC3: 3 }[a.type], [bytes, get] = components[a.componentType];
        const stride = view.byteStride || width * bytes;
        const start = (view.byteOffset || 0) + (a.byteOffset || 0);
        return Array.from({ length: a.count * width }, (_, i) =>
            bin[get](start + Math.floor(i / width) * stride + (i % width) * bytes));
    };
    const out = [];
    for (const mesh of gltf.meshes)
        for (const primitive of mesh.primitives) {
            const p = read(primitive.attributes.POSITION);
            if (zUp)
                for (let i = 0; i < p.length; i += 3) [p[i + 1], p[i + 2]] = [p[i + 2], -p[i + 1]];
            if (primitive.mode === 0) {
                for (let i = 0; i < p.length; i += 3) out.push({ v: [p.slice(i, i + 3)], color });
                continue;
            }
            const indices = primitive.indices === undefined ? [...Array(p.length / 3).keys()]
                                                            : read(primitive.indices);
            for (let t = 0; t + 2 < indices.length; t += 3) {
                const v = [0, 1, 2].map((k) => p.slice(3 * indices[t + k], 3 * indices[t + k] + 3));
                out.push({ v, color });
            }
        }
    return out;
}

const args = process.argv.slice(2), zUp = args[0] === '--z-up';
const [out, height, ...panelArgs] = zUp ? args.slice(1) : args;
const panels = panelArgs.map((panel) => panel.split(',').flatMap((item) => {
    const [file, hex = 'cccccc'] = item.split('=');
    return triangles(file, [0, 2, 4].map((i) => parseInt(hex.slice(i, i + 2), 16)));
}));
const lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
for (const t of panels.flat())
    for (const v of t.v)
        for (const k of [0, 1]) lo[k] = Math.min(lo[k], v[k]), hi[k] = Math.max(hi[k], v[k]);
const H = Number(height), margin = 0.04 * H, scale = (H - 2 * margin) / (hi[1] - lo[1]);
const panelW = Math.ceil((hi[0] - lo[0]) * scale + 2 * margin), W = panelW * panels.length;
const rgb = Buffer.alloc(W * H * 3, 255), depth = new Float64Array(W * H).fill(-Infinity);
const light = [0.3, 0.5, 0.8].map((c) => c / Math.hypot(0.3, 0.5, 0.8));
// Twice the signed area of (a, b, p).
const edge = (a, b, p) => (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);

panels.forEach((tris, panel) => {
    for (const { v, color } of tris) {
        const s = v.map(([x, y, z]) =>
            [panel * panelW + margin + (x - lo[0]) * scale, H - margin - (y - lo[1]) * scale, z]);
        if (v.length === 1) {  // a point: one pixel, half shaded
            const x = Math.floor(s[0][0]), y = Math.floor(s[0][1]), at = y * W + x;
            if (x < 0 || y < 0 || x >= W || y >= H || s[0][2] <= depth[at]) continue;
            depth[at] = s[0][2];
            for (let c = 0; c < 3; ++c) rgb[3 * at + c] = Math.round(color[c] * 0.6);
            continue;
        }
        const area = edge(s[0], s[1], s[2]);
        if (area === 0) continue;
        const a = [0, 1, 2].map((k) => v[1][k] - v[0][k]), b = [0, 1, 2].map((k) => v[2][k] - v[0][k]);
        const n = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
        // Both sides lit alike: exported limb surfaces are open tubes.
        const lambert = Math.abs(n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / Math.hypot(...n);
        const shade = 0.35 + 0.65 * lambert;
        const xs = s.map((q) => q[0]), ys = s.map((q) => q[1]);
        const x0 = Math.max(0, Math.floor(Math.min(...xs))), x1 = Math.min(W - 1, Math.ceil(Math.max(...xs)));
        const y0 = Math.max(0, Math.floor(Math.min(...ys))), y1 = Math.min(H - 1, Math.ceil(Math.max(...ys)));
        for (let y = y0; y <= y1; ++y)
            for (let x = x0; x <= x1; ++x) {
                const p = [x + 0.5, y + 0.5];
                const w = [edge(s[1], s[2], p), edge(s[2], s[0], p), edge(s[0], s[1], p)].map((e) => e / area);
                const z = w[0] * s[0][2] + w[1] * s[1][2] + w[2] * s[2][2], at = y * W + x;
                if (w.some((c) => c < 0) || z <= depth[at]) continue;
                depth[at] = z;
                for (let c = 0; c < 3; ++c) rgb[3 * at + c] = Math.round(color[c] * shade);
            }
    }
});

// PNG: 8-bit RGB, each row behind a filter byte of 0.
const chunk = (type, data) => {
    const length = Buffer.alloc(4), body = Buffer.concat([Buffer.from(type), data]), crc = Buffer.alloc(4);
    length.writeUInt32BE(data.length), crc.writeUInt32BE(crc32(body));
    return Buffer.concat([length, body, crc]);
};
const ihdr = Buffer.alloc(13);
ihdr.writeUInt32BE(W, 0), ihdr.writeUInt32BE(H, 4), ihdr.set([8, 2, 0, 0, 0], 8);
const rows = Buffer.concat(Array.from({ length: H }, (_, y) =>
    Buffer.concat([Buffer.of(0), rgb.subarray(3 * W * y, 3 * W * (y + 1))])));
writeFileSync(out, Buffer.concat([Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]), chunk('IHDR', ihdr),
                                  chunk('IDAT', deflateSync(rows)), chunk('IEND', Buffer.alloc(0))]));
