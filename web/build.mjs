// Bundles the report front-end into ONE JavaScript file (report.js) and ONE CSS file
// (report.css) that the C++ report writer embeds into every report.html.
//
//   node build.mjs --outdir DIR [--modules DIR/node_modules]
//
// --modules names the node_modules folder to resolve packages from (CMake runs `npm ci` in
// the build tree, not in the source tree); without it the folder beside this script is used.
// The output is ASCII only (charset: 'ascii'), so it can sit in C++ raw string literals.

import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));

function parse_args(argv) {
  const args = { outdir: path.join(here, 'dist'), modules: path.join(here, 'node_modules') };
  for (let i = 0; i < argv.length; ++i) {
    const key = argv[i];
    const value = argv[i + 1];
    if ((key === '--outdir' || key === '--modules') && value !== undefined) {
      args[key.slice(2)] = path.resolve(value);
      ++i;
    } else {
      throw new Error(`build.mjs: unknown argument ${key} (use --outdir DIR [--modules DIR])`);
    }
  }
  return args;
}

const args = parse_args(process.argv.slice(2));
const require = createRequire(path.join(args.modules, 'resolve-from-here.js'));
const esbuild = require('esbuild');

fs.mkdirSync(args.outdir, { recursive: true });

const common = {
  bundle: true,
  minify: true,
  legalComments: 'none',
  charset: 'ascii',
  nodePaths: [args.modules],
  logLevel: 'warning',
  write: false,
};

const js = await esbuild.build({
  ...common,
  entryPoints: [path.join(here, 'src', 'main.js')],
  format: 'iife',
  target: ['chrome110', 'firefox110', 'safari16'],
  // The page is a file:// document with no server: nothing may be loaded at run time.
  supported: { 'dynamic-import': false },
  // CSS imported by the sources goes into its own bundle below, not into the JS.
  loader: { '.css': 'empty' },
  define: { 'process.env.NODE_ENV': '"production"' },
});

const css = await esbuild.build({
  ...common,
  entryPoints: [path.join(here, 'src', 'report.css')],
  loader: { '.css': 'css' },
});

function only_output(result, what) {
  if (result.outputFiles.length !== 1) {
    throw new Error(`build.mjs: expected one ${what} output, got ${result.outputFiles.length}`);
  }
  return result.outputFiles[0].text;
}

const js_text = only_output(js, 'JavaScript');
const css_text = only_output(css, 'CSS');
// The bundle goes inside <script> and <style> elements of the page.
if (/<\/script/i.test(js_text)) throw new Error('build.mjs: the JS bundle contains "</script"');
if (/<\/style/i.test(css_text)) throw new Error('build.mjs: the CSS bundle contains "</style"');

fs.writeFileSync(path.join(args.outdir, 'report.js'), js_text);
fs.writeFileSync(path.join(args.outdir, 'report.css'), css_text);
console.log(`report bundle: report.js ${(js_text.length / 1024).toFixed(0)} KiB, ` +
            `report.css ${(css_text.length / 1024).toFixed(0)} KiB -> ${args.outdir}`);
