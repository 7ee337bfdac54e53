// aodi studio: the page. Every number it shows comes from the server (the library);
// this file only reads the editors, sends the design, and draws what comes back.
"use strict";

const TOKEN = document.body.dataset.token;
const $ = (id) => document.getElementById(id);
const TABLES = ["plant", "primary", "filter", "digital", "simulation", "uncertain"];

const state = {
  initial: null,      // the document the server started with
  source: "",
  factory: null,
  lastGood: null,     // the last design the server accepted
  lastResult: null,
  uploadRef: null,    // "upload:NAME.csv" after an upload
  candidates: [],
  uncertain: null,    // the [uncertain] tables of a campaign file
  seq: 0,             // edits sent, for the max-Ts answers
  edits: 0,           // edits made (valid or not), for the messages
  lastTable: null,    // the table of the field edited last
};
// One request in flight; edits made meanwhile are coalesced into the next one.
let inflight = false;
let pending = null;
let maxTsTimer = null;
let campaignTimer = null;
// For the benchmark: one entry per answered edit (ms from the edit to the plots drawn).
window.__aodiTimings = [];
window.__aodiIdle = true;
window.__aodiSlowTimings = [];

// ---- parsing the editors ------------------------------------------------------------------

class FieldError extends Error {
  constructor(input, message) { super(message); this.input = input; }
}

function parseNumber(input, text) {
  const t = text.trim();
  if (t === "") throw new FieldError(input, "give a number");
  const v = Number(t);
  if (!Number.isFinite(v)) throw new FieldError(input, `'${t}' is not a finite number`);
  return v;
}

function parseList(input) {
  const t = input.value.trim();
  if (t === "") return [];
  return t.split(/[\s,;]+/).filter((x) => x !== "").map((x) => parseNumber(input, x));
}

// A root: "-1", "-15+2j", "-15-2j", "2j".
function parseRoot(input, token) {
  const t = token.replace(/\s+/g, "");
  if (!/j$/.test(t)) return parseNumber(input, t);
  const m = t.match(/^([+-]?[0-9.]+(?:e[+-]?[0-9]+)?)?([+-][0-9.]*(?:e[+-]?[0-9]+)?)?j$/i);
  if (!m) throw new FieldError(input, `'${token}' is not a root (write -15+2j)`);
  let re = 0, im;
  if (m[2] === undefined) { im = m[1] === undefined ? 1 : Number(m[1]); }
  else { re = m[1] === undefined ? 0 : Number(m[1]); im = m[2] === "+" ? 1 : m[2] === "-" ? -1 : Number(m[2]); }
  if (!Number.isFinite(re) || !Number.isFinite(im)) throw new FieldError(input, `'${token}' is not a root`);
  return im === 0 ? re : [re, im];
}

function parseRoots(input) {
  const t = input.value.trim();
  if (t === "") return [];
  return t.split(/[,;]+/).filter((x) => x.trim() !== "").map((x) => parseRoot(input, x));
}

function fmt(x, digits = 6) {
  if (x === null || x === undefined) return "inf";
  return Number(x).toPrecision(digits).replace(/(\.\d*?)0+(e|$)/, "$1$2").replace(/\.(e|$)/, "$1");
}

function formatRoots(list) {
  return (list || []).map((r) => Array.isArray(r)
    ? `${fmt(r[0])}${r[1] < 0 ? "-" : "+"}${fmt(Math.abs(r[1]))}j` : fmt(r)).join(", ");
}

function formatList(list) { return (list || []).map((x) => fmt(x, 10)).join(", "); }

// ---- the document and the editors ---------------------------------------------------------

function clone(x) { return JSON.parse(JSON.stringify(x)); }

// The server sends plotted samples as base64 float64 (see aodi.studio.session._series).
function f64(text) {
  const bytes = atob(text), out = new Uint8Array(bytes.length);
  for (let i = 0; i < bytes.length; i++) out[i] = bytes.charCodeAt(i);
  return new Float64Array(out.buffer);
}

function decode(res) {
  for (const [k, v] of Object.entries(res.curves)) if (typeof v === "string") res.curves[k] = f64(v);
  for (const r of Object.values(res.responses)) for (const k of ["t", "r", "y", "u"]) if (typeof r[k] === "string") r[k] = f64(r[k]);
  return res;
}

function modelForm(spec, allowFile) {
  if (allowFile && (spec.factory || spec.state_feedback)) return "file";
  if (spec.identify) return "identify";
  if (spec.approximate) return "approximate";
  if (spec.poles !== undefined) return "zpk";
  return "coeff";
}

function setForm(table, form) {
  $(`f-${table}`).dataset.form = form;
  $(`${table}-form`).value = form;
}

function fillModel(table, spec) {
  $(`${table}-num`).value = formatList(spec.num);
  $(`${table}-den`).value = formatList(spec.den);
  $(`${table}-zeros`).value = formatRoots(spec.zeros);
  $(`${table}-poles`).value = formatRoots(spec.poles);
  $(`${table}-gain`).value = spec.gain === undefined ? "" : fmt(spec.gain, 10);
  $(`${table}-delay`).value = fmt(spec.delay || 0, 10);
}

