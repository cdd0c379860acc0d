// Reads Google Benchmark JSON (with repetitions) on stdin and prints the medians of the crowd
// benchmarks as a Markdown table: per character, crowd size and threading, each deformer's frame
// time and its ratio to linear blend skinning measured in the same run.
import { readFileSync } from 'node:fs';

const report = JSON.parse(readFileSync(0, 'utf8'));
const rows = new Map();  // "character|characters|threads" -> { deformer: microseconds, ... }
for (const b of report.benchmarks.filter((b) => b.aggregate_name === 'median')) {
  const m = /^BM_(\w+?)Crowd(AllThreads)?_(\w+)\/(\d+)/.exec(b.run_name);
  if (!m) continue;
  const [, character, allThreads, deformer, count] = m;
  const key = `${character}|${count}|${allThreads ? 'all' : 1}`;
  if (!rows.has(key)) rows.set(key, { character, count, vertices: b.vertices, threads: b.threads });
  // Wall-clock time for the threaded runs, CPU time for one thread.
  rows.get(key)[deformer] = allThreads ? b.real_time : b.cpu_time;
}
const format = (us) => (us >= 1000 ? `${(us / 1000).toFixed(2)} ms` : `${us.toFixed(1)} µs`);
console.log('| character | characters (vertices) | threads | LBS | sweep (× LBS) | DQS (× LBS) |');
console.log('|---|---|---|---|---|---|');
for (const r of rows.values()) {
  const ratio = (d) => (r[d] ? `${format(r[d])} (${(r[d] / r.LinearBlend).toFixed(2)})` : '–');
  console.log(`| ${r.character} | ${r.count} (${Math.round(r.vertices).toLocaleString('en')}) | ` +
              `${r.threads} | ${format(r.LinearBlend)} | ${ratio('Sweep')} | ${ratio('DualQuaternion')} |`);
}
