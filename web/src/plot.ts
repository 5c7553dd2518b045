// One plot: uPlot on a canvas, with axis labels, horizontal reference lines (limits, the
// margin x requirement torque), point markers (the found tension), and PNG/SVG/CSV export.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { h, download, downloadText } from './dom';
import { alignedCsv, Aligned } from './shape';
import {
  Box,
  decimate,
  equalRanges,
  hlineCandidates,
  leader,
  markerCandidates,
  placeLabel,
  plotSvg,
  Polyline,
  Region,
  textBox,
} from './svg';
import { logTicks, niceTicks, tickCount, tickLabels } from './axis';

export const COLORS = ['#0969da', '#bf3989', '#1a7f37', '#8250df', '#bc4c00', '#57606a', '#0a3069', '#6e7781'];
export const LINE_RED = '#d1242f';

export interface SeriesSpec {
  label: string;
  color?: string;
  width?: number; // 0: points only
  dash?: number[];
  size?: number; // dot diameter of a points-only series (px)
}
export interface PlotSpec {
  title: string;
  xLabel: string;
  yLabel: string;
  series: SeriesSpec[];
  data: Aligned;
  hlines?: { value: number; label: string; color?: string }[];
  markers?: { x: number; y: number; label: string; color?: string }[];
  file: string; // export file name stem
  width?: number;
  height?: number;
  xLog?: boolean; // log10 axes (a loss over epochs)
  yLog?: boolean;
  equal?: boolean; // one unit as long on both axes (a boom's shape)
  xRange?: [number, number]; // fixed ranges (a zoomed panel)
  yRange?: [number, number];
  regions?: Region[]; // shaded rectangles under the data (a feasible region)
}

// The canvas's ticks: round values (axis.ts) labelled to their step's precision; the ticks
// drawn are kept on the figure (data-x-ticks, data-y-ticks: [value, label] pairs) for the tests.
function axisOpts(fig: HTMLElement, which: 'x' | 'y', log: boolean, px: number): Pick<uPlot.Axis, 'splits' | 'values'> {
  return {
    // px: the axis' length (uPlot's box is not laid out yet when it first asks for splits).
    splits: (_u: uPlot, _axis: number, min: number, max: number) =>
      log ? logTicks(min, max) : niceTicks(min, max, tickCount(px, which === 'x')),
    values: (_u: uPlot, splits: number[]) => {
      const labels = tickLabels(splits, log);
      fig.dataset[`${which}Ticks`] = JSON.stringify(splits.map((v, i) => [v, labels[i]]));
      return labels;
    },
  };
}

// The y axis' length of a plot `height` px tall (the x axis and its label take 70 px), and how
// many ticks it asks for: a caller's fixed yRange can end on a tick.
const yAxisPx = (height = 320) => height - 70;
export function yTickCount(height = 320): number {
  return tickCount(yAxisPx(height), false);
}

// Finite [min, max] of some columns (positive values only on a log axis), or null.
function extent(cols: (number | null)[][], log: boolean): [number, number] | null {
  let lo = Infinity,
    hi = -Infinity;
  for (const c of cols)
    for (const v of c)
      if (v !== null && Number.isFinite(v) && (!log || v > 0)) {
        lo = Math.min(lo, v);
        hi = Math.max(hi, v);
      }
  return lo <= hi ? [lo, hi] : null;
}

