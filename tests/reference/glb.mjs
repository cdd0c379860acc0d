// The GLB container (glTF 2.0 §4.4) for the reference scripts: its JSON and first BIN chunk, and
// a GLB made of them (chunks padded to 4 bytes, JSON with spaces).
export const GLB_MAGIC = 0x46546c67;
const CHUNK_JSON = 0x4e4f534a;
const CHUNK_BIN = 0x004e4942;

export function splitGlb(bytes) {
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    let json = null;
    let bin = null;
    for (let at = 12; at + 8 <= bytes.byteLength;) {
        const length = view.getUint32(at, true);
        const type = view.getUint32(at + 4, true);
        const data = bytes.subarray(at + 8, at + 8 + length);
        if (type === CHUNK_JSON) json = JSON.parse(new TextDecoder().decode(data));
        else if (type === CHUNK_BIN && bin === null) bin = data;
        at += 8 + length;
    }
    if (json === null) throw new Error('the GLB has no JSON chunk');
    return { json, bin };
}

function padded(bytes, fill) {
    const out = new Uint8Array((bytes.byteLength + 3) & ~3).fill(fill);
    out.set(bytes);
    return out;
}

export function joinGlb(json, bin) {
    const chunks = [[CHUNK_JSON, padded(new TextEncoder().encode(JSON.stringify(json)), 0x20)]];
    if (bin !== null) chunks.push([CHUNK_BIN, padded(bin, 0)]);
    const total = 12 + chunks.reduce((n, [, data]) => n + 8 + data.byteLength, 0);
    const out = new Uint8Array(total);
    const view = new DataView(out.buffer);
    view.setUint32(0, GLB_MAGIC, true);
    view.setUint32(4, 2, true);
    view.setUint32(8, total, true);
    let at = 12;
    for (const [type, data] of chunks) {
        view.setUint32(at, data.byteLength, true);
        view.setUint32(at + 4, type, true);
        out.set(data, at + 8);
        at += 8 + data.byteLength;
    }
    return out.buffer;
}
