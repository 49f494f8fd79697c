// The viewer in a real browser (ctest cli.view, tests/cli_view.sh): Debian's chromium, headless,
// WebGL by SwiftShader, driven by playwright-core. Loads the page `furrow view` serves, scrubs to
// the last frame, toggles each mode; reads the normals debug view back at probe texels and
// compares them with furrow's own per-frame map (the PNG the export wrote); checks that each
// mode changes the pixels of the wrinkle region and leaves the rest within a tolerance; fails on
// a blank canvas or any console error. Writes a screenshot.
//
//   node web/test/browser_test.mjs URL EXPORT_DIR SCREENSHOT.png
// Exit 0: passed; 1: failed; 77: skipped (no chromium; said as one).
import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { inflateSync } from 'node:zlib';
import { chromium } from 'playwright-core';

const [url, exportDir, screenshot] = process.argv.slice(2);
const browserPath = process.env.FURROW_CHROMIUM || '/usr/bin/chromium';
if (!existsSync(browserPath)) {
  console.log(`browser test: skipped (no chromium at ${browserPath}; bash tools/install.sh ` +
              'installs Debian\'s)');
  process.exit(77);
}
const fail = (why) => { console.log(`browser test: FAILED: ${why}`); process.exit(1); };

// An 8-bit, non-interlaced PNG (grey, RGB or RGBA), as furrow writes its proxies.
function readPng(file) {
  const b = readFileSync(file);
  let pos = 8, width = 0, height = 0, type = 0, depth = 0;
  const idat = [];
  while (pos < b.length) {
    const n = b.readUInt32BE(pos), kind = b.toString('ascii', pos + 4, pos + 8);
    const data = b.subarray(pos + 8, pos + 8 + n);
    if (kind === 'IHDR') {
      width = data.readUInt32BE(0); height = data.readUInt32BE(4); depth = data[8]; type = data[9];
    } else if (kind === 'IDAT') idat.push(data);
    pos += 12 + n;
  }
  if (depth !== 8) throw new Error(`${file}: ${depth}-bit, expected 8`);
  const channels = { 0: 1, 2: 3, 6: 4 }[type];
  const raw = inflateSync(Buffer.concat(idat)), stride = width * channels;
  const out = new Uint8Array(height * stride);
  for (let y = 0; y < height; ++y) {
    const f = raw[y * (stride + 1)], row = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; ++x) {
      const a = x >= channels ? out[y * stride + x - channels] : 0;
      const up = y > 0 ? out[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? out[(y - 1) * stride + x - channels] : 0;
      let v = row[x];
      if (f === 1) v += a;
      else if (f === 2) v += up;
      else if (f === 3) v += (a + up) >> 1;
      else if (f === 4) {
        const p = a + up - c, pa = Math.abs(p - a), pb = Math.abs(p - up), pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? up : c;
      }
      out[y * stride + x] = v & 255;
    }
  }
  return { width, height, channels, data: out };
}

