"""The service's page at ``/``: the queue with each task's state and steps, the robots, a box to
type an instruction, cancel buttons, and a task's replay page (its robots on the plan and its
timeline; reloaded every 2 s while it runs). It keeps the token from the address's fragment
(``/#token=...``, never sent to the server) in the tab's session storage and follows the
service by asking the API twice a second; everything from outside is set as text, never HTML."""

PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>onsite service</title><link rel="icon" href="data:,">
<style>
body { font: 14px system-ui, sans-serif; margin: 1.5em; color: #222; }
h1 { font-size: 1.3em; } h2 { font-size: 1.1em; margin-top: 1.5em; }
table { border-collapse: collapse; width: 100%; } td, th { border-bottom: 1px solid #ddd;
  padding: 4px 6px; text-align: left; vertical-align: top; }
.state { font-weight: bold; } .succeeded { color: #1a7f37; } .failed, .refused { color: #cf222e; }
.partly { color: #9a6700; } .cancelled { color: #666; } .running, .planning { color: #0969da; }
#instruction { width: 60%; } #replay { width: 100%; height: 900px; border: 1px solid #ddd; }
.steps { font-size: 12px; color: #444; } #error { color: #cf222e; }
</style></head>
<body>
<h1>onsite service <span id="fleet"></span></h1>
<form id="submit"><input id="instruction" maxlength="2000" placeholder="What should the robots do?"
 aria-label="instruction"> <button type="submit" id="send">Submit</button>
 <span id="error" role="alert"></span></form>
<p id="login" hidden>Open this page from the address <code>onsite serve</code> printed
(<code>/#token=...</code>), or paste the token: <input id="token" aria-label="token"></p>
<h2>Robots</h2>
<table><thead><tr><th>robot</th><th></th><th>room</th><th>holding</th><th>call</th><th>task</th></tr>
</thead>
<tbody id="robots"></tbody></table>
<h2>Tasks</h2>
<table><thead><tr><th>id</th><th>instruction</th><th>state</th><th>robots</th><th>reason</th>
<th>steps</th><th></th></tr></thead><tbody id="tasks"></tbody></table>
<h2>Replay <span id="replay-of"></span></h2>
<iframe id="replay" name="replay" title="the task's plan and timeline" hidden></iframe>
<script>
"use strict";
const hash = new URLSearchParams(location.hash.slice(1));
if (hash.get("token")) { sessionStorage.setItem("onsite-token", hash.get("token"));
  history.replaceState(null, "", location.pathname); }
const token = () => sessionStorage.getItem("onsite-token") || "";
document.getElementById("token").addEventListener("change", e => {
  sessionStorage.setItem("onsite-token", e.target.value.trim()); refresh(); });
const steps = {};
let shown = null, ticks = 0;
async function loadReplay() {
  const r = await fetch("/v1/tasks/" + shown + "/replay", {headers: {"Authorization": "Bearer " + token()}});
  if (!r.ok) { document.getElementById("error").textContent = (await r.json()).error; return; }
  const frame = document.getElementById("replay");
  frame.srcdoc = await r.text(); frame.hidden = false;
  document.getElementById("replay-of").textContent = "(task " + shown + ")";
}
function button(td, text, cls, act) { const b = document.createElement("button"); b.textContent = text;
  b.className = cls; b.onclick = act; td.appendChild(b); }
async function api(path, options) {
  const r = await fetch(path, {...options, headers: {"Authorization": "Bearer " + token(),
    "Content-Type": "application/json"}});
  const body = await r.json();
  if (!r.ok) throw new Error(body.error || r.statusText);
  return body;
}
function cell(row, text, cls) { const td = row.insertCell(); td.textContent = text;
  if (cls) td.className = cls; return td; }
async function stepsOf(task) {
  if (steps[task.id] && steps[task.id].final) return steps[task.id].text;
  const full = await api("/v1/tasks/" + task.id);
  const text = full.steps.map(s => s.robot + " " + s.step.skill + " " + s.step.argument + ": " +
    s.step.outcome).join("; ");
  steps[task.id] = {text, final: !["queued", "planning", "running"].includes(task.state)};
  return text;
}
async function refresh() {
  let tasks, robots;
  try { [tasks, robots] = await Promise.all([api("/v1/tasks"), api("/v1/robots")]); }
  catch (e) { document.getElementById("login").hidden = !!token() && e.message.indexOf("token") < 0;
    document.getElementById("error").textContent = e.message; return; }
  document.getElementById("login").hidden = true;
  const rb = document.getElementById("robots"); rb.replaceChildren();
  for (const r of robots) { const row = rb.insertRow(); row.id = "robot-" + r.robot;
    for (const v of [r.robot, r.live ? "live" : "not live", r.room, r.holding, r.call,
                     r.task === null ? "-" : r.task]) {
      cell(row, String(v)); } }
  const tb = document.getElementById("tasks"); const rows = [];
  for (const t of tasks.slice().reverse()) {
    const row = document.createElement("tr"); row.id = "task-" + t.id; row.dataset.state = t.state;
    cell(row, String(t.id)); cell(row, t.instruction); cell(row, t.state, "state " + t.state);
    cell(row, t.robots.join(", ")); cell(row, t.reason);
    cell(row, await stepsOf(t), "steps");
    const td = row.insertCell();
    if (["queued", "planning", "running"].includes(t.state)) {
      button(td, "Cancel", "cancel", () => api("/v1/tasks/" + t.id + "/cancel", {method: "POST"})
        .then(refresh).catch(e => { document.getElementById("error").textContent = e.message; })); }
    if (t.robots.length && t.state !== "queued") {
      button(td, "Replay", "replay", () => { shown = t.id; loadReplay(); }); }
    rows.push(row);
    if (t.id === shown && t.state === "running" && ++ticks % 4 === 0) loadReplay();
  }
  tb.replaceChildren(...rows);
}
document.getElementById("submit").addEventListener("submit", async e => {
  e.preventDefault(); const box = document.getElementById("instruction");
  try { await api("/v1/tasks", {method: "POST", body: JSON.stringify({instruction: box.value})});
    box.value = ""; document.getElementById("error").textContent = ""; }
  catch (err) { document.getElementById("error").textContent = err.message; }
  refresh();
});
fetch("/v1/health").then(r => r.json()).then(h => {
  document.getElementById("fleet").textContent = "(fleet " + h.fleet + ")"; });
refresh(); setInterval(refresh, 500);
</script></body></html>
"""
