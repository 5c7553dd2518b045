// Browser tests of the dashboard: a real server and SQLite file seeded by real jobs over HTTP,
// Debian's chromium headless. Screenshots of each page and the SVG of each plot go to
// tests/browser/out/ (git-ignored).
//   node tests/browser/run.mjs [path/to/cablessail]
import assert from 'node:assert/strict';
import { mkdirSync, readFileSync, readdirSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { startServer, client, browser, signedIn, repoDir, webDir } from './harness.mjs';
import { checkPlots } from './plots.mjs';
import { statisticsTests } from './statistics.mjs';

const shots = join(webDir, 'tests', 'browser', 'out');
mkdirSync(shots, { recursive: true });
for (const f of readdirSync(shots)) rmSync(join(shots, f));
const example = (name) =>
  JSON.parse(readFileSync(join(repoDir, 'schemas', 'examples', `${name}.request.json`), 'utf8'));
const started = Date.now();
const server = await startServer();
const api = client(server.base, server.writer);
let failures = 0;
const results = [];

async function seed() {
  const mc = (name, margin, tags) =>
    api.post('/v1/jobs', {
      kind: 'mission_check',
      name,
      tags,
      spec: { spacecraft: 'solar_cruiser', margin, elements: 58, curve_points: 11 },
    });
  const a = await mc('SC margin 2', 2, ['seed', 'table-2.7']);
  const b = await mc('SC margin 1.5', 1.5, ['seed']);
  const m = await api.post('/v1/jobs', { kind: 'motor_run', name: 'motor 1 s', spec: { duration_s: 1 } });
  const s = await api.post('/v1/sweeps', {
    kind: 'mission_check',
    name: 'radius x length',
    base: {
      spacecraft: { preset: 'solar_cruiser', boom: {} },
      boom_length: 'given',
      roll_method: 'none',
      elements: 58,
      curve_points: 11,
    },
    axes: [
      { path: '/spacecraft/boom/cable_radius_m', values: [0.02, 0.03, 0.04] },
      { path: '/spacecraft/boom/length_m', range: { from: 30, to: 60, points: 4 } },
    ],
    collect: { outcome: '/outcome', tension_n: '/required_tension_n', deflection_m: '/boom_displacement_m' },
  });
  const fk = await api.post('/v1/jobs', {
    kind: 'fk_poly',
    name: 'fk poly',
    spec: { boom: { preset: 'solar_cruiser' }, validation_points: 5 },
  });
  const nn = await api.post('/v1/jobs', {
    kind: 'nn_fk',
    name: 'nn small',
    spec: {
      boom: { preset: 'solar_cruiser' },
      model: 'ccsub',
      samples: 300,
      layers: 1,
      nodes: 8,
      epochs: 300,
      optimizer: 'adam',
      seed: 3,
    },
  });
  const am = await api.post('/v1/jobs', {
    kind: 'assumed_modes',
    name: 'rod transient',
    spec: {
      boom: { preset: 'polycarbonate_rod_3ft' },
      damping: { model: 'modal_ratios', ratios: [0.05] },
      duration_s: 3,
    },
  });
  const pc = await api.post('/v1/jobs', {
    kind: 'prototype_compare',
    name: 'rod vs measured',
    spec: { prototype: 'polycarbonate_rod_3ft' },
  });
  const bs = await api.post('/v1/jobs', example('boom_statics'));
  const pf = await api.post('/v1/jobs', example('poly_fit'));
  const ts = await api.post('/v1/jobs', example('tension_sweep'));
  // Design searches (issue 23): a one-variable minimise, a two-variable search over the same
  // axes as the sweep above, and FORM.
  const searchBase = { control: 'attitude', roll_method: 'none', elements: 58, curve_points: 5 };
  const ds1 = await api.post('/v1/jobs', { ...example('design_search'), name: 'smallest radius' });
  const ds2 = await api.post('/v1/jobs', {
    kind: 'design_search',
    name: 'shortest boom',
    spec: {
      evaluate: [
        {
          name: 'sc',
          kind: 'mission_check',
          base: { spacecraft: { preset: 'solar_cruiser', boom: {} }, boom_length: 'given', ...searchBase },
        },
      ],
      variables: [
        { name: 'L', path: '/spacecraft/boom/length_m', min: 30, max: 60 },
        { name: 'r', path: '/spacecraft/boom/cable_radius_m', min: 0.02, max: 0.04 },
      ],
      constraints: [
        { result: '/outcome', equals: 'pass' },
        // 20 N: the shortest boom is at the radius bound, with infeasible evaluations around it
        { result: '/required_tension_n', max: 20 },
      ],
      goal: { minimize: 'L' },
      tolerance: 1e-3,
      max_evaluations: 80,
    },
  });
  const ds3 = await api.post('/v1/jobs', {
    kind: 'design_search',
    name: 'radius reliability',
    spec: {
      evaluate: [
        {
          name: 'sc',
          kind: 'mission_check',
          base: { spacecraft: { preset: 'solar_cruiser', boom: {} }, max_tension_n: 200, ...searchBase },
        },
      ],
      variables: [
        { name: 'r', path: '/spacecraft/boom/cable_radius_m', distribution: 'normal', mean: 0.02, sd: 0.002 },
      ],
      constraints: [{ result: '/required_tension_n', max: 95 }],
      goal: { reliability: 'form' },
    },
  });
  // A sweep whose last axis is not numeric (requirement sets): the line plot's x must be the margin.
  const s2 = await api.post('/v1/sweeps', {
    kind: 'mission_check',
    name: 'margin x requirements',
    base: { spacecraft: 'solar_cruiser', roll_method: 'none', elements: 58, curve_points: 11 },
    axes: [
      { path: '/margin', values: [1.5, 2, 3] },
      { path: '/requirements', values: ['combined', 'sbir_2022'] },
    ],
    collect: { outcome: '/outcome', tension_n: '/required_tension_n' },
  });
  // Three axes: the heatmap holds the third at a chosen value; long pointers for the labels.
  const s3 = await api.post('/v1/sweeps', {
    kind: 'mission_check',
    name: 'three axes',
    base: {
      spacecraft: { preset: 'solar_cruiser', boom: {} },
      boom_length: 'given',
      roll_method: 'none',
      elements: 58,
      curve_points: 11,
    },
    axes: [
      { path: '/margin', values: [1.5, 2] },
      { path: '/spacecraft/boom/cable_radius_m', values: [0.02, 0.03] },
      { path: '/spacecraft/boom/length_m', values: [30, 40] },
    ],
    collect: { outcome: '/outcome', tension_n: '/required_tension_n' },
  });
  for (const j of [a, b, m, fk, nn, am, pc, bs, pf, ts, ds1, ds2, ds3])
    assert.equal((await api.wait(`/v1/jobs/${j.id}`)).state, 'succeeded', j.id);
  await api.wait(`/v1/sweeps/${s.id}`);
  await api.wait(`/v1/sweeps/${s2.id}`);
  await api.wait(`/v1/sweeps/${s3.id}`);
  return {
    a: a.id,
    b: b.id,
    m: m.id,
    s: s.id,
    s2: s2.id,
    s3: s3.id,
    fk: fk.id,
    nn: nn.id,
    am: am.id,
    pc: pc.id,
    bs: bs.id,
    pf: pf.id,
    ts: ts.id,
    ds1: ds1.id,
    ds2: ds2.id,
    ds3: ds3.id,
  };
}

// The committed OpenAPI snapshot (web/openapi.json, the source of src/openapi.d.ts) is the
// document this server serves: an API change without a new snapshot fails here.
await (async () => {
  const served = await (await fetch(`${server.base}/openapi.json`)).json();
  const snapshot = JSON.parse(readFileSync(join(webDir, 'openapi.json'), 'utf8'));
  try {
    assert.deepEqual(snapshot, served);
    results.push('ok   web/openapi.json is the served document');
  } catch {
    failures++;
    results.push(
      'FAIL web/openapi.json differs from the served /openapi.json: run npm run snapshot, then npm run types',
    );
  }
})();

const ids = await seed();
const chrome = await browser();

async function test(name, fn) {
  const ctx = await chrome.newContext({ viewport: { width: 1280, height: 900 }, acceptDownloads: true });
  const t0 = Date.now();
  try {
    await fn(ctx);
    results.push(`ok   ${name} (${Date.now() - t0} ms)`);
  } catch (e) {
    failures++;
    results.push(`FAIL ${name}: ${e.stack ?? e}`);
    for (const p of ctx.pages())
      await p
        .screenshot({ path: join(shots, `FAIL-${name.replace(/\W+/g, '-')}.png`), fullPage: true })
        .catch(() => {});
  } finally {
    await ctx.close();
  }
}
const shot = (page, name) => page.screenshot({ path: join(shots, `${name}.png`), fullPage: true });
// Pixels of a canvas that are not background (white or transparent).
const inkCount = (page, selector) =>
  page.$eval(selector, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && (d[i] < 240 || d[i + 1] < 240 || d[i + 2] < 240)) n++;
    return n;
  });
