import { defineConfig } from 'vite';

// The bundle is served by `dualblock serve` from the build tree: relative asset paths, no CDN.
export default defineConfig({
  base: './',
  build: { outDir: 'dist', chunkSizeWarningLimit: 2000, sourcemap: false },
  server: { proxy: { '/api': 'http://127.0.0.1:8080' } },
});
