// Runs the Khronos glTF validator on a file and on the file it was made from, for
// tests/tools/gltf_sweep_test.cpp:
//
//   node validate_added.mjs IN.glb OUT.glb
//
// Prints OUT's counts and every error or warning OUT has that IN has not (same code, place and
// message), one a line; exits 1 when there is any, 2 when a file cannot be read or validated.
// Fixtures may have errors of their own (RiggedFigure's weights do not sum to 1): what OUT adds
// is what is judged.
import { readFileSync } from 'node:fs';

import { validateBytes } from 'gltf-validator';

if (process.argv.length !== 4) {
    console.error('usage: node validate_added.mjs IN.glb OUT.glb');
    process.exit(2);
}
async function issues(file) {
    try {
        return (await validateBytes(new Uint8Array(readFileSync(file)), { uri: file })).issues;
    } catch (error) {
        console.error(`validate_added: ${file}: ${error}`);
        process.exit(2);
    }
}
const key = (m) => `${m.code} at ${m.pointer ?? m.offset}: ${m.message}`;
const [before, after] = await Promise.all(process.argv.slice(2).map(issues));
const known = new Set(before.messages.map(key));
const added = after.messages.filter((m) => m.severity <= 1 && !known.has(key(m)));
console.log(
    `${process.argv[3]}: ${after.numErrors} errors, ${after.numWarnings} warnings, ` +
        `${after.numInfos} infos; ${added.length} errors or warnings its input has not`,
);
for (const m of added) console.log(`  ${m.severity === 0 ? 'error' : 'warning'} ${key(m)}`);
process.exit(added.length > 0 ? 1 : 0);
