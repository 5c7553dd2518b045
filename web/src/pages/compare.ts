// Compare: two or more runs on the same axes, with the API's spec differences and key numbers.
import { h, fmt } from '../dom';
import { api } from '../api';
import { align, buildRoute } from '../shape';
import { kindView, Curve } from '../kinds/registry';
import type { Comparison, Job, JobResult } from '../types';
import { plot, COLORS, LINE_RED } from '../plot';
import type { Ctx } from '../main';

export async function comparePage(ctx: Ctx): Promise<HTMLElement> {
  const ids = (ctx.params.get('ids') ?? '')
    .split(',')
    .map((s) => s.trim())
    .filter(Boolean);
  const input = h('input', { id: 'c-ids', value: ids.join(','), size: 60 });
  const form = h(
    'form',
    {
      class: 'filters',
      onsubmit: (e: Event) => {
        e.preventDefault();
        location.hash = buildRoute('compare', null, { ids: input.value.replace(/\s+/g, '') });
      },
    },
    h('div', { class: 'field' }, h('label', { for: 'c-ids' }, 'Run ids (comma separated)'), input),
    h('button', { type: 'submit' }, 'Compare'),
  );
  const out = h('section', {}, h('h1', {}, 'Compare runs'), form);
  if (ids.length < 2) {
    out.append(h('p', { class: 'muted' }, 'Pick two or more runs (tick them in the runs list, or paste ids).'));
    return out;
  }
  const [cmp, jobs] = await Promise.all([
    api<Comparison>(`/v1/compare?ids=${ids.join(',')}`),
    Promise.all(ids.map((id) => api<Job>(`/v1/jobs/${id}`))),
  ]);
  const results = await Promise.all(
    jobs.map((j) => (j.state === 'succeeded' ? api<JobResult>(`/v1/jobs/${j.id}/result`) : null)),
  );
  const curves = jobs.map((j, i) => (results[i] ? (kindView(j.kind).curve?.(results[i]) ?? null) : null));
  const have = curves.map((c, i) => [c, i] as const).filter((p): p is readonly [Curve, number] => p[0] !== null);
  if (have.length >= 2 && new Set(have.map(([c]) => c.xLabel + c.yLabel)).size === 1) {
    const { xLabel, yLabel } = have[0][0];
    const name = (i: number) => jobs[i].name || jobs[i].id;
    // Each run's reference lines and found points in its own colour, named by the run; a line
    // two runs share (the same requirement) is drawn once, naming both.
    const lines = new Map<string, { value: number; label: string; color: string; runs: string[] }>();
    have.forEach(([c, i], k) =>
      (c.hlines ?? []).forEach((l) => {
        const key = `${l.value}|${l.label}`;
        const seen = lines.get(key);
        if (seen) seen.runs.push(name(i));
        else lines.set(key, { ...l, color: COLORS[k % COLORS.length], runs: [name(i)] });
      }),
    );
    out.append(
      plot({
        title: `${have.length} runs overlaid`,
        xLabel,
        yLabel,
        file: `compare-${ids.length}`,
        series: have.map(([, i], k) => ({ label: name(i), color: COLORS[k % COLORS.length] })),
        data: align(have.map(([c]) => ({ x: c.x, y: c.y }))),
        hlines: [...lines.values()].map((l) => ({
          value: l.value,
          color: l.runs.length > 1 ? LINE_RED : l.color,
          label: `${l.label} (${l.runs.join(', ')})`,
        })),
        markers: have.flatMap(([c, i], k) =>
          (c.markers ?? []).map((m) => ({ ...m, color: COLORS[k % COLORS.length], label: `${m.label} (${name(i)})` })),
        ),
      }),
    );
  } else out.append(h('p', { class: 'muted' }, 'These runs have no common curve to overlay.'));
  const headRow = h(
    'tr',
    {},
    h('th', { scope: 'col' }, 'pointer'),
    ...jobs.map((j) => h('th', { scope: 'col' }, h('a', { href: buildRoute('run', j.id) }, j.name || j.id))),
  );
  const rows = (list: { pointer: string; values: unknown[] }[]) =>
    list.map((d) => h('tr', {}, h('th', { scope: 'row' }, d.pointer), ...d.values.map((v) => h('td', {}, fmt(v)))));
  out.append(
    h('h2', {}, 'Spec differences'),
    cmp.spec_differences.length
      ? h('table', { class: 'diff' }, h('thead', {}, headRow), h('tbody', {}, ...rows(cmp.spec_differences)))
      : h('p', {}, 'The specs are the same.'),
    h('h2', {}, 'Key results'),
    h('table', {}, h('thead', {}, headRow.cloneNode(true)), h('tbody', {}, ...rows(cmp.key_results ?? []))),
  );
  return out;
}
