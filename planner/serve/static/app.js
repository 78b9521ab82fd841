// The playground's page: three editors (a textarea with a gutter of line
// numbers, where errors and warnings are marked), and the buttons, each a
// call to the server's JSON API (planner/serve/app.py).  Plain JS, nothing
// loaded from elsewhere, so the page works on a classroom network offline.
"use strict";

const $ = (id) => document.getElementById(id);
const FILES = { "domain.pddl": "domain", "problem.pddl": "problem", "plan.txt": "plan" };

// ------------------------------------------------------------------ editors
class Editor {
  constructor(root, name) {
    this.name = name;
    this.root = root;
    this.gutter = document.createElement("div");
    this.gutter.className = "gutter";
    this.area = document.createElement("textarea");
    this.area.spellcheck = false;
    this.area.setAttribute("aria-label", name);
    this.area.name = name;
    root.append(this.gutter, this.area);
    this.marks = new Map();        // line -> [class, message]
    this.area.addEventListener("input", () => { this.marks.clear(); this.renderGutter(); });
    this.area.addEventListener("scroll", () => { this.gutter.scrollTop = this.area.scrollTop; });
    for (const ev of ["dragenter", "dragover"]) {
      root.addEventListener(ev, (e) => { e.preventDefault(); root.classList.add("drop"); });
    }
    root.addEventListener("dragleave", () => root.classList.remove("drop"));
    root.addEventListener("drop", (e) => {
      e.preventDefault();
      root.classList.remove("drop");
      const file = e.dataTransfer.files[0];
      if (file) readFile(file).then((text) => this.set(text));
    });
    this.renderGutter();
  }
  get value() { return this.area.value; }
  set(text) { this.area.value = text; this.marks.clear(); this.renderGutter(); }
  mark(line, cls, message) { this.marks.set(line, [cls, message]); this.renderGutter(); }
  clearMarks(cls) {
    for (const [line, [c]] of [...this.marks]) if (!cls || c === cls) this.marks.delete(line);
    this.renderGutter();
  }
  renderGutter() {
    const n = Math.max(1, this.area.value.split("\n").length);
    const parts = [];
    for (let i = 1; i <= n; i++) {
      const m = this.marks.get(i);
      const attrs = m ? ` class="${m[0]}" title="${escapeHtml(m[1])}"` : "";
      parts.push(`<div data-line="${i}"${attrs}>${i}</div>`);
    }
    this.gutter.innerHTML = parts.join("") + "<div></div><div></div>";
    this.gutter.scrollTop = this.area.scrollTop;
  }
  goTo(line, column) {
    const lines = this.area.value.split("\n");
    let pos = 0;
    for (let i = 0; i < Math.min(line - 1, lines.length); i++) pos += lines[i].length + 1;
    const start = pos + Math.max(0, (column || 1) - 1);
    const end = pos + (lines[line - 1] || "").length;
    this.area.focus();
    this.area.setSelectionRange(start, Math.max(start, end));
    this.area.scrollTop = Math.max(0, (line - 4) * 18);
  }
}

const editors = {
  domain: new Editor($("ed-domain"), "domain"),
  problem: new Editor($("ed-problem"), "problem"),
  plan: new Editor($("ed-plan"), "plan"),
};

function escapeHtml(s) {
  return String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;",
    '"': "&quot;", "'": "&#39;" }[c]));
}

function readFile(file) {
  return new Promise((resolve, reject) => {
    const r = new FileReader();
    r.onload = () => resolve(String(r.result));
    r.onerror = () => reject(r.error);
    r.readAsText(file);
  });
}

// ---------------------------------------------------------------- the output
function setStatus(text, kind) {
  const s = $("status");
  s.textContent = text;
  s.className = "status" + (kind ? " " + kind : "");
}

function clearOutput() {
  $("messages").innerHTML = "";
  $("result").innerHTML = "";
  $("stepper").hidden = true;
  for (const e of Object.values(editors)) e.clearMarks();
}