const clean = (s) => {
  assert.deepEqual(s.violations, [], 'no CSP violations or page errors');
  assert.ok(!s.urls.some((u) => u.includes(server.writer) || u.includes(server.reader)), 'no token in any URL');
};

await test('runs list loads and filters (kind, tag, name), state in the URL', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer);
  const { page } = s;
  // the newest runs are a sweep's children, grouped under their sweep and hidden
  await page.waitForSelector('tr[data-id]:not([hidden])');
  assert.ok((await page.$$('tr[data-id]:not([hidden])')).length >= 4);
  await page.selectOption('#f-kind', 'motor_run');
  await page.click('form.filters button[type=submit]');
  await page.waitForFunction(
    () => location.hash.includes('kind=motor_run') && [...document.querySelectorAll('tr[data-id]')].length === 1,
  );
  assert.equal(await page.textContent('tr[data-id] td:nth-child(3)'), 'motor_run');
  await page.goto(`${server.base}/#/runs?tag=seed`);
  await page.waitForFunction(() => document.querySelectorAll('tr[data-id]').length === 2);
  await page.goto(`${server.base}/#/runs?tag=seed&name=${encodeURIComponent('margin 1.5')}`);
  await page.waitForFunction(() => document.querySelectorAll('tr[data-id]').length === 1);
  assert.equal(await page.getAttribute('tr[data-id]', 'data-id'), ids.b);
  await page.goto(`${server.base}/#/runs?sweep=${ids.s}&limit=5`);
  await page.waitForFunction(() => document.querySelectorAll('tr[data-id]').length === 5);
  await page.click('text=Next →');
  await page.waitForFunction(
    () => location.hash.includes('cursor=') && document.querySelectorAll('tr[data-id]').length === 5,
  );
  // The runs list groups a sweep's children under it, collapsed until opened.
  await page.goto(`${server.base}/#/runs?limit=100`);
  const group = `tr.sweep-group[data-sweep="${ids.s}"]`;
  await page.waitForSelector(group);
  const children = `tr.sweep-child[data-id]`;
  assert.ok((await page.$$(children)).length >= 12);
  assert.ok(await page.$$eval(children, (rows) => rows.every((r) => r.hidden)), 'collapsed by default');
  await page.click(`${group} button[aria-expanded="false"]`);
  const shown = await page.$$eval(`${children}:not([hidden])`, (rows) => rows.length);
  assert.equal(shown, 12, "the sweep's 12 runs shown");
  await shot(page, 'runs');
  // A finished job's phase is final: nn_fk reported data_set ... training, and ended done.
  assert.equal((await api.get(`/v1/jobs/${ids.nn}`)).phase, 'done');
  clean(s);
});

