// Every kind's view, by kind name: what the run page draws for a result, what it draws while
// the job runs, and the curve the compare page overlays. A kind without an entry gets the
// generic view (every table in the result, plotted over its first column).
import type { Job, KindName, ResultOf } from '../types';
import { genericView } from './generic';
import { missionCheckView } from './mission_check';
import { motorRunView } from './motor_run';
import { tensionSweepView } from './tension_sweep';
import { boomStaticsView } from './boom_statics';
import { fkPolyView } from './fk_poly';
import { nnFkView } from './nn_fk';
import { assumedModesView } from './assumed_modes';
import { prototypeCompareView } from './prototype_compare';
import { polyFitView } from './poly_fit';
import { designSearchView } from './design_search';

// One curve of a run, for the compare overlay: [xLabel, yLabel] and the samples.
export interface Curve {
  xLabel: string;
  yLabel: string;
  x: (number | null)[];
  y: (number | null)[];
  // The run's reference lines and marked points over the same axes (a requirement, a found value).
  hlines?: { value: number; label: string }[];
  markers?: { x: number; y: number; label: string }[];
}

export interface KindView<R> {
  // The result's plots and tables (the summary line is drawn by the run page).
  views(r: R, id: string, job: Job | null): HTMLElement[];
  // While the job is queued or running: what its live report can draw.
  live?(job: Job): HTMLElement[];
  // The curve the compare page overlays.
  curve?(r: R): Curve | null;
}

// Results come from GET /v1/jobs/{id}/result of a job of that kind: the server validated them
// against the kind's result schema, so the one cast from the response's union is here.
function entry<R>(v: KindView<R>): KindView<unknown> {
  return {
    views: (r, id, job) => v.views(r as R, id, job),
    live: v.live ? (job) => v.live!(job) : undefined,
    curve: v.curve ? (r) => v.curve!(r as R) : undefined,
  };
}

const VIEWS: { [K in KindName]?: KindView<ResultOf<K>> } = {
  mission_check: missionCheckView,
  motor_run: motorRunView,
  tension_sweep: tensionSweepView,
  boom_statics: boomStaticsView,
  fk_poly: fkPolyView,
  nn_fk: nnFkView,
  assumed_modes: assumedModesView,
  prototype_compare: prototypeCompareView,
  poly_fit: polyFitView,
  design_search: designSearchView,
};

const REGISTRY = new Map<string, KindView<unknown>>(
  Object.entries(VIEWS).map(([k, v]) => [k, entry(v as KindView<unknown>)]),
);

export function kindView(kind: string): KindView<unknown> {
  return REGISTRY.get(kind) ?? entry(genericView);
}
