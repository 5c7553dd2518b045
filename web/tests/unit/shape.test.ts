import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import {
  align, alignedCsv, buildRoute, column, errorsByField, findTables, formatEta, heatmap, limitsByUnit,
  missionCases, parseRoute, schemaFields, sortRows, specFromForm, sweepLines, toCsv, unitOf, Table,
} from '../../src/shape';

// Real results captured from the server (schemas/examples), not hand-made fixtures.
const example = (name: string) => JSON.parse(readFileSync(new URL(`../../../schemas/examples/${name}`, import.meta.url), 'utf8'));

describe('align', () => {
  it('unions and sorts the xs, leaving null where a series has no sample', () => {
    const d = align([{ x: [2, 0, 1], y: [20, 0, 10] }, { x: [1, 3], y: [5, null] }]);
    expect(d).toEqual([[0, 1, 2, 3], [0, 10, 20, null], [null, 5, null, null]]);
  });
  it('drops non-finite xs and ys', () => {
    expect(align([{ x: [0, NaN, 1], y: [Infinity, 1, 2] }])).toEqual([[0, 1], [null, 2]]);
  });
});

describe('csv', () => {
  it('quotes commas, quotes and newlines; null is empty', () => {
    expect(toCsv(['a', 'b'], [['x,y', null], ['say "hi"', 2]])).toBe('a,b\n"x,y",\n"say ""hi""",2\n');
  });
  it('turns column-major aligned data into rows', () => {
    expect(alignedCsv(['t', 'v'], [[0, 1], [5, null]])).toBe('t,v\n0,5\n1,\n');
  });
});

describe('mission_check', () => {
  const r = example('mission_check.result.json');
  it('gives one torque curve per pitch/yaw case and marks the binding case', () => {
    const cases = missionCases(r);
    expect(cases.map((c) => c.name)).toEqual(r.pitch_yaw.map((c: any) => c.case));
    expect(cases.filter((c) => c.binding).map((c) => c.name)).toEqual([r.binding.pitch_yaw]);
    const bind = cases.find((c) => c.binding)!;
    expect(bind.requiredTension).toBeCloseTo(r.required_tension_n, 12);
    // margin x requirement is the torque drawn as the line
    expect(bind.requiredTorque).toBeCloseTo(r.margin * r.pitch_yaw.find((c: any) => c.case === r.binding.pitch_yaw).requirement_nm, 12);
    expect(bind.tension.length).toBe(r.pitch_yaw[0].curve.rows.length);
    expect(bind.torque.every((v) => typeof v === 'number')).toBe(true);
  });
});

describe('motor_run', () => {
  const r = example('motor_run.result.json');
  it('groups the hardware limits by unit for the current and power plots', () => {
    const by = limitsByUnit(r);
    expect(by.A.map((l) => l.name)).toContain('safe_current');
    expect(Object.values(by).flat().length).toBe(r.limits.length);
  });
  it('reads series columns by name', () => {
    expect(column(r.series, 't_s')[0]).toBe(0);
    expect(() => column(r.series, 'nope')).toThrow();
  });
});

describe('findTables', () => {
  it('finds every {columns, rows} table and numeric array by JSON pointer', () => {
    const paths = findTables(example('tension_sweep.result.json')).map((t) => t.path);
    expect(paths).toEqual(['/sweeps/0/table']);
    const mc = findTables(example('mission_check.result.json')).map((t) => t.path);
    expect(mc).toContain('/pitch_yaw/0/curve');
    expect(findTables({ 'a/b': [1, 2, 3] })[0].path).toBe('/a~1b');
  });
});

const sweep: Table = {
  columns: ['index', '/r', '/L', 'outcome', 'tension_n', 'state'],
  rows: [
    [0, 0.02, 30, 'pass', 79, 'succeeded'], [1, 0.02, 40, 'pass', 38, 'succeeded'],
    [2, 0.03, 30, 'pass', 53, 'succeeded'], [3, 0.03, 40, 'fail', null, 'succeeded'],
  ],
};