await test('mission_check page draws torque vs tension with axis labels, requirement line and binding case', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/run/${ids.a}`);
  const { page } = s;
  await page.waitForSelector('figure.plot[data-hline-rows]');
  const fig = 'figure.plot[data-title="Pitch/yaw torque vs tension"]';
  assert.equal(await page.getAttribute(fig, 'data-x-label'), 'tension [N]');
  assert.equal(await page.getAttribute(fig, 'data-y-label'), 'torque [N·m]');
  assert.ok((await inkCount(page, `${fig} canvas`)) > 2000, 'canvas has a drawing');
  const result = await api.get(`/v1/jobs/${ids.a}/result`);
  assert.match(await page.textContent(`${fig} figcaption`), /margin 2 × requirement/);
  assert.ok((await page.textContent(`${fig} .u-legend`)).includes(`${result.binding.pitch_yaw} (binding)`));
  // The requirement line is red dashes across the plot on the row it was drawn at.
  const reds = await page.$eval(fig, (f) => {
    const c = f.querySelector('canvas');
    const y = Number(f.dataset.hlineRows.split(',')[0]);
    const d = c.getContext('2d').getImageData(0, y, c.width, 1).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] > 180 && d[i + 1] < 80 && d[i + 2] < 90) n++;
    return n;
  });
  assert.ok(reds > 100, `requirement line drawn (${reds} red px)`);
  // PNG and CSV export of the plot.
  const [png] = await Promise.all([page.waitForEvent('download'), page.click(`${fig} button:text("PNG")`)]);
  assert.deepEqual([...readFileSync(await png.path()).subarray(0, 4)], [0x89, 0x50, 0x4e, 0x47]);
  // SVG export: well-formed, one path per case, the requirement line and the axis labels in it.
  const [svg] = await Promise.all([page.waitForEvent('download'), page.click(`${fig} button:text("SVG")`)]);
  const svgText = readFileSync(await svg.path(), 'utf8');
  assert.match(svgText, /^<svg xmlns="http:\/\/www.w3.org\/2000\/svg"/);
  assert.match(svgText, /margin 2 × requirement/);
  assert.match(svgText, /class="x-label"[^>]*>tension \[N\]</);
  const svgPaths = await page.evaluate((t) => {
    const d = new DOMParser().parseFromString(t, 'image/svg+xml');
    return d.querySelector('parsererror') ? -1 : d.querySelectorAll('path.series').length;
  }, svgText);
  assert.equal(svgPaths, result.pitch_yaw.length, 'one vector path per pitch/yaw case');
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click(`${fig} button:text("CSV")`)]);
  const lines = readFileSync(await csv.path(), 'utf8')
    .trim()
    .split('\n');
  assert.match(lines[0], /^tension \[N\],sia0/);
  assert.equal(lines.length, 1 + result.pitch_yaw[0].curve.rows.length);
  // The crossing region is readable in its zoomed panel, the found twist marked on the roll plot.
  const svgs = await checkPlots(page, 'mission_check', shots);
  const zoom = svgs['Crossing region (zoomed)'];
  assert.ok(zoom, 'zoomed crossing panel');
  assert.match(zoom.text, /found [\d.]+ N/);
  assert.match(zoom.text, /margin 2 × requirement/);
  if (result.roll.length) assert.match(svgs['Roll torque vs twist'].text, /found twist [\d.]+ deg/);
  await shot(page, 'mission_check');
  clean(s);
});

await test('motor_run page plots series with the hardware limits', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/run/${ids.m}`);
  await s.page.waitForSelector('figure.plot[data-title="Currents"][data-hline-rows]');
  assert.ok((await inkCount(s.page, 'figure.plot[data-title="Position"] canvas')) > 1000);
  assert.match(await s.page.textContent('figure.plot[data-title="Currents"] figcaption'), /safe_current/);
  await checkPlots(s.page, 'motor_run', shots);
  await shot(s.page, 'motor_run');
  clean(s);
});

