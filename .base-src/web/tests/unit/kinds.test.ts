import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { readableName } from '../../src/shape';
import { crossingWindow, missionCases, type MissionResult } from '../../src/kinds/mission_check';
import { polyFitSeries, type PolyFitResult } from '../../src/kinds/poly_fit';
import { kindView } from '../../src/kinds/registry';

const example = (name: string) =>
  JSON.parse(readFileSync(new URL(`../../../schemas/examples/${name}`, import.meta.url), 'utf8'));

describe('registry', () => {
  it('has a view per kind with one, the generic view otherwise', () => {
    for (const k of [
      'mission_check',
      'motor_run',
      'tension_sweep',
      'boom_statics',
      'fk_poly',
      'nn_fk',
      'assumed_modes',
      'prototype_compare',
      'poly_fit',
    ])
      expect(kindView(k).views).toBeTypeOf('function');
    expect(
      kindView('no_such_kind').curve?.({
        t: {
          columns: ['a', 'b'],
          rows: [
            [1, 2],
            [3, 4],
          ],
        },
      }),
    ).toEqual({ xLabel: 'a', yLabel: 'b', x: [1, 3], y: [2, 4] });
  });
});

describe('readableName', () => {
  it('keeps the last two pointer segments and writes the unit', () => {
    expect(readableName('/spacecraft/boom/cable_radius_m')).toBe('boom/cable_radius [m]');
    expect(readableName('/margin')).toBe('margin');
    expect(readableName('tension_n')).toBe('tension [N]');
    expect(readableName('outcome')).toBe('outcome');
  });
});

describe('mission_check crossing window', () => {
  it('holds every found tension and requirement, well inside the full range', () => {
    const r = example('mission_check.result.json') as MissionResult;
    const cases = missionCases(r);
    const w = crossingWindow(cases)!;
    for (const c of cases) {
      if (c.requiredTension !== null) {
        expect(c.requiredTension).toBeGreaterThan(w.x[0]);
        expect(c.requiredTension).toBeLessThan(w.x[1]);
      }
      expect(c.requiredTorque).toBeGreaterThan(w.y[0]);
      expect(c.requiredTorque).toBeLessThan(w.y[1]);
    }
    expect(crossingWindow(cases.map((c) => ({ ...c, requiredTension: null })))).toBeNull();
  });
});

describe('poly_fit', () => {
  it('takes the data from the spec and the residuals of the chosen (BIC) order', () => {
    const req = example('poly_fit.request.json');
    const r = example('poly_fit.result.json') as PolyFitResult;
    const [s] = polyFitSeries(req.spec, r);
    expect(s.y).toBe('a');
    expect(s.xs).toEqual(req.spec.x);
    expect(s.best).toBe(2);
    const ss = s.residual.reduce((a, e) => a + e * e, 0);
    expect(Math.sqrt(ss / s.xs.length)).toBeCloseTo(s.fits.find((f) => f.order === 2)!.rmse!, 9);
  });
});
