"""The recorder's page: one HTML document with its style and script inline (no file to ship
beside the package's code, nothing fetched from elsewhere).

The script knows no game: the legend, the key map and the frames to show come from the start
message's answer. A chord binding's keys combine: a key press sends every chord key then held,
in the legend's order, joined by "+" (Atari's joystick and fire), and the server reads the
action off them. It sends one message at a time over its websocket (carrt/recorder/server.py),
each with the number of steps it has shown, and queues the keys pressed meanwhile.

An answer's pixels come raw after its JSON head: a tile becomes an ImageData once, put into
its cells' places, a frame sent as pixels is put whole, all in the message's handler (no image
to decode, no await before the drawing); the counters and texts are written only when they
change, so that a key press lays out nothing else. `window.carrtLatencies` holds, per key
press, the milliseconds from the key's event to the start of the first frame after the new
frames were drawn (its requestAnimationFrame callback), `window.carrtServerMs` the server's
share of each, and `window.carrtMarks` each press's marks along the way (performance.now():
the handler, sent, answered, parsed, drawn, shown, loaded, frame, and painted, once that
frame's rendering is done); the browser test reads them.
"""

PAGE = r"""<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>carrt recorder</title>
<style>
  :root { color-scheme: light; font-family: system-ui, sans-serif; font-size: 15px; }
  body { margin: 0; padding: 12px 16px; background: #f4f4f2; color: #222; }
  h1 { font-size: 18px; margin: 0 0 10px; font-weight: 600; }
  h1 small { font-weight: 400; color: #666; }
  main { display: flex; gap: 18px; align-items: flex-start; }
  figure { margin: 0; background: #fff; padding: 8px; border: 1px solid #ddd; border-radius: 6px; }
  /* as wide as its frame, no wider */
  figcaption { font-size: 12px; color: #555; margin-top: 6px; width: 0; min-width: 100%; }
  img, canvas { image-rendering: pixelated; display: block; }
  #frame-map { max-height: calc(100vh - 110px); max-width: 42vw; }
  #frame-view, #frame-screen { width: 280px; height: 280px; }
  .side { display: flex; flex-direction: column; gap: 12px; min-width: 300px; max-width: 420px; }
  .panel { background: #fff; border: 1px solid #ddd; border-radius: 6px; padding: 10px 12px; }
  .big { font-size: 22px; font-weight: 600; }
  table { border-collapse: collapse; width: 100%; }
  td { padding: 2px 6px 2px 0; vertical-align: top; }
  kbd { border: 1px solid #bbb; border-bottom-width: 2px; border-radius: 4px; padding: 0 5px;
        background: #fafafa; font-family: ui-monospace, monospace; font-size: 13px;
        white-space: nowrap; }
  button { font-size: 15px; padding: 6px 14px; margin-right: 8px; border-radius: 5px;
           border: 1px solid #888; background: #fff; cursor: pointer; }
  button.finish { background: #1f6f3f; color: #fff; border-color: #1f6f3f; }
  button.confirm { background: #b8551b; border-color: #b8551b; }
  button:disabled { opacity: 0.45; cursor: default; }
  #error { color: #a01818; min-height: 1.2em; white-space: pre-wrap; }
  #ended { color: #a05a00; }
  pre { background: #f0f0ec; padding: 6px 8px; white-space: pre-wrap; word-break: break-all;
        font-size: 12px; margin: 4px 0 8px; }
  .muted { color: #666; font-size: 12px; word-break: break-all; }
  #done { display: none; border-color: #1f6f3f; }
</style>
</head>
<body>
<h1>carrt recorder <small id="title">connecting...</small></h1>
<main>
  <div id="frames" style="display:flex; gap:18px; align-items:flex-start"></div>
  <div class="side">
    <div class="panel">
      <div><span class="big" id="steps">0</span> steps</div>
      <div><span class="big" id="found">0</span><span id="of"> / <span id="total">?</span></span>
        <span id="unit">positions</span> found</div>
      <table id="details"></table>
      <div id="ended"></div>
    </div>
    <div class="panel">
      <table id="legend"></table>
    </div>
    <div class="panel">
      <button id="undo" disabled>Undo last step</button>
      <button id="finish" class="finish" disabled>Finish and save</button>
      <div id="error"></div>
      <div class="muted">Every step is on disk as it is taken: <span id="journal"></span></div>
    </div>
    <div class="panel" id="done">
      <div><b>Saved.</b> <span id="note"></span></div>
      <div class="muted" id="path"></div>
      <div>Train the cloned policy on it:</div><pre id="command-train"></pre>
      <div>Run CA-RRT with it:</div><pre id="command-run"></pre>
      <div class="muted">The recorder has stopped; this page can be closed.</div>
    </div>
  </div>
</main>
<script>
"use strict";
const token = new URLSearchParams(location.search).get("token") || "";
const storeKey = "carrt-recorder-session-" + token;
const $ = (id) => document.getElementById(id);
let session = null, steps = 0, finished = false, busy = false;
let socket = null, answer = null;  // the page's websocket; the message awaiting its answer
let journalPath = "";
const utf8 = new TextDecoder();
const queue = [];
const keymap = new Map();
const chordKeys = [];  // the chord keys in the legend's order
const held = new Set();  // the chord keys held now
const tiles = new Map();  // tile index -> its ImageData
const drawn = new Map();  // frame id -> the tile indices its canvas shows
window.carrtLatencies = [];
window.carrtServerMs = [];
window.carrtMarks = [];
window.carrtSteps = -1;

function closed() {
  return "the connection to the recorder closed (was it stopped?): every step this page " +
    "showed is in its journal; `python -m carrt.record --resume " + journalPath + "` " +
    "continues it, at the URL it prints";
}

function connect() {
  return new Promise((resolve, reject) => {
    const scheme = location.protocol === "https:" ? "wss:" : "ws:";
    const address = `${scheme}//${location.host}/api/socket?token=${encodeURIComponent(token)}`;
    let opened = false;
    socket = new WebSocket(address);
    socket.binaryType = "arraybuffer";
    socket.onopen = () => { opened = true; resolve(); };
    socket.onmessage = (e) => {
      const waiting = answer;
      answer = null;
      if (waiting) waiting.resolve(e.data);
    };
    socket.onclose = () => {
      if (!opened) {
        reject(new Error("the recorder refused this page's connection, or is not running: " +
          "open the URL the recorder printed"));
      }
      if (answer) { answer.reject(new Error(closed())); answer = null; }
      if (session !== null && !finished) {  // a recording in progress: nothing more to send
        session = null;
        queue.length = 0;
        $("undo").disabled = true;
        $("finish").disabled = true;
        text("error", closed());
      }
    };
  });
}

async function post(name, body, marks) {
  // a text frame, the message's name, a space and its JSON body; the answer, a binary frame
  // (the length of its JSON head, the head, then the pixels the head points into)
  if (!socket || socket.readyState !== WebSocket.OPEN) throw new Error(closed());
  const reply = new Promise((resolve, reject) => { answer = {resolve, reject}; });
  if (marks) marks.sent = performance.now();
  socket.send(name + " " + JSON.stringify(body));
  const buffer = await reply;
  if (marks) marks.answered = performance.now();
  const length = new DataView(buffer).getUint32(0, true);
  const data = JSON.parse(utf8.decode(new Uint8Array(buffer, 4, length)));
  if (data.code !== 200) throw new Error(data.error || `refused (${data.code})`);
  data.body = new Uint8Array(buffer, 4 + length);
  if (name === "key") window.carrtServerMs.push(data.served_ms);
  if (marks) marks.parsed = performance.now();
  return data;
}

function text(id, value) {  // written only when it changes: an unchanged one lays out nothing
  const element = $(id), now = String(value);
  if (element.textContent !== now) element.textContent = now;
}

const written = new Map();  // element id -> the HTML it was last given
function html(id, value) {
  if (written.get(id) !== value) { $(id).innerHTML = value; written.set(id, value); }
}

function kbd(names) {
  const escape = (n) => n.replace(/&/g, "&amp;").replace(/</g, "&lt;");
  return names.map((n) => `<kbd>${escape(n)}</kbd>`).join(" / ");
}

function setup(state) {
  text("title", state.title);
  text("journal", state.journal);
  journalPath = state.journal;
  const frames = $("frames");
  frames.innerHTML = "";
  for (const [id, caption, width, height] of state.frames_shown) {
    const figure = document.createElement("figure");
    // a tiled frame is a canvas redrawn cell by cell, an image frame an img
    const img = document.createElement("png" in state.frames[id] ? "img" : "canvas");
    img.id = "frame-" + id; img.title = caption;
    if (width) { img.style.width = width + "px"; img.style.height = height + "px"; }
    const cap = document.createElement("figcaption");
    cap.textContent = caption;
    figure.append(img, cap);
    frames.append(figure);
  }
  keymap.clear();
  chordKeys.length = 0;
  let rows = "";
  for (const b of state.bindings) {
    for (const k of b.keys) {
      keymap.set(k, b);
      if (b.chord) chordKeys.push(k);
    }
    rows += `<tr><td>${kbd([b.label])}</td><td>${b.what}</td></tr>`;
  }
  for (const [keys, what] of state.notes || []) {
    rows += `<tr><td>${kbd([keys])}</td><td>${what}</td></tr>`;
  }
  rows += `<tr><td>${kbd(["Backspace", "Ctrl+Z"])}</td><td>undo the last step</td></tr>`;
  html("legend", rows);
}

function imageOf(pixels, body) {
  // raw RGB, three bytes a pixel, at its offset in the answer's body
  const w = pixels.width, h = pixels.height;
  const image = new ImageData(w, h);
  const data = image.data;
  for (let i = 0, j = pixels.pixels; i < 4 * w * h; i += 4, j += 3) {
    data[i] = body[j];
    data[i + 1] = body[j + 1];
    data[i + 2] = body[j + 2];
    data[i + 3] = 255;
  }
  return image;
}

function paintPixels(id, frame, body) {
  const canvas = $("frame-" + id);
  if (canvas.width !== frame.width || canvas.height !== frame.height) {
    canvas.width = frame.width; canvas.height = frame.height;
  }
  canvas.getContext("2d").putImageData(imageOf(frame, body), 0, 0);
}

function paint(id, frame) {
  const canvas = $("frame-" + id);
  const s = frame.size, w = frame.width;
  let before = drawn.get(id);
  if (canvas.width !== w * s || canvas.height !== frame.height * s) {
    canvas.width = w * s; canvas.height = frame.height * s; before = null;
  }
  const ctx = canvas.getContext("2d");
  frame.cells.forEach((tile, k) => {
    if (before && before[k] === tile) return;
    ctx.putImageData(tiles.get(tile), (k % w) * s, Math.floor(k / w) * s);
  });
  drawn.set(id, frame.cells);
}

async function show(state, marks) {
  const loads = [];
  for (const [index, pixels] of Object.entries(state.tiles)) {
    tiles.set(Number(index), imageOf(pixels, state.body));
  }
  for (const [id, frame] of Object.entries(state.frames)) {
    if (!$("frame-" + id)) continue;
    if ("png" in frame) {
      const img = $("frame-" + id);
      img.src = frame.png;
      loads.push(img.decode().catch(() => {}));
    } else if ("pixels" in frame) {
      paintPixels(id, frame, state.body);
    } else {
      paint(id, frame);
    }
  }
  if (marks) marks.drawn = performance.now();
  steps = state.steps;
  text("steps", steps);
  text("found", state.status.found);
  text("total", state.status.total ?? "");
  const of = state.status.total === null ? "none" : "";
  if ($("of").style.display !== of) $("of").style.display = of;
  text("unit", state.status.unit);
  html("details", state.status.details
    .map(([k, v]) => `<tr><td class="muted">${k}</td><td>${v}</td></tr>`).join(""));
  text("ended", state.ended ? `The episode has ended (${state.ended}): undo, or finish.` : "");
  const idle = finished || steps === 0;
  if ($("undo").disabled !== idle) $("undo").disabled = idle;
  if ($("finish").disabled !== idle) $("finish").disabled = idle;
  if (state.finished) done(state.finished);
  if (marks) marks.shown = performance.now();
  await Promise.all(loads);
  if (marks) marks.loaded = performance.now();
  await new Promise((resolve) => requestAnimationFrame(() => {
    if (marks) {
      marks.frame = performance.now();
      // a task queued from within the frame's rAF runs once its rendering (style, layout,
      // paint) is done
      const channel = new MessageChannel();
      channel.port1.onmessage = () => { marks.painted = performance.now(); };
      channel.port2.postMessage(0);
    }
    resolve();
  }));
  window.carrtSteps = steps;
}

function done(saved) {
  finished = true;
  text("note", saved.note);
  text("path", saved.path);
  text("command-train", saved.commands.train);
  text("command-run", saved.commands.run);
  $("done").style.display = "block";
  text("finish", "Saved");
  $("undo").disabled = true;
  $("finish").disabled = true;
  document.body.dataset.finished = "1";
}

async function pump() {
  if (busy) return;
  busy = true;
  while (queue.length) {
    const item = queue.shift();
    try {
      const body = {session: session, step: steps};
      if (item.kind === "key") body.key = item.key;
      const marks = item.t0 === undefined ? null : {event: item.t0, handler: item.t1};
      if (marks) marks.dequeued = performance.now();
      const state = await post(item.kind, body, marks);
      await show(state, marks);
      if (marks) {
        const end = performance.now();
        window.carrtLatencies.push(end - item.t0);
        marks.end = end;
        window.carrtMarks.push(marks);
      }
      text("error", "");
    } catch (err) {
      queue.length = 0;  // keys pressed after a refusal were pressed on a view that is stale
      text("error", err.message);
    }
  }
  busy = false;
}

function send(kind, extra) {
  if (finished || session === null) return;
  queue.push({kind: kind, ...extra});
  pump();
}

document.addEventListener("keydown", (e) => {
  if (finished || session === null) return;
  if ((e.ctrlKey || e.metaKey) && e.key.toLowerCase() === "z") {
    e.preventDefault(); send("undo", {}); return;
  }
  if (e.ctrlKey || e.metaKey || e.altKey) return;  // the browser's own shortcuts
  if (e.key === "Backspace") { e.preventDefault(); send("undo", {}); return; }
  const binding = keymap.get(e.key);
  if (!binding) return;
  e.preventDefault();
  let key = e.key;
  if (binding.chord) {  // the action is what the chord keys held together make
    held.add(e.key);
    key = chordKeys.filter((k) => held.has(k)).join("+");
  }
  if (e.repeat && queue.length) return;  // a held key does not pile up steps
  send("key", {key: key, t0: e.timeStamp, t1: performance.now()});
});
document.addEventListener("keyup", (e) => { held.delete(e.key); });
// keys released while the page had no focus send it no keyup
window.addEventListener("blur", () => held.clear());

// a clicked button gives its focus back, so that Space and Enter stay the game's keys
$("undo").addEventListener("click", (e) => { e.currentTarget.blur(); send("undo", {}); });
let confirmTimer = null;
$("finish").addEventListener("click", (e) => {
  const button = $("finish");
  button.blur();
  if (!button.classList.contains("confirm")) {
    button.classList.add("confirm");
    button.textContent = "Click again to save";
    confirmTimer = setTimeout(() => {
      button.classList.remove("confirm"); button.textContent = "Finish and save";
    }, 4000);
    return;
  }
  clearTimeout(confirmTimer);
  button.classList.remove("confirm");
  button.textContent = "Saving...";
  send("finish", {});
});

(async () => {
  try {
    await connect();
    const state = await post("start", {session: localStorage.getItem(storeKey)});
    session = state.session;
    localStorage.setItem(storeKey, session);
    setup(state);
    await show(state);
  } catch (err) {
    text("title", "");
    text("error", err.message);
    window.carrtSteps = -2;
  }
})();
</script>
</body>
</html>
"""