// A plot by title: drawn (ink on its canvas) with the given axis labels.
async function drawn(page, title, xLabel, yLabel, minInk = 500) {
  const fig = `figure.plot[data-title="${title}"]`;
  await page.waitForSelector(fig);
  assert.equal(await page.getAttribute(fig, 'data-x-label'), xLabel, `${title} x label`);
  assert.equal(await page.getAttribute(fig, 'data-y-label'), yLabel, `${title} y label`);
  const ink = await inkCount(page, `${fig} canvas`);
  assert.ok(ink > minInk, `${title} has a drawing (${ink} px)`);
  return fig;
}

await test('fk_poly page: data and fit per chosen output, residuals, R² tables', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/run/${ids.fk}`);
  const r = await api.get(`/v1/jobs/${ids.fk}/result`);
  const c = r.chosen[0].fit;
  const fig = await drawn(s.page, `${c.y} vs ${c.x}: data and fit`, `${c.x} [m]`, `${c.y} [m]`);
  assert.ok((await s.page.textContent(`${fig} .u-legend`)).includes(`order-${c.order} fit`));
  await drawn(s.page, `${c.y} fit residual`, `${c.x} [m]`, 'data − fit [m]');
  assert.equal(await s.page.$$eval('figure.plot', (f) => f.length), 2 * r.chosen.length);
  assert.match(await s.page.textContent('main'), /R² on the fit data/);
  // The data CSV of the fit plot has every sample of the fit's node set.
  const [csv] = await Promise.all([s.page.waitForEvent('download'), s.page.click(`${fig} button:text("CSV")`)]);
  const rows = r.data.find((d) => d.nodes === c.nodes).table.rows.length;
  assert.equal(
    readFileSync(await csv.path(), 'utf8')
      .trim()
      .split('\n').length,
    1 + rows,
  );
  await checkPlots(s.page, 'fk_poly', shots);
  await shot(s.page, 'fk_poly');
  clean(s);
});

await test('nn_fk page: training curve and validation RMSE per output', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/run/${ids.nn}`);
  await drawn(s.page, 'Training curve', 'epoch [-]', 'loss (half-MSE, Eq 3.17) [-]');
  // The loss on a log axis, so the later epochs are not flat on zero.
  const svgs = await checkPlots(s.page, 'nn_fk', shots);
  assert.equal(svgs['Training curve'].dataset.yLog, 'true');
  const table = await s.page.textContent('main table.data');
  for (const o of ['x1_m', 'x3_m', 'qw', 'mean', 'uniform_random', 'chebyshev_random'])
    assert.ok(table.includes(o), `${o} in the RMSE table`);
  await shot(s.page, 'nn_fk');
  clean(s);
});

await test('nn_fk training curve is drawn live while the job trains', async (ctx) => {
  const long = await api.post('/v1/jobs', {
    kind: 'nn_fk',
    name: 'nn long',
    spec: {
      boom: { preset: 'solar_cruiser' },
      model: 'ccsub',
      samples: 5000,
      layers: 3,
      nodes: 32,
      epochs: 10000,
      optimizer: 'adam',
      seed: 4,
    },
  });
  try {
    await api.wait(
      `/v1/jobs/${long.id}`,
      (x) => x.state !== 'queued' && (x.state !== 'running' || x.live?.curve),
      60000,
    );
    const s = await signedIn(ctx, server.base, server.writer, `#/run/${long.id}`);
    const fig = await drawn(s.page, 'Training curve', 'epoch [-]', 'loss (half-MSE, Eq 3.17) [-]', 200);
    const epochOf = async () => Number(/Epoch (\d+) of 10000/.exec(await s.page.textContent('main'))?.[1]);
    const first = await epochOf();
    assert.ok(first > 0, 'live epoch shown');
    await s.page.waitForFunction(
      (f) => Number(/Epoch (\d+)/.exec(document.querySelector('main').textContent)?.[1]) > f,
      first,
      { timeout: 15000 },
    );
    assert.equal((await api.get(`/v1/jobs/${long.id}`)).state, 'running');
    assert.ok(await s.page.$(fig));
    await shot(s.page, 'nn_fk-live');
    clean(s);
  } finally {
    await api.post(`/v1/jobs/${long.id}/cancel`);
  }
});

await test('assumed_modes page: transient with envelope, equilibrium and statics lines', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/run/${ids.am}`);
  const fig = await drawn(s.page, 'Tip transient', 'time [s]', 'tip deflection [m]', 2000);
  await s.page.waitForSelector(`${fig}[data-hline-rows]`);
  const caption = await s.page.textContent(`${fig} figcaption`);
  assert.match(caption, /assumed-modes equilibrium/);
  assert.match(caption, /statics \(cc\)/);
  assert.ok((await s.page.textContent(`${fig} .u-legend`)).includes('envelope upper_m'));
  assert.match(await s.page.textContent('main'), /Equilibrium vs statics/);
  await checkPlots(s.page, 'assumed_modes', shots);
  await shot(s.page, 'assumed_modes');
  clean(s);
});

await test('prototype_compare page: model curve with measured and simulated set points', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/run/${ids.pc}`);
  const tip = await drawn(s.page, 'Tip deflection vs motor angle', 'motor angle [rad]', 'tip deflection [m]');
  await drawn(s.page, 'Motor torque vs motor angle', 'motor angle [rad]', 'torque [N·m]');
  const legend = await s.page.textContent(`${tip} .u-legend`);
  for (const l of ['model', 'measured', 'model at set points', 'thesis simulation'])
    assert.ok(legend.includes(l), `${l} in the legend`);
  // The measured points are drawn as red dots on the canvas.
  const reds = await s.page.$eval(`${tip} canvas`, (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] > 180 && d[i + 1] < 80 && d[i + 2] < 90) n++;
    return n;
  });
  assert.ok(reds > 50, `measured points drawn (${reds} red px)`);
  const r = await api.get(`/v1/jobs/${ids.pc}/result`);
  assert.equal(await s.page.$$eval('main table.data tbody tr', (t) => t.length), r.set_points.length);
  // One angle unit: rad in the plot and in the table.
  assert.match(await s.page.textContent('main table.data thead'), /motor angle \[rad\]/);
  assert.doesNotMatch(await s.page.textContent('main'), /\[rev\]/);
  await checkPlots(s.page, 'prototype_compare', shots);
  await shot(s.page, 'prototype_compare');
  clean(s);
});

