// Reads Google Benchmark JSON (with repetitions) on stdin and prints the medians of the crowd
// benchmarks as a Markdown table: per crowd size and threading, each deformer's frame time and
// its ratio to linear blend skinning measured in the same run.
import { readFileSync } from 'node:fs';

const report = JSON.parse(readFileSync(0, 'utf8'));
const medians = report.benchmarks.filter((b) => b.aggregate_name === 'median');
const rows = new Map();  // "characters, threads" -> { mode: microseconds }
for (const b of medians) {
  const m = /^BM_MannequinyCrowd(AllThreads)?_(\w+)\/(\d+)/.exec(b.run_name);
  if (!m) continue;
  const key = `${m[3]}|${m[1] ? 'all' : 1}`;
  if (!rows.has(key)) rows.set(key, { vertices: b.vertices, threads: b.threads });
  // Wall-clock time for the threaded runs, CPU time for one thread.
  rows.get(key)[m[2]] = m[1] ? b.real_time : b.cpu_time;
}
const format = (us) => (us >= 1000 ? `${(us / 1000).toFixed(2)} ms` : `${us.toFixed(1)} µs`);
console.log('| characters (vertices) | threads | LBS | sweep (× LBS) | DQS (× LBS) |');
console.log('|---|---|---|---|---|');
for (const [key, r] of rows) {
  const [characters] = key.split('|');
  const ratio = (mode) => (r[mode] ? `${format(r[mode])} (${(r[mode] / r.LinearBlend).toFixed(2)})` : '–');
  console.log(`| ${characters} (${Math.round(r.vertices).toLocaleString('en')}) | ${r.threads} | ` +
              `${format(r.LinearBlend)} | ${ratio('Sweep')} | ${ratio('DualQuaternion')} |`);
}
