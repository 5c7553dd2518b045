// Sweeps: the list, and one sweep's table (virtualised, sortable, CSV), a line plot of a
// collected column over one axis per value of another, and a heatmap over two axes. The chosen
// axes and columns live in the URL.
import { h, fmt, downloadText, errorBox } from '../dom';
import { api, apiText, canWrite } from '../api';
import { buildRoute, Cell, distinct, heatmap, sweepLines, Table, formatEta, readableName, unitOf } from '../shape';

import { plot } from '../plot';
import { heatmapView } from '../heatmap';
import { virtualTable } from '../vtable';
import { statisticsPanel } from './sweep_statistics';
import type { Ctx } from '../main';
import type { Job, JobList, JobResult, Sweep, SweepList } from '../types';
import { searchOverlay, searchSpec, SearchResult } from '../kinds/design_search';

// An axis name with its unit, [-] when it is a dimensionless number; an axis of names (presets,
// requirement sets) has no unit at all.
const plotName = (name: string, categorical = false) =>
  unitOf(name) || categorical ? readableName(name) : `${readableName(name)} [-]`;

export async function sweepsPage(_ctx: Ctx): Promise<HTMLElement> {
  const list = await api<SweepList>('/v1/sweeps?limit=100');
  return h(
    'section',
    {},
    h('h1', {}, 'Sweeps'),
    h(
      'table',
      {},
      h(
        'thead',
        {},
        h('tr', {}, ...['Sweep', 'Kind', 'State', 'Points', 'Created'].map((t) => h('th', { scope: 'col' }, t))),
      ),
      h(
        'tbody',
        {},
        ...list.items.map((s) =>
          h(
            'tr',
            {},
            h('td', {}, h('a', { href: buildRoute('sweep', s.id) }, s.name || s.id)),
            h('td', {}, s.kind),
            h('td', {}, h('span', { class: `state ${s.state}` }, s.state), ` ${Math.round((s.progress ?? 0) * 100)} %`),
            h('td', {}, fmt(s.points)),
            h('td', {}, s.created_at),
          ),
        ),
      ),
    ),
  );
}

function selectField(
  id: string,
  label: string,
  options: string[],
  value: string | null,
  onchange: (v: string) => void,
  allowNone = false,
): HTMLElement {
  const sel = h(
    'select',
    { id, onchange: (e: Event) => onchange((e.target as HTMLSelectElement).value) },
    ...(allowNone ? [h('option', { value: '' }, 'none')] : []),
    ...options.map((o) => h('option', { value: o, selected: o === value, title: o }, readableName(o))),
  );
  return h('div', { class: 'field' }, h('label', { for: id }, label), sel);
}

// The design searches that can be drawn over the heatmap.
function searchField(searches: Job[], chosen: Job | null, onchange: (v: string) => void): HTMLElement {
  const sel = h(
    'select',
    { id: 'ds', onchange: (e: Event) => onchange((e.target as HTMLSelectElement).value) },
    h('option', { value: '' }, 'none'),
    ...searches.map((j) => h('option', { value: j.id, selected: j.id === chosen?.id }, j.name || j.id)),
  );
  return h('div', { class: 'field' }, h('label', { for: 'ds' }, 'overlay a design search'), sel);
}

