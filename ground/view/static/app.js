// mq-view page: receives versioned JSON frames over one WebSocket and draws them on canvases.
// Hand-written (no third-party code). Frames: docs/ground-tools.md "mq-view"; positions NED metres,
// shown as north/east/altitude up; angles degrees; rotor speeds W/W_max.
"use strict";
const FRAME_VERSION = 1;
const TOKEN = new URLSearchParams(location.search).get("token") || "";
const MAX_ROWS = 24000;            // 20 min at 20 Hz
const COLORS = { truth: "#e65100", est: "#1565c0", ref: "#888888", mission: "#6a1b9a" };
const $ = (id) => document.querySelector(`[data-testid="${id}"]`);

let rows = [];                     // [t, est, ref, truth, att, att_sp] as the server's history rows
let mission = [];
let flight = null;
let frames = 0;
let last = null;
let drawPending = false;
let socket = null;
let retryMs = 500;

const fmt = (v, d = 2) => (v === null || v === undefined ? "-" : Number(v).toFixed(d));

function buildMotorRows() {
  const body = document.getElementById("motor-rows");
  for (let m = 1; m <= 6; m++) {
    const tr = document.createElement("tr");
    tr.innerHTML = `<td>${m}</td><td class="bar"><div id="bar-${m}" style="width:0"></div></td>` +
      `<td data-testid="motor-${m}">-</td><td data-testid="fault-${m}">-</td><td data-testid="eff-${m}">-</td>`;
    body.appendChild(tr);
  }
}

function newFlight(id) {
  flight = id;
  rows = [];
  mission = [];
  document.getElementById("statustext").innerHTML = "";
  $("flight").textContent = id === null ? "-" : String(id);
}

function addTexts(texts) {
  const log = document.getElementById("statustext");
  for (const [, t, sev, text] of texts) {
    const li = document.createElement("li");
    li.className = `sev-${sev}`;
    li.textContent = `${t === null ? "   -   " : t.toFixed(2).padStart(7)} s  ${sev.toUpperCase()}  ${text}`;
    log.appendChild(li);
  }
  if (texts.length) log.scrollTop = log.scrollHeight;
}

function onHello(h) {
  if (h.v !== FRAME_VERSION) { setLink(`server frame version ${h.v}, page ${FRAME_VERSION}`, false); return; }
  newFlight(h.flight);
  rows = h.history.slice();
  addTexts(h.texts);
  document.getElementById("control").hidden = !h.control;
}

function onFrame(f) {
  if (f.v !== FRAME_VERSION) return;
  if (f.flight !== flight) newFlight(f.flight);
  frames += 1;
  last = f;
  if (f.t !== null) {
    const prev = rows.length ? rows[rows.length - 1][0] : null;
    if (prev === null || f.t > prev) rows.push([f.t, f.est, f.ref, f.truth, f.att, f.att_sp]);
    if (rows.length > MAX_ROWS) rows.splice(0, rows.length - MAX_ROWS);
  }
  mission = f.mission;
  addTexts(f.texts);
  $("frames").textContent = String(frames);
  $("mode").textContent = f.mode ?? "-";
  $("armed").textContent = f.armed === null ? "-" : (f.armed ? "ARMED" : "disarmed");
  $("item").textContent = f.item ? `${f.item[0] + 1} of ${f.item[1]}` : "-";
  $("sim-time").textContent = fmt(f.t, 2);
  $("rtf").textContent = fmt(f.rtf, 2);
  const pos = f.est || f.truth;
  document.getElementById("pos-src").textContent = f.est ? "(estimate)" : (f.truth ? "(truth)" : "");
  $("pos-north").textContent = pos ? fmt(pos[0]) : "-";
  $("pos-east").textContent = pos ? fmt(pos[1]) : "-";
  $("alt").textContent = pos ? fmt(-pos[2]) : "-";
  for (let m = 1; m <= 6; m++) {
    const w = f.w ? f.w[m - 1] : null;
    $(`motor-${m}`).textContent = fmt(w, 3);
    document.getElementById(`bar-${m}`).style.width = w === null ? "0" : `${(100 * w).toFixed(1)}%`;
    const loss = f.loss[m - 1], since = f.loss_t[m - 1];
    const cell = $(`fault-${m}`);
    cell.textContent = fmt(loss, 2);
    cell.dataset.since = since === null ? "" : String(since);
    cell.title = since === null ? "" : `seen at sim t = ${since.toFixed(2)} s`;
    cell.className = loss ? "faulty" : "";
    const k = f.eff[m - 1], eff = $(`eff-${m}`);           // k = 1 - beta (DESIGN: MOTn_EFF)
    eff.textContent = k === null ? "-" : fmt(1 - k, 2);
    eff.title = k === null ? "the vehicle sends no MOT" + m + "_EFF" : `MOT${m}_EFF k = ${k.toFixed(3)}`;
  }
  if (f.error) setLink(`source error: ${f.error}`, false);
  else if (f.source === "replay") setLink(f.ended ? "replay ended" : "replay", true);
  else if (f.link_s === null) setLink("no link yet", false);
  else if (f.link_s > 2) setLink(`no link, ${Math.round(f.link_s)} s`, false);
  else setLink("link ok", true);
  if (!drawPending) { drawPending = true; requestAnimationFrame(draw); }
}

