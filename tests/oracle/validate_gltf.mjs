// Runs the Khronos glTF validator (npm's gltf-validator, which scripts/setup-oracles.sh installs into
// .node-oracles/) on one .glb or .gltf file: prints the report's issue counts and its issues, grouped by code.
// Exit status: 0 with no errors (warnings, infos and hints are printed but allowed), 1 with errors, 2 when the
// validator is missing or the file cannot be read or parsed at all.
//   node tests/oracle/validate_gltf.mjs FILE
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const repo = resolve(dirname(fileURLToPath(import.meta.url)), "..", "..");
const modules = join(repo, ".node-oracles");
const severities = ["error", "warning", "info", "hint"];
// A scene can hold thousands of one kind of issue (degenerate triangles); a few examples of each say enough.
const examplesPerCode = 5;

function fail(status, message) {
  console.error(`validate_gltf: ${message}`);
  process.exit(status);
}

if (process.argv.length !== 3) fail(2, "usage: node tests/oracle/validate_gltf.mjs FILE.glb");
const file = process.argv[2];

let validator;
try {
  // From .node-oracles/ rather than next to this script: the install lives outside the source tree (git-ignored).
  validator = createRequire(join(modules, "package.json"))("gltf-validator");
} catch (error) {
  fail(2, `gltf-validator is not installed in ${modules} (${error.code ?? error.message}): run scripts/setup-oracles.sh`);
}

let bytes;
try {
  bytes = new Uint8Array(readFileSync(file));
} catch (error) {
  fail(2, `cannot read ${file}: ${error.message}`);
}

let report;
try {
  report = await validator.validateBytes(bytes, { uri: file, maxIssues: 0, writeTimestamp: false });
} catch (error) {
  // A rejection means the validator could not even tell glTF from GLB.
  fail(2, `${file}: the validator rejected the file: ${error}`);
}

const issues = report.issues;
console.log(`${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ${issues.numInfos} infos, ` +
            `${issues.numHints} hints (gltf-validator ${report.validatorVersion})`);
const byCode = new Map();
for (const issue of issues.messages) {
  const key = `${severities[issue.severity] ?? issue.severity} ${issue.code}`;
  if (!byCode.has(key)) byCode.set(key, []);
  byCode.get(key).push(issue);
}
// Errors first: they are why the exit status is non-zero.
const keys = [...byCode.keys()].sort((a, b) => byCode.get(a)[0].severity - byCode.get(b)[0].severity);
for (const key of keys) {
  const list = byCode.get(key);
  console.log(`  ${key} x${list.length}`);
  for (const issue of list.slice(0, examplesPerCode)) {
    const where = issue.pointer ?? (issue.offset !== undefined ? `byte ${issue.offset}` : "(file)");
    console.log(`    ${where}: ${issue.message}`);
  }
  if (list.length > examplesPerCode) console.log(`    ... and ${list.length - examplesPerCode} more`);
}
if (issues.truncated) console.log("  (the validator truncated its list of issues)");
process.exit(issues.numErrors > 0 ? 1 : 0);
