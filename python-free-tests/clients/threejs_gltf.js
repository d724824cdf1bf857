// A glTF asset written by `texgraph bake --profile gltf` opened by three.js (npm `three`) in
// Debian's headless chromium (driven by npm `playwright-core`): GLTFLoader reads the file, the
// test checks that its one material is a MeshStandardMaterial with every map wired as
// docs/engines/gltf.md says (base colour and emissive sRGB; the ORM image shared by
// roughness, metalness and occlusion; the normal map linear, with tangents), then renders it
// (WebGL on SwiftShader) and checks that the picture shows the lit, textured mesh.
//
// usage: node threejs_gltf.js NODE_MODULES CHROMIUM FILE.gltf|.glb [PICTURE.png]
// (TEXGRAPH_NO_EMISSIVE=1: a material without an emissive map, as the docs' picture)
"use strict";

const fs = require("fs");
const http = require("http");
const path = require("path");

const [modules, browserPath, asset, picture] = process.argv.slice(2);
const {chromium} = require(path.join(modules, "playwright-core"));

const page = `<!doctype html><html><head><meta charset="utf-8">
<script type="importmap">{"imports": {"three": "/three/build/three.module.js", "three/addons/": "/three/examples/jsm/"}}</script>
</head><body style="margin:0;background:#202020"><script type="module">
import * as THREE from "three";
import {GLTFLoader} from "three/addons/loaders/GLTFLoader.js";
import {RoomEnvironment} from "three/addons/environments/RoomEnvironment.js";
try {
  const gltf = await new GLTFLoader().loadAsync("/asset/${path.basename(asset)}");
  const report = {materials: [], meshes: 0};
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    report.meshes++;
    const m = o.material, g = o.geometry;
    const img = (t) => (t ? t.source.uuid : null);
    report.materials.push({
      type: m.type,
      map: !!m.map, mapSpace: m.map && m.map.colorSpace,
      emissiveMap: !!m.emissiveMap, emissiveSpace: m.emissiveMap && m.emissiveMap.colorSpace,
      normalMap: !!m.normalMap, normalSpace: m.normalMap && m.normalMap.colorSpace,
      ormShared: !!m.roughnessMap && img(m.roughnessMap) === img(m.metalnessMap) && img(m.roughnessMap) === img(m.aoMap),
      roughness: m.roughness, metalness: m.metalness,
      attributes: Object.keys(g.attributes).sort(),
    });
  });
  const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  renderer.setSize(512, 512);
  renderer.toneMapping = THREE.ACESFilmicToneMapping;
  document.body.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0x202020);
  scene.environment = new THREE.PMREMGenerator(renderer).fromScene(new RoomEnvironment(), 0.04).texture;
  scene.add(gltf.scene);
  const light = new THREE.DirectionalLight(0xffffff, 2.0);
  light.position.set(2, 3, 4);
  scene.add(light);
  const box = new THREE.Box3().setFromObject(gltf.scene);
  const centre = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3()).length();
  const camera = new THREE.PerspectiveCamera(35, 1, size / 100, size * 10);
  camera.position.copy(centre).add(new THREE.Vector3(0.35, 0.3, 1).normalize().multiplyScalar(size * 1.25));
  camera.lookAt(centre);
  renderer.render(scene, camera);
  // The picture: how much of it is not background, and how much the lit mesh varies.
  const gl = renderer.getContext();
  const px = new Uint8Array(512 * 512 * 4);
  gl.readPixels(0, 0, 512, 512, gl.RGBA, gl.UNSIGNED_BYTE, px);
  let covered = 0, sum = 0, sum2 = 0;
  for (let i = 0; i < px.length; i += 4) {
    const l = (px[i] + px[i + 1] + px[i + 2]) / 3;
    if (Math.abs(px[i] - 32) + Math.abs(px[i + 1] - 32) + Math.abs(px[i + 2] - 32) > 6) {
      covered++; sum += l; sum2 += l * l;
    }
  }
  report.covered = covered / (512 * 512);
  report.spread = covered ? Math.sqrt(Math.max(0, sum2 / covered - (sum / covered) ** 2)) : 0;
  report.webgl = gl.getParameter(gl.VERSION);
  window.report = report;
} catch (e) {
  window.report = {error: String(e && e.stack || e)};
}
</script></body></html>`;

// Serves the page, three's files and the asset's folder, nothing else.
const roots = {"/three/": path.join(modules, "three"), "/asset/": path.dirname(path.resolve(asset))};
const types = {".js": "text/javascript", ".gltf": "model/gltf+json", ".glb": "model/gltf-binary",
               ".png": "image/png", ".bin": "application/octet-stream"};
const server = http.createServer((req, res) => {
  const url = decodeURIComponent(req.url.split("?")[0]);
  if (url === "/") return res.end(page);
  for (const [prefix, dir] of Object.entries(roots)) {
    if (!url.startsWith(prefix)) continue;
    const file = path.join(dir, path.normalize(url.slice(prefix.length)));
    if (!file.startsWith(dir) || !fs.existsSync(file)) break;
    res.setHeader("Content-Type", types[path.extname(file)] || "application/octet-stream");
    return res.end(fs.readFileSync(file));
  }
  res.statusCode = 404;
  res.end();
});

(async () => {
  let status = 1, browser = null;
  try {
    await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
    browser = await chromium.launch({executablePath: browserPath,
                                     args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]});
    const tab = await browser.newPage({viewport: {width: 512, height: 512}});
    const logs = [];
    tab.on("console", (m) => logs.push(m.text()));
    tab.on("pageerror", (e) => logs.push(String(e)));
    await tab.goto(`http://127.0.0.1:${server.address().port}/`);
    await tab.waitForFunction(() => window.report !== undefined, null, {timeout: 60000});
    const r = await tab.evaluate(() => window.report);
    if (picture) await tab.screenshot({path: picture});
    console.log(JSON.stringify(r));
    const failures = [];
    if (r.error) failures.push("three.js: " + r.error + "\n" + logs.join("\n"));
    else {
      if (r.meshes !== 1 || r.materials.length !== 1) failures.push(`expected one mesh, got ${r.meshes}`);
      const m = r.materials[0] || {};
      const want = {type: "MeshStandardMaterial", map: true, mapSpace: "srgb", emissiveMap: true,
                    emissiveSpace: "srgb", normalMap: true, normalSpace: "", ormShared: true};
      if (process.env.TEXGRAPH_NO_EMISSIVE === "1") delete want.emissiveMap, delete want.emissiveSpace;
      for (const [k, v] of Object.entries(want))
        if (m[k] !== v) failures.push(`material ${k}: expected ${JSON.stringify(v)}, got ${JSON.stringify(m[k])}`);
      for (const a of ["normal", "position", "tangent", "uv"])
        if (!(m.attributes || []).includes(a)) failures.push(`the mesh has no ${a} attribute`);
      // The sphere fills a good part of the frame, shaded and textured (not one flat colour).
      if (!(r.covered > 0.15)) failures.push(`the mesh covers ${r.covered} of the picture`);
      if (!(r.spread > 8)) failures.push(`the mesh's brightness varies by ${r.spread} (flat?)`);
    }
    for (const f of failures) console.log("FAIL: " + f);
    status = failures.length ? 1 : 0;
  } catch (e) {
    console.log("FAIL: " + e.message);
  } finally {
    if (browser) await browser.close();
    server.close();
  }
  process.exit(status);
})();
