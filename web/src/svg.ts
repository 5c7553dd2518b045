// SVG export of a plot and of a heatmap: vector files for papers and slides, built from the same
// data and the same axis ranges as the canvas (pure functions; the DOM only downloads the text).
import { fmt } from './dom';
import type { Aligned, Heat } from './shape';

export interface SvgSeries {
  label: string;
  color: string;
  width?: number;
  dash?: number[];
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
}

export function escapeXml(s: string): string {
  return s.replace(/[<>&"']/g, (c) => ({ '<': '&lt;', '>': '&gt;', '&': '&amp;', '"': '&quot;', "'": '&apos;' })[c]!);
}

// About `count` round ticks (1, 2 or 5 × 10^k apart) inside [min, max].
export function niceTicks(min: number, max: number, count = 6): number[] {
  if (!(max > min) || !Number.isFinite(min) || !Number.isFinite(max)) return Number.isFinite(min) ? [min] : [];
  const raw = (max - min) / Math.max(1, count);
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw)!;
  const out: number[] = [];
  for (let v = Math.ceil(min / step) * step; v <= max + step * 1e-9; v += step)
    out.push(Math.abs(v) < step * 1e-9 ? 0 : Number(v.toPrecision(12)));
  return out;
}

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

// Where a reference line's label starts: after the labels already drawn within `near` of its
// row (so labels of close lines sit side by side), else at `start`.
export function labelX(
  drawn: { y: number; end: number }[],
  y: number,
  near: number,
  start: number,
  gap: number,
): number {
  return drawn.filter((d) => Math.abs(d.y - y) < near).reduce((x, d) => Math.max(x, d.end + gap), start);
}

export function plotSvg(p: SvgPlot): string {
  const W = p.width ?? 640,
    H = p.height ?? 320;
  const left = 78,
    right = 16,
    top = 30,
    bottom = 62;
  const pw = W - left - right,
    ph = H - top - bottom;
  const [x0, x1] = p.x,
    [y0, y1] = p.y;
  const sx = (x: number) => left + ((x - x0) / (x1 - x0 || 1)) * pw;
  const sy = (y: number) => top + ph - ((y - y0) / (y1 - y0 || 1)) * ph;
  const parts: string[] = [];
  parts.push(
    `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="sans-serif" font-size="11">`,
  );
  parts.push(`<title>${escapeXml(p.title)}</title><rect width="${W}" height="${H}" fill="#fff"/>`);
  parts.push(`<text x="${left}" y="18" font-size="14" font-weight="bold" fill="#24292f">${escapeXml(p.title)}</text>`);
  // Grid, ticks and axis labels.
  const grid: string[] = [];
  for (const t of niceTicks(x0, x1)) {
    grid.push(`<line x1="${num(sx(t))}" y1="${top}" x2="${num(sx(t))}" y2="${top + ph}" stroke="#eaeef2"/>`);
    grid.push(
      `<text x="${num(sx(t))}" y="${top + ph + 14}" text-anchor="middle" fill="#24292f">${escapeXml(fmt(t))}</text>`,
    );
  }
  for (const t of niceTicks(y0, y1)) {
    grid.push(`<line x1="${left}" y1="${num(sy(t))}" x2="${left + pw}" y2="${num(sy(t))}" stroke="#eaeef2"/>`);
    grid.push(
      `<text x="${left - 6}" y="${num(sy(t) + 4)}" text-anchor="end" fill="#24292f">${escapeXml(fmt(t))}</text>`,
    );
  }
  parts.push(`<g class="grid">${grid.join('')}</g>`);
  parts.push(`<rect x="${left}" y="${top}" width="${pw}" height="${ph}" fill="none" stroke="#24292f"/>`);
  parts.push(
    `<text class="x-label" x="${left + pw / 2}" y="${top + ph + 32}" text-anchor="middle" font-size="12" fill="#24292f">${escapeXml(p.xLabel)}</text>`,
  );
  parts.push(
    `<text class="y-label" transform="translate(14 ${top + ph / 2}) rotate(-90)" text-anchor="middle" font-size="12" fill="#24292f">${escapeXml(p.yLabel)}</text>`,
  );
  // Series, clipped to the plot area; a gap (null) starts a new subpath.
  parts.push(
    `<clipPath id="area"><rect x="${left}" y="${top}" width="${pw}" height="${ph}"/></clipPath><g clip-path="url(#area)">`,
  );
  p.series.forEach((s, i) => {
    const samples = decimate(p.data[0], p.data[i + 1] ?? [], x0, x1, pw);
    if (s.width === 0) {
      // a points-only series (the disks along a backbone)
      const dots = samples
        .filter(([, y]) => y !== null)
        .map(([x, y]) => `<circle cx="${num(sx(x))}" cy="${num(sy(y as number))}" r="2.5"/>`);
      parts.push(
        `<g class="series" data-label="${escapeXml(s.label)}" fill="${escapeXml(s.color)}">${dots.join('')}</g>`,
      );
      return;
    }
    let d = '',
      pen = false;
    for (const [x, y] of samples) {
      if (y === null) {
        pen = false;
        continue;
      }
      d += `${pen ? 'L' : 'M'}${num(sx(x))} ${num(sy(y))}`;
      pen = true;
    }
    const dash = s.dash?.length ? ` stroke-dasharray="${s.dash.join(' ')}"` : '';
    parts.push(
      `<path class="series" data-label="${escapeXml(s.label)}" d="${d}" fill="none" stroke="${escapeXml(s.color)}" stroke-width="${s.width ?? 1.5}"${dash}/>`,
    );
  });
  const labels: { y: number; end: number }[] = [];
  for (const l of p.hlines ?? []) {
    if (l.value < y0 || l.value > y1) continue;
    const y = num(sy(l.value));
    const lx = labelX(labels, sy(l.value), 14, left + 6, 12);
    labels.push({ y: sy(l.value), end: lx + textWidthEstimate(l.label) });
    parts.push(
      `<g class="hline"><line x1="${left}" y1="${y}" x2="${left + pw}" y2="${y}" stroke="${escapeXml(l.color)}" stroke-width="2" stroke-dasharray="8 4"/>` +
        `<text x="${num(lx)}" y="${num(sy(l.value) - 4)}" fill="${escapeXml(l.color)}" font-size="12">${escapeXml(l.label)}</text></g>`,
    );
  }
  for (const m of p.markers ?? []) {
    parts.push(
      `<g class="marker"><circle cx="${num(sx(m.x))}" cy="${num(sy(m.y))}" r="5" fill="${escapeXml(m.color)}"/>` +
        `<text x="${num(sx(m.x) + 8)}" y="${num(sy(m.y) + 16)}" fill="${escapeXml(m.color)}" font-size="12">${escapeXml(m.label)}</text></g>`,
    );
  }
  parts.push('</g>');
  // Legend under the axis label.
  let lx = left;
  const legend: string[] = [];
  for (const s of p.series) {
    legend.push(
      `<rect x="${lx}" y="${H - 14}" width="14" height="4" fill="${escapeXml(s.color)}"/><text x="${lx + 18}" y="${H - 9}" fill="#24292f">${escapeXml(s.label)}</text>`,
    );
    lx += 40 + textWidthEstimate(s.label);
  }
  parts.push(`<g class="legend">${legend.join('')}</g></svg>`);
  return parts.join('\n');
}

// Cell size and margins of a heatmap, shared by the canvas (heatmap.ts) and the SVG export.
export function heatmapLayout(heat: Heat) {
  const cw = Math.max(24, Math.min(80, Math.floor(560 / Math.max(1, heat.xs.length))));
  const ch = Math.max(18, Math.min(48, Math.floor(320 / Math.max(1, heat.ys.length))));
  const left = 110,
    top = 16,
    bottom = 56,
    legendH = 28;
  return {
    cw,
    ch,
    left,
    top,
    bottom,
    legendH,
    W: left + cw * heat.xs.length + 20,
    H: top + ch * heat.ys.length + bottom + legendH,
  };
}

export function heatmapSvg(
  heat: Heat,
  xLabel: string,
  yLabel: string,
  vLabel: string,
  color: (v: number) => string,
): string {
  const { cw, ch, left, top, W, H } = heatmapLayout(heat);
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
    `<text class="x-label" x="${left + (cw * heat.xs.length) / 2}" y="${top + heat.ys.length * ch + 34}" text-anchor="middle" font-size="12">${escapeXml(xLabel)}</text>`,
  );
  parts.push(
    `<text class="y-label" transform="translate(12 ${top + (heat.ys.length * ch) / 2}) rotate(-90)" text-anchor="middle" font-size="12">${escapeXml(yLabel)}</text>`,
  );
  if (heat.categories) {
    let x = left;
    heat.categories.forEach((c, i) => {
      parts.push(
        `<rect x="${x}" y="${H - 20}" width="14" height="14" fill="${escapeXml(color(i))}"/><text x="${x + 18}" y="${H - 9}">${escapeXml(c)}</text>`,
      );
      x += 36 + textWidthEstimate(c);
    });
  } else {
    parts.push(`<text x="${left + 54}" y="${H - 9}" text-anchor="end">${escapeXml(fmt(heat.min))}</text>`);
    for (let i = 0; i < 50; ++i) {
      parts.push(
        `<rect x="${left + 60 + i * 4}" y="${H - 20}" width="4" height="14" fill="${escapeXml(color(heat.min + ((heat.max - heat.min) * i) / 49))}"/>`,
      );
    }
    parts.push(`<text x="${left + 268}" y="${H - 9}">${escapeXml(`${fmt(heat.max)}  ${vLabel}`)}</text>`);
  }
  parts.push('</svg>');
  return parts.join('\n');
}
