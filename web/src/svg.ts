// SVG export of a plot and of a heatmap: vector files for papers and slides, built from the same
// data and the same axis ranges as the canvas (pure functions; the DOM only downloads the text).
import { fmt } from './dom';
import type { Aligned, Heat, HeatOverlay } from './shape';
import { cellPosition } from './shape';
import { logTicks, niceTicks, tickCount, tickLabels } from './axis';

export interface SvgSeries {
  label: string;
  color: string;
  width?: number;
  dash?: number[];
  size?: number; // radius of a points-only series' dots
}
export interface SvgPlot {
  title: string;
  xLabel: string;
  yLabel: string;
  series: SvgSeries[];
  data: Aligned;
  x: [number, number]; // the axis ranges the canvas shows
  y: [number, number];
  hlines?: { value: number; label: string; color: string }[];
  markers?: { x: number; y: number; label: string; color: string }[];
  width?: number;
  height?: number;
  xLog?: boolean;
  yLog?: boolean;
  equal?: boolean; // one unit as long on both axes (a boom's shape)
  regions?: Region[]; // shaded rectangles under the data (a feasible region)
}
// A shaded rectangle in data coordinates.
export interface Region {
  x0: number;
  x1: number;
  y0: number;
  y1: number;
  color: string;
  kind?: string; // what it shades (feasible, infeasible): the SVG rect's class
}

