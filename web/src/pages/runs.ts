// Runs: the API's search (kind, state, tag, project, sweep, name) with cursor paging; live rows
// are polled for state, progress and ETA; writers can cancel.
import { h, fmt, errorBox } from '../dom';
import { api, canWrite } from '../api';
import { buildRoute, formatEta } from '../shape';
import type { Ctx } from '../main';
import type { Job, JobList, KindList, Sweep } from '../types';

const FILTERS: [string, string][] = [
  ['kind', 'Kind'],
  ['state', 'State'],
  ['tag', 'Tag'],
  ['project', 'Project'],
  ['created_by', 'Creator'],
  ['sweep', 'Sweep'],
  ['name', 'Name contains'],
];
const STATES = ['', 'queued', 'running', 'succeeded', 'failed', 'cancelled'];

export async function runsPage(ctx: Ctx): Promise<HTMLElement> {
  const p = ctx.params;
  const q = new URLSearchParams();
  for (const [k] of FILTERS) if (p.get(k)) q.set(k, p.get(k)!);
  q.set('limit', p.get('limit') ?? '20');
  q.set('view', 'summary');
  if (p.get('cursor')) q.set('cursor', p.get('cursor')!);
  // The kinds (for the filter) and the first page load together.
  const [kindList, firstPage] = await Promise.all([api<KindList>('/v1/kinds'), api<JobList>(`/v1/jobs?${q}`)]);
  const kinds = kindList.items.map((k) => k.name);
  const form = h('form', {
    class: 'filters',
    role: 'search',
    onsubmit: (e: Event) => {
      e.preventDefault();
      apply();
    },
  });
  const inputs: Record<string, HTMLInputElement | HTMLSelectElement> = {};
  for (const [key, label] of FILTERS) {
    const id = `f-${key}`;
    let input: HTMLInputElement | HTMLSelectElement;
    if (key === 'kind' || key === 'state') {
      const options = key === 'kind' ? ['', ...kinds] : STATES;
      input = h(
        'select',
        { id, name: key },
        ...options.map((o) => h('option', { value: o, selected: p.get(key) === o }, o || 'any')),
      );
    } else input = h('input', { id, name: key, value: p.get(key) ?? '' });
    inputs[key] = input;
    form.append(h('div', { class: 'field' }, h('label', { for: id }, label), input));
  }
  form.append(h('button', { type: 'submit' }, 'Search'));
  const apply = (cursor?: string) => {
    const q: Record<string, string> = {};
    for (const [k, el] of Object.entries(inputs)) q[k] = el.value.trim();
    if (p.get('limit')) q.limit = p.get('limit')!;
    if (cursor) q.cursor = cursor;
    location.hash = buildRoute('runs', null, q);
  };

  const tbody = h('tbody');
  const status = h('p', { class: 'muted', 'aria-live': 'polite' });
  const selected = new Set<string>();
  const compareBtn = h(
    'button',
    {
      type: 'button',
      disabled: true,
      onclick: () => {
        location.hash = buildRoute('compare', null, { ids: [...selected].join(',') });
      },
    },
    'Compare selected',
  );
  const pager = h('nav', { class: 'pager', 'aria-label': 'pages' });
  let timer = 0;

  const row = (j: Job) => {
    const live = j.state === 'queued' || j.state === 'running';
    const box = h('input', {
      type: 'checkbox',
      'aria-label': `select ${j.name || j.id}`,
      checked: selected.has(j.id),
      onchange: (e: Event) => {
        (e.target as HTMLInputElement).checked ? selected.add(j.id) : selected.delete(j.id);
        compareBtn.disabled = selected.size < 2;
      },
    });
    const progress = live
      ? h(
          'span',
          {},
          h('progress', { max: 1, value: j.progress ?? 0, 'aria-label': `progress of ${j.id}` }),
          ` ${Math.round((j.progress ?? 0) * 100)} % ${formatEta(j.eta_s)}`,
        )
      : '';
    const cancel =
      live && canWrite(ctx.who)
        ? h(
            'button',
            {
              type: 'button',
              class: 'small',
              onclick: async () => {
                try {
                  await api(`/v1/jobs/${j.id}/cancel`, { method: 'POST' });
                  await load();
                } catch (e) {
                  status.replaceChildren(errorBox(e));
                }
              },
            },
            'Cancel',
          )
        : '';
    return h(
      'tr',
      { 'data-id': j.id, 'data-state': j.state },
      h('td', {}, box),
      h('td', {}, h('a', { href: buildRoute('run', j.id) }, j.name || j.id)),
      h('td', {}, j.kind),
      h('td', {}, h('span', { class: `state ${j.state}` }, j.state), ' ', progress),
      h('td', {}, (j.tags ?? []).join(', ')),
      h('td', {}, j.created_by ?? ''),
      h('td', {}, fmt(j.created_at)),
      h('td', {}, j.sweep_id ? h('a', { href: buildRoute('sweep', j.sweep_id) }, 'sweep') : ''),
      h('td', {}, cancel),
    );
  };
  // A sweep's children are grouped under one row of their sweep, collapsed until opened (not when
  // the list is already one sweep's); what is open stays open while the list is polled.
  const open = new Set<string>();
  const sweepNames = new Map<string, string>();
  const grouped = async (items: Job[]): Promise<HTMLElement[]> => {
    if (p.get('sweep')) return items.map(row);
    const ids = [...new Set(items.map((j) => j.sweep_id).filter((s): s is string => !!s))];
    await Promise.all(
      ids
        .filter((s) => !sweepNames.has(s))
        .map(async (s) => sweepNames.set(s, (await api<Sweep>(`/v1/sweeps/${s}`).catch(() => null))?.name || s)),
    );
    const out: HTMLElement[] = [];
    const done = new Set<string>();
    for (const j of items) {
      const sid = j.sweep_id;
      if (!sid) {
        out.push(row(j));
        continue;
      }
      if (done.has(sid)) continue;
      done.add(sid);
      const children = items.filter((k) => k.sweep_id === sid);
      const childRows = children.map((k) => {
        const r = row(k);
        r.classList.add('sweep-child');
        r.hidden = !open.has(sid);
        return r;
      });
      const counts = new Map<string, number>();
      for (const k of children) counts.set(k.state, (counts.get(k.state) ?? 0) + 1);
      const toggle = h(
        'button',
        {
          type: 'button',
          class: 'small',
          'aria-expanded': open.has(sid) ? 'true' : 'false',
          onclick: () => {
            const now = !open.has(sid);
            now ? open.add(sid) : open.delete(sid);
            toggle.setAttribute('aria-expanded', String(now));
            toggle.textContent = now ? '▾' : '▸';
            childRows.forEach((r) => (r.hidden = !now));
          },
        },
        open.has(sid) ? '▾' : '▸',
      );
      toggle.setAttribute('aria-label', `show the runs of sweep ${sweepNames.get(sid)}`);
      out.push(
        h(
          'tr',
          { class: 'sweep-group', 'data-sweep': sid },
          h('td', {}, toggle),
          h('td', {}, h('a', { href: buildRoute('sweep', sid) }, `sweep ${sweepNames.get(sid)}`)),
          h('td', {}, children[0].kind),
          h(
            'td',
            { colspan: 6 },
            `${children.length} run(s) on this page: `,
            ...[...counts].map(([k, n]) => h('span', { class: `state ${k}` }, `${k} ${n}`)),
          ),
        ),
        ...childRows,
      );
    }
    return out;
  };
  const load = async (given?: JobList) => {
    const list = given ?? (await api<JobList>(`/v1/jobs?${q}`));
    tbody.replaceChildren(...(await grouped(list.items)));
    status.textContent = `${list.items.length} run(s) on this page`;
    pager.replaceChildren(
      p.get('cursor') ? h('button', { type: 'button', onclick: () => history.back() }, '← Previous') : '',
      list.next_cursor
        ? h('button', { type: 'button', onclick: () => apply(list.next_cursor ?? undefined) }, 'Next →')
        : '',
    );
    clearTimeout(timer);
    if (list.items.some((j) => j.state === 'queued' || j.state === 'running'))
      timer = window.setTimeout(() => void load().catch(() => {}), 1000);
  };
  ctx.onLeave(() => clearTimeout(timer));
  await load(firstPage);
  const table = h(
    'table',
    { class: 'runs' },
    h('caption', { class: 'sr-only' }, 'Runs, newest first'),
    h(
      'thead',
      {},
      h(
        'tr',
        {},
        ...['', 'Run', 'Kind', 'State', 'Tags', 'Creator', 'Created', 'Sweep', ''].map((t) =>
          h('th', { scope: 'col' }, t),
        ),
      ),
    ),
    tbody,
  );
  return h('section', {}, h('h1', {}, 'Runs'), form, status, h('div', { class: 'toolbar' }, compareBtn), table, pager);
}
