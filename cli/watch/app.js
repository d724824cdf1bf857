// The page of `texgraph watch`: polls /api/state (a long poll that answers when the server's
// version moves on), draws the graph with thumbnails, one image large, the outputs, the
// parameters and the material on the mesh. Images come as float32 pixels (X-Width, X-Height,
// X-Channels, X-Srgb headers); the page encodes them for the screen.
"use strict";

const $ = (id) => document.getElementById(id);
let state = null;          // the last /api/state
let selected = null;       // {kind: "node"|"output", name}
let shown = null;          // the large image: {w, h, c, srgb, data}
const nodeKeys = {};       // node id -> key of the thumbnail shown
const overrides = {};      // the page's parameter values

function srgb(v) {
  v = Math.min(Math.max(v, 0), 1);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * Math.pow(v, 1 / 2.4) - 0.055;
}

async function fetchImage(url) {
  const r = await fetch(url, {cache: "no-store"});
  if (!r.ok) return null;
  const h = (k) => Number(r.headers.get(k));
  return {w: h("X-Width"), h: h("X-Height"), c: h("X-Channels"), srgb: r.headers.get("X-Srgb") === "1",
          data: new Float32Array(await r.arrayBuffer())};
}

// Draws `img` into `canvas` (channel: rgb, r, g, b or a; tile: 2x2 copies). Returns a checksum
// of the bytes drawn, which tests read from data-sum.
function draw(canvas, img, channel = "rgb", tile = false) {
  const n = tile ? 2 : 1;
  canvas.width = img.w * n;
  canvas.height = img.h * n;
  const ctx = canvas.getContext("2d");
  const out = ctx.createImageData(img.w, img.h);
  const pick = {r: 0, g: 1, b: 2, a: 3}[channel];
  let sum = 0;
  for (let i = 0; i < img.w * img.h; ++i) {
    const px = img.data.subarray(i * img.c, i * img.c + img.c);
    let rgb;
    if (img.c === 1) rgb = [px[0], px[0], px[0]];
    else if (pick !== undefined) { const v = pick < img.c ? px[pick] : 1; rgb = [v, v, v]; }
    else rgb = [px[0], px[1], px[2]];
    for (let k = 0; k < 3; ++k) {
      const v = img.srgb && pick === undefined ? srgb(rgb[k]) : Math.min(Math.max(rgb[k], 0), 1);
      out.data[i * 4 + k] = Math.round(v * 255);
      sum = (sum * 31 + out.data[i * 4 + k]) >>> 0;
    }
    out.data[i * 4 + 3] = 255;
  }
  for (let y = 0; y < n; ++y) for (let x = 0; x < n; ++x) ctx.putImageData(out, x * img.w, y * img.h);
  canvas.dataset.sum = String(sum);
  return sum;
}

// Columns by longest path from the sources; rows in file order.
function layout(nodes) {
  const byId = Object.fromEntries(nodes.map((n) => [n.id, n]));
  const depth = {};
  const depthOf = (id, seen = new Set()) => {
    if (depth[id] !== undefined) return depth[id];
    if (seen.has(id)) return 0;
    seen.add(id);
    const ins = (byId[id] ? byId[id].inputs : []).filter((i) => byId[i]);
    return (depth[id] = ins.length ? 1 + Math.max(...ins.map((i) => depthOf(i, seen))) : 0);
  };
  const rows = {};
  const pos = {};
  for (const n of nodes) {
    const d = depthOf(n.id);
    rows[d] = (rows[d] || 0) + 1;
    pos[n.id] = {x: 10 + d * 135, y: 10 + (rows[d] - 1) * 150};
  }
  return pos;
}

function renderGraph() {
  const box = $("nodes");
  const pos = layout(state.nodes);
  const ids = new Set(state.nodes.map((n) => n.id));
  for (const el of [...box.children]) if (!ids.has(el.dataset.id)) el.remove();
  let maxX = 0, maxY = 0;
  for (const n of state.nodes) {
    let el = document.getElementById("node-" + n.id);
    if (!el) {
      el = document.createElement("div");
      el.className = "node";
      el.id = "node-" + n.id;
      el.dataset.id = n.id;
      el.innerHTML = '<div class="id"></div><div class="type"></div><canvas width="64" height="64"></canvas>';
      el.onclick = () => select({kind: "node", name: n.id});
      box.appendChild(el);
    }
    el.querySelector(".id").textContent = n.id;
    el.querySelector(".type").textContent = n.type;
    el.style.left = pos[n.id].x + "px";
    el.style.top = pos[n.id].y + "px";
    el.classList.toggle("selected", !!selected && selected.kind === "node" && selected.name === n.id);
    maxX = Math.max(maxX, pos[n.id].x + 130);
    maxY = Math.max(maxY, pos[n.id].y + 150);
  }
  const svg = $("wires");
  svg.setAttribute("width", maxX);
  svg.setAttribute("height", maxY);
  box.style.height = maxY + "px";
  let paths = "";
  for (const n of state.nodes)
    for (const i of n.inputs) {
      if (!pos[i]) continue;
      const a = {x: pos[i].x + 118, y: pos[i].y + 70}, b = {x: pos[n.id].x, y: pos[n.id].y + 70};
      paths += `<path d="M${a.x},${a.y} C${a.x + 40},${a.y} ${b.x - 40},${b.y} ${b.x},${b.y}"/>`;
    }
  svg.innerHTML = paths;
}

