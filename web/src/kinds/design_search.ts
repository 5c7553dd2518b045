// design_search: the answer (optimum, boundary or FORM design point) with what binds it and the
// sensitivities there; the trace, each variable and each constrained or objective result vs
// evaluation (feasible and infeasible apart, the limits and the answer drawn); FORM's β, Pf,
// design point and importance; and for two variables the evaluations over the plane with the
// feasible region shaded (each cell by its nearest evaluation). The shaping is DOM-free and
// exported: the sweep page overlays a search on its heatmap with searchOverlay().
import { h, fmt } from '../dom';
import { Cell, HeatMark, HeatOverlay, isNum, unitOf } from '../shape';
import { plot } from '../plot';
import type { Region } from '../svg';
import type { Job, ResultOf } from '../types';
import type { KindView } from './registry';
import { smallTable } from './common';

export type SearchResult = ResultOf<'design_search'>;

const FEASIBLE = '#1a7f37',
  INFEASIBLE = '#cf222e',
  REGION = 'rgba(26, 127, 55, 0.16)',
  REGION_INFEASIBLE = 'rgba(207, 34, 46, 0.1)';

// What the page reads of the spec (the job's normalised spec), defensively: a stored job's spec
// is the server's, but the dashboard types it as an open object.
export interface SearchVariable {
  name: string;
  paths: string[]; // the pointers it sets (one, or one per evaluation named in `paths`)
  min: number | null;
  max: number | null;
  unit: string;
}
export interface SearchConstraint {
  column: string; // the trace column: <evaluation><pointer>
  min: number | null;
  max: number | null;
}
export interface SearchSpec {
  variables: SearchVariable[];
  constraints: SearchConstraint[];
  evaluations: { name: string; base: unknown }[];
}

const obj = (v: unknown): Record<string, unknown> =>
  typeof v === 'object' && v !== null && !Array.isArray(v) ? (v as Record<string, unknown>) : {};
const arr = (v: unknown): unknown[] => (Array.isArray(v) ? v : []);
const numOr = (v: unknown): number | null => (isNum(v) ? v : null);

export function searchSpec(spec: unknown): SearchSpec {
  const s = obj(spec);
  const evaluations = arr(s.evaluate).map((e) => ({ name: String(obj(e).name ?? ''), base: obj(e).base }));
  const variables = arr(s.variables).map((raw) => {
    const v = obj(raw);
    const paths =
      typeof v.path === 'string'
        ? [v.path]
        : Object.values(obj(v.paths)).filter((p): p is string => typeof p === 'string');
    return {
      name: String(v.name ?? ''),
      paths,
      min: numOr(v.min),
      max: numOr(v.max),
      unit: paths.length ? unitOf(paths[0].split('/').pop() ?? '') : '',
    };
  });
  const constraints: SearchConstraint[] = [];
  for (const raw of arr(s.constraints)) {
    const c = obj(raw);
    const of = typeof c.of === 'string' ? [c.of] : evaluations.map((e) => e.name);
    for (const name of of)
      constraints.push({ column: `${name}${String(c.result ?? '')}`, min: numOr(c.min), max: numOr(c.max) });
  }
  return { variables, constraints, evaluations };
}

// The answer's variables: the optimum, the boundary, or FORM's design point.
export function answerOf(r: SearchResult): Record<string, number> {
  return r.optimum ?? r.boundary ?? r.design_point ?? {};
}

// A trace column as an axis label with its unit: a variable's from its path, a result's from its
// pointer's SI suffix, [-] for a dimensionless one.
export function traceLabel(column: string, spec: SearchSpec): string {
  const v = spec.variables.find((x) => x.name === column);
  const unit = v ? v.unit : unitOf(column);
  return `${column} [${unit || '-'}]`;
}

