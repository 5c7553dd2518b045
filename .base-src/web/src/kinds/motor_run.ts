// motor_run: the time series grouped by unit, with the hardware limits on the plots of their
// unit and where each exceeded limit was first crossed.
import { h, fmt } from '../dom';
import { column, isNum, Table } from '../shape';
import { plot } from '../plot';
import type { ResultOf } from '../types';
import type { KindView } from './registry';

export type MotorResult = ResultOf<'motor_run'>;
type Limit = MotorResult['limits'][number];

// Which plot a limit belongs on, by its unit.
export function limitsByUnit(result: {
  limits?: Partial<Limit>[];
}): Record<string, { name: string; limit: number; exceeded: boolean }[]> {
  const out: Record<string, { name: string; limit: number; exceeded: boolean }[]> = {};
  for (const l of result?.limits ?? []) {
    if (!isNum(l.limit)) continue;
    (out[String(l.unit)] ??= []).push({ name: String(l.name), limit: l.limit, exceeded: !!l.exceeded });
  }
  return out;
}

function views(r: MotorResult, id: string): HTMLElement[] {
  const t: Table = r.series;
  const x = column(t, 't_s') as number[];
  const limits = limitsByUnit(r);
  const group = (title: string, cols: string[], yLabel: string, unit?: string): HTMLElement =>
    plot({
      title,
      xLabel: 'time [s]',
      yLabel,
      file: `${id}-${cols[0]}`,
      series: cols.map((c) => ({ label: c })),
      data: [x, ...cols.map((c) => column(t, c))],
      hlines: unit
        ? (limits[unit] ?? []).map((l) => ({
            value: l.limit,
            label: `${l.name} ${fmt(l.limit)} ${unit}${l.exceeded ? ' (exceeded)' : ''}`,
          }))
        : [],
      // Where each exceeded limit was first crossed.
      markers: unit
        ? (r.limits ?? [])
            .filter((l) => l.unit === unit && l.exceeded && isNum(l.first_exceeded_s) && isNum(l.limit))
            .map((l) => ({ x: l.first_exceeded_s as number, y: l.limit as number, label: `${l.name} exceeded` }))
        : [],
    });
  const exceeded = (r.limits ?? []).filter((l) => l.exceeded);
  return [
    h(
      'p',
      {},
      exceeded.length
        ? h(
            'span',
            { class: 'error' },
            `Limits exceeded: ${exceeded
              .map(
                (l) =>
                  `${l.name} (peak ${fmt(l.peak)} ${l.unit} at ${fmt(l.peak_time_s)} s, first ${fmt(l.first_exceeded_s)} s)`,
              )
              .join('; ')}`,
          )
        : 'No hardware limit exceeded.',
    ),
    group('Position', ['position_rad'], 'position [rad]'),
    group('Velocity', ['velocity_rad_s'], 'velocity [rad/s]'),
    group('Currents', ['iq_a', 'id_a'], 'current [A]', 'A'),
    group('Voltages', ['vq_v', 'vd_v'], 'voltage [V]', 'V'),
    group('Torques', ['torque_nm', 'load_torque_nm', 'friction_torque_nm'], 'torque [N·m]'),
    group('Power', ['input_power_w', 'mech_power_w', 'loss_power_w'], 'power [W]', 'W'),
  ];
}

export const motorRunView: KindView<MotorResult> = {
  views,
  curve: (r) => ({
    xLabel: 'time [s]',
    yLabel: 'position [rad]',
    x: column(r.series, 't_s'),
    y: column(r.series, 'position_rad'),
  }),
};
