// The page of `texgraph watch` in a real browser: Debian's chromium, headless, driven by
// playwright-core (npm). The test edits the graph file as an editor saves it (a field change,
// a syntax error, the fix) and checks through the page's DOM and through screenshots that the
// edited node's thumbnail changed and no other did, that the error is shown at its line, that
// the last good image stayed on screen while the file had it, and that the fix clears it. Then
// it uses the page as an artist does: clicks a node, the channel menu, the 2x2 tiling and the
// value under the cursor; drags the material on the mesh; moves a parameter's slider (the
// output changes, the file does not) and writes the value as the file's default.
//
// usage: node watch_page_test.js TEXGRAPH SOURCE_DIR NODE_MODULES CHROMIUM [SHOTS]
// Every wait is bounded (30 s); the whole test is bounded by its caller.
"use strict";

const fs = require("fs");
const os = require("os");
const path = require("path");
const {spawn, execFileSync} = require("child_process");

const [texgraph, sourceDir, modules, browserPath, shots] = process.argv.slice(2);
const {chromium} = require(path.join(modules, "playwright-core"));

const work = fs.mkdtempSync(path.join(os.tmpdir(), "texgraph-watch-page-"));
const servers = [];
let browser = null;

function fail(message) {
  throw new Error(message);
}

// Writes `text` as editors save: a new file renamed over the old one.
function save(file, text) {
  fs.writeFileSync(file + ".tmp", text);
  fs.renameSync(file + ".tmp", file);
}

// `texgraph watch GRAPH --port 0 ...`; resolves with {proc, url} once it prints its address.
function startWatch(graph, size) {
  return new Promise((resolve, reject) => {
    const proc = spawn(texgraph, ["watch", graph, "--port", "0", "--size", String(size), "--threads", "2"],
                       {stdio: ["ignore", "pipe", "pipe"]});
    servers.push(proc);
    let out = "";
    const timer = setTimeout(() => reject(new Error("texgraph watch did not start: " + out)), 30000);
    const take = (chunk) => {
      out += chunk;
      const m = out.match(/127\.0\.0\.1:(\d+)/);
      if (m) {
        clearTimeout(timer);
        resolve({proc, url: `http://127.0.0.1:${m[1]}/`});
      }
    };
    proc.stdout.on("data", take);
    proc.stderr.on("data", take);
    proc.on("exit", (code) => reject(new Error(`texgraph watch exited ${code}: ${out}`)));
  });
}

// Stops a server with SIGTERM; resolves with its exit code.
function stop(proc) {
  return new Promise((resolve) => {
    if (proc.exitCode !== null) return resolve(proc.exitCode);
    proc.removeAllListeners("exit");
    proc.on("exit", (code) => resolve(code));
    proc.kill("SIGTERM");
  });
}

const body = (page, key) => page.evaluate((k) => document.body.dataset[k], key);

// Waits until the page has drawn a state newer than version `after` that is complete: the
// full pass of a good graph, or errors. Returns its version.
async function settled(page, after) {
  await page.waitForFunction((v) => {
    const d = document.body.dataset;
    return Number(d.version) > v && (d.ok === "false" || d.pass === "full");
  }, after, {timeout: 30000, polling: 50});
  return Number(await body(page, "version"));
}

const thumb = (page, id) => page.evaluate((i) => {
  const c = document.querySelector(`#node-${i} canvas`);
  return c ? c.dataset.sum || "" : "";
}, id);

