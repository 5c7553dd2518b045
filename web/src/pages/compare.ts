// Compare: two or more runs on the same axes, with the API's spec differences and key numbers.
import { h, fmt } from '../dom';
import { api } from '../api';
import { align, buildRoute, column, fkFitViews, findTables, isNum, missionCases, prototypeView } from '../shape';
import { plot } from '../plot';
import type { Ctx } from '../main';

// The curve each kind overlays: [xLabel, yLabel, x, y] of one run.
function curveOf(kind: string, r: any): [string, string, (number | null)[], (number | null)[]] | null {
  if (kind === 'mission_check') {
    const c = missionCases(r).find((m) => m.binding) ?? missionCases(r)[0];
    return c ? ['tension [N] (binding case)', 'torque [N·m]', c.tension, c.torque] : null;
  }
  if (kind === 'motor_run') return ['time [s]', 'position [rad]', column(r.series, 't_s'), column(r.series, 'position_rad')];
  if (kind === 'tension_sweep' && r.sweeps?.[0]) return ['tension [N]', 'tip deflection [m]', column(r.sweeps[0].table, 'tension_n'), column(r.sweeps[0].table, 'tip_deflection_m')];
  if (kind === 'boom_statics') return ['x3 [m]', 'x1 [m]', (r.backbone_m ?? []).map((p: number[]) => p[2]), (r.backbone_m ?? []).map((p: number[]) => p[0])];
  if (kind === 'nn_fk' && r.training_curve) return ['epoch', 'validation loss', column(r.training_curve, 'epoch'), column(r.training_curve, 'validation_loss')];
  if (kind === 'assumed_modes' && r.series) return ['time [s]', 'tip deflection [m]', column(r.series, 'time_s'), column(r.series, 'tip_m')];
  if (kind === 'prototype_compare') {
    const v = prototypeView(r);
    return ['motor angle [rad]', 'model tip deflection [m]', v.curve.motor, v.curve.tip];
  }
  if (kind === 'fk_poly') {
    const f = fkFitViews(r)[0];
    return f ? [`${f.x} (first chosen fit)`, `${f.y} fit`, f.xs, f.fit] : null;
  }
  const t = findTables(r)[0]?.table;
  if (!t) return null;
  const num = t.columns.filter((c) => column(t, c).some(isNum));
  return num.length >= 2 ? [num[0], num[1], column(t, num[0]), column(t, num[1])] : null;
}

export async function comparePage(ctx: Ctx): Promise<HTMLElement> {
  const ids = (ctx.params.get('ids') ?? '').split(',').map((s) => s.trim()).filter(Boolean);
  const input = h('input', { id: 'c-ids', value: ids.join(','), size: 60 });
  const form = h('form', { class: 'filters', onsubmit: (e: Event) => { e.preventDefault(); location.hash = buildRoute('compare', null, { ids: input.value.replace(/\s+/g, '') }); } },
    h('div', { class: 'field' }, h('label', { for: 'c-ids' }, 'Run ids (comma separated)'), input), h('button', { type: 'submit' }, 'Compare'));
  const out = h('section', {}, h('h1', {}, 'Compare runs'), form);
  if (ids.length < 2) {
    out.append(h('p', { class: 'muted' }, 'Pick two or more runs (tick them in the runs list, or paste ids).'));
    return out;
  }
  const [cmp, jobs] = await Promise.all([api(`/v1/compare?ids=${ids.join(',')}`), Promise.all(ids.map((id) => api(`/v1/jobs/${id}`)))]);
  const results = await Promise.all(jobs.map((j) => (j.state === 'succeeded' ? api(`/v1/jobs/${j.id}/result`) : null)));
  const curves = jobs.map((j, i) => (results[i] ? curveOf(j.kind, results[i]) : null));
  const have = curves.map((c, i) => [c, i] as const).filter(([c]) => c !== null) as [NonNullable<ReturnType<typeof curveOf>>, number][];
  if (have.length >= 2 && new Set(have.map(([c]) => c[0] + c[1])).size === 1) {
    const [xLabel, yLabel] = have[0][0];
    out.append(plot({ title: `${have.length} runs overlaid`, xLabel, yLabel, file: `compare-${ids.length}`,
      series: have.map(([, i]) => ({ label: jobs[i].name || jobs[i].id })), data: align(have.map(([c]) => ({ x: c[2], y: c[3] }))) }));
  } else out.append(h('p', { class: 'muted' }, 'These runs have no common curve to overlay.'));
  const headRow = h('tr', {}, h('th', { scope: 'col' }, 'pointer'), ...jobs.map((j) => h('th', { scope: 'col' }, h('a', { href: buildRoute('run', j.id) }, j.name || j.id))));
  const rows = (list: any[]) => list.map((d) => h('tr', {}, h('th', { scope: 'row' }, d.pointer), ...d.values.map((v: unknown) => h('td', {}, fmt(v)))));
  out.append(h('h2', {}, 'Spec differences'),
    cmp.spec_differences.length ? h('table', { class: 'diff' }, h('thead', {}, headRow), h('tbody', {}, ...rows(cmp.spec_differences))) : h('p', {}, 'The specs are the same.'),
    h('h2', {}, 'Key results'), h('table', {}, h('thead', {}, headRow.cloneNode(true)), h('tbody', {}, ...rows(cmp.key_results ?? []))));
  return out;
}