function fillForm(doc) {
  const plant = doc.plant || {};
  const primary = doc.primary || {};
  const filter = doc.filter || {};
  const digital = doc.digital || {};
  const sim = doc.simulation || {};
  const pf = modelForm(plant, true);
  setForm("plant", pf);
  $("plant-form").querySelector("option[value=file]").disabled = !(plant.factory || plant.state_feedback);
  fillModel("plant", plant);
  const params = $("plant-parameters");
  params.innerHTML = "";
  if (plant.factory) {
    $("plant-file-text").textContent = `factory ${plant.factory} (from ${state.source})`;
    for (const [k, v] of Object.entries(plant.parameters || {})) {
      const label = document.createElement("label");
      label.textContent = k + " ";
      const input = document.createElement("input");
      input.dataset.kind = "number"; input.dataset.parameter = k; input.value = fmt(v, 10);
      label.appendChild(input); params.appendChild(label);
    }
  } else if (plant.state_feedback) {
    $("plant-file-text").textContent = `state feedback x' = A x + b v(t - delay), v = K x + u (from ${state.source})`;
  }
  setForm("primary", modelForm(primary, false));
  fillModel("primary", primary);
  const approx = primary.approximate || {};
  $("primary-order").value = formatList(approx.order || [1, 0]);
  $("primary-band").value = approx.band === undefined ? "10" : fmt(approx.band, 10);
  const ident = primary.identify || {};
  $("primary-iorder").value = formatList(ident.order || [1, 0]);
  $("primary-idelay").value = fmt(ident.delay || 0, 10);
  if (ident.data) { state.uploadRef = ident.data; $("primary-upload").textContent = ident.data; }
  $("filter-eps").value = fmt(filter.eps, 10);
  $("eps-slider").value = Math.log10(filter.eps || 0.1);
  $("filter-N").value = filter.N === undefined || filter.N === null ? "" : String(filter.N);
  $("digital-ts").value = digital.ts === undefined || digital.ts === null ? "" : fmt(digital.ts, 10);
  $("digital-method").value = digital.method || "imc";
  $("simulation-t_final").value = fmt(sim.t_final === undefined ? 20 : sim.t_final, 10);
  $("simulation-dt").value = fmt(sim.dt === undefined ? 0.001 : sim.dt, 10);
}

function readModel(table) {
  const form = $(`${table}-form`).value;
  const out = {};
  if (form === "coeff") { out.num = parseList($(`${table}-num`)); out.den = parseList($(`${table}-den`)); }
  else if (form === "zpk") {
    out.zeros = parseRoots($(`${table}-zeros`)); out.poles = parseRoots($(`${table}-poles`));
    out.gain = parseNumber($(`${table}-gain`), $(`${table}-gain`).value);
  }
  return [form, out];
}

function readForm() {
  const doc = clone(state.initial);
  const [pf, plant] = readModel("plant");
  const delay = parseNumber($("plant-delay"), $("plant-delay").value);
  if (pf === "file") {
    doc.plant.delay = delay;
    for (const input of $("plant-parameters").querySelectorAll("input")) {
      doc.plant.parameters[input.dataset.parameter] = parseNumber(input, input.value);
    }
  } else {
    doc.plant = { ...plant, delay };
  }
  const [gf, primary] = readModel("primary");
  const dead = parseNumber($("primary-delay"), $("primary-delay").value);
  if (gf === "approximate") {
    primary.approximate = { order: parseList($("primary-order")), band: parseNumber($("primary-band"), $("primary-band").value) };
    primary.delay = dead;
  } else if (gf === "identify") {
    if (!state.uploadRef) throw new FieldError($("primary-csv"), "upload a CSV file with columns t, u, y");
    primary.identify = { data: state.uploadRef, order: parseList($("primary-iorder")),
      delay: parseNumber($("primary-idelay"), $("primary-idelay").value) };
  } else {
    primary.delay = dead;
  }
  doc.primary = primary;
  doc.filter = { eps: parseNumber($("filter-eps"), $("filter-eps").value) };
  const n = $("filter-N").value.trim();
  if (n !== "") {
    const v = Number(n);
    if (!Number.isInteger(v)) throw new FieldError($("filter-N"), "N must be a whole number >= 1");
    doc.filter.N = v;
  }
  const ts = $("digital-ts").value.trim();
  doc.digital = { method: $("digital-method").value };
  if (ts !== "") doc.digital.ts = parseNumber($("digital-ts"), ts);
  doc.simulation = { ...(doc.simulation || {}),
    t_final: parseNumber($("simulation-t_final"), $("simulation-t_final").value),
    dt: parseNumber($("simulation-dt"), $("simulation-dt").value) };
  return doc;
}

// ---- errors next to the fields -------------------------------------------------------------

