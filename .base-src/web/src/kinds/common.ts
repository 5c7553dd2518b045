// What the kinds' views share: a short table in the page and axis names with their units.
import { h, fmt } from '../dom';
import { Cell, unitOf } from '../shape';

// A short table in the page (a handful of rows; long ones use virtualTable); `highlight` marks rows.
export function smallTable(
  columns: string[],
  rows: Cell[][],
  highlight: (row: Cell[]) => boolean = () => false,
  caption?: string,
): HTMLElement {
  return h(
    'table',
    { class: 'data' },
    caption ? h('caption', {}, caption) : null,
    h('thead', {}, h('tr', {}, ...columns.map((t) => h('th', { scope: 'col' }, t)))),
    h(
      'tbody',
      {},
      ...rows.map((row) => h('tr', { class: highlight(row) ? 'binding' : '' }, ...row.map((v) => h('td', {}, fmt(v))))),
    ),
  );
}

// A field name as an axis label with its unit ([-] when the API's name carries none).
export const axisLabel = (name: string) => `${name} [${unitOf(name) || '-'}]`;

// A number or null (the API's nullable numbers, and fields an older stored result lacks).
export const numOrNull = (v: unknown): number | null => (typeof v === 'number' && Number.isFinite(v) ? v : null);
