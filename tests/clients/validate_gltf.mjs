// Khronos glTF-Validator on each file named: prints its findings and exits 1 when any file
// has an error or a warning (infos and hints are printed, not counted).
import { readFile } from 'node:fs/promises';
import validator from 'gltf-validator';

let failed = false;
for (const file of process.argv.slice(2)) {
  const report = await validator.validateBytes(new Uint8Array(await readFile(file)), {
    maxIssues: 50,
  });
  const { numErrors, numWarnings, numInfos, numHints } = report.issues;
  console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos, ` +
              `${numHints} hints`);
  for (const m of report.issues.messages) {
    const severity = ['error', 'warning', 'info', 'hint'][m.severity];
    console.log(`  ${severity} ${m.code} at ${m.pointer ?? ''}: ${m.message}`);
  }
  if (numErrors > 0 || numWarnings > 0) failed = true;
}
process.exit(failed ? 1 : 0);