function clearErrors() {
  for (const t of [...TABLES, "other"]) $(`e-${t}`).textContent = "";
  for (const el of document.querySelectorAll("input.bad")) el.classList.remove("bad");
}

// The table a server message is about: "SOURCE: table.key: ..." or the model it names.
function tableOf(message) {
  const rest = message.includes(": ") ? message.slice(message.indexOf(": ") + 2) : message;
  const head = rest.split(/[.:\s]/)[0];
  if (TABLES.includes(head)) return head;
  if (/\bGp\b|primary/.test(rest)) return "primary";
  if (/\bQ\b|\beps\b|\bN\b/.test(rest)) return "filter";
  if (/\bplant\b|\bG\b/.test(rest)) return "plant";
  return "other";
}

function showError(message, input) {
  let table = input ? input.closest("fieldset").dataset.table : tableOf(message);
  // a message that names no table is about the field the user just edited
  if (table === "other" && state.lastTable) table = state.lastTable;
  $(`e-${table || "other"}`).textContent = message;
  if (input) input.classList.add("bad");
  $("status").textContent = "invalid input: the last valid design is shown";
}

// ---- talking to the server -----------------------------------------------------------------

async function post(path, body, raw = false) {
  return fetch(path, {
    method: "POST",
    headers: { "X-Aodi-Token": TOKEN, "Content-Type": raw ? "application/octet-stream" : "application/json" },
    body: raw ? body : JSON.stringify(body),
  });
}

function schedule() {
  let doc;
  // a new edit supersedes the slow verdicts and the campaign of the last one
  clearTimeout(maxTsTimer);
  clearTimeout(campaignTimer);
  clearErrors();
  const seq = ++state.edits;  // the editors' state this answer will be about
  try { doc = readForm(); }
  catch (e) {
    if (e instanceof FieldError) { showError(e.message, e.input); return; }
    throw e;
  }
  if (inflight) { pending = { doc, t0: performance.now(), seq }; return; }
  send(doc, performance.now(), seq);
}

async function send(doc, t0, seq) {
  inflight = true; window.__aodiIdle = false;
  $("status").textContent = "computing...";
  let r, body;
  const t1 = performance.now();
  try {
    r = await post("/api/evaluate", doc);
    body = await r.json();
  } catch (e) {
    showError(`the studio server did not answer (${e}); is it still running?`);
    r = null;
  }
  try {
    if (r === null) return;
    // an answer about an older state of the editors draws (feedback while dragging) but
    // leaves the messages to the answer about the current one
    const current = seq === state.edits;
    if (!r.ok) { if (current) showError(body.error); }
    else {
      if (current) clearErrors();
      state.lastGood = doc; state.lastResult = decode(body.result);
      const t2 = performance.now();
      await render(body.result);
      const t3 = performance.now(), ms = t3 - t0;
      // where the time goes: waiting for the previous edit, the request (the library's
      // share apart), drawing
      window.__aodiTimings.push({ ms, wait_ms: t1 - t0, request_ms: t2 - t1,
        server_ms: 1000 * body.seconds, draw_ms: t3 - t2 });
      $("status").textContent = `updated in ${ms.toFixed(0)} ms (library ${(1000 * body.seconds).toFixed(0)} ms)`;
      askSlow(doc, body.result.verdicts.bound_deferred);
      askCampaign(doc);
    }
  } finally {
    inflight = false;
    if (pending) { const p = pending; pending = null; send(p.doc, p.t0, p.seq); }
    else window.__aodiIdle = true;
  }
}

function boundCard(bound, why) {
  setCard("bound", "Theorem 3 bound", bound ? `||e|| <= ${fmt(bound.P_L1, 4)} ||r - d||` : "none", why, bound ? "good" : "bad");
}

// The slow verdicts (the largest stable Ts; a delayed loop's Theorem 3 bound), asked after
// an edit is drawn; an answer for an older design is dropped.
function askSlow(doc, deferred) {
  clearTimeout(maxTsTimer);
  const seq = ++state.seq;
  setCard("maxts", "largest stable Ts", "computing...", "", "");
  if (deferred) setCard("bound", "Theorem 3 bound", "computing...", "the delayed loop's L1 norm", "");
  maxTsTimer = setTimeout(async () => {
    const t0 = performance.now();
    const r = await post("/api/slow", doc);
    const body = await r.json();
    if (seq !== state.seq) return;  // a newer design is on screen
    window.__aodiSlowTimings.push(performance.now() - t0);
    if (!r.ok) { setCard("maxts", "largest stable Ts", "n/a", body.error, "warn"); return; }
    if (deferred) boundCard(body.bound, body.bound ? "the L1 norm of P = 1/(1 + L), exact delay" : "the loop is unstable");
    if (body.note) { setCard("maxts", "largest stable Ts", "n/a", body.note, "warn"); return; }
    const v = body.max_stable_ts, [lo, hi] = body.ts_range;
    const range = `[${fmt(lo, 3)}, ${fmt(hi, 3)}] s`;
    if (v === null) setCard("maxts", "largest stable Ts", "none", `unstable at every Ts searched in ${range}`, "bad");
    else if (v >= hi) setCard("maxts", "largest stable Ts", `>= ${fmt(hi, 4)} s`, `stable at every Ts searched in ${range}`, "good");
    else setCard("maxts", "largest stable Ts", `${fmt(v, 4)} s`, `the first loss of stability in ${range}`, "good");
  }, 100);
}