async function refreshThumbnails() {
  await Promise.all(state.nodes.map(async (n) => {
    if (nodeKeys[n.id] === n.key) return;
    const img = await fetchImage("/api/node/" + encodeURIComponent(n.id));
    const el = document.getElementById("node-" + n.id);
    if (!img || !el) return;
    draw(el.querySelector("canvas"), img);
    el.dataset.key = n.key;
    nodeKeys[n.id] = n.key;
  }));
}

async function refreshOutputs() {
  const box = $("outputs");
  box.innerHTML = "";
  for (const o of state.outputs) {
    const el = document.createElement("div");
    el.className = "output";
    el.id = "output-" + o.name;
    el.innerHTML = `<canvas></canvas><div>${o.name}${o.kind === "pack" ? " (packed)" : ""}</div>`;
    el.onclick = () => select({kind: "output", name: o.name});
    box.appendChild(el);
    const img = await fetchImage("/api/output/" + encodeURIComponent(o.name));
    if (img) { draw(el.querySelector("canvas"), img); el.dataset.size = img.w; }
  }
}

async function refreshView() {
  if (!selected) return;
  const url = selected.kind === "node" ? "/api/node/" + encodeURIComponent(selected.name) + "?full=1"
                                       : "/api/output/" + encodeURIComponent(selected.name);
  const img = await fetchImage(url);
  if (!img) return;
  shown = img;
  $("view-title").textContent = `${selected.kind} ${selected.name} (${img.w}\u00d7${img.h}, ${img.c} channel${img.c > 1 ? "s" : ""})`;
  redrawView();
}

function redrawView() {
  if (shown) draw($("view"), shown, $("channel").value, $("tile").checked);
}

function select(s) {
  selected = s;
  renderGraph();
  refreshView();
}

$("channel").onchange = redrawView;
$("tile").onchange = redrawView;
$("view").onmousemove = (e) => {
  if (!shown) return;
  const r = e.target.getBoundingClientRect();
  const n = $("tile").checked ? 2 : 1;
  const x = Math.floor((e.clientX - r.left) / r.width * shown.w * n) % shown.w;
  const y = Math.floor((e.clientY - r.top) / r.height * shown.h * n) % shown.h;
  const px = Array.from(shown.data.subarray((y * shown.w + x) * shown.c, (y * shown.w + x + 1) * shown.c));
  $("value").textContent = `(${x}, ${y}) ` + px.map((v) => v.toFixed(4)).join(" ");
};

function renderDiagnostics() {
  const box = $("diagnostics");
  box.innerHTML = "";
  for (const line of state.diagnostics) {
    const div = document.createElement("div");
    div.className = line.includes(": warning: ") ? "warning" : "error";
    div.textContent = line;
    box.appendChild(div);
  }
  box.classList.toggle("empty", state.diagnostics.length === 0);
}

// Parameters: sliders, colour pickers, menus, checkboxes; a change re-bakes with the override.
let paramsShown = "";
let sendTimer = null;
function sendOverrides() {
  clearTimeout(sendTimer);
  sendTimer = setTimeout(() => fetch("/api/parameters", {method: "POST", body: JSON.stringify(overrides)}), 30);
  $("save").disabled = Object.keys(overrides).length === 0;
}
const hex = (c) => "#" + c.slice(0, 3).map((v) => Math.round(srgb(v) * 255).toString(16).padStart(2, "0")).join("");
const unhex = (h) => [1, 3, 5].map((i) => { const v = parseInt(h.substr(i, 2), 16) / 255;
  return v <= 0.04045 ? v / 12.92 : Math.pow((v + 0.055) / 1.055, 2.4); });
