// One plot: uPlot on a canvas, with axis labels, horizontal reference lines (limits, the
// margin x requirement torque), point markers (the found tension), and PNG/SVG/CSV export.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import { h, download, downloadText } from './dom';
import { alignedCsv, Aligned } from './shape';
import { labelX, plotSvg } from './svg';

export const COLORS = ['#0969da', '#bf3989', '#1a7f37', '#8250df', '#bc4c00', '#57606a', '#0a3069', '#6e7781'];
export const LINE_RED = '#d1242f';

export interface SeriesSpec {
  label: string;
  color?: string;
  width?: number;
  dash?: number[];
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
}

// Tick labels that stay readable for tiny torques (1e-5 N·m) and large tensions alike.
function ticks(_u: uPlot, splits: number[]): string[] {
  const step = splits.length > 1 ? Math.abs(splits[1] - splits[0]) : 1;
  return splits.map((v) => {
    if (v === 0) return '0';
    if (step < 1e-3 || Math.abs(v) >= 1e6) return v.toExponential(1);
    return String(Number(v.toFixed(Math.max(0, Math.min(6, -Math.floor(Math.log10(step)))))));
  });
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
      x: { time: false },
      // Reference lines near the data widen the y range so they are always drawn; one far off
      // (e.g. a 48 V limit on a 0.4 V trace) would flatten the data and is listed instead.
      y: {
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
      { label: spec.xLabel, stroke: '#24292f', grid: { stroke: '#eaeef2' }, values: ticks },
      { label: spec.yLabel, stroke: '#24292f', grid: { stroke: '#eaeef2' }, size: 70, values: ticks },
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
            points: { show: true, size: spec.data[0].length > 200 ? 4 : 7, fill: color, stroke: color },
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
      drawClear: [
        () => {
          drawStart = performance.now();
        },
      ],
      draw: [
        (u: uPlot) => {
          const ctx = u.ctx;
          const drawn: number[] = [];
          const labels: { y: number; end: number }[] = [];
          ctx.save();
          ctx.textAlign = 'left';
          ctx.textBaseline = 'alphabetic';
          for (const l of spec.hlines ?? []) {
            const y = Math.round(u.valToPos(l.value, 'y', true));
            if (y < u.bbox.top || y > u.bbox.top + u.bbox.height) continue;
            ctx.strokeStyle = l.color ?? LINE_RED;
            ctx.lineWidth = 2 * devicePixelRatio;
            ctx.setLineDash([8 * devicePixelRatio, 4 * devicePixelRatio]);
            ctx.beginPath();
            ctx.moveTo(u.bbox.left, y);
            ctx.lineTo(u.bbox.left + u.bbox.width, y);
            ctx.stroke();
            ctx.setLineDash([]);
            ctx.fillStyle = l.color ?? LINE_RED;
            ctx.font = `${12 * devicePixelRatio}px sans-serif`;
            // Lines a few pixels apart (an equilibrium next to its statics value) get their
            // labels side by side instead of on top of each other.
            const x = labelX(
              labels,
              y,
              14 * devicePixelRatio,
              u.bbox.left + 6 * devicePixelRatio,
              12 * devicePixelRatio,
            );
            ctx.fillText(l.label, x, y - 4 * devicePixelRatio);
            labels.push({ y, end: x + ctx.measureText(l.label).width });
            drawn.push(y);
          }
          for (const m of spec.markers ?? []) {
            const x = u.valToPos(m.x, 'x', true),
              y = u.valToPos(m.y, 'y', true);
            ctx.fillStyle = m.color ?? LINE_RED;
            ctx.beginPath();
            ctx.arc(x, y, 5 * devicePixelRatio, 0, 2 * Math.PI);
            ctx.fill();
            if (m.label) {
              ctx.font = `${12 * devicePixelRatio}px sans-serif`;
              const w = ctx.measureText(m.label).width;
              const right = x + 8 * devicePixelRatio + w > u.bbox.left + u.bbox.width;
              ctx.fillText(
                m.label,
                right ? x - 8 * devicePixelRatio - w : x + 8 * devicePixelRatio,
                y + 16 * devicePixelRatio,
              );
            }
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

// The same plot as vectors, over the axis ranges the canvas shows now (zoom included).
function exportSvg(u: uPlot, spec: PlotSpec): string {
  return plotSvg({
    title: spec.title,
    xLabel: spec.xLabel,
    yLabel: spec.yLabel,
    data: spec.data,
    series: spec.series.map((s, i) => ({
      label: s.label,
      color: s.color ?? COLORS[i % COLORS.length],
      width: s.width,
      dash: s.dash,
    })),
    x: [u.scales.x.min ?? 0, u.scales.x.max ?? 1],
    y: [u.scales.y.min ?? 0, u.scales.y.max ?? 1],
    hlines: (spec.hlines ?? []).map((l) => ({ ...l, color: l.color ?? LINE_RED })),
    markers: (spec.markers ?? []).map((m) => ({ ...m, color: m.color ?? LINE_RED })),
    width: spec.width,
    height: spec.height,
  });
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
