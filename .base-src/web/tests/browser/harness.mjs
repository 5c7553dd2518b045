// A real `cablessail serve` on a temp SQLite file with --auth required and the built dashboard,
// tokens made by `cablessail token create`, jobs seeded over HTTP, and Debian's chromium driven
// by playwright-core. Shared by the browser tests (run.mjs) and the timing script (bench/).
import { spawn, execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { createInterface } from 'node:readline';
import { chromium } from 'playwright-core';

const here = dirname(fileURLToPath(import.meta.url));
export const webDir = resolve(here, '../..');
export const repoDir = resolve(webDir, '..');

export function binary() {
  const b = process.env.CABLESSAIL_BINARY ?? process.argv[2] ?? join(repoDir, 'build/cablessail');
  if (!existsSync(b)) throw new Error(`no server binary at ${b} (build it, or pass its path)`);
  return resolve(b);
}

export async function startServer() {
  const bin = binary();
  const dir = mkdtempSync(join(tmpdir(), 'cablessail-web-'));
  const db = join(dir, 'web.db');
  const token = (user, role) =>
    execFileSync(bin, ['token', 'create', '--db', db, '--user', user, '--project', 'sails', '--role', role], {
      encoding: 'utf8',
      stdio: ['ignore', 'pipe', 'ignore'],
    })
      .trim()
      .split('\n')[0];
  const writer = token('alice', 'writer');
  const reader = token('rita', 'reader');
  const proc = spawn(
    bin,
    [
      'serve',
      '--db',
      db,
      '--port',
      '0',
      '--auth',
      'required',
      '--web-root',
      join(webDir, 'dist'),
      '--submit-rate-per-s',
      '0',
    ],
    { stdio: ['ignore', 'pipe', 'pipe'] },
  );
  const log = [];
  proc.stderr.on('data', (d) => log.push(String(d)));
  const line = await new Promise((ok, fail) => {
    const rl = createInterface({ input: proc.stdout });
    rl.once('line', ok);
    proc.once('exit', (code) => fail(new Error(`server exited ${code}: ${log.join('')}`)));
  });
  const base = /(https?:\/\/[^ ]+)/.exec(line)[1];
  const stop = () => {
    proc.kill('SIGTERM');
    rmSync(dir, { recursive: true, force: true });
  };
  return { base, writer, reader, stop, log };
}

export function client(base, tok) {
  const call = async (method, path, body) => {
    const res = await fetch(base + path, {
      method,
      headers: { Authorization: `Bearer ${tok}`, ...(body ? { 'Content-Type': 'application/json' } : {}) },
      body: body ? JSON.stringify(body) : undefined,
    });
    const json = await res.json();
    if (!res.ok) throw new Error(`${method} ${path}: ${res.status} ${JSON.stringify(json)}`);
    return json;
  };
  return {
    get: (p) => call('GET', p),
    post: (p, b) => call('POST', p, b),
    async wait(path, until = (x) => !['queued', 'running'].includes(x.state), timeoutMs = 120000) {
      const end = Date.now() + timeoutMs;
      for (;;) {
        const x = await call('GET', path);
        if (until(x)) return x;
        if (Date.now() > end) throw new Error(`timeout waiting for ${path} (${x.state})`);
        await new Promise((r) => setTimeout(r, 100));
      }
    },
  };
}

export async function browser() {
  const args = ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage'];
  return chromium.launch({ executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium', headless: true, args });
}

// A page signed in with a token the way a user does it: typed into the token box (kept in
// sessionStorage by the app, never in a URL).
export async function signedIn(ctx, base, tok, hash = '#/runs') {
  const page = await ctx.newPage();
  const violations = [];
  const urls = [];
  page.on('console', (m) => {
    if (/Content Security Policy|Refused to/i.test(m.text())) violations.push(m.text());
  });
  page.on('pageerror', (e) => violations.push(`pageerror: ${e.message}`));
  page.on('request', (r) => urls.push(r.url()));
  await page.goto(`${base}/${hash}`);
  await page.fill('#token', tok);
  await page.click('.token button[type=submit]');
  await page.waitForFunction(
    () =>
      !/not signed in/.test(document.getElementById('who').textContent ?? '') &&
      document.getElementById('who').textContent !== '',
  );
  return { page, violations, urls };
}