await test('sweep page: heatmap over two axes, line plot, virtualised sortable table, CSV', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/sweep/${ids.s}`);
  const { page } = s;
  await page.waitForSelector('figure.plot[data-cells]');
  assert.equal(await page.getAttribute('figure.plot[data-cells]', 'data-cells'), '12');
  assert.ok((await inkCount(page, 'canvas.heatmap')) > 2000);
  await page.selectOption('#hv', 'tension_n');
  await page.waitForFunction(() => location.hash.includes('hv=tension_n'));
  await page.waitForSelector('figure.plot[data-title="tension [N] heatmap"]');
  const [heatSvg] = await Promise.all([
    page.waitForEvent('download'),
    page.click('figure.plot[data-title="tension [N] heatmap"] button:text("SVG")'),
  ]);
  assert.equal(
    (readFileSync(await heatSvg.path(), 'utf8').match(/<rect class="cell"/g) ?? []).length,
    12,
    'the SVG heatmap has a cell per point',
  );
  assert.equal(await page.getAttribute('.vt', 'data-rows'), '12');
  await page.click('.vt-head button[title="tension_n"]');
  const table = await api.get(`/v1/sweeps/${ids.s}/table`);
  const ti = table.columns.indexOf('tension_n');
  const first = await page.textContent(`.vt-row span:nth-child(${ti + 1})`);
  const min = Math.min(...table.rows.map((r) => r[ti]).filter((v) => v !== null));
  assert.equal(Number(first), Number(min.toPrecision(5)), 'sorted ascending by tension_n');
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('text=Download CSV')]);
  assert.equal(
    readFileSync(await csv.path(), 'utf8')
      .trim()
      .split('\n').length,
    13,
  );
  // Readable names (the last pointer segments and the unit), counts as chips.
  assert.match(await page.textContent('.vt-head'), /boom\/cable_radius \[m\]/);
  assert.match(await page.textContent('.chips'), /succeeded 12/);
  await checkPlots(page, 'sweep', shots);
  await shot(page, 'sweep');
  clean(s);
});

// A design search's page: the answer table, what binds it, and the trace plots with units.
async function searchPage(ctx, id, name) {
  const s = await signedIn(ctx, server.base, server.writer, `#/run/${id}`);
  const r = await api.get(`/v1/jobs/${id}/result`);
  await s.page.waitForSelector('figure.plot');
  const main = await s.page.textContent('main');
  assert.match(main, new RegExp(`${r.goal} by ${r.method}`));
  for (const b of r.binding ?? []) assert.ok(main.includes(b), `binding ${b} listed`);
  const svgs = await checkPlots(s.page, name, shots);
  return { s, r, svgs, main };
}

await test('design_search page: a minimise search, its optimum, binding constraint and trace', async (ctx) => {
  const { s, r, svgs } = await searchPage(ctx, ids.ds1, 'design_search-minimise');
  await drawn(s.page, 'Trace: r', 'evaluation [-]', 'r [m]', 100);
  await drawn(s.page, 'Trace: sc/required_tension_n', 'evaluation [-]', 'sc/required_tension_n [N]', 100);
  // The optimum's row: r and its value to the table's precision; the limit drawn and labelled.
  const row = await s.page.textContent('main table.data tbody tr');
  assert.ok(row.startsWith('r') && row.includes(String(Number(r.optimum.r.toPrecision(5)))), row);
  assert.match(svgs['Trace: sc/required_tension_n'].text, /limit sc\/required_tension_n ≤ 90 N/);
  assert.match(svgs['Trace: r'].text, />answer</);
  assert.match(await s.page.textContent('main'), /Sensitivity at the answer/);
  await shot(s.page, 'design_search-minimise');
  clean(s);
});

await test('design_search page: two variables over the plane with the feasible region shaded', async (ctx) => {
  const { s, r, svgs } = await searchPage(ctx, ids.ds2, 'design_search-plane');
  assert.equal(r.trace.columns.slice(1, 3).join(), 'L,r');
  await drawn(s.page, 'Evaluations over L and r', 'L [m]', 'r [m]', 100);
  const plane = svgs['Evaluations over L and r'].text;
  assert.ok((plane.match(/<rect class="region feasible"/g) ?? []).length > 0, 'feasible region shaded');
  assert.ok((plane.match(/<rect class="region infeasible"/g) ?? []).length > 0, 'infeasible region shaded');
  const dots = (plane.match(/<circle cx/g) ?? []).length;
  assert.ok(dots >= r.evaluations, `every evaluation drawn (${dots} dots, ${r.evaluations} evaluations)`);
  await shot(s.page, 'design_search-plane');
  clean(s);
});

