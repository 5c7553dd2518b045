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

// A table the document types with optional parts, as a whole table.
export function asTable(t: { columns?: string[]; rows?: Cell[][] } | null | undefined): Table {
  return { columns: t?.columns ?? [], rows: t?.rows ?? [] };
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

// Sorted copy of rows by one column: numbers by value, then strings, nulls last either way.
export function sortRows(rows: Cell[][], col: number, descending: boolean): Cell[][] {
  const rank = (v: Cell) => (v === null ? 2 : typeof v === 'number' ? 0 : 1);
  return [...rows].sort((a, b) => {
    const ra = rank(a[col]),
      rb = rank(b[col]);
    if (ra !== rb || ra === 2) return ra - rb;
    const va = a[col] as number | string,
      vb = b[col] as number | string;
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
  const xi = t.columns.indexOf(x),
    yi = t.columns.indexOf(y),
    gi = group ? t.columns.indexOf(group) : -1;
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
  const xi = t.columns.indexOf(x),
    yi = t.columns.indexOf(y),
    vi = t.columns.indexOf(v);
  const xs = distinct(rows.map((r) => r[xi])),
    ys = distinct(rows.map((r) => r[yi]));
  const categorical = rows.some((r) => typeof r[vi] === 'string' || typeof r[vi] === 'boolean');
  const categories = categorical ? distinct(rows.map((r) => r[vi]).filter((c) => c !== null)).map(String) : null;
  const key = (c: Cell) => JSON.stringify(c);
  const xk = new Map(xs.map((c, i) => [key(c), i])),
    yk = new Map(ys.map((c, i) => [key(c), i]));
  const values = ys.map(() => xs.map(() => null as number | null));
  let min = Infinity,
    max = -Infinity;
  for (const r of rows) {
    const cx = xk.get(key(r[xi]))!,
      cy = yk.get(key(r[yi]))!;
    if (values[cy][cx] !== null) continue;
    const raw = r[vi];
    const val = categories ? (raw === null ? null : categories.indexOf(String(raw))) : isNum(raw) ? raw : null;
    values[cy][cx] = val;
    if (val !== null) {
      min = Math.min(min, val);
      max = Math.max(max, val);
    }
  }
  return { xs, ys, values, categories, min: isFinite(min) ? min : 0, max: isFinite(max) ? max : 1 };
}

// Where `v` falls on a heatmap axis of sorted numeric values: a fractional cell index (0 at the
// first cell's centre), linear between neighbouring values; null off the axis, or on an axis
// with a value that is not a number (preset names).
export function cellPosition(values: Cell[], v: number): number | null {
  if (!isNum(v) || !values.length || !values.every(isNum)) return null;
  const xs = values as number[];
  if (xs.length === 1) return v === xs[0] ? 0 : null;
  for (let i = 0; i + 1 < xs.length; ++i)
    if (v >= xs[i] && v <= xs[i + 1]) return i + (v - xs[i]) / (xs[i + 1] - xs[i] || 1);
  return null;
}

// Points drawn over a heatmap (a design search's evaluations and its answer), in axis values.
export interface HeatMark {
  x: number;
  y: number;
  kind: 'feasible' | 'infeasible' | 'answer';
}
export interface HeatOverlay {
  label: string; // e.g. "search r01…: optimum and evaluations"
  marks: HeatMark[];
}

// Viridis-like ramp, t in [0, 1].
const RAMP = [
  [68, 1, 84],
  [59, 82, 139],
  [33, 145, 140],
  [94, 201, 98],
  [253, 231, 37],
];
export function rampColor(t: number): string {
  const u = Math.min(1, Math.max(0, isNum(t) ? t : 0)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(u)),
    f = u - i;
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
  [/_m_s2$/, 'm/s²'],
  [/_nm$/, 'N·m'],
  [/_n$/, 'N'],
  [/_m2$/, 'm²'],
  [/_mm4$/, 'mm⁴'],
  [/_m$/, 'm'],
  [/_deg$/, 'deg'],
  [/_rad$/, 'rad'],
  [/_s$/, 's'],
  [/_au$/, 'AU'],
  [/_pa$/, 'Pa'],
  [/_a$/, 'A'],
  [/_v$/, 'V'],
  [/_w$/, 'W'],
  [/_pct$/, '%'],
  [/_kg$/, 'kg'],
];
export function unitOf(name: string): string {
  for (const [re, u] of UNITS) if (re.test(name)) return u;
  return '';
}

// A sweep axis or column as a person reads it: the last two segments of a JSON pointer, the
// unit suffix as a unit ("/spacecraft/boom/cable_radius_m" → "boom/cable_radius [m]").
export function readableName(name: string): string {
  const segs = name.split('/').filter(Boolean);
  const tail = (segs.length ? segs.slice(-2) : [name]).join('/');
  for (const [re, u] of UNITS) if (re.test(tail)) return `${tail.replace(re, '')} [${u}]`;
  return tail;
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
// The parts of a JSON Schema (2020-12) the form reads. A kind's spec schema comes from
// GET /v1/kinds/{kind} as a plain object (the OpenAPI document types it as an open object).
export interface JsonSchema {
  $ref?: string;
  $defs?: Record<string, JsonSchema>;
  type?: string | string[];
  enum?: unknown[];
  default?: unknown;
  minimum?: number;
  maximum?: number;
  exclusiveMinimum?: number;
  exclusiveMaximum?: number;
  description?: string;
  required?: string[];
  properties?: Record<string, JsonSchema>;
}
function resolve(schema: JsonSchema | undefined, root: JsonSchema | undefined): JsonSchema {
  let s = schema;
  for (let guard = 0; s && typeof s.$ref === 'string' && guard < 8; ++guard) {
    const m = /#\/\$defs\/(.+)$/.exec(s.$ref);
    const target = m ? root?.$defs?.[m[1]] : undefined;
    if (!target) break;
    s = { ...target, ...s, $ref: undefined };
  }
  return s ?? {};
}
// In `order` (the kind's spec_order: the schema file's order, which a parsed JSON object loses),
// then any other properties in their own order; required fields first.
export function schemaFields(schema: JsonSchema | null | undefined, spec_order: string[] = []): Field[] {
  const required = new Set<string>(schema?.required ?? []);
  const props = schema?.properties ?? {};
  const order = spec_order.filter((n) => n in props);
  const names = [...order, ...Object.keys(props).filter((n) => !order.includes(n))];
  names.sort((a, b) => Number(required.has(b)) - Number(required.has(a)));
  return names.map((name) => {
    const raw = props[name];
    const p = resolve(raw, schema ?? undefined);
    const types: string[] = Array.isArray(p.type) ? p.type : p.type ? [p.type] : [];
    let kind: FieldKind = 'json';
    const options =
      Array.isArray(p.enum) && p.enum.every((e): e is string => typeof e === 'string') ? (p.enum as string[]) : null;
    if (options) kind = 'enum';
    else if (types.length === 1 && ['number', 'integer', 'boolean', 'string'].includes(types[0]))
      kind = types[0] as FieldKind;
    else if (types.includes('string') && typeof p.default === 'string') kind = 'string'; // preset name or object
    return {
      name,
      kind,
      options: kind === 'enum' && options ? options : undefined,
      def: p.default,
      min: p.minimum ?? p.exclusiveMinimum,
      max: p.maximum ?? p.exclusiveMaximum,
      exclusiveMin: p.minimum === undefined && p.exclusiveMinimum !== undefined,
      exclusiveMax: p.maximum === undefined && p.exclusiveMaximum !== undefined,
      unit: unitOf(name),
      description: p.description ?? '',
      required: required.has(name),
      hasPreset: p.properties?.preset !== undefined,
    };
  });
}

// A spec from the form's raw strings: empty means "leave to the server's default"; JSON fields
// and strings that look like JSON objects are parsed. Local parse errors come back by field.
export function specFromForm(
  fields: Field[],
  raw: Record<string, string>,
): { spec: Record<string, unknown>; errors: Record<string, string> } {
  const spec: Record<string, unknown> = {},
    errors: Record<string, string> = {};
  for (const f of fields) {
    const text = (raw[f.name] ?? '').trim();
    if (text === '') continue;
    if (f.kind === 'number' || f.kind === 'integer') {
      const v = Number(text);
      if (!Number.isFinite(v) || (f.kind === 'integer' && !Number.isInteger(v)))
        errors[f.name] = `must be ${f.kind === 'integer' ? 'an integer' : 'a number'}`;
      else spec[f.name] = v;
    } else if (f.kind === 'boolean') spec[f.name] = text === 'true';
    else if (f.kind === 'json' || (f.kind === 'string' && /^[[{]/.test(text))) {
      try {
        spec[f.name] = JSON.parse(text);
      } catch {
        errors[f.name] = 'is not valid JSON';
      }
    } else spec[f.name] = text;
  }
  return { spec, errors };
}

// A 422's errors by top-level spec field: "/spec/boom/length_m" → boom: "/length_m: must be > 0".
export function errorsByField(problem: { errors?: { path: string; message: string }[] } | null | undefined): {
  fields: Record<string, string[]>;
  other: string[];
} {
  const fields: Record<string, string[]> = {},
    other: string[] = [];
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
export function buildRoute(
  page: string,
  id: string | null,
  params: Record<string, string | undefined | null> = {},
): string {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(params)) if (v !== undefined && v !== null && v !== '') q.set(k, v);
  const qs = q.toString();
  return `#/${page}${id ? '/' + encodeURIComponent(id) : ''}${qs ? '?' + qs : ''}`;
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
