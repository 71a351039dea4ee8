// The report in a real browser (CTest viewer/browser): makes a small
// synthetic specimen, runs `ento3d run` on it, loads report/index.html from
// file:// and through `ento3d view` in headless Debian chromium driven by
// playwright-core, and checks that the 3D viewer drew the model (pixels
// differ from the background), the measurements table is there and the
// console shows no error. Saves a screenshot as the test's artefact.
// Missing chromium or node_modules fails the test: CI installs both with
// scripts/setup.
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const args = {};
for (let i = 2; i + 1 < process.argv.length; i += 2)
  args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const chromiumPath = '/usr/bin/chromium';

function fail(message) {
  console.error(`viewer/browser: FAILED: ${message}`);
  process.exit(1);
}

function run(argv) {
  const result = spawnSync(args.ento3d, argv, { encoding: 'utf8' });
  if (result.status !== 0)
    fail(`ento3d ${argv.join(' ')} exited ${result.status}:\n${result.stdout}\n${result.stderr}`);
  return result.stdout;
}

if (!args.ento3d || !args.work || !args.screenshot)
  fail('usage: report_browser_test.mjs --ento3d BIN --work DIR --screenshot PNG');
if (!fs.existsSync(chromiumPath))
  fail(`${chromiumPath} is missing: install Debian's chromium (scripts/setup does)`);
let chromium;
try {
  chromium = createRequire(path.join(here, '..', 'package.json'))('playwright-core').chromium;
} catch (error) {
  fail(`playwright-core is missing from viewer/node_modules: run scripts/setup ` +
       `(it runs npm ci in viewer/) - ${error.message}`);
}

// A small specimen through the whole pipeline. A folder left by an earlier
// run of this test is reused: `ento3d run` skips what is up to date, and the
// report is always made again by this build.
const folder = path.join(args.work, 'specimen');
if (!fs.existsSync(path.join(folder, 'rig.yaml'))) {
fs.rmSync(args.work, { recursive: true, force: true });
run(['synth', '--out', folder, '--views', '2x12', '--width', '240', '--height', '180',
     '--slices', '2']);
fs.appendFileSync(path.join(folder, 'rig.yaml'),
                  '\npipeline:\n  refine: {refiner: none}\n  mesh: {colour-views: 8}\n');
}
run(['run', folder, '--force', 'report']);
const report = path.join(folder, 'report', 'index.html');
if (!fs.existsSync(report)) fail(`${report} was not written`);

const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'ento3d-chromium-'));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: chromiumPath,
  headless: true,
  viewport: { width: 1200, height: 900 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic',
         '--no-first-run', '--disable-background-networking',
         '--disable-component-update', '--disable-sync',
         // WebGL on the CPU (SwiftShader): there is no GPU in CI.
         '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const problems = [];
try {
  const page = await context.newPage();
  page.on('console', (message) => {
    if (message.type() === 'error')
      problems.push(`console error: ${message.text()} (${message.location().url})`);
  });
  page.on('pageerror', (error) => problems.push(`page error: ${error.message}`));
  // Nothing may be fetched from the network: the report is self-contained.
  let viewUrl = '';
  await page.route(/^https?:/, (route) => {
    if (!route.request().url().startsWith(viewUrl || 'http://127.0.0.1:'))
      problems.push(`network request: ${route.request().url()}`);
    route.continue();
  });

  async function check(url, label) {
    await page.goto(url);
    await page.waitForSelector('body[data-viewer-ready="true"]', { timeout: 120000 });
    const rows = await page.locator('#measurements tr').count();
    if (rows < 3) problems.push(`${label}: measurements table has ${rows} rows`);
    const pixels = await page.evaluate(() => {
      const canvas = document.getElementById('viewer-canvas');
      const copy = document.createElement('canvas');
      copy.width = canvas.width;
      copy.height = canvas.height;
      const context = copy.getContext('2d');
      context.drawImage(canvas, 0, 0);
      const data = context.getImageData(0, 0, copy.width, copy.height).data;
      let drawn = 0;
      for (let i = 0; i < data.length; i += 4) {
        const d = Math.abs(data[i] - 0x1d) + Math.abs(data[i + 1] - 0x20) +
                  Math.abs(data[i + 2] - 0x24);
        if (d > 40) ++drawn;
      }
      return { drawn, total: data.length / 4,
               status: document.getElementById('viewer-status').textContent };
    });
    console.log(`${label}: ${pixels.drawn} of ${pixels.total} canvas pixels drawn (${pixels.status})`);
    if (pixels.total === 0 || pixels.drawn < 0.002 * pixels.total)
      problems.push(`${label}: the viewer canvas is (nearly) empty: ${pixels.drawn} pixels; ${pixels.status}`);
    if (!/mesh/.test(pixels.status)) problems.push(`${label}: no mesh in the viewer: ${pixels.status}`);
  }

  await check(pathToFileURL(report).href, 'file://');
  fs.mkdirSync(path.dirname(args.screenshot), { recursive: true });
  await page.screenshot({ path: args.screenshot, fullPage: false });
  console.log(`screenshot: ${args.screenshot}`);

  // The same page from `ento3d view` (127.0.0.1, any free port).
  const server = spawn(args.ento3d, ['view', folder, '--port', '0']);
  viewUrl = await new Promise((resolve, reject) => {
    let out = '';
    server.stdout.on('data', (chunk) => {
      out += chunk;
      const match = out.match(/http:\/\/127\.0\.0\.1:\d+\//);
      if (match) resolve(match[0]);
    });
    server.on('exit', (code) => reject(new Error(`ento3d view exited ${code}`)));
    setTimeout(() => reject(new Error('ento3d view printed no URL')), 20000);
  });
  try {
    await check(viewUrl, 'ento3d view');
  } finally {
    server.kill('SIGTERM');
  }
} finally {
  await context.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
if (problems.length) fail(problems.join('\n'));
console.log('viewer/browser: passed');