const info = JSON.parse(readFileSync(join(exportDir, 'viewer', 'viewer.json'), 'utf8'));
const W = 512, H = 512;
const browser = await chromium.launch({
  executablePath: browserPath,
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--ignore-gpu-blocklist', '--disable-background-networking', '--no-first-run'],
});
const errors = [];
try {
  const page = await browser.newPage({ viewport: { width: W, height: H } });
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(url);
  await page.evaluate(async () => { await window.furrowViewer; });
  const read = () => page.evaluate(async () => (await window.furrowViewer).readAll());

  // Not blank: the face covers part of the canvas, in more than a few colours.
  const first = await read();
  const colours = new Set();
  let lit = 0;
  for (let i = 0; i < first.data.length; i += 4) {
    colours.add(first.data.slice(i, i + 3).join(','));
    if (first.data[i] + first.data[i + 1] + first.data[i + 2] > 120) ++lit;
  }
  if (lit < 0.02 * W * H || colours.size < 50)
    fail(`a blank canvas (${lit} lit pixels, ${colours.size} colours)`);

  // The timeline is the whole take; furrow's maps are the measured frames'. An unmeasured frame
  // says so and keeps the large scale.
  const measured = info.frames.map((f, k) => (f.exact ? k : -1)).filter((k) => k >= 0);
  if (measured.length !== info.measured || measured.length < 1)
    fail(`${info.frames.length} frames on the timeline, ${measured.length} measured (${info.measured})`);
  const unmeasured = info.frames.findIndex((f) => !f.exact);
  if (unmeasured >= 0) {
    await page.locator('#frame').evaluate((el, v) => {
      el.value = String(v); el.dispatchEvent(new Event('input'));
    }, unmeasured);
    const note = await page.locator('#status').textContent();
    if (!note.includes('was not measured')) fail(`an unmeasured frame's status reads "${note}"`);
  }

  // Scrub with the slider, as a user drags it, to the measured frame whose expressions weigh
  // most.
  const weight = (f) => f.weights.reduce((a, w) => a + Math.abs(w), 0);
  const last = measured.reduce((best, k) => (weight(info.frames[k]) > weight(info.frames[best]) ? k : best),
                               measured[0]);
  if (!(weight(info.frames[last]) > 0)) fail('every measured frame of the viewer has zero weights');
  await page.locator('#frame').evaluate((el, v) => {
    el.value = String(v); el.dispatchEvent(new Event('input'));
  }, last);
  const label = await page.locator('#frame-label').textContent();
  if (!label.startsWith(String(info.frames[last].frame))) fail(`the frame label reads "${label}"`);

  // Each mode through its radio button, in the 3D view; the frame's wrinkles as the page's own
  // unlit mask, dilated, for where changes may be.
  const shots = {};
  for (const mode of ['large', 'exact', 'realtime', 'heat']) {
    await page.locator(`input[name=mode][value=${mode}]`).check();
    shots[mode] = await read();
  }
  await page.evaluate(async () => (await window.furrowViewer).setMode('wrinkles'));
  const wr = await read();
  const inWrinkles = new Uint8Array(W * H);
  for (let y = 0; y < H; ++y)
    for (let x = 0; x < W; ++x)
      if (wr.data[4 * (y * W + x)] > 128)
        for (let dy = -3; dy <= 3; ++dy)
          for (let dx = -3; dx <= 3; ++dx) {
            const xx = x + dx, yy = y + dy;
            if (xx >= 0 && yy >= 0 && xx < W && yy < H) inWrinkles[yy * W + xx] = 1;
          }
  const region = inWrinkles.reduce((a, b) => a + b, 0);
  if (region < 20) fail(`the frame's wrinkles cover ${region} pixels of the view`);
  for (const mode of ['exact', 'realtime', 'heat']) {
    let inside = 0, outside = 0;
    for (let p = 0; p < W * H; ++p) {
      const a = shots.large.data, b = shots[mode].data, i = 4 * p;
      const d = Math.max(Math.abs(a[i] - b[i]), Math.abs(a[i + 1] - b[i + 1]), Math.abs(a[i + 2] - b[i + 2]));
      if (d > 6) { if (inWrinkles[p]) ++inside; else ++outside; }
    }
    console.log(`browser test: ${mode} against large: ${inside} pixels changed in the wrinkle ` +
                `region (${region}), ${outside} outside`);
    if (inside < 10) fail(`${mode} changes no pixel of the wrinkle region`);
    if (outside > 0.002 * W * H) fail(`${mode} changes ${outside} pixels outside the wrinkle region`);
  }
  await page.locator('#masks').check();
  const masked = await read();
  let maskChanged = 0;
  for (let i = 0; i < masked.data.length; i += 4)
    if (Math.abs(masked.data[i] - shots.heat.data[i]) > 6) ++maskChanged;
  if (maskChanged < 100) fail('the region masks change nothing');
  await page.locator('#masks').uncheck();

  // The normals debug view of furrow's per-frame map, read back at probe texels: the map the
  // export wrote, texel for texel (the quad fills the canvas, row 0 at the top).
  await page.locator('input[name=mode][value=exact]').check();
  await page.locator('#uv').check();
  const png = readPng(join(exportDir, 'viewer', info.frames[last].exact));
  const N = png.width, probes = [], expected = [];
  for (let k = 0; k < 64; ++k) {
    const tx = Math.floor((k * 37 % 64 + 0.5) / 64 * N), ty = Math.floor((k * 23 % 64 + 0.5) / 64 * N);
    probes.push([Math.floor((tx + 0.5) * W / N), Math.floor((ty + 0.5) * H / N)]);
    expected.push(Array.from(png.data.subarray((ty * N + tx) * png.channels, (ty * N + tx) * png.channels + 3)));
  }
  const got = await page.evaluate(async (p) => (await window.furrowViewer).readPixels(p), probes);
  let worst = 0;
  got.forEach((g, k) => { for (let c = 0; c < 3; ++c) worst = Math.max(worst, Math.abs(g[c] - expected[k][c])); });
  console.log(`browser test: normals debug at ${probes.length} probe texels: largest difference ${worst} of 255`);
  if (worst > 3) fail(`the normals debug view differs from furrow's map by ${worst} of 255`);
  await page.locator('#uv').uncheck();
  await page.locator('input[name=mode][value=exact]').check();
  if (screenshot) await page.screenshot({ path: screenshot });
} finally {
  await browser.close();
}
if (errors.length) fail(`console errors: ${errors.join(' | ')}`);
console.log('browser test: ok');
