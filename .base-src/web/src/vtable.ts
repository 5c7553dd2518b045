// A virtualised, sortable table: only the rows in view (plus a margin) are in the DOM, so a
// 10^5-row sweep table scrolls as fast as a 10-row one.
import { h, fmt } from './dom';
import { Cell, sortRows } from './shape';

const ROW_H = 26;

export function virtualTable(
  columns: string[],
  rows: Cell[][],
  opts: { height?: number; cell?: (col: string, v: Cell) => Node | string; header?: (col: string) => string } = {},
): HTMLElement {
  let view = rows;
  let sortCol = -1,
    desc = false;
  const height = opts.height ?? 420;
  const body = h('div', { class: 'vt-body', tabindex: 0, role: 'rowgroup', 'aria-label': 'table rows (scroll)' });
  body.style.height = `${height}px`;
  const spacer = h('div', { class: 'vt-spacer' });
  const win = h('div', { class: 'vt-window' });
  body.append(spacer, win);
  const template = columns.map(() => 'minmax(7em, 1fr)').join(' ');
  const head = h('div', { class: 'vt-head', role: 'row' });
  head.style.gridTemplateColumns = template;
  const buttons = columns.map((c, i) =>
    h(
      'button',
      { type: 'button', role: 'columnheader', title: c, onclick: () => sortBy(i) },
      opts.header ? opts.header(c) : c,
    ),
  );
  head.append(...buttons);
  const render = () => {
    spacer.style.height = `${view.length * ROW_H}px`;
    const first = Math.max(0, Math.floor(body.scrollTop / ROW_H) - 10);
    const last = Math.min(view.length, first + Math.ceil(height / ROW_H) + 20);
    win.style.transform = `translateY(${first * ROW_H}px)`;
    win.replaceChildren(
      ...view.slice(first, last).map((r) => {
        const row = h(
          'div',
          { class: 'vt-row', role: 'row' },
          ...r.map((v, i) => h('span', { role: 'cell' }, opts.cell ? opts.cell(columns[i], v) : fmt(v))),
        );
        row.style.gridTemplateColumns = template;
        return row;
      }),
    );
  };
  const sortBy = (i: number) => {
    desc = sortCol === i ? !desc : false;
    sortCol = i;
    view = sortRows(rows, i, desc);
    buttons.forEach((b, k) => b.setAttribute('aria-sort', k === i ? (desc ? 'descending' : 'ascending') : 'none'));
    render();
  };
  let pending = false;
  body.addEventListener('scroll', () => {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => {
      pending = false;
      render();
    });
  });
  const wrap = h(
    'div',
    { class: 'vt', role: 'table', 'aria-rowcount': rows.length, 'data-rows': rows.length },
    head,
    body,
  );
  render();
  return wrap;
}