async function marble(page) {
  const graph = path.join(work, "marble.json");
  fs.copyFileSync(path.join(sourceDir, "samples", "marble.json"), graph);
  const {proc, url} = await startWatch(graph, 128);
  await page.goto(url);
  const v1 = await settled(page, 0);
  if ((await body(page, "ok")) !== "true") fail("the page is not ok: " + (await page.textContent("#diagnostics")));
  const ids = ["base", "turb", "veins", "sharp", "albedo"];
  const before = {};
  for (const id of ids) {
    before[id] = await thumb(page, id);
    if (!before[id]) fail(`node ${id} has no thumbnail`);
  }
  const view1 = await page.locator("#view").screenshot();
  if (shots) await page.screenshot({path: path.join(shots, "watch.png")});

  // A field change in 'sharp': its thumbnail and its consumer's change, the others' do not;
  // the large image (the first output) changes on screen.
  const text = fs.readFileSync(graph, "utf8");
  if (!text.includes('"exponent": 6}')) fail("marble.json has no 'exponent': 6 to edit");
  save(graph, text.replace('"exponent": 6}', '"exponent": 2}'));
  const v2 = await settled(page, v1);
  for (const id of ["sharp", "albedo"])
    if ((await thumb(page, id)) === before[id]) fail(`the thumbnail of ${id} did not change`);
  for (const id of ["base", "turb", "veins"])
    if ((await thumb(page, id)) !== before[id]) fail(`the thumbnail of ${id} changed`);
  const after = {};
  for (const id of ids) after[id] = await thumb(page, id);
  const view2 = await page.locator("#view").screenshot();
  if (view2.equals(view1)) fail("the output on screen did not change after the edit");

  // A syntax error on line 10: shown as `texgraph validate` prints it; the last good images
  // stay, on screen pixel for pixel.
  save(graph, text.replace('"exponent": 6}', '"exponent": 2,,}'));
  let expected = "";
  try {
    execFileSync(texgraph, ["validate", graph], {stdio: "pipe"});
  } catch (e) {
    expected = e.stderr.toString().split("\n").find((l) => l.includes(": error: ")) || "";
  }
  if (!expected.startsWith(graph + ":10:")) fail(`validate says '${expected}', expected line 10`);
  const v3 = await settled(page, v2);
  if ((await body(page, "ok")) !== "false") fail("the page is not marked with errors");
  const shown = await page.textContent("#diagnostics");
  if (!shown.includes(expected)) fail(`the page shows '${shown}', not '${expected}'`);
  for (const id of ids)
    if ((await thumb(page, id)) !== after[id]) fail(`the last good thumbnail of ${id} went`);
  if (!(await page.locator("#view").screenshot()).equals(view2)) fail("the last good image left the screen");
  if (shots) await page.screenshot({path: path.join(shots, "watch_error.png")});

  // The fix.
  save(graph, text.replace('"exponent": 6}', '"exponent": 2}'));
  await settled(page, v3);
  if ((await body(page, "ok")) !== "true") fail("the fix was not taken");
  if (!(await page.getAttribute("#diagnostics", "class")).includes("empty")) fail("the error is still shown");

  // Click a node: shown large at --size; a channel alone; 2x2 tiling; the value under the
  // cursor is the pixel the server has for it.
  await page.click("#node-turb");
  await page.waitForFunction(() => document.getElementById("view-title").textContent.startsWith("node turb"),
                             null, {timeout: 30000});
  const title = await page.textContent("#view-title");
  if (!title.includes("128\u00d7128")) fail(`node turb is shown as '${title}', not at 128x128`);
  const grey = await page.locator("#view").screenshot();
  await page.selectOption("#channel", "r");
  if (!(await page.locator("#view").screenshot()).equals(grey)) fail("one channel of a grey node looks different");
  await page.click("#node-albedo");
  await page.waitForFunction(() => document.getElementById("view-title").textContent.startsWith("node albedo"),
                             null, {timeout: 30000});
  const red = await page.evaluate(() => document.getElementById("view").dataset.sum);
  await page.selectOption("#channel", "rgb");
  if ((await page.evaluate(() => document.getElementById("view").dataset.sum)) === red)
    fail("the red channel of albedo looks like its colour");
  await page.check("#tile");
  const width = await page.evaluate(() => document.getElementById("view").width);
  if (width !== 256) fail(`2x2 tiling draws ${width} pixels wide, not 256`);
  const box = await page.locator("#view").boundingBox();
  // Over the lower right copy, at texel (37, 90) of 128: the same texel as in the first copy.
  await page.mouse.move(box.x + (128 + 37.5) / 256 * box.width, box.y + (128 + 90.5) / 256 * box.height);
  const value = await page.textContent("#value");
  const served = await page.evaluate(async () => {
    const r = await fetch("/api/node/albedo?full=1");
    const w = Number(r.headers.get("X-Width")), c = Number(r.headers.get("X-Channels"));
    const px = new Float32Array(await r.arrayBuffer());
    return Array.from(px.subarray((90 * w + 37) * c, (90 * w + 38) * c)).map((v) => v.toFixed(4)).join(" ");
  });
  if (value !== `(37, 90) ${served}`) fail(`the value under the cursor is '${value}', the server has '(37, 90) ${served}'`);
  await page.uncheck("#tile");

  // Drag the material on the mesh: a new full frame, turned.
  const mesh = page.locator("#mesh");
  const frames = async () => Number(await mesh.getAttribute("data-frames") || 0);
  const meshBefore = await mesh.screenshot();
  const framesBefore = await frames();
  const m = await mesh.boundingBox();
  await page.mouse.move(m.x + m.width / 2, m.y + m.height / 2);
  await page.mouse.down();
  await page.mouse.move(m.x + m.width / 2 + 80, m.y + m.height / 2 + 10, {steps: 4});
  await page.mouse.up();
  await page.waitForFunction((n) => {
    const c = document.getElementById("mesh");
    return Number(c.dataset.frames || 0) > n && c.dataset.full === "1" && c.dataset.busy !== "1";
  }, framesBefore, {timeout: 30000});
  if ((await mesh.screenshot()).equals(meshBefore)) fail("dragging did not turn the material");
  const yaw = Number(await mesh.getAttribute("data-yaw"));
  if (!(yaw < 0.6 - 0.5)) fail(`dragging 80 pixels right turned the yaw to ${yaw}, not below 0.1`);

  const code = await stop(proc);
  if (code !== 0) fail(`texgraph watch exited ${code} on SIGTERM`);
}

