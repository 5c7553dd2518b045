// fk_poly: per chosen output, the samples and the fit over them, and the residuals (§3.2); the
// R² tables and the unit-quaternion check.
import { h, fmt } from '../dom';
import { column, isNum, Table, unitOf } from '../shape';
import { plot } from '../plot';
import type { ResultOf } from '../types';
import type { KindView } from './registry';
import { axisLabel, smallTable } from './common';

export type FkPolyResult = ResultOf<'fk_poly'>;

// A polynomial with ascending coefficients, c0 + c1 x + c2 x² + … (the API's order), by Horner.
export function polyval(c: number[], x: number): number {
  let y = 0;
  for (let i = c.length - 1; i >= 0; --i) y = y * x + c[i];
  return y;
}

// Each chosen fit against the samples it was fitted on (the data table of its node set), sorted
// by x, with the fit evaluated at each sample and the residual data − fit.
export interface FitView {
  y: string;
  x: string;
  order: number;
  nodes: string;
  equation: string;
  r2: number | null;
  xs: number[];
  data: number[];
  fit: number[];
  residual: number[];
}
// The parts of a result the fit views read (a whole fk_poly result has them).
export interface FitInput {
  chosen?: {
    equation?: string;
    fit?: { x: string; y: string; nodes: string; order: number; r2?: number | null; coefficients: number[] };
  }[];
  data?: { nodes: string; table: Table }[];
}
export function fkFitViews(result: FitInput): FitView[] {
  const out: FitView[] = [];
  for (const c of result?.chosen ?? []) {
    const f = c.fit;
    const table = (result.data ?? []).find((d) => d.nodes === f?.nodes)?.table;
    if (!f || !table || !table.columns.includes(f.x) || !table.columns.includes(f.y)) continue;
    const xc = column(table, f.x),
      yc = column(table, f.y);
    const pts = xc
      .map((x, i) => [x, yc[i]] as const)
      .filter((p): p is readonly [number, number] => isNum(p[0]) && isNum(p[1]))
      .sort((a, b) => a[0] - b[0]);
    const fit = pts.map(([x]) => polyval(f.coefficients, x));
    out.push({
      y: f.y,
      x: f.x,
      order: f.order,
      nodes: f.nodes,
      equation: String(c.equation ?? ''),
      r2: isNum(f.r2) ? f.r2 : null,
      xs: pts.map((p) => p[0]),
      data: pts.map((p) => p[1]),
      fit,
      residual: pts.map((p, i) => p[1] - fit[i]),
    });
  }
  return out;
}

function views(r: FkPolyResult, id: string): HTMLElement[] {
  const out: HTMLElement[] = [];
  for (const v of fkFitViews(r as FitInput)) {
    const stem = `${id}-${v.y}-vs-${v.x}`;
    out.push(
      h('h2', {}, `${v.y}: order ${v.order} in ${v.x} (${v.nodes} nodes)`),
      h('p', {}, v.equation, v.r2 === null ? '' : ` · R² ${fmt(v.r2)}`),
      plot({
        title: `${v.y} vs ${v.x}: data and fit`,
        xLabel: axisLabel(v.x),
        yLabel: axisLabel(v.y),
        file: stem,
        series: [{ label: `data (${v.nodes})`, width: 0 }, { label: `order-${v.order} fit` }],
        data: [v.xs, v.data, v.fit],
      }),
      plot({
        title: `${v.y} fit residual`,
        xLabel: axisLabel(v.x),
        yLabel: `data − fit [${unitOf(v.y) || '-'}]`,
        file: `${stem}-residual`,
        series: [{ label: 'residual' }],
        data: [v.xs, v.residual],
        hlines: [{ value: 0, label: 'zero', color: '#57606a' }],
      }),
    );
  }
  for (const t of r.tables ?? []) {
    const nodes = t.nodes && !String(t.title).includes(t.nodes) ? ` (${t.nodes} nodes)` : '';
    out.push(h('h2', {}, `${t.title ?? 'Table'}${nodes}`), smallTable(t.columns, t.rows));
  }
  if (r.unit_norm?.note) out.push(h('p', {}, `Unit quaternion check: ${r.unit_norm.note}`));
  return out;
}

export const fkPolyView: KindView<FkPolyResult> = {
  views,
  curve: (r) => {
    const f = fkFitViews(r as FitInput)[0];
    return f ? { xLabel: `${f.x} (first chosen fit)`, yLabel: `${f.y} fit`, x: f.xs, y: f.fit } : null;
  },
};
