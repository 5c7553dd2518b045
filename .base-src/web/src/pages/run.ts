// One run: its state (polled while live), spec, summary, the kind's plots, and actions.
import { h, fmt, errorBox } from '../dom';
import { api, canWrite } from '../api';
import { buildRoute, formatEta, unitOf } from '../shape';
import { kindView } from '../kinds/registry';
import type { Job, JobResult } from '../types';
import type { Ctx } from '../main';

export async function runPage(ctx: Ctx): Promise<HTMLElement> {
  const id = ctx.id!;
  const root = h('section', { class: 'run' });
  let timer = 0;
  ctx.onLeave(() => clearTimeout(timer));
  const draw = async () => {
    const job = await api<Job>(`/v1/jobs/${id}`);
    const live = job.state === 'queued' || job.state === 'running';
    const result = job.state === 'succeeded' ? await api<JobResult>(`/v1/jobs/${id}/result`) : null;
    root.replaceChildren(
      ...header(job, ctx, draw),
      ...(result ? resultViews(job.kind, result, id, job) : liveViews(job)),
      h('details', { open: !result }, h('summary', {}, 'Spec (normalised, presets expanded)'), specTable(job.spec)),
    );
    if (live) timer = window.setTimeout(() => void draw().catch((e) => root.append(errorBox(e))), 1000);
  };
  await draw();
  return root;
}

function header(job: Job, ctx: Ctx, redraw: () => Promise<void>): HTMLElement[] {
  const live = job.state === 'queued' || job.state === 'running';
  const out: HTMLElement[] = [
    h('h1', {}, job.name || job.id),
    h(
      'p',
      {},
      h('span', { class: `state ${job.state}` }, job.state),
      ` ${job.kind} · ${job.id} · created ${job.created_at} by ${job.created_by ?? 'local'}`,
      live
        ? h(
            'span',
            {},
            ' ',
            h('progress', { max: 1, value: job.progress ?? 0, 'aria-label': 'progress' }),
            ` ${Math.round((job.progress ?? 0) * 100)} % ${formatEta(job.eta_s)} ${job.phase ?? ''}`,
          )
        : '',
    ),
  ];
  if (job.error)
    out.push(h('p', { class: 'error', role: 'alert' }, `${job.error.reason}: ${job.error.detail ?? job.error.title}`));
  const actions = h(
    'div',
    { class: 'toolbar' },
    h('a', { href: buildRoute('compare', null, { ids: job.id }) }, 'Compare with…'),
  );
  if (canWrite(ctx.who)) {
    actions.append(
      h('a', { href: buildRoute('submit', null, { kind: job.kind, from: job.id }) }, 'Run again with changes'),
    );
    if (live)
      actions.append(
        h(
          'button',
          {
            type: 'button',
            onclick: async () => {
              await api(`/v1/jobs/${job.id}/cancel`, { method: 'POST' });
              await redraw();
            },
          },
          'Cancel',
        ),
      );
    out.push(actions, editForm(job, redraw));
  } else out.push(actions);
  return out;
}

// Retag and note (PATCH; spec and result are immutable).
function editForm(job: Job, redraw: () => Promise<void>): HTMLElement {
  const name = h('input', { id: 'e-name', value: job.name ?? '' });
  const tags = h('input', { id: 'e-tags', value: (job.tags ?? []).join(', ') });
  const note = h('textarea', { id: 'e-note', rows: 2 }, job.note ?? '');
  const msg = h('span', { 'aria-live': 'polite' });
  return h(
    'details',
    {},
    h('summary', {}, 'Name, tags, note'),
    h(
      'form',
      {
        class: 'edit',
        onsubmit: async (e: Event) => {
          e.preventDefault();
          try {
            await api(`/v1/jobs/${job.id}`, {
              method: 'PATCH',
              body: {
                name: name.value,
                tags: tags.value
                  .split(',')
                  .map((t) => t.trim())
                  .filter(Boolean),
                note: note.value,
              },
            });
            await redraw();
          } catch (err) {
            msg.replaceChildren(errorBox(err));
          }
        },
      },
      h('div', { class: 'field' }, h('label', { for: 'e-name' }, 'Name'), name),
      h('div', { class: 'field' }, h('label', { for: 'e-tags' }, 'Tags (comma separated)'), tags),
      h('div', { class: 'field' }, h('label', { for: 'e-note' }, 'Note'), note),
      h('button', { type: 'submit' }, 'Save'),
      msg,
    ),
  );
}

function specTable(spec: unknown): HTMLElement {
  const rows: HTMLElement[] = [];
  const walk = (v: unknown, path: string) => {
    if (v !== null && typeof v === 'object' && !(Array.isArray(v) && v.every((x) => typeof x !== 'object'))) {
      for (const [k, x] of Object.entries(v as object)) walk(x, `${path}/${k}`);
    } else {
      const name = path.split('/').pop() ?? '';
      rows.push(h('tr', {}, h('th', { scope: 'row' }, path), h('td', {}, fmt(v)), h('td', {}, unitOf(name))));
    }
  };
  walk(spec, '');
  return h(
    'table',
    { class: 'spec' },
    h(
      'thead',
      {},
      h(
        'tr',
        {},
        h('th', { scope: 'col' }, 'field'),
        h('th', { scope: 'col' }, 'value'),
        h('th', { scope: 'col' }, 'unit'),
      ),
    ),
    h('tbody', {}, ...rows),
  );
}

// The summary line and the kind's views (kinds/registry.ts; the generic view for other kinds).
export function resultViews(kind: string, r: unknown, id: string, job: Job | null = null): HTMLElement[] {
  const summary = (r as { summary?: string } | null)?.summary ?? '';
  return [h('p', { class: 'summary' }, summary), ...kindView(kind).views(r, id, job)];
}

// While a job runs: what its live report can draw (an nn_fk training curve so far).
function liveViews(job: Job): HTMLElement[] {
  return kindView(job.kind).live?.(job) ?? [];
}
