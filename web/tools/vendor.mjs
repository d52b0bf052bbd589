#!/usr/bin/env node
// Copies the dashboard's third-party browser files from node_modules into web/vendor/.
// web/vendor/ is generated (gitignored); scripts/setup runs this after `npm ci`.
// Usage: node web/tools/vendor.mjs        (from anywhere; paths are relative to this file)
import { copyFileSync, existsSync, mkdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const web = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const vendor = path.join(web, 'vendor');

const files = [
  ['uplot/dist/uPlot.esm.js', 'uPlot.esm.js'],
  ['uplot/dist/uPlot.min.css', 'uPlot.min.css'],
  // three.js: the module build imports three.core.js beside it; OrbitControls imports the bare
  // specifier 'three', which index.html's import map points at vendor/three/three.module.js.
  ['three/build/three.module.js', 'three/three.module.js'],
  ['three/build/three.core.js', 'three/three.core.js'],
  ['three/examples/jsm/controls/OrbitControls.js', 'three/OrbitControls.js'],
  ['three/LICENSE', 'three/LICENSE'],
  ['uplot/LICENSE', 'uPlot.LICENSE'],
  // qrcode-generator's ES module build (MIT; its licence is in the file's header comment): the
  // patient screen dialog draws the QR code of the screen's address with it, on the page.
  ['qrcode-generator/dist/qrcode.mjs', 'qrcode-generator.esm.js'],
];

mkdirSync(vendor, { recursive: true });
let copied = 0;
for (const [from, to] of files) {
  const src = path.join(web, 'node_modules', from);
  const dst = path.join(vendor, to);
  mkdirSync(path.dirname(dst), { recursive: true });
  if (!existsSync(src)) {
    console.error(`vendor: ${src} is missing; run "npm ci" in ${web} first`);
    process.exit(1);
  }
  if (existsSync(dst) && readFileSync(src).equals(readFileSync(dst))) continue;
  copyFileSync(src, dst);
  copied++;
}
if (copied) console.log(`vendor: copied ${copied} file(s) into ${path.relative(process.cwd(), vendor) || vendor}`);