await test('design_search page: FORM reliability index, failure probability and importance', async (ctx) => {
  const { s, r } = await searchPage(ctx, ids.ds3, 'design_search-form');
  const tables = await s.page.$$eval('main table.data', (t) => t.map((x) => x.textContent));
  const form = tables.find((t) => t.includes('probability of failure'));
  assert.ok(form && form.includes(String(Number(r.beta.toPrecision(5)))), form);
  assert.ok(form.includes(String(Number(r.probability_of_failure.toPrecision(5)))));
  assert.ok(
    tables.some((t) => t.includes('importance α²') && t.includes(String(Number(r.design_point.r.toPrecision(5))))),
  );
  await drawn(s.page, 'Trace: sc/required_tension_n', 'evaluation [-]', 'sc/required_tension_n [N]', 50);
  await shot(s.page, 'design_search-form');
  clean(s);
});

await test("sweep heatmap overlays a design search's evaluations and answer", async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/sweep/${ids.s}`);
  const { page } = s;
  await page.waitForSelector('#ds');
  await page.selectOption('#ds', ids.ds2);
  await page.waitForFunction(() => location.hash.includes('ds='));
  await page.waitForSelector('figure.plot[data-cells][data-marks]:not([data-marks="0"])');
  const r = await api.get(`/v1/jobs/${ids.ds2}/result`);
  const marks = Number(await page.getAttribute('figure.plot[data-cells]', 'data-marks'));
  assert.equal(marks, r.trace.rows.length + 1, 'every evaluation and the answer');
  const [legendRight, width] = await page.$eval('canvas.heatmap', (c) => [Number(c.dataset.legendRight), c.width]);
  assert.ok(legendRight <= width, `the overlay's legend fits the canvas (${legendRight} of ${width} px)`);
  const [svg] = await Promise.all([
    page.waitForEvent('download'),
    page.click('figure.plot[data-cells] button:text("SVG")'),
  ]);
  const text = readFileSync(await svg.path(), 'utf8');
  assert.equal((text.match(/class="mark answer"/g) ?? []).length, 1);
  assert.match(text, /search shortest boom/);
  await checkPlots(page, 'sweep-overlay', shots);
  await shot(page, 'sweep-overlay');
  clean(s);
});

await test('sweep page: a preset axis is not the default x; the line plot is drawn over the margin', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/sweep/${ids.s2}`);
  const { page } = s;
  const fig = await drawn(page, 'tension [N] over margin', 'margin [-]', 'tension [N]');
  const svgs = await checkPlots(page, 'sweep-margin', shots);
  // The heatmap's requirement-set axis is names: no unit, no [-].
  const heat = svgs['outcome heatmap'].text;
  assert.match(heat, /class="x-label"[^>]*data-categorical="true">requirements</);
  assert.ok(
    (svgs['tension [N] over margin'].text.match(/<path class="series"[^>]* d="M/g) ?? []).length >= 1,
    'a line drawn',
  );
  assert.ok(await page.$(fig));
  await shot(page, 'sweep-margin');
  clean(s);
});

await test('sweep page over three axes: the third held at a chosen value, no label cut off', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/sweep/${ids.s3}`);
  const { page } = s;
  await page.waitForSelector('figure.plot[data-cells]');
  // length x margin, 2 x 2 cells at the first cable radius, of the sweep's 8 points
  assert.equal(await page.getAttribute('figure.plot[data-cells]', 'data-cells'), '4');
  assert.equal(await page.$$eval('select[id^="hf-"]', (s) => s.length), 1, "the heatmap's held axis");
  assert.equal(await page.$$eval('select[id^="lf-"]', (s) => s.length), 1, "the line plot's held axis");
  await page.selectOption('select[id^="hf-"]', '0.03');
  await page.waitForFunction(() =>
    decodeURIComponent(location.hash).includes('hf/spacecraft/boom/cable_radius_m=0.03'),
  );
  await page.waitForSelector('figure.plot[data-cells="4"]');
  const svgs = await checkPlots(page, 'sweep-3-axes', shots);
  const heat = Object.entries(svgs).find(([t]) => t.endsWith('heatmap'))[1].text;
  assert.match(heat, /class="x-label"[^>]*>boom\/length \[m\]</);
  assert.match(heat, /class="y-label"[^>]*>margin \[-\]</);
  await shot(page, 'sweep-3-axes');
  clean(s);
});

