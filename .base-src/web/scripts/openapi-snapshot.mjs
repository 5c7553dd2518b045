// Writes web/openapi.json: the server's GET /openapi.json, from which `npm run types` generates
// src/openapi.d.ts. Run it after an API change (the browser tests fail while the snapshot and
// the served document differ).
//   node scripts/openapi-snapshot.mjs [path/to/cablessail]
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const webDir = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const bin = resolve(process.argv[2] ?? join(webDir, '..', 'build', 'cablessail'));
const dir = mkdtempSync(join(tmpdir(), 'cablessail-snapshot-'));
const proc = spawn(bin, ['serve', '--db', join(dir, 'x.db'), '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
try {
  const base = await new Promise((ok, fail) => {
    let text = '';
    proc.stdout.on('data', (c) => {
      text += c;
      const m = /(https?:\/\/\S+)/.exec(text);
      if (m) ok(m[1].replace(/\/$/, ''));
    });
    proc.once('exit', (code) => fail(new Error(`server exited ${code}`)));
  });
  const doc = await (await fetch(`${base}/openapi.json`)).json();
  writeFileSync(join(webDir, 'openapi.json'), JSON.stringify(doc, null, 2) + '\n');
  console.log(`wrote openapi.json (${Object.keys(doc.components.schemas).length} schemas) from ${bin}`);
} finally {
  proc.kill('SIGTERM');
  rmSync(dir, { recursive: true, force: true });
}