// One message (an error or a warning) in the list and at its line.
function showMessage(item, cls) {
  const li = document.createElement("li");
  li.className = cls;
  li.textContent = item.text + (item.hint ? "\nhint: " + item.hint : "");
  const span = item.span;
  const ed = span && editors[FILES[span.file]];
  if (ed) {
    ed.mark(span.line, cls, item.text);
    li.dataset.editor = ed.name;
    li.dataset.line = span.line;
    li.addEventListener("click", () => ed.goTo(span.line, span.column));
  }
  $("messages").append(li);
}

function showWarnings(warnings) {
  for (const w of warnings || []) showMessage(w, w.note ? "note" : "warning");
}

async function api(path, body) {
  let resp;
  try {
    resp = await fetch(path, { method: "POST", headers: { "Content-Type": "application/json" },
                              body: JSON.stringify(body) });
  } catch (err) {
    return { ok: false, error: { text: "the server cannot be reached: " + err } };
  }
  let data;
  try { data = await resp.json(); } catch (err) {
    data = { ok: false, error: { text: `the server answered ${resp.status}` } };
  }
  return data;
}

function texts(withPlan) {
  const t = { domain: editors.domain.value, problem: editors.problem.value };
  if (withPlan) t.plan = editors.plan.value;
  return t;
}

// Run a button's request: on an error, show it at its line; else hand on.
async function run(label, path, withPlan, then) {
  clearOutput();
  setStatus(label + "…");
  const t0 = performance.now();
  const data = await api(path, texts(withPlan));
  const ms = Math.round(performance.now() - t0);
  if (!data.ok) {
    setStatus(`${label}: error`, "bad");
    showMessage(data.error, "error");
    return null;
  }
  showWarnings(data.warnings);
  then(data, ms);
  return data;
}

function factList(items, cls) {
  return items.map((f) => `<span class="fact ${cls || ""}">${escapeHtml(f)}</span>`).join(" ");
}

// ------------------------------------------------------------------ buttons
$("check").onclick = () => run("Check", "/api/check", false, (d, ms) => {
  setStatus(d.summary + (d.unsolvable ? " — " + d.unsolvable : ""), d.unsolvable ? "bad" : "good");
});

$("ground").onclick = () => run("Ground", "/api/ground", false, (d) => {
  const g = d.ground;
  setStatus(`Grounded: ${g.objects} objects, ${g.facts} facts, ${g.fluents} fluents, ` +
            `${g.actions} actions`, "good");
  const rows = Object.entries(g.per_schema)
    .map(([s, n]) => `<tr><td>${escapeHtml(s)}</td><td>${n}</td></tr>`).join("");
  $("result").innerHTML =
    `<table id="ground-table"><tr><th>objects</th><td>${g.objects}</td></tr>` +
    `<tr><th>facts</th><td>${g.facts}</td></tr><tr><th>fluents</th><td>${g.fluents}</td></tr>` +
    `<tr><th>actions</th><td>${g.actions}</td></tr></table>` +
    `<table><tr><th>schema</th><th>grounded actions</th></tr>${rows}</table>` +
    `<details><summary>objects</summary><div class="list">${escapeHtml(g.object_names.join(" "))}</div></details>` +
    `<details><summary>facts (${g.facts})</summary><div class="list">${escapeHtml(g.fact_names.join("\n")).replace(/\n/g, "<br>")}</div></details>` +
    `<details open><summary>grounded actions (${g.actions})</summary><div class="list" id="grounded">` +
    `${g.grounded_actions.map(escapeHtml).join("<br>")}</div></details>`;
});

function verdictText(v) {
  return v.valid ? `VALID: makespan ${v.makespan}${v.metric != null ? ", metric " + v.metric : ""}`
                 : `INVALID: ${v.message}`;
}

function markFailure(v) {
  if (!v.valid && v.line) editors.plan.mark(v.line, "error", v.message);
}

$("validate").onclick = () => run("Validate", "/api/explain", true, (d) => {
  setStatus(verdictText(d.verdict), d.verdict.valid ? "good" : "bad");
  markFailure(d.verdict);
});

let trace = null, current = 0;