export function escapeXml(s: string): string {
  return s.replace(/[<>&"']/g, (c) => ({ '<': '&lt;', '>': '&gt;', '&': '&amp;', '"': '&quot;', "'": '&apos;' })[c]!);
}

export { niceTicks } from './axis';

// Keeps, per pixel column, the first, lowest, highest and last sample (in x order), so a 10^5-
// sample trace becomes a few thousand points that draw the same picture; gaps (null) are kept.
export function decimate(
  xs: number[],
  ys: (number | null)[],
  x0: number,
  x1: number,
  columns: number,
): [number, number | null][] {
  const out: [number, number | null][] = [];
  if (xs.length <= 4 * columns) return xs.map((x, i) => [x, ys[i] ?? null]);
  const span = x1 - x0 || 1;
  let col = NaN,
    first = -1,
    lo = -1,
    hi = -1,
    last = -1;
  const flush = () => {
    if (first < 0) return;
    for (const i of [...new Set([first, lo, hi, last])].sort((a, b) => a - b)) out.push([xs[i], ys[i] as number]);
    first = lo = hi = last = -1;
  };
  for (let i = 0; i < xs.length; ++i) {
    const y = ys[i];
    if (y === null || y === undefined || !Number.isFinite(y)) {
      flush();
      out.push([xs[i], null]);
      continue;
    }
    const c = Math.floor(((xs[i] - x0) / span) * columns);
    if (c !== col) {
      flush();
      col = c;
    }
    if (first < 0) first = lo = hi = i;
    if (y < (ys[lo] as number)) lo = i;
    if (y > (ys[hi] as number)) hi = i;
    last = i;
  }
  flush();
  return out;
}

const num = (v: number) => (Math.round(v * 100) / 100).toString();

// Width (px) of `text` at the 11–12 px sans-serif the SVG files use, estimated: a file has no
// canvas to measure with, and 6.5 px per character is the mean advance of that font there.
export function textWidthEstimate(text: string): number {
  return 6.5 * text.length;
}

// A text's box: `x` its left edge, `y` its baseline, `size` its font size (px).
export interface Box {
  x: number;
  y: number;
  w: number;
  h: number;
}
export function textBox(x: number, baseline: number, width: number, size: number): Box {
  return { x, y: baseline - size, w: width, h: size * 1.3 };
}
export function overlaps(a: Box, b: Box, pad = 1): boolean {
  return a.x < b.x + b.w + pad && b.x < a.x + a.w + pad && a.y < b.y + b.h + pad && b.y < a.y + a.h + pad;
}
const inside = (a: Box, b: Box) => a.x >= b.x && a.y >= b.y && a.x + a.w <= b.x + b.w && a.y + a.h <= b.y + b.h;

// A drawn curve in pixels, [x0, y0, x1, y1, ...]: what a label must not sit on.
export type Polyline = number[];
// Whether the segment (x0, y0)–(x1, y1) passes through box `b` (Liang–Barsky clipping).
export function segmentHitsBox(x0: number, y0: number, x1: number, y1: number, b: Box): boolean {
  const dx = x1 - x0,
    dy = y1 - y0;
  let t0 = 0,
    t1 = 1;
  const edges: [number, number][] = [
    [-dx, x0 - b.x],
    [dx, b.x + b.w - x0],
    [-dy, y0 - b.y],
    [dy, b.y + b.h - y0],
  ];
  for (const [pp, q] of edges) {
    if (pp === 0) {
      if (q < 0) return false;
      continue;
    }
    const t = q / pp;
    if (pp < 0) t0 = Math.max(t0, t);
    else t1 = Math.min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}
export function hitsCurve(b: Box, curves: Polyline[]): boolean {
  for (const c of curves)
    for (let i = 0; i + 3 < c.length; i += 2) {
      const [x0, y0, x1, y1] = [c[i], c[i + 1], c[i + 2], c[i + 3]];
      if (Math.max(x0, x1) < b.x || Math.min(x0, x1) > b.x + b.w) continue;
      if (Math.max(y0, y1) < b.y || Math.min(y0, y1) > b.y + b.h) continue;
      if (segmentHitsBox(x0, y0, x1, y1, b)) return true;
    }
  return false;
}
// The first candidate box inside `bounds` that overlaps nothing already taken and no curve (and
// takes it), or null when none fits.
export function placeLabel(taken: Box[], candidates: Box[], bounds: Box, curves: Polyline[] = []): Box | null {
  const ok = candidates.find((c) => inside(c, bounds) && !taken.some((t) => overlaps(c, t)) && !hitsCurve(c, curves));
  if (ok) taken.push(ok);
  return ok ?? null;
}

// Where a reference line's label may go, best first: the left end, the right end, the middle,
// then every tenth of the width, above the line and then below it. `y` is the line's row.
export function hlineCandidates(left: number, width: number, y: number, w: number, gap = 4): [number, number][] {
  const xs = [left + 6, left + width - w - 6, left + (width - w) / 2];
  for (let k = 1; k < 10; ++k) xs.push(left + 6 + (k * (width - w - 12)) / 10);
  return [
    ...xs.map((x): [number, number] => [x, y - gap]),
    ...xs.map((x): [number, number] => [x, y + 15 * (gap / 4)]),
  ];
}
// Where a marker's label may go, best first: beside the dot, then further out above and below
// (a label moved away from its dot gets a leader line). `d` is the px unit (devicePixelRatio).
export function markerCandidates(x: number, y: number, w: number, d = 1): [number, number][] {
  const out: [number, number][] = [];
  for (const dy of [18, -8, 34, -24, 50, -40, 70, -60, 95, -85, 125, -115])
    for (const dx of [8, -8 - w / d, 40, -40 - w / d]) out.push([x + dx * d, y + dy * d]);
  return out;
}
// A leader from the dot at (x, y) to the nearest point of the label's box, when the box is not beside it.
export function leader(x: number, y: number, b: Box, near: number): [number, number, number, number] | null {
  const cx = Math.min(Math.max(x, b.x), b.x + b.w),
    cy = Math.min(Math.max(y, b.y), b.y + b.h);
  return Math.hypot(cx - x, cy - y) > near ? [x, y, cx, cy] : null;
}

// Width of `text` at `size` px: measured where a canvas exists (the browser, whose sans-serif
// the SVG then uses), estimated elsewhere (0.6 em per character).
export type Measure = (text: string, size: number) => number;
export const estimate: Measure = (text, size) => 0.6 * size * text.length;

// Equal scaling: the ranges widened about their centres so one unit is as long on both axes.
export function equalRanges(
  x: [number, number],
  y: [number, number],
  pw: number,
  ph: number,
): { x: [number, number]; y: [number, number] } {
  const ux = (x[1] - x[0] || 1) / pw,
    uy = (y[1] - y[0] || 1) / ph;
  const u = Math.max(ux, uy);
  const widen = (r: [number, number], px: number): [number, number] => {
    const c = (r[0] + r[1]) / 2;
    return [c - (u * px) / 2, c + (u * px) / 2];
  };
  return { x: widen(x, pw), y: widen(y, ph) };
}

// Ticks and their labels along one axis, thinned until neighbouring labels are `gap` px apart.
function axisTicks(
  r: [number, number],
  log: boolean,
  px: number,
  horizontal: boolean,
  pos: (v: number) => number,
  width: (s: string) => number,
): { ticks: number[]; labels: string[] } {
  for (let count = tickCount(px, horizontal); count >= 1; --count) {
    const ticks = log ? logTicks(r[0], r[1]) : niceTicks(r[0], r[1], count);
    const labels = tickLabels(ticks, log);
    const fits = ticks.every((t, i) => {
      if (i === 0) return true;
      const room = Math.abs(pos(t) - pos(ticks[i - 1]));
      return horizontal ? room >= (width(labels[i]) + width(labels[i - 1])) / 2 + 8 : room >= 16;
    });
    if (fits || log) return { ticks, labels };
  }
  return { ticks: [], labels: [] };
}

export function plotSvg(p: SvgPlot, measure: Measure = estimate): string {
  const W = p.width ?? 640;
  const top = 30,
    right = 16;
  const ph = (p.height ?? 320) - 92;
  const xlog = !!p.xLog,
    ylog = !!p.yLog;
  const tx = (v: number) => (xlog ? Math.log10(v) : v),
    ty = (v: number) => (ylog ? Math.log10(v) : v);
  // y tick labels first: their width sets the left margin.
  const yr: [number, number] = [ty(p.y[0]), ty(p.y[1])];
  const syRaw = (y: number) => top + ph - ((ty(y) - yr[0]) / (yr[1] - yr[0] || 1)) * ph;
  const yt = axisTicks(p.y, ylog, ph, false, syRaw, (s) => measure(s, 11));
  const left = Math.ceil(Math.max(60, 30 + Math.max(0, ...yt.labels.map((l) => measure(l, 11)))));
  const pw = W - left - right;
  let [x0, x1] = p.x,
    [y0, y1] = p.y;
  if (p.equal && !xlog && !ylog) {
    const e = equalRanges([x0, x1], [y0, y1], pw, ph);
    [x0, x1] = e.x;
    [y0, y1] = e.y;
  }
  const xr: [number, number] = [tx(x0), tx(x1)];
  const yr2: [number, number] = [ty(y0), ty(y1)];
  const sx = (x: number) => left + ((tx(x) - xr[0]) / (xr[1] - xr[0] || 1)) * pw;
  const sy = (y: number) => top + ph - ((ty(y) - yr2[0]) / (yr2[1] - yr2[0] || 1)) * ph;
  const xt = axisTicks([x0, x1], xlog, pw, true, sx, (s) => measure(s, 11));
  const ytk = p.equal ? axisTicks([y0, y1], ylog, ph, false, sy, (s) => measure(s, 11)) : yt;
  const area: Box = { x: left, y: top, w: pw, h: ph };
  const taken: Box[] = [];
  const notes: { text: string; color: string }[] = [];
  const body: string[] = [];
  // Series, clipped to the plot area; a gap (null) starts a new subpath.
  body.push(
    `<clipPath id="area"><rect x="${left}" y="${top}" width="${pw}" height="${ph}"/></clipPath><g clip-path="url(#area)">`,
  );
  const visible = (x: number, y: number) => Number.isFinite(sx(x)) && Number.isFinite(sy(y));
  for (const r of p.regions ?? []) {
    const [a, b] = [sx(r.x0), sx(r.x1)].sort((u, v) => u - v),
      [c, d] = [sy(r.y0), sy(r.y1)].sort((u, v) => u - v);
    if ([a, b, c, d].every(Number.isFinite))
      body.push(
        `<rect class="region${r.kind ? ` ${escapeXml(r.kind)}` : ''}" x="${num(a)}" y="${num(c)}" width="${num(b - a)}" height="${num(d - c)}" fill="${escapeXml(r.color)}"/>`,
      );
  }
  // The curves as drawn, in px: labels are placed off them.
  const curves: Polyline[] = [];
  p.series.forEach((s, i) => {
    const samples = decimate(p.data[0], p.data[i + 1] ?? [], x0, x1, pw).map(([x, y]): [number, number | null] => [
      x,
      y !== null && visible(x, y) ? y : null,
    ]);
    if (s.width === 0) {
      // a points-only series (the disks along a backbone, measured set points)
      const shown = samples.filter(([, y]) => y !== null);
      const rad = s.size ?? 3.5;
      for (const [x, y] of shown) {
        const [cx, cy] = [sx(x), sy(y as number)];
        curves.push([cx - rad, cy - rad, cx + rad, cy + rad, cx - rad, cy + rad, cx + rad, cy - rad]);
      }
      const dots = shown.map(([x, y]) => `<circle cx="${num(sx(x))}" cy="${num(sy(y as number))}" r="${rad}"/>`);
      body.push(
        `<g class="series" data-label="${escapeXml(s.label)}" fill="${escapeXml(s.color)}">${dots.join('')}</g>`,
      );
      return;
    }
    let d = '',
      pen = false,
      line: Polyline = [];
    for (const [x, y] of samples) {
      if (y === null) {
        pen = false;
        if (line.length) curves.push(line);
        line = [];
        continue;
      }
      d += `${pen ? 'L' : 'M'}${num(sx(x))} ${num(sy(y))}`;
      line.push(sx(x), sy(y));
      pen = true;
    }
    if (line.length) curves.push(line);
    const dash = s.dash?.length ? ` stroke-dasharray="${s.dash.join(' ')}"` : '';
    body.push(
      `<path class="series" data-label="${escapeXml(s.label)}" d="${d}" fill="none" stroke="${escapeXml(s.color)}" stroke-width="${s.width ?? 1.5}"${dash}/>`,
    );
  });
  const lines: string[] = [];
  for (const l of p.hlines ?? []) {
    if (!(l.value >= Math.min(y0, y1) && l.value <= Math.max(y0, y1))) continue;
    const y = sy(l.value);
    lines.push(
      `<line x1="${left}" y1="${num(y)}" x2="${left + pw}" y2="${num(y)}" stroke="${escapeXml(l.color)}" stroke-width="2" stroke-dasharray="8 4"/>`,
    );
  }
  for (const m of p.markers ?? []) {
    if (!visible(m.x, m.y)) continue;
    taken.push({ x: sx(m.x) - 5, y: sy(m.y) - 5, w: 10, h: 10 });
  }
  const labelled: string[] = [];
  const placeText = (text: string, color: string, cands: [number, number][], dot?: [number, number]) => {
    const w = measure(text, 12);
    const box = placeLabel(
      taken,
      cands.map(([x, b]) => textBox(x, b, w, 12)),
      area,
      curves,
    );
    if (!box) notes.push({ text, color });
    else {
      labelled.push(
        `<text x="${num(box.x)}" y="${num(box.y + 12)}" fill="${escapeXml(color)}" font-size="12">${escapeXml(text)}</text>`,
      );
      if (dot) {
        const l = leader(dot[0], dot[1], box, 22);
        if (l)
          labelled.push(
            `<line class="leader" x1="${num(l[0])}" y1="${num(l[1])}" x2="${num(l[2])}" y2="${num(l[3])}" stroke="${escapeXml(color)}" stroke-width="1"/>`,
          );
      }
    }
  };
  for (const l of p.hlines ?? []) {
    if (!(l.value >= Math.min(y0, y1) && l.value <= Math.max(y0, y1))) continue;
    placeText(l.label, l.color, hlineCandidates(left, pw, sy(l.value), measure(l.label, 12)));
  }
  const dots: string[] = [];
  for (const m of p.markers ?? []) {
    if (!visible(m.x, m.y)) continue;
    const x = sx(m.x),
      y = sy(m.y);
    dots.push(`<circle cx="${num(x)}" cy="${num(y)}" r="5" fill="${escapeXml(m.color)}"/>`);
    if (!m.label) continue;
    placeText(m.label, m.color, markerCandidates(x, y, measure(m.label, 12)), [x, y]);
  }
  body.push(`<g class="hline">${lines.join('')}</g>`, `<g class="marker">${dots.join('')}</g>`, '</g>');
  body.push(`<g class="labels">${labelled.join('')}</g>`);
  // Legend under the axis label, wrapped to the width; then the labels that found no room.
  const legend: string[] = [];
  let lx = left,
    row = 0;
  const legendTop = top + ph + 52;
  for (const s of p.series) {
    const w = 18 + measure(s.label, 11);
    if (lx > left && lx + w > W - right) {
      lx = left;
      row += 1;
    }
    const base = legendTop + row * 16;
    legend.push(
      `<rect x="${num(lx)}" y="${base - 5}" width="14" height="4" fill="${escapeXml(s.color)}"/><text x="${num(lx + 18)}" y="${base}" fill="#24292f">${escapeXml(s.label)}</text>`,
    );
    lx += w + 22;
  }
  notes.forEach((n, i) =>
    legend.push(
      `<text class="note" x="${left}" y="${legendTop + (row + 1 + i) * 16}" fill="${escapeXml(n.color)}">— ${escapeXml(n.text)}</text>`,
    ),
  );
  const H = legendTop + (row + notes.length) * 16 + 10;
  const grid: string[] = [];
  xt.ticks.forEach((t, i) => {
    const x = num(sx(t));
    grid.push(
      `<g class="tick x" data-value="${t}"><line x1="${x}" y1="${top}" x2="${x}" y2="${top + ph}" stroke="#eaeef2"/>` +
        `<text x="${x}" y="${top + ph + 15}" text-anchor="middle" fill="#24292f">${escapeXml(xt.labels[i])}</text></g>`,
    );
  });
  ytk.ticks.forEach((t, i) => {
    const y = num(sy(t));
    grid.push(
      `<g class="tick y" data-value="${t}"><line x1="${left}" y1="${y}" x2="${left + pw}" y2="${y}" stroke="#eaeef2"/>` +
        `<text x="${left - 6}" y="${num(sy(t) + 4)}" text-anchor="end" fill="#24292f">${escapeXml(ytk.labels[i])}</text></g>`,
    );
  });
  const head = [
    `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="sans-serif" font-size="11"` +
      ` data-left="${left}" data-top="${top}" data-pw="${pw}" data-ph="${ph}" data-x0="${x0}" data-x1="${x1}" data-y0="${y0}" data-y1="${y1}"` +
      ` data-x-log="${xlog}" data-y-log="${ylog}">`,
    `<title>${escapeXml(p.title)}</title><rect width="${W}" height="${H}" fill="#fff"/>`,
    `<text class="title" x="${left}" y="18" font-size="14" font-weight="bold" fill="#24292f">${escapeXml(p.title)}</text>`,
    `<g class="grid">${grid.join('')}</g>`,
    `<rect x="${left}" y="${top}" width="${pw}" height="${ph}" fill="none" stroke="#24292f"/>`,
    `<text class="x-label" x="${left + pw / 2}" y="${top + ph + 34}" text-anchor="middle" font-size="12" fill="#24292f">${escapeXml(p.xLabel)}</text>`,
    `<text class="y-label" transform="translate(16 ${top + ph / 2}) rotate(-90)" text-anchor="middle" font-size="12" fill="#24292f">${escapeXml(p.yLabel)}</text>`,
  ];
  return [...head, ...body, `<g class="legend">${legend.join('')}</g></svg>`].join('\n');
}

// Cell size and margins of a heatmap, shared by the canvas (heatmap.ts) and the SVG export.
export function heatmapLayout(
  heat: Heat,
  xLabel = '',
  yLabel = '',
  vLabel = '',
  measure: Measure = estimate,
  overlay: HeatOverlay | null = null,
) {
  const cw = Math.max(24, Math.min(80, Math.floor(560 / Math.max(1, heat.xs.length))));
  // Rows tall enough for the rotated y label; a left margin for the widest y value.
  const ch = Math.max(
    18,
    Math.min(48, Math.floor(320 / Math.max(1, heat.ys.length))),
    Math.ceil((measure(yLabel, 12) + 12) / Math.max(1, heat.ys.length)),
  );
  const left = Math.ceil(Math.max(110, 34 + Math.max(0, ...heat.ys.map((y) => measure(fmt(y), 11))))),
    top = 16,
    bottom = 56,
    legendH = overlay ? 48 : 28;
  // Wide enough for the x label and the legend (the ramp and "max  value", or the categories).
  const legendW = heat.categories
    ? heat.categories.reduce((w, c) => w + 36 + measure(c, 11), 0)
    : 268 + measure(`${fmt(heat.max)}  ${vLabel}`, 11);
  const W = Math.ceil(
    Math.max(
      left + cw * heat.xs.length + 20,
      left + legendW + 12,
      left + measure(xLabel, 12) + 20,
      overlay ? left + 24 + measure(overlayLegend(overlay), 11) + 12 : 0,
    ),
  );
  return { cw, ch, left, top, bottom, legendH, W, H: top + ch * heat.ys.length + bottom + legendH };
}

// The overlay's legend line.
export const overlayLegend = (o: HeatOverlay) => `${o.label}: ● feasible, ○ infeasible, large: the answer`;

// The overlay's marks in heatmap px (cell centres at the axis values), those on the axes' range.
export function overlayMarks(
  heat: Heat,
  overlay: HeatOverlay | null,
  cw: number,
  ch: number,
  left: number,
  top: number,
): { x: number; y: number; kind: string }[] {
  const out: { x: number; y: number; kind: string }[] = [];
  for (const m of overlay?.marks ?? []) {
    const fx = cellPosition(heat.xs, m.x),
      fy = cellPosition(heat.ys, m.y);
    if (fx === null || fy === null) continue;
    out.push({ x: left + (fx + 0.5) * cw, y: top + (heat.ys.length - 1 - fy + 0.5) * ch, kind: m.kind });
  }
  // the answer last, on top
  return [...out.filter((m) => m.kind !== 'answer'), ...out.filter((m) => m.kind === 'answer')];
}
// How a mark is drawn: radius, fill, stroke, stroke width.
export function markStyle(kind: string): { r: number; fill: string; stroke: string; width: number } {
  if (kind === 'answer') return { r: 7, fill: '#ffd33d', stroke: '#24292f', width: 2.5 };
  if (kind === 'feasible') return { r: 3.5, fill: '#24292f', stroke: '#fff', width: 1 };
  return { r: 3.5, fill: '#fff', stroke: '#24292f', width: 1.5 };
}

export interface HeatAxes {
  xCategorical?: boolean; // an axis of names: its label carries no unit
  yCategorical?: boolean;
  overlay?: HeatOverlay | null;
}

export function heatmapSvg(
  heat: Heat,
  xLabel: string,
  yLabel: string,
  vLabel: string,
  color: (v: number) => string,
  measure: Measure = estimate,
  axes: HeatAxes = {},
): string {
  const overlay = axes.overlay ?? null;
  const { cw, ch, left, top, legendH, W, H } = heatmapLayout(heat, xLabel, yLabel, vLabel, measure, overlay);
  const ly = H - legendH + 8;
  const parts = [
    `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="sans-serif" font-size="11">`,
    `<title>${escapeXml(`${vLabel} over ${xLabel} and ${yLabel}`)}</title><rect width="${W}" height="${H}" fill="#fff"/>`,
  ];
  heat.ys.forEach((yv, yi) =>
    heat.xs.forEach((xv, xi) => {
      const v = heat.values[yi][xi];
      const label = v === null ? 'no value' : heat.categories ? heat.categories[v] : fmt(v);
      parts.push(
        `<rect class="cell" x="${left + xi * cw}" y="${top + (heat.ys.length - 1 - yi) * ch}" width="${cw - 1}" height="${ch - 1}" fill="${v === null ? '#d0d7de' : escapeXml(color(v))}"><title>${escapeXml(`${xLabel} ${fmt(xv)}, ${yLabel} ${fmt(yv)}: ${label}`)}</title></rect>`,
      );
    }),
  );
  heat.xs.forEach((x, i) =>
    parts.push(
      `<text x="${left + i * cw + cw / 2}" y="${top + heat.ys.length * ch + 14}" text-anchor="middle">${escapeXml(fmt(x))}</text>`,
    ),
  );
  heat.ys.forEach((y, i) =>
    parts.push(
      `<text x="${left - 6}" y="${top + (heat.ys.length - 1 - i) * ch + ch / 2 + 4}" text-anchor="end">${escapeXml(fmt(y))}</text>`,
    ),
  );
  parts.push(
    `<text class="x-label" x="${left + (cw * heat.xs.length) / 2}" y="${top + heat.ys.length * ch + 34}" text-anchor="middle" font-size="12" data-categorical="${!!axes.xCategorical}">${escapeXml(xLabel)}</text>`,
  );
  parts.push(
    `<text class="y-label" transform="translate(12 ${top + (heat.ys.length * ch) / 2}) rotate(-90)" text-anchor="middle" font-size="12" data-categorical="${!!axes.yCategorical}">${escapeXml(yLabel)}</text>`,
  );
  if (heat.categories) {
    let x = left;
    heat.categories.forEach((c, i) => {
      parts.push(
        `<rect x="${x}" y="${ly}" width="14" height="14" fill="${escapeXml(color(i))}"/><text x="${x + 18}" y="${ly + 11}">${escapeXml(c)}</text>`,
      );
      x += 36 + textWidthEstimate(c);
    });
  } else {
    parts.push(`<text x="${left + 54}" y="${ly + 11}" text-anchor="end">${escapeXml(fmt(heat.min))}</text>`);
    for (let i = 0; i < 50; ++i) {
      parts.push(
        `<rect x="${left + 60 + i * 4}" y="${ly}" width="4" height="14" fill="${escapeXml(color(heat.min + ((heat.max - heat.min) * i) / 49))}"/>`,
      );
    }
    parts.push(`<text x="${left + 268}" y="${ly + 11}">${escapeXml(`${fmt(heat.max)}  ${vLabel}`)}</text>`);
  }
  if (overlay) {
    const marks = overlayMarks(heat, overlay, cw, ch, left, top).map((m) => {
      const st = markStyle(m.kind);
      return `<circle class="mark ${m.kind}" cx="${num(m.x)}" cy="${num(m.y)}" r="${st.r}" fill="${st.fill}" stroke="${st.stroke}" stroke-width="${st.width}"/>`;
    });
    const st = markStyle('answer');
    parts.push(
      `<g class="overlay">${marks.join('')}</g>`,
      `<circle cx="${left + 7}" cy="${ly + 27}" r="${st.r - 2}" fill="${st.fill}" stroke="${st.stroke}" stroke-width="1.5"/><text x="${left + 24}" y="${ly + 31}">${escapeXml(overlayLegend(overlay))}</text>`,
    );
  }
  parts.push('</svg>');
  return parts.join('\n');
}
