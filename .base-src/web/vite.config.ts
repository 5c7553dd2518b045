import { defineConfig } from 'vitest/config';

// Output: dist/index.html (revalidated on each load) and dist/assets/<name>-<hash>.{js,css}
// (immutable), served by the C++ server (api/static_assets.cpp). No inline scripts: the module
// preload polyfill would be one, and every browser we target supports modulepreload.
export default defineConfig({
  build: {
    outDir: 'dist',
    assetsDir: 'assets',
    assetsInlineLimit: 0,
    modulePreload: { polyfill: false },
    target: 'es2020',
    reportCompressedSize: true,
  },
  test: { include: ['tests/unit/**/*.test.ts'], environment: 'node' },
});
