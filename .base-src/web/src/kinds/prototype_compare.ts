// prototype_compare: model vs measured per set point (thesis ch. 4).
import { h, fmt } from '../dom';
import { align, column, isNum, Table } from '../shape';
import { plot, LINE_RED, type SeriesSpec } from '../plot';
import type { ResultOf } from '../types';
import type { KindView } from './registry';
import { numOrNull, smallTable } from './common';

export type PrototypeResult = ResultOf<'prototype_compare'>;

// The model curve (tip deflection and load torque over motor angle, as the server's sweep table
// gives them) and the set points as measured, as simulated and as the thesis simulated them.
export interface PrototypeView {
  curve: { motor: number[]; tip: (number | null)[]; torque: (number | null)[] };
  measured: { motor: number[]; tip: (number | null)[]; torque: (number | null)[] };
  simulated: { motor: number[]; tip: (number | null)[]; torque: (number | null)[] };
  thesis: { motor: number[]; tip: (number | null)[]; torque: (number | null)[] };
}
interface SetPointValues {
  motor_rad?: number | null;
  tip_deflection_m?: number | null;
  torque_nm?: number | null;
}
type SetPointSource = 'measured' | 'simulated' | 'thesis_simulated';
// The parts of a result the view reads (a whole prototype_compare result has them).
export interface PrototypeInput {
  sweep?: { table?: Table } | null;
  set_points?: Partial<Record<SetPointSource, SetPointValues | null>>[];
}
export function prototypeView(result: PrototypeInput): PrototypeView {
  const t: Table = result?.sweep?.table ?? { columns: ['motor_rad', 'tip_deflection_m', 'torque_nm'], rows: [] };
  const motor = column(t, 'motor_rad'),
    tip = column(t, 'tip_deflection_m');
  // Results stored before the table had its torque column draw no torque curve.
  const torque = t.columns.includes('torque_nm') ? column(t, 'torque_nm') : motor.map(() => null);
  const keep = motor.map((_, i) => i).filter((i) => isNum(motor[i]));
  const points = (key: SetPointSource) => {
    const sp = (result?.set_points ?? [])
      .map((p) => p[key])
      .filter((p): p is SetPointValues & { motor_rad: number } => !!p && isNum(p.motor_rad));
    return {
      motor: sp.map((p) => p.motor_rad),
      tip: sp.map((p) => numOrNull(p.tip_deflection_m)),
      torque: sp.map((p) => numOrNull(p.torque_nm)),
    };
  };
  return {
    curve: {
      motor: keep.map((i) => motor[i] as number),
      tip: keep.map((i) => tip[i]),
      torque: keep.map((i) => torque[i]),
    },
    measured: points('measured'),
    simulated: points('simulated'),
    thesis: points('thesis_simulated'),
  };
}

function views(r: PrototypeResult, id: string): HTMLElement[] {
  const v = prototypeView(r as PrototypeInput);
  const over = (key: 'tip' | 'torque', title: string, yLabel: string) => {
    const pts = [
      { x: v.curve.motor, y: v.curve[key] },
      { x: v.measured.motor, y: v.measured[key] },
      { x: v.simulated.motor, y: v.simulated[key] },
    ];
    const series: SeriesSpec[] = [
      { label: 'model' },
      { label: 'measured', width: 0, color: LINE_RED, size: 10 },
      { label: 'model at set points', width: 0, color: '#1a7f37', size: 8 },
    ];
    if (v.thesis.motor.length) {
      pts.push({ x: v.thesis.motor, y: v.thesis[key] });
      series.push({ label: 'thesis simulation', width: 0, color: '#8250df', size: 8 });
    }
    return plot({ title, xLabel: 'motor angle [rad]', yLabel, file: `${id}-${key}`, series, data: align(pts) });
  };
  // One angle unit in table and plot: the set point as the motor angle in rad.
  const rows = (r.set_points ?? []).map((p) =>
    [
      p.measured?.motor_rad ?? (isNum(p.set_point_rev) ? p.set_point_rev * 2 * Math.PI : null),
      p.measured?.tip_deflection_m,
      p.simulated?.tip_deflection_m,
      p.error?.tip_deflection_m,
      p.measured?.torque_nm,
      p.simulated?.torque_nm,
      p.error?.torque_nm,
    ].map((c) => c ?? null),
  );
  const d: Partial<NonNullable<PrototypeResult['disagreement']>> = r.disagreement ?? {};
  return [
    over('tip', 'Tip deflection vs motor angle', 'tip deflection [m]'),
    over('torque', 'Motor torque vs motor angle', 'torque [N·m]'),
    h('h2', {}, 'Per set point'),
    smallTable(
      [
        'set point, motor angle [rad]',
        'measured tip [m]',
        'model tip [m]',
        'tip error [m]',
        'measured torque [N·m]',
        'model torque [N·m]',
        'torque error [N·m]',
      ],
      rows,
    ),
    h(
      'p',
      {},
      `Mean tip error ${fmt(d.mean_tip_error_m)} m (thesis ${fmt(d.thesis_mean_tip_error_m)} m), mean torque error ${fmt(d.mean_torque_error_nm)} N·m (thesis ${fmt(d.thesis_mean_torque_error_nm)} N·m) over ${d.set_points_compared ?? '?'} set points.`,
    ),
  ];
}

export const prototypeCompareView: KindView<PrototypeResult> = {
  views,
  curve: (r) => {
    const v = prototypeView(r as PrototypeInput);
    return { xLabel: 'motor angle [rad]', yLabel: 'model tip deflection [m]', x: v.curve.motor, y: v.curve.tip };
  },
};