// The box as campaign tables: one line "target lo hi" a parameter.
function readBox() {
  const box = {};
  const area = $("uncertain-box");
  for (const raw of area.value.split("\n")) {
    const line = raw.trim();
    if (line === "" || line.startsWith("#")) continue;
    const parts = line.split(/\s+/);
    if (parts.length !== 3) throw new FieldError(area, `'${line}': write target lo hi`);
    const lo = parseNumber(area, parts[1]), hi = parseNumber(area, parts[2]);
    box[parts[0].replace(/[^A-Za-z0-9_]/g, "_")] = { target: parts[0], uniform: [lo, hi] };
  }
  if (!Object.keys(box).length) throw new FieldError(area, "give at least one line: target lo hi");
  return box;
}

function defaultBox(doc) {
  const p = doc.plant, lines = [];
  if (state.uncertain) {
    for (const [name, u] of Object.entries(state.uncertain)) {
      if (u.uniform) lines.push(`${u.target || name} ${fmt(u.uniform[0])} ${fmt(u.uniform[1])}`);
    }
    return lines.join("\n");
  }
  if (p.gain !== undefined) lines.push(`gain ${fmt(0.8 * p.gain)} ${fmt(1.25 * p.gain)}`);
  else if (p.num) lines.push(`num[${p.num.length - 1}] ${fmt(0.8 * p.num[p.num.length - 1])} ${fmt(1.25 * p.num[p.num.length - 1])}`);
  const d = p.delay || 0;
  lines.push(`delay ${fmt(d)} ${fmt(d + 0.05)}`);
  return lines.join("\n");
}

function askCampaign(doc) {
  clearTimeout(campaignTimer);
  if (!$("uncertain-run").checked) return;
  $("uncertain-result").textContent = "waiting for the edits to settle...";
  campaignTimer = setTimeout(async () => {
    let box, samples;
    try { box = readBox(); samples = Number($("uncertain-samples").value); }
    catch (e) { if (e instanceof FieldError) { showError(e.message, e.input); return; } throw e; }
    $("uncertain-result").textContent = `running ${samples} samples...`;
    const t0 = performance.now();
    const r = await post("/api/campaign", { document: doc, uncertain: box, samples });
    const body = await r.json();
    if (!r.ok) { $("e-uncertain").textContent = body.error; $("uncertain-result").textContent = ""; return; }
    if (body.cancelled) return;  // a newer design stopped it
    const ci = body.ci95 ? ` (95 % interval ${fmt(body.ci95[0], 3)} to ${fmt(body.ci95[1], 3)})` : "";
    $("uncertain-result").textContent = `P(stable) = ${body.p_stable === null ? "n/a" : fmt(body.p_stable, 3)}${ci}: ` +
      `${body.stable} of ${body.samples - body.failed} samples stable (exact Theorem 1)` +
      (body.failed ? `; ${body.failed} without a verdict: ${body.error}` : "") + `, ${((performance.now() - t0) / 1000).toFixed(1)} s`;
  }, 600);
}

// The certified robust stability margin of the box (aodi.robust): on request, not after each edit.
async function certifyBox() {
  clearErrors();
  let doc, box;
  try { doc = readForm(); box = readBox(); }
  catch (e) { if (e instanceof FieldError) { showError(e.message, e.input); return; } throw e; }
  $("certify-result").textContent = "certifying the box...";
  const r = await post("/api/certify", { document: doc, uncertain: box });
  const body = await r.json();
  if (!r.ok) { $("e-uncertain").textContent = body.error; $("certify-result").textContent = ""; return; }
  const upper = body.upper === null ? "inf" : fmt(body.upper, 5);
  const verdict = body.robustly_stable ? "every plant of the box is stable" :
    (body.upper !== null && body.upper < 1 ? "the box holds unstable plants" : "the box is at its limit");
  const worst = body.worst ? "; destabilising plant " + Object.entries(body.worst).map(([k, v]) => `${k} = ${fmt(v, 5)}`).join(", ") +
    (body.omega === null ? "" : ` (a mode on the axis at ${fmt(body.omega, 4)} rad/s)`) : "";
  $("certify-result").textContent = `certified margin in [${fmt(body.lower, 5)}, ${upper}]: ${verdict}${worst}; ` +
    `${body.seconds.toFixed(1)} s` + (body.certified ? "" : ` (not to its tolerance: ${body.reason})`);
}

