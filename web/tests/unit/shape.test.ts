import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import {
  align,
  alignedCsv,
  buildRoute,
  column,
  errorsByField,
  formatEta,
  heatmap,
  parseRoute,
  schemaFields,
  sortRows,
  specFromForm,
  sweepLines,
  toCsv,
  unitOf,
  Table,
  presetText,
} from '../../src/shape';
import { missionCases } from '../../src/kinds/mission_check';
import { limitsByUnit } from '../../src/kinds/motor_run';
import { findTables } from '../../src/kinds/generic';
import { polyval, fkFitViews } from '../../src/kinds/fk_poly';
import { trainingCurve, rmseTable } from '../../src/kinds/nn_fk';
import { prototypeView } from '../../src/kinds/prototype_compare';

// Real results captured from the server (schemas/examples), not hand-made fixtures.
const example = (name: string) =>
  JSON.parse(readFileSync(new URL(`../../../schemas/examples/${name}`, import.meta.url), 'utf8'));

describe('align', () => {
  it('unions and sorts the xs, leaving null where a series has no sample', () => {
    const d = align([
      { x: [2, 0, 1], y: [20, 0, 10] },
      { x: [1, 3], y: [5, null] },
    ]);
    expect(d).toEqual([
      [0, 1, 2, 3],
      [0, 10, 20, null],
      [null, 5, null, null],
    ]);
  });
  it('drops non-finite xs and ys', () => {
    expect(align([{ x: [0, NaN, 1], y: [Infinity, 1, 2] }])).toEqual([
      [0, 1],
      [null, 2],
    ]);
  });
});

describe('csv', () => {
  it('quotes commas, quotes and newlines; null is empty', () => {
    expect(
      toCsv(
        ['a', 'b'],
        [
          ['x,y', null],
          ['say "hi"', 2],
        ],
      ),
    ).toBe('a,b\n"x,y",\n"say ""hi""",2\n');
  });
  it('turns column-major aligned data into rows', () => {
    expect(
      alignedCsv(
        ['t', 'v'],
        [
          [0, 1],
          [5, null],
        ],
      ),
    ).toBe('t,v\n0,5\n1,\n');
  });
});

