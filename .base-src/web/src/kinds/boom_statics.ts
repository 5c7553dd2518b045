// boom_statics: the deformed backbone and its disks, side view.
import { h, fmt } from '../dom';
import { align } from '../shape';
import { plot } from '../plot';
import { smallTable } from './common';
import type { ResultOf } from '../types';
import type { KindView } from './registry';

export type BoomResult = ResultOf<'boom_statics'>;

function views(r: BoomResult, id: string): HTMLElement[] {
  const bb = r.backbone_m ?? [];
  const disks = r.disks_m ?? [];
  const s = align([
    { x: bb.map((p) => p[2]), y: bb.map((p) => p[0]) },
    { x: disks.map((p) => p[2]), y: disks.map((p) => p[0]) },
  ]);
  return [
    plot({
      title: 'Deformed backbone, side view (x1–x3)',
      xLabel: 'x3 [m]',
      yLabel: 'x1 [m]',
      file: `${id}-backbone`,
      series: [{ label: 'backbone' }, { label: 'disks', width: 0 }],
      data: s,
      // Equal scaling: the boom's shape as it is (x1 is a few % of x3).
      equal: true,
    }),
    h(
      'p',
      {},
      `Tip deflection ${fmt(r.tip_deflection_m)} m, twist ${fmt(r.tip_twist_rad)} rad, ${r.verdict?.message ?? ''}`,
    ),
    h('h2', {}, 'Cable displacement per tendon'),
    smallTable(
      ['tendon', 'cable displacement [m]'],
      (r.tendon_displacement_m ?? []).map((d, i) => [i + 1, d]),
    ),
  ];
}

export const boomStaticsView: KindView<BoomResult> = {
  views,
  curve: (r) => ({
    xLabel: 'x3 [m]',
    yLabel: 'x1 [m]',
    x: (r.backbone_m ?? []).map((p) => p[2]),
    y: (r.backbone_m ?? []).map((p) => p[0]),
  }),
};