async function download(path, fallbackName) {
  clearErrors();
  let doc;
  try { doc = readForm(); } catch (e) { if (e instanceof FieldError) { showError(e.message, e.input); return; } throw e; }
  const r = await post(path, doc);
  if (!r.ok) { showError((await r.json()).error); return; }
  const blob = await r.blob();
  const name = (r.headers.get("Content-Disposition") || "").match(/filename="([^"]+)"/);
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob); a.download = name ? name[1] : fallbackName;
  document.body.appendChild(a); a.click(); a.remove();
}

// ---- the verdict panel ----------------------------------------------------------------------

function setCard(id, title, value, why, kind) {
  let el = $(`v-${id}`);
  if (!el) { el = document.createElement("div"); el.id = `v-${id}`; $("verdicts").appendChild(el); }
  el.className = `verdict ${kind || ""}`;
  el.innerHTML = "";
  const b = document.createElement("b"); b.textContent = title;
  const v = document.createElement("div"); v.className = "value"; v.textContent = value;
  const w = document.createElement("div"); w.className = "why"; w.textContent = why || "";
  el.append(b, v, w);
}

function renderVerdicts(res) {
  const v = res.verdicts, m = v.margins, sg = v.small_gain, d = v.digital;
  const rp = v.rightmost_pole;
  const pole = rp ? `${fmt(rp[0], 5)}${rp[1] ? (rp[1] < 0 ? " - " : " + ") + fmt(Math.abs(rp[1]), 5) + "j" : ""}` : "";
  setCard("stable", "Theorem 1 (exact)", v.stable ? "STABLE" : "UNSTABLE",
    (pole ? `rightmost pole ${pole}` + (v.max_real_part_error !== null ? ` (+- ${fmt(v.max_real_part_error, 2)})` : "") + "; " : "") +
    (v.unstable_poles ? `${v.unstable_poles} unstable pole(s); ` : "") + v.stability_reason, v.stable ? "good" : "bad");
  setCard("sg", "Theorem 2 (small gain)", `peak ${fmt(sg.peak, 4)}`,
    sg.reason, !sg.applicable ? "warn" : sg.holds ? "good" : "warn");
  if (!v.bound_deferred) boundCard(v.bound, v.bound ? "the L1 norm of P = 1/(1 + L); holds on the responses: " + v.bound.holds : "the loop is unstable");
  setCard("gm", "gain margin", m.gain_margin_db === null ? "inf" : `${fmt(m.gain_margin_db, 4)} dB`,
    m.phase_crossover ? `at ${fmt(m.phase_crossover, 4)} rad/s` : "no phase crossover", "");
  setCard("pm", "phase margin", m.phase_margin === null ? "inf" : `${fmt(m.phase_margin, 4)} deg`,
    m.gain_crossover ? `at ${fmt(m.gain_crossover, 4)} rad/s` : "no gain crossover", "");
  setCard("dm", "delay margin", m.delay_margin === null ? "inf" : `${fmt(m.delay_margin, 4)} s`,
    "the extra input delay that destabilises the loop", v.stable ? "" : "bad");
  setCard("mm", "modulus margin", `${fmt(m.modulus_margin, 4)}`,
    m.modulus_frequency ? `min |1 + L| at ${fmt(m.modulus_frequency, 4)} rad/s` : "", "");
  if (d.ts === null) setCard("digital", "digital controller", "no Ts", "give Ts for the sampled-data verdict", "");
  else if (d.note) setCard("digital", `digital at Ts = ${fmt(d.ts, 4)} s`, "n/a", d.note, "warn");
  else setCard("digital", `digital at Ts = ${fmt(d.ts, 4)} s (${d.method})`, d.stable ? "STABLE" : "UNSTABLE",
    `spectral radius ${fmt(d.spectral_radius, 6)} (exact ZOH loop)`, d.stable ? "good" : "bad");
  if (!$("v-maxts")) setCard("maxts", "largest stable Ts", "computing...", "", "");
}

// ---- the plots -------------------------------------------------------------------------------

const COLORS = { L: "#1f4e9c", S: "#c62828", T: "#2e7d32", phase: "#6a1b9a", u: "#ef6c00", r: "#777" };

function key(text, color) { return `<span style="color:${color}">${text}</span>`; }

function overlays() { return state.candidates.filter((c) => c.overlay); }