async function parameters(page) {
  const graph = path.join(work, "parameters.json");
  fs.copyFileSync(path.join(sourceDir, "samples", "parameters.json"), graph);
  const original = fs.readFileSync(graph);
  const {proc, url} = await startWatch(graph, 128);
  await page.goto(url);
  const v1 = await settled(page, 0);
  const slider = page.locator("#param-grain");
  if ((await slider.getAttribute("type")) !== "range") fail("the float parameter 'grain' has no slider");
  for (const [id, type] of [["param-light", "color"], ["param-detail", "range"]])
    if ((await page.getAttribute("#" + id, "type")) !== type) fail(`parameter ${id} is not a ${type} input`);
  if ((await page.locator("#param-stain_mode option").count()) !== 3) fail("the enum parameter has no menu of 3");
  const output = (await page.locator("#outputs .output").first().getAttribute("id"));
  const sum = () => page.evaluate((id) => document.querySelector(`#${id} canvas`).dataset.sum, output);
  const before = await sum();
  if (shots) await page.screenshot({path: path.join(shots, "watch_parameters.png")});

  // Move the slider: the output is baked again with that value; the file is not touched.
  await slider.fill("12");
  const chosen = Number(await slider.inputValue());  // 12 on the slider's steps
  if (Math.abs(chosen - 12) > 0.2) fail(`the grain slider took ${chosen} for 12`);
  const v2 = await settled(page, v1);
  if ((await sum()) === before) fail(`moving the grain slider did not change ${output}`);
  if (!fs.readFileSync(graph).equals(original)) fail("moving a slider changed the file");

  // Write the value as the file's default: `texgraph info` then reads it from the file.
  await page.click("#save");
  await page.waitForFunction(() => document.getElementById("save-status").textContent !== "", null,
                             {timeout: 30000});
  const status = await page.textContent("#save-status");
  if (status !== "written") fail(`saving the defaults says '${status}'`);
  const info = JSON.parse(execFileSync(texgraph, ["info", graph, "--json"]).toString());
  const grain = info.parameters.find((p) => p.name === "grain");
  if (!grain || Math.abs(grain.default - chosen) > 1e-6)
    fail(`the file's grain default is ${grain && grain.default}, not ${chosen}`);
  await settled(page, v2);  // the saved file is watched too: it compiles again, as good as before
  if ((await body(page, "ok")) !== "true") fail("the file written by the page does not compile");

  const code = await stop(proc);
  if (code !== 0) fail(`texgraph watch exited ${code} on SIGTERM`);
}

(async () => {
  let status = 0;
  try {
    if (shots) fs.mkdirSync(shots, {recursive: true});
    browser = await chromium.launch({executablePath: browserPath, args: ["--no-sandbox", "--disable-gpu"]});
    const page = await browser.newPage({viewport: {width: 1400, height: 1200}});
    const thrown = [];
    page.on("pageerror", (e) => thrown.push(String(e)));
    await marble(page);
    await parameters(page);
    if (thrown.length) fail("the page threw: " + thrown.join("; "));
    const left = fs.readdirSync(work).filter((f) => !["marble.json", "parameters.json"].includes(f));
    if (left.length) fail("files left beside the graphs: " + left.join(", "));
    console.log("ok");
  } catch (e) {
    console.log("FAIL: " + e.message);
    status = 1;
  } finally {
    if (browser) await browser.close();
    for (const p of servers) await stop(p);
    fs.rmSync(work, {recursive: true, force: true});
  }
  process.exit(status);
})();