// One plot of the trace: a numeric column over the evaluation index, feasible and infeasible
// points apart, the constraint's limits, and the answer's row marked.
export interface TracePlot {
  column: string;
  label: string;
  evaluation: number[];
  feasible: (number | null)[];
  infeasible: (number | null)[];
  limits: { value: number; label: string }[];
  answer: { x: number; y: number } | null;
}
export function tracePlots(r: SearchResult, spec: SearchSpec): TracePlot[] {
  const cols = r.trace.columns;
  const rows = r.trace.rows;
  const ei = cols.indexOf('evaluation'),
    fi = cols.indexOf('feasible');
  const answer = answerOf(r);
  // The answer's row: the evaluation whose variables are the answer's (the last such).
  const vars = spec.variables.map((v) => cols.indexOf(v.name));
  let answerRow = -1;
  rows.forEach((row, k) => {
    if (vars.length && vars.every((i, j) => i >= 0 && row[i] === answer[spec.variables[j].name])) answerRow = k;
  });
  const out: TracePlot[] = [];
  cols.forEach((c, ci) => {
    if (ci === ei || ci === fi || !rows.some((row) => isNum(row[ci]))) return;
    const evaluation = rows.map((row, k) => (isNum(row[ei]) ? row[ei] : k));
    const val = (row: Cell[]) => (isNum(row[ci]) ? row[ci] : null);
    const label = traceLabel(c, spec);
    const unit = label.slice(label.lastIndexOf('[') + 1, -1);
    const limits = spec.constraints
      .filter((k) => k.column === c)
      .flatMap((k) => [
        ...(k.max !== null ? [{ value: k.max, label: `limit ${c} ≤ ${fmt(k.max)} ${unit}` }] : []),
        ...(k.min !== null ? [{ value: k.min, label: `limit ${c} ≥ ${fmt(k.min)} ${unit}` }] : []),
      ]);
    const a = answerRow >= 0 ? val(rows[answerRow]) : null;
    out.push({
      column: c,
      label,
      evaluation,
      feasible: rows.map((row) => (row[fi] === true ? val(row) : null)),
      infeasible: rows.map((row) => (row[fi] === true ? null : val(row))),
      limits,
      answer: a !== null ? { x: evaluation[answerRow], y: a } : null,
    });
  });
  return out;
}

// The feasible region of a two-variable search, estimated on a grid over the variables' bounds:
// each cell takes the class of its nearest evaluation (in coordinates scaled to the bounds),
// feasible or infeasible, when that evaluation is within `reach` of it; a cell no evaluation is
// near is left blank (unknown) rather than guessed. Cells of a row side by side with the same
// class are one rectangle.
export function feasibleRegions(
  points: { x: number; y: number; feasible: boolean }[],
  xr: [number, number],
  yr: [number, number],
  n = 40,
  reach = 0.12,
): Region[] {
  const out: Region[] = [];
  if (!points.length || !(xr[1] > xr[0]) || !(yr[1] > yr[0])) return out;
  const dx = (xr[1] - xr[0]) / n,
    dy = (yr[1] - yr[0]) / n;
  const classOf = (i: number, j: number): 'feasible' | 'infeasible' | null => {
    const cx = (i + 0.5) / n,
      cy = (j + 0.5) / n;
    let best = Infinity,
      ok = false;
    for (const p of points) {
      const d = ((p.x - xr[0]) / (xr[1] - xr[0]) - cx) ** 2 + ((p.y - yr[0]) / (yr[1] - yr[0]) - cy) ** 2;
      if (d < best) {
        best = d;
        ok = p.feasible;
      }
    }
    return Math.sqrt(best) > reach ? null : ok ? 'feasible' : 'infeasible';
  };
  for (let j = 0; j < n; ++j) {
    let start = 0;
    let run = classOf(0, j);
    for (let i = 1; i <= n; ++i) {
      const c = i < n ? classOf(i, j) : null;
      if (i < n && c === run) continue;
      if (run)
        out.push({
          x0: xr[0] + start * dx,
          x1: xr[0] + i * dx,
          y0: yr[0] + j * dy,
          y1: yr[0] + (j + 1) * dy,
          color: run === 'feasible' ? REGION : REGION_INFEASIBLE,
          kind: run,
        });
      start = i;
      run = c;
    }
  }
  return out;
}

// The evaluations of a two-variable search over its plane.
export function planePoints(r: SearchResult, spec: SearchSpec): { x: number; y: number; feasible: boolean }[] {
  if (spec.variables.length !== 2) return [];
  const cols = r.trace.columns;
  const [xi, yi] = spec.variables.map((v) => cols.indexOf(v.name));
  const fi = cols.indexOf('feasible');
  if (xi < 0 || yi < 0) return [];
  return r.trace.rows
    .filter((row) => isNum(row[xi]) && isNum(row[yi]))
    .map((row) => ({ x: row[xi] as number, y: row[yi] as number, feasible: row[fi] === true }));
}

// The value at a JSON pointer inside a document (a base spec), or undefined.
export function atPointer(doc: unknown, pointer: string): unknown {
  let v: unknown = doc;
  for (const seg of pointer.split('/').slice(1)) {
    const key = seg.replace(/~1/g, '/').replace(/~0/g, '~');
    if (Array.isArray(v)) v = v[Number(key)];
    else if (typeof v === 'object' && v !== null) v = (v as Record<string, unknown>)[key];
    else return undefined;
  }
  return v;
}

