// Dashboard timings on loopback, against a real server (tests/browser/harness.mjs):
//   first page load (cold cache, median of 5), gzipped size of the built assets (gzip -9 and what
//   the server sends), a 10^5-sample motor_run rendered (six plots of 100,001 points), and the
//   10,000-row table of a poly_fit sweep scrolled end to end (frame times, rows in the DOM).
//   node bench/timing.mjs [path/to/cablessail]
import { readdirSync, readFileSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import http from 'node:http';
import { startServer, client, browser, webDir } from '../tests/browser/harness.mjs';

const files = (d) =>
  readdirSync(d).flatMap((f) => (statSync(join(d, f)).isDirectory() ? files(join(d, f)) : [join(d, f)]));
const dist = join(webDir, 'dist');
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const wireBytes = (url) =>
  new Promise((ok, fail) =>
    http
      .get(url, { headers: { 'Accept-Encoding': 'gzip' } }, (res) => {
        let n = 0;
        res.on('data', (d) => (n += d.length));
        res.on('end', () => ok(n));
      })
      .on('error', fail),
  );

const server = await startServer();
const api = client(server.base, server.writer);
try {
  const raw = files(dist).reduce((s, f) => s + statSync(f).size, 0);
  const gz = files(dist).reduce((s, f) => s + gzipSync(readFileSync(f), { level: 9 }).length, 0);
  let wire = 0;
  for (const f of files(dist)) wire += await wireBytes(server.base + '/' + f.slice(dist.length + 1));
  console.log(
    `assets: ${files(dist).length} files, ${(raw / 1024).toFixed(1)} KB raw, ${(gz / 1024).toFixed(1)} KB gzip -9, ${(wire / 1024).toFixed(1)} KB as served with Accept-Encoding: gzip`,
  );

  const seeded = await api.post('/v1/jobs', {
    kind: 'mission_check',
    name: 'timing',
    spec: { spacecraft: 'solar_cruiser', elements: 58 },
  });
  const motor = await api.post('/v1/jobs', {
    kind: 'motor_run',
    name: 'motor 10 s at 0.1 ms',
    spec: { duration_s: 10, output_dt_s: 0.0001 },
  });
  await api.wait(`/v1/jobs/${seeded.id}`);
  await api.wait(`/v1/jobs/${motor.id}`);
  const chrome = await browser();
  const loads = [],
    navs = [];
  for (let i = 0; i < 5; ++i) {
    const ctx = await chrome.newContext();
    await ctx.addInitScript((t) => sessionStorage.setItem('cablessail.token', t), server.writer);
    const page = await ctx.newPage();
    const t0 = Date.now();
    await page.goto(`${server.base}/#/runs`);
    await page.waitForSelector('tr[data-id]');
    await page.waitForSelector('body[data-route-ms]');
    loads.push(Date.now() - t0);
    navs.push(await page.evaluate(() => performance.getEntriesByType('navigation')[0].loadEventEnd));
    await ctx.close();
  }
  console.log(
    `first page load (cold cache, runs list drawn): median ${median(loads)} ms of [${loads.join(', ')}]; load event median ${median(navs).toFixed(0)} ms`,
  );

  const ctx = await chrome.newContext();
  await ctx.addInitScript((t) => sessionStorage.setItem('cablessail.token', t), server.writer);
  const page = await ctx.newPage();
  await page.goto(`${server.base}/#/runs`);
  await page.waitForSelector('tr[data-id]');
  const renders = [];
  for (let i = 0; i < 3; ++i) {
    await page.evaluate((id) => {
      location.hash = `#/run/${id}?n=${Math.random()}`;
    }, motor.id);
    await page.waitForSelector('body[data-route-ms] figure.plot[data-title="Power"]', { timeout: 120000 });
    const r = await page.evaluate(() => ({
      route: Number(document.body.dataset.routeMs),
      plots: [...document.querySelectorAll('figure.plot')].map((f) => Number(f.dataset.renderMs)),
      points: document.querySelectorAll('figure.plot').length,
    }));
    renders.push(r);
  }
  const per = renders.flatMap((r) => r.plots);
  console.log(
    `10^5-sample motor_run (100,001 rows x 14 columns, 27 MB JSON): one plot of 10^5 points renders in median ${median(per).toFixed(1)} ms (max ${Math.max(...per).toFixed(1)}); the whole page (fetch + parse + six plots) ${renders.map((r) => r.route.toFixed(0)).join(', ')} ms`,
  );

  const sweep = await api.post('/v1/sweeps', {
    kind: 'poly_fit',
    name: '10k rows',
    base: { x: [0, 1, 2, 3, 4], y: { a: [1, 3, 5, 7, 9] }, orders: [1] },
    axes: [
      { path: '/y/a/0', range: { from: 0, to: 1, points: 100 } },
      { path: '/y/a/1', range: { from: 0, to: 1, points: 100 } },
    ],
    collect: { r2: '/fits/0/r2', rmse: '/fits/0/rmse_fit' },
  });
  await api.wait(`/v1/sweeps/${sweep.id}`, undefined, 600000);
  await page.evaluate((id) => {
    location.hash = `#/sweep/${id}`;
  }, sweep.id);
  await page.waitForSelector('.vt[data-rows="10000"]', { timeout: 60000 });
  const scroll = await page.evaluate(async () => {
    const body = document.querySelector('.vt-body');
    const frames = [];
    let last = performance.now();
    for (let i = 0; i < 120; ++i) {
      body.scrollTop = (body.scrollHeight * i) / 120;
      await new Promise((r) => requestAnimationFrame(r));
      const now = performance.now();
      frames.push(now - last);
      last = now;
    }
    return { frames, rows: body.querySelectorAll('.vt-row').length };
  });
  const f = scroll.frames.slice(1).sort((a, b) => a - b);
  console.log(
    `10,000-row sweep table scrolled top to bottom in 120 steps: frame median ${median(f).toFixed(1)} ms, p95 ${f[Math.floor(f.length * 0.95)].toFixed(1)} ms, max ${f[f.length - 1].toFixed(1)} ms; ${scroll.rows} rows in the DOM`,
  );
  await chrome.close();
} finally {
  server.stop();
}