describe('mission_check', () => {
  const r = example('mission_check.result.json');
  it('gives one torque curve per pitch/yaw case and marks the binding case', () => {
    const cases = missionCases(r);
    expect(cases.map((c) => c.name)).toEqual(r.pitch_yaw.map((c: { case: string }) => c.case));
    expect(cases.filter((c) => c.binding).map((c) => c.name)).toEqual([r.binding.pitch_yaw]);
    const bind = cases.find((c) => c.binding)!;
    expect(bind.requiredTension).toBeCloseTo(r.required_tension_n, 12);
    // margin x requirement is the torque drawn as the line
    expect(bind.requiredTorque).toBeCloseTo(
      r.margin * r.pitch_yaw.find((c: { case: string }) => c.case === r.binding.pitch_yaw).requirement_nm,
      12,
    );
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
    [0, 0.02, 30, 'pass', 79, 'succeeded'],
    [1, 0.02, 40, 'pass', 38, 'succeeded'],
    [2, 0.03, 30, 'pass', 53, 'succeeded'],
    [3, 0.03, 40, 'fail', null, 'succeeded'],
  ],
};

describe('sweeps', () => {
  it('draws one line per value of the group axis', () => {
    const l = sweepLines(sweep, '/L', '/r', 'tension_n');
    expect(l.labels).toEqual(['/r = 0.02', '/r = 0.03']);
    expect(l.data).toEqual([
      [30, 40],
      [79, 38],
      [53, null],
    ]);
  });
  it('makes a numeric heatmap with its range', () => {
    const hm = heatmap(sweep, '/L', '/r', 'tension_n');
    expect(hm.xs).toEqual([30, 40]);
    expect(hm.ys).toEqual([0.02, 0.03]);
    expect(hm.values).toEqual([
      [79, 38],
      [53, null],
    ]);
    expect([hm.min, hm.max]).toEqual([38, 79]);
    expect(hm.categories).toBeNull();
  });
  it('makes categories of a string column (pass/fail)', () => {
    const hm = heatmap(sweep, '/L', '/r', 'outcome');
    expect(hm.categories).toEqual(['fail', 'pass']);
    expect(hm.values).toEqual([
      [1, 1],
      [1, 0],
    ]);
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
    expect(by.margin).toMatchObject({
      kind: 'number',
      def: 2,
      min: 0,
      exclusiveMin: true,
      max: 1000,
      exclusiveMax: false,
    });
    expect(by.control.options).toEqual(['attitude', 'stabilization']);
    expect(by.model).toMatchObject({ kind: 'enum', options: ['cc', 'ccsub'] });
    expect(by.boom).toMatchObject({ kind: 'json', required: true });
    expect(by.spacecraft.kind).toBe('string');
    expect(by.tendon_tension_n.unit).toBe('N');
  });
  it('builds the spec, leaving empty fields to the server and reporting bad ones', () => {
    const { spec, errors } = specFromForm(fields, {
      margin: '1.5',
      elements: '2.5',
      boom: '{"preset":"solar_cruiser"}',
      spacecraft: 'solar_polar_imager',
      control: '',
    });
    expect(spec).toEqual({ margin: 1.5, boom: { preset: 'solar_cruiser' }, spacecraft: 'solar_polar_imager' });
    expect(errors).toEqual({ elements: 'must be an integer' });
    expect(specFromForm(fields, { boom: '{bad' }).errors).toEqual({ boom: 'is not valid JSON' });
  });
  it('puts a 422 error at its top-level field', () => {
    const p = {
      errors: [
        { path: '/spec/margin', message: 'must be > 0' },
        { path: '/spec/boom/length_m', message: 'must be > 0' },
        { path: '/kind', message: 'unknown' },
      ],
    };
    expect(errorsByField(p)).toEqual({
      fields: { margin: ['must be > 0'], boom: ['/length_m: must be > 0'] },
      other: ['/kind: unknown'],
    });
  });
});

describe('small things', () => {
  it('units from SI suffixes', () => {
    expect([
      unitOf('tension_n'),
      unitOf('torque_nm'),
      unitOf('length_m'),
      unitOf('gravity_m_s2'),
      unitOf('margin'),
    ]).toEqual(['N', 'N·m', 'm', 'm/s²', '']);
  });
  it('ETA text', () => {
    expect([formatEta(null), formatEta(4.2), formatEta(125), formatEta(7300)]).toEqual([
      '',
      '5 s left',
      '2 min 5 s left',
      '2 h 2 min left',
    ]);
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

describe('polyval', () => {
  it('evaluates ascending coefficients', () => {
    expect(polyval([1, 2, 3], 2)).toBe(1 + 4 + 12);
    expect(polyval([], 5)).toBe(0);
    expect(polyval([-0.5], 9)).toBe(-0.5);
  });
});

describe('fkFitViews', () => {
  const table = (rows: number[][]) => ({ columns: ['tension_n', 'x1_m', 'qw'], rows });
  const result = {
    chosen: [
      {
        y: 'x1_m',
        equation: 'x1_m = 2 T + 1',
        fit: { x: 'tension_n', y: 'x1_m', nodes: 'chebyshev', order: 1, r2: 0.99, coefficients: [1, 2] },
      },
    ],
    data: [
      { nodes: 'uniform', table: table([[0, 100, 1]]) },
      {
        nodes: 'chebyshev',
        table: table([
          [2, 5.5, 1],
          [0, 1, 1],
          [1, 3, 1],
        ]),
      },
    ],
  };
  it("takes the samples of the fit's own node set, sorted by x, with fit and residual", () => {
    const [v] = fkFitViews(result);
    expect(v.xs).toEqual([0, 1, 2]);
    expect(v.data).toEqual([1, 3, 5.5]);
    expect(v.fit).toEqual([1, 3, 5]);
    expect(v.residual).toEqual([0, 0, 0.5]);
    expect(v.nodes).toBe('chebyshev');
  });
  it('skips a fit whose data table is missing or lacks its columns', () => {
    expect(fkFitViews({ ...result, data: [result.data[0]] })).toEqual([]); // only the uniform nodes' table
    expect(fkFitViews({ ...result, data: [] })).toEqual([]);
    expect(
      fkFitViews({ chosen: [{ fit: { ...result.chosen[0].fit, x: 'cable_displacement_m' } }], data: result.data }),
    ).toEqual([]);
  });
});

describe('trainingCurve', () => {
  const curve = (rows: (number | null)[][]) => ({ columns: ['epoch', 'training_loss', 'validation_loss'], rows });
  it('uses the result once done, the live curve while training, null without either', () => {
    expect(
      trainingCurve(
        { live: { curve: curve([[1, 9, 9]]) } },
        {
          training_curve: curve([
            [1, 2, 3],
            [2, 1, null],
          ]),
        },
      ),
    ).toEqual([
      [1, 2],
      [2, 1],
      [3, null],
    ]);
    expect(trainingCurve({ live: { curve: curve([[1, 9, 8]]) } }, null)).toEqual([[1], [9], [8]]);
    expect(trainingCurve({ live: { epoch: 3 } }, null)).toBeNull();
    expect(trainingCurve({ live: { curve: curve([]) } }, null)).toBeNull();
  });
});

describe('rmseTable', () => {
  it('has one row per output, the mean last, one column per distribution', () => {
    const t = rmseTable({
      uniform_random: { x1_m: 1, qw: 2, mean: 1.5, samples: 40 },
      chebyshev_random: { x1_m: 3, qw: 4, mean: 3.5, samples: 20 },
    });
    expect(t.columns).toEqual(['output', 'uniform_random (40 samples)', 'chebyshev_random (20 samples)']);
    expect(t.rows).toEqual([
      ['x1_m', 1, 3],
      ['qw', 2, 4],
      ['mean', 1.5, 3.5],
    ]);
    expect(rmseTable(undefined).rows).toEqual([['mean']]);
  });
});

describe('prototypeView', () => {
  it('takes the model torque from the sweep table and the set points by source', () => {
    const v = prototypeView({
      sweep: {
        table: {
          columns: ['tension_n', 'motor_rad', 'tip_deflection_m', 'torque_nm'],
          rows: [
            [0, 0, 0, 0],
            [4, 1, 0.1, 2],
            [8, null, 0.2, 4],
          ],
        },
      },
      set_points: [
        {
          measured: { motor_rad: 1, tip_deflection_m: 0.05, torque_nm: 1.5 },
          simulated: { motor_rad: 1, tip_deflection_m: 0.1, torque_nm: 2 },
          thesis_simulated: null,
        },
      ],
    });
    expect(v.curve).toEqual({ motor: [0, 1], tip: [0, 0.1], torque: [0, 2] });
    expect(v.measured).toEqual({ motor: [1], tip: [0.05], torque: [1.5] });
    expect(v.simulated.torque).toEqual([2]);
    expect(v.thesis.motor).toEqual([]);
  });
});

describe('fkFitViews on a real fk_poly result', () => {
  it("reproduces each chosen fit's R² from its data (coefficient order and node set are right)", () => {
    const r = example('fk_poly.result.json');
    const views = fkFitViews(r);
    expect(views.length).toBe(r.chosen.length);
    for (const v of views) {
      const mean = v.data.reduce((a, b) => a + b, 0) / v.data.length;
      const ssTot = v.data.reduce((a, y) => a + (y - mean) ** 2, 0);
      const ssRes = v.residual.reduce((a, e) => a + e * e, 0);
      expect(1 - ssRes / ssTot).toBeCloseTo(v.r2!, 6);
    }
  });
});

describe('presetText', () => {
  const fields = Object.fromEntries(
    schemaFields({
      properties: {
        spacecraft: { type: ['string', 'object'], default: 'solar_cruiser' },
        boom: { $ref: '#/$defs/common.boom' },
        film: { type: 'object', properties: { thickness_m: { type: 'number' } } },
      },
      $defs: {
        'common.boom': {
          type: 'object',
          properties: { preset: { enum: ['solar_cruiser', 'tape_trac_1m'] }, length_m: { type: 'number' } },
        },
      },
    }).map((f) => [f.name, f]),
  );
  const preset = { name: 'tape_trac_1m', description: 'd', value: { length_m: 1 } };
  it('writes the name into a name field, {preset} into an object on a preset, else the value', () => {
    expect(fields.boom.hasPreset).toBe(true);
    expect(fields.film.hasPreset).toBe(false);
    expect(presetText(fields.spacecraft, preset)).toBe('tape_trac_1m');
    expect(presetText(fields.boom, preset)).toBe('{"preset":"tape_trac_1m"}');
    expect(presetText(fields.film, preset)).toBe('{"length_m":1}');
  });
});

describe('schemaFields order', () => {
  it("keeps the kind's spec_order, required fields first", () => {
    const schema = {
      required: ['c'],
      properties: { a: { type: 'number' }, b: { type: 'number' }, c: { type: 'number' }, d: { type: 'number' } },
    };
    expect(schemaFields(schema, ['b', 'c', 'a']).map((x) => x.name)).toEqual(['c', 'b', 'a', 'd']);
    expect(schemaFields(schema).map((x) => x.name)).toEqual(['c', 'a', 'b', 'd']);
  });
});