// A search drawn over a sweep's heatmap on axes (pointers) hx and hy: its evaluations and its
// answer. An axis the search does not vary is held at the first evaluation's base value there;
// null when the search neither varies nor fixes a number at both.
export function searchOverlay(
  r: SearchResult,
  spec: SearchSpec,
  hx: string,
  hy: string,
  label: string,
): HeatOverlay | null {
  const cols = r.trace.columns;
  const fi = cols.indexOf('feasible');
  const base = spec.evaluations[0]?.base;
  const coord = (axis: string) => {
    const v = spec.variables.find((x) => x.paths.includes(axis));
    if (v) return { column: cols.indexOf(v.name), name: v.name, fixed: null };
    const fixed = atPointer(base, axis);
    return isNum(fixed) ? { column: -1, name: null, fixed } : null;
  };
  const cx = coord(hx),
    cy = coord(hy);
  if (!cx || !cy || (cx.name === null && cy.name === null)) return null;
  const at = (c: NonNullable<typeof cx>, row: Cell[]) => (c.fixed !== null ? c.fixed : numOr(row[c.column]));
  const marks: HeatMark[] = [];
  for (const row of r.trace.rows) {
    const x = at(cx, row),
      y = at(cy, row);
    if (x !== null && y !== null) marks.push({ x, y, kind: row[fi] === true ? 'feasible' : 'infeasible' });
  }
  const answer = answerOf(r);
  const ax = cx.fixed ?? (cx.name ? answer[cx.name] : undefined),
    ay = cy.fixed ?? (cy.name ? answer[cy.name] : undefined);
  if (isNum(ax) && isNum(ay)) marks.push({ x: ax, y: ay, kind: 'answer' });
  return { label, marks };
}

// The sensitivities at the answer: rows "objective" and each binding constraint, one column per variable.
export function sensitivityRows(r: SearchResult, names: string[]): Cell[][] {
  const s = obj(r.sensitivity);
  const row = (label: string, d: unknown): Cell[] => [label, ...names.map((n) => numOr(obj(d)[n]))];
  const rows: Cell[][] = [];
  if (Object.keys(obj(s.objective)).length) rows.push(row('objective', s.objective));
  for (const [k, d] of Object.entries(obj(s.constraints))) rows.push(row(k, d));
  return rows;
}

function answerSection(r: SearchResult, spec: SearchSpec): HTMLElement[] {
  const answer = answerOf(r);
  const names = spec.variables.length ? spec.variables.map((v) => v.name) : Object.keys(answer);
  const binding = new Set(r.binding ?? []);
  const title = r.goal === 'reliability' ? 'Design point' : r.goal === 'boundary' ? 'Boundary' : 'Optimum';
  const rows = names.map((n) => {
    const v = spec.variables.find((x) => x.name === n);
    const unit = v?.unit ? ` ${v.unit}` : '';
    return [
      n,
      answer[n] ?? null,
      v?.unit || '-',
      v && v.min !== null && v.max !== null ? `${fmt(v.min)} – ${fmt(v.max)}${unit}` : '',
      r.other_side && isNum(r.other_side[n]) ? r.other_side[n] : null,
      [...binding].filter((b) => b === `${n} min` || b === `${n} max`).join(', '),
    ];
  });
  const out: HTMLElement[] = [
    h(
      'p',
      { class: `outcome ${r.converged ? 'pass' : 'fail'}` },
      `${r.converged ? 'Converged' : 'Not converged'} · ${r.goal} by ${r.method} · ${r.message}`,
    ),
    h(
      'p',
      {},
      `${r.evaluations} evaluations, ${r.runs} kind runs, ${r.memo_hits} from the memo · tolerance ${fmt(r.tolerance.requested)} asked, ${fmt(r.tolerance.reached)} reached` +
        (isNum(r.objective) ? ` · objective ${fmt(r.objective)}` : '') +
        (r.feasible === undefined ? '' : ` · ${r.feasible ? 'feasible' : 'infeasible'}`),
    ),
    h('h2', {}, title),
    smallTable(
      ['variable', 'value', 'unit', 'range', 'other side of the flip', 'bound binding'],
      rows,
      (row) => row[5] !== '',
    ),
    h('h2', {}, 'What binds it'),
    (r.binding ?? []).length
      ? h('ul', { class: 'binding-list' }, ...(r.binding ?? []).map((b) => h('li', {}, b)))
      : h('p', { class: 'muted' }, 'Nothing binds at the answer.'),
  ];
  const sens = sensitivityRows(r, names);
  if (sens.length)
    out.push(
      h('h2', {}, 'Sensitivity at the answer'),
      smallTable(
        ['d … / d', ...names.map((n) => traceLabel(n, spec))],
        sens,
        () => false,
        'forward differences, 1e-4 of each range',
      ),
    );
  if (r.goal === 'reliability') {
    out.push(
      h('h2', {}, 'Reliability (FORM)'),
      smallTable(
        ['β', 'probability of failure', 'HL-RF iterations', 'fd step [σ]'],
        [[r.beta ?? null, r.probability_of_failure ?? null, r.iterations ?? null, r.fd_step_u ?? null]],
      ),
      smallTable(
        ['variable', 'design point', 'unit', 'u* [σ]', 'importance α²'],
        names.map((n, i) => [
          n,
          r.design_point?.[n] ?? null,
          spec.variables[i]?.unit || '-',
          r.design_point_u?.[i] ?? null,
          r.importance?.[n] ?? null,
        ]),
      ),
    );
  }
  const outputs = Object.entries(obj(r.outputs));
  if (outputs.length)
    out.push(
      h('h2', {}, 'Evaluations at the answer'),
      ...outputs.map(([name, o]) => h('p', {}, h('strong', {}, `${name}: `), String(obj(o).summary ?? ''))),
    );
  return out;
}

