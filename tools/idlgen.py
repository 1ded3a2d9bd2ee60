#!/usr/bin/env python3
"""Generate the vendor-neutral C++ message types and the per-vendor glue from idl/.

The IDL files are the one source of truth. fastddsgen and idlc generate each
vendor's type support from them; this script generates what neither does:

  types     chassis/msg/types.hpp: plain C++ structs (chassis::msg::*), a field
            visitor, type names, a self-contained IDL text per topic type (the
            MCAP `omgidl` schema) and a TypeId per topic type.
  fastdds   glue between those structs and fastddsgen's classes.
  cyclone   glue between those structs and idlc's C structs.

It understands the subset of IDL 4 the project uses: modules, enums, constants,
@final structs, fields of primitive, bounded string, enum and struct type, and
fixed-size arrays of them. Anything else is an error naming file and line, so
the IDL cannot drift into something the glue silently mishandles.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from dataclasses import dataclass, field

PRIMITIVES = {
    # idl name: (C++ type, Cyclone C type)
    "boolean": ("bool", "bool"),
    "octet": ("std::uint8_t", "uint8_t"),
    "char": ("char", "char"),
    "int8": ("std::int8_t", "int8_t"),
    "uint8": ("std::uint8_t", "uint8_t"),
    "int16": ("std::int16_t", "int16_t"),
    "uint16": ("std::uint16_t", "uint16_t"),
    "int32": ("std::int32_t", "int32_t"),
    "uint32": ("std::uint32_t", "uint32_t"),
    "int64": ("std::int64_t", "int64_t"),
    "uint64": ("std::uint64_t", "uint64_t"),
    "short": ("std::int16_t", "int16_t"),
    "long": ("std::int32_t", "int32_t"),
    "float": ("float", "float"),
    "double": ("double", "double"),
}


class IdlError(Exception):
    pass


@dataclass
class Field:
    name: str
    type: str           # primitive name, "string", or scoped user type "chassis::X"
    bound: int = 0      # for string
    dims: list[int] = field(default_factory=list)
    line: int = 0


@dataclass
class Struct:
    scoped: str         # chassis::WheelState
    fields: list[Field]
    annotations: list[str]
    file: str


@dataclass
class Enum:
    scoped: str
    values: list[str]
    file: str


@dataclass
class Const:
    scoped: str
    type: str
    value: str
    file: str


TOKEN = re.compile(r"\s+|//[^\n]*|/\*.*?\*/|(?P<tok>::|[A-Za-z_][A-Za-z0-9_]*|0[xX][0-9a-fA-F]+|\d+|\"[^\"]*\"|[{}();,<>\[\]=@-])", re.S)


def tokenize(text: str, path: str):
    """Yields (token, line). Preprocessor lines are handled by the caller."""
    pos, line = 0, 1
    while pos < len(text):
        m = TOKEN.match(text, pos)
        if not m:
            raise IdlError(f"{path}:{line}: unexpected character {text[pos]!r}")
        if m.group("tok"):
            yield m.group("tok"), line
        line += text.count("\n", pos, m.end())
        pos = m.end()


class Parser:
    def __init__(self):
        self.structs: dict[str, Struct] = {}
        self.enums: dict[str, Enum] = {}
        self.consts: dict[str, Const] = {}
        self.order: list[str] = []    # declaration order, scoped names
        self.parsed_files: set[str] = set()

    # -- files and includes ------------------------------------------------
    def parse_file(self, path: str, include_dirs: list[str]):
        path = os.path.abspath(path)
        if path in self.parsed_files:
            return
        self.parsed_files.add(path)
        with open(path, encoding="utf-8") as f:
            raw = f.read()
        # Preprocessor: follow #include, drop guards; blank the lines to keep numbering.
        lines = raw.split("\n")
        for i, ln in enumerate(lines):
            s = ln.strip()
            if s.startswith("#"):
                m = re.match(r'#\s*include\s*[<"]([^>"]+)[>"]', s)
                if m:
                    self.parse_file(self.find_include(m.group(1), path, include_dirs, i + 1), include_dirs)
                elif not re.match(r"#\s*(ifndef|define|endif|pragma)\b", s):
                    raise IdlError(f"{path}:{i + 1}: unsupported preprocessor directive: {s}")
                lines[i] = ""
        self.toks = list(tokenize("\n".join(lines), path))
        self.i = 0
        self.path = path
        self.parse_definitions(scope=[], end=None)

    @staticmethod
    def find_include(name, current, include_dirs, line):
        for d in [os.path.dirname(current)] + include_dirs:
            p = os.path.join(d, name)
            if os.path.exists(p):
                return p
        raise IdlError(f"{current}:{line}: cannot find included file {name}")

    # -- token helpers -----------------------------------------------------
    def peek(self, k=0):
        j = self.i + k
        return self.toks[j][0] if j < len(self.toks) else None

    def line(self):
        return self.toks[min(self.i, len(self.toks) - 1)][1] if self.toks else 0

    def err(self, msg):
        raise IdlError(f"{self.path}:{self.line()}: {msg}")

    def take(self, expect=None):
        if self.i >= len(self.toks):
            self.err(f"unexpected end of file (expected {expect})" if expect else "unexpected end of file")
        tok = self.toks[self.i][0]
        if expect is not None and tok != expect:
            self.err(f"expected '{expect}', got '{tok}'")
        self.i += 1
        return tok

    def ident(self):
        tok = self.take()
        if not re.match(r"[A-Za-z_]\w*$", tok):
            self.err(f"expected an identifier, got '{tok}'")
        return tok

    # -- grammar -----------------------------------------------------------
    def parse_definitions(self, scope, end):
        while True:
            tok = self.peek()
            if tok is None:
                if end is not None:
                    self.err(f"missing '{end}'")
                return
            if tok == end:
                return
            annotations = []
            while self.peek() == "@":
                self.take("@")
                annotations.append(self.ident())
            kw = self.take()
            if kw == "module":
                name = self.ident()
                self.take("{")
                self.parse_definitions(scope + [name], "}")
                self.take("}")
                self.take(";")
            elif kw == "struct":
                self.parse_struct(scope, annotations)
            elif kw == "enum":
                self.parse_enum(scope)
            elif kw == "const":
                self.parse_const(scope)
            else:
                self.err(f"unsupported IDL construct '{kw}' (supported: module, struct, enum, const)")

    def scoped(self, scope, name):
        return "::".join(scope + [name])

    def declare(self, scoped):
        if scoped.lower() in (n.lower() for n in self.order):
            self.err(f"'{scoped}' is already defined (IDL names collide case-insensitively)")
        self.order.append(scoped)

    def resolve(self, name, scope):
        """Resolves a type name relative to the current scope."""
        if name in PRIMITIVES:
            return name
        parts = scope[:]
        while True:
            cand = "::".join(parts + [name]) if parts else name
            if cand in self.structs or cand in self.enums:
                return cand
            if not parts:
                break
            parts.pop()
        self.err(f"unknown type '{name}'")

    def parse_type(self, scope):
        tok = self.take()
        if tok == "string":
            if self.peek() != "<":
                self.err("unbounded strings are not supported: write string<N> so messages stay fixed-size")
            self.take("<")
            bound = int(self.take(), 0)
            self.take(">")
            return "string", bound
        if tok in ("sequence", "map", "wstring", "any", "fixed", "long double"):
            self.err(f"'{tok}' is not supported; use fixed-size arrays")
        if tok == "unsigned":
            nxt = self.take()
            if nxt == "long" and self.peek() == "long":
                self.take()
                return "uint64", 0
            return {"short": "uint16", "long": "uint32"}[nxt], 0
        if tok == "long" and self.peek() == "long":
            self.take()
            return "int64", 0
        name = tok
        while self.peek() == "::":
            self.take("::")
            name += "::" + self.ident()
        return self.resolve(name, scope), 0

    def parse_struct(self, scope, annotations):
        name = self.ident()
        scoped = self.scoped(scope, name)
        if "final" not in annotations:
            self.err(f"struct {name} must be @final: cross-vendor traffic needs XCDR1 (docs/architecture.md §7)")
        for a in annotations:
            if a != "final":
                self.err(f"unsupported annotation @{a} on struct {name}")
        self.declare(scoped)
        self.take("{")
        fields = []
        while self.peek() != "}":
            if self.peek() == "@":
                self.err("field annotations are not supported")
            ln = self.line()
            ftype, bound = self.parse_type(scope)
            while True:
                fname = self.ident()
                if fname.lower() == ftype.split("::")[-1].lower():
                    self.err(f"field '{fname}' has the name of its type; IDL names collide case-insensitively")
                if any(f.name.lower() == fname.lower() for f in fields):
                    self.err(f"duplicate field '{fname}'")
                dims = []
                while self.peek() == "[":
                    self.take("[")
                    dims.append(int(self.take(), 0))
                    self.take("]")
                fields.append(Field(fname, ftype, bound, dims, ln))
                if self.peek() == ",":
                    self.take(",")
                    continue
                break
            self.take(";")
        self.take("}")
        self.take(";")
        if not fields:
            self.err(f"struct {name} is empty")
        self.structs[scoped] = Struct(scoped, fields, annotations, self.path)

    def parse_enum(self, scope):
        name = self.ident()
        scoped = self.scoped(scope, name)
        self.declare(scoped)
        self.take("{")
        values = []
        while True:
            values.append(self.ident())
            if self.peek() == ",":
                self.take(",")
                continue
            break
        self.take("}")
        self.take(";")
        self.enums[scoped] = Enum(scoped, values, self.path)

    def parse_const(self, scope):
        ctype, _ = self.parse_type(scope)
        if ctype not in PRIMITIVES:
            self.err("only primitive constants are supported")
        name = self.ident()
        self.take("=")
        value = self.take()
        if value == "-":
            value = "-" + self.take()
        self.take(";")
        scoped = self.scoped(scope, name)
        self.declare(scoped)
        self.consts[scoped] = Const(scoped, ctype, value, self.path)


# ---------------------------------------------------------------------------
# helpers shared by the emitters

def short(scoped):
    return scoped.split("::")[-1]


def camel(enum_value, prefix):
    v = enum_value[len(prefix):] if prefix else enum_value
    return "".join(p.capitalize() for p in v.lower().split("_"))


def common_prefix(values):
    if len(values) < 2:
        return ""
    pre = os.path.commonprefix(values)
    return pre[: pre.rfind("_") + 1] if "_" in pre else ""


def is_topic(s: Struct):
    return bool(s.fields) and s.fields[0].name == "header" and short(s.fields[0].type) == "MessageHeader"


def cpp_type(p: Parser, f: Field):
    if f.type == "string":
        base = f"String<{f.bound}>"
    elif f.type in PRIMITIVES:
        base = PRIMITIVES[f.type][0]
    else:
        base = short(f.type)
    for d in reversed(f.dims):
        base = f"std::array<{base}, {d}>"
    return base


def dependencies(p: Parser, scoped, seen=None):
    """Scoped names a type needs, dependencies first (itself last)."""
    seen = [] if seen is None else seen
    if scoped in p.structs:
        for f in p.structs[scoped].fields:
            if f.type in p.structs or f.type in p.enums:
                dependencies(p, f.type, seen)
    if scoped not in seen:
        seen.append(scoped)
    return seen


def idl_field_type(f: Field):
    if f.type == "string":
        return f"string<{f.bound}>"
    return f.type if f.type in PRIMITIVES else short(f.type)


def schema_text(p: Parser, scoped):
    """A self-contained IDL text for one topic type (the MCAP omgidl schema)."""
    deps = dependencies(p, scoped)
    used_consts = [c for c in p.consts.values() if c.file == p.structs[scoped].file]
    out = []
    module = scoped.split("::")[:-1]
    for m in module:
        out.append(f"module {m} {{")
    for c in used_consts:
        # Decimal: Foxglove's omgidl parser (what Studio reads schemas with)
        # rejects hexadecimal literals.
        value = str(int(c.value, 0)) if c.type not in ("float", "double") else c.value
        out.append(f"  const {c.type} {short(c.scoped)} = {value};")
    for d in deps:
        if d in p.enums:
            out.append(f"  enum {short(d)} {{ " + ", ".join(p.enums[d].values) + " };")
        else:
            out.append("  @final")
            out.append(f"  struct {short(d)} {{")
            for f in p.structs[d].fields:
                dims = "".join(f"[{n}]" for n in f.dims)
                out.append(f"    {idl_field_type(f)} {f.name}{dims};")
            out.append("  };")
    for _ in module:
        out.append("};")
    return "\n".join(out) + "\n"


def check_single_module(p: Parser):
    mods = {s.rsplit("::", 1)[0] if "::" in s else "" for s in p.order}
    if mods != {"chassis"}:
        raise IdlError(f"every definition must be in module chassis (found modules: {sorted(mods)})")


# ---------------------------------------------------------------------------
# emitters

HEADER = "// Generated by tools/idlgen.py from idl/*.idl. Do not edit.\n"


def emit_types(p: Parser):
    o = [HEADER, "#pragma once\n", "#include <array>", "#include <cstdint>", "#include <string_view>\n",
         '#include "chassis/msg/support.hpp"\n', "namespace chassis::msg {\n"]
    topics = [s for s in p.structs.values() if is_topic(s)]
    o.append("// One id per topic type, for the vendor glue's tables.")
    o.append("enum class TypeId : std::uint16_t {")
    for s in topics:
        o.append(f"  {short(s.scoped)},")
    o.append("};")
    o.append(f"inline constexpr std::size_t kTopicTypeCount = {len(topics)};\n")
    for name in p.order:
        if name in p.consts:
            c = p.consts[name]
            o.append(f"inline constexpr {PRIMITIVES[c.type][0]} {short(name)} = {c.value};")
        elif name in p.enums:
            e = p.enums[name]
            pre = common_prefix(e.values)
            o.append(f"\nenum class {short(name)} : std::int32_t {{")
            for k, v in enumerate(e.values):
                o.append(f"  {camel(v, pre)} = {k},  // {v}")
            o.append("};")
            o.append(f"template <>\nstruct EnumTraits<{short(name)}> {{\n  static constexpr std::int32_t count = {len(e.values)};\n}};")
            o.append(f"constexpr std::string_view to_string({short(name)} v) {{")
            o.append("  switch (v) {")
            for v in e.values:
                o.append(f"    case {short(name)}::{camel(v, pre)}: return \"{v}\";")
            o.append("  }")
            o.append('  return "?";')
            o.append("}")
        else:
            s = p.structs[name]
            o.append(f"\nstruct {short(name)} {{")
            for f in s.fields:
                o.append(f"  {cpp_type(p, f)} {f.name}{{}};")
            o.append(f"  friend bool operator==(const {short(name)}&, const {short(name)}&) = default;")
            o.append("};")
    # traits and visitors after all types are complete
    o.append("")
    for name in p.order:
        if name not in p.structs:
            continue
        s = p.structs[name]
        n = short(name)
        o.append(f"template <>\nstruct TypeTraits<{n}> {{")
        o.append(f'  static constexpr std::string_view name = "{name}";')
        o.append(f"  static constexpr bool is_topic = {'true' if is_topic(s) else 'false'};")
        if is_topic(s):
            o.append(f"  static constexpr TypeId id = TypeId::{n};")
            o.append(f'  static constexpr std::string_view idl = R"idl({schema_text(p, name)})idl";')
        o.append("};")
        for const in ("", "const "):
            o.append(f"template <class Visitor>\nvoid visit_fields({const}{n}& m, Visitor&& v) {{")
            for f in s.fields:
                o.append(f'  v("{f.name}", m.{f.name});')
            o.append("}")
    o.append("\n// Name and schema by id, for code that handles any topic type.")
    o.append("struct TypeInfo {\n  TypeId id;\n  std::string_view name;\n  std::string_view idl;\n};")
    o.append("inline constexpr std::array<TypeInfo, kTopicTypeCount> kTopicTypes{{")
    for s in topics:
        n = short(s.scoped)
        o.append(f"    {{TypeId::{n}, TypeTraits<{n}>::name, TypeTraits<{n}>::idl}},")
    o.append("}};")
    o.append("\n// Calls f.template operator()<T>() with the type `id` names.")
    o.append("template <class F>\nconstexpr void visit_topic_type(TypeId id, F&& f) {")
    o.append("  switch (id) {")
    for s in topics:
        n = short(s.scoped)
        o.append(f"    case TypeId::{n}: f.template operator()<{n}>(); return;")
    o.append("  }")
    o.append("}")
    o.append("\n}  // namespace chassis::msg")
    return "\n".join(o) + "\n"


def emit_fastdds(p: Parser, headers):
    o = [HEADER, "// Converts between chassis::msg types and fastddsgen's classes.\n"]
    for h in headers:
        o.append(f'#include "{h}.h"')
        o.append(f'#include "{h}PubSubTypes.h"')
    o += ['\n#include "chassis/msg/types.hpp"', '#include "fastdds/type_ops.hpp"\n',
          "namespace chassis::dds::fastdds {", "namespace {\n"]
    # forward declarations so nested structs convert in any order
    for name in p.order:
        if name in p.structs:
            n = short(name)
            o.append(f"void to_vendor(const msg::{n}& in, ::{name}& out);")
            o.append(f"void from_vendor(const ::{name}& in, msg::{n}& out);")
    for name in p.order:
        if name not in p.structs:
            continue
        n = short(name)
        s = p.structs[name]
        to, fr = [], []
        for f in s.fields:
            to += convert_lines(p, f, f"in.{f.name}", f"out.{f.name}()", "to_fast")
            fr += convert_lines(p, f, f"in.{f.name}()", f"out.{f.name}", "from_fast")
        o.append(f"\nvoid to_vendor(const msg::{n}& in, ::{name}& out) {{")
        o += ["  " + x for x in to]
        o.append("}")
        o.append(f"void from_vendor(const ::{name}& in, msg::{n}& out) {{")
        o += ["  " + x for x in fr]
        o.append("}")
    o.append("\n}  // namespace\n")
    o.append("const TypeOps& type_ops(msg::TypeId id) {")
    o.append("  static const TypeOps table[] = {")
    for s in p.structs.values():
        if not is_topic(s):
            continue
        n, name = short(s.scoped), s.scoped
        o.append(f"      {{[]() -> eprosima::fastdds::dds::TopicDataType* {{ return new ::{name}PubSubType(); }},")
        o.append(f"       []() -> void* {{ return new ::{name}(); }},")
        o.append(f"       [](void* s) {{ delete static_cast<::{name}*>(s); }},")
        o.append(f"       [](const void* n, void* v) {{ to_vendor(*static_cast<const msg::{n}*>(n), *static_cast<::{name}*>(v)); }},")
        o.append(f"       [](const void* v, void* n) {{ from_vendor(*static_cast<const ::{name}*>(v), *static_cast<msg::{n}*>(n)); }}}},")
    o.append("  };")
    o.append("  return table[static_cast<std::size_t>(id)];")
    o.append("}\n")
    o.append("}  // namespace chassis::dds::fastdds")
    return "\n".join(o) + "\n"


def emit_cyclone(p: Parser, headers):
    o = [HEADER, "// Converts between chassis::msg types and idlc's C structs.\n", "#include <cstring>\n"]
    for h in headers:
        o.append(f'#include "{h}.h"')
    o += ['\n#include "chassis/msg/types.hpp"', '#include "cyclone/type_ops.hpp"\n',
          "namespace chassis::dds::cyclone {", "namespace {\n"]
    for name in p.order:
        if name in p.structs:
            n, c = short(name), name.replace("::", "_")
            o.append(f"void to_vendor(const msg::{n}& in, {c}& out);")
            o.append(f"void from_vendor(const {c}& in, msg::{n}& out);")
    for name in p.order:
        if name not in p.structs:
            continue
        n, c = short(name), name.replace("::", "_")
        s = p.structs[name]
        to, fr = [], []
        for f in s.fields:
            to += convert_lines(p, f, f"in.{f.name}", f"out.{f.name}", "to_c")
            fr += convert_lines(p, f, f"in.{f.name}", f"out.{f.name}", "from_c")
        o.append(f"\nvoid to_vendor(const msg::{n}& in, {c}& out) {{")
        o += ["  " + x for x in to]
        o.append("}")
        o.append(f"void from_vendor(const {c}& in, msg::{n}& out) {{")
        o += ["  " + x for x in fr]
        o.append("}")
    o.append("\n}  // namespace\n")
    o.append("const TypeOps& type_ops(msg::TypeId id) {")
    o.append("  static const TypeOps table[] = {")
    for s in p.structs.values():
        if not is_topic(s):
            continue
        n, c = short(s.scoped), s.scoped.replace("::", "_")
        o.append(f"      {{&{c}_desc, sizeof({c}),")
        o.append(f"       [](const void* n, void* v) {{ to_vendor(*static_cast<const msg::{n}*>(n), *static_cast<{c}*>(v)); }},")
        o.append(f"       [](const void* v, void* n) {{ from_vendor(*static_cast<const {c}*>(v), *static_cast<msg::{n}*>(n)); }}}},")
    o.append("  };")
    o.append("  return table[static_cast<std::size_t>(id)];")
    o.append("}\n")
    o.append("}  // namespace chassis::dds::cyclone")
    return "\n".join(o) + "\n"


def convert_lines(p: Parser, f: Field, src, dst, direction):
    """C++ statements that copy one field, arrays element by element."""
    lines = []
    idx = ""
    for k, d in enumerate(f.dims):
        lines.append("  " * k + f"for (std::size_t i{k} = 0; i{k} < {d}; ++i{k}) {{")
        idx += f"[i{k}]"
    ind = "  " * len(f.dims)
    s, t = src + idx, dst + idx
    if f.type == "string":
        if direction == "to_fast":
            stmt = f"{t} = {s}.c_str();"
        elif direction == "from_fast":
            stmt = f"{t} = std::string_view({s}.c_str(), {s}.size());"
        elif direction == "to_c":
            stmt = f"std::memcpy({t}, {s}.c_str(), {s}.size() + 1);"
        else:
            stmt = f"{t} = std::string_view({s}, ::strnlen({s}, {f.bound}));"
    elif f.type in p.structs:
        fn = "to_vendor" if direction in ("to_fast", "to_c") else "from_vendor"
        stmt = f"{fn}({s}, {t});"
    elif f.type in p.enums:
        if direction == "to_fast":
            stmt = f"{t} = static_cast<::{f.type}>({s});"
        elif direction == "to_c":
            stmt = f"{t} = static_cast<{f.type.replace('::', '_')}>({s});"
        else:
            stmt = f"{t} = static_cast<msg::{short(f.type)}>({s});"
    else:
        stmt = f"{t} = {s};"
    lines.append(ind + stmt)
    for k in reversed(range(len(f.dims))):
        lines.append("  " * k + "}")
    return lines


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["types", "fastdds", "cyclone", "list"])
    ap.add_argument("--out", help="output file (default: stdout)")
    ap.add_argument("-I", dest="includes", action="append", default=[])
    ap.add_argument("idl", nargs="+")
    a = ap.parse_args()
    p = Parser()
    try:
        for f in a.idl:
            p.parse_file(f, a.includes)
        check_single_module(p)
    except IdlError as e:
        print(f"idlgen: {e}", file=sys.stderr)
        return 1
    headers = [os.path.splitext(os.path.basename(f))[0] for f in a.idl]
    if a.what == "types":
        text = emit_types(p)
    elif a.what == "fastdds":
        text = emit_fastdds(p, headers)
    elif a.what == "cyclone":
        text = emit_cyclone(p, headers)
    else:
        text = "\n".join(short(s.scoped) for s in p.structs.values() if is_topic(s)) + "\n"
    if a.out:
        tmp = a.out + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, a.out)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
