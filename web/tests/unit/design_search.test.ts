// The design_search page's shaping on the committed example request and result.
import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import {
  atPointer,
  feasibleRegions,
  planePoints,
  searchOverlay,
  searchSpec,
  sensitivityRows,
  tracePlots,
  type SearchResult,
} from '../../src/kinds/design_search';
import { cellPosition } from '../../src/shape';

const example = (name: string) =>
  JSON.parse(readFileSync(new URL(`../../../schemas/examples/${name}`, import.meta.url), 'utf8'));
const request = example('design_search.request.json');
const result: SearchResult = example('design_search.result.json');
const spec = searchSpec(request.spec);

describe('searchSpec', () => {
  it('reads variables with their units and constraints by trace column', () => {
    expect(spec.variables).toEqual([
      { name: 'r', paths: ['/spacecraft/boom/cable_radius_m'], min: 0.005, max: 0.05, unit: 'm' },
    ]);
    expect(spec.constraints).toEqual([
      { column: 'sc/outcome', min: null, max: null },
      { column: 'sc/required_tension_n', min: null, max: 90 },
    ]);
  });
  it('survives a spec it cannot read', () => {
    expect(searchSpec(null)).toEqual({ variables: [], constraints: [], evaluations: [] });
  });
});

describe('tracePlots', () => {
  const plots = tracePlots(result, spec);
  it('plots each numeric column over the evaluation, feasible and infeasible apart', () => {
    expect(plots.map((p) => [p.column, p.label])).toEqual([
      ['r', 'r [m]'],
      ['sc/required_tension_n', 'sc/required_tension_n [N]'],
    ]);
    const r = plots[0];
    expect(r.evaluation).toEqual(result.trace.rows.map((row) => row[0]));
    // evaluation 0 (r = 0.005) fails: infeasible only
    expect([r.feasible[0], r.infeasible[0]]).toEqual([null, 0.005]);
    expect([r.feasible[1], r.infeasible[1]]).toEqual([0.05, null]);
  });
  it("draws the constraint's limit and marks the answer's row", () => {
    const t = plots[1];
    expect(t.limits).toEqual([{ value: 90, label: 'limit sc/required_tension_n ≤ 90 N' }]);
    expect(plots[0].answer?.y).toBe(result.optimum!.r);
    expect(t.answer?.y).toBeCloseTo(89.99973894239429, 9);
  });
});

describe('sensitivityRows', () => {
  it('gives the objective and each binding constraint per variable', () => {
    expect(sensitivityRows(result, ['r'])).toEqual([
      ['objective', 1.000000000000229],
      ['sc/required_tension_n <= 90', -4684.758063395595],
    ]);
  });
});

describe('two variables', () => {
  const two = {
    ...result,
    optimum: { L: 40, r: 0.04 },
    trace: {
      columns: ['evaluation', 'L', 'r', 'feasible'],
      rows: [
        [0, 30, 0.02, false],
        [1, 60, 0.04, true],
        [2, 40, 0.04, true],
      ],
    },
  } as SearchResult;
  const spec2 = searchSpec({
    evaluate: [{ name: 'sc', base: { spacecraft: { boom: { length_m: 29 } } } }],
    variables: [
      { name: 'L', path: '/spacecraft/boom/length_m', min: 30, max: 60 },
      { name: 'r', path: '/spacecraft/boom/cable_radius_m', min: 0.02, max: 0.04 },
    ],
  });
  it('puts the evaluations on the plane', () => {
    expect(planePoints(two, spec2)).toEqual([
      { x: 30, y: 0.02, feasible: false },
      { x: 60, y: 0.04, feasible: true },
      { x: 40, y: 0.04, feasible: true },
    ]);
  });
  it('shades each cell as its nearest evaluation, feasible or infeasible', () => {
    const regions = feasibleRegions(planePoints(two, spec2), [30, 60], [0.02, 0.04], 2, 1);
    // 2 x 2 cells: the bottom row is nearest (30, 0.02) (a tie at the right one goes to the
    // first evaluation), infeasible; the top row is nearest the feasible ones: a rectangle each
    expect(regions.map((r) => [r.kind, r.x0, r.x1, r.y0, r.y1])).toEqual([
      ['infeasible', 30, 60, 0.02, 0.03],
      ['feasible', 30, 60, 0.03, 0.04],
    ]);
  });
  it('leaves blank the cells no evaluation is near', () => {
    // 4 x 4 cells, reach 0.2 of the ranges: only the cells next to an evaluation are shaded
    const regions = feasibleRegions(planePoints(two, spec2), [30, 60], [0.02, 0.04], 4, 0.2);
    expect(regions.map((r) => [r.kind, r.x0, r.x1, r.y0, r.y1])).toEqual([
      ['infeasible', 30, 37.5, 0.02, 0.025],
      ['feasible', 37.5, 45, 0.035, 0.04],
      ['feasible', 52.5, 60, 0.035, 0.04],
    ]);
  });
  it('overlays a sweep heatmap over the same pointers, a fixed axis from the base', () => {
    const o = searchOverlay(two, spec2, '/spacecraft/boom/length_m', '/spacecraft/boom/cable_radius_m', 's');
    expect(o?.marks.map((m) => m.kind)).toEqual(['infeasible', 'feasible', 'feasible', 'answer']);
    expect(o?.marks[3]).toEqual({ x: 40, y: 0.04, kind: 'answer' });
    const one = searchOverlay(result, searchSpec(request.spec), '/spacecraft/boom/cable_radius_m', '/margin', 's');
    expect(one).toBeNull(); // margin is neither varied nor a number in the base
    expect(atPointer({ a: { 'b/c': [5] } }, '/a/b~1c/0')).toBe(5);
  });
});

describe('cellPosition', () => {
  it('interpolates between cell centres and refuses names', () => {
    expect(cellPosition([30, 40, 50, 60], 45)).toBe(1.5);
    expect(cellPosition([30, 40], 70)).toBeNull();
    expect(cellPosition(['combined', 'sbir_2022'], 1)).toBeNull();
  });
});
