// Shaping for a sampling sweep's statistics panel (pages/sweep_statistics.ts), DOM-free so it is
// unit-tested: a histogram with round bin edges, its outline with the threshold as aligned data
// for plot.ts, the convergence of the probability, the statistics document as CSV, and the
// Sobol' first/total bars with their intervals as SVG (drawn inline and exported as is).
import type { Aligned, Cell } from './shape';
import { toCsv } from './shape';
import { escapeXml, estimate, Measure } from './svg';
import { niceTicks, tickCount, tickLabels } from './axis';

export interface Histogram {
  edges: number[]; // counts.length + 1 round values, step apart
  counts: number[]; // values in [edges[i], edges[i + 1]); the maximum lies below the last edge
  step: number;
}

// The smallest of 1, 2, 5 × 10^k that is at least `raw` (> 0).
export function roundStep(raw: number): number {
  const mag = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((m) => Number((m * mag).toPrecision(12))).find((s) => s >= raw * (1 - 1e-12))!;
}

// Bins of the finite values with round edges (multiples of a 1, 2 or 5 × 10^k step), about
// √n of them (between 5 and `maxBins`); one bin around the value when all are equal.
export function histogram(values: (number | null)[], maxBins = 40): Histogram {
  const xs = values.filter((v): v is number => typeof v === 'number' && Number.isFinite(v));
  if (!xs.length) return { edges: [], counts: [], step: 0 };
  let lo = Infinity,
    hi = -Infinity;
  for (const v of xs) {
    lo = Math.min(lo, v);
    hi = Math.max(hi, v);
  }
  if (hi === lo) {
    const step = roundStep(Math.abs(lo) * 0.1 || 1);
    const e0 = Number((Math.floor(lo / step) * step).toPrecision(12));
    return { edges: [e0, Number((e0 + step).toPrecision(12))], counts: [xs.length], step };
  }
  const bins = Math.min(maxBins, Math.max(5, Math.ceil(Math.sqrt(xs.length))));
  const step = roundStep((hi - lo) / bins);
  const first = Math.floor(lo / step + 1e-9);
  const m = Math.max(1, Math.floor(hi / step + 1e-9) - first + 1);
  const edges = Array.from({ length: m + 1 }, (_, i) => Number(((first + i) * step).toPrecision(12)));
  const counts: number[] = new Array(m).fill(0);
  for (const v of xs) counts[Math.min(m - 1, Math.max(0, Math.floor((v - edges[0]) / step + 1e-9)))] += 1;
  return { edges, counts, step };
}

// The y range of a histogram's plot: from 0 to the first multiple of the tick step at or above
// the tallest bin, the step being the one niceTicks picks for about `ticks` ticks over that range
// (a 1, 2 or 5 × 10^k count, at least 1), so the top tick is at or above every bin.
export function histogramYRange(hist: Histogram, ticks: number): [number, number] {
  const tallest = Math.max(1, ...hist.counts);
  const step = Math.max(1, roundStep(tallest / Math.max(1, ticks)));
  return [0, Math.ceil(tallest / step - 1e-9) * step];
}

// The histogram's outline as a step line (x: each edge twice) and the threshold as a vertical
// segment from 0 to the tallest bin, for plot.ts: [x, outline, threshold]. A threshold more
// than the histogram's width beyond it is left out (it would squeeze the bins to a sliver).
export function histogramLines(hist: Histogram, threshold: number | null): { data: Aligned; thresholdDrawn: boolean } {
  const xs: number[] = [],
    outline: (number | null)[] = [],
    line: (number | null)[] = [];
  const push = (x: number, y: number | null, t: number | null) => {
    xs.push(x);
    outline.push(y);
    line.push(t);
  };
  const n = hist.counts.length;
  if (!n) return { data: [xs, outline, line], thresholdDrawn: false };
  const lo = hist.edges[0],
    hi = hist.edges[n];
  const draw = threshold !== null && Number.isFinite(threshold) && threshold >= 2 * lo - hi && threshold <= 2 * hi - lo;
  const top = Math.max(...hist.counts);
  let placed = !draw;
  const place = (y: number | null) => {
    push(threshold as number, y, 0);
    push(threshold as number, y, top);
    placed = true;
  };
  if (!placed && (threshold as number) < lo) place(null);
  push(lo, 0, null);
  for (let i = 0; i < n; ++i) {
    push(hist.edges[i], hist.counts[i], null);
    if (!placed && (threshold as number) < hist.edges[i + 1]) place(hist.counts[i]);
    push(hist.edges[i + 1], hist.counts[i], null);
  }
  if (!placed && (threshold as number) === hi) place(hist.counts[n - 1]);
  push(hi, 0, null);
  if (!placed) place(null);
  return { data: [xs, outline, line], thresholdDrawn: draw };
}

