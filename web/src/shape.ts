// Pure data shaping for the dashboard: results, tables and schemas into what the plots, tables
// and forms draw. No DOM here, so all of it is unit-tested (tests/unit).

export type Cell = number | string | boolean | null;
export interface Table {
  columns: string[];
  rows: Cell[][];
}
// uPlot's aligned data: x first, then one array per series, null where a series has no point.
export type Aligned = [number[], ...(number | null)[][]];

export function isNum(v: unknown): v is number {
  return typeof v === 'number' && Number.isFinite(v);
}

export function isTable(v: unknown): v is Table {
  if (typeof v !== 'object' || v === null) return false;
  const t = v as Partial<Table>;
  return Array.isArray(t.columns) && Array.isArray(t.rows) && t.columns.every((c) => typeof c === 'string');
}

// One column of a table as numbers (booleans as 0/1, everything else null).
export function column(t: Table, name: string): (number | null)[] {
  const i = t.columns.indexOf(name);
  if (i < 0) throw new Error(`no column ${name}`);
  return t.rows.map((r) => {
    const v = r[i];
    if (typeof v === 'boolean') return v ? 1 : 0;
    return isNum(v) ? v : null;
  });
}

// Several (x, y) series on one x axis: the union of the xs, sorted, each y null where its series
// has no sample (what uPlot draws as gaps, spanGaps joins them).
export function align(series: { x: (number | null)[]; y: (number | null)[] }[]): Aligned {
  const xs = new Set<number>();
  for (const s of series) for (const x of s.x) if (isNum(x)) xs.add(x);
  const x = [...xs].sort((a, b) => a - b);
  const index = new Map(x.map((v, i) => [v, i]));
  const ys = series.map((s) => {
    const y: (number | null)[] = new Array(x.length).fill(null);
    s.x.forEach((xv, k) => {
      if (isNum(xv)) y[index.get(xv)!] = isNum(s.y[k]) ? s.y[k] : null;
    });
    return y;
  });
  return [x, ...ys];
}

