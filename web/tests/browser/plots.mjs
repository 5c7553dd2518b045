// Checks of the plots as an engineer reads them, on the SVG each plot exports, rendered in this
// Chromium (so text boxes are the browser's own): every tick label equals the value at its
// position to the label's precision; no two text boxes overlap and none is cut off; every axis
// has a label with a unit in [brackets]. The canvas's ticks (data-x-ticks/data-y-ticks) are
// checked the same way. Each SVG is kept in the output directory beside the screenshots.
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

// How far a label may be from its tick's value: half a unit of its last digit.
export function tolerance(label) {
  const m = /^(-?\d+)(?:\.(\d+))?(?:e(-?\d+))?$/.exec(label.trim());
  if (!m) return null;
  const decimals = (m[2] ?? '').length - Number(m[3] ?? 0);
  return 0.5 * 10 ** -decimals;
}

export function tickProblems(pairs, what) {
  const out = [];
  for (const [v, label] of pairs) {
    const tol = tolerance(label);
    if (tol === null) out.push(`${what}: tick label "${label}" is not a number`);
    else if (Math.abs(Number(label) - v) > tol * (1 + 1e-9)) out.push(`${what}: tick label "${label}" at ${v}`);
  }
  return out;
}

// Runs in the page: renders the SVG text and reports what an engineer would mistrust.
function svgProblems(text) {
  const host = document.createElement('div');
  host.style.position = 'absolute';
  host.style.left = '0';
  host.style.top = '0';
  host.innerHTML = text;
  document.body.append(host);
  const svg = host.querySelector('svg');
  const out = [];
  const frame = svg.getBoundingClientRect();
  const d = svg.dataset;
  const [left, top, pw, ph, x0, x1, y0, y1] = ['left', 'top', 'pw', 'ph', 'x0', 'x1', 'y0', 'y1'].map((k) =>
    Number(d[k]),
  );
  const lin = (p, a0, a1, start, len, log, flip) => {
    let f = (p - start) / len;
    if (flip) f = 1 - f;
    return log ? 10 ** (Math.log10(a0) + f * (Math.log10(a1) - Math.log10(a0))) : a0 + f * (a1 - a0);
  };
  const ticks = [];
  for (const g of svg.querySelectorAll('g.tick')) {
    const isX = g.classList.contains('x');
    const line = g.querySelector('line');
    const pos = Number(line.getAttribute(isX ? 'x1' : 'y1'));
    const at = (p) =>
      isX ? lin(p, x0, x1, left, pw, d.xLog === 'true', false) : lin(p, y0, y1, top, ph, d.yLog === 'true', true);
    // the value at the tick's position, and how much the 0.01 px rounding of it can move it
    ticks.push({
      axis: isX ? 'x' : 'y',
      label: g.querySelector('text').textContent,
      value: at(pos),
      slack: Math.abs(at(pos + 0.006) - at(pos - 0.006)),
    });
  }
  const texts = [...svg.querySelectorAll('text')].filter((t) => t.textContent.trim());
  const boxes = texts.map((t) => ({ t: t.textContent, r: t.getBoundingClientRect() }));
  for (const b of boxes) {
    if (
      b.r.left < frame.left - 0.5 ||
      b.r.right > frame.right + 0.5 ||
      b.r.top < frame.top - 0.5 ||
      b.r.bottom > frame.bottom + 0.5
    )
      out.push(`"${b.t}" is cut off`);
  }
  const shrink = 1; // px: glyph boxes include some leading
  for (let i = 0; i < boxes.length; ++i)
    for (let j = i + 1; j < boxes.length; ++j) {
      const a = boxes[i].r,
        b = boxes[j].r;
      if (
        a.left < b.right - shrink &&
        b.left < a.right - shrink &&
        a.top < b.bottom - shrink &&
        b.top < a.bottom - shrink
      )
        out.push(`"${boxes[i].t}" overlaps "${boxes[j].t}"`);
    }
  // Reference-line and marker labels sit on no curve: no segment of a series' path and no dot of
  // a points-only series passes through a label's text box.
  const segs = [];
  for (const path of svg.querySelectorAll('path.series')) {
    for (const sub of (path.getAttribute('d') ?? '').split('M').filter(Boolean)) {
      const n = sub
        .split(/[L\s]+/)
        .filter(Boolean)
        .map(Number);
      for (let i = 0; i + 3 < n.length; i += 2) segs.push([n[i], n[i + 1], n[i + 2], n[i + 3]]);
      if (n.length === 2) segs.push([n[0], n[1], n[0], n[1]]);
    }
  }
  for (const c of svg.querySelectorAll('g.series circle')) {
    const [cx, cy, r] = ['cx', 'cy', 'r'].map((k) => Number(c.getAttribute(k)));
    segs.push([cx - r, cy, cx + r, cy], [cx, cy - r, cx, cy + r]);
  }
  const hits = (b, [x0, y0, x1, y1]) => {
    let t0 = 0,
      t1 = 1;
    const dx = x1 - x0,
      dy = y1 - y0;
    for (const [p, q] of [
      [-dx, x0 - b.left],
      [dx, b.right - x0],
      [-dy, y0 - b.top],
      [dy, b.bottom - y0],
    ]) {
      if (p === 0) {
        if (q < 0) return false;
        continue;
      }
      const t = q / p;
      if (p < 0) t0 = Math.max(t0, t);
      else t1 = Math.min(t1, t);
      if (t0 > t1) return false;
    }
    return true;
  };
  for (const t of svg.querySelectorAll('g.labels text')) {
    const r = t.getBoundingClientRect();
    const b = {
      left: r.left - frame.left + 1,
      right: r.right - frame.left - 1,
      top: r.top - frame.top + 1,
      bottom: r.bottom - frame.top - 1,
    };
    if (segs.some((sg) => hits(b, sg))) out.push(`label "${t.textContent}" sits on a curve`);
  }
  for (const cls of ['x-label', 'y-label']) {
    const el = svg.querySelector(`text.${cls}`);
    const t = el?.textContent ?? '';
    // a categorical axis (preset names, requirement sets) has no unit, and says so
    if (el?.getAttribute('data-categorical') === 'true') {
      if (/\[-\]/.test(t)) out.push(`${cls} "${t}" is categorical but carries [-]`);
    } else if (!/\[[^\]]+\]/.test(t)) out.push(`${cls} "${t}" names no unit`);
  }
  host.remove();
  return { problems: out, ticks, dataset: { ...d } };
}

