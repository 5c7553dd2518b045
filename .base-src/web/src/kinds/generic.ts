// Kinds without a dedicated view: every numeric table in the result (and every numeric array,
// as index/value), plotted over its first column, and the table itself.
import { h } from '../dom';
import { align, column, isNum, isTable, Table } from '../shape';
import { plot } from '../plot';
import { virtualTable } from '../vtable';
import type { KindView } from './registry';
import { axisLabel } from './common';

// Every {columns, rows} table and every numeric array in a result, by JSON pointer.
export function findTables(value: unknown, path = ''): { path: string; table: Table }[] {
  if (isTable(value)) return [{ path, table: value }];
  const out: { path: string; table: Table }[] = [];
  if (Array.isArray(value)) {
    if (value.length > 1 && value.every(isNum)) {
      return [{ path, table: { columns: ['index', 'value'], rows: value.map((v, i) => [i, v]) } }];
    }
    value.forEach((v, i) => out.push(...findTables(v, `${path}/${i}`)));
  } else if (typeof value === 'object' && value !== null) {
    for (const [k, v] of Object.entries(value))
      out.push(...findTables(v, `${path}/${k.replace(/~/g, '~0').replace(/\//g, '~1')}`));
  }
  return out;
}

function views(r: unknown, id: string): HTMLElement[] {
  const out: HTMLElement[] = [];
  for (const { path, table } of findTables(r).slice(0, 8)) {
    const numeric = table.columns.filter((c) => column(table, c).some(isNum));
    out.push(h('h2', {}, path || '/'));
    if (numeric.length >= 2) {
      const [x, ...ys] = numeric;
      const data = align(ys.slice(0, 6).map((c) => ({ x: column(table, x), y: column(table, c) })));
      out.push(
        plot({
          title: path,
          xLabel: axisLabel(x),
          yLabel: ys.length === 1 ? axisLabel(ys[0]) : 'value [-]',
          file: `${id}${path.replace(/\//g, '-')}`,
          series: ys.slice(0, 6).map((c) => ({ label: c })),
          data,
        }),
      );
    }
    out.push(virtualTable(table.columns, table.rows, { height: 220 }));
  }
  if (!out.length) out.push(h('pre', {}, JSON.stringify(r, null, 2)));
  return out;
}

export const genericView: KindView<unknown> = {
  views,
  curve: (r) => {
    const t = findTables(r)[0]?.table;
    if (!t) return null;
    const num = t.columns.filter((c) => column(t, c).some(isNum));
    return num.length >= 2 ? { xLabel: num[0], yLabel: num[1], x: column(t, num[0]), y: column(t, num[1]) } : null;
  },
};