await test('boom_statics page: equal axis scaling and the cable displacement', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/run/${ids.bs}`);
  const { page } = s;
  await drawn(page, 'Deformed backbone, side view (x1–x3)', 'x3 [m]', 'x1 [m]');
  const svgs = await checkPlots(page, 'boom_statics', shots);
  const d = svgs['Deformed backbone, side view (x1–x3)'].dataset;
  const ux = (d.x1 - d.x0) / d.pw,
    uy = (d.y1 - d.y0) / d.ph;
  assert.ok(Math.abs(ux / uy - 1) < 1e-6, `one metre as long on both axes (${ux} vs ${uy} m/px)`);
  const r = await api.get(`/v1/jobs/${ids.bs}/result`);
  assert.match(await page.textContent('main'), /Cable displacement per tendon/);
  assert.ok((await page.textContent('main')).includes(String(Number(r.tendon_displacement_m[0].toPrecision(5)))));
  await shot(page, 'boom_statics');
  clean(s);
});

await test('poly_fit page: data, fit and residuals with R² and RMSE', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/run/${ids.pf}`);
  const { page } = s;
  const r = await api.get(`/v1/jobs/${ids.pf}/result`);
  const y = r.fits[0].y;
  await drawn(page, `${y}: data and fit`, 'x [-]', `${y} [-]`, 200);
  await drawn(page, `${y}: residual of the chosen fit`, 'x [-]', 'data − fit [-]', 50);
  assert.match(await page.textContent('main .fit-stats'), /R² [\d.]+, RMSE [\d.e-]+/);
  const svgs = await checkPlots(page, 'poly_fit', shots);
  assert.match(svgs[`${y}: data and fit`].text, /data-label="data"/);
  await shot(page, 'poly_fit');
  clean(s);
});

await test('tension_sweep page: ticks at round values labelled with them', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/run/${ids.ts}`);
  await drawn(s.page, 'Tip deflection vs tension', 'tension [N]', 'tip deflection [m]');
  await checkPlots(s.page, 'tension_sweep', shots);
  await shot(s.page, 'tension_sweep');
  clean(s);
});

await test('submit form: 422 shown at the field, then a job that appears in the list', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, '#/submit?kind=mission_check');
  const { page } = s;
  await page.waitForSelector('#s-margin');
  // The schema's order (spacecraft first, as the schema file writes it), the unit beside its field.
  const order = await page.$$eval('form.submit [data-field]', (f) => f.map((x) => x.dataset.field));
  assert.deepEqual(order.slice(0, 3), ['spacecraft', 'boom_length', 'control']);
  assert.equal(await page.textContent('[data-field="max_tension_n"] .unit'), 'N');
  await page.fill('#s-name', 'from the browser');
  await page.fill('#s-elements', '58');
  await page.fill('#s-margin', '-1');
  await page.click('form.submit button[type=submit]');
  await page.waitForFunction(() => document.getElementById('m-margin').textContent.length > 0);
  assert.equal(await page.getAttribute('#s-margin', 'aria-invalid'), 'true');
  await shot(page, 'submit-422');
  await page.fill('#s-margin', '3');
  await page.click('form.submit button[type=submit]');
  await page.waitForFunction(() => location.hash.startsWith('#/run/'));
  const id = decodeURIComponent(new URL(page.url()).hash.split('/')[2]);
  await api.wait(`/v1/jobs/${id}`);
  await page.goto(`${server.base}/#/runs`);
  await page.waitForSelector(`tr[data-id="${id}"]`);
  assert.match(await page.textContent(`tr[data-id="${id}"]`), /from the browser/);
  const job = await api.get(`/v1/jobs/${id}`);
  assert.equal(job.spec.margin, 3);
  assert.equal(job.created_by, 'alice');
  clean(s);
});

await test('submit form offers the presets: choosing one fills the field, the job runs on it', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, '#/submit?kind=boom_statics');
  const { page } = s;
  await page.waitForSelector('#p-boom');
  // required first
  assert.equal(await page.getAttribute('form.submit [data-field]', 'data-field'), 'boom');
  const booms = (await api.get('/v1/presets')).categories.boom;
  const rod = booms.find((b) => b.name === 'tape_trac_1m');
  assert.ok(rod, 'preset tape_trac_1m listed');
  const options = await page.$$eval('#p-boom option', (o) => o.map((x) => x.value).filter(Boolean));
  assert.deepEqual(
    options,
    booms.map((b) => b.name),
  );
  await page.selectOption('#p-boom', 'tape_trac_1m');
  assert.equal(await page.inputValue('#s-boom'), '{"preset":"tape_trac_1m"}');
  await page.fill('#s-name', 'preset from the form');
  await page.click('form.submit button[type=submit]');
  await page.waitForFunction(() => location.hash.startsWith('#/run/'));
  const id = decodeURIComponent(new URL(page.url()).hash.split('/')[2]);
  const job = await api.wait(`/v1/jobs/${id}`);
  assert.equal(job.spec.boom.length_m, rod.value.length_m);
  assert.equal(job.state, 'succeeded', JSON.stringify(job.error));
  await shot(page, 'submit-preset');
  clean(s);
});

await test('compare overlays two runs and lists the spec difference', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, `#/compare?ids=${ids.a},${ids.b}`);
  const { page } = s;
  await page.waitForSelector('figure.plot');
  const legend = await page.textContent('figure.plot .u-legend');
  assert.ok(legend.includes('SC margin 2') && legend.includes('SC margin 1.5'), legend);
  assert.ok((await inkCount(page, 'figure.plot canvas')) > 2000);
  assert.match(await page.textContent('table.diff'), /\/spec\/margin/);
  const cmp = Object.values(await checkPlots(page, 'compare', shots))[0].text;
  for (const m of ['margin 2 × requirement', 'margin 1.5 × requirement', 'found'])
    assert.ok(cmp.includes(m), `${m} drawn on the overlay`);
  assert.equal((cmp.match(/<circle cx[^>]*r="5"/g) ?? []).length, 2, 'a found point per run');
  await shot(page, 'compare');
  clean(s);
});

