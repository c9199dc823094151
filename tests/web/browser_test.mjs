// The phone page of `t4t assist --serve` in a real browser: Debian's headless Chromium driven by
// puppeteer-core (never a downloaded browser). It plays a simulated walk in real time and checks
// that the page loads, the view updates, each message of the engine shows within one cycle (2 s),
// pressing Mute mutes the engine (event log: {"command":"mute","source":"web"}, nothing spoken after)
// and a request without the token is refused. Writes docs/web_page.png.
//   node tests/web/browser_test.mjs [BUILD_DIR]      (exit 77: skipped, no chromium or puppeteer-core)
import { spawn, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '..', '..');
const build = path.resolve(process.argv[2] || process.env.T4T_BUILD_DIR || path.join(root, 'build'));
const chromium = process.env.CHROMIUM || '/usr/bin/chromium';
const screenshot = process.env.T4T_WEB_SCREENSHOT || path.join(root, 'docs', 'web_page.png');
const FRAMES = Number(process.env.T4T_WEB_FRAMES || 120);

function skip(why) {
  console.log('SKIP: ' + why);
  process.exit(77);
}
if (!fs.existsSync(chromium)) skip(`${chromium} is missing (apt-get install chromium; scripts/install_deps.sh does)`);
let puppeteer;
try {
  puppeteer = (await import('puppeteer-core')).default;
} catch (e) {
  skip('puppeteer-core is not installed (cd tests/web && npm ci)');
}
const t4t = path.join(build, 't4t');
if (!fs.existsSync(t4t)) throw new Error(`no ${t4t}: build t4t_cli first`);

const failures = [];
const check = (ok, what) => {
  console.log((ok ? 'ok   ' : 'FAIL ') + what);
  if (!ok) failures.push(what);
};
const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
async function until(what, fn, timeoutMs) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const v = await fn();
    if (v) return v;
    if (Date.now() > end) throw new Error('timed out waiting for ' + what);
    await sleep(50);
  }
}
const freePort = () => new Promise((ok, bad) => {
  const s = net.createServer();
  s.on('error', bad);
  s.listen(0, '127.0.0.1', () => { const p = s.address().port; s.close(() => ok(p)); });
});

// ---- a replay walk with colour: `t4t sim walk`, its ground truth as replay:DIR, rgb/ beside it
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 't4t_web_'));
execFileSync(t4t, ['sim', 'walk', '--out', path.join(tmp, 'W'), '--walks', '1', '--frames', String(FRAMES),
                   '--size', '120x160', '--threads', '2'], { stdio: 'ignore' });
const walk = path.join(tmp, 'W', 'walk_000');
const gt = path.join(walk, 'gt');
fs.mkdirSync(path.join(gt, 'rgb'), { recursive: true });
for (const line of fs.readFileSync(path.join(gt, 'frames.txt'), 'utf8').split('\n')) {
  const [name, seconds] = line.trim().split(/\s+/);
  if (!name || !seconds) continue;
  const colour = path.join(walk, 'rgb', Number(seconds).toFixed(6) + '.png');
  if (fs.existsSync(colour)) fs.copyFileSync(colour, path.join(gt, 'rgb', name + '.png'));
}
const eventsPath = path.join(tmp, 'events.jsonl');

