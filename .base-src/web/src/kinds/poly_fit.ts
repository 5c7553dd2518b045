// poly_fit: per fitted series, the data with the chosen (lowest-BIC) fit and every other order
// over it, the residuals of the chosen fit, and R² and RMSE of each order.
import { h, fmt } from '../dom';
import { isNum, unitOf } from '../shape';
import { plot, COLORS } from '../plot';
import type { Job, ResultOf } from '../types';
import type { KindView } from './registry';
import { axisLabel, smallTable } from './common';
import { polyval } from './fk_poly';

export type PolyFitResult = ResultOf<'poly_fit'>;

export interface PolyFitSeries {
  y: string;
  xs: number[];
  data: number[];
  best: number | null; // the chosen order
  fits: { order: number; coefficients: number[]; r2: number | null; rmse: number | null }[];
  grid: number[]; // a fine x grid over the data, for the fitted curves
  residual: number[]; // data − chosen fit at each x
}

// The data come from the job's spec (x, y by name), the fits from the result.
export function polyFitSeries(spec: unknown, r: PolyFitResult): PolyFitSeries[] {
  const sp = (spec ?? {}) as { x?: unknown; y?: unknown };
  const x = Array.isArray(sp.x) ? sp.x.map((v) => (isNum(v) ? v : NaN)) : [];
  const ys = (sp.y && typeof sp.y === 'object' ? sp.y : {}) as Record<string, unknown>;
  const best = (r.best ?? {}) as Record<string, unknown>;
  return Object.entries(ys).map(([name, raw]) => {
    const yv = Array.isArray(raw) ? raw : [];
    const pts = x
      .map((xv, i) => [xv, yv[i]] as const)
      .filter((p): p is readonly [number, number] => isNum(p[0]) && isNum(p[1]))
      .sort((a, b) => a[0] - b[0]);
    const fits = (r.fits ?? [])
      .filter((f) => f.y === name)
      .map((f) => ({
        order: f.order,
        coefficients: f.coefficients,
        r2: isNum(f.r2) ? f.r2 : null,
        rmse: isNum(f.rmse_fit) ? f.rmse_fit : null,
      }));
    const order = isNum(best[name]) ? (best[name] as number) : (fits[0]?.order ?? null);
    const chosen = fits.find((f) => f.order === order);
    const lo = pts[0]?.[0] ?? 0,
      hi = pts[pts.length - 1]?.[0] ?? 1;
    const grid = Array.from({ length: 101 }, (_, i) => lo + ((hi - lo) * i) / 100);
    return {
      y: name,
      xs: pts.map((p) => p[0]),
      data: pts.map((p) => p[1]),
      best: order,
      fits,
      grid,
      residual: chosen ? pts.map(([xv, yv2]) => yv2 - polyval(chosen.coefficients, xv)) : [],
    };
  });
}

function views(r: PolyFitResult, id: string, job: Job | null): HTMLElement[] {
  const out: HTMLElement[] = [];
  for (const s of polyFitSeries(job?.spec, r)) {
    const chosen = s.fits.find((f) => f.order === s.best);
    const xLabel = 'x [-]',
      yLabel = axisLabel(s.y);
    // Data at its own xs, the fits on the grid: one x axis holding both.
    const xsAll = [...new Set([...s.xs, ...s.grid])].sort((a, b) => a - b);
    const dataAt = new Map(s.xs.map((x, i) => [x, s.data[i]]));
    const onGrid = new Set(s.grid);
    out.push(
      h('h2', {}, `${s.y}: data and fits (chosen order ${s.best ?? '—'})`),
      h(
        'p',
        { class: 'fit-stats' },
        chosen ? `Order ${chosen.order}: R² ${fmt(chosen.r2)}, RMSE ${fmt(chosen.rmse)} · ${r.best_rule ?? ''}` : '',
      ),
      plot({
        title: `${s.y}: data and fit`,
        xLabel,
        yLabel,
        file: `${id}-${s.y}`,
        series: [
          { label: 'data', width: 0, color: '#24292f', size: 8 },
          ...s.fits.map((f, i) => ({
            label: `order ${f.order}${f.order === s.best ? ' (chosen)' : ''}: R² ${fmt(f.r2)}, RMSE ${fmt(f.rmse)}`,
            color: COLORS[i % COLORS.length],
            width: f.order === s.best ? 2.5 : 1.2,
            dash: f.order === s.best ? undefined : [5, 4],
          })),
        ],
        data: [
          xsAll,
          xsAll.map((x) => dataAt.get(x) ?? null),
          ...s.fits.map((f) => xsAll.map((x) => (onGrid.has(x) ? polyval(f.coefficients, x) : null))),
        ],
      }),
      plot({
        title: `${s.y}: residual of the chosen fit`,
        xLabel,
        yLabel: `data − fit [${unitOf(s.y) || '-'}]`,
        file: `${id}-${s.y}-residual`,
        series: [{ label: `residual, order ${s.best}`, width: 0, size: 8 }],
        data: [s.xs, s.residual],
        hlines: [{ value: 0, label: 'zero', color: '#57606a' }],
      }),
      smallTable(
        ['order', 'R²', 'RMSE (fit data)', 'coefficients (ascending)'],
        s.fits.map((f) => [f.order, f.r2, f.rmse, f.coefficients.map((c) => fmt(c)).join(', ')]),
        (row) => row[0] === s.best,
      ),
    );
  }
  return out;
}

export const polyFitView: KindView<PolyFitResult> = { views };
