// What the JS clients of the tests share: the values logger_traffic
// (tests/integration/logger_traffic.cpp) published, read back from its
// EXPECTED.jsonl, and the comparison of a decoded message with them, field
// by field along the message's IDL definition.
import { readFile } from "node:fs/promises";

// Expected values by topic and header.seq: {"topic", "type", "seq", "value"},
// every number as a string.
export async function readExpected(path) {
  const expected = new Map();
  for (const line of (await readFile(path, "utf8")).split("\n")) {
    if (!line) continue;
    const e = JSON.parse(line);
    expected.set(`${e.topic}#${e.seq}`, e);
  }
  return expected;
}

// Collects mismatches; prints the first few.
export class Failures {
  constructor(label = "MISMATCH") {
    this.list = [];
    this.label = label;
  }
  fail(what) {
    if (this.list.length < 20) console.error(`${this.label} ${what}`);
    this.list.push(what);
  }
  get count() {
    return this.list.length;
  }
}

// Compares one decoded leaf with the expected text of logger_traffic.
function sameLeaf(exp, got, type) {
  if (typeof exp === "boolean") return got === exp;
  if (typeof got === "bigint") return got.toString() === exp;
  if (typeof got === "number") {
    if (type === "float32" || type === "float") return Object.is(Math.fround(Number(exp)), got);
    if (type === "float64" || type === "double") return Object.is(Number(exp), got);
    return String(got) === exp;  // integers and enums
  }
  if (typeof got === "string") return got === exp;
  return false;
}

// Walks expected and decoded values together; `defs` (name -> parsed IDL
// definition) gives each field's type.
export function compare(failures, path, exp, got, defs, typeName) {
  const def = defs.get(typeName);
  if (!def) {
    failures.fail(`${path}: no definition for ${typeName}`);
    return;
  }
  for (const field of def.definitions) {
    if (field.isConstant) continue;
    const p = `${path}.${field.name}`;
    const e = exp[field.name];
    const g = got?.[field.name];
    if (e === undefined) {
      failures.fail(`${p}: decoded a field the publisher does not have`);
      continue;
    }
    const leaf = (ev, gv, q) => {
      if (field.isComplex && !defs.get(field.type)?.definitions?.every((d) => d.isConstant)) {
        compare(failures, q, ev, gv, defs, field.type);
      } else if (!sameLeaf(ev, gv, field.type)) {
        failures.fail(`${q}: expected ${JSON.stringify(ev)}, decoded ${String(gv)} (${field.type})`);
      }
    };
    if (field.isArray) {
      const ga = Array.from(g ?? []);
      if (ga.length !== e.length) failures.fail(`${p}: ${e.length} elements expected, ${ga.length} decoded`);
      for (let i = 0; i < Math.min(ga.length, e.length); ++i) leaf(e[i], ga[i], `${p}[${i}]`);
    } else {
      leaf(e, g, p);
    }
  }
}
