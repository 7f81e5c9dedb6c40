// Validates glTF files with the Khronos glTF-Validator (npm gltf-validator); exits non-zero on any error.
// Usage: (cd tools/gltf-validate && npm install) && node tools/gltf-validate/validate.js scenes/*.gltf
const v = require('gltf-validator'); const fs = require('fs'); const path = require('path');
(async () => { let bad = 0;
for (const f of process.argv.slice(2)) {
  const data = new Uint8Array(fs.readFileSync(f));
  const r = await v.validateBytes(data, { uri: f, externalResourceFunction: (uri) => new Promise((res, rej) => { try { res(new Uint8Array(fs.readFileSync(path.resolve(path.dirname(f), decodeURIComponent(uri))))); } catch (e) { rej(e.toString()); } }) });
  const msgs = r.issues.messages.map(m => `${m.severity} ${m.code} ${m.pointer || ''} ${m.message}`);
  console.log(`${f}: errors ${r.issues.numErrors} warnings ${r.issues.numWarnings} infos ${r.issues.numInfos}`);
  for (const m of msgs) console.log('   ', m);
  if (r.issues.numErrors > 0) bad++;
} process.exit(bad ? 1 : 0); })();
