// furrow view's page: the export's target.glb animated by its take, its skin's normal map one of
//   large  - none (the large scale only: the morph targets' shape and normals)
//   exact  - furrow's per-frame map of the frame (a proxy the export wrote, tangent space)
//   realtime - the pack's real-time blend at the frame's weights, computed here per texel as
//            pack.json "blend" says (base + sum clamp(w * mask) * (wrinkle - base), normalized)
//   heat   - no normal map; the colour is the angle between the exact map and the base (white
//            up to 1 degree, the skin's colour, through red to yellow at heat_max_degrees)
// with the region masks as colour on top, and a debug view that draws the active map itself in
// UV space (row 0 at the top), so that its texels can be read back (window.furrowViewer).
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const status = document.getElementById('status');
const say = (text) => { status.textContent = text; };

async function pixels(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  const bitmap = await createImageBitmap(await response.blob(),
                                         { colorSpaceConversion: 'none', premultiplyAlpha: 'none' });
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext('2d', { willReadFrequently: true });
  context.drawImage(bitmap, 0, 0);
  return { width: bitmap.width, height: bitmap.height,
           data: context.getImageData(0, 0, bitmap.width, bitmap.height).data };
}

function texture(data, size, color) {
  const t = new THREE.DataTexture(data, size, size, THREE.RGBAFormat);
  t.colorSpace = color ? THREE.SRGBColorSpace : THREE.NoColorSpace;
  t.magFilter = THREE.LinearFilter;
  t.minFilter = THREE.LinearFilter;
  t.needsUpdate = true;
  return t;
}

const decode = (c) => c / 255 * 2 - 1;

function angleDegrees(a, b, i) {
  const ax = decode(a[i]), ay = decode(a[i + 1]), az = decode(a[i + 2]);
  const bx = decode(b[i]), by = decode(b[i + 1]), bz = decode(b[i + 2]);
  const la = Math.hypot(ax, ay, az), lb = Math.hypot(bx, by, bz);
  if (!(la > 0) || !(lb > 0)) return 0;
  const c = Math.min(1, Math.max(-1, (ax * bx + ay * by + az * bz) / (la * lb)));
  return Math.acos(c) * 180 / Math.PI;
}