export function plot(spec: PlotSpec): HTMLElement {
  const fig = h('figure', {
    class: 'plot',
    'data-title': spec.title,
    'data-x-label': spec.xLabel,
    'data-y-label': spec.yLabel,
  });
  const caption = h(
    'figcaption',
    {},
    h('strong', {}, spec.title),
    ` — ${spec.yLabel} vs ${spec.xLabel}`,
    ...(spec.hlines ?? []).map((l) => h('span', { class: 'hline-note' }, ` · ${l.label}`)),
  );
  const host = h('div', {
    class: 'plot-canvas',
    role: 'img',
    'aria-label': `${spec.title}: ${spec.yLabel} against ${spec.xLabel}`,
  });
  // Render cost of this plot: its synchronous set-up plus its first draw (uPlot draws in a
  // microtask, after the page's other plots are set up, so wall time from here would count them).
  let setupMs = 0,
    drawStart = 0;
  const opts: uPlot.Options = {
    width: spec.width ?? 640,
    height: spec.height ?? 320,
    pxAlign: false,
    scales: {
      x: spec.xRange
        ? { time: false, auto: false, range: spec.xRange }
        : spec.xLog
          ? { time: false, distr: 3, log: 10 }
          : { time: false },
      // Reference lines near the data widen the y range so they are always drawn; one far off
      // (e.g. a 48 V limit on a 0.4 V trace) would flatten the data and is listed instead.
      y: spec.yRange
        ? { auto: false, range: spec.yRange }
        : spec.yLog
          ? {
              distr: 3,
              log: 10,
              range: (): uPlot.Range.MinMax => {
                const e = extent(spec.data.slice(1), true) ?? [0.1, 1];
                return [e[0] / 1.5, e[1] * 1.5];
              },
            }
          : {
              range: (_u: uPlot, min: number, max: number): uPlot.Range.MinMax => {
                const span = max - min || Math.abs(max) || 1;
                for (const l of spec.hlines ?? []) {
                  if (l.value >= min - 2 * span && l.value <= max + 2 * span) {
                    min = Math.min(min, l.value);
                    max = Math.max(max, l.value);
                  }
                }
                const pad = (max - min || 1) * 0.05;
                return [min - pad, max + pad];
              },
            },
    },
    axes: [
      {
        label: spec.xLabel,
        stroke: '#24292f',
        grid: { stroke: '#eaeef2' },
        ...axisOpts(fig, 'x', !!spec.xLog, (spec.width ?? 640) - 90),
      },
      {
        label: spec.yLabel,
        stroke: '#24292f',
        grid: { stroke: '#eaeef2' },
        size: 70,
        ...axisOpts(fig, 'y', !!spec.yLog, yAxisPx(spec.height)),
      },
    ],
    series: [
      { label: spec.xLabel },
      ...spec.series.map((s, i) => {
        const color = s.color ?? COLORS[i % COLORS.length];
        // width 0: a points-only series (measured set points, the disks along a backbone).
        if (s.width === 0)
          return {
            label: s.label,
            stroke: color,
            width: 0,
            paths: () => null,
            points: { show: true, size: s.size ?? (spec.data[0].length > 200 ? 4 : 7), fill: color, stroke: color },
          };
        return {
          label: s.label,
          stroke: color,
          width: s.width ?? 1.5,
          dash: s.dash,
          spanGaps: true,
          points: { show: spec.data[0].length <= 60 },
        };
      }),
    ],
    hooks: {
      // Equal scaling: once the plot box is known, both ranges widen so a metre is a metre.
      ready: spec.equal
        ? [
            (u: uPlot) => {
              const xs = extent([spec.data[0]], false),
                ys = extent(spec.data.slice(1), false);
              if (!xs || !ys) return;
              const pad = (r: [number, number]): [number, number] => {
                const d = (r[1] - r[0] || Math.abs(r[0]) || 1) * 0.05;
                return [r[0] - d, r[1] + d];
              };
              const e = equalRanges(pad(xs), pad(ys), u.bbox.width, u.bbox.height);
              u.batch(() => {
                u.setScale('x', { min: e.x[0], max: e.x[1] });
                u.setScale('y', { min: e.y[0], max: e.y[1] });
              });
            },
          ]
        : [],
      drawClear: [
        () => {
          drawStart = performance.now();
        },
      ],
      drawAxes: [
        (u: uPlot) => {
          for (const r of spec.regions ?? []) {
            const [a, b] = [u.valToPos(r.x0, 'x', true), u.valToPos(r.x1, 'x', true)].sort((p, q) => p - q),
              [c, d] = [u.valToPos(r.y0, 'y', true), u.valToPos(r.y1, 'y', true)].sort((p, q) => p - q);
            u.ctx.fillStyle = r.color;
            u.ctx.fillRect(a, c, b - a, d - c);
          }
        },
      ],
      draw: [
        (u: uPlot) => {
          const ctx = u.ctx;
          const dpr = devicePixelRatio;
          const drawn: number[] = [];
          const area: Box = { x: u.bbox.left, y: u.bbox.top, w: u.bbox.width, h: u.bbox.height };
          const taken: Box[] = [];
          const labels: [string, string, number, number][] = []; // text, colour, x, baseline
          ctx.save();
          ctx.textAlign = 'left';
          ctx.textBaseline = 'alphabetic';
          ctx.font = `${12 * dpr}px sans-serif`;
          const curves = drawnCurves(u, spec);
          const leaders: [string, [number, number, number, number]][] = [];
          const place = (text: string, color: string, cands: [number, number][], dot?: [number, number]) => {
            const w = ctx.measureText(text).width;
            const box = placeLabel(
              taken,
              cands.map(([x, b]) => textBox(x, b, w, 12 * dpr)),
              area,
              curves,
            );
            if (box) labels.push([text, color, box.x, box.y + 12 * dpr]);
            const l = box && dot ? leader(dot[0], dot[1], box, 22 * dpr) : null;
            if (l) leaders.push([color, l]);
          };
          const markers = (spec.markers ?? [])
            .map((m) => ({ ...m, px: u.valToPos(m.x, 'x', true), py: u.valToPos(m.y, 'y', true) }))
            .filter((m) => Number.isFinite(m.px) && Number.isFinite(m.py));
          for (const m of markers) taken.push({ x: m.px - 5 * dpr, y: m.py - 5 * dpr, w: 10 * dpr, h: 10 * dpr });
          for (const l of spec.hlines ?? []) {
            const y = Math.round(u.valToPos(l.value, 'y', true));
            if (!(y >= u.bbox.top && y <= u.bbox.top + u.bbox.height)) continue;
            ctx.strokeStyle = l.color ?? LINE_RED;
            ctx.lineWidth = 2 * dpr;
            ctx.setLineDash([8 * dpr, 4 * dpr]);
            ctx.beginPath();
            ctx.moveTo(u.bbox.left, y);
            ctx.lineTo(u.bbox.left + u.bbox.width, y);
            ctx.stroke();
            ctx.setLineDash([]);
            // Labels of close lines (an equilibrium next to its statics value) and markers are
            // placed where they overlap nothing; one that finds no room is in the caption only.
            const w = ctx.measureText(l.label).width;
            place(l.label, l.color ?? LINE_RED, hlineCandidates(u.bbox.left, u.bbox.width, y, w, 4 * dpr));
            drawn.push(y);
          }
          for (const m of markers) {
            ctx.fillStyle = m.color ?? LINE_RED;
            ctx.beginPath();
            ctx.arc(m.px, m.py, 5 * dpr, 0, 2 * Math.PI);
            ctx.fill();
            if (!m.label) continue;
            const w = ctx.measureText(m.label).width;
            place(m.label, m.color ?? LINE_RED, markerCandidates(m.px, m.py, w, dpr), [m.px, m.py]);
          }
          ctx.lineWidth = dpr;
          for (const [color, [x0, y0, x1, y1]] of leaders) {
            ctx.strokeStyle = color;
            ctx.beginPath();
            ctx.moveTo(x0, y0);
            ctx.lineTo(x1, y1);
            ctx.stroke();
          }
          for (const [text, color, x, y] of labels) {
            ctx.fillStyle = color;
            ctx.fillText(text, x, y);
          }
          ctx.restore();
          // Canvas rows of the reference lines, for the browser tests to find them by pixel.
          fig.dataset.hlineRows = drawn.join(',');
          if (!fig.dataset.renderMs) fig.dataset.renderMs = (setupMs + performance.now() - drawStart).toFixed(1);
        },
      ],
    },
  };
  const setup = performance.now();
  const u = new uPlot(opts, spec.data as uPlot.AlignedData, host);
  setupMs = performance.now() - setup;
  const headers = [spec.xLabel, ...spec.series.map((s) => s.label)];
  const png = h(
    'button',
    { type: 'button', onclick: () => download(`${spec.file}.png`, exportPng(u, spec.title)) },
    'PNG',
  );
  const svg = h(
    'button',
    { type: 'button', onclick: () => downloadText(`${spec.file}.svg`, exportSvg(u, spec), 'image/svg+xml') },
    'SVG',
  );
  const csv = h(
    'button',
    { type: 'button', onclick: () => downloadText(`${spec.file}.csv`, alignedCsv(headers, spec.data)) },
    'CSV',
  );
  fig.append(caption, host, h('div', { class: 'plot-tools' }, png, svg, csv));
  return fig;
}