$("explain").onclick = () => run("Explain", "/api/explain", true, (d) => {
  setStatus(verdictText(d.verdict), d.verdict.valid ? "good" : "bad");
  markFailure(d.verdict);
  trace = d;
  const failing = d.steps.findIndex((s) => !s.satisfied);
  current = failing >= 0 ? failing : 0;
  $("stepper").hidden = d.steps.length === 0;
  $("result").innerHTML = `<details><summary>the whole trace as 'planner explain' prints it</summary>` +
                          `<pre>${escapeHtml(d.text)}</pre></details>`;
  showStep();
});

function showStep() {
  if (!trace || !trace.steps.length) return;
  const s = trace.steps[current];
  const when = s.time != null ? `t=${s.time.toFixed(3)} ` : "";
  const part = { instant: "", start: " start", end: " end", overall: " (over all)", timed: " (timed literal)" }[s.part] || "";
  $("step-title").textContent =
    `${current + 1} / ${trace.steps.length}: ${when}${s.step != null ? "step " + s.step + ": " : ""}${s.label}${part}`;
  const needs = s.needs.map((n) => `<span class="fact ${n.holds ? "ok" : "missing"}">` +
                                   `${escapeHtml(n.fact)} ${n.holds ? "✓" : "✗ not holding"}</span>`).join(" ");
  let html = `<div class="step-row"><b>needs</b>${needs || "-"}</div>`;
  if (!s.satisfied) {
    html += `<div class="step-row failing"><b>fails</b>this step cannot be applied: ` +
            `${escapeHtml(trace.verdict.message)}</div>`;
  } else {
    html += `<div class="step-row"><b>adds</b>${factList(s.adds) || "-"}</div>` +
            `<div class="step-row"><b>deletes</b>${factList(s.deletes) || "-"}</div>`;
    if (s.sets.length) html += `<div class="step-row"><b>sets</b>${factList(s.sets)}</div>`;
  }
  if (s.state) {
    const changed = new Set(s.changed);
    html += `<div class="step-row state"><b>state after</b>` +
            s.state.map((f) => `<span class="fact ${changed.has(f) ? "changed" : ""}">${escapeHtml(f)}</span>`).join(" ") +
            " " + factList(s.removed || [], "removed") + `</div>`;
  }
  $("step-body").innerHTML = html;
  $("prev").disabled = current === 0;
  $("next").disabled = current === trace.steps.length - 1;
  editors.plan.clearMarks("current");
  if (s.line && !editors.plan.marks.has(s.line)) editors.plan.mark(s.line, "current", s.label);
}
$("prev").onclick = () => { if (current > 0) { current--; showStep(); } };
$("next").onclick = () => { if (trace && current < trace.steps.length - 1) { current++; showStep(); } };

// -------------------------------------------------------------------- solve
let solving = null;   // {id, source}

$("solve").onclick = async () => {
  clearOutput();
  $("chart-box").hidden = true;
  const limit = parseFloat($("time-limit").value) || 5;
  setStatus("Solve: sending…");
  const d = await api("/api/solve", { ...texts(false), time_limit: limit, seed: 0 });
  if (!d.ok) { setStatus("Solve: error", "bad"); showMessage(d.error, "error"); return; }
  $("solve").disabled = true;
  $("stop").disabled = false;
  const t0 = performance.now();
  const seconds = () => ((performance.now() - t0) / 1000).toFixed(1);
  let first = null;
  const source = new EventSource(`/api/solve/${d.id}/events`);
  solving = { id: d.id, source };
  const progress = document.createElement("div");
  progress.className = "progress";
  progress.id = "progress";
  $("result").append(progress);
  source.addEventListener("queued", (e) => {
    const m = JSON.parse(e.data);
    setStatus(`Solve: waiting, place ${m.position} in the queue`);
  });
  source.addEventListener("started", () => setStatus(`Solve: searching (limit ${d.time_limit} s)…`));
  source.addEventListener("progress", (e) => {
    const m = JSON.parse(e.data);
    progress.textContent = `generation ${m.generation}, best cost ${m.best.toFixed(2)} ` +
      `(${m.feasible ? "feasible" : "infeasible"}), ${m.seconds.toFixed(1)} s` +
      (first ? `; first plan after ${first} s` : "");
  });
  source.addEventListener("plan", (e) => {
    const m = JSON.parse(e.data);
    if (first === null) first = m.seconds.toFixed(2);
    editors.plan.set(m.plan);
    setStatus(`Solve: plan found (${m.steps} steps, makespan ${m.makespan}) after ${first} s; improving…`, "good");
  });
  const finish = () => {
    source.close();
    solving = null;
    $("solve").disabled = false;
    $("stop").disabled = true;
  };
  source.addEventListener("done", (e) => {
    finish();
    const r = JSON.parse(e.data).result;
    showWarnings(r.warnings);
    if (r.plan) editors.plan.set(r.plan);
    if (r.solved) {
      setStatus(`Solve: VALID plan, ${r.plan.trim().split("\n").length} steps, makespan ` +
                `${r.verdict.makespan}, ${r.generations} generations in ${r.seconds} s` +
                (r.first_plan_seconds != null ? `, first plan after ${r.first_plan_seconds.toFixed(2)} s` : ""), "good");
      if (r.temporal) drawChart();
    } else {
      setStatus("Solve: no valid plan. " + (r.message || ""), "bad");
    }
  });
  source.addEventListener("error", (e) => {
    if (!e.data) {   // the connection itself
      if (source.readyState === EventSource.CLOSED) { finish(); setStatus("Solve: connection lost", "bad"); }
      return;
    }
    finish();
    const m = JSON.parse(e.data);
    setStatus("Solve: error", "bad");
    showMessage(m.error, "error");
  });
};

