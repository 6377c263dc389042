// The replay page's script (microrts_env/trace/page.py embeds it with the data). Plain JS, no library.
(function () {
  "use strict";
  const D = JSON.parse(document.getElementById("replay-data").textContent);
  const TB = D.tables;
  const $ = (id) => document.getElementById(id);
  const esc = (v) => String(v).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]);
  const LETTER = { Resource: "$", Base: "B", Barracks: "K", Worker: "W", Light: "L", Heavy: "H", Ranged: "R" };
  const COLOUR = { "-1": "#c8a428", 0: "#2f66d8", 1: "#d8412c" };
  const TERM_COLOURS = ["#1f77b4", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#ff7f0e", "#7f7f7f"];
  const SPEEDS = [1, 2, 5, 10, 20, 50, 100, 200, 500];
  // unit state columns (page.py _unit_state)
  const X = 0, Y = 1, HP = 2, ACT = 3, A = 4, B = 5, START = 6, END = 7, AA = 8, TGT = 9, REP = 10;

  const UNIT = new Map();
  for (const [id, player, type, maxhp] of D.units) UNIT.set(id, { id, player, type: TB.types[type], maxhp });

  // frames[t]: [[id, state], ...] of the units alive at t, in trace order (unchanged states are shared)
  const frames = [];
  {
    let cur = new Map();
    for (const f of D.frames) {
      if (f.length > 1) for (const id of f[1]) cur.delete(id);
      if (f.length > 0) for (const c of f[0]) cur.set(c[0], c.slice(1));
      frames.push(Array.from(cur));
    }
  }
  const events = new Map(D.events);
  const N = D.cycles;

  // decisions: by cycle, and each unit's tick cycles (sorted) for "last tick at or before t"
  // the gate's kind: what q_sel is (a Q-table entry, a Q-network output, the policy's probability of the key)
  const GATE_KIND = D.bt ? (D.bt.kind || "tabular") : null;
  const VALUE_LABEL = { tabular: "q_sel", dqn: "Q", actor_critic: "pi" }[GATE_KIND] || "q_sel";
  const decisions = new Map();
  const tickCycles = new Map();
  if (D.bt) {
    const bt = D.bt.tables;
    for (const [t, uid, flat, gate] of D.bt.ticks) {
      const nodes = [], status = [];
      for (let i = 0; i < flat.length; i += 2) { nodes.push(flat[i]); status.push(bt.statuses[flat[i + 1]]); }
      const g = gate.map(([node, key, outcome, q_sel, theta, st]) => (
        { node, key: bt.keys[key], outcome: bt.outcomes[outcome], q_sel, theta, status: bt.statuses[st], kind: GATE_KIND }));
      if (!decisions.has(t)) decisions.set(t, []);
      decisions.get(t).push({ unit_id: uid, nodes, status, gate: g });
      if (!tickCycles.has(uid)) tickCycles.set(uid, []);
      tickCycles.get(uid).push(t);
    }
  }

  // reward terms: per unit, per term, the value received at each cycle and its running sum
  const rewards = new Map();
  const totalReward = new Float64Array(N + 1);
  if (D.rewards) {
    for (const [uid, agent, terms] of D.rewards.units) {
      const value = [], cum = [];
      for (const cp of terms) {
        const v = new Float64Array(N + 1), c = new Float64Array(N + 1);
        for (let k = 0; k < cp.length; k += 2) v.fill(cp[k + 1], cp[k], N + 1);
        let s = 0;
        for (let t = 0; t <= N; t++) { s += v[t]; c[t] = s; totalReward[t] += v[t]; }
        value.push(v); cum.push(c);
      }
      rewards.set(uid, { agent, value, cum });
    }
    for (let t = 1; t <= N; t++) totalReward[t] += totalReward[t - 1];
  }

  // ---- state -------------------------------------------------------------------------------------------------------
  let t = 0, playing = false, speed = 20, acc = 0, lastTs = null;
  const firstBlue = frames[0].find(([id]) => UNIT.get(id).player === 0);
  let selected = firstBlue ? firstBlue[0] : (frames[0].length ? frames[0][0][0] : -1);

  // ---- board -------------------------------------------------------------------------------------------------------
  const canvas = $("board");
  const cell = Math.max(12, Math.min(40, Math.floor(560 / Math.max(D.w, D.h))));
  const dpr = window.devicePixelRatio || 1;
  canvas.style.width = D.w * cell + "px";
  canvas.style.height = D.h * cell + "px";
  canvas.width = D.w * cell * dpr;
  canvas.height = D.h * cell * dpr;
  const ctx = canvas.getContext("2d");
  ctx.scale(dpr, dpr);
  const centre = (v) => v * cell + cell / 2;
  const DIR = { up: [0, -1], right: [1, 0], down: [0, 1], left: [-1, 0] };

  function drawGrid() {
    ctx.fillStyle = "#ebebe1";
    ctx.fillRect(0, 0, D.w * cell, D.h * cell);
    ctx.strokeStyle = "#d2d2c6";
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let x = 0; x <= D.w; x++) { ctx.moveTo(x * cell + 0.5, 0); ctx.lineTo(x * cell + 0.5, D.h * cell); }
    for (let y = 0; y <= D.h; y++) { ctx.moveTo(0, y * cell + 0.5); ctx.lineTo(D.w * cell, y * cell + 0.5); }
    ctx.stroke();
    ctx.fillStyle = "#55575c";
    for (const [x, y] of D.walls) ctx.fillRect(x * cell, y * cell, cell, cell);
  }

  function arrow(x0, y0, x1, y1, colour, width) {
    const a = Math.atan2(y1 - y0, x1 - x0), h = Math.max(4, cell * 0.22);
    ctx.strokeStyle = ctx.fillStyle = colour;
    ctx.lineWidth = width;
    ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(x1, y1);
    ctx.lineTo(x1 - h * Math.cos(a - 0.5), y1 - h * Math.sin(a - 0.5));
    ctx.lineTo(x1 - h * Math.cos(a + 0.5), y1 - h * Math.sin(a + 0.5));
    ctx.fill();
  }

  function drawUnit(id, s) {
    const u = UNIT.get(id), cx = centre(s[X]), cy = centre(s[Y]), col = COLOUR[u.player] || "#888";
    const act = TB.acts[s[ACT]];
    if (act === "move") {
      const d = DIR[TB.dirs[s[A]]] || [0, 0];
      arrow(cx, cy, cx + d[0] * cell * 0.9, cy + d[1] * cell * 0.9, col, 2);
    } else if (act === "attack_location") {
      ctx.setLineDash([4, 3]);
      arrow(cx, cy, centre(s[A]), centre(s[B]), col, 1.5);
      ctx.setLineDash([]);
      ctx.strokeStyle = col;
      ctx.strokeRect(s[A] * cell + 3, s[B] * cell + 3, cell - 6, cell - 6);
    }
    const building = u.type === "Base" || u.type === "Barracks";
    const r = cell * ({ Heavy: 0.42, Ranged: 0.36, Light: 0.32, Worker: 0.28 }[u.type] || 0.4);
    ctx.fillStyle = col;
    ctx.beginPath();
    if (building || u.type === "Resource") ctx.rect(cx - r, cy - r, 2 * r, 2 * r);
    else if (u.type === "Ranged") { ctx.moveTo(cx, cy - r - 2); ctx.lineTo(cx + r + 2, cy); ctx.lineTo(cx, cy + r + 2); ctx.lineTo(cx - r - 2, cy); ctx.closePath(); }
    else ctx.arc(cx, cy, r, 0, 2 * Math.PI);
    ctx.fill();
    if (id === selected) { ctx.strokeStyle = "#ffb000"; ctx.lineWidth = 3; ctx.stroke(); }
    ctx.fillStyle = "#fff";
    ctx.font = `bold ${Math.round(cell * 0.42)}px system-ui, sans-serif`;
    ctx.textAlign = "center"; ctx.textBaseline = "middle";
    ctx.fillText(LETTER[u.type] || "?", cx, cy + 1);
    if (act === "wait") { ctx.fillStyle = "#333"; ctx.font = `${Math.round(cell * 0.3)}px sans-serif`; ctx.fillText("z", cx + r, cy - r); }
    // hit points bar along the top of the cell
    const w = cell - 4, frac = Math.max(0, s[HP]) / Math.max(1, u.maxhp);
    ctx.fillStyle = "#444"; ctx.fillRect(s[X] * cell + 2, s[Y] * cell + 1, w, 3);
    ctx.fillStyle = frac > 0.5 ? "#2bb64a" : (frac > 0.25 ? "#e0a800" : "#e03a2a");
    ctx.fillRect(s[X] * cell + 2, s[Y] * cell + 1, w * frac, 3);
    // progress of a durative action
    if (s[END] > s[START] && act !== null && act !== undefined) {
      const p = Math.min(1, Math.max(0, (t - s[START]) / (s[END] - s[START])));
      ctx.strokeStyle = "rgba(0,0,0,0.45)"; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.arc(cx, cy, r + 3, -Math.PI / 2, -Math.PI / 2 + 2 * Math.PI * p); ctx.stroke();
    }
  }

  function drawBoard() {
    drawGrid();
    const pos = new Map(frames[t].map(([id, s]) => [id, s]));
    for (const [id, s] of frames[t]) drawUnit(id, s);
    // attacks that landed on reaching this cycle: a flash from the attacker to the cell, the damage beside it
    const prev = t > 0 ? new Map(frames[t - 1]) : pos;
    for (const [by, ax, ay, victim, dmg] of events.get(t) || []) {
      const s = pos.get(by) || prev.get(by);
      if (!s) continue;
      ctx.strokeStyle = victim >= 0 ? "rgba(255,170,0,0.95)" : "rgba(120,120,120,0.8)";
      ctx.lineWidth = 3;
      ctx.beginPath(); ctx.moveTo(centre(s[X]), centre(s[Y])); ctx.lineTo(centre(ax), centre(ay)); ctx.stroke();
      const label = victim >= 0 ? "-" + dmg : "miss";
      ctx.font = `bold ${Math.round(cell * 0.38)}px sans-serif`;
      ctx.strokeStyle = "#fff"; ctx.lineWidth = 3; ctx.strokeText(label, centre(ax), ay * cell + cell * 0.85);
      ctx.fillStyle = "#000"; ctx.fillText(label, centre(ax), ay * cell + cell * 0.85);
    }
  }

  function unitAt(px, py) {
    const x = Math.floor(px / cell), y = Math.floor(py / cell);
    const hit = frames[t].find(([, s]) => s[X] === x && s[Y] === y);
    return hit ? hit[0] : null;
  }

  // ---- side panels -------------------------------------------------------------------------------------------------
  function describe(s) {
    const act = TB.acts[s[ACT]];
    let text = act === undefined ? "idle" : act;
    if (act === "wait") text += " " + s[A];
    else if (act === "move") text += " " + TB.dirs[s[A]];
    else if (act === "attack_location") text = `attack (${s[A]},${s[B]})`;
    if (s[START] >= 0) text += ` ${s[START]}\u2192${s[END]}`;
    if (s[REP] >= 0) text += ` [${TB.reasons[s[REP]]}]`;
    return text;
  }

  const unitRows = $("units").tBodies[0];
  function drawUnits() {
    const rows = frames[t].map(([id, s]) => {
      const u = UNIT.get(id), aa = TB.aas[s[AA]];
      const abs = aa === undefined ? "" : aa + (s[TGT] >= 0 ? " #" + s[TGT] : "");
      return `<tr data-id="${id}" class="${id === selected ? "sel" : ""}"><td>${id}</td>` +
        `<td class="p${u.player < 0 ? "n" : u.player}">${esc(u.type)} p${u.player}</td><td>${s[X]},${s[Y]}</td>` +
        `<td>${s[HP]}/${u.maxhp}</td><td>${esc(describe(s))}</td><td>${esc(abs)}</td></tr>`;
    });
    unitRows.innerHTML = rows.join("");
  }

  function lastTick(uid) {
    const list = tickCycles.get(uid);
    if (!list) return null;
    let lo = 0, hi = list.length - 1, best = null;
    while (lo <= hi) { const mid = (lo + hi) >> 1; if (list[mid] <= t) { best = list[mid]; lo = mid + 1; } else hi = mid - 1; }
    return best;
  }

  const treeEl = $("bt-tree");
  const nodeEls = [];
  if (D.bt) {
    $("bt-panel").hidden = false;
    D.bt.nodes.forEach(([depth, label, kind], i) => {
      const el = document.createElement("div");
      el.className = "node " + kind;
      el.dataset.node = i;
      el.innerHTML = `<span class="ix">${i}</span><span class="indent" style="width:${depth * 18}px"></span><span class="label"></span><span class="ord"></span><span class="gates"></span>`;
      el.querySelector(".label").textContent = label;
      treeEl.appendChild(el);
      nodeEls.push(el);
    });
  }
  let treeKey = null;
  function drawTree() {
    if (!D.bt) return;
    const tt = lastTick(selected);
    const key = selected + ":" + tt + ":" + (tt === t);
    if (key === treeKey) return;
    treeKey = key;
    const who = UNIT.get(selected);
    const d = tt === null ? null : decisions.get(tt).find((x) => x.unit_id === selected);
    $("bt-who").textContent = who ? `\u2014 unit ${selected} (${who.type})` +
      (d ? (tt === t ? `, ticked at cycle ${t}` : `, last ticked at cycle ${tt}`) : ", not ticked yet") : "";
    for (const el of nodeEls) {
      el.className = el.className.replace(/ (ticked|stale|st-\w+)/g, "");
      el.querySelector(".ord").textContent = "";
      el.querySelector(".gates").innerHTML = "";
    }
    if (!d) return;
    d.nodes.forEach((n, k) => {
      const el = nodeEls[n];
      el.className += ` ticked st-${d.status[k]}` + (tt === t ? "" : " stale");
      el.querySelector(".ord").textContent = "#" + (k + 1) + " " + d.status[k];
    });
    for (const g of d.gate) {
      const chip = document.createElement("span");
      chip.className = "gate " + g.outcome;
      chip.textContent = (g.outcome === "fallback" ? `fallback ${g.key} \u2192 ${g.status}` : `${g.outcome} ${g.key}`) +
        ` ${VALUE_LABEL} ${g.q_sel.toFixed(3)} theta ${g.theta.toFixed(3)}`;
      nodeEls[g.node].querySelector(".gates").appendChild(chip);
    }
  }

  const chart = $("chart");
  const chartCtx = chart.getContext("2d");
  const chartCache = new Map();
  function chartImage(uid) {
    if (chartCache.has(uid)) return chartCache.get(uid);
    const r = rewards.get(uid);
    const img = document.createElement("canvas");
    img.width = chart.width; img.height = chart.height;
    const c = img.getContext("2d");
    let lo = 0, hi = 0;
    for (const s of r.cum) for (let k = 0; k <= N; k++) { lo = Math.min(lo, s[k]); hi = Math.max(hi, s[k]); }
    if (hi - lo < 1e-9) hi = lo + 1;
    const px = (k) => 30 + (img.width - 36) * k / Math.max(1, N);
    const py = (v) => 6 + (img.height - 20) * (hi - v) / (hi - lo);
    c.strokeStyle = "#bbb"; c.beginPath(); c.moveTo(30, py(0)); c.lineTo(img.width - 6, py(0)); c.stroke();
    c.fillStyle = "#666"; c.font = "10px sans-serif";
    c.fillText(hi.toFixed(2), 0, 12); c.fillText(lo.toFixed(2), 0, img.height - 14); c.fillText("0", 0, py(0) + 3);
    c.fillText("cycle " + N, img.width - 60, img.height - 3);
    const step = Math.max(1, Math.floor(N / (img.width * 2)));
    r.cum.forEach((s, j) => {
      c.strokeStyle = TERM_COLOURS[j % TERM_COLOURS.length]; c.lineWidth = 1.5; c.beginPath();
      for (let k = 0; k <= N; k += step) (k ? c.lineTo : c.moveTo).call(c, px(k), py(s[k]));
      c.lineTo(px(N), py(s[N])); c.stroke();
    });
    const out = { img, px };
    chartCache.set(uid, out);
    return out;
  }
  const rwBody = $("rw-table").tBodies[0];
  function drawRewards() {
    if (!D.rewards) return;
    $("reward-panel").hidden = false;
    const r = rewards.get(selected);
    chartCtx.clearRect(0, 0, chart.width, chart.height);
    if (!r) { $("rw-who").textContent = `\u2014 unit ${selected} earns none`; rwBody.innerHTML = ""; return; }
    $("rw-who").textContent = `\u2014 ${r.agent} (unit ${selected}), cumulative`;
    const { img, px } = chartImage(selected);
    chartCtx.drawImage(img, 0, 0);
    chartCtx.strokeStyle = "#000"; chartCtx.beginPath(); chartCtx.moveTo(px(t), 0); chartCtx.lineTo(px(t), chart.height); chartCtx.stroke();
    let sum = 0, sumNow = 0;
    const rows = D.rewards.names.map((name, j) => {
      sum += r.cum[j][t]; sumNow += r.value[j][t];
      return `<tr><td><span class="sw" style="background:${TERM_COLOURS[j % TERM_COLOURS.length]}"></span>${esc(name)}</td>` +
        `<td>${r.value[j][t].toFixed(4)}</td><td>${r.cum[j][t].toFixed(3)}</td></tr>`;
    });
    rows.push(`<tr><td><b>reward</b></td><td>${sumNow.toFixed(4)}</td><td><b>${sum.toFixed(3)}</b></td></tr>`);
    rwBody.innerHTML = rows.join("");
  }

  // timeline under the controls: a tick per cycle where an attack landed (orange) or a unit was lost (red)
  const timeline = $("timeline");
  timeline.width = D.w * cell;
  const tlCtx = timeline.getContext("2d");
  const tlX = (c) => 1 + (timeline.width - 3) * c / Math.max(1, N);
  const tlImage = document.createElement("canvas");
  tlImage.width = timeline.width; tlImage.height = timeline.height;
  {
    const c = tlImage.getContext("2d");
    c.fillStyle = "#f0a020";
    for (const [cy] of D.events) c.fillRect(Math.floor(tlX(cy)), 3, 1, 10);
    c.fillStyle = "#d02020";
    D.frames.forEach((f, cy) => { if (f.length > 1 && f[1].length) c.fillRect(Math.floor(tlX(cy)) - 1, 0, 3, 16); });
  }
  function drawTimeline() {
    tlCtx.clearRect(0, 0, timeline.width, timeline.height);
    tlCtx.drawImage(tlImage, 0, 0);
    tlCtx.fillStyle = "#000";
    tlCtx.fillRect(Math.round(tlX(t)) - 1, 0, 2, timeline.height);
  }
  function seekFromTimeline(e) {
    const r = timeline.getBoundingClientRect();
    pause();
    seek((e.clientX - r.left - 1) / Math.max(1, r.width - 3) * N);
  }
  timeline.addEventListener("mousedown", (e) => { seekFromTimeline(e); });
  timeline.addEventListener("mousemove", (e) => { if (e.buttons & 1) seekFromTimeline(e); });

  function outcome() {
    const s = D.summary;
    if (!s) return "";
    const w = s.winner === 0 ? "Blue wins" : (s.winner === 1 ? "Red wins" : "draw / time-out");
    return t >= N ? `<b>${w}</b>` : `in play (ends at ${s.cycles}: ${w})`;
  }

  function drawScores() {
    const parts = [`cycle <b>${t}</b> / ${N}`, `F_base <b>${D.fbase[t]}</b>`];
    if (D.rewards) parts.push(`totalReward <b>${totalReward[t].toFixed(3)}</b>`);
    parts.push(outcome());
    $("scores").innerHTML = parts.join(" &nbsp;\u00b7&nbsp; ");
  }

  function render() {
    drawBoard(); drawTimeline(); drawUnits(); drawTree(); drawRewards(); drawScores();
    $("scrub").value = t;
    $("b-play").textContent = playing ? "||" : "\u25B6";
  }

  // ---- playback ----------------------------------------------------------------------------------------------------
  function seek(c) {
    const n = Math.round(Number(c));
    t = Number.isFinite(n) ? Math.min(N, Math.max(0, n)) : 0;
    render();
    return t;
  }
  function frame(ts) {
    if (!playing) { lastTs = null; return; }
    if (lastTs !== null) {
      acc += (ts - lastTs) * speed / 1000;
      const n = Math.floor(acc);
      if (n > 0) { acc -= n; seek(t + n); }
    }
    lastTs = ts;
    if (t >= N) { pause(); return; }
    requestAnimationFrame(frame);
  }
  function play() {
    if (playing) return;
    if (t >= N) t = 0;
    playing = true; acc = 0; lastTs = null;
    render();
    requestAnimationFrame(frame);
  }
  function pause() { playing = false; render(); }
  function select(id) { if (UNIT.has(id)) { selected = id; treeKey = null; render(); } }
  function cycleUnit(delta) {
    const ids = frames[t].map(([id]) => id);
    if (!ids.length) return;
    const k = ids.indexOf(selected);
    select(ids[(k + delta + ids.length) % ids.length]);
  }
  function setSpeed(k) {
    const i = Math.min(SPEEDS.length - 1, Math.max(0, k));
    speed = SPEEDS[i]; $("speed").value = String(speed);
  }

  function current() {
    return {
      cycle: t,
      units: frames[t].map(([id, s]) => {
        const u = UNIT.get(id);
        return { id, player: u.player, type: u.type, x: s[X], y: s[Y], hp: s[HP] };
      }),
      decisions: (decisions.get(t) || []).map((d) => ({ unit_id: d.unit_id, nodes: d.nodes.slice(), status: d.status.slice(),
        gate: d.gate.map((g) => Object.assign({}, g)) })),
    };
  }

  // ---- wiring ------------------------------------------------------------------------------------------------------
  $("title").textContent = D.title;
  const GATE_NAME = { tabular: "Q-learning gate", dqn: "DQN gate", actor_critic: "actor-critic gate" };
  if (D.bt) $("bt-string").textContent = D.bt.tree + (D.bt.gate ? `  (${GATE_NAME[GATE_KIND] || GATE_KIND} on)` : "  (gate off)");
  const scrub = $("scrub");
  scrub.max = N;
  scrub.addEventListener("input", () => { seek(scrub.value); });
  for (const v of SPEEDS) { const o = document.createElement("option"); o.value = o.textContent = String(v); $("speed").appendChild(o); }
  $("speed").value = String(speed);
  $("speed").addEventListener("change", (e) => { speed = Number(e.target.value); });
  $("b-play").addEventListener("click", () => (playing ? pause() : play()));
  $("b-back").addEventListener("click", () => { pause(); seek(t - 1); });
  $("b-fwd").addEventListener("click", () => { pause(); seek(t + 1); });
  $("b-start").addEventListener("click", () => { pause(); seek(0); });
  $("b-end").addEventListener("click", () => { pause(); seek(N); });
  canvas.addEventListener("click", (e) => {
    const r = canvas.getBoundingClientRect(), id = unitAt(e.clientX - r.left, e.clientY - r.top);
    if (id !== null) select(id);
  });
  unitRows.addEventListener("click", (e) => { const tr = e.target.closest("tr"); if (tr) select(Number(tr.dataset.id)); });
  for (const b of document.querySelectorAll("#controls button")) b.addEventListener("mousedown", (e) => e.preventDefault());
  document.addEventListener("keydown", (e) => {
    if (e.target.tagName === "SELECT" || (e.target.tagName === "BUTTON" && (e.key === " " || e.key === "Enter"))) return;
    const big = e.shiftKey ? 10 : 1;
    const keys = {
      " ": () => (playing ? pause() : play()),
      ArrowRight: () => { pause(); seek(t + big); }, ArrowLeft: () => { pause(); seek(t - big); },
      Home: () => { pause(); seek(0); }, End: () => { pause(); seek(N); },
      ArrowUp: () => setSpeed(SPEEDS.indexOf(speed) + 1), ArrowDown: () => setSpeed(SPEEDS.indexOf(speed) - 1),
      n: () => cycleUnit(1), p: () => cycleUnit(-1),
    };
    const f = keys[e.key];
    if (f) { e.preventDefault(); f(); }
  });
  if (!D.bt && !D.rewards) $("no-panels").hidden = false;

  window.replay = {
    cycles: N, seek, play, pause, current, select,
    step: (n) => { pause(); return seek(t + (n === undefined ? 1 : n)); },
    get playing() { return playing; },
    get selected() { return selected; },
    get speed() { return speed; },
    set speed(v) { speed = Number(v); },
  };
  seek(0);
})();