function bode(res) {
  const c = res.curves, m = res.verdicts.margins;
  // the reports' views (aodi.report.frequency): two decades around the crossovers (one above
  // with a dead time), each magnitude its upper envelope, the phase wrapped with breaks
  const mag = [
    { x: c.L_w, y: c.L_db, name: "|L| dB", color: COLORS.L },
    { x: c.S_w, y: c.S_db, name: "|S| dB", color: COLORS.S },
    { x: c.T_w, y: c.T_db, name: "|T| dB", color: COLORS.T },
  ];
  for (const cand of overlays()) {
    mag.push({ x: cand.result.curves.L_w, y: cand.result.curves.L_db, name: `|L| ${cand.name}`, color: "#888", dash: "dash", width: 1 });
  }
  // the margins come from the library (refined crossings), not from these samples
  const marks = [];
  if (m.gain_crossover) marks.push({ x: m.gain_crossover, y: 0, text: `PM ${fmt(m.phase_margin, 3)} deg` });
  if (m.phase_crossover) marks.push({ x: m.phase_crossover, y: -m.gain_margin_db, text: `GM ${fmt(m.gain_margin_db, 3)} dB`, ay: 30 });
  if (m.modulus_frequency) marks.push({ x: m.modulus_frequency, y: -20 * Math.log10(m.modulus_margin),
    text: `max |S| = 1/${fmt(m.modulus_margin, 3)}`, ay: -40, ax: 40, color: COLORS.S });
  const notes = [];
  if (m.delay_margin !== null && m.gain_crossover) notes.push({ x: 0.01, y: 0.06, text: `delay margin ${fmt(m.delay_margin, 3)} s` });
  const phase = { x: c.omega, y: c.L_phase, name: c.phase_wrapped ? "arg L, wrapped (deg)" : "arg L (deg)", color: COLORS.phase };
  return {
    title: `Bode: ${key("|L|", COLORS.L)} (L = C G), ${key("|S|", COLORS.S)}, ${key("|T|", COLORS.T)}, ${key("arg L", COLORS.phase)}`,
    xlog: true, xlabel: "w (rad/s)",
    panels: [
      { weight: 0.55, ylabel: "dB", series: mag, marks, notes, hlines: [{ y: 0, dash: "dot" }] },
      c.phase_wrapped
        ? { weight: 0.45, ylabel: "deg, wrapped", series: [phase], yrange: [-370, 10], yticks: [-360, -180, 0] }
        : { weight: 0.45, ylabel: "deg", series: [phase], yincrs: [15, 30, 45, 90, 180, 360, 720, 1440, 3600], yspace: 16 },
    ],
  };
}

function nyquist(res) {
  const c = res.curves, mm = res.verdicts.margins.modulus_margin;
  return {
    title: `Nyquist near -1 (modulus margin ${fmt(mm, 3)})`, xlabel: "Re L",
    panels: [{
      ylabel: "Im L", xrange: [-3, 1.5], yrange: [-2.5, 2.5], equal: true,
      series: [
        { x: c.L_re, y: c.L_im, name: "L(jw)", color: COLORS.L },
        { x: c.L_re, y: Array.from(c.L_im, (v) => -v), name: "L(-jw)", color: COLORS.L, dash: "dot", width: 1 },
      ],
      markers: [{ name: "-1", x: [-1], y: [0], symbol: "x", size: 10, color: "#c62828" }],
      circles: [{ x: -1, y: 0, r: mm, color: "#c62828", dash: "dash" }],
    }],
  };
}

function theorem2(res, eps) {
  const c = res.curves, sg = res.verdicts.small_gain;
  // as the report's figure: |1 - G/Gp|, |Q| and their product around the filter's corner, upper envelopes
  const series = [
    { x: c.t2_w, y: c.t2_uncertainty, name: "|1 - G/Gp|", color: COLORS.S, width: 1 },
    { x: c.t2_w, y: c.t2_Q, name: "|Q|", color: COLORS.u, width: 1 },
    { x: c.t2_w, y: c.theorem2, name: "|(1 - G/Gp) Q|", color: COLORS.L },
  ];
  for (const cand of overlays()) series.push({ x: cand.result.curves.t2_w, y: cand.result.curves.theorem2, name: cand.name, color: "#888", dash: "dash", width: 1 });
  return {
    title: `Theorem 2: ${key("|(1 - G/Gp) Q|", COLORS.L)} peak ${fmt(sg.peak, 4)} ${sg.holds ? "< 1" : ">= 1"}; `
      + `${key("|1 - G/Gp|", COLORS.S)}, ${key("|Q|", COLORS.u)} (drag: w = 1/eps)`,
    xlog: true, xlabel: "w (rad/s)", fixed: true,
    vlines: [{ x: 1 / eps, color: "#ef6c00", width: 3, onDrop: (w) => setEps(1 / w) }],
    panels: [{
      ylog: true, ylabel: "magnitude", series,
      markers: [{ name: "peak", x: [sg.omega || c.t2_w[0]], y: [sg.peak], size: 9, color: sg.holds ? "#2e7d32" : "#c62828" }],
      hlines: [{ y: 1, color: "#c62828", dash: "dash" }],
    }],
  };
}