// A threshold to start from: the value 90 % of the way up the sorted values, to 2 significant digits.
export function defaultThreshold(values: (number | null)[]): number | null {
  const xs = values.filter((v): v is number => typeof v === 'number' && Number.isFinite(v)).sort((a, b) => a - b);
  if (!xs.length) return null;
  const v = xs[Math.min(xs.length - 1, Math.floor(0.9 * (xs.length - 1)))];
  return v === 0 ? 0 : Number(v.toPrecision(2));
}

// The parts of GET /v1/sweeps/{id}/statistics the panel reads (types.ts has the whole schema).
export interface SobolIndices {
  first: number;
  total: number;
  first_ci95: number[];
  total_ci95: number[];
}
export interface StatisticsDoc {
  column: string;
  count: number;
  missing: number;
  complete: boolean;
  mean: number | null;
  sd: number | null;
  quantiles: Record<string, number> | null;
  quantiles_ci95: Record<string, number[]> | null;
  exceedance?: {
    above?: number;
    below?: number;
    equals?: string;
    events: number;
    trials: number;
    probability: number | null;
    ci95: number[] | null;
    method: string;
    missing_counts_as: string;
  };
  convergence?: { columns: string[]; rows: number[][] };
  sobol?: Record<string, SobolIndices> | null;
  sobol_base_samples?: number;
}

// The convergence table as aligned data [samples, probability, ci_low, ci_high], by column name.
export function convergenceData(doc: StatisticsDoc): Aligned | null {
  const c = doc.convergence;
  if (!c || !c.rows.length) return null;
  const at = (name: string) => c.columns.indexOf(name);
  const [n, p, lo, hi] = ['samples', 'probability', 'ci_low', 'ci_high'].map(at);
  if ([n, p, lo, hi].some((i) => i < 0)) return null;
  const num = (v: unknown) => (typeof v === 'number' && Number.isFinite(v) ? v : null);
  return [
    c.rows.map((r) => r[n]),
    c.rows.map((r) => num(r[p])),
    c.rows.map((r) => num(r[lo])),
    c.rows.map((r) => num(r[hi])),
  ];
}

// The event as words: "tension > 95" (the caller adds the unit).
export function eventText(doc: StatisticsDoc): string | null {
  const e = doc.exceedance;
  if (!e) return null;
  if (e.above !== undefined) return `${doc.column} > ${e.above}`;
  if (e.below !== undefined) return `${doc.column} < ${e.below}`;
  if (e.equals !== undefined) return `${doc.column} = ${e.equals}`;
  return null;
}

