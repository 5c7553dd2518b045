// assumed_modes: the tip transient with its fitted envelope, and the equilibrium against statics.
import { h, fmt } from '../dom';
import { asTable, column, isNum } from '../shape';
import { plot, LINE_RED } from '../plot';
import type { ResultOf } from '../types';
import type { KindView } from './registry';
import { smallTable } from './common';

export type AssumedModesResult = ResultOf<'assumed_modes'>;

function views(r: AssumedModesResult, id: string): HTMLElement[] {
  const t = asTable(r.series);
  const statics = (r.statics_comparison ?? []).filter((c) => isNum(c.tip_deflection_m));
  const hlines = [
    { value: r.equilibrium_m, label: `assumed-modes equilibrium ${fmt(r.equilibrium_m)} m`, color: '#1a7f37' },
  ];
  if (statics[0] && isNum(statics[0].tip_deflection_m))
    hlines.push({
      value: statics[0].tip_deflection_m,
      label: `statics (${statics[0].model}) ${fmt(statics[0].tip_deflection_m)} m`,
      color: LINE_RED,
    });
  const out = [
    plot({
      title: 'Tip transient',
      xLabel: 'time [s]',
      yLabel: 'tip deflection [m]',
      file: `${id}-transient`,
      series: [
        { label: 'tip_m' },
        { label: 'envelope upper_m', dash: [6, 4] },
        { label: 'envelope lower_m', dash: [6, 4] },
      ],
      data: [column(t, 'time_s') as number[], column(t, 'tip_m'), column(t, 'upper_m'), column(t, 'lower_m')],
      hlines: hlines.filter((l) => isNum(l.value)),
    }),
  ];
  if (r.envelope?.message)
    out.push(
      h(
        'p',
        {},
        `Envelope: ${r.envelope.message}${r.envelope.valid ? ` (u_eq ± b·e^(−c t), b ${fmt(r.envelope.b)} m, c ${fmt(r.envelope.c)} 1/s)` : ''}`,
      ),
    );
  out.push(
    h('h2', {}, 'Equilibrium vs statics'),
    smallTable(
      [
        'model',
        'tip deflection [m]',
        'assumed modes − statics [m]',
        'beam theory − statics [m]',
        'relative difference',
      ],
      statics.map((c) =>
        [
          c.model,
          c.tip_deflection_m,
          c.assumed_modes_minus_statics_m,
          c.beam_theory_minus_statics_m,
          c.relative_difference,
        ].map((v) => v ?? null),
      ),
      () => false,
      `beam theory ${fmt(r.beam_theory_m)} m, assumed modes ${fmt(r.equilibrium_m)} m`,
    ),
  );
  return out;
}

export const assumedModesView: KindView<AssumedModesResult> = {
  views,
  curve: (r) =>
    r.series
      ? {
          xLabel: 'time [s]',
          yLabel: 'tip deflection [m]',
          x: column(asTable(r.series), 'time_s'),
          y: column(asTable(r.series), 'tip_m'),
        }
      : null,
};
