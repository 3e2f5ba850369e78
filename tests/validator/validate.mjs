// Validates glTF files with the Khronos glTF-Validator (npm gltf-validator) and prints one JSON
// line per file given on the command line, in order:
//   {"file": F, "errors": [{"code", "pointer", "message"}], "warnings": [...]}
// External resources (.bin, images) are read relative to the asset's folder; a resource outside
// it, or unreadable, is rejected, which the validator reports as an IO_ERROR. When the validator
// rejects a file outright (e.g. format not recognised), that is one error with code
// VALIDATOR_REJECTED. Infos and hints are not printed. Exit status 0 unless the arguments are
// wrong (1) or a file cannot be read (3).
// Used by tests/test_gltf_validator.cpp; install with `npm ci --prefix tests/validator`.
import { readFile } from 'node:fs/promises';
import path from 'node:path';
import validator from 'gltf-validator';

const SEVERITY_ERROR = 0;
const SEVERITY_WARNING = 1;

function issue(m) {
  return { code: m.code, pointer: m.pointer ?? '', message: m.message };
}

async function validate(file) {
  const bytes = new Uint8Array(await readFile(file));
  const dir = path.resolve(path.dirname(file));
  const ext = path.extname(file).toLowerCase();
  const options = {
    uri: file,
    maxIssues: 0,  // all of them
    externalResourceFunction: async (uri) => {
      const p = path.resolve(dir, decodeURIComponent(uri));
      if (p !== dir && !p.startsWith(dir + path.sep)) throw `${uri}: outside the asset's folder`;
      return new Uint8Array(await readFile(p));
    },
  };
  if (ext === '.gltf') options.format = 'gltf';
  if (ext === '.glb') options.format = 'glb';
  try {
    const report = await validator.validateBytes(bytes, options);
    const msgs = report.issues.messages;
    return {
      file,
      errors: msgs.filter((m) => m.severity === SEVERITY_ERROR).map(issue),
      warnings: msgs.filter((m) => m.severity === SEVERITY_WARNING).map(issue),
    };
  } catch (e) {
    return {
      file,
      errors: [{ code: 'VALIDATOR_REJECTED', pointer: '', message: String(e) }],
      warnings: [],
    };
  }
}

const files = process.argv.slice(2);
if (files.length === 0) {
  process.stderr.write('usage: node validate.mjs FILE.gltf|FILE.glb...\n');
  process.exit(1);
}
for (const f of files) {
  try {
    process.stdout.write(JSON.stringify(await validate(f)) + '\n');
  } catch (e) {
    process.stderr.write(`validate.mjs: error: ${f}: ${e.message ?? e}\n`);
    process.exit(3);
  }
}