function setLink(text, ok) {
  const el = $("link");
  el.textContent = text;
  el.className = `link ${ok ? "ok" : "bad"}`;
}

// ---- drawing ----------------------------------------------------------------------------
function draw() {
  drawPending = false;
  drawPath();
  drawSeries(document.getElementById("altplot"), [
    { color: COLORS.ref, get: (r) => (r[2] ? -r[2][2] : null) },
    { color: COLORS.truth, get: (r) => (r[3] ? -r[3][2] : null) },
    { color: COLORS.est, get: (r) => (r[1] ? -r[1][2] : null) },
  ], 0, 1);
  const att = document.getElementById("attplot");
  att.getContext("2d").clearRect(0, 0, att.width, att.height);
  ["roll", "pitch", "yaw"].forEach((name, i) => drawSeries(att, [
    { color: COLORS.ref, get: (r) => (r[5] ? r[5][i] : null) },
    { color: COLORS.est, get: (r) => (r[4] ? r[4][i] : null) },
  ], i, 3, name));
}

// A long flight is drawn from at most ~DRAW_POINTS of its rows (the page redraws at the frame rate).
const DRAW_POINTS = 4000;
const drawStep = () => Math.max(1, Math.floor(rows.length / DRAW_POINTS));

function drawPath() {
  const c = document.getElementById("path"), g = c.getContext("2d");
  g.clearRect(0, 0, c.width, c.height);
  const pts = [];
  for (const r of rows) for (const k of [1, 2, 3]) if (r[k]) pts.push(r[k]);
  for (const p of mission) pts.push(p);
  if (!pts.length) return;
  let nMin = Infinity, nMax = -Infinity, eMin = Infinity, eMax = -Infinity;
  for (const p of pts) { nMin = Math.min(nMin, p[0]); nMax = Math.max(nMax, p[0]); eMin = Math.min(eMin, p[1]); eMax = Math.max(eMax, p[1]); }
  const span = Math.max(nMax - nMin, eMax - eMin, 1.0) * 1.15, pad = 20;
  const scale = (c.width - 2 * pad) / span, nMid = (nMax + nMin) / 2, eMid = (eMax + eMin) / 2;
  const X = (e) => c.width / 2 + (e - eMid) * scale, Y = (n) => c.height / 2 - (n - nMid) * scale;
  drawGrid(g, c, X, Y, nMid, eMid, span);
  const line = (k, color, width) => {
    g.strokeStyle = color; g.lineWidth = width; g.beginPath();
    let pen = false;
    for (let i = 0; i < rows.length; i += drawStep()) {
      const p = rows[i][k];
      if (!p) { pen = false; continue; }
      if (pen) g.lineTo(X(p[1]), Y(p[0])); else { g.moveTo(X(p[1]), Y(p[0])); pen = true; }
    }
    g.stroke();
  };
  g.setLineDash([5, 4]);
  g.strokeStyle = COLORS.mission; g.lineWidth = 1; g.beginPath();
  mission.forEach((p, i) => (i ? g.lineTo(X(p[1]), Y(p[0])) : g.moveTo(X(p[1]), Y(p[0]))));
  g.stroke();
  g.setLineDash([]);
  g.fillStyle = COLORS.mission;
  for (const p of mission) g.fillRect(X(p[1]) - 4, Y(p[0]) - 4, 8, 8);
  line(2, COLORS.ref, 1.5);
  line(3, COLORS.truth, 2);
  line(1, COLORS.est, 1.5);
  const now = rows.length ? (rows[rows.length - 1][3] || rows[rows.length - 1][1]) : null;
  if (now) { g.fillStyle = "#000"; g.beginPath(); g.arc(X(now[1]), Y(now[0]), 5, 0, 2 * Math.PI); g.fill(); }
}