function pzmap(res) {
  const { poles, zeros } = res.primary;
  const all = [...poles, ...zeros];
  const span = Math.max(1, ...all.map((r) => Math.hypot(r[0], r[1]))) * 1.6;
  // a handle on each pole of the upper half-plane: its conjugate follows, a real pole stays real
  const upper = poles.filter((p) => p[1] >= 0);
  const handles = upper.map((p) => ({ x: p[0], y: p[1], r: span * 0.04, color: COLORS.L, fill: "rgba(31,78,156,0.15)",
    onDrop: () => onPoleDrop(handles) }));
  return {
    title: "Gp: poles and zeros (drag a pole; the DC gain is kept)", xlabel: "Re s", fixed: true,
    panels: [{
      ylabel: "Im s", xrange: [-span, span * 0.3], yrange: [-span * 0.6, span * 0.6], equal: true, series: [],
      markers: [{ name: "poles", x: poles.map((p) => p[0]), y: poles.map((p) => p[1]), symbol: "x", size: 11, color: COLORS.L },
        { name: "zeros", x: zeros.map((z) => z[0]), y: zeros.map((z) => z[1]), symbol: "o", size: 11, color: COLORS.S }],
      hlines: [{ y: 0, color: "#bbb" }], handles,
    }],
    vlines: [{ x: 0, color: "#bbb" }],
  };
}

function responses(res) {
  const st = res.responses.step, sn = res.responses.sine;
  const spec = {
    title: `responses: ${key("r", COLORS.r)} (dotted), ${key("y", COLORS.L)} to the step, ${key("y", COLORS.T)} to the sine; ${key("u", COLORS.u)} (step), ${key("u", COLORS.phase)} (sine)`,
    xlabel: "t (s)",
  };
  const unstable = !res.verdicts.stable || st.diverged || sn.diverged;
  if (unstable) {
    spec.panels = [{ ylabel: "step", series: [{ x: st.t, y: st.r, name: "r (step)", color: COLORS.r }],
      notes: [{ x: 0.5, y: 0.5, align: "center", size: 18, color: "#c62828",
        text: "UNSTABLE: the closed loop diverges, so no response is drawn" }] }];
    return spec;
  }
  const step = [
    { x: st.t, y: st.r, name: "r", color: COLORS.r, dash: "dot" },
    { x: st.t, y: st.y, name: "y (step)", color: COLORS.L },
  ];
  for (const cand of overlays()) {
    const cs = cand.result.responses.step;
    if (cs.y) step.push({ x: cs.t, y: cs.y, name: `y ${cand.name}`, color: "#888", dash: "dash", width: 1 });
  }
  spec.panels = [
    { ylabel: "step", series: step },
    { ylabel: "sine", series: [{ x: sn.t, y: sn.r, name: "r (sine)", color: COLORS.r, dash: "dot" },
      { x: sn.t, y: sn.y, name: "y (sine)", color: COLORS.T }] },
    { ylabel: "u", series: [{ x: st.t, y: st.u, name: "u (step)", color: COLORS.u },
      { x: sn.t, y: sn.u, name: "u (sine)", color: COLORS.phase, width: 1 }] },
  ];
  return spec;
}

async function render(res) {
  renderVerdicts(res);
  $("plant-text").textContent = "G = " + res.plant_text;
  $("primary-text").textContent = "Gp = " + res.primary.text;
  const eps = Number($("filter-eps").value);
  const plots = [["p-bode", bode], ["p-nyquist", nyquist], ["p-theorem2", (r) => theorem2(r, eps)],
    ["p-pz", pzmap], ["p-responses", responses]];
  const times = {};
  const pzKey = JSON.stringify(res.primary);
  for (const [id, spec] of plots) {
    if (id === "p-pz" && pzKey === state.pzKey) continue;  // Gp unchanged: the map is too
    const t0 = performance.now();
    AodiPlot.draw($(id), spec(res));
    times[id] = performance.now() - t0;
  }
  state.pzKey = pzKey;
  window.__aodiPlotTimes = times;
  // the page's time includes the browser's paint of the canvases
  await new Promise((resolve) => requestAnimationFrame(() => resolve()));
}

// ---- dragging on the plots ---------------------------------------------------------------------

function setEps(eps) {
  if (!(eps > 0) || !Number.isFinite(eps)) return;
  $("filter-eps").value = fmt(eps, 6);
  $("eps-slider").value = Math.log10(eps);
  schedule();
}

// prod(-r) over roots given as numbers or [re, im] (a conjugate pair's two entries give |r|^2)
function prodNeg(list) {
  return list.reduce((acc, r) => {
    const [re, im] = Array.isArray(r) ? r : [r, 0];
    return acc * (im === 0 ? -re : Math.hypot(re, im));
  }, 1);
}

// Gp(0): num(0)/den(0), or k prod(-z) / prod(-p)
function dcGain(res) {
  if ($("primary-form").value === "coeff") {
    const num = parseList($("primary-num")), den = parseList($("primary-den"));
    return num[num.length - 1] / den[den.length - 1];
  }
  return Number($("primary-gain").value) * prodNeg(res.primary.zeros) / prodNeg(res.primary.poles);
}

