// mission_check: torque vs tension of every pitch/yaw case against margin × requirement, the
// tension found per case, the roll torque vs twist, and the thrust loss per case.
import { h, fmt } from '../dom';
import { align, column, isNum } from '../shape';
import { plot, COLORS, LINE_RED } from '../plot';
import type { ResultOf } from '../types';
import type { KindView } from './registry';
import { smallTable } from './common';

export type MissionResult = ResultOf<'mission_check'>;

// Torque vs tension of every pitch/yaw case, the margin x requirement torque of each, the
// tension found (null when unreachable) and which case binds.
export interface MissionCase {
  name: string;
  tension: (number | null)[];
  torque: (number | null)[];
  requiredTorque: number;
  requiredTension: number | null;
  binding: boolean;
}
export function missionCases(result: MissionResult): MissionCase[] {
  const binding = result?.binding?.pitch_yaw;
  return (result?.pitch_yaw ?? []).map((c) => ({
    name: String(c.case),
    tension: column(c.curve, 'tension_n'),
    torque: column(c.curve, 'torque_nm'),
    requiredTorque: c.required_torque_nm,
    requiredTension: isNum(c.required_tension_n) ? c.required_tension_n : null,
    binding: c.case === binding,
  }));
}

export function missionTorquePlot(r: MissionResult, file: string, title = 'Pitch/yaw torque vs tension'): HTMLElement {
  const cases = missionCases(r);
  const required = [...new Set(cases.map((c) => c.requiredTorque))];
  const which = (v: number) =>
    required.length > 1
      ? ` (${cases
          .filter((c) => c.requiredTorque === v)
          .map((c) => c.name)
          .join(', ')})`
      : '';
  return plot({
    title,
    xLabel: 'tension [N]',
    yLabel: 'torque [N·m]',
    file,
    series: cases.map((c, i) => ({
      label: c.binding ? `${c.name} (binding)` : c.name,
      color: COLORS[i],
      width: c.binding ? 3.5 : 1.5,
    })),
    data: align(cases.map((c) => ({ x: c.tension, y: c.torque }))),
    hlines: required.map((v) => ({
      value: v,
      label: `margin ${r.margin} × requirement${which(v)} = ${fmt(v)} N·m`,
      color: LINE_RED,
    })),
    // The tension found for each reachable case; the binding one is labelled.
    markers: cases
      .filter((c) => c.requiredTension !== null)
      .map((c) => ({
        x: c.requiredTension!,
        y: c.requiredTorque,
        label: c.binding ? `found ${fmt(c.requiredTension)} N (${c.name})` : '',
      })),
  });
}

function views(r: MissionResult, id: string): HTMLElement[] {
  const out = [
    h(
      'p',
      { class: `outcome ${r.outcome}` },
      `Outcome: ${r.outcome}`,
      ` · required tension ${fmt(r.required_tension_n)} N · binding ${r.binding?.pitch_yaw ?? '—'}`,
    ),
    missionTorquePlot(r, `${id}-torque`),
  ];
  const roll = r.roll ?? [];
  if (roll.length) {
    out.push(
      plot({
        title: 'Roll torque vs twist',
        xLabel: 'twist [deg]',
        yLabel: 'roll torque [N·m]',
        file: `${id}-roll`,
        series: roll.map((c, i) => ({
          label: c.case === r.binding?.roll ? `${c.case} (binding)` : c.case,
          color: COLORS[i],
          width: c.case === r.binding?.roll ? 3.5 : 1.5,
        })),
        data: align(roll.map((c) => ({ x: column(c.curve, 'twist_deg'), y: column(c.curve, 'torque_nm') }))),
        hlines: [...new Set(roll.map((c) => c.required_torque_nm))].map((v) => ({
          value: v,
          label: `required ${fmt(v)} N·m`,
        })),
      }),
    );
  }
  const rows = (r.pitch_yaw ?? []).map((c) => [
    c.case,
    c.reachable ? 'yes' : 'no',
    c.required_tension_n,
    c.cable_displacement_m,
    c.boom_displacement_m,
    c.normal_force_loss_pct,
  ]);
  out.push(
    h('h2', {}, 'Thrust loss per case'),
    smallTable(
      ['case', 'reachable', 'tension [N]', 'cable stroke [m]', 'boom deflection [m]', 'thrust loss [%]'],
      rows,
      (row) => row[0] === r.binding?.pitch_yaw,
    ),
  );
  return out;
}

export const missionCheckView: KindView<MissionResult> = {
  views,
  curve: (r) => {
    const c = missionCases(r).find((m) => m.binding) ?? missionCases(r)[0];
    return c ? { xLabel: 'tension [N] (binding case)', yLabel: 'torque [N·m]', x: c.tension, y: c.torque } : null;
  },
};