describe('sweeps', () => {
  it('draws one line per value of the group axis', () => {
    const l = sweepLines(sweep, '/L', '/r', 'tension_n');
    expect(l.labels).toEqual(['/r = 0.02', '/r = 0.03']);
    expect(l.data).toEqual([[30, 40], [79, 38], [53, null]]);
  });
  it('makes a numeric heatmap with its range', () => {
    const hm = heatmap(sweep, '/L', '/r', 'tension_n');
    expect(hm.xs).toEqual([30, 40]);
    expect(hm.ys).toEqual([0.02, 0.03]);
    expect(hm.values).toEqual([[79, 38], [53, null]]);
    expect([hm.min, hm.max]).toEqual([38, 79]);
    expect(hm.categories).toBeNull();
  });
  it('makes categories of a string column (pass/fail)', () => {
    const hm = heatmap(sweep, '/L', '/r', 'outcome');
    expect(hm.categories).toEqual(['fail', 'pass']);
    expect(hm.values).toEqual([[1, 1], [1, 0]]);
  });
  it('holds the other axes at a chosen value', () => {
    const hm = heatmap(sweep, '/L', 'index', 'tension_n', { '/r': 0.03 });
    expect(hm.ys).toEqual([2, 3]);
  });
  it('sorts numbers, then strings, nulls last in both directions', () => {
    const rows = [[3], [null], ['b'], [1], ['a']];
    expect(sortRows(rows, 0, false).map((r) => r[0])).toEqual([1, 3, 'a', 'b', null]);
    expect(sortRows(rows, 0, true).map((r) => r[0])).toEqual([3, 1, 'b', 'a', null]);
  });
});

describe('forms from JSON Schema', () => {
  const schema = {
    required: ['boom'],
    properties: {
      margin: { type: 'number', exclusiveMinimum: 0, maximum: 1000, default: 2 },
      control: { enum: ['attitude', 'stabilization'], default: 'attitude' },
      elements: { type: 'integer', minimum: 1 },
      spacecraft: { type: ['string', 'object'], default: 'solar_cruiser' },
      boom: { $ref: '#/$defs/common.boom' },
      model: { $ref: '#/$defs/common.statics_model' },
      tendon_tension_n: { type: 'number' },
    },
    $defs: { 'common.boom': { type: 'object' }, 'common.statics_model': { enum: ['cc', 'ccsub'] } },
  };
  const fields = schemaFields(schema);
  const by = Object.fromEntries(fields.map((f) => [f.name, f]));
  it('maps types, enums through $ref, bounds, units and required', () => {
    expect(by.margin).toMatchObject({ kind: 'number', def: 2, min: 0, exclusiveMin: true, max: 1000, exclusiveMax: false });
    expect(by.control.options).toEqual(['attitude', 'stabilization']);
    expect(by.model).toMatchObject({ kind: 'enum', options: ['cc', 'ccsub'] });
    expect(by.boom).toMatchObject({ kind: 'json', required: true });
    expect(by.spacecraft.kind).toBe('string');
    expect(by.tendon_tension_n.unit).toBe('N');
  });
  it('builds the spec, leaving empty fields to the server and reporting bad ones', () => {
    const { spec, errors } = specFromForm(fields, { margin: '1.5', elements: '2.5', boom: '{"preset":"solar_cruiser"}', spacecraft: 'solar_polar_imager', control: '' });
    expect(spec).toEqual({ margin: 1.5, boom: { preset: 'solar_cruiser' }, spacecraft: 'solar_polar_imager' });
    expect(errors).toEqual({ elements: 'must be an integer' });
    expect(specFromForm(fields, { boom: '{bad' }).errors).toEqual({ boom: 'is not valid JSON' });
  });
  it('puts a 422 error at its top-level field', () => {
    const p = { errors: [{ path: '/spec/margin', message: 'must be > 0' }, { path: '/spec/boom/length_m', message: 'must be > 0' }, { path: '/kind', message: 'unknown' }] };
    expect(errorsByField(p)).toEqual({ fields: { margin: ['must be > 0'], boom: ['/length_m: must be > 0'] }, other: ['/kind: unknown'] });
  });
});

describe('small things', () => {
  it('units from SI suffixes', () => {
    expect([unitOf('tension_n'), unitOf('torque_nm'), unitOf('length_m'), unitOf('gravity_m_s2'), unitOf('margin')]).toEqual(['N', 'N·m', 'm', 'm/s²', '']);
  });
  it('ETA text', () => {
    expect([formatEta(null), formatEta(4.2), formatEta(125), formatEta(7300)]).toEqual(['', '5 s left', '2 min 5 s left', '2 h 2 min left']);
  });
  it('routes round-trip through the hash', () => {
    const hash = buildRoute('runs', null, { kind: 'motor_run', tag: 'a b', cursor: '' });
    expect(hash).toBe('#/runs?kind=motor_run&tag=a+b');
    const r = parseRoute(hash);
    expect([r.page, r.id, r.params.get('tag'), r.params.has('cursor')]).toEqual(['runs', null, 'a b', false]);
    expect(parseRoute(buildRoute('run', 'j01x'))).toMatchObject({ page: 'run', id: 'j01x' });
    expect(parseRoute('').page).toBe('runs');
  });
});