$("stop").onclick = async () => {
  if (!solving) return;
  setStatus("Solve: stopping, keeping the best plan…");
  await api(`/api/solve/${solving.id}/stop`, {});
};

// ------------------------------------------------------------ chart, files
let chartSvg = null;

async function drawChart() {
  const resp = await fetch("/api/chart?format=svg", {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(texts(true)) });
  if (!resp.ok) {
    const d = await resp.json().catch(() => ({ error: { text: "chart failed" } }));
    showMessage(d.error, "error");
    return;
  }
  chartSvg = await resp.blob();
  const img = document.createElement("img");
  img.id = "gantt";
  img.alt = "Gantt chart of the plan";
  img.src = URL.createObjectURL(chartSvg);
  $("chart-img").replaceChildren(img);
  $("chart-box").hidden = false;
}
$("chart").onclick = () => { $("messages").innerHTML = ""; drawChart(); };

function download(blob, name) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
}
$("download-plan").onclick = () => download(new Blob([editors.plan.value], { type: "text/plain" }), "plan.txt");
$("download-svg").onclick = () => { if (chartSvg) download(chartSvg, "gantt.svg"); };
$("download-png").onclick = async () => {
  const resp = await fetch("/api/chart?format=png", {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(texts(true)) });
  if (resp.ok) download(await resp.blob(), "gantt.png");
};

// Files opened: each goes to the editor its text says (a domain, a problem, else a plan).
$("files").onchange = async (e) => {
  for (const file of e.target.files) {
    const text = await readFile(file);
    const kind = /\(\s*define\s*\(\s*domain/i.test(text) ? "domain"
      : /\(\s*define\s*\(\s*problem/i.test(text) ? "problem" : "plan";
    editors[kind].set(text);
  }
  e.target.value = "";
  setStatus("Files opened.");
};

async function loadExample(key) {
  const resp = await fetch(`/api/examples/${key}`);
  const d = await resp.json();
  editors.domain.set(d.domain);
  editors.problem.set(d.problem);
  editors.plan.set(d.plan || "");
  clearOutput();
  $("chart-box").hidden = true;
  setStatus(`Example ${key} loaded.`);
}

(async function init() {
  const list = await (await fetch("/api/examples")).json();
  const sel = $("examples");
  for (const e of list) {
    const o = document.createElement("option");
    o.value = e.key;
    o.textContent = e.title.length > 90 ? e.title.slice(0, 88) + "…" : e.title;
    sel.append(o);
  }
  sel.onchange = () => loadExample(sel.value);
  fetch("/api/status").then((r) => r.json()).then((s) => {
    $("time-limit").max = s.max_time;
    $("time-limit").title = `at most ${s.max_time} s on this server`;
  });
  if (list.length) await loadExample(list[0].key);
  document.body.dataset.ready = "1";
})();
