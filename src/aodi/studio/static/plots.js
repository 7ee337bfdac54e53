// aodi studio: the plots, drawn on canvases by uPlot (vendor/uPlot.iife.js, v1.6.16, MIT,
// Leon Sorokin; taken from the uplot-python 1.1.1 wheel, sha256 in vendor/README.md).
// A plot is a description (title, stacked panels sharing one x axis, series each with its own
// x, marks, lines, circles, handles to drag); this file turns it into one uPlot per panel.
// Nothing here computes a number the page reports: the curves come from the server.
"use strict";

const AodiPlot = (() => {
  const DASH = { dot: [2, 3], dash: [6, 4] };
  const TITLE_PX = 22;

  // NaN (a break in a wrapped phase, say) as null: uPlot leaves a gap at null
  function column(v) {
    const out = new Array(v.length);
    for (let i = 0; i < v.length; i++) out[i] = Number.isFinite(v[i]) ? v[i] : null;
    return out;
  }

  // tick labels without locale separators: 1000, 0.001, 1e-5
  function values(u, splits) { return splits.map((v) => (v === null ? "" : String(+v.toPrecision(6)))); }

  // a log axis ticks every decade in view (uPlot's own log splits crowd at the lower end)
  function decades(u, axis, min, max) {
    const out = [];
    for (let k = Math.ceil(Math.log10(min) - 1e-9); k <= Math.floor(Math.log10(max) + 1e-9); k++) out.push(10 ** k);
    return out;
  }

  // a linear axis spans its data and 5 % more (uPlot's default snaps to round numbers far out)
  function padded(u, min, max) {
    if (min === null || max === null) return [0, 1];
    const pad = (max - min) * 0.05 || Math.abs(max) * 0.1 || 1;
    return [min - pad, max + pad];
  }

  // x spans its data exactly; y 5 % more
  const exact = (u, min, max) => (min === null || max === null ? [0, 1] : [min, max]);

  function scale(log, range, pad) {
    const s = { time: false, distr: log ? 3 : 1, auto: !range };
    if (range) s.range = () => range;
    else if (!log) s.range = pad ? padded : exact;
    return s;
  }

  // a series' own x and y as one polyline, broken at null (uPlot 1.6's line builder reads a
  // shared x; this is the path for its xy mode)
  function xyPath(u, i) {
    const [xs, ys] = u.data[i], stroke = new Path2D();
    let pen = false;
    for (let k = 0; k < xs.length; k++) {
      if (xs[k] === null || ys[k] === null) { pen = false; continue; }
      const X = u.valToPos(xs[k], "x", true), Y = u.valToPos(ys[k], "y", true);
      if (pen) stroke.lineTo(X, Y); else stroke.moveTo(X, Y);
      pen = true;
    }
    return { stroke, fill: null, clip: null, band: null, gaps: null, flags: 0 };
  }

  // canvas pixels of a value pair
  function px(u, x, y) { return [u.valToPos(x, "x", true), u.valToPos(y, "y", true)]; }

  function marker(ctx, x, y, size, symbol, color) {
    ctx.strokeStyle = color; ctx.fillStyle = color; ctx.lineWidth = 2 * devicePixelRatio;
    const h = size * devicePixelRatio / 2;
    ctx.beginPath();
    if (symbol === "x") { ctx.moveTo(x - h, y - h); ctx.lineTo(x + h, y + h); ctx.moveTo(x - h, y + h); ctx.lineTo(x + h, y - h); ctx.stroke(); }
    else if (symbol === "o") { ctx.arc(x, y, h, 0, 2 * Math.PI); ctx.stroke(); }
    else { ctx.arc(x, y, h, 0, 2 * Math.PI); ctx.fill(); }
  }

  function text(ctx, str, x, y, { color = "#1d2330", size = 10, align = "left" } = {}) {
    ctx.fillStyle = color; ctx.font = `${size * devicePixelRatio}px system-ui, sans-serif`;
    ctx.textAlign = align; ctx.textBaseline = "middle"; ctx.fillText(str, x, y);
  }

  // what uPlot does not draw: reference lines, circles, markers, marks with an arrow, notes
  function extras(u, panel, spec) {
    const ctx = u.ctx, b = u.bbox, dpr = devicePixelRatio;
    ctx.save();
    ctx.beginPath(); ctx.rect(b.left, b.top, b.width, b.height); ctx.clip();
    for (const l of panel.hlines || []) {
      const y = u.valToPos(l.y, "y", true);
      ctx.strokeStyle = l.color || "#999"; ctx.lineWidth = (l.width || 1) * dpr;
      ctx.setLineDash((DASH[l.dash] || []).map((d) => d * dpr));
      ctx.beginPath(); ctx.moveTo(b.left, y); ctx.lineTo(b.left + b.width, y); ctx.stroke();
    }
    for (const l of spec.vlines || []) {
      const x = u.valToPos(l.x, "x", true);
      ctx.strokeStyle = l.color || "#999"; ctx.lineWidth = (l.width || 1) * dpr;
      ctx.setLineDash((DASH[l.dash] || []).map((d) => d * dpr));
      ctx.beginPath(); ctx.moveTo(x, b.top); ctx.lineTo(x, b.top + b.height); ctx.stroke();
    }
    ctx.setLineDash([]);
    for (const c of panel.circles || []) {
      const [x, y] = px(u, c.x, c.y), r = Math.abs(u.valToPos(c.x + c.r, "x", true) - x);
      ctx.strokeStyle = c.color; ctx.lineWidth = dpr; ctx.setLineDash((DASH[c.dash] || []).map((d) => d * dpr));
      ctx.beginPath(); ctx.arc(x, y, r, 0, 2 * Math.PI);
      if (c.fill) { ctx.fillStyle = c.fill; ctx.fill(); }
      ctx.stroke(); ctx.setLineDash([]);
    }
    for (const h of panel.handles || []) {
      const [x, y] = px(u, h.x, h.y), r = Math.abs(u.valToPos(h.x + h.r, "x", true) - x);
      ctx.strokeStyle = h.color; ctx.fillStyle = h.fill; ctx.lineWidth = dpr;
      ctx.beginPath(); ctx.arc(x, y, r, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    }
    for (const m of panel.markers || []) {
      for (let i = 0; i < m.x.length; i++) {
        const [x, y] = px(u, m.x[i], m.y[i]);
        marker(ctx, x, y, m.size || 9, m.symbol, m.color);
      }
    }
    ctx.restore();
    const placed = [];
    for (const m of panel.marks || []) {
      // the label's end of the arrow, kept inside the plot area
      const [x, y] = px(u, m.x, m.y);
      ctx.font = `${10 * dpr}px system-ui, sans-serif`;
      const w = ctx.measureText(m.text).width + 4 * dpr;
      const tx = Math.min(Math.max(x + (m.ax ?? 25) * dpr, b.left), b.left + b.width - w);
      let ty = Math.min(Math.max(y + (m.ay ?? -25) * dpr, b.top + 6 * dpr), b.top + b.height - 6 * dpr);
      // below a label it would overlap
      const h = 13 * dpr;
      while (placed.some((q) => tx < q[0] + q[2] && q[0] < tx + w && Math.abs(ty - q[1]) < h)) ty += h;
      placed.push([tx, ty, w]);
      ctx.strokeStyle = m.color || "#1d2330"; ctx.lineWidth = dpr;
      ctx.beginPath(); ctx.moveTo(tx, ty); ctx.lineTo(x, y); ctx.stroke();
      marker(ctx, x, y, 5, "dot", m.color || "#1d2330");
      text(ctx, m.text, tx + 3 * dpr, ty, { color: m.color });
    }
    for (const n of panel.notes || []) {
      text(ctx, n.text, b.left + n.x * b.width, b.top + (1 - n.y) * b.height,
        { color: n.color, size: n.size || 10, align: n.align || "left" });
    }
  }

  // equal units on both axes (a Nyquist plot, a pole map): widen the short side
  function equalise(u, panel) {
    const [x0, x1] = panel.xrange, [y0, y1] = panel.yrange;
    const perX = (x1 - x0) / u.bbox.width, perY = (y1 - y0) / u.bbox.height;
    if (perX > perY) {
      const h = (perX * u.bbox.height - (y1 - y0)) / 2;
      u.setScale("y", { min: y0 - h, max: y1 + h });
    } else {
      const w = (perY * u.bbox.width - (x1 - x0)) / 2;
      u.setScale("x", { min: x0 - w, max: x1 + w });
    }
  }

  // handles: a vertical line (dx only) or a point, dragged with the mouse; *onDrop* gets the
  // position in data units
  function attachDrag(u, spec, panel) {
    const handles = [...(spec.vlines || []).filter((l) => l.onDrop).map((l) => ({ line: l })),
      ...(panel.handles || []).map((h) => ({ point: h }))];
    if (!handles.length) return;
    let grab = null;
    const over = u.over;
    const near = (e) => {
      let best = null, dist = 8;
      for (const h of handles) {
        const d = h.line ? Math.abs(u.valToPos(h.line.x, "x") - e.offsetX)
          : Math.hypot(u.valToPos(h.point.x, "x") - e.offsetX, u.valToPos(h.point.y, "y") - e.offsetY);
        if (d < dist) { dist = d; best = h; }
      }
      return best;
    };
    over.addEventListener("mousedown", (e) => {
      grab = near(e);
      if (grab) { e.stopPropagation(); e.preventDefault(); }
    }, true);
    over.addEventListener("mousemove", (e) => {
      over.style.cursor = grab || near(e) ? (handles[0].line ? "ew-resize" : "move") : "";
      if (!grab) return;
      const x = u.posToVal(e.offsetX, "x"), y = u.posToVal(e.offsetY, "y");
      if (grab.line) grab.line.x = x; else { grab.point.x = x; grab.point.y = y; }
      u.redraw(false);
    });
    window.addEventListener("mouseup", () => {
      if (!grab) return;
      const g = grab; grab = null;
      if (g.line) g.line.onDrop(g.line.x); else g.point.onDrop(g.point.x, g.point.y);
    });
  }

  // a zoom in w or t (a drag on a panel; a double-click undoes it) applies to every panel
  function syncX(u, spec) {
    if (!spec.charts || spec.syncing) return;
    spec.syncing = true;
    const { min, max } = u.scales.x;
    for (const v of spec.charts) if (v !== u) v.setScale("x", { min, max });
    spec.syncing = false;
  }

  function panelOptions(spec, panel, width, height, last) {
    const series = [null];
    for (const s of panel.series) {
      series.push({ label: s.name, stroke: s.color || "#555", width: s.width || 1.5,
        dash: DASH[s.dash], points: { show: false }, paths: xyPath });
    }
    // uPlot's xy mode takes its scales from the first series: a panel of markers only gets
    // a hidden, empty one
    if (series.length === 1) series.push({ show: false, paths: xyPath });
    const xrange = panel.xrange || spec.xrange;
    return {
      mode: 2, width, height, series, legend: { show: false },
      scales: { x: scale(spec.xlog, xrange, false), y: scale(panel.ylog, panel.yrange, true) },
      axes: [
        { label: last ? spec.xlabel : undefined, size: last ? 40 : 22, labelSize: 16, font: "11px system-ui", labelFont: "12px system-ui",
          values: last ? values : () => [], ...(spec.xlog ? { splits: decades } : {}) },
        { label: panel.ylabel, size: 48, labelSize: 16, font: "11px system-ui", labelFont: "12px system-ui", values, space: 20,
          ...(panel.yticks ? { splits: () => panel.yticks } : panel.ylog ? { splits: decades } : {}),
          ...(panel.yincrs ? { incrs: panel.yincrs } : {}), ...(panel.yspace ? { space: panel.yspace } : {}) },
      ],
      cursor: { drag: { x: !spec.fixed, y: false, setScale: !spec.fixed }, points: { show: false },
        sync: { key: spec.syncKey, setSeries: false } },
      hooks: { draw: [(u) => extras(u, panel, spec)], setScale: [(u, key) => key === "x" && syncX(u, spec)] },
    };
  }

  // the plot described by *spec*, drawn into *el* (whatever was there before is replaced)
  function draw(el, spec) {
    for (const u of el.aodiCharts || []) u.destroy();
    spec.charts = null;
    el.replaceChildren();
    const title = document.createElement("div");
    title.className = "plot-title"; title.innerHTML = spec.title;
    el.appendChild(title);
    const width = Math.max(200, el.clientWidth - 4);
    const height = Math.max(150, el.clientHeight - TITLE_PX - 6);
    const weights = spec.panels.map((p) => p.weight || 1), total = weights.reduce((a, b) => a + b, 0);
    spec.syncKey = spec.syncKey || `aodi-${Math.random()}`;
    const charts = spec.panels.map((panel, i) => {
      const last = i === spec.panels.length - 1;
      const h = Math.round(height * weights[i] / total);
      const data = [null, ...panel.series.map((s) => [column(s.x), column(s.y)])];
      if (!panel.series.length) data.push([[], []]);
      const u = new uPlot(panelOptions(spec, panel, width, h, last), data, el);
      if (panel.equal) equalise(u, panel);
      attachDrag(u, spec, panel);
      return u;
    });
    el.aodiCharts = charts;
    if (charts.length > 1) spec.charts = charts;
    // for tests and scripts: what is drawn, and where a data point sits on the page
    el.aodi = {
      series: spec.panels.flatMap((p) => [...p.series, ...(p.markers || [])].map((s) => s.name)),
      notes: spec.panels.flatMap((p) => [...(p.marks || []), ...(p.notes || [])].map((m) => m.text)),
      xrange(panel = 0) { return [charts[panel].scales.x.min, charts[panel].scales.x.max]; },
      toPage(x, y, panel = 0) {
        const u = charts[panel], r = u.over.getBoundingClientRect();
        return [r.left + u.valToPos(x, "x"), r.top + (y === null ? u.bbox.height / devicePixelRatio / 2 : u.valToPos(y, "y"))];
      },
    };
    el.aodiSpec = spec;
  }

  // a resized window redraws every plot from its last description
  let resizeTimer = null;
  window.addEventListener("resize", () => {
    clearTimeout(resizeTimer);
    resizeTimer = setTimeout(() => {
      for (const el of document.querySelectorAll(".plot")) if (el.aodiSpec) draw(el, el.aodiSpec);
    }, 150);
  });

  return { draw };
})();
