// A sampling sweep's statistics panel (mounted by pages/sweep.ts when the sweep's mode is
// "sample"): the histogram of a collected numeric column with the threshold, the probability
// of value above / below it with its 95 % interval, its convergence over the samples, Sobol'
// first/total indices on a saltelli design, and the statistics as CSV. The column, the side and
// the threshold live in the URL (sc, sd, st); the numbers are GET /v1/sweeps/{id}/statistics's.
import { h, fmt, downloadText, errorBox } from '../dom';
import { api } from '../api';
import { column, readableName, unitOf, Table } from '../shape';
import { plot, measureText, yTickCount, LINE_RED } from '../plot';
import {
  convergenceData,
  defaultThreshold,
  histogram,
  histogramLines,
  histogramYRange,
  sobolSvg,
  statisticsCsv,
  StatisticsDoc,
  SobolBar,
} from '../stats_plots';
import type { Schemas, Sweep } from '../types';

// "tension" of "tension_n" (readableName without its unit), and the unit.
const bare = (c: string) => readableName(c).replace(/ \[[^\]]*\]$/, '');
const withUnit = (c: string) => (unitOf(c) ? readableName(c) : `${readableName(c)} [-]`);
const unitText = (c: string) => (unitOf(c) ? ` ${unitOf(c)}` : '');
const p3 = (v: number | null | undefined) => (typeof v === 'number' ? String(Number(v.toPrecision(3))) : '—');

function field(id: string, label: string, control: HTMLElement): HTMLElement {
  return h('div', { class: 'field' }, h('label', { for: id }, label), control);
}

export async function statisticsPanel(
  sweep: Sweep,
  table: Table,
  collected: string[],
  params: URLSearchParams,
  set: (k: string, v: string) => void,
): Promise<HTMLElement> {
  const out = h('section', { class: 'statistics', 'aria-label': 'statistics' }, h('h2', {}, 'Statistics'));
  const numeric = collected.filter((c) => table.rows.some((r) => typeof r[table.columns.indexOf(c)] === 'number'));
  if (!numeric.length) {
    out.append(h('p', { class: 'muted' }, 'No collected column has numbers yet.'));
    return out;
  }
  const col = numeric.includes(params.get('sc') ?? '') ? params.get('sc')! : numeric[0];
  const side = params.get('sd') === 'below' ? 'below' : 'above';
  const values = column(table, col);
  const asked = Number(params.get('st') ?? NaN);
  const threshold = params.get('st') !== null && Number.isFinite(asked) ? asked : defaultThreshold(values);
  out.append(controls(numeric, col, side, threshold, set));
  const q = new URLSearchParams({ column: col });
  if (threshold !== null) q.set(side, String(threshold));
  let doc: StatisticsDoc;
  try {
    doc = await api<Schemas['SweepStatistics']>(`/v1/sweeps/${encodeURIComponent(sweep.id)}/statistics?${q}`);
  } catch (e) {
    out.append(errorBox(e));
    return out;
  }
  out.append(summary(doc, col, side, threshold), quantileTable(doc, col));
  out.append(histogramFigure(sweep.id, values, col, side, threshold));
  const conv = convergenceData(doc);
  if (conv && threshold !== null) {
    const n = conv[0];
    out.append(
      plot({
        title: `Convergence of P(${bare(col)} ${side === 'above' ? '>' : '<'} ${fmt(threshold)}${unitText(col)})`,
        xLabel: 'samples [-]',
        yLabel: 'probability [-]',
        file: `${sweep.id}-convergence`,
        series: [
          { label: 'probability', color: '#0969da', width: 2 },
          { label: '95 % interval low', color: '#0969da', dash: [6, 4], width: 1 },
          { label: '95 % interval high', color: '#0969da', dash: [6, 4], width: 1 },
        ],
        data: conv,
        xLog: n.length >= 2 && n[n.length - 1] / n[0] >= 10,
      }),
    );
  }
  if (sweep.sampling === 'saltelli') out.append(sobolFigure(sweep.id, doc));
  out.append(
    h(
      'div',
      { class: 'toolbar' },
      h(
        'button',
        { type: 'button', onclick: () => downloadText(`${sweep.id}-statistics-${col}.csv`, statisticsCsv(doc)) },
        'Download statistics CSV',
      ),
    ),
  );
  return out;
}

// The column, the side and the threshold; a change goes to the URL (the page redraws from it).
function controls(
  numeric: string[],
  col: string,
  side: string,
  threshold: number | null,
  set: (k: string, v: string) => void,
): HTMLElement {
  return h(
    'div',
    { class: 'filters' },
    field(
      'sc',
      'column',
      h(
        'select',
        { id: 'sc', onchange: (e: Event) => set('sc', (e.target as HTMLSelectElement).value) },
        ...numeric.map((c) => h('option', { value: c, selected: c === col, title: c }, readableName(c))),
      ),
    ),
    field(
      'sd',
      'probability of',
      h(
        'select',
        { id: 'sd', onchange: (e: Event) => set('sd', (e.target as HTMLSelectElement).value) },
        h('option', { value: 'above', selected: side === 'above' }, 'value above'),
        h('option', { value: 'below', selected: side === 'below' }, 'value below'),
      ),
    ),
    field(
      'st',
      `threshold${unitOf(col) ? ` [${unitOf(col)}]` : ''}`,
      h('input', {
        id: 'st',
        type: 'number',
        step: 'any',
        value: threshold === null ? '' : String(threshold),
        onchange: (e: Event) => set('st', (e.target as HTMLInputElement).value),
      }),
    ),
  );
}

