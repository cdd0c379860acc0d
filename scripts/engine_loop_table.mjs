// Reads Google Benchmark JSON (BM_EngineLoop_*, with repetitions) on stdin and prints the medians
// as a Markdown table: per thread count each mode's wall-clock time a step, its ratio to linear
// blend skinning in the same run and its vertices per second, what the volume pass adds to the
// sweep's step without it, and two threads' speed-up over one.
import { readFileSync } from 'node:fs';

const report = JSON.parse(readFileSync(0, 'utf8'));
const rows = new Map();  // threads -> mode -> median
for (const b of report.benchmarks) {
  const m = /^BM_EngineLoop_(\w+)\/(\d+)/.exec(b.run_name);
  if (!m || b.aggregate_name !== 'median') continue;
  if (!rows.has(m[2])) rows.set(m[2], {});
  rows.get(m[2])[m[1]] = { ms: b.real_time, rate: b['vertices/s'] };
}
const cell = (r, mode) => {
  const x = r[mode];
  if (!x) return '–';
  const ratio = mode === 'LinearBlend' ? '' : ` (${(x.ms / r.LinearBlend.ms).toFixed(3)})`;
  return `${x.ms.toFixed(2)} ms${ratio}, ${(x.rate / 1e6).toFixed(0)} M/s`;
};
const modes = ['LinearBlend', 'Sweep', 'SweepNoVolume', 'Mixed'];
console.log('| threads | LBS | sweep (× LBS) | sweep without volume (× LBS) | volume pass (on top) | ' +
            'mixed (× LBS) |');
console.log('|---|---|---|---|---|---|');
for (const [threads, r] of [...rows].sort((a, b) => a[0] - b[0])) {
  const volume = r.Sweep && r.SweepNoVolume
    ? `${(100 * (r.Sweep.ms - r.SweepNoVolume.ms) / r.SweepNoVolume.ms).toFixed(1)} %` : '–';
  console.log(`| ${threads} | ${cell(r, 'LinearBlend')} | ${cell(r, 'Sweep')} | ` +
              `${cell(r, 'SweepNoVolume')} | ${volume} | ${cell(r, 'Mixed')} |`);
}
const one = rows.get('1'), two = rows.get('2');
if (one && two)
  console.log('\nTwo threads over one: ' +
              modes.filter((m) => one[m] && two[m])
                .map((m) => `${m} ${(one[m].ms / two[m].ms).toFixed(2)} ×`).join(', '));
