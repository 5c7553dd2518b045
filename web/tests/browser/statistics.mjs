// Browser tests of a sampling sweep's statistics panel (src/pages/sweep_statistics.ts), called from
// run.mjs with its helpers: a sobol sweep of Solar Cruiser's tension under a normal cable-radius
// tolerance (T = 0.02 · 86.43860 / r N exactly, attitude, roll none), so P(T > 95 N) = 0.1837 must
// lie in the interval the page shows; and a saltelli sweep whose page draws the Sobol' bars.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { checkPlots, tickProblems } from './plots.mjs';

const base = {
  spacecraft: { preset: 'solar_cruiser', boom: {} },
  control: 'attitude',
  roll_method: 'none',
  max_tension_n: 200,
};
const radius = { path: '/spacecraft/boom/cable_radius_m', distribution: { type: 'normal', mean: 0.02, sd: 0.002 } };
const EXACT = 0.1837; // Φ((0.02 · 86.43860 / 95 − 0.02) / 0.002)

// Red pixels (the threshold's colour) on a canvas.
const redCount = (page, selector) =>
  page.$eval(selector, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] > 180 && d[i + 1] < 80 && d[i + 2] < 90) n++;
    return n;
  });

// Both sweeps, submitted and finished (a failure fails the tests that need them).
async function submit(api) {
  const sobol = await api.post('/v1/sweeps', {
    kind: 'mission_check',
    name: 'tolerance sobol',
    base,
    mode: 'sample',
    sampling: 'sobol',
    samples: 200,
    seed: 7,
    axes: [radius],
    collect: { tension_n: '/required_tension_n', outcome: '/outcome' },
  });
  const saltelli = await api.post('/v1/sweeps', {
    kind: 'mission_check',
    name: 'tolerance saltelli',
    base,
    mode: 'sample',
    sampling: 'saltelli',
    samples: 64,
    seed: 7,
    axes: [radius, { path: '/margin', distribution: { type: 'uniform', min: 1.8, max: 2.2 } }],
    collect: { tension_n: '/required_tension_n' },
  });
  for (const s of [sobol, saltelli]) assert.equal((await api.wait(`/v1/sweeps/${s.id}`)).state, 'succeeded', s.id);
  return { sobol, saltelli };
}