function renderParameters() {
  const sig = JSON.stringify(state.parameters.map((p) => [p.name, p.type, p.min, p.max, p.values, p.default]));
  if (sig === paramsShown) return;
  paramsShown = sig;
  const box = $("parameters");
  box.innerHTML = "";
  for (const p of state.parameters) {
    const div = document.createElement("div");
    div.className = "param";
    const label = document.createElement("label");
    label.textContent = p.name + (p.description ? " \u2014 " + p.description : "");
    div.appendChild(label);
    let input;
    const set = (v) => { overrides[p.name] = v; sendOverrides(); };
    if (p.type === "float" || p.type === "integer") {
      input = document.createElement("input");
      input.type = "range";
      input.min = p.min ?? 0;
      input.max = p.max ?? Math.max(1, 4 * Math.abs(p.default));
      input.step = p.type === "integer" ? 1 : (input.max - input.min) / 200;
      input.value = p.value;
      const out = document.createElement("span");
      out.textContent = " " + p.value;
      input.oninput = () => { out.textContent = " " + input.value; set(Number(input.value)); };
      div.append(input, out);
    } else if (p.type === "color") {
      input = document.createElement("input");
      input.type = "color";
      input.value = hex(p.value);
      input.oninput = () => set(unhex(input.value));
      div.appendChild(input);
    } else if (p.type === "enum") {
      input = document.createElement("select");
      for (const v of p.values) input.add(new Option(v, v, false, v === p.value));
      input.onchange = () => set(input.value);
      div.appendChild(input);
    } else if (p.type === "bool") {
      input = document.createElement("input");
      input.type = "checkbox";
      input.checked = p.value;
      input.onchange = () => set(input.checked);
      div.appendChild(input);
    } else {
      input = document.createElement("input");
      input.value = p.value;
      input.onchange = () => set(input.value);
      div.appendChild(input);
    }
    input.id = "param-" + p.name;
    box.appendChild(div);
  }
}
$("save").onclick = async () => {
  const r = await fetch("/api/save", {method: "POST"});
  $("save-status").textContent = r.ok ? "written" : (await r.json()).error;
  if (r.ok) { for (const k of Object.keys(overrides)) delete overrides[k]; $("save").disabled = true; }
};

// The material on the mesh, rendered by the server; dragging turns it (low size while dragging).
let yaw = 0.6, pitch = 0.35, meshBusy = false, meshPending = null;
async function renderMesh(small) {
  const c = $("mesh");
  // One frame at a time; a request made meanwhile waits, and the latest one wins (so the full
  // frame asked for when a drag ends is drawn after the half-size frames of the drag).
  if (meshBusy) { meshPending = small; return; }
  meshBusy = true;
  c.dataset.busy = "1";
  const w = small ? c.width / 2 : c.width, h = small ? c.height / 2 : c.height;
  const r = await fetch(`/api/preview?yaw=${yaw}&pitch=${pitch}&w=${w}&h=${h}`, {cache: "no-store"});
  if (r.ok) {
    const px = new Uint8ClampedArray(await r.arrayBuffer());
    const tmp = document.createElement("canvas");
    tmp.width = w; tmp.height = h;
    tmp.getContext("2d").putImageData(new ImageData(px, w, h), 0, 0);
    const ctx = c.getContext("2d");
    ctx.clearRect(0, 0, c.width, c.height);
    ctx.drawImage(tmp, 0, 0, c.width, c.height);
    // For tests: frames drawn, whether the last was full size, and the angle it shows.
    c.dataset.frames = String(Number(c.dataset.frames || 0) + 1);
    c.dataset.full = small ? "0" : "1";
    c.dataset.yaw = String(yaw);
  }
  meshBusy = false;
  c.dataset.busy = "0";
  if (meshPending !== null) {
    const next = meshPending;
    meshPending = null;
    renderMesh(next);
  }
}
let drag = null;
$("mesh").onmousedown = (e) => { drag = {x: e.clientX, y: e.clientY}; };
window.onmouseup = () => { if (drag) { drag = null; renderMesh(false); } };
window.onmousemove = (e) => {
  if (!drag) return;
  yaw -= (e.clientX - drag.x) * 0.01;
  pitch = Math.min(1.5, Math.max(-1.5, pitch + (e.clientY - drag.y) * 0.01));
  drag = {x: e.clientX, y: e.clientY};
  renderMesh(true);
};

// ?once: draw the state once it is complete (full pass, or errors), then stop polling: a
// headless browser's --dump-dom and --screenshot wait for the network to be idle.
// ?after=V: wait for a state newer than version V first (the test's edit).
const query = new URLSearchParams(location.search);
const once = query.has("once");
const onceAfter = Number(query.get("after") || 0);

async function poll() {
  let version = 0;
  for (;;) {
    try {
      const r = await fetch("/api/state?after=" + (once ? onceAfter : version), {cache: "no-store"});
      const s = await r.json();
      if (once && (s.version <= onceAfter || (s.ok && s.pass !== "full"))) {
        await new Promise((ok) => setTimeout(ok, 50));
        continue;
      }
      if (s.version === version) continue;
      version = s.version;
      state = s;
      $("graph-name").textContent = s.graph;
      $("status").textContent = s.ok ? `${s.pass} pass, ${s.stats.nodes_baked} node(s) baked, ${s.stats.nodes_reused} reused`
                                     : "errors: showing the last good result";
      renderDiagnostics();
      // While the file has errors the server keeps the last good nodes and images: they stay.
      if (s.nodes.length) {
        renderGraph();
        renderParameters();
        await refreshThumbnails();
        await refreshOutputs();
        if (!selected && s.outputs.length) selected = {kind: "output", name: s.outputs[0].name};
        await refreshView();
        await renderMesh(false);
      }
      document.body.dataset.ok = String(s.ok);
      document.body.dataset.pass = s.pass;
      document.body.dataset.version = String(version);
      if (once) { document.body.dataset.done = "true"; return; }
    } catch (e) {
      $("status").textContent = "server gone: " + e;
      if (once) return;
      await new Promise((ok) => setTimeout(ok, 1000));
    }
  }
}
poll();