export async function sweepPage(ctx: Ctx): Promise<HTMLElement> {
  const id = ctx.id!;
  const p = ctx.params;
  const [sweep, table] = await Promise.all([api<Sweep>(`/v1/sweeps/${id}`), api<Table>(`/v1/sweeps/${id}/table`)]);
  const axes: string[] = (sweep.axes ?? []).map((a) => a.path);
  const meta = new Set(['index', 'state', 'reason', 'job_id', ...axes]);
  const collected = table.columns.filter((c) => !meta.has(c));
  const set = (k: string, v: string) => {
    const q = Object.fromEntries(p);
    q[k] = v;
    location.hash = buildRoute('sweep', id, q);
  };
  const pick = (k: string, fallback: string | null) =>
    p.get(k) && table.columns.includes(p.get(k)!) ? p.get(k)! : fallback;
  const col = (name: string) => table.columns.indexOf(name);
  // Axes not on a plot are held at one value (chosen in the URL, else the first).
  const fixedFor = (used: (string | null)[], prefix: string) => {
    const fixed: Record<string, Cell> = {};
    const controls: HTMLElement[] = [];
    for (const a of axes.filter((x) => !used.includes(x))) {
      const values = distinct(table.rows.map((r) => r[col(a)]));
      const key = `${prefix}${a}`;
      const chosen = values.find((v) => JSON.stringify(v) === p.get(key)) ?? values[0];
      fixed[a] = chosen;
      controls.push(
        selectField(
          `${prefix}-${a}`,
          `${readableName(a)} =`,
          values.map((v) => JSON.stringify(v)),
          JSON.stringify(chosen),
          (v) => set(key, v),
        ),
      );
    }
    return { fixed, controls };
  };

  const out = h(
    'section',
    { class: 'sweep' },
    h('h1', {}, sweep.name || sweep.id),
    h(
      'p',
      {},
      h('span', { class: `state ${sweep.state}` }, sweep.state),
      ` ${sweep.kind} · ${Math.round((sweep.progress ?? 0) * 100)} % ${formatEta(sweep.eta_s)} · `,
      // The points by state, as chips (a state with none is left out).
      h(
        'span',
        { class: 'chips', 'aria-label': 'points by state' },
        ...Object.entries(sweep.counts ?? {})
          .filter(([, n]) => typeof n === 'number' && n > 0)
          .map(([k, n]) => h('span', { class: `chip state ${k}` }, `${k} ${n}`)),
      ),
    ),
  );
  if (canWrite(ctx.who) && (sweep.state === 'queued' || sweep.state === 'running')) {
    out.append(
      h(
        'button',
        {
          type: 'button',
          onclick: async () => {
            await api(`/v1/sweeps/${id}/cancel`, { method: 'POST' });
            location.reload();
          },
        },
        'Cancel sweep',
      ),
    );
  }
  const timer =
    sweep.state === 'queued' || sweep.state === 'running'
      ? window.setTimeout(() => dispatchEvent(new HashChangeEvent('hashchange')), 2000)
      : 0;
  ctx.onLeave(() => clearTimeout(timer));
  // A sampling sweep: the statistics panel; its points are scattered (no heatmap, no lines per value).
  const sampled = sweep.mode === 'sample';
  if (sampled) out.append(await statisticsPanel(sweep, table, collected, p, set));

  const numericCols = collected.filter((c) => table.rows.some((r) => typeof r[col(c)] === 'number'));
  if (axes.length >= 1 && numericCols.length && !(sampled && axes.length > 1)) {
    // The default x axis is the last axis whose values are all numbers (a preset-name axis
    // on x draws nothing); the first other axis gives one line per value.
    const numericAxes = axes.filter((a) => table.rows.every((r) => typeof r[col(a)] === 'number'));
    const x = pick('lx', numericAxes[numericAxes.length - 1] ?? axes[axes.length - 1])!,
      g = pick('lg', axes.find((a) => a !== x) ?? null),
      y = pick('ly', numericCols[0])!;
    const { fixed, controls } = fixedFor([x, g], 'lf');
    const lines = sweepLines(table, x, g, y, fixed);
    out.append(
      h('h2', {}, 'Line plot'),
      h(
        'div',
        { class: 'filters' },
        selectField('lx', 'x axis', axes, x, (v) => set('lx', v)),
        selectField(
          'lg',
          'one line per',
          axes.filter((a) => a !== x),
          g,
          (v) => set('lg', v),
          true,
        ),
        selectField('ly', 'column', numericCols, y, (v) => set('ly', v)),
        ...controls,
      ),
      plot({
        title: `${readableName(y)} over ${readableName(x)}`,
        xLabel: plotName(x),
        yLabel: plotName(y),
        file: `${id}-${y}`,
        series: lines.labels.map((label) => ({ label: g ? label.replace(g, readableName(g)) : readableName(label) })),
        data: lines.data,
      }),
    );
  }
  if (axes.length >= 2 && collected.length && !sampled) {
    const hx = pick('hx', axes[axes.length - 1])!,
      hy = pick(
        'hy',
        axes.find((a) => a !== hx)!,
      )!,
      hv = pick('hv', collected.includes('outcome') ? 'outcome' : collected[0])!;
    const { fixed, controls } = fixedFor([hx, hy], 'hf');
    const categorical = (a: string) => !table.rows.every((r) => typeof r[col(a)] === 'number');
    // Design searches that vary one of these axes can be drawn over the heatmap (?ds=ID).
    const searches = (await api<JobList>('/v1/jobs?kind=design_search&state=succeeded&limit=50')).items.filter((j) =>
      searchSpec(j.spec).variables.some((v) => v.paths.includes(hx) || v.paths.includes(hy)),
    );
    const ds = searches.find((j) => j.id === p.get('ds')) ?? null;
    const overlay = ds
      ? searchOverlay(
          (await api<JobResult>(`/v1/jobs/${ds.id}/result`)) as SearchResult,
          searchSpec(ds.spec),
          hx,
          hy,
          `search ${ds.name || ds.id}`,
        )
      : null;
    out.append(
      h('h2', {}, 'Heatmap'),
      h(
        'div',
        { class: 'filters' },
        selectField('hx', 'x axis', axes, hx, (v) => set('hx', v)),
        selectField(
          'hy',
          'y axis',
          axes.filter((a) => a !== hx),
          hy,
          (v) => set('hy', v),
        ),
        selectField('hv', 'value', [...collected, 'state'], hv, (v) => set('hv', v)),
        ...controls,
        ...(searches.length ? [searchField(searches, ds, (v) => set('ds', v))] : []),
      ),
      heatmapView(
        heatmap(table, hx, hy, hv, fixed),
        plotName(hx, categorical(hx)),
        plotName(hy, categorical(hy)),
        readableName(hv),
        `${id}-heatmap`,
        { xCategorical: categorical(hx), yCategorical: categorical(hy), overlay },
      ),
    );
  }
  const csvMsg = h('span', { 'aria-live': 'polite' });
  out.append(
    h('h2', {}, `Table (${table.rows.length} rows)`),
    h(
      'div',
      { class: 'toolbar' },
      h(
        'a',
        {
          href: `/v1/sweeps/${id}/table.csv`,
          class: 'button',
          onclick: async (e: Event) => {
            // With a token the CSV must be fetched with it (a plain link would carry none).
            e.preventDefault();
            try {
              downloadText(`${id}.csv`, await apiText(`/v1/sweeps/${id}/table.csv`, 'text/csv'));
            } catch (err) {
              csvMsg.replaceChildren(errorBox(err));
            }
          },
        },
        'Download CSV',
      ),
      csvMsg,
    ),
    virtualTable(table.columns, table.rows, {
      header: readableName,
      cell: (c, v) => (c === 'job_id' && typeof v === 'string' ? h('a', { href: buildRoute('run', v) }, v) : fmt(v)),
    }),
  );
  return out;
}