export async function statisticsTests({ test, api, server, signedIn, shot, inkCount, clean, shots }) {
  const ready = submit(api);
  ready.catch(() => {}); // awaited (and reported) by each test

  await test('sampling sweep: histogram with threshold, probability with interval, convergence, CSV', async (ctx) => {
    const { sobol } = await ready;
    const s = await signedIn(ctx, server.base, server.writer, `#/sweep/${sobol.id}?st=95`);
    const { page } = s;
    const hist = 'figure.plot[data-title="Histogram of tension"]';
    await page.waitForSelector(`${hist}[data-hline-rows]`);
    assert.equal(await page.getAttribute(hist, 'data-x-label'), 'tension [N]');
    assert.equal(await page.getAttribute(hist, 'data-y-label'), 'samples per bin [-]');
    assert.equal(await page.getAttribute(hist, 'data-threshold'), '95');
    assert.ok(Number(await page.getAttribute(hist, 'data-bins')) >= 5, 'bins');
    assert.ok((await inkCount(page, `${hist} canvas`)) > 2000, 'histogram drawn');
    const reds = await redCount(page, `${hist} canvas`);
    assert.ok(reds > 100, `threshold line drawn (${reds} red px)`);
    assert.ok((await page.textContent(`${hist} .u-legend`)).includes('threshold > 95 N'));
    // The y axis covers the tallest bin (its count from the plot's CSV) with round ticks, from 0.
    const [hc] = await Promise.all([page.waitForEvent('download'), page.click(`${hist} button:text("CSV")`)]);
    const outline = readFileSync(await hc.path(), 'utf8')
      .trim()
      .split('\n')
      .slice(1)
      .map((r) => Number(r.split(',')[1]));
    const tallest = Math.max(...outline.filter(Number.isFinite));
    const yTicks = JSON.parse(await page.getAttribute(hist, 'data-y-ticks'));
    assert.deepEqual(tickProblems(yTicks, 'histogram y'), []);
    assert.equal(yTicks[0][0], 0, `histogram y ticks ${JSON.stringify(yTicks)} start at 0`);
    assert.ok(
      yTicks[yTicks.length - 1][0] >= tallest,
      `histogram y ticks ${JSON.stringify(yTicks)} reach the tallest bin (${tallest} samples)`,
    );
    // The probability and its interval are the server's, and hold the closed form.
    const stats = await api.get(`/v1/sweeps/${sobol.id}/statistics?column=tension_n&above=95`);
    const text = await page.textContent('.stat-summary');
    const m =
      /P\(tension > 95 N\) = ([\d.]+), 95 % interval \[([\d.]+), ([\d.]+)\] \(Wilson\), (\d+) of 200 samples/.exec(
        text,
      );
    assert.ok(m, text);
    const [p, lo, hi] = [m[1], m[2], m[3]].map(Number);
    assert.equal(p, Number(stats.exceedance.probability.toPrecision(3)));
    assert.equal(lo, Number(stats.exceedance.ci95[0].toPrecision(3)));
    assert.equal(hi, Number(stats.exceedance.ci95[1].toPrecision(3)));
    assert.equal(Number(m[4]), stats.exceedance.events);
    assert.ok(lo <= EXACT && EXACT <= hi, `${EXACT} in [${lo}, ${hi}]`);
    assert.match(await page.textContent('table.quantiles'), /5 %.*50 %.*95 %/s);
    // The threshold in the SVG export: a vertical segment at 95 N.
    const [svg] = await Promise.all([page.waitForEvent('download'), page.click(`${hist} button:text("SVG")`)]);
    const svgText = readFileSync(await svg.path(), 'utf8');
    const seg = /data-label="threshold &gt; 95 N" d="M([\d.]+) ([\d.]+)L([\d.]+) ([\d.]+)"/.exec(svgText);
    assert.ok(seg, 'threshold segment in the SVG');
    assert.equal(seg[1], seg[3], 'vertical');
    const { left, pw, x0, x1 } = Object.fromEntries(
      [...svgText.matchAll(/data-(left|pw|x0|x1)="([-\d.e]+)"/g)].map((x) => [x[1], Number(x[2])]),
    );
    assert.ok(Math.abs(Number(seg[1]) - (left + ((95 - x0) / (x1 - x0)) * pw)) < 0.02, 'at 95 N');
    // Convergence: probability and its interval over the samples.
    const conv = 'figure.plot[data-title="Convergence of P(tension > 95 N)"]';
    await page.waitForSelector(`${conv}[data-render-ms]`);
    assert.equal(await page.getAttribute(conv, 'data-x-label'), 'samples [-]');
    assert.equal(await page.getAttribute(conv, 'data-y-label'), 'probability [-]');
    assert.ok((await inkCount(page, `${conv} canvas`)) > 1000, 'convergence drawn');
    assert.match(await page.textContent(`${conv} .u-legend`), /probability.*95 % interval low.*95 % interval high/s);
    const [cc] = await Promise.all([page.waitForEvent('download'), page.click(`${conv} button:text("CSV")`)]);
    const convRows = readFileSync(await cc.path(), 'utf8')
      .trim()
      .split('\n')
      .slice(1);
    assert.deepEqual(
      convRows.map((r) => Number(r.split(',')[0])),
      stats.convergence.rows.map((r) => r[0]),
    );
    assert.equal(await page.$('figure.plot-bars'), null, 'no Sobol bars on a sobol design');
    await checkPlots(page, 'sweep-statistics', shots);
    await shot(page, 'sweep-statistics');
    // The other side: P(T < 95 N) = 1 − P(T > 95 N) (no child without a value, none at 95 N).
    await page.selectOption('#sd', 'below');
    await page.waitForFunction(() => /P\(tension < 95 N\)/.test(document.querySelector('.stat-summary')?.textContent));
    const below = Number(/= ([\d.]+)/.exec(await page.textContent('.stat-summary'))[1]);
    assert.equal(stats.missing, 0);
    assert.ok(Math.abs(below - (1 - stats.exceedance.probability)) < 0.0006, `${below}`);
    const [csv] = await Promise.all([page.waitForEvent('download'), page.click('text=Download statistics CSV')]);
    const lines = readFileSync(await csv.path(), 'utf8')
      .trim()
      .split('\n');
    assert.equal(lines[0], 'statistic,parameter,value,ci95_low,ci95_high');
    assert.ok(lines.includes('count,,200,,'), lines.join('\n'));
    assert.ok(lines.some((l) => l.startsWith('probability (wilson),below 95,')));
    // A new threshold typed in: the URL and the numbers follow.
    await page.fill('#st', '90');
    await page.press('#st', 'Enter');
    await page.waitForFunction(() => /P\(tension < 90 N\)/.test(document.querySelector('.stat-summary')?.textContent));
    assert.match(page.url(), /st=90/);
    clean(s);
  });

  await test('saltelli sweep: Sobol first/total bars with error bars', async (ctx) => {
    const { saltelli } = await ready;
    const s = await signedIn(ctx, server.base, server.writer, `#/sweep/${saltelli.id}?st=95`);
    const { page } = s;
    const fig = 'figure.plot-bars';
    await page.waitForSelector(fig);
    const stats = await api.get(`/v1/sweeps/${saltelli.id}/statistics?column=tension_n&above=95`);
    assert.equal(stats.sobol_base_samples, 64);
    assert.equal(await page.getAttribute(fig, 'data-bars'), '2');
    assert.equal(await page.$$eval(`${fig} rect.bar`, (r) => r.length), 4);
    assert.equal(await page.$$eval(`${fig} g.errorbar`, (r) => r.length), 4);
    const r = stats.sobol['/spacecraft/boom/cable_radius_m'];
    const radiusBar = await page.$eval(`${fig} g.group[data-name="boom/cable_radius [m]"]`, (g) => ({
      first: Number(g.querySelector('rect.bar.first').dataset.value),
      low: Number(g.querySelector('g.errorbar.first').dataset.low),
      high: Number(g.querySelector('g.errorbar.first').dataset.high),
      height: g.querySelector('rect.bar.first').getBoundingClientRect().height,
    }));
    assert.deepEqual([radiusBar.first, radiusBar.low, radiusBar.high], [r.first, ...r.first_ci95]);
    assert.ok(radiusBar.height > 20, 'the radius bar is drawn');
    // Round y ticks labelled with their values; the y axis names its unit.
    const ticks = await page.$$eval(`${fig} g.tick.y`, (gs) =>
      gs.map((g) => [Number(g.dataset.value), g.querySelector('text').textContent]),
    );
    assert.ok(ticks.length >= 3, 'y ticks');
    assert.deepEqual(tickProblems(ticks, 'sobol y'), []);
    assert.match(await page.textContent(`${fig} text.y-label`), /\[-\]/);
    const [svg] = await Promise.all([page.waitForEvent('download'), page.click(`${fig} button:text("SVG")`)]);
    assert.match(readFileSync(await svg.path(), 'utf8'), /^<svg xmlns="http:\/\/www.w3.org\/2000\/svg"/);
    assert.ok(await page.$('figure.plot[data-title="Histogram of tension"]'));
    assert.equal(await page.$('figure.plot[data-cells]'), null, 'no heatmap over scattered points');
    await shot(page, 'sweep-sobol');
    clean(s);
  });
}
