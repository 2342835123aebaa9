// What the browser clients share: a loopback HTTP server for a page, its assets and the file
// under test, and Debian's Chromium driven by puppeteer-core (no browser download), WebGL
// on SwiftShader (no GPU).
import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import { extname, join, normalize } from 'node:path';
import puppeteer from 'puppeteer-core';

const kTypes = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript',
                 '.css': 'text/css', '.glb': 'model/gltf-binary', '.x3d': 'model/x3d+xml',
                 '.json': 'application/json', '.png': 'image/png', '.jpg': 'image/jpeg',
                 '.svg': 'image/svg+xml' };

// Serves `routes` (URL path → Buffer, string, or { type, body }) and every file under each `trees` prefix
// (URL prefix → directory) on 127.0.0.1, a free port. Resolves to { url, close }.
export async function serve(routes, trees = {}) {
  const server = createServer(async (req, res) => {
    const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    try {
      if (path in routes) {
        const r = routes[path];
        const typed = typeof r === 'object' && !Buffer.isBuffer(r);
        res.writeHead(200, { 'content-type': typed ? r.type : kTypes[extname(path)] ?? 'text/html' });
        res.end(typed ? r.body : r);
        return;
      }
      for (const [prefix, dir] of Object.entries(trees)) {
        const rest = normalize(path.slice(prefix.length));
        if (path.startsWith(prefix) && !rest.startsWith('..')) {
          const body = await readFile(join(dir, rest));
          res.writeHead(200, { 'content-type': kTypes[extname(path)] ?? 'application/octet-stream' });
          res.end(body);
          return;
        }
      }
      res.writeHead(path === '/favicon.ico' ? 204 : 404).end();
    } catch {
      res.writeHead(404).end();
    }
  });
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  return { url: `http://127.0.0.1:${server.address().port}`, close: () => server.close() };
}

// `args`: more Chromium switches (e.g. the host certificate's key pinned as trusted).
export function launch(args = []) {
  return puppeteer.launch({
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
           '--ignore-gpu-blocklist', ...args],
  });
}