// a pole's handle dropped: Gp's poles from the handles (conjugates follow), its DC gain kept
function onPoleDrop(handles) {
  const res = state.lastResult;
  if (!res) return;
  const form = $("primary-form").value;
  if (form !== "coeff" && form !== "zpk") { showError("drag a pole of a Gp given by coefficients or poles", $("primary-poles")); return; }
  const upper = res.primary.poles.filter((p) => p[1] >= 0);
  const dc = dcGain(res);
  const poles = [];
  upper.forEach((p, i) => {
    // the digits the editor shows, so that the gain keeps the DC gain of the Gp analysed
    const re = Number(fmt(handles[i].x));
    const im = p[1] === 0 ? 0 : Math.abs(Number(fmt(handles[i].y)));  // a real pole stays real
    if (im === 0) poles.push(re); else poles.push([re, im], [re, -im]);
  });
  const zeros = res.primary.zeros.map((z) => (z[1] === 0 ? Number(fmt(z[0])) : [Number(fmt(z[0])), Number(fmt(z[1]))]));
  setForm("primary", "zpk");
  $("primary-zeros").value = formatRoots(zeros);
  $("primary-poles").value = formatRoots(poles);
  $("primary-gain").value = fmt(dc * prodNeg(poles) / prodNeg(zeros), 8);
  schedule();
}

// ---- candidates ----------------------------------------------------------------------------------

function renderCandidates() {
  const ul = $("candidates");
  ul.innerHTML = "";
  state.candidates.forEach((c, i) => {
    const li = document.createElement("li");
    const box = document.createElement("input"); box.type = "checkbox"; box.checked = c.overlay; box.title = "overlay on the plots";
    box.addEventListener("change", () => { c.overlay = box.checked; if (state.lastResult) render(state.lastResult); });
    const a = document.createElement("a"); a.textContent = c.name; a.title = "restore this design";
    a.addEventListener("click", () => { fillForm(c.doc); schedule(); });
    const rm = document.createElement("button"); rm.textContent = "x"; rm.title = "remove";
    rm.addEventListener("click", () => { state.candidates.splice(i, 1); renderCandidates(); if (state.lastResult) render(state.lastResult); });
    const verdict = document.createElement("span");
    verdict.textContent = c.result.verdicts.stable ? "stable" : "UNSTABLE";
    li.append(box, a, verdict, rm); ul.appendChild(li);
  });
}

function keep() {
  if (!state.lastGood) return;
  const d = state.lastGood;
  const name = `#${state.candidates.length + 1} eps=${fmt(d.filter.eps, 3)}${d.filter.N ? " N=" + d.filter.N : ""}`;
  state.candidates.push({ name, doc: clone(d), result: state.lastResult, overlay: true });
  renderCandidates();
  render(state.lastResult);
}

// ---- start -----------------------------------------------------------------------------------------

async function upload(file) {
  const r = await post(`/api/upload?name=${encodeURIComponent(file.name)}`, await file.arrayBuffer(), true);
  const body = await r.json();
  if (!r.ok) { showError(body.error, $("primary-csv")); return; }
  state.uploadRef = body.ref;
  $("primary-upload").textContent = body.ref;
  schedule();
}

async function start() {
  const r = await fetch("/api/document", { headers: { "X-Aodi-Token": TOKEN } });
  const body = await r.json();
  state.initial = body.document; state.source = body.source; state.factory = body.factory;
  state.uncertain = body.uncertain;
  $("source").textContent = body.source;
  fillForm(state.initial);
  $("uncertain-box").value = defaultBox(state.initial);
  $("uncertain-run").checked = !!state.uncertain;
  for (const el of [$("uncertain-box"), $("uncertain-run"), $("uncertain-samples")]) {
    el.addEventListener(el.type === "checkbox" ? "change" : "input", () => { if (state.lastGood) askCampaign(state.lastGood); });
  }
  for (const el of document.querySelectorAll("#editors input[data-kind], #editors select")) {
    if (el.closest("#f-uncertain")) continue;  // the box reruns the campaign only
    el.addEventListener(el.tagName === "SELECT" ? "change" : "input", () => {
      state.lastTable = el.closest("fieldset").dataset.table;
      if (el.id === "plant-form" || el.id === "primary-form") $(`f-${el.id.split("-")[0]}`).dataset.form = el.value;
      if (el.id === "filter-eps") { const v = Number(el.value); if (v > 0) $("eps-slider").value = Math.log10(v); }
      schedule();
    });
  }
  $("plant-parameters").addEventListener("input", schedule);
  $("eps-slider").addEventListener("input", () => { $("filter-eps").value = fmt(Math.pow(10, Number($("eps-slider").value)), 4); schedule(); });
  $("primary-csv").addEventListener("change", (e) => { if (e.target.files.length) upload(e.target.files[0]); });
  $("keep").addEventListener("click", keep);
  $("save").addEventListener("click", () => download("/api/save", "design.toml"));
  $("report").addEventListener("click", () => download("/api/report", "report.html"));
  $("export").addEventListener("click", () => download("/api/export", "aodi_ctrl.zip"));
  $("btn-certify").addEventListener("click", certifyBox);
  schedule();
}

start();