// The whole document as one long table: statistic, parameter, value, ci95_low, ci95_high.
export function statisticsCsv(doc: StatisticsDoc): string {
  const rows: Cell[][] = [
    ['count', '', doc.count, null, null],
    ['missing', '', doc.missing, null, null],
    ['complete', '', doc.complete, null, null],
    ['mean', '', doc.mean, null, null],
    ['sd', '', doc.sd, null, null],
  ];
  for (const [p, v] of Object.entries(doc.quantiles ?? {})) {
    const ci = doc.quantiles_ci95?.[p];
    rows.push(['quantile', p, v, ci?.[0] ?? null, ci?.[1] ?? null]);
  }
  const e = doc.exceedance;
  if (e) {
    const what =
      e.above !== undefined ? `above ${e.above}` : e.below !== undefined ? `below ${e.below}` : `equals ${e.equals}`;
    rows.push([`probability (${e.method})`, what, e.probability, e.ci95?.[0] ?? null, e.ci95?.[1] ?? null]);
    rows.push(['events', what, e.events, null, null], ['trials', what, e.trials, null, null]);
  }
  const conv = convergenceData(doc);
  if (conv) conv[0].forEach((n, i) => rows.push(['convergence', n, conv[1][i], conv[2][i], conv[3][i]]));
  for (const [axis, s] of Object.entries(doc.sobol ?? {})) {
    rows.push(['sobol_first', axis, s.first, s.first_ci95[0], s.first_ci95[1]]);
    rows.push(['sobol_total', axis, s.total, s.total_ci95[0], s.total_ci95[1]]);
  }
  return toCsv(['statistic', 'parameter', 'value', 'ci95_low', 'ci95_high'], rows);
}

export interface SobolBar {
  name: string; // the axis as shown (readableName)
  first: number;
  total: number;
  first_ci95: number[];
  total_ci95: number[];
}
export const SOBOL_COLORS = { first: '#0969da', total: '#bc4c00' };

const r2 = (v: number) => (Math.round(v * 100) / 100).toString();

// Round y range and ticks covering 0, every index and every interval end.
export function sobolRange(bars: SobolBar[], px: number): { y: [number, number]; ticks: number[] } {
  const vals = bars.flatMap((b) => [b.first, b.total, ...b.first_ci95, ...b.total_ci95]).filter(Number.isFinite);
  let lo = Math.min(0, ...vals),
    hi = Math.max(0.1, ...vals);
  const step = roundStep((hi - lo) / tickCount(px, false));
  lo = Number((Math.floor(lo / step + 1e-9) * step).toPrecision(12));
  hi = Number((Math.ceil(hi / step - 1e-9) * step).toPrecision(12));
  return { y: [lo, hi], ticks: niceTicks(lo, hi, Math.round((hi - lo) / step)) };
}