function drawGrid(g, c, X, Y, nMid, eMid, span) {
  const step = niceStep(span / 6);
  g.strokeStyle = "#eee"; g.fillStyle = "#999"; g.lineWidth = 1; g.font = "11px sans-serif";
  for (let v = Math.floor((eMid - span) / step) * step; v <= eMid + span; v += step) {
    g.beginPath(); g.moveTo(X(v), 0); g.lineTo(X(v), c.height); g.stroke();
    g.fillText(`E ${+v.toFixed(2)}`, X(v) + 2, c.height - 4);
  }
  for (let v = Math.floor((nMid - span) / step) * step; v <= nMid + span; v += step) {
    g.beginPath(); g.moveTo(0, Y(v)); g.lineTo(c.width, Y(v)); g.stroke();
    g.fillText(`N ${+v.toFixed(2)}`, 2, Y(v) - 2);
  }
}

function niceStep(raw) {
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
  return 10 * p;
}

// One panel of a canvas split into `of` rows: each series over the whole flight's time.
function drawSeries(c, series, index, of, label) {
  const g = c.getContext("2d"), h = c.height / of, top = index * h, left = 44, right = c.width - 6;
  if (of === 1) g.clearRect(0, 0, c.width, c.height);
  if (rows.length < 2) return;
  const t0 = rows[0][0], t1 = rows[rows.length - 1][0];
  let lo = Infinity, hi = -Infinity;
  for (const s of series) for (const r of rows) { const v = s.get(r); if (v !== null) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }
  if (lo === Infinity) return;
  if (hi - lo < 0.5) { const m = (hi + lo) / 2; lo = m - 0.25; hi = m + 0.25; }
  const X = (t) => left + (t - t0) / Math.max(t1 - t0, 1e-6) * (right - left);
  const Y = (v) => top + h - 12 - (v - lo) / (hi - lo) * (h - 22);
  g.fillStyle = "#666"; g.font = "11px sans-serif";
  g.fillText(hi.toFixed(1), 2, top + 12); g.fillText(lo.toFixed(1), 2, top + h - 10);
  if (label) g.fillText(label, left + 4, top + 12);
  g.fillText(`${t0.toFixed(0)} s`, left, top + h - 1); g.fillText(`${t1.toFixed(1)} s`, right - 40, top + h - 1);
  g.strokeStyle = "#ddd"; g.strokeRect(left, top + 2, right - left, h - 14);
  for (const s of series) {
    g.strokeStyle = s.color; g.lineWidth = 1.5; g.beginPath();
    let pen = false;
    for (let i = 0; i < rows.length; i += drawStep()) {
      const r = rows[i], v = s.get(r);
      if (v === null) { pen = false; continue; }
      if (pen) g.lineTo(X(r[0]), Y(v)); else { g.moveTo(X(r[0]), Y(v)); pen = true; }
    }
    g.stroke();
  }
}

// ---- the connection ---------------------------------------------------------------------
function connect() {
  const url = `${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws?token=${encodeURIComponent(TOKEN)}`;
  socket = new WebSocket(url);
  socket.onopen = () => { retryMs = 500; };
  socket.onmessage = (ev) => {
    const msg = JSON.parse(ev.data);
    if (msg.type === "frame") onFrame(msg);
    else if (msg.type === "hello") onHello(msg);
    else if (msg.type === "ack") onAck(msg);
  };
  socket.onclose = () => {
    setLink(`view disconnected, reconnecting`, false);
    setTimeout(connect, retryMs);
    retryMs = Math.min(retryMs * 2, 5000);
  };
}

function onAck(a) {
  const li = document.createElement("li");
  li.className = a.ok ? "ack-ok" : "ack-bad";
  li.textContent = `${a.cmd}: ${a.text}`;
  document.getElementById("acks").prepend(li);
}

function sendCommand(cmd) {
  const req = { cmd };
  if (cmd === "fault_inject" || cmd === "fault_clear") req.motor = Number(document.getElementById("ctl-motor").value);
  if (cmd === "fault_inject") req.loss = Number(document.getElementById("ctl-loss").value);
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(req));
  else onAck({ cmd, ok: false, text: "not connected" });
}

buildMotorRows();
document.querySelectorAll("#control button").forEach((b) => b.addEventListener("click", () => sendCommand(b.dataset.cmd)));
connect();
