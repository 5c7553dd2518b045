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

// The crossing region: tensions around those found and torques around the requirements, where
// the full plot (torque up to the largest tension's) squeezes every crossing into its bottom.
export function crossingWindow(cases: MissionCase[]): { x: [number, number]; y: [number, number] } | null {
  const found = cases.map((c) => c.requiredTension).filter(isNum);
  const required = cases.map((c) => c.requiredTorque).filter(isNum);
  if (!found.length || !required.length) return null;
  // Up to 1.25 × the largest tension found and 2.5 × the largest requirement: every crossing in
  // the lower-left half, the curves leaving through the top.
  return { x: [0, 1.25 * Math.max(...found)], y: [0, 2.5 * Math.max(...required)] };
}

export function missionTorquePlot(
  r: MissionResult,
  file: string,
  title = 'Pitch/yaw torque vs tension',
  zoom: { x: [number, number]; y: [number, number] } | null = null,
): HTMLElement {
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
    xRange: zoom?.x,
    yRange: zoom?.y,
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
  const zoom = crossingWindow(missionCases(r));
  if (zoom) out.push(missionTorquePlot(r, `${id}-crossing`, 'Crossing region (zoomed)', zoom));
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
        // The twist found for the binding roll case.
        markers: roll
          .filter((c) => c.case === r.binding?.roll && isNum(r.required_twist_deg) && isNum(c.required_torque_nm))
          .map((c) => ({
            x: r.required_twist_deg as number,
            y: c.required_torque_nm,
            label: `found twist ${fmt(r.required_twist_deg)} deg (${c.case})`,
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
    if (!c) return null;
    return {
      xLabel: 'tension [N] (binding case)',
      yLabel: 'torque [N·m]',
      x: c.tension,
      y: c.torque,
      hlines: [{ value: c.requiredTorque, label: `margin ${r.margin} × requirement ${fmt(c.requiredTorque)} N·m` }],
      markers:
        c.requiredTension === null
          ? []
          : [{ x: c.requiredTension, y: c.requiredTorque, label: `found ${fmt(c.requiredTension)} N` }],
    };
  },
};
