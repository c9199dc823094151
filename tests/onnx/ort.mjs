// ONNX Runtime (CPU execution provider, float32, all graph optimisations) on a graph `t4t export`
// wrote: the independent client that checks the export (tests/export/onnx_test.cpp) and the peer
// of scripts/bench_vs_onnxruntime.sh.
//   node ort.mjs run MODEL.onnx INPUT.bin BxCxHxW OUT_DIR [--threads N]
//       INPUT.bin: raw float32 (little-endian) of the "image" input; writes OUT_DIR/<output>.bin
//       (raw float32) per graph output and OUT_DIR/outputs.json ({name: dims}).
//   node ort.mjs bench MODEL.onnx BxCxHxW [--threads 2] [--runs 40] [--warmup 3]
//       prints JSON: latency_ms {median, min, max, mean}, fps, threads, runs, onnxruntime version.
// Exit status 77: onnxruntime-node is not installed (cd tests/onnx && npm ci --ignore-scripts).
import fs from 'node:fs';
import path from 'node:path';

let ort;
try {
  ort = await import('onnxruntime-node');
} catch (e) {
  console.error(`ort.mjs: onnxruntime-node is not installed (cd tests/onnx && npm ci --ignore-scripts): ${e.message}`);
  process.exit(77);
}

function fail(message) {
  console.error(`ort.mjs: ${message}`);
  process.exit(2);
}

function parseDims(text) {
  const dims = text.split('x').map(Number);
  if (dims.length !== 4 || dims.some((d) => !Number.isInteger(d) || d <= 0))
    fail(`'${text}' is not BxCxHxW (e.g. 1x3x512x512)`);
  return dims;
}

function option(args, name, fallback) {
  const i = args.indexOf(name);
  if (i < 0) return fallback;
  const v = Number(args[i + 1]);
  if (!Number.isInteger(v) || v < 1) fail(`${name} '${args[i + 1]}': expected a positive integer`);
  args.splice(i, 2);
  return v;
}

async function session(model, threads) {
  if (!fs.existsSync(model)) fail(`model '${model}' not found`);
  return ort.InferenceSession.create(model, {
    executionProviders: ['cpu'],
    graphOptimizationLevel: 'all',
    intraOpNumThreads: threads,
    interOpNumThreads: 1,
    executionMode: 'sequential',
  });
}

function randomInput(dims) {
  const n = dims.reduce((a, b) => a * b, 1);
  const data = new Float32Array(n);
  let s = 12345;
  for (let i = 0; i < n; ++i) {
    s = (s * 1103515245 + 12345) % 2147483648;
    data[i] = (s / 2147483648) * 4 - 2;
  }
  return new ort.Tensor('float32', data, dims);
}

async function run(args) {
  const threads = option(args, '--threads', 1);
  if (args.length !== 4) fail('usage: node ort.mjs run MODEL.onnx INPUT.bin BxCxHxW OUT_DIR [--threads N]');
  const [model, inputFile, dimsText, outDir] = args;
  const dims = parseDims(dimsText);
  const bytes = fs.readFileSync(inputFile);
  const expected = dims.reduce((a, b) => a * b, 1) * 4;
  if (bytes.length !== expected) fail(`'${inputFile}' has ${bytes.length} bytes, expected ${expected} for ${dimsText} float32`);
  const data = new Float32Array(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.length));
  const s = await session(model, threads);
  const results = await s.run({ [s.inputNames[0]]: new ort.Tensor('float32', data, dims) });
  fs.mkdirSync(outDir, { recursive: true });
  const shapes = {};
  for (const name of s.outputNames) {
    const t = results[name];
    fs.writeFileSync(path.join(outDir, `${name}.bin`), Buffer.from(t.data.buffer, t.data.byteOffset, t.data.byteLength));
    shapes[name] = t.dims;
  }
  fs.writeFileSync(path.join(outDir, 'outputs.json'), JSON.stringify(shapes));
  console.log(JSON.stringify({ outputs: shapes, onnxruntime: ort.env.versions?.node ?? 'unknown' }));
}

async function bench(args) {
  const threads = option(args, '--threads', 2);
  const runs = option(args, '--runs', 40);
  const warmup = option(args, '--warmup', 3);
  if (args.length !== 2) fail('usage: node ort.mjs bench MODEL.onnx BxCxHxW [--threads 2] [--runs 40] [--warmup 3]');
  const [model, dimsText] = args;
  const s = await session(model, threads);
  const feeds = { [s.inputNames[0]]: randomInput(parseDims(dimsText)) };
  for (let i = 0; i < warmup; ++i) await s.run(feeds);
  const times = [];
  for (let i = 0; i < runs; ++i) {
    const t0 = process.hrtime.bigint();
    await s.run(feeds);
    times.push(Number(process.hrtime.bigint() - t0) / 1e6);
  }
  times.sort((a, b) => a - b);
  const median = runs % 2 ? times[(runs - 1) / 2] : (times[runs / 2 - 1] + times[runs / 2]) / 2;
  const mean = times.reduce((a, b) => a + b, 0) / runs;
  console.log(JSON.stringify({
    onnxruntime: ort.env.versions?.node ?? 'unknown',
    threads, runs, input: dimsText,
    latency_ms: { median, min: times[0], max: times[runs - 1], mean },
    fps: 1000 / median,
  }));
}

const [mode, ...rest] = process.argv.slice(2);
if (mode === 'run') await run(rest);
else if (mode === 'bench') await bench(rest);
else fail('usage: node ort.mjs run|bench ... (see the comment at the top of this file)');
