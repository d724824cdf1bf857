// Validates glTF files with the Khronos glTF-Validator (npm package gltf-validator): prints
// each file's counts and every message, exits 1 when any file has an error or a warning.
// node validate_gltf.js NODE_MODULES_DIR FILE.gltf|FILE.glb...
const fs = require('fs');
const path = require('path');
const validator = require(path.resolve(process.argv[2], 'gltf-validator'));

async function check(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,
    // External images and buffers, relative to the file.
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) => {
        fs.readFile(path.join(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)));
      }),
  });
  const issues = report.issues;
  console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
              `${issues.numInfos} infos, ${issues.numHints} hints`);
  for (const m of issues.messages)
    console.log(`  [${['error', 'warning', 'info', 'hint'][m.severity]}] ${m.code} ${m.pointer || ''}: ${m.message}`);
  return issues.numErrors === 0 && issues.numWarnings === 0;
}

(async () => {
  let ok = true;
  for (const file of process.argv.slice(3)) ok = (await check(file)) && ok;
  process.exit(ok ? 0 : 1);
})().catch((e) => {
  console.log(`validator failed: ${e}`);
  process.exit(1);
});