// Grouped bars (first order, total) per axis with 95 % error bars, on round y ticks.
export function sobolSvg(title: string, bars: SobolBar[], measure: Measure = estimate): string {
  const top = 30,
    right = 16,
    ph = 220;
  const { y, ticks } = sobolRange(bars, ph);
  const labels = tickLabels(ticks);
  const left = Math.ceil(Math.max(60, 30 + Math.max(0, ...labels.map((l) => measure(l, 11)))));
  const gw = Math.max(110, ...bars.map((b) => measure(b.name, 11) + 24));
  const note = '(error bars: 95 % interval)';
  const legendW = measure('first order', 11) + measure('total', 11) + measure(note, 11) + 80;
  const W = Math.ceil(Math.max(left + gw * bars.length + right, left + legendW + right, 640));
  const pw = W - left - right,
    cw = pw / Math.max(1, bars.length);
  const sy = (v: number) => top + ph - ((v - y[0]) / (y[1] - y[0] || 1)) * ph;
  const H = top + ph + 76;
  const out = [
    `<svg xmlns="http://www.w3.org/2000/svg" width="${W}" height="${H}" viewBox="0 0 ${W} ${H}" font-family="sans-serif" font-size="11"` +
      ` data-left="${left}" data-top="${top}" data-pw="${pw}" data-ph="${ph}" data-y0="${y[0]}" data-y1="${y[1]}">`,
    `<title>${escapeXml(title)}</title><rect width="${W}" height="${H}" fill="#fff"/>`,
    `<text class="title" x="${left}" y="18" font-size="14" font-weight="bold" fill="#24292f">${escapeXml(title)}</text>`,
  ];
  const grid = ticks.map(
    (t, i) =>
      `<g class="tick y" data-value="${t}"><line x1="${left}" y1="${r2(sy(t))}" x2="${left + pw}" y2="${r2(sy(t))}" stroke="#eaeef2"/>` +
      `<text x="${left - 6}" y="${r2(sy(t) + 4)}" text-anchor="end" fill="#24292f">${escapeXml(labels[i])}</text></g>`,
  );
  out.push(`<g class="grid">${grid.join('')}</g>`);
  out.push(`<rect x="${left}" y="${top}" width="${pw}" height="${ph}" fill="none" stroke="#24292f"/>`);
  if (y[0] < 0)
    out.push(
      `<line class="zero" x1="${left}" y1="${r2(sy(0))}" x2="${left + pw}" y2="${r2(sy(0))}" stroke="#57606a"/>`,
    );
  const bw = Math.min(32, cw * 0.3);
  bars.forEach((b, i) => {
    const c = left + cw * (i + 0.5);
    const parts: string[] = [];
    for (const [which, x] of [
      ['first', c - bw - 2],
      ['total', c + 2],
    ] as const) {
      const v = b[which],
        ci = b[which === 'first' ? 'first_ci95' : 'total_ci95'];
      const y0 = sy(0),
        y1 = sy(v);
      parts.push(
        `<rect class="bar ${which}" data-value="${v}" x="${r2(x)}" y="${r2(Math.min(y0, y1))}" width="${r2(bw)}" height="${r2(Math.abs(y1 - y0))}" fill="${SOBOL_COLORS[which]}"><title>${escapeXml(`${b.name} ${which === 'first' ? 'first order' : 'total'} ${v.toPrecision(3)}, 95 % [${ci[0].toPrecision(3)}, ${ci[1].toPrecision(3)}]`)}</title></rect>`,
      );
      const xc = r2(x + bw / 2),
        ylo = r2(sy(ci[0])),
        yhi = r2(sy(ci[1]));
      parts.push(
        `<g class="errorbar ${which}" data-low="${ci[0]}" data-high="${ci[1]}" stroke="#24292f" stroke-width="1.5">` +
          `<line x1="${xc}" y1="${ylo}" x2="${xc}" y2="${yhi}"/>` +
          `<line x1="${r2(x + bw / 2 - 5)}" y1="${ylo}" x2="${r2(x + bw / 2 + 5)}" y2="${ylo}"/>` +
          `<line x1="${r2(x + bw / 2 - 5)}" y1="${yhi}" x2="${r2(x + bw / 2 + 5)}" y2="${yhi}"/></g>`,
      );
    }
    out.push(
      `<g class="group" data-name="${escapeXml(b.name)}">${parts.join('')}` +
        `<text class="category" x="${r2(c)}" y="${top + ph + 15}" text-anchor="middle" fill="#24292f">${escapeXml(b.name)}</text></g>`,
    );
  });
  out.push(
    `<text class="x-label" x="${left + pw / 2}" y="${top + ph + 34}" text-anchor="middle" font-size="12" fill="#24292f">sweep axis</text>`,
    `<text class="y-label" transform="translate(16 ${top + ph / 2}) rotate(-90)" text-anchor="middle" font-size="12" fill="#24292f">Sobol' index [-]</text>`,
  );
  const ly = top + ph + 56;
  const firstW = measure('first order', 11);
  out.push(
    `<g class="legend"><rect x="${left}" y="${ly - 9}" width="12" height="10" fill="${SOBOL_COLORS.first}"/>` +
      `<text x="${left + 16}" y="${ly}" fill="#24292f">first order</text>` +
      `<rect x="${r2(left + firstW + 30)}" y="${ly - 9}" width="12" height="10" fill="${SOBOL_COLORS.total}"/>` +
      `<text x="${r2(left + firstW + 46)}" y="${ly}" fill="#24292f">total</text>` +
      `<text x="${r2(left + firstW + 56 + measure('total', 11))}" y="${ly}" fill="#24292f">${escapeXml(note)}</text></g>`,
  );
  out.push('</svg>');
  return out.join('\n');
}
