// tension_sweep: tip deflection and cable displacement over tension, one line per model and
// cable radius.
import { align, column } from '../shape';
import { plot } from '../plot';
import type { ResultOf } from '../types';
import type { KindView } from './registry';

export type TensionSweepResult = ResultOf<'tension_sweep'>;

function views(r: TensionSweepResult, id: string): HTMLElement[] {
  const sweeps = r.sweeps ?? [];
  const label = (s: (typeof sweeps)[number]) => `${s.model}, r = ${s.cable_radius_m} m`;
  const over = (col: string, title: string, yLabel: string) =>
    plot({
      title,
      xLabel: 'tension [N]',
      yLabel,
      file: `${id}-${col}`,
      series: sweeps.map((s) => ({ label: label(s) })),
      data: align(sweeps.map((s) => ({ x: column(s.table, 'tension_n'), y: column(s.table, col) }))),
    });
  return [
    over('tip_deflection_m', 'Tip deflection vs tension', 'tip deflection [m]'),
    over('cable_displacement_m', 'Cable displacement vs tension', 'cable displacement [m]'),
  ];
}

export const tensionSweepView: KindView<TensionSweepResult> = {
  views,
  curve: (r) =>
    r.sweeps?.[0]
      ? {
          xLabel: 'tension [N]',
          yLabel: 'tip deflection [m]',
          x: column(r.sweeps[0].table, 'tension_n'),
          y: column(r.sweeps[0].table, 'tip_deflection_m'),
        }
      : null,
};
