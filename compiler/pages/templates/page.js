/* pnl animate: plays a run over the net's SVG.  The data (pnl-data) are precomputed by
 * pnl.compiler.animate: per event the marking changes and the enabling flips, and a full
 * snapshot every D.every steps.  Contract (docs/animate.md): data-place/data-tokens,
 * data-transition/data-enabled, window.pnl.{step, steps, goto}, #step=K. */
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("pnl-data").textContent);
  var KINDS = ["fire", "start", "end", "inject", "take", "stop"];
  var N = D.n, P = D.places.length, T = D.transitions.length, EVERY = D.every;
  var SVGNS = "http://www.w3.org/2000/svg";

  // absolute times of the events
  var time = new Float64Array(N);
  (function () { var t = 0; for (var i = 0; i < N; i++) { t += D.dt[i]; time[i] = t; } })();

  // ------------------------------------------------------------ the SVG elements
  var svg = document.querySelector("#net svg");
  var graph = svg.querySelector("g.graph");
  var placeEl = new Array(P), transEl = new Array(T), byTitle = {};
  var i, el;
  var nodes = svg.querySelectorAll("g.node");
  for (i = 0; i < nodes.length; i++) {
    el = nodes[i];
    var title = el.querySelector("title").textContent;
    byTitle[title] = el;
    if (el.hasAttribute("data-place")) placeEl[+title.slice(1)] = el;
    else if (el.hasAttribute("data-transition")) transEl[+title.slice(1)] = el;
  }
  var placeGeo = placeEl.map(function (g) {
    var e = g.querySelector("ellipse");
    var tg = document.createElementNS(SVGNS, "g");
    tg.setAttribute("class", "tok");
    g.appendChild(tg);
    return { cx: +e.getAttribute("cx"), cy: +e.getAttribute("cy"), r: +e.getAttribute("rx"), g: tg };
  });
  var leftEl = new Array(T);
  var transBox = transEl.map(function (g) { return g.getBBox(); });  // one layout, at load

  // ------------------------------------------------------------ the state
  var m = new Int32Array(P), en = new Uint8Array(T), flight = new Map(); // seq -> [t, finish]
  var cur = -1;                                   // the step m/en/flight hold
  var shownM = new Int32Array(P).fill(-1), shownE = new Int8Array(T).fill(-1);
  var shownRun = new Map(), shownFiring = -1, shownChanged = [];

  function loadSnapshot(s) {
    var snap = D.snaps[s], j;
    m.set(snap.m);
    en.fill(0);
    for (j = 0; j < snap.e.length; j++) en[snap.e[j]] = 1;
    flight.clear();
    for (j = 0; j < snap.f.length; j += 3) flight.set(snap.f[j], [snap.f[j + 1], snap.f[j + 2]]);
    cur = s * EVERY;
  }

  function apply(e) {             // event e (0-based) turns step e into step e + 1
    var j, k = D.k[e];
    for (j = D.dmo[e]; j < D.dmo[e + 1]; j += 2) m[D.dm[j]] += D.dm[j + 1];
    for (j = D.deo[e]; j < D.deo[e + 1]; j++) en[D.de[j]] ^= 1;
    if (k === 1) flight.set(D.q[e], [D.s[e], D.a[e]]);
    else if (k === 2) flight.delete(D.q[e]);
  }

  function seek(k) {
    if (k < cur || k - cur >= EVERY || cur < 0) loadSnapshot(Math.floor(k / EVERY));
    while (cur < k) { apply(cur); cur++; }
  }

  // ------------------------------------------------------------ drawing
  var DOTS = [[], [[0, 0]], [[-5, 0], [5, 0]], [[-5, 3.5], [5, 3.5], [0, -5]],
              [[-5, -5], [5, -5], [-5, 5], [5, 5]]];

  function drawTokens(p, n) {
    var geo = placeGeo[p], g = geo.g, j, c;
    while (g.firstChild) g.removeChild(g.firstChild);
    if (n > 0 && n < DOTS.length) {
      for (j = 0; j < n; j++) {
        c = document.createElementNS(SVGNS, "circle");
        c.setAttribute("cx", geo.cx + DOTS[n][j][0] * geo.r / 16);
        c.setAttribute("cy", geo.cy + DOTS[n][j][1] * geo.r / 16);
        c.setAttribute("r", 3.2 * geo.r / 16);
        g.appendChild(c);
      }
    } else if (n !== 0) {
      c = document.createElementNS(SVGNS, "text");
      c.setAttribute("x", geo.cx);
      c.setAttribute("y", geo.cy + 4);
      c.setAttribute("text-anchor", "middle");
      c.textContent = String(n);
      g.appendChild(c);
    }
    placeEl[p].setAttribute("data-tokens", String(n));
  }

  function setLeft(t, text) {
    var le = leftEl[t];
    if (!le) {
      if (text === null) return;
      var box = transBox[t];
      le = document.createElementNS(SVGNS, "text");
      le.setAttribute("class", "left");
      le.setAttribute("x", box.x + box.width + 3);
      le.setAttribute("y", box.y + 9);
      transEl[t].appendChild(le);
      leftEl[t] = le;
    }
    if (text === null) { le.textContent = ""; transEl[t].classList.remove("running"); }
    else { le.textContent = text; transEl[t].classList.add("running"); }
  }

  function render(k) {
    var p, t, j;
    for (p = 0; p < P; p++) if (m[p] !== shownM[p]) { drawTokens(p, m[p]); shownM[p] = m[p]; }
    for (t = 0; t < T; t++) {
      if (en[t] !== shownE[t]) {
        transEl[t].setAttribute("data-enabled", en[t] ? "true" : "false");
        shownE[t] = en[t];
      }
    }
    var now = k > 0 ? time[k - 1] : 0;
    var run = new Map();           // t -> [count, earliest finish]
    flight.forEach(function (v) {
      var r = run.get(v[0]);
      if (!r) run.set(v[0], [1, v[1]]);
      else { r[0]++; if (v[1] < r[1]) r[1] = v[1]; }
    });
    shownRun.forEach(function (_, t2) { if (!run.has(t2)) setLeft(t2, null); });
    run.forEach(function (r, t2) {
      setLeft(t2, (r[0] > 1 ? r[0] + "\u00d7, " : "") + (D.untimed ? "running" : (r[1] - now) + " left"));
    });
    shownRun = run;
    if (shownFiring >= 0) transEl[shownFiring].classList.remove("firing");
    for (j = 0; j < shownChanged.length; j++) placeEl[shownChanged[j]].classList.remove("changed");
    shownFiring = -1; shownChanged = [];
    if (k > 0) {
      var e = k - 1;
      if (D.k[e] <= 2) { shownFiring = D.s[e]; transEl[shownFiring].classList.add("firing"); }
      for (j = D.dmo[e]; j < D.dmo[e + 1]; j += 2) {
        shownChanged.push(D.dm[j]); placeEl[D.dm[j]].classList.add("changed");
      }
    }
    markFinal(k === N && D.final);
    updateFolds();
    if (R) drawRobot(k, now);
    status(k, now);
  }

  var finalShown = false;
  function markFinal(on) {
    if (!on && !finalShown) return;
    finalShown = on;
    for (var p = 0; p < P; p++) placeEl[p].classList.toggle("final", on && m[p] > 0);
  }

  function describe(e) {
    var k = D.k[e], s = D.s[e];
    switch (k) {
      case 0: return "fire " + D.transitions[s];
      case 1: return "start " + D.transitions[s] + " (until " + D.a[e] + ")";
      case 2: return "end " + D.transitions[s];
      case 3: return "inject " + D.a[e] + " into " + D.places[s];
      case 4: return "take " + D.a[e] + " from " + D.places[s];
      default: return "stop (" + D.a[e] + " firings)";
    }
  }

  var stepInfo = document.getElementById("stepinfo"), timeInfo = document.getElementById("timeinfo");
  var eventInfo = document.getElementById("eventinfo"), slider = document.getElementById("slider");
  function status(k, now) {
    stepInfo.textContent = "step " + k + " / " + N;
    timeInfo.textContent = "\u00b7 time " + now;
    eventInfo.textContent = "\u00b7 " + (k > 0 ? "event " + k + ": " + describe(k - 1) : "initial marking");
    if (+slider.value !== k) slider.value = String(k);
  }

  // ------------------------------------------------------------ folding subnets
  var folded = new Set(), foldBoxes = new Map();
  var clusterEls = Array.prototype.slice.call(svg.querySelectorAll("g.cluster"));
  function inside(path, f) { return path === f || path.indexOf(f + ".") === 0; }
  function hiddenBy(path) {
    var hit = null;
    folded.forEach(function (f) { if (path && inside(path, f) && (hit === null || f.length < hit.length)) hit = f; });
    return hit;
  }
  function applyFolds() {
    var j, all = svg.querySelectorAll("g.node, g.cluster");
    for (j = 0; j < all.length; j++) {
      var c = all[j].getAttribute("data-cluster") || "";
      var h = hiddenBy(c);
      var isOwnBox = all[j].classList.contains("cluster") && h === c;
      all[j].classList.toggle("folded-hide", h !== null && !isOwnBox);
    }
    var edges = svg.querySelectorAll("g.edge");
    for (j = 0; j < edges.length; j++) {
      var a = byTitle[edges[j].getAttribute("data-from")], b = byTitle[edges[j].getAttribute("data-to")];
      var hide = a && b && a.classList.contains("folded-hide") && b.classList.contains("folded-hide");
      edges[j].classList.toggle("folded-hide", !!hide);
    }
    foldBoxes.forEach(function (box, f) { if (!folded.has(f) || hiddenBy(f) !== f) { box.remove(); foldBoxes.delete(f); } });
    clusterEls.forEach(function (ce) {
      var f = ce.getAttribute("data-cluster");
      if (!folded.has(f) || hiddenBy(f) !== f || foldBoxes.has(f)) return;
      var bb = ce.getBBox();
      var box = document.createElementNS(SVGNS, "g");
      box.setAttribute("class", "foldbox");
      box.setAttribute("data-folded", f);
      var r = document.createElementNS(SVGNS, "rect");
      r.setAttribute("x", bb.x); r.setAttribute("y", bb.y);
      r.setAttribute("width", bb.width); r.setAttribute("height", bb.height);
      r.setAttribute("rx", 6);
      var fs = Math.max(11, Math.min(bb.width / 14, bb.height / 5, 40));  // readable when fitted
      var t1 = document.createElementNS(SVGNS, "text");
      t1.setAttribute("x", bb.x + bb.width / 2); t1.setAttribute("y", bb.y + bb.height / 2 - fs * 0.2);
      t1.setAttribute("text-anchor", "middle");
      t1.setAttribute("font-size", fs);
      t1.textContent = ce.querySelector("text") ? ce.querySelector("text").textContent : f;
      var t2 = t1.cloneNode(false);
      t2.setAttribute("y", bb.y + bb.height / 2 + fs * 1.1);
      t2.setAttribute("font-size", fs * 0.8);
      t2.setAttribute("class", "summary");
      box.appendChild(r); box.appendChild(t1); box.appendChild(t2);
      box.addEventListener("click", function () { toggleFold(f); });
      graph.appendChild(box);
      foldBoxes.set(f, box);
    });
    updateFolds();
  }
  function updateFolds() {
    foldBoxes.forEach(function (box, f) {
      var tokens = 0, enabled = 0, running = 0, p, t;
      for (p = 0; p < P; p++) if (inside(placeEl[p].getAttribute("data-cluster"), f)) tokens += m[p];
      for (t = 0; t < T; t++) {
        if (!inside(transEl[t].getAttribute("data-cluster"), f)) continue;
        enabled += en[t];
        if (shownRun.has(t)) running += shownRun.get(t)[0];
      }
      box.querySelector(".summary").textContent =
        tokens + " tokens \u00b7 " + enabled + " enabled \u00b7 " + running + " running";
    });
  }
  function toggleFold(f) {
    if (folded.has(f)) folded.delete(f); else folded.add(f);
    applyFolds();
  }
  clusterEls.forEach(function (ce) {
    ce.addEventListener("click", function () { toggleFold(ce.getAttribute("data-cluster")); });
  });
  document.getElementById("fold").addEventListener("click", function () {
    if (folded.size) folded.clear();
    else clusterEls.forEach(function (ce) { folded.add(ce.getAttribute("data-cluster")); });
    this.textContent = folded.size ? "unfold all" : "fold all";
    applyFolds();
  });

  // ------------------------------------------------------------ zoom
  var natural = svg.viewBox.baseVal ? svg.viewBox.baseVal.width : svg.getBBox().width, zoom = 0;
  function setZoom(z) {              // 0: fit to the window; else the scale of 1 pt = z px
    var main = document.getElementById("net");
    if (z === 0) { main.classList.remove("zoom"); svg.style.width = ""; }
    else {
      if (zoom === 0) z = svg.getBoundingClientRect().width / natural * (z > 1 ? 1.25 : 0.8);
      main.classList.add("zoom");
      svg.style.width = Math.round(natural * z) + "px";
    }
    zoom = z;
  }
  document.getElementById("zoomin").addEventListener("click", function () { setZoom(zoom ? zoom * 1.25 : 2); });
  document.getElementById("zoomout").addEventListener("click", function () { setZoom(zoom ? zoom * 0.8 : 0.5); });
  document.getElementById("zoomfit").addEventListener("click", function () { setZoom(0); });

  // ------------------------------------------------------------ the robot's workspace
  var R = D.robot, ws = R ? document.getElementById("workspace") : null;
  var arms = {}, compEl = [], comp = null, compStep = -1, shownRec = -1, collided = null;
  function make(tag, attrs, parent) {
    var e = document.createElementNS(SVGNS, tag);
    for (var a in attrs) e.setAttribute(a, attrs[a]);
    parent.appendChild(e);
    return e;
  }
  if (R) {
    ws.setAttribute("viewBox", "-30 -20 " + (R.width + 60) + " " + (R.height + 40));
    make("rect", { "class": "ws-area", x: 0, y: 0, width: R.width, height: R.height }, ws);
    make("rect", { "class": "ws-shared", x: R.shared[0], y: 0, width: R.shared[1] - R.shared[0], height: R.height }, ws);
    make("rect", { "class": "ws-pcb", x: R.pcb[0], y: R.pcb[1], width: R.pcb[2] - R.pcb[0], height: R.pcb[3] - R.pcb[1] }, ws);
    R.feeders.forEach(function (x) {
      make("rect", { "class": "ws-feeder", x: x - 3, y: R.feeder_y - 12, width: 6, height: 14 }, ws);
    });
    R.components.forEach(function (c, j) {
      compEl.push(make("circle", { "class": "ws-comp s0", cx: c[0], cy: c[1], r: 4, "data-component": j }, ws));
    });
    [1, 2].forEach(function (a) {
      var g = make("g", { "class": "ws-arm", "data-arm": a }, ws);
      arms[a] = { g: g, sd: make("rect", { "class": "sd" }, g), body: make("rect", { "class": "body" }, g),
                  grip: make("circle", { "class": "grip", r: 9 }, g) };
    });
    collided = new Int32Array(R.collide.length);
    for (var c = 0, j2 = 0; j2 < R.collide.length; j2++) { c += R.collide[j2]; collided[j2] = c; }
    comp = new Int8Array(R.components.length);
  }
  function seekComponents(k) {
    var j, e;
    if (k < compStep || k - compStep >= EVERY || compStep < 0) {
      var s = Math.floor(k / EVERY);
      comp.set(R.csnaps[s]);
      compStep = s * EVERY;
      for (j = 0; j < compEl.length; j++) compEl[j].setAttribute("class", "ws-comp s" + comp[j]);
    }
    for (e = compStep; e < k; e++) {
      for (j = R.cdo[e]; j < R.cdo[e + 1]; j += 2) {
        comp[R.cd[j]] = R.cd[j + 1];
        compEl[R.cd[j]].setAttribute("class", "ws-comp s" + R.cd[j + 1]);
      }
    }
    compStep = k;
  }
  function drawArm(a, x, y, hit) {
    var arm = arms[a], th = R.thickness, base = a === 1 ? -20 : R.width + 20;
    var x0 = Math.min(base, x), w = Math.abs(x - base), sd = R.sd || 0;
    arm.body.setAttribute("x", x0); arm.body.setAttribute("y", y - th / 2);
    arm.body.setAttribute("width", w); arm.body.setAttribute("height", th);
    arm.sd.setAttribute("x", x0 - sd); arm.sd.setAttribute("y", y - th / 2 - sd);
    arm.sd.setAttribute("width", w + 2 * sd); arm.sd.setAttribute("height", th + 2 * sd);
    arm.sd.style.display = R.sd === null ? "none" : "";
    arm.grip.setAttribute("cx", x); arm.grip.setAttribute("cy", y);
    arm.g.setAttribute("data-x", x); arm.g.setAttribute("data-y", y);
    var holding = false;
    for (var j = 0; j < comp.length; j++) if (comp[j] === 2 + a) { holding = true; break; }
    arm.g.setAttribute("data-holding", holding ? "true" : "false");
    arm.g.classList.toggle("collision", hit);
  }
  var robotInfo = R ? document.getElementById("robotinfo") : null;
  function drawRobot(k, now) {
    seekComponents(k);
    var lo = 0, hi = R.times.length - 1;             // the last record at or before now
    while (lo < hi) { var mid = (lo + hi + 1) >> 1; if (R.times[mid] <= now) lo = mid; else hi = mid - 1; }
    var hit = R.collide[lo] === 1;
    drawArm(1, R.arm1[2 * lo], R.arm1[2 * lo + 1], hit);
    drawArm(2, R.arm2[2 * lo], R.arm2[2 * lo + 1], hit);
    ws.classList.toggle("collision", hit);
    ws.setAttribute("data-time", R.times[lo]);
    robotInfo.textContent = "steps (time units) " + R.times[lo] + " \u00b7 placed " + R.placed[lo] +
      " of " + R.components.length + " \u00b7 collisions so far " + collided[lo] +
      (R.sd === null ? "" : " \u00b7 SD " + R.sd + " px");
  }

  // ------------------------------------------------------------ navigation
  var step = 0, hashTimer = null;
  function writeHash() {
    hashTimer = null;
    var want = "#step=" + step;
    if (location.hash === want) return;
    try { history.replaceState(null, "", want); } catch (e) { /* a sandboxed frame: no URL */ }
  }
  function goto(k) {
    k = Math.max(0, Math.min(N, Math.floor(Number(k)) || 0));
    seek(k);
    step = k;
    render(k);
    if (hashTimer === null) hashTimer = setTimeout(writeHash, 250);
    return k;
  }
  function fromHash() {
    var mt = /(?:^#|&)step=(\d+)/.exec(location.hash);
    return mt ? +mt[1] : null;
  }

  var playing = false, last = 0, acc = 0, speedSel = document.getElementById("speed");
  var playBtn = document.getElementById("play");
  function frame(ts) {
    if (!playing) return;
    acc += (ts - last) / 1000 * Number(speedSel.value);
    last = ts;
    var n = Math.floor(acc);
    if (n > 0) { acc -= n; goto(step + n); }
    if (step >= N) { pause(); return; }
    requestAnimationFrame(frame);
  }
  function play() {
    if (playing) return;
    if (step >= N) goto(0);
    playing = true; acc = 1; last = performance.now();
    playBtn.textContent = "||";
    requestAnimationFrame(frame);
  }
  function pause() { playing = false; playBtn.textContent = "\u25B6"; }
  function toggle() { if (playing) pause(); else play(); }

  playBtn.addEventListener("click", toggle);
  document.getElementById("first").addEventListener("click", function () { pause(); goto(0); });
  document.getElementById("last").addEventListener("click", function () { pause(); goto(N); });
  document.getElementById("back").addEventListener("click", function () { pause(); goto(step - 1); });
  document.getElementById("forward").addEventListener("click", function () { pause(); goto(step + 1); });
  slider.addEventListener("input", function () { pause(); goto(+slider.value); });
  document.addEventListener("keydown", function (ev) {
    if (ev.target && ev.target.tagName === "SELECT") return;
    var big = ev.shiftKey ? 10 : 1;
    if (ev.key === " ") { toggle(); }
    else if (ev.key === "ArrowRight") { pause(); goto(step + big); }
    else if (ev.key === "ArrowLeft") { pause(); goto(step - big); }
    else if (ev.key === "Home") { pause(); goto(0); }
    else if (ev.key === "End") { pause(); goto(N); }
    else if (ev.key === "+" || ev.key === "=") { setZoom(zoom ? zoom * 1.25 : 2); }
    else if (ev.key === "-") { setZoom(zoom ? zoom * 0.8 : 0.5); }
    else if (ev.key === "0") { setZoom(0); }
    else return;
    ev.preventDefault();
    if (ev.target && ev.target.blur && ev.target !== document.body) ev.target.blur();
  });
  window.addEventListener("hashchange", function () {
    var k = fromHash();
    if (k !== null && k !== step) goto(k);
  });

  window.pnl = {
    get step() { return step; },
    steps: N,
    goto: goto,
    play: play,
    pause: pause,
    get playing() { return playing; },
    places: D.places,
    transitions: D.transitions,
    marking: function () { return Array.prototype.slice.call(m); },
    time: function () { return step > 0 ? time[step - 1] : 0; },
    fold: function (path, on) {
      if (on === undefined ? !folded.has(path) : on) folded.add(path); else folded.delete(path);
      applyFolds();
    }
  };
  var start = fromHash();
  goto(start === null ? 0 : start);
  window.pnl.readyAt = performance.now();
  document.documentElement.setAttribute("data-ready", "true");
})();