// The series as the canvas draws them, in canvas px (a long one decimated per px column): a
// line series joins its gaps (spanGaps), a points-only one is a small box per dot.
function drawnCurves(u: uPlot, spec: PlotSpec): Polyline[] {
  const out: Polyline[] = [];
  const xs = spec.data[0];
  const [x0, x1] = [u.scales.x.min ?? 0, u.scales.x.max ?? 1];
  spec.series.forEach((s, i) => {
    const samples = decimate(xs, spec.data[i + 1] ?? [], x0, x1, Math.max(1, Math.round(u.bbox.width)));
    const pts: Polyline = [];
    for (const [x, y] of samples) {
      if (y === null) continue;
      const px = u.valToPos(x, 'x', true),
        py = u.valToPos(y, 'y', true);
      if (Number.isFinite(px) && Number.isFinite(py)) pts.push(px, py);
    }
    if (s.width !== 0) out.push(pts);
    else {
      const r = 3 * devicePixelRatio;
      for (let k = 0; k + 1 < pts.length; k += 2)
        out.push([
          pts[k] - r,
          pts[k + 1] - r,
          pts[k] + r,
          pts[k + 1] + r,
          pts[k] - r,
          pts[k + 1] + r,
          pts[k] + r,
          pts[k + 1] - r,
        ]);
    }
  });
  return out;
}