export function svgTickProblems(ticks, what) {
  const out = [];
  for (const t of ticks) {
    const tol = tolerance(t.label);
    if (tol === null) out.push(`${what}: ${t.axis} tick label "${t.label}" is not a number`);
    else if (Math.abs(Number(t.label) - t.value) > tol * (1 + 1e-6) + t.slack)
      out.push(`${what}: ${t.axis} tick label "${t.label}" sits at ${t.value}`);
  }
  return out;
}

// Every plot (and heatmap) on the page: its SVG export checked and kept as <name>-<n>.svg;
// returns the checked SVGs by figure title for a test's own assertions.
export async function checkPlots(page, name, outDir) {
  const figs = await page.$$('figure.plot');
  assert.ok(figs.length > 0, `${name}: plots drawn`);
  const byTitle = {};
  let n = 0;
  for (const fig of figs) {
    n += 1;
    const title = await fig.getAttribute('data-title');
    const button = await fig.$('button:text("SVG")');
    const [dl] = await Promise.all([page.waitForEvent('download'), button.click()]);
    const text = readFileSync(await dl.path(), 'utf8');
    writeFileSync(join(outDir, `${name}-${n}.svg`), text);
    const r = await page.evaluate(svgProblems, text);
    const problems = [...r.problems, ...svgTickProblems(r.ticks, 'svg')];
    const heat = (await fig.getAttribute('data-cells')) !== null;
    if (!heat) {
      for (const axis of ['x', 'y']) {
        const pairs = JSON.parse((await fig.getAttribute(`data-${axis}-ticks`)) ?? '[]');
        if (!pairs.length) problems.push(`canvas: no ${axis} ticks`);
        problems.push(...tickProblems(pairs, `canvas ${axis}`));
      }
    }
    assert.deepEqual(problems, [], `${name} plot ${n} "${title}"`);
    byTitle[title] = { text, ...r };
  }
  return byTitle;
}