async function main() {
  const info = await (await fetch('viewer.json')).json();
  const N = info.size;
  document.getElementById('title').textContent = `furrow view: ${info.target}`;
  const load = async (file) => {
    const p = await pixels(file);
    if (p.width !== N || p.height !== N) throw new Error(`${file}: ${p.width}x${p.height}, expected ${N}`);
    return p.data;
  };
  const base = await load(info.base);
  const wrinkles = await Promise.all(info.maps.map(load));
  const masks = await Promise.all(info.masks.map((m) => load(m.file)));
  // furrow's exact maps at the measured frames (furrow export --evaluate); null elsewhere.
  const exact = await Promise.all(info.frames.map((f) => (f.exact ? load(f.exact) : null)));

  const flat = new Uint8Array(4 * N * N);
  for (let i = 0; i < N * N; ++i) flat.set([128, 128, 255, 255], 4 * i);
  const flatTexture = texture(flat, N, false);
  const exactTextures = exact.map((d) => (d ? texture(new Uint8Array(d), N, false) : null));
  const realtimeData = new Uint8Array(4 * N * N);
  const realtimeTexture = texture(realtimeData, N, false);
  const heatData = new Uint8Array(4 * N * N);
  const heatTexture = texture(heatData, N, true);
  const wrinkleData = new Uint8Array(4 * N * N);
  const wrinkleTexture = texture(wrinkleData, N, true);
  // The masks as colour: each region its hue, by its weight, over white.
  const maskData = new Uint8Array(4 * N * N);
  {
    const hues = info.masks.map((_, r) => new THREE.Color().setHSL((r * 0.618034) % 1, 0.7, 0.55));
    for (let i = 0; i < N * N; ++i) {
      let cr = 1, cg = 1, cb = 1;
      info.masks.forEach((_, r) => {
        const w = masks[r][4 * i] / 255;
        cr += w * (hues[r].r - 1); cg += w * (hues[r].g - 1); cb += w * (hues[r].b - 1);
      });
      maskData.set([cr * 255, cg * 255, cb * 255, 255], 4 * i);
    }
  }
  const maskTexture = texture(maskData, N, true);

  // The real-time blend of the pack at weights w (pack.json "blend").
  function blend(w) {
    const active = info.expressions.map((e, k) => ({ e, w: w[k] }))
                       .filter((x) => x.e.map >= 0 && x.w !== 0);
    for (let i = 0; i < N * N; ++i) {
      const j = 4 * i;
      let tx = decode(base[j]), ty = decode(base[j + 1]), tz = decode(base[j + 2]);
      for (const { e, w: we } of active) {
        let mask = 0;
        for (const r of e.masks) mask += masks[r][j] / 255;
        const a = Math.min(1, Math.max(0, we * mask));
        if (a === 0) continue;
        const W = wrinkles[e.map];
        tx += a * (decode(W[j]) - decode(base[j]));
        ty += a * (decode(W[j + 1]) - decode(base[j + 1]));
        tz += a * (decode(W[j + 2]) - decode(base[j + 2]));
      }
      const l = Math.hypot(tx, ty, tz) || 1;
      realtimeData[j] = Math.round((tx / l + 1) / 2 * 255);
      realtimeData[j + 1] = Math.round((ty / l + 1) / 2 * 255);
      realtimeData[j + 2] = Math.round((tz / l + 1) / 2 * 255);
      realtimeData[j + 3] = 255;
    }
    realtimeTexture.needsUpdate = true;
  }
  // The heat of frame f: the angle from the base, white up to 1 degree, through red to yellow
  // at info.heat_max_degrees; and its wrinkles (beyond 1 degree) in white, for the tests.
  function heat(f) {
    const E = exact[f], top = info.heat_max_degrees;
    if (!E) return false;
    for (let i = 0; i < N * N; ++i) {
      const j = 4 * i, a = angleDegrees(E, base, j);
      // White (the skin's own colour under it) through red to yellow.
      const t = Math.min(1, Math.max(0, a - 1) / (top - 1));
      const r = Math.min(1, 2 * t), s = Math.max(0, 2 * t - 1);
      heatData.set([255, (1 - 0.9 * r + 0.9 * s) * 255, (1 - 0.9 * r) * 255, 255], j);
      const v = a > 1 ? 255 : 0;
      wrinkleData.set([v, v, v, 255], j);
    }
    heatTexture.needsUpdate = true;
    wrinkleTexture.needsUpdate = true;
    return true;
  }

  const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
  // Values as they are: the debug view reads the maps' texels back unchanged.
  renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
  renderer.toneMapping = THREE.NoToneMapping;
  renderer.setPixelRatio(1);
  renderer.setSize(window.innerWidth, window.innerHeight);
  document.body.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x1d1f21);
  const camera = new THREE.PerspectiveCamera(30, window.innerWidth / window.innerHeight, 0.01, 1e5);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x202020, 0.6));
  // A light from above and the side, grazing, which shows furrows.
  const light = new THREE.DirectionalLight(0xffffff, 2.5);
  scene.add(light);

  const gltf = await new GLTFLoader().loadAsync(info.gltf);
  scene.add(gltf.scene);
  const meshes = [];
  gltf.scene.traverse((o) => { if (o.isMesh) meshes.push(o); });
  // The skin: the primitive of the UDIM tile the maps are of (viewer.json "tile", the pack's
  // first face tile; mesh/gltf_writer.hpp names each tile's material).
  const skin = meshes.find((m) => m.material.name === `tile ${info.tile ?? 1001}`) ?? meshes[0];
  // The glTF's skin colour, as linear values (the output is linear: the debug view's texels
  // come back unchanged).
  const skinMaterial = new THREE.MeshStandardMaterial({ roughness: 0.55, metalness: 0 });
  skinMaterial.color.setRGB(0.8, 0.62, 0.55, THREE.LinearSRGBColorSpace);
  skin.material = skinMaterial;
  const wrinkleMaterial = new THREE.MeshBasicMaterial({ map: null });
  // In the wrinkles mode everything else is black.
  const black = new THREE.MeshBasicMaterial({ color: 0x000000 });
  const own = new Map(meshes.map((m) => [m, m.material]));
  const box = new THREE.Box3().setFromObject(gltf.scene);
  const centre = box.getCenter(new THREE.Vector3()), extent = box.getSize(new THREE.Vector3());
  camera.position.set(centre.x, centre.y, centre.z + 2.2 * Math.max(extent.x, extent.y));
  light.position.set(centre.x - extent.x, centre.y + 1.5 * extent.y, centre.z + extent.z);
  light.target.position.copy(centre);
  scene.add(light.target);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();

  // The debug view: the active map on a quad filling the canvas, row 0 at the top.
  const uvScene = new THREE.Scene();
  const uvCamera = new THREE.OrthographicCamera(-1, 1, 1, -1, 0, 1);
  const quad = new THREE.PlaneGeometry(2, 2);
  const uv = quad.attributes.uv;
  for (let i = 0; i < uv.count; ++i) uv.setY(i, 1 - uv.getY(i));
  const uvMaterial = new THREE.MeshBasicMaterial({ map: flatTexture });
  uvScene.add(new THREE.Mesh(quad, uvMaterial));

  // The first measured frame, where every mode has its map.
  const state = { frame: Math.max(0, info.frames.findIndex((f) => f.exact)), mode: 'exact',
                  masks: false, uv: false };
  function apply() {
    const f = info.frames[state.frame];
    for (const m of meshes)
      if (m.morphTargetInfluences) f.weights.forEach((w, k) => { m.morphTargetInfluences[k] = w; });
    let normalMap = null, colorMap = null;
    const measured = Boolean(exactTextures[state.frame]);
    if (state.mode === 'exact') normalMap = exactTextures[state.frame];
    if (state.mode === 'realtime') { blend(f.weights); normalMap = realtimeTexture; }
    const heated = (state.mode === 'heat' || state.mode === 'wrinkles') && heat(state.frame);
    if (state.mode === 'heat' && heated) colorMap = heatTexture;
    if (state.mode === 'wrinkles' && heated) colorMap = wrinkleTexture;
    say(measured || !['exact', 'heat', 'wrinkles'].includes(state.mode) ? ''
        : `frame ${f.frame} was not measured: furrow's map and its heat are at the ` +
          `${info.measured} measured frames (furrow export --evaluate N); the large scale here`);
    if (state.masks) colorMap = maskTexture;
    skinMaterial.normalMap = normalMap;
    skinMaterial.map = colorMap;
    skinMaterial.needsUpdate = true;
    wrinkleMaterial.map = wrinkleTexture;
    wrinkleMaterial.needsUpdate = true;
    for (const m of meshes)
      m.material = m === skin ? (state.mode === 'wrinkles' ? wrinkleMaterial : skinMaterial)
                              : (state.mode === 'wrinkles' ? black : own.get(m));
    uvMaterial.map = colorMap ?? normalMap ?? flatTexture;
    uvMaterial.needsUpdate = true;
    document.getElementById('frame-label').textContent =
        `${f.frame} (${f.time.toFixed(3)} s)${measured ? ', measured' : ''}`;
    document.getElementById('weights').innerHTML = info.names.map((n, k) =>
        `<div class="name">${n} ${f.weights[k].toFixed(2)}</div>` +
        `<div class="bar" style="width:${Math.round(200 * Math.min(1, Math.abs(f.weights[k])))}px"></div>`).join('');
    render();
  }
  function render() {
    renderer.render(state.uv ? uvScene : scene, state.uv ? uvCamera : camera);
  }
  controls.addEventListener('change', render);
  window.addEventListener('resize', () => {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight);
    render();
  });
  const slider = document.getElementById('frame');
  slider.max = String(info.frames.length - 1);
  slider.value = String(state.frame);
  slider.addEventListener('input', () => { state.frame = Number(slider.value); apply(); });
  // Play: the take at its frame rate (frames dropped where a frame's maps take longer).
  let playing = null;
  document.getElementById('play').addEventListener('change', (e) => {
    if (!e.target.checked) { playing = null; return; }
    const t0 = performance.now() - 1000 * info.frames[state.frame].time;
    const step = () => {
      if (playing !== step) return;
      const t = (performance.now() - t0) / 1000;
      const end = info.frames[info.frames.length - 1].time;
      const at = info.frames.findIndex((f) => f.time >= t % (end + 1 / info.fps));
      state.frame = at < 0 ? 0 : at;
      slider.value = String(state.frame);
      apply();
      requestAnimationFrame(step);
    };
    playing = step;
    requestAnimationFrame(step);
  });
  for (const radio of document.querySelectorAll('input[name=mode]'))
    radio.addEventListener('change', () => { if (radio.checked) { state.mode = radio.value; apply(); } });
  document.getElementById('masks').addEventListener('change', (e) => { state.masks = e.target.checked; apply(); });
  document.getElementById('uv').addEventListener('change', (e) => { state.uv = e.target.checked; apply(); });
  apply();

  // For tests and scripts: the state, a mode the UI does not offer (the frame's wrinkles in
  // white, unlit), and the canvas's pixels (from the top left).
  return {
    info, state, apply, render,
    setMode(mode) { state.mode = mode; apply(); },
    size() { return [renderer.domElement.width, renderer.domElement.height]; },
    readPixels(points) {
      render();
      const gl = renderer.getContext(), h = renderer.domElement.height, out = new Uint8Array(4);
      return points.map(([x, y]) => {
        gl.readPixels(x, h - 1 - y, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, out);
        return Array.from(out);
      });
    },
    readAll() {
      render();
      const gl = renderer.getContext(), w = renderer.domElement.width, h = renderer.domElement.height;
      const out = new Uint8Array(4 * w * h);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, out);
      return { width: w, height: h, data: Array.from(out) };
    },
  };
}

window.furrowViewer = main().then((api) => { say(''); return api; },
                                  (e) => { say(String(e)); console.error(e); throw e; });