function views(r: SearchResult, id: string, job: Job | null): HTMLElement[] {
  const spec = searchSpec(job?.spec);
  const out = answerSection(r, spec);
  out.push(h('h2', {}, 'Trace'));
  for (const t of tracePlots(r, spec))
    out.push(
      plot({
        title: `Trace: ${t.column}`,
        xLabel: 'evaluation [-]',
        yLabel: t.label,
        file: `${id}-trace-${t.column.replace(/\W+/g, '_')}`,
        series: [
          { label: 'feasible', color: FEASIBLE, width: 0 },
          { label: 'infeasible', color: INFEASIBLE, width: 0 },
        ],
        data: [t.evaluation, t.feasible, t.infeasible],
        hlines: t.limits,
        markers: t.answer ? [{ ...t.answer, label: 'answer', color: '#24292f' }] : [],
      }),
    );
  const points = planePoints(r, spec);
  if (points.length) {
    const [vx, vy] = spec.variables;
    const ext = (k: 'x' | 'y', v: SearchVariable): [number, number] =>
      v.min !== null && v.max !== null
        ? [v.min, v.max]
        : [Math.min(...points.map((p) => p[k])), Math.max(...points.map((p) => p[k]))];
    const xr = ext('x', vx),
      yr = ext('y', vy);
    const widen = (r: [number, number]): [number, number] => {
      const d = 0.04 * (r[1] - r[0] || Math.abs(r[0]) || 1);
      return [r[0] - d, r[1] + d];
    };
    const answer = answerOf(r);
    out.push(
      h('h2', {}, `Evaluations over ${vx.name} × ${vy.name}`),
      plot({
        title: `Evaluations over ${vx.name} and ${vy.name}`,
        xLabel: traceLabel(vx.name, spec),
        yLabel: traceLabel(vy.name, spec),
        file: `${id}-plane`,
        series: [
          { label: 'feasible', color: FEASIBLE, width: 0 },
          { label: 'infeasible', color: INFEASIBLE, width: 0 },
        ],
        data: planeData(points),
        // the bounds and 4 % more each side: an evaluation on a bound (the answer often is) is drawn whole
        xRange: widen(xr),
        yRange: widen(yr),
        regions: feasibleRegions(points, xr, yr),
        markers:
          isNum(answer[vx.name]) && isNum(answer[vy.name])
            ? [{ x: answer[vx.name], y: answer[vy.name], label: 'answer', color: '#24292f' }]
            : [],
      }),
      h(
        'p',
        { class: 'muted' },
        'Shaded green: feasible, red: infeasible, each cell as its nearest evaluation; blank: no evaluation within 12 % of the ranges.',
      ),
    );
  }
  return out;
}

// Scatter data on uPlot's one x axis: points sorted by x, several at one x kept apart by giving
// each its own row (uPlot needs ascending x, not distinct x).
export function planeData(
  points: { x: number; y: number; feasible: boolean }[],
): [number[], (number | null)[], (number | null)[]] {
  const sorted = [...points].sort((a, b) => a.x - b.x);
  return [
    sorted.map((p) => p.x),
    sorted.map((p) => (p.feasible ? p.y : null)),
    sorted.map((p) => (p.feasible ? null : p.y)),
  ];
}

export const designSearchView: KindView<SearchResult> = { views };