function csvCell(v: Cell | undefined): string {
  if (v === null || v === undefined) return '';
  const s = String(v);
  return /[",\n\r]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
}

export function toCsv(headers: string[], rows: Cell[][]): string {
  return [headers, ...rows].map((r) => r.map(csvCell).join(',')).join('\n') + '\n';
}

// Aligned data (column-major) as CSV rows.
export function alignedCsv(headers: string[], data: (number | null)[][]): string {
  const n = data[0]?.length ?? 0;
  const rows: Cell[][] = [];
  for (let i = 0; i < n; ++i) rows.push(data.map((c) => c[i] ?? null));
  return toCsv(headers, rows);
}

// mission_check: torque vs tension of every pitch/yaw case, the margin x requirement torque of
// each, the tension found (null when unreachable) and which case binds.
export interface MissionCase {
  name: string;
  tension: (number | null)[];
  torque: (number | null)[];
  requiredTorque: number;
  requiredTension: number | null;
  binding: boolean;
}
export function missionCases(result: any): MissionCase[] {
  const binding = result?.binding?.pitch_yaw;
  return (result?.pitch_yaw ?? []).map((c: any) => ({
    name: String(c.case),
    tension: column(c.curve, 'tension_n'),
    torque: column(c.curve, 'torque_nm'),
    requiredTorque: c.required_torque_nm,
    requiredTension: isNum(c.required_tension_n) ? c.required_tension_n : null,
    binding: c.case === binding,
  }));
}

// motor_run: which plot a limit belongs on, by its unit.
export function limitsByUnit(result: any): Record<string, { name: string; limit: number; exceeded: boolean }[]> {
  const out: Record<string, { name: string; limit: number; exceeded: boolean }[]> = {};
  for (const l of result?.limits ?? []) {
    if (!isNum(l.limit)) continue;
    (out[l.unit] ??= []).push({ name: l.name, limit: l.limit, exceeded: !!l.exceeded });
  }
  return out;
}

// Every {columns, rows} table and every numeric array in a result, by JSON pointer: the generic
// view of kinds without a dedicated plot.
export function findTables(value: unknown, path = ''): { path: string; table: Table }[] {
  if (isTable(value)) return [{ path, table: value }];
  const out: { path: string; table: Table }[] = [];
  if (Array.isArray(value)) {
    if (value.length > 1 && value.every(isNum)) {
      return [{ path, table: { columns: ['index', 'value'], rows: value.map((v, i) => [i, v]) } }];
    }
    value.forEach((v, i) => out.push(...findTables(v, `${path}/${i}`)));
  } else if (typeof value === 'object' && value !== null) {
    for (const [k, v] of Object.entries(value)) out.push(...findTables(v, `${path}/${k.replace(/~/g, '~0').replace(/\//g, '~1')}`));
  }
  return out;
}

// Sorted copy of rows by one column: numbers by value, then strings, nulls last either way.
export function sortRows(rows: Cell[][], col: number, descending: boolean): Cell[][] {
  const rank = (v: Cell) => (v === null ? 2 : typeof v === 'number' ? 0 : 1);
  return [...rows].sort((a, b) => {
    const ra = rank(a[col]), rb = rank(b[col]);
    if (ra !== rb || ra === 2) return ra - rb;
    const va = a[col] as number | string, vb = b[col] as number | string;
    const c = va < vb ? -1 : va > vb ? 1 : 0;
    return descending ? -c : c;
  });
}

export function distinct(values: Cell[]): Cell[] {
  const seen = new Map<string, Cell>();
  for (const v of values) seen.set(JSON.stringify(v), v);
  return [...seen.values()].sort((a, b) => (isNum(a) && isNum(b) ? a - b : String(a).localeCompare(String(b))));
}

// Rows of a sweep table whose fixed axes have the chosen values.
export function filterRows(t: Table, fixed: Record<string, Cell>): Cell[][] {
  const idx = Object.entries(fixed).map(([k, v]) => [t.columns.indexOf(k), JSON.stringify(v)] as const);
  return t.rows.filter((r) => idx.every(([i, v]) => i < 0 || JSON.stringify(r[i]) === v));
}

// Sweep line plot: y over the x axis, one line per value of the group axis.
export function sweepLines(t: Table, x: string, group: string | null, y: string, fixed: Record<string, Cell> = {}) {
  const rows = filterRows(t, fixed);
  const xi = t.columns.indexOf(x), yi = t.columns.indexOf(y), gi = group ? t.columns.indexOf(group) : -1;
  const groups = gi < 0 ? [null] : distinct(rows.map((r) => r[gi]));
  const series = groups.map((g) => {
    const mine = rows.filter((r) => gi < 0 || JSON.stringify(r[gi]) === JSON.stringify(g));
    const num = (v: Cell) => (typeof v === 'boolean' ? (v ? 1 : 0) : isNum(v) ? v : null);
    return { label: gi < 0 ? y : `${group} = ${g}`, x: mine.map((r) => num(r[xi])), y: mine.map((r) => num(r[yi])) };
  });
  return { labels: series.map((s) => s.label), data: align(series) };
}

// Heatmap over two axes: distinct x and y values and the cell values (first row per cell after
// the fixed axes); strings (e.g. pass/fail) become categories.
export interface Heat {
  xs: Cell[];
  ys: Cell[];
  values: (number | null)[][]; // [y][x]
  categories: string[] | null; // values index into this when the column is categorical
  min: number;
  max: number;
}
export function heatmap(t: Table, x: string, y: string, v: string, fixed: Record<string, Cell> = {}): Heat {
  const rows = filterRows(t, fixed);
  const xi = t.columns.indexOf(x), yi = t.columns.indexOf(y), vi = t.columns.indexOf(v);
  const xs = distinct(rows.map((r) => r[xi])), ys = distinct(rows.map((r) => r[yi]));
  const categorical = rows.some((r) => typeof r[vi] === 'string' || typeof r[vi] === 'boolean');
  const categories = categorical ? (distinct(rows.map((r) => r[vi]).filter((c) => c !== null)).map(String)) : null;
  const key = (c: Cell) => JSON.stringify(c);
  const xk = new Map(xs.map((c, i) => [key(c), i])), yk = new Map(ys.map((c, i) => [key(c), i]));
  const values = ys.map(() => xs.map(() => null as number | null));
  let min = Infinity, max = -Infinity;
  for (const r of rows) {
    const cx = xk.get(key(r[xi]))!, cy = yk.get(key(r[yi]))!;
    if (values[cy][cx] !== null) continue;
    const raw = r[vi];
    const val = categories ? (raw === null ? null : categories.indexOf(String(raw))) : isNum(raw) ? raw : null;
    values[cy][cx] = val;
    if (val !== null) { min = Math.min(min, val); max = Math.max(max, val); }
  }
  return { xs, ys, values, categories, min: isFinite(min) ? min : 0, max: isFinite(max) ? max : 1 };
}

// Viridis-like ramp, t in [0, 1].
const RAMP = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
export function rampColor(t: number): string {
  const u = Math.min(1, Math.max(0, isNum(t) ? t : 0)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(u)), f = u - i;
  const c = RAMP[i].map((a, k) => Math.round(a + (RAMP[i + 1][k] - a) * f));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}
export function categoryColor(name: string, i: number): string {
  if (/^(pass|true|succeeded)$/i.test(name)) return '#1a7f37';
  if (/^(fail|false|failed)$/i.test(name)) return '#cf222e';
  return ['#0969da', '#8250df', '#bf8700', '#57606a'][i % 4];
}

// Unit of a field from its SI suffix (the API's naming rule).
const UNITS: [RegExp, string][] = [
  [/_m_s2$/, 'm/s²'], [/_nm$/, 'N·m'], [/_n$/, 'N'], [/_m2$/, 'm²'], [/_mm4$/, 'mm⁴'], [/_m$/, 'm'],
  [/_deg$/, 'deg'], [/_rad$/, 'rad'], [/_s$/, 's'], [/_au$/, 'AU'], [/_pa$/, 'Pa'], [/_a$/, 'A'], [/_v$/, 'V'],
  [/_w$/, 'W'], [/_pct$/, '%'], [/_kg$/, 'kg'],
];
export function unitOf(name: string): string {
  for (const [re, u] of UNITS) if (re.test(name)) return u;
  return '';
}

// Form fields from a kind's spec JSON Schema: its top-level properties.
export type FieldKind = 'number' | 'integer' | 'boolean' | 'enum' | 'string' | 'json';
export interface Field {
  name: string;
  kind: FieldKind;
  options?: string[];
  def?: unknown;
  min?: number;
  max?: number;
  exclusiveMin?: boolean;
  exclusiveMax?: boolean;
  unit: string;
  description: string;
  required: boolean;
  hasPreset: boolean; // an object field that takes {"preset": name, ...overrides}
}
function resolve(schema: any, root: any): any {
  let s = schema;
  for (let guard = 0; s && typeof s.$ref === 'string' && guard < 8; ++guard) {
    const m = /#\/\$defs\/(.+)$/.exec(s.$ref);
    const target = m ? root?.$defs?.[m[1]] : undefined;
    if (!target) break;
    s = { ...target, ...s, $ref: undefined };
  }
  return s ?? {};
}
export function schemaFields(schema: any): Field[] {
  const required = new Set<string>(schema?.required ?? []);
  return Object.entries(schema?.properties ?? {}).map(([name, raw]) => {
    const p = resolve(raw, schema);
    const types: string[] = Array.isArray(p.type) ? p.type : p.type ? [p.type] : [];
    let kind: FieldKind = 'json';
    if (Array.isArray(p.enum) && p.enum.every((e: unknown) => typeof e === 'string')) kind = 'enum';
    else if (types.length === 1 && ['number', 'integer', 'boolean', 'string'].includes(types[0])) kind = types[0] as FieldKind;
    else if (types.includes('string') && typeof p.default === 'string') kind = 'string'; // preset name or object
    return {
      name, kind, options: kind === 'enum' ? p.enum : undefined, def: p.default,
      min: p.minimum ?? p.exclusiveMinimum, max: p.maximum ?? p.exclusiveMaximum,
      exclusiveMin: p.minimum === undefined && p.exclusiveMinimum !== undefined,
      exclusiveMax: p.maximum === undefined && p.exclusiveMaximum !== undefined,
      unit: unitOf(name), description: p.description ?? '', required: required.has(name),
      hasPreset: p.properties?.preset !== undefined,
    };
  });
}

// A spec from the form's raw strings: empty means "leave to the server's default"; JSON fields
// and strings that look like JSON objects are parsed. Local parse errors come back by field.
export function specFromForm(fields: Field[], raw: Record<string, string>): { spec: Record<string, unknown>; errors: Record<string, string> } {
  const spec: Record<string, unknown> = {}, errors: Record<string, string> = {};
  for (const f of fields) {
    const text = (raw[f.name] ?? '').trim();
    if (text === '') continue;
    if (f.kind === 'number' || f.kind === 'integer') {
      const v = Number(text);
      if (!Number.isFinite(v) || (f.kind === 'integer' && !Number.isInteger(v))) errors[f.name] = `must be ${f.kind === 'integer' ? 'an integer' : 'a number'}`;
      else spec[f.name] = v;
    } else if (f.kind === 'boolean') spec[f.name] = text === 'true';
    else if (f.kind === 'json' || (f.kind === 'string' && /^[[{]/.test(text))) {
      try { spec[f.name] = JSON.parse(text); } catch { errors[f.name] = 'is not valid JSON'; }
    } else spec[f.name] = text;
  }
  return { spec, errors };
}

// A 422's errors by top-level spec field: "/spec/boom/length_m" → boom: "/length_m: must be > 0".
export function errorsByField(problem: any): { fields: Record<string, string[]>; other: string[] } {
  const fields: Record<string, string[]> = {}, other: string[] = [];
  for (const e of problem?.errors ?? []) {
    const m = /^\/spec\/([^/]+)(.*)$/.exec(String(e.path));
    if (m) (fields[m[1]] ??= []).push(m[2] ? `${m[2]}: ${e.message}` : e.message);
    else other.push(`${e.path}: ${e.message}`);
  }
  return { fields, other };
}

export function formatEta(s: number | null | undefined): string {
  if (!isNum(s)) return '';
  if (s < 60) return `${Math.ceil(s)} s left`;
  if (s < 3600) return `${Math.floor(s / 60)} min ${Math.round(s % 60)} s left`;
  return `${Math.floor(s / 3600)} h ${Math.round((s % 3600) / 60)} min left`;
}

// Route state in the URL hash: "#/runs?kind=x&state=y" → {page: "runs", params}.
export function parseRoute(hash: string): { page: string; id: string | null; params: URLSearchParams } {
  const h = hash.replace(/^#\/?/, '');
  const q = h.indexOf('?');
  const path = (q < 0 ? h : h.slice(0, q)).split('/').filter(Boolean).map(decodeURIComponent);
  return { page: path[0] ?? 'runs', id: path[1] ?? null, params: new URLSearchParams(q < 0 ? '' : h.slice(q + 1)) };
}
export function buildRoute(page: string, id: string | null, params: Record<string, string | undefined | null> = {}): string {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params)) if (v !== undefined && v !== null && v !== '') q.set(k, v);
  const qs = q.toString();
  return `#/${page}${id ? '/' + encodeURIComponent(id) : ''}${qs ? '?' + qs : ''}`;
}

// A polynomial with ascending coefficients, c0 + c1 x + c2 x² + … (the API's order), by Horner.
export function polyval(c: number[], x: number): number {
  let y = 0;
  for (let i = c.length - 1; i >= 0; --i) y = y * x + c[i];
  return y;
}

// fk_poly: each chosen fit against the samples it was fitted on (the data table of its node
// set), sorted by x, with the fit evaluated at each sample and the residual data − fit.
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
export function fkFitViews(result: any): FitView[] {
  const out: FitView[] = [];
  for (const c of result?.chosen ?? []) {
    const f = c.fit;
    const table: Table | undefined = (result.data ?? []).find((d: any) => d.nodes === f?.nodes)?.table;
    if (!f || !table || !table.columns.includes(f.x) || !table.columns.includes(f.y)) continue;
    const xc = column(table, f.x), yc = column(table, f.y);
    const pts = xc.map((x, i) => [x, yc[i]] as const).filter((p): p is readonly [number, number] => isNum(p[0]) && isNum(p[1])).sort((a, b) => a[0] - b[0]);
    const fit = pts.map(([x]) => polyval(f.coefficients, x));
    out.push({
      y: f.y, x: f.x, order: f.order, nodes: f.nodes, equation: String(c.equation ?? ''), r2: isNum(f.r2) ? f.r2 : null,
      xs: pts.map((p) => p[0]), data: pts.map((p) => p[1]), fit, residual: pts.map((p, i) => p[1] - fit[i]),
    });
  }
  return out;
}

// nn_fk: the training curve, from the result once done or from the live report while training.
export function trainingCurve(job: any, result: any): Aligned | null {
  const t = result?.training_curve ?? job?.live?.curve;
  if (!isTable(t) || !t.rows.length) return null;
  return [column(t, 'epoch') as number[], column(t, 'training_loss'), column(t, 'validation_loss')];
}

// nn_fk: validation RMSE per output (rows) and validation distribution (columns), units from
// the output names; the mean over outputs last.
export function rmseTable(rmse: any): Table {
  const dists = Object.keys(rmse ?? {});
  const outputs = dists.length ? Object.keys(rmse[dists[0]]).filter((k) => k !== 'samples' && k !== 'mean') : [];
  const rows: Cell[][] = [...outputs, 'mean'].map((o) => [o, ...dists.map((d) => (isNum(rmse[d]?.[o]) ? rmse[d][o] : null))]);
  return { columns: ['output', ...dists.map((d) => `${d} (${rmse[d]?.samples ?? '?'} samples)`)], rows };
}

// prototype_compare: the model curve (tip deflection and load torque over motor angle, as the
// server's sweep table gives them) and the set points as measured, as simulated and as the
// thesis simulated them.
export interface PrototypeView {
  curve: { motor: number[]; tip: (number | null)[]; torque: (number | null)[] };
  measured: { motor: number[]; tip: (number | null)[]; torque: (number | null)[] };
  simulated: { motor: number[]; tip: (number | null)[]; torque: (number | null)[] };
  thesis: { motor: number[]; tip: (number | null)[]; torque: (number | null)[] };
}
export function prototypeView(result: any): PrototypeView {
  const t: Table = result?.sweep?.table ?? { columns: ['motor_rad', 'tip_deflection_m', 'torque_nm'], rows: [] };
  const motor = column(t, 'motor_rad'), tip = column(t, 'tip_deflection_m');
  // Results stored before the table had its torque column draw no torque curve.
  const torque = t.columns.includes('torque_nm') ? column(t, 'torque_nm') : motor.map(() => null);
  const keep = motor.map((_, i) => i).filter((i) => isNum(motor[i]));
  const points = (key: string) => {
    const sp = (result?.set_points ?? []).map((p: any) => p[key]).filter((p: any) => p && isNum(p.motor_rad));
    const num = (v: unknown) => (isNum(v) ? v : null);
    return { motor: sp.map((p: any) => p.motor_rad as number), tip: sp.map((p: any) => num(p.tip_deflection_m)), torque: sp.map((p: any) => num(p.torque_nm)) };
  };
  return {
    curve: {
      motor: keep.map((i) => motor[i] as number), tip: keep.map((i) => tip[i]),
      torque: keep.map((i) => torque[i]),
    },
    measured: points('measured'), simulated: points('simulated'), thesis: points('thesis_simulated'),
  };
}

// What choosing a preset (GET /v1/presets) writes into a form field: its name where the field
// takes a name, {"preset": name} where it takes an object on a preset (overrides can be added),
// else the preset's whole value.
export interface Preset {
  name: string;
  description?: string;
  value?: unknown;
}
export function presetText(f: Field, p: Preset): string {
  if (f.kind === 'string' || f.kind === 'enum') return p.name;
  if (f.hasPreset) return JSON.stringify({ preset: p.name });
  return JSON.stringify(p.value ?? {});
}