// ---- the browser first (it is the slow one to start), then the run
const profile = fs.mkdtempSync(path.join(tmp, 'chromium-'));
const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync',
         '--disable-dev-shm-usage', `--user-data-dir=${profile}`],
});
let child;
let code = 1;
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 430, height: 1500, deviceScaleFactor: 1 });  // a phone, tall enough for all of it
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  let running = true;  // once the run has ended, the page's lost connection is expected (also a stream the
  // server cuts while it stops: ERR_INCOMPLETE_CHUNKED_ENCODING)
  page.on('console', (m) => { if (m.type() === 'error' && running && !/ERR_CONNECTION_REFUSED|ERR_EMPTY_RESPONSE|ERR_INCOMPLETE_CHUNKED_ENCODING/.test(m.text())) pageErrors.push(m.text()); });

  const port = await freePort();
  child = spawn(t4t, ['assist', '--source', 'replay:' + gt, '--realtime', '--serve', `127.0.0.1:${port}`,
                      '--events', eventsPath, '--speech', 'wav:' + path.join(tmp, 'speech'), '--haptic', 'log'],
                { stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  child.stderr.on('data', (d) => { stderr += d; });
  child.stdout.on('data', () => {});
  const exited = new Promise((ok) => child.on('exit', (c) => { running = false; ok(c); }));
  const url = await until('the URL on stderr', () => (stderr.match(/http:\/\/127\.0\.0\.1:\d+\/\?token=[0-9a-f]{32}/) || [])[0], 20000);
  const started = Date.now();
  console.log('page: ' + url.replace(/token=.*/, 'token=…'));

  // no token, a wrong one: refused
  const base = `http://127.0.0.1:${port}`;
  check((await fetch(base + '/')).status === 403, 'a request without the token gets 403');
  check((await fetch(base + '/api/state?token=' + '0'.repeat(32))).status === 403, 'a wrong token gets 403');
  check((await fetch(base + '/api/command', { method: 'POST', body: '{"command":"mute"}' })).status === 403,
        'a command without the token gets 403');

  await page.goto(url, { waitUntil: 'domcontentloaded' });
  check((await page.title()) === 't4t assist', 'the page loads');

  // the view updates: new frames, and the picture itself changes
  await until('two frames shown', () => page.evaluate(() => window.t4t && window.t4t.frames >= 2), 10000);
  const shot1 = await (await page.$('#view')).screenshot();
  const seq1 = await page.evaluate(() => window.t4t.seq);
  await until('more frames', () => page.evaluate((s) => window.t4t.seq >= s + 10, seq1), 5000);
  const shot2 = await (await page.$('#view')).screenshot();
  const seq2 = await page.evaluate(() => window.t4t.seq);
  check(seq2 > seq1 && !Buffer.from(shot1).equals(Buffer.from(shot2)), `the view updates (frame ${seq1} -> ${seq2}, the image changed)`);

  // the first message, then Mute
  const firstMessage = await until('a message on the page',
    () => page.evaluate(() => window.t4t.events.find((e) => e.kind === 'message')), 8000);
  check(true, `message on the page: "${firstMessage.data.text}" at t=${firstMessage.data.t}`);
  await until('the message shown in large text',
    () => page.evaluate(() => document.getElementById('last-message').textContent !== '—'), 2000);
  await page.screenshot({ path: screenshot, fullPage: true });
  const pressed = Date.now();
  await page.click('button[data-command="mute"]');
  const ack = await until('the mute command on the page', () => page.evaluate(() =>
    window.t4t.events.find((e) => e.kind === 'command' && e.data.command === 'mute' && e.data.source === 'web')), 3000);
  check(true, `Mute pressed; the engine's command line came back after ${ack.arrived_ms - pressed} ms`);
  await until('the muted badge', () => page.evaluate(() => !document.getElementById('muted-badge').hidden), 2000);

  const exitCode = await Promise.race([exited, sleep(FRAMES * 100 + 30000).then(() => 'timeout')]);
  check(exitCode === 0, `t4t assist ended normally (${exitCode})`);
  const shown = await page.evaluate(() => window.t4t.events);
  check(pageErrors.length === 0, 'no script errors on the page' + (pageErrors.length ? ': ' + pageErrors.join('; ') : ''));

  // ---- the event log against the page
  const log = fs.readFileSync(eventsPath, 'utf8').split('\n').filter(Boolean).map((l) => JSON.parse(l));
  const mute = log.find((l) => l.command === 'mute' && l.source === 'web');
  check(!!mute, 'the event log has {"command":"mute","source":"web"}' + (mute ? ` at t=${mute.t}` : ''));
  const messages = log.filter((l) => l.function && l.text !== undefined && !l.delivery);
  const delays = [];
  for (const m of messages) {
    const on = shown.find((e) => e.kind === 'message' && e.data.t === m.t && e.data.text === m.text);
    if (!on) { check(false, `message t=${m.t} "${m.text}" never showed on the page`); continue; }
    delays.push(on.arrived_ms - on.data.server_ms);
  }
  delays.sort((a, b) => a - b);
  check(messages.length > 0 && delays.length === messages.length && delays[delays.length - 1] < 2000,
        `every message of the event log showed on the page within one cycle (2 s): ${delays.length}/${messages.length}, ` +
        `delay median ${delays[Math.floor(delays.length / 2)]} ms, max ${delays[delays.length - 1]} ms`);
  if (mute) {
    const after = messages.filter((m) => m.t > mute.t);
    const spoken = log.filter((l) => l.delivery === 'started' && l.t > mute.t && l.key !== 'ack' && !String(l.key).startsWith('fault'));
    const summary = (log.find((l) => l.summary) || {}).summary || {};
    check(after.length === 0 && spoken.length === 0,
          `nothing said after the mute (messages after: ${after.length}, spoken: ${spoken.length}; muted by the engine: ${summary.muted})`);
  }
  const dropped = ((log.find((l) => l.summary) || {}).summary || {}).frames_dropped;
  console.log(`run: ${messages.length} messages, ${shown.length} events on the page, frames dropped ${dropped}, ` +
              `${((Date.now() - started) / 1000).toFixed(1)} s; screenshot ${path.relative(root, screenshot)}`);
  code = failures.length ? 1 : 0;
} catch (e) {
  console.log('FAIL ' + (e && e.stack || e));
  code = 1;
} finally {
  if (child && child.exitCode === null) child.kill('SIGTERM');
  await browser.close().catch(() => {});
  fs.rmSync(tmp, { recursive: true, force: true });
}
if (code) console.log(`${failures.length || 1} check(s) failed`);
process.exit(code);
