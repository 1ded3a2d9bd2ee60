// What the JS clients of the tests share: the values logger_traffic
// (tests/integration/logger_traffic.cpp) published, read back from its
// EXPECTED.jsonl, and the comparison of a decoded message with them, field
// by field along the message's definition (IDL, or .msg for ROS types).
import { readFile } from "node:fs/promises";

// What was published, {"topic", "type", "seq", "value"} per line with every
// number as a string: bySeq, the stack's own types by `topic#seq`; byValue,
// ROS types (they have no sequence number, seq null) by topic, in the order
// published, to be matched by value (takeByValue).
export async function readExpected(path) {
  const bySeq = new Map();
  const byValue = new Map();
  for (const line of (await readFile(path, "utf8")).split("\n")) {
    if (!line) continue;
    const e = JSON.parse(line);
    if (e.seq === null) {
      if (!byValue.has(e.topic)) byValue.set(e.topic, []);
      byValue.get(e.topic).push(e);
    } else {
      bySeq.set(`${e.topic}#${e.seq}`, e);
    }
  }
  return { bySeq, byValue };
}

// The first value published on `topic` that `value` equals, removed so that
// each is matched once; undefined when none is.
export function takeByValue(expected, topic, value, defs, typeName) {
  const candidates = expected.byValue.get(topic) ?? [];
  const at = candidates.findIndex((c) => {
    const trial = new Failures();
    trial.quiet = true;
    compare(trial, topic, c.value, value, defs, typeName);
    return trial.count === 0;
  });
  return at < 0 ? undefined : candidates.splice(at, 1)[0];
}

// Collects mismatches; prints the first few.
export class Failures {
  constructor(label = "MISMATCH") {
    this.list = [];
    this.label = label;
    this.quiet = false;  // collect without printing (a trial comparison)
  }
  fail(what) {
    if (!this.quiet && this.list.length < 20) console.error(`${this.label} ${what}`);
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
      if (field.type === "time" || field.type === "duration") {
        // builtin_interfaces/Time and Duration, which the ROS 2 parser names "time" / "duration".
        if (!sameLeaf(ev.sec, gv?.sec, "int32") || !sameLeaf(ev.nanosec, gv?.nanosec, "uint32")) {
          failures.fail(`${q}: expected ${JSON.stringify(ev)}, decoded ${JSON.stringify(gv)} (${field.type})`);
        }
      } else if (field.isComplex && !defs.get(field.type)?.definitions?.every((d) => d.isConstant)) {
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
