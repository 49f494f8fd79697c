// The Khronos glTF validator (npm gltf-validator) on a furrow .glb and the files it names:
// prints its counts and every error and warning, writes the whole report as JSON beside it when
// asked, and exits 1 on any error (0 otherwise; 2 when the file cannot be read).
//
//   node web/test/validate_gltf.mjs FILE.glb [REPORT.json]
import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, resolve, basename } from 'node:path';
import validator from 'gltf-validator';

const [file, reportPath] = process.argv.slice(2);
if (!file) {
  console.error('usage: node validate_gltf.mjs FILE.glb [REPORT.json]');
  process.exit(2);
}
let bytes;
try {
  bytes = new Uint8Array(readFileSync(file));
} catch (e) {
  console.error(`validate_gltf: ${file}: ${e.message}`);
  process.exit(2);
}
const report = await validator.validateBytes(bytes, {
  uri: basename(file),
  maxIssues: 1000,
  externalResourceFunction: (uri) =>
    new Promise((ok, fail) => {
      try {
        ok(new Uint8Array(readFileSync(resolve(dirname(file), decodeURIComponent(uri)))));
      } catch (e) {
        fail(e.message);
      }
    }),
});
if (reportPath) writeFileSync(reportPath, JSON.stringify(report, null, 2));
const issues = report.issues;
for (const m of issues.messages)
  if (m.severity <= 1)
    console.log(`${m.severity === 0 ? 'error' : 'warning'} ${m.code}: ${m.message} (${m.pointer ?? ''})`);
console.log(`gltf validator: ${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
            `${issues.numInfos} infos, ${issues.numHints} hints`);
process.exit(issues.numErrors === 0 ? 0 : 1);