await test('a reader token sees no submit, no cancel, no run-again', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.reader, `#/run/${ids.a}`);
  const { page } = s;
  await page.waitForSelector('figure.plot');
  assert.match(await page.textContent('#who'), /reader/);
  assert.equal(await page.$('nav a[href="#/submit"]'), null);
  assert.equal(await page.$('text=Run again with changes'), null);
  await page.goto(`${server.base}/#/submit`);
  await page.waitForSelector('h1');
  assert.equal(await page.$('form.submit'), null);
  await shot(page, 'reader');
  clean(s);
});

await test('labels on every field, keyboard navigation, text contrast', async (ctx) => {
  const s = await signedIn(ctx, server.base, server.writer, '#/submit?kind=boom_statics');
  const { page } = s;
  await page.waitForSelector('#s-boom');
  for (const hash of ['#/submit?kind=boom_statics', '#/runs', `#/sweep/${ids.s}`]) {
    await page.goto(`${server.base}/${hash}`);
    await page.waitForSelector('main h1');
    const unlabeled = await page.$$eval('input, select, textarea', (els) =>
      els.filter((e) => !(e.labels?.length || e.getAttribute('aria-label'))).map((e) => e.outerHTML.slice(0, 80)),
    );
    assert.deepEqual(unlabeled, [], `unlabelled fields on ${hash}`);
  }
  // Tab from the top: skip link, then the nav, then the run links; Enter opens a run.
  await page.goto(`${server.base}/#/runs?tag=seed`);
  await page.reload(); // a fresh document: focus starts at the top (the token stays in the tab)
  await page.waitForSelector('tr[data-id]');
  await page.keyboard.press('Tab');
  assert.equal(await page.evaluate(() => document.activeElement.className), 'skip');
  await page.keyboard.press('Tab');
  assert.equal(await page.evaluate(() => document.activeElement.textContent), 'Runs');
  let reached = false;
  for (let i = 0; i < 40 && !reached; ++i) {
    await page.keyboard.press('Tab');
    reached = await page.evaluate(() => document.activeElement.matches('tr[data-id] a'));
  }
  assert.ok(reached, 'a run link is reachable by Tab');
  const outline = await page.evaluate(() => getComputedStyle(document.activeElement).outlineStyle);
  assert.notEqual(outline, 'none', 'focus is visible');
  await page.keyboard.press('Enter');
  await page.waitForFunction(() => location.hash.startsWith('#/run/'));
  // WCAG AA 4.5:1 for the text colours used.
  const worst = await page.evaluate(() => {
    const lum = (c) => {
      const [r, g, b] = c
        .match(/\d+/g)
        .slice(0, 3)
        .map(Number)
        .map((v) => {
          v /= 255;
          return v <= 0.03928 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4;
        });
      return 0.2126 * r + 0.7152 * g + 0.0722 * b;
    };
    const bg = (el) => {
      for (let e = el; e; e = e.parentElement) {
        const c = getComputedStyle(e).backgroundColor;
        if (!/rgba\(.*, 0\)$/.test(c) && c !== 'transparent') return c;
      }
      return 'rgb(255,255,255)';
    };
    let min = Infinity,
      at = '';
    for (const el of document.querySelectorAll('a, button, label, p, span, td, th, h1, h2, small, figcaption')) {
      if (!el.textContent.trim() || !el.offsetParent) continue;
      const a = lum(getComputedStyle(el).color),
        b = lum(bg(el));
      const ratio = (Math.max(a, b) + 0.05) / (Math.min(a, b) + 0.05);
      if (ratio < min) {
        min = ratio;
        at = el.outerHTML.slice(0, 60);
      }
    }
    return { min, at };
  });
  assert.ok(worst.min >= 4.5, `contrast ${worst.min.toFixed(2)} at ${worst.at}`);
  clean(s);
});

await test('runs list polls a running job and cancels it', async (ctx) => {
  const long = await api.post('/v1/jobs', {
    kind: 'mission_check',
    name: 'long one',
    spec: { spacecraft: 'solar_polar_imager', elements: 24000, curve_points: 201 },
  });
  const s = await signedIn(ctx, server.base, server.writer, '#/runs?name=long');
  const row = `tr[data-id="${long.id}"]`;
  await s.page.waitForSelector(`${row}[data-state="running"] progress`, { timeout: 30000 });
  await s.page.click(`${row} button:text("Cancel")`);
  await s.page.waitForSelector(`${row}[data-state="cancelled"]`, { timeout: 15000 });
  assert.equal((await api.get(`/v1/jobs/${long.id}`)).state, 'cancelled');
  clean(s);
});

await statisticsTests({ test, api, server, signedIn, shot, inkCount, clean, shots });

await chrome.close();
server.stop();
console.log(results.join('\n'));
console.log(
  `browser tests: ${results.length - failures} passed, ${failures} failed, ${((Date.now() - started) / 1000).toFixed(1)} s; screenshots in ${shots}`,
);
process.exit(failures ? 1 : 0);