// The same plot as vectors, over the axis ranges the canvas shows now (zoom included).
function exportSvg(u: uPlot, spec: PlotSpec): string {
  return plotSvg(
    {
      title: spec.title,
      xLabel: spec.xLabel,
      yLabel: spec.yLabel,
      data: spec.data,
      series: spec.series.map((s, i) => ({
        label: s.label,
        color: s.color ?? COLORS[i % COLORS.length],
        width: s.width,
        dash: s.dash,
        size: s.size === undefined ? undefined : s.size / 2,
      })),
      x: [u.scales.x.min ?? 0, u.scales.x.max ?? 1],
      y: [u.scales.y.min ?? 0, u.scales.y.max ?? 1],
      hlines: (spec.hlines ?? []).map((l) => ({ ...l, color: l.color ?? LINE_RED })),
      markers: (spec.markers ?? []).map((m) => ({ ...m, color: m.color ?? LINE_RED })),
      width: spec.width,
      height: spec.height,
      xLog: spec.xLog,
      yLog: spec.yLog,
      equal: spec.equal,
      regions: spec.regions,
    },
    measureText,
  );
}

// Text widths as the browser draws sans-serif (the SVG is drawn with the same font).
const measureCtx = typeof document !== 'undefined' ? document.createElement('canvas').getContext('2d') : null;
export function measureText(text: string, size: number): number {
  if (!measureCtx) return 0.6 * size * text.length;
  measureCtx.font = `${size}px sans-serif`;
  return measureCtx.measureText(text).width;
}

// The plot canvas on white with its title and legend (uPlot draws the legend in the DOM).
function exportPng(u: uPlot, title: string): string {
  const src = u.ctx.canvas;
  const pad = 28 * devicePixelRatio;
  const c = document.createElement('canvas');
  c.width = src.width;
  c.height = src.height + pad * 2;
  const ctx = c.getContext('2d')!;
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, c.width, c.height);
  ctx.fillStyle = '#24292f';
  ctx.font = `bold ${14 * devicePixelRatio}px sans-serif`;
  ctx.fillText(title, 8, pad * 0.7);
  ctx.drawImage(src, 0, pad);
  let x = 8;
  ctx.font = `${12 * devicePixelRatio}px sans-serif`;
  u.series.slice(1).forEach((s) => {
    ctx.fillStyle = typeof s.stroke === 'function' ? (s.stroke(u, 1) as string) : '#24292f';
    ctx.fillRect(x, src.height + pad * 1.4, 14, 4);
    ctx.fillStyle = '#24292f';
    ctx.fillText(String(s.label), x + 18, src.height + pad * 1.6);
    x += ctx.measureText(String(s.label)).width + 40;
  });
  return c.toDataURL('image/png');
}
