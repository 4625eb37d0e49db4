// The replay of report.html (crates/runner/src/replay.rs writes its data): a top view on the map, an
// orthographic 3D view of the reconstructed stick figure, and a zoomed strip chart with an overview, all on
// canvas 2D, driven by a time slider, play/pause and the URL hash (#t=12.5 sets the time [s]; &robot=0 hides
// the robot, the browser test's negative control). No network, no library.
(function () {
  "use strict";
  var t0 = performance.now();
  var D = JSON.parse(document.getElementById("rp-data").textContent);
  var N = D.t.length;
  if (N === 0) {
    console.log("replay: no samples");
    return;
  }
  var T_END = D.t[N - 1];
  var slider = document.getElementById("rp-t");
  var label = document.getElementById("rp-label");
  var playBtn = document.getElementById("rp-play");
  var top = document.getElementById("rp-top");
  var v3d = document.getElementById("rp-3d");
  var strip = document.getElementById("rp-strip");
  // Marker colour of the robot in the top view: pure magenta, used nowhere else (the browser test finds it).
  var MARKER = "rgb(255,0,255)";
  var LEFT = "rgb(230,120,20)";
  var RIGHT = "rgb(30,150,60)";
  var showRobot = true;

  function parseHash() {
    var out = {};
    location.hash.replace(/^#/, "").split("&").forEach(function (kv) {
      var p = kv.split("=");
      if (p.length === 2) out[p[0]] = p[1];
    });
    return out;
  }

  // The index of the last sample at or before t [s].
  function index(t) {
    var lo = 0, hi = N - 1;
    if (t <= D.t[0]) return 0;
    if (t >= D.t[hi]) return hi;
    while (hi - lo > 1) {
      var mid = (lo + hi) >> 1;
      if (D.t[mid] <= t) lo = mid; else hi = mid;
    }
    return lo;
  }
  function v3(a, i) { return [a[3 * i], a[3 * i + 1], a[3 * i + 2]]; }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function add(a, b) { return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]; }
  function mul(a, s) { return [a[0] * s, a[1] * s, a[2] * s]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function norm(a) { return Math.sqrt(dot(a, a)); }
  // World ← torso rotation R = Rz(yaw) Ry(pitch) Rx(roll), applied to v.
  function rot(rpy, v) {
    var sr = Math.sin(rpy[0]), cr = Math.cos(rpy[0]);
    var sp = Math.sin(rpy[1]), cp = Math.cos(rpy[1]);
    var sy = Math.sin(rpy[2]), cy = Math.cos(rpy[2]);
    return [
      cy * cp * v[0] + (cy * sp * sr - sy * cr) * v[1] + (cy * sp * cr + sy * sr) * v[2],
      sy * cp * v[0] + (sy * sp * sr + cy * cr) * v[1] + (sy * sp * cr - cy * sr) * v[2],
      -sp * v[0] + cp * sr * v[1] + cp * cr * v[2]
    ];
  }
  function base(i) {
    var b = D.base;
    return { p: [b[6 * i], b[6 * i + 1], b[6 * i + 2]], rpy: [b[6 * i + 3], b[6 * i + 4], b[6 * i + 5]] };
  }

  // ---- top view: fixed frame over the map crop (or everything the run drew) ----
  var tb = (function () {
    var lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
    function take(x, y) {
      if (!isFinite(x) || !isFinite(y)) return;
      lo[0] = Math.min(lo[0], x); lo[1] = Math.min(lo[1], y);
      hi[0] = Math.max(hi[0], x); hi[1] = Math.max(hi[1], y);
    }
    if (D.map) {
      take(D.map.origin[0], D.map.origin[1]);
      take(D.map.origin[0] + D.map.w * D.map.res, D.map.origin[1] + D.map.h * D.map.res);
    } else {
      for (var i = 0; i < N; i++) take(D.com[3 * i], D.com[3 * i + 1]);
      for (var k = 0; k + 1 < D.plan.length; k += 2) take(D.plan[k], D.plan[k + 1]);
      for (k = 0; k + 1 < D.footholds.length; k += 2) take(D.footholds[k], D.footholds[k + 1]);
      var m = 0.4;
      lo = [lo[0] - m, lo[1] - m]; hi = [hi[0] + m, hi[1] + m];
    }
    var W = top.width, H = top.height, pad = 8;
    var s = Math.min((W - 2 * pad) / Math.max(hi[0] - lo[0], 1e-3), (H - 2 * pad) / Math.max(hi[1] - lo[1], 1e-3));
    var cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
    return { s: s, px: function (x, y) { return [W / 2 + (x - cx) * s, H / 2 - (y - cy) * s]; } };
  })();

  var topBg = document.createElement("canvas");
  topBg.width = top.width; topBg.height = top.height;
  (function drawTopBackground() {
    var g = topBg.getContext("2d");
    g.fillStyle = "#fff"; g.fillRect(0, 0, topBg.width, topBg.height);
    if (D.map) {
      var M = D.map, cell = M.res * tb.s;
      var colors = [null, "rgb(215,215,215)", "rgb(70,70,70)"];
      for (var r = 0; r < M.h; r++) {
        for (var c = 0; c < M.w; c++) {
          var k = M.cells.charCodeAt(r * M.w + c) - 48;
          if (k <= 0) continue;
          var p = tb.px(M.origin[0] + c * M.res, M.origin[1] + (r + 1) * M.res);
          g.fillStyle = colors[k];
          g.fillRect(p[0], p[1], cell + 0.5, cell + 0.5);
        }
      }
    }
    g.strokeStyle = "rgb(150,150,150)"; g.lineWidth = 2; g.beginPath();
    for (var k = 0; k + 1 < D.plan.length; k += 2) {
      var q = tb.px(D.plan[k], D.plan[k + 1]);
      if (k === 0) g.moveTo(q[0], q[1]); else g.lineTo(q[0], q[1]);
    }
    g.stroke();
    g.strokeStyle = "rgb(120,120,120)"; g.lineWidth = 1;
    for (k = 0; k + 1 < D.footholds.length; k += 2) {
      q = tb.px(D.footholds[k], D.footholds[k + 1]);
      g.beginPath(); g.arc(q[0], q[1], 2.5, 0, 2 * Math.PI); g.stroke();
    }
    g.strokeStyle = "rgba(40,90,220,0.25)"; g.lineWidth = 1; g.beginPath();
    for (var i = 0; i < N; i++) {
      q = tb.px(D.com[3 * i], D.com[3 * i + 1]);
      if (i === 0) g.moveTo(q[0], q[1]); else g.lineTo(q[0], q[1]);
    }
    g.stroke();
  })();

  function drawTop(i) {
    var g = top.getContext("2d");
    g.drawImage(topBg, 0, 0);
    var t = D.t[i];
    for (var k = 0; k + 3 < D.touch.length; k += 4) {
      if (D.touch[k + 3] > t) break;
      var q = tb.px(D.touch[k], D.touch[k + 1]);
      g.fillStyle = D.touch[k + 2] === 0 ? LEFT : RIGHT;
      g.fillRect(q[0] - 1.5, q[1] - 1.5, 3, 3);
    }
    g.strokeStyle = "rgb(40,90,220)"; g.lineWidth = 2; g.beginPath();
    for (var j = 0; j <= i; j++) {
      q = tb.px(D.com[3 * j], D.com[3 * j + 1]);
      if (j === 0) g.moveTo(q[0], q[1]); else g.lineTo(q[0], q[1]);
    }
    g.stroke();
    if (!showRobot) return;
    var b = base(i), c = tb.px(b.p[0], b.p[1]);
    [[D.lf, LEFT], [D.rf, RIGHT]].forEach(function (f) {
      var p = tb.px(f[0][3 * i], f[0][3 * i + 1]);
      g.fillStyle = f[1]; g.fillRect(p[0] - 3, p[1] - 3, 6, 6);
    });
    g.fillStyle = MARKER; g.beginPath(); g.arc(c[0], c[1], 6, 0, 2 * Math.PI); g.fill();
    var yaw = b.rpy[2];
    g.strokeStyle = MARKER; g.lineWidth = 2; g.beginPath();
    g.moveTo(c[0], c[1]); g.lineTo(c[0] + 14 * Math.cos(yaw), c[1] - 14 * Math.sin(yaw)); g.stroke();
    drawInset(g, i, b);
  }

  // A 2.4 m × 2.4 m zoom around the robot in the top view's lower right corner (feet and touchdowns are a
  // few pixels on a whole map). Its robot is dark purple, not the marker's magenta.
  var INSET = 130, INSET_M = 2.4;
  function drawInset(g, i, b) {
    var x0 = top.width - INSET - 4, y0 = top.height - INSET - 4, s = INSET / INSET_M;
    function px(x, y) { return [x0 + INSET / 2 + (x - b.p[0]) * s, y0 + INSET / 2 - (y - b.p[1]) * s]; }
    g.save();
    g.fillStyle = "#fff"; g.strokeStyle = "#888"; g.lineWidth = 1;
    g.fillRect(x0, y0, INSET, INSET); g.strokeRect(x0, y0, INSET, INSET);
    g.beginPath(); g.rect(x0, y0, INSET, INSET); g.clip();
    if (D.map) {
      var M = D.map, cell = M.res * s;
      var c0 = Math.max(0, Math.floor((b.p[0] - INSET_M / 2 - M.origin[0]) / M.res));
      var c1 = Math.min(M.w - 1, Math.ceil((b.p[0] + INSET_M / 2 - M.origin[0]) / M.res));
      var r0 = Math.max(0, Math.floor((b.p[1] - INSET_M / 2 - M.origin[1]) / M.res));
      var r1 = Math.min(M.h - 1, Math.ceil((b.p[1] + INSET_M / 2 - M.origin[1]) / M.res));
      for (var r = r0; r <= r1; r++) {
        for (var cc = c0; cc <= c1; cc++) {
          var kc = M.cells.charCodeAt(r * M.w + cc) - 48;
          if (kc <= 0) continue;
          var q = px(M.origin[0] + cc * M.res, M.origin[1] + (r + 1) * M.res);
          g.fillStyle = kc === 2 ? "rgb(70,70,70)" : "rgb(215,215,215)";
          g.fillRect(q[0], q[1], cell + 0.5, cell + 0.5);
        }
      }
    }
    g.strokeStyle = "rgb(150,150,150)"; g.lineWidth = 1;
    for (var k = 0; k + 1 < D.footholds.length; k += 2) {
      var f = px(D.footholds[k], D.footholds[k + 1]);
      g.beginPath(); g.arc(f[0], f[1], 3, 0, 2 * Math.PI); g.stroke();
    }
    var t = D.t[i];
    for (k = 0; k + 3 < D.touch.length; k += 4) {
      if (D.touch[k + 3] > t) break;
      f = px(D.touch[k], D.touch[k + 1]);
      g.strokeStyle = D.touch[k + 2] === 0 ? LEFT : RIGHT; g.lineWidth = 1.5;
      g.beginPath(); g.moveTo(f[0] - 3, f[1] - 3); g.lineTo(f[0] + 3, f[1] + 3);
      g.moveTo(f[0] - 3, f[1] + 3); g.lineTo(f[0] + 3, f[1] - 3); g.stroke();
    }
    g.strokeStyle = "rgb(40,90,220)"; g.lineWidth = 1.5; g.beginPath();
    for (var j = Math.max(0, i - 5 * D.hz); j <= i; j++) {
      f = px(D.com[3 * j], D.com[3 * j + 1]);
      if (j === Math.max(0, i - 5 * D.hz)) g.moveTo(f[0], f[1]); else g.lineTo(f[0], f[1]);
    }
    g.stroke();
    [[D.lf, LEFT], [D.rf, RIGHT]].forEach(function (ft) {
      var p = px(ft[0][3 * i], ft[0][3 * i + 1]);
      g.fillStyle = ft[1]; g.fillRect(p[0] - 4, p[1] - 2.5, 8, 5);
    });
    var c = px(b.p[0], b.p[1]);
    g.fillStyle = "rgb(110,0,130)"; g.beginPath(); g.arc(c[0], c[1], 4, 0, 2 * Math.PI); g.fill();
    g.fillStyle = "#333"; g.font = "10px sans-serif"; g.fillText(INSET_M + " m", x0 + 4, y0 + 12);
    g.restore();
  }

  // ---- 3D view: orthographic camera 30° above, from the robot's front right, following the robot ----
  var leg = D.leg, k = leg / 0.4; // k: the figure's scale relative to robots/biped.urdf
  function camera(b) {
    var az = b.rpy[2] - 1.1, el = 0.45;
    var d = [Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)];
    var r = [-Math.sin(az), Math.cos(az), 0];
    var u = [-Math.sin(el) * Math.cos(az), -Math.sin(el) * Math.sin(az), Math.cos(el)];
    // Centred halfway between the ground and the top of the torso; the figure (≈ 2 legs + the torso tall)
    // fills ~75 % of the height.
    var c = [b.p[0], b.p[1], 0.5 * (b.p[2] + 0.5 * k)];
    var s = 0.75 * v3d.height / (2 * leg + 0.5 * k);
    return function (p) {
      var q = sub(p, c);
      return [v3d.width / 2 + dot(q, r) * s, v3d.height * 0.5 - dot(q, u) * s, dot(q, d)];
    };
  }
  function drawLine(g, P, a, b, color, w) {
    var A = P(a), B = P(b);
    g.strokeStyle = color; g.lineWidth = w; g.lineCap = "round";
    g.beginPath(); g.moveTo(A[0], A[1]); g.lineTo(B[0], B[1]); g.stroke();
  }
  function knee(hip, foot, fwd) {
    var hf = sub(foot, hip), dd = norm(hf);
    var mid = add(hip, mul(hf, 0.5));
    if (dd >= 2 * leg || dd < 1e-6) return mid;
    var u = mul(hf, 1 / dd);
    var n = sub(fwd, mul(u, dot(fwd, u)));
    var nn = norm(n);
    if (nn < 1e-6) return mid;
    return add(mid, mul(n, Math.sqrt(leg * leg - 0.25 * dd * dd) / nn));
  }
  function draw3d(i) {
    var g = v3d.getContext("2d");
    g.fillStyle = "rgb(248,248,252)"; g.fillRect(0, 0, v3d.width, v3d.height);
    var b = base(i), P = camera(b);
    // Ground grid, 0.25 m cells around the robot, fixed to the world (it slides as the robot walks).
    g.strokeStyle = "rgb(205,205,215)"; g.lineWidth = 1;
    var gx = Math.round(b.p[0] * 4) / 4, gy = Math.round(b.p[1] * 4) / 4, R = 1.5;
    for (var x = -R; x <= R + 1e-9; x += 0.25) {
      drawLine(g, P, [gx + x, gy - R, 0], [gx + x, gy + R, 0], "rgb(205,205,215)", 1);
      drawLine(g, P, [gx - R, gy + x, 0], [gx + R, gy + x, 0], "rgb(205,205,215)", 1);
    }
    var t = D.t[i];
    for (var kk = 0; kk + 3 < D.touch.length; kk += 4) {
      if (D.touch[kk + 3] > t) break;
      var tp = [D.touch[kk], D.touch[kk + 1], 0];
      if (Math.abs(tp[0] - b.p[0]) > R || Math.abs(tp[1] - b.p[1]) > R) continue;
      drawLine(g, P, add(tp, [-0.03, 0, 0]), add(tp, [0.03, 0, 0]), "rgb(170,170,185)", 3);
    }
    var com = v3(D.com, i);
    drawLine(g, P, [com[0], com[1], 0], [com[0], com[1], 0.001], "rgb(120,120,120)", 7); // CoM shadow
    if (!showRobot) return;
    var items = [];
    var fwd = rot(b.rpy, [1, 0, 0]);
    [[1, D.lf, LEFT], [-1, D.rf, RIGHT]].forEach(function (s) {
      var hip = add(b.p, rot(b.rpy, [0, s[0] * D.hip, 0]));
      var foot = v3(s[1], i), kn = knee(hip, foot, fwd);
      items.push({
        z: P(hip)[2], draw: function () {
          drawLine(g, P, [hip[0], hip[1], hip[2]], kn, s[2], 9);
          drawLine(g, P, kn, foot, s[2], 6);
          drawLine(g, P, add(foot, mul(fwd, -0.05 * k)), add(foot, mul(fwd, 0.07 * k)), "rgb(60,60,60)", 5);
        }
      });
    });
    // The torso box (0.18 × 0.30 × 0.50 m above the origin in robots/biped.urdf, scaled by k), painter's order.
    var hx = 0.09 * k, hy = 0.15 * k, hz = 0.5 * k, corners = [];
    for (var c = 0; c < 8; c++) {
      corners.push(add(b.p, rot(b.rpy, [(c & 1 ? hx : -hx), (c & 2 ? hy : -hy), (c & 4 ? hz : 0)])));
    }
    var faces = [[0, 1, 3, 2, -2], [4, 5, 7, 6, 2], [0, 1, 5, 4, -1], [2, 3, 7, 6, 1], [0, 2, 6, 4, -3], [1, 3, 7, 5, 3]];
    items.push({
      z: P(add(b.p, rot(b.rpy, [0, 0, 0.05]))) [2], draw: function () {
        var shade = { "-3": 150, "3": 200, "-2": 120, "2": 225, "-1": 170, "1": 185 };
        var fs = faces.map(function (f) {
          var pts = f.slice(0, 4).map(function (j) { return P(corners[j]); });
          return { pts: pts, z: pts.reduce(function (a, p) { return a + p[2]; }, 0) / 4, l: shade[String(f[4])] };
        }).sort(function (a, b2) { return a.z - b2.z; });
        fs.forEach(function (f) {
          g.fillStyle = "rgb(" + Math.round(0.35 * f.l) + "," + Math.round(0.6 * f.l) + "," + f.l + ")";
          g.strokeStyle = "rgb(30,50,80)"; g.lineWidth = 1;
          g.beginPath(); g.moveTo(f.pts[0][0], f.pts[0][1]);
          for (var j = 1; j < 4; j++) g.lineTo(f.pts[j][0], f.pts[j][1]);
          g.closePath(); g.fill(); g.stroke();
        });
      }
    });
    items.sort(function (a, b2) { return a.z - b2.z; }).forEach(function (it) { it.draw(); });
    var C = P(com);
    g.fillStyle = "#000"; g.strokeStyle = "#fff"; g.lineWidth = 2;
    g.beginPath(); g.arc(C[0], C[1], 5, 0, 2 * Math.PI); g.fill(); g.stroke();
  }

  // ---- strip chart: a 4 s zoom window around the time, and the whole run as an overview ----
  var WIN = 4.0;
  function drawStrip(i) {
    var g = strip.getContext("2d"), W = strip.width, H = strip.height;
    g.fillStyle = "#fff"; g.fillRect(0, 0, W, H);
    var t = D.t[i], a = Math.max(D.t[0], Math.min(t - WIN / 2, T_END - WIN)), bnd = a + WIN;
    var ov = 26, panelH = (H - ov - 30) / 2;
    var series = [
      { name: "CoM z (blue) and z_des (grey) [m]", get: [function (j) { return D.com[3 * j + 2]; }, function (j) { return D.z_des[j]; }], col: ["rgb(40,90,220)", "rgb(140,140,140)"] },
      { name: "y − y_CoP [m]", get: [function (j) { return D.y_rel[j]; }], col: ["rgb(200,40,40)"] }
    ];
    var i0 = index(a), i1 = index(bnd);
    series.forEach(function (S, si) {
      var y0 = 14 + si * (panelH + 14);
      var lo = Infinity, hi = -Infinity;
      for (var j = i0; j <= i1; j++) S.get.forEach(function (f) { var v = f(j); if (isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } });
      if (!(hi > lo)) { lo -= 0.01; hi += 0.01; }
      var pad = 0.08 * (hi - lo); lo -= pad; hi += pad;
      g.strokeStyle = "#ccc"; g.lineWidth = 1; g.strokeRect(50, y0, W - 60, panelH);
      g.fillStyle = "#333"; g.font = "11px sans-serif";
      g.fillText(S.name, 54, y0 + 11);
      g.fillText(hi.toFixed(3), 2, y0 + 10); g.fillText(lo.toFixed(3), 2, y0 + panelH);
      S.get.forEach(function (f, fi) {
        g.strokeStyle = S.col[fi]; g.lineWidth = 1.5; g.beginPath();
        for (var j = i0; j <= i1; j++) {
          var X = 50 + (D.t[j] - a) / WIN * (W - 60), Y = y0 + panelH - (f(j) - lo) / (hi - lo) * panelH;
          if (j === i0) g.moveTo(X, Y); else g.lineTo(X, Y);
        }
        g.stroke();
      });
    });
    var X = 50 + (t - a) / WIN * (W - 60);
    g.strokeStyle = "#000"; g.beginPath(); g.moveTo(X, 10); g.lineTo(X, H - ov - 12); g.stroke();
    g.fillStyle = "#333"; g.fillText(a.toFixed(1) + " s", 50, H - ov - 2); g.fillText(bnd.toFixed(1) + " s", W - 50, H - ov - 2);
    // Overview: the whole run, the zoom window shaded, pushes red, a fall black; click to jump.
    var oy = H - ov + 4, ox = function (tt) { return 50 + (tt - D.t[0]) / Math.max(T_END - D.t[0], 1e-9) * (W - 60); };
    g.fillStyle = "rgb(235,235,245)"; g.fillRect(50, oy, W - 60, ov - 8);
    g.fillStyle = "rgba(40,90,220,0.35)"; g.fillRect(ox(a), oy, Math.max(ox(bnd) - ox(a), 2), ov - 8);
    D.push.forEach(function (p) { g.fillStyle = "rgb(220,30,30)"; g.fillRect(ox(p) - 1, oy, 3, ov - 8); });
    if (D.fell) { g.fillStyle = "#000"; g.fillRect(ox(T_END) - 2, oy, 3, ov - 8); }
    g.fillStyle = "#333"; g.fillText("run", 20, oy + 12);
  }

  var cur = 0, playing = false, lastFrame = 0;
  function show(t) {
    var i = index(t);
    cur = D.t[i];
    slider.value = String(cur);
    label.textContent = "t = " + cur.toFixed(2) + " s of " + T_END.toFixed(2) + " s";
    drawTop(i); draw3d(i); drawStrip(i);
  }
  function tick(now) {
    if (!playing) return;
    var dt = lastFrame ? (now - lastFrame) / 1000 : 0;
    lastFrame = now;
    var t = cur + dt;
    if (t >= T_END) { t = T_END; playing = false; playBtn.textContent = "play"; }
    show(t);
    if (playing) requestAnimationFrame(tick);
  }
  slider.min = String(D.t[0]); slider.max = String(T_END); slider.step = String(1 / D.hz);
  slider.addEventListener("input", function () { show(parseFloat(slider.value)); });
  playBtn.addEventListener("click", function () {
    playing = !playing;
    playBtn.textContent = playing ? "pause" : "play";
    if (playing) { if (cur >= T_END) cur = D.t[0]; lastFrame = 0; requestAnimationFrame(tick); }
  });
  strip.addEventListener("click", function (e) {
    var r = strip.getBoundingClientRect(), x = (e.clientX - r.left) * strip.width / r.width;
    if (e.clientY - r.top > r.height * (strip.height - 26) / strip.height) {
      show(D.t[0] + (x - 50) / (strip.width - 60) * (T_END - D.t[0]));
    }
  });
  // The default time: the most interesting event — a fall (1 s before the end), the first push, else mid-run.
  function defaultTime() {
    if (D.fell) return Math.max(D.t[0], T_END - 1.0);
    if (D.push.length > 0) return D.push[0] + 0.2;
    return 0.5 * (D.t[0] + T_END);
  }
  function fromHash() {
    var h = parseHash();
    showRobot = h.robot !== "0";
    var t = parseFloat(h.t);
    show(isFinite(t) ? t : defaultTime());
  }
  window.addEventListener("hashchange", fromHash);
  fromHash();
  var rate = (N - 1) / Math.max(T_END - D.t[0], 1e-9);
  console.log("replay ready: " + N + " samples (" + rate.toFixed(1) + " Hz), script " + (performance.now() - t0).toFixed(1) + " ms, since navigation " + performance.now().toFixed(1) + " ms");
})();
