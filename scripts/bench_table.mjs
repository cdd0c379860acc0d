// Reads Google Benchmark JSON (with repetitions) on stdin and prints the medians of the crowd
// benchmarks as Markdown tables: per character, crowd size and threading, each deformer's frame
// time and its ratio to linear blend skinning measured in the same run (the sweep as characters
// get it, keeping volume, and without its volume pass, with that pass's share of the frame); then, when the GPU
// benchmarks ran, the same for the GPU backend (GPU time) with the CPU's time in the uploads.
import { readFileSync } from 'node:fs';

const report = JSON.parse(readFileSync(0, 'utf8'));
const medians = report.benchmarks.filter((b) => b.aggregate_name === 'median');
const format = (us) => (us >= 1000 ? `${(us / 1000).toFixed(2)} ms` : `${us.toFixed(1)} µs`);
const ratioTo = (r, mode) =>
  r[mode] !== undefined ? `${format(r[mode])} (${(r[mode] / r.LinearBlend).toFixed(2)})` : '–';
const size = (characters, r) => `${characters} (${Math.round(r.vertices).toLocaleString('en')})`;

// Groups the medians matching `pattern` (groups: prefix variant, mode, characters) by `key`.
function collect(pattern, key, value) {
  const rows = new Map();
  for (const b of medians) {
    const m = pattern.exec(b.run_name);
    if (!m) continue;
    const k = key(m);
    if (!rows.has(k)) rows.set(k, { vertices: b.vertices, threads: b.threads, label: b.label });
    rows.get(k)[m[2]] = value(m, b);
  }
  return rows;
}

// Wall-clock time for the threaded runs, CPU time for one thread; the character is the prefix.
const cpu = new Map();
for (const b of medians) {
  const m = /^BM_(\w+?)Crowd(AllThreads)?_(\w+)\/(\d+)/.exec(b.run_name);
  if (!m || m[1] === 'Gpu') continue;
  const [, character, allThreads, deformer, count] = m;
  const key = `${character}|${count}|${allThreads ? 'all' : 1}`;
  if (!cpu.has(key)) cpu.set(key, { character, count, vertices: b.vertices, threads: b.threads });
  cpu.get(key)[deformer] = allThreads ? b.real_time : b.cpu_time;
}
console.log('| character | characters (vertices) | threads | LBS | sweep (× LBS) | ' +
            'sweep without volume (× LBS) | volume pass | DQS (× LBS) |');
console.log('|---|---|---|---|---|---|---|---|');
const volumeShare = (r) =>
  r.Sweep !== undefined && r.SweepNoVolume !== undefined
    ? `${(100 * (r.Sweep - r.SweepNoVolume) / r.Sweep).toFixed(1)} %` : '–';
// Repetitions run interleaved, so the medians arrive in no set order: by character, then one
// thread before all, then crowd size.
const order = (r) => [r.character, r.threads, Number(r.count)];
const before = (a, b) => {
  const [x, y] = [order(a), order(b)];
  for (let i = 0; i < x.length; ++i) if (x[i] !== y[i]) return x[i] < y[i] ? -1 : 1;
  return 0;
};
for (const r of [...cpu.values()].sort(before))
  console.log(`| ${r.character} | ${size(r.count, r)} | ${r.threads} | ${format(r.LinearBlend)} | ` +
              `${ratioTo(r, 'Sweep')} | ${ratioTo(r, 'SweepNoVolume')} | ${volumeShare(r)} | ` +
              `${ratioTo(r, 'DualQuaternion')} |`);

// The GPU benchmarks report GPU time as their (manual) real time; update_cpu_us is the CPU's side.
const gpu = collect(/^BM_GpuCrowd()_(\w+)\/(\d+)/, (m) => m[3], (m, b) => b.real_time);
const gpuCpu = collect(/^BM_GpuCrowd()_(\w+)\/(\d+)/, (m) => m[3], (m, b) => b.update_cpu_us);
const skipped = report.benchmarks.find((b) => b.name.startsWith('BM_GpuCrowd') && b.error_occurred);
if (gpu.size > 0) {
  const label = [...gpu.values()][0].label;
  console.log(`\nGPU backend (${label || 'unknown renderer'}): GPU time per frame from ` +
              'GL timestamps; CPU in update() is the uploads and dispatch submission.' +
              (/llvmpipe|softpipe/.test(label || '') ?
                 ' llvmpipe runs on the CPU: a smoke test, not GPU numbers.' : ''));
  console.log('| characters (vertices) | LBS | sweep (× LBS) | DQS (× LBS) | LBS vertices/s | ' +
              'CPU in update(): LBS / sweep / DQS |');
  console.log('|---|---|---|---|---|---|');
  for (const [characters, r] of [...gpu].sort((a, b) => Number(a[0]) - Number(b[0]))) {
    const c = gpuCpu.get(characters);
    const rate = (r.vertices / (r.LinearBlend * 1e-6) / 1e6).toFixed(0);
    const host = ['LinearBlend', 'Sweep', 'DualQuaternion']
      .map((mode) => (c[mode] !== undefined ? format(c[mode]) : '–')).join(' / ');
    console.log(`| ${size(characters, r)} | ${format(r.LinearBlend)} | ${ratioTo(r, 'Sweep')} | ` +
                `${ratioTo(r, 'DualQuaternion')} | ${rate} M | ${host} |`);
  }
} else if (skipped) {
  console.log(`\nGPU backend skipped: ${skipped.error_message}`);
}

// An edit of one limb's detail (not per frame).
const edits = medians.filter((b) => /^BM_\w+DetailEdit/.test(b.run_name));
if (edits.length > 0) {
  console.log('\nEditing one limb\'s detail (set_detail: its lattices through OpenSubdiv, its ' +
              'vertices redrawn):');
  console.log('| character | limb vertices | one edit |');
  console.log('|---|---|---|');
  for (const b of edits) {
    const gpuEdit = /^BM_GpuDetailEdit/.test(b.run_name);
    const who = gpuEdit ? `mannequiny on the GPU (update_detail; ${b.label})`
                        : /^BM_(\w+?)DetailEdit/.exec(b.run_name)[1];
    console.log(`| ${who} | ${b['limb vertices']} | ${format(gpuEdit ? b.real_time : b.cpu_time)} |`);
  }
}
