// The Khronos glTF validator over files named on the command line: one line
// per file, "FILE<TAB>errors<TAB>CODE,CODE,..." (the error codes, sorted,
// each once), for tests/validator.sh to set beside the loader's verdict.
"use strict";
const fs = require("fs");
const path = require("path");
const validator = require("gltf-validator");

async function validate(file) {
    const bytes = new Uint8Array(fs.readFileSync(file));
    const report = await validator.validateBytes(bytes, {
        uri: path.basename(file),
        maxIssues: 0,
        externalResourceFunction: (uri) =>
            new Promise((resolve, reject) => {
                const full = path.resolve(path.dirname(file), decodeURIComponent(uri));
                fs.readFile(full, (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
            }),
    });
    const codes = new Set();
    for (const m of report.issues.messages)
        if (m.severity === 0)
            codes.add(m.code);
    return [report.issues.numErrors, [...codes].sort().join(",")];
}

(async () => {
    for (const file of process.argv.slice(2)) {
        let out;
        try {
            const [n, codes] = await validate(file);
            out = `${file}\t${n}\t${codes}`;
        } catch (e) {
            out = `${file}\t1\tUNREADABLE`;
        }
        process.stdout.write(out + "\n");
    }
})();