function summary(doc: StatisticsDoc, col: string, side: string, threshold: number | null): HTMLElement {
  const e = doc.exceedance;
  const parts: (string | HTMLElement)[] = [];
  if (e && threshold !== null) {
    parts.push(
      h(
        'strong',
        { class: 'probability' },
        `P(${bare(col)} ${side === 'above' ? '>' : '<'} ${fmt(threshold)}${unitText(col)}) = ${p3(e.probability)}`,
      ),
      `, 95 % interval ${e.ci95 ? `[${p3(e.ci95[0])}, ${p3(e.ci95[1])}]` : '—'} (${e.method === 'clopper_pearson' ? 'Clopper–Pearson' : 'Wilson'}), ` +
        `${e.events} of ${e.trials} samples`,
    );
    if (doc.missing)
      parts.push(
        `; ${doc.missing} without a value, counted as ${e.missing_counts_as === 'event' ? side : `not ${side}`}`,
      );
    parts.push('. ');
  }
  parts.push(
    `${doc.count} finished samples; mean ${p3(doc.mean)}${unitText(col)}, sd ${p3(doc.sd)}${unitText(col)}`,
    doc.complete ? '.' : ' (partial: the sweep is still running).',
  );
  return h('p', { class: 'stat-summary', 'aria-live': 'polite' }, ...parts);
}

function quantileTable(doc: StatisticsDoc, col: string): HTMLElement {
  const qs = Object.entries(doc.quantiles ?? {}).sort((a, b) => Number(a[0]) - Number(b[0]));
  return h(
    'table',
    { class: 'data quantiles' },
    h(
      'thead',
      {},
      h(
        'tr',
        {},
        ...['quantile', `value${unitText(col) ? ` [${unitOf(col)}]` : ''}`, '95 % interval (bootstrap)'].map((t) =>
          h('th', { scope: 'col' }, t),
        ),
      ),
    ),
    h(
      'tbody',
      {},
      ...qs.map(([p, v]) => {
        const ci = doc.quantiles_ci95?.[p];
        return h(
          'tr',
          {},
          h('td', {}, `${Number((Number(p) * 100).toPrecision(6))} %`),
          h('td', {}, p3(v)),
          h('td', {}, ci ? `[${p3(ci[0])}, ${p3(ci[1])}]` : '—'),
        );
      }),
    ),
  );
}

function histogramFigure(
  id: string,
  values: (number | null)[],
  col: string,
  side: string,
  threshold: number | null,
): HTMLElement {
  const hist = histogram(values);
  const { data, thresholdDrawn } = histogramLines(hist, threshold);
  const label =
    threshold === null ? 'threshold' : `threshold ${side === 'above' ? '>' : '<'} ${fmt(threshold)}${unitText(col)}`;
  const fig = plot({
    title: `Histogram of ${bare(col)}`,
    xLabel: withUnit(col),
    yLabel: 'samples per bin [-]',
    file: `${id}-histogram-${col}`,
    series: [
      { label: `samples per ${fmt(hist.step)}${unitText(col)} bin`, color: '#0969da', width: 1.5 },
      { label, color: LINE_RED, width: 2, dash: [8, 4] },
    ],
    data,
    yRange: histogramYRange(hist, yTickCount()), // the top tick covers the tallest bin
  });
  fig.dataset.bins = String(hist.counts.length);
  fig.dataset.threshold = thresholdDrawn ? String(threshold) : '';
  if (threshold !== null && !thresholdDrawn)
    fig.append(h('p', { class: 'muted' }, `The ${label} lies far outside the histogram and is not drawn.`));
  return fig;
}

function sobolFigure(id: string, doc: StatisticsDoc): HTMLElement {
  const title = `Sobol' indices of ${bare(doc.column)}`;
  if (!doc.sobol) return h('p', { class: 'muted sobol' }, `${title}: fewer than 2 complete base samples so far.`);
  const bars: SobolBar[] = Object.entries(doc.sobol).map(([axis, s]) => ({ name: readableName(axis), ...s }));
  const text = sobolSvg(title, bars, measureText);
  const svg = new DOMParser().parseFromString(text, 'image/svg+xml').documentElement;
  return h(
    'figure',
    { class: 'plot-bars', 'data-title': title, 'data-bars': bars.length },
    h(
      'figcaption',
      {},
      h('strong', {}, title),
      ` — first order (Saltelli 2010) and total (Jansen) per axis, from ${doc.sobol_base_samples ?? '?'} base samples`,
    ),
    h(
      'div',
      { role: 'img', 'aria-label': `${title}: first order and total index per sweep axis` },
      document.importNode(svg, true),
    ),
    h(
      'div',
      { class: 'plot-tools' },
      h('button', { type: 'button', onclick: () => downloadText(`${id}-sobol.svg`, text, 'image/svg+xml') }, 'SVG'),
    ),
  );
}
