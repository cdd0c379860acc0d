// Reads `sweepskin quality --json` reports, one per line, each tagged "<label>\t<json>", and prints
// the README's deformation tables: per character and pose, the left arm's and leg's volume and
// smallest cross-section (posed over bind) under the sweep (with its defaults), linear blend and
// dual quaternion skinning, and for bends the self-intersections and the seams' normal jumps.
import { readFileSync } from 'node:fs';

const rows = readFileSync(0, 'utf8').split('\n').filter((line) => line.includes('\t')).map((line) => {
  const [label, kind, json] = line.split('\t');
  return { label, kind, report: JSON.parse(json) };
});
const limb = (r, name) => r.report.limbs.find((l) => l.name === name);
const fixed = (x) => (Number.isFinite(x) ? x.toFixed(3) : '–');
const modes = (l, key, format = fixed) =>
  ['sweep', 'lbs', 'dqs'].map((m) => format(l.modes[m][key])).join(' / ');
const degrees = (x) => `${x.toFixed(1)}°`;

console.log('| character, bend | arm volume: sweep / LBS / DQS | leg volume | ' +
            'arm self-x: sweep / LBS / DQS | leg self-x | base surface self-x: arm / leg | ' +
            'arm seam jump: sweep / LBS | leg seam jump |');
console.log('| --- | --- | --- | --- | --- | --- | --- | --- |');
for (const r of rows.filter((row) => row.kind === 'bend')) {
  const arm = limb(r, 'arm_left'), leg = limb(r, 'leg_left');
  const seams = (l) => ['sweep', 'lbs'].map((m) => degrees(l.modes[m].normal_jump_seam_deg)).join(' / ');
  console.log(`| ${r.label} | ${modes(arm, 'volume_ratio')} | ${modes(leg, 'volume_ratio')} | ` +
              `${modes(arm, 'self_intersections', String)} | ` +
              `${modes(leg, 'self_intersections', String)} | ` +
              `${arm.base_surface.self_intersections} / ${leg.base_surface.self_intersections} | ` +
              `${seams(arm)} | ${seams(leg)} |`);
}

console.log('\n| character, pose | arm volume: sweep / LBS / DQS | arm smallest section | ' +
            'leg volume | leg smallest section |');
console.log('| --- | --- | --- | --- | --- |');
for (const r of rows.filter((row) => row.kind === 'twist')) {
  const arm = limb(r, 'arm_left'), leg = limb(r, 'leg_left');
  console.log(`| ${r.label} | ${modes(arm, 'volume_ratio')} | ${modes(arm, 'min_section_ratio')} | ` +
              `${modes(leg, 'volume_ratio')} | ${modes(leg, 'min_section_ratio')} |`);
}
