// nn_fk: the training curve (drawn from the live report while training) and the validation
// RMSE per output and distribution.
import { h, fmt } from '../dom';
import { Aligned, Cell, column, isNum, isTable, Table } from '../shape';
import { plot } from '../plot';
import type { Job, ResultOf } from '../types';
import type { KindView } from './registry';
import { smallTable } from './common';

export type NnFkResult = ResultOf<'nn_fk'>;

// The training curve, from the result once done or from the live report while training.
export function trainingCurve(
  job: { live?: unknown } | null,
  result: { training_curve?: unknown } | null,
): Aligned | null {
  const t = result?.training_curve ?? (job?.live as { curve?: unknown } | null | undefined)?.curve;
  if (!isTable(t) || !t.rows.length) return null;
  return [column(t, 'epoch') as number[], column(t, 'training_loss'), column(t, 'validation_loss')];
}

// Validation RMSE per output (rows) and validation distribution (columns), units from the
// output names; the mean over outputs last.
export function rmseTable(rmse: Record<string, Record<string, unknown>> | undefined): Table {
  const r = rmse ?? {};
  const dists = Object.keys(r);
  const outputs = dists.length ? Object.keys(r[dists[0]]).filter((k) => k !== 'samples' && k !== 'mean') : [];
  const rows: Cell[][] = [...outputs, 'mean'].map((o) => [
    o,
    ...dists.map((d) => {
      const v = r[d]?.[o];
      return isNum(v) ? v : null;
    }),
  ]);
  return { columns: ['output', ...dists.map((d) => `${d} (${r[d]?.samples ?? '?'} samples)`)], rows };
}

function trainingPlot(job: Job | null, r: NnFkResult | null, id: string): HTMLElement | null {
  const data = trainingCurve(job, r);
  if (!data) return null;
  return plot({
    title: 'Training curve',
    xLabel: 'epoch [-]',
    yLabel: 'loss (half-MSE, Eq 3.17) [-]',
    file: `${id}-training`,
    series: [{ label: 'training_loss' }, { label: 'validation_loss' }],
    data,
    // The loss falls by decades: on a linear axis it lies flat on zero after the first epochs.
    yLog: true,
  });
}

function views(r: NnFkResult, id: string, job: Job | null): HTMLElement[] {
  const out: HTMLElement[] = [];
  const curve = trainingPlot(job, r, id);
  if (curve) out.push(curve);
  const t = rmseTable(r.validation_rmse as Record<string, Record<string, unknown>>);
  out.push(
    h('h2', {}, 'Validation RMSE per output'),
    smallTable(t.columns, t.rows, (row) => row[0] === 'mean'),
  );
  const d = r.dataset ?? {};
  out.push(
    h(
      'p',
      {},
      `Data: ${d.training ?? '?'} training and ${d.validation ?? '?'} validation samples (${d.distribution ?? ''}), ${d.unconverged ?? 0} unconverged dropped; ${r.training?.parameters ?? '?'} parameters, ${r.training?.optimizer ?? ''}.`,
    ),
  );
  return out;
}

// While the job runs: the training curve so far.
function live(job: Job): HTMLElement[] {
  const report = job.live as
    | { curve?: unknown; epoch?: number; epochs?: number; training_loss?: number; validation_loss?: number }
    | null
    | undefined;
  if (!report?.curve) return [];
  const p = trainingPlot(job, null, job.id);
  return p
    ? [
        h(
          'p',
          {},
          `Epoch ${report.epoch} of ${report.epochs}: training loss ${fmt(report.training_loss)}, validation loss ${fmt(report.validation_loss)}`,
        ),
        p,
      ]
    : [];
}

export const nnFkView: KindView<NnFkResult> = {
  views,
  live,
  curve: (r) =>
    r.training_curve
      ? {
          xLabel: 'epoch [-]',
          yLabel: 'validation loss [-]',
          x: column(r.training_curve, 'epoch'),
          y: column(r.training_curve, 'validation_loss'),
        }
      : null,
};
