#!/usr/bin/env python3
"""Generate the vendor-neutral C++ message types and the per-vendor glue from idl/.

The IDL files are the one source of truth. fastddsgen and idlc generate each
vendor's type support from them; this script generates what neither does:

  types     chassis/msg/types.hpp: plain C++ structs (chassis::msg::*), a field
            visitor, type names, a self-contained IDL text per topic type (the
            MCAP `omgidl` schema), for ROS types also the ROS name and the
            `ros2msg` text (.msg definitions), and a TypeId per topic type.
  fastdds   glue between those structs and fastddsgen's classes.
  cyclone   glue between those structs and idlc's C structs.

It understands the subset of IDL 4 the project uses: modules, enums, constants,
@final structs, fields of primitive, string, enum and struct type, fixed-size
arrays of them, and unbounded sequences of primitives, strings and structs.
Anything else is an error naming file and line, so the IDL cannot drift into
something the glue silently mishandles.

Two families of types, told apart by their module:

  chassis::X                   the stack's own. Fixed-size by rule: bounded
                               strings and arrays only, so that copying a
                               message never allocates (the real-time loops
                               rely on it). C++: chassis::msg::X. A topic type
                               is a struct whose first field is
                               `MessageHeader header`.
  <pkg>::msg::dds_::<Name>_    ROS 2 messages under the DDS names ROS uses on
                               the wire (rmw's `dds_` sub-module and trailing
                               underscore). Unbounded strings and sequences
                               allowed; constants of a message sit in module
                               `<Name>_Constants` beside it, as ROS generates
                               them. C++: chassis::msg::<pkg>::msg::<Name>,
                               constants as its static members. Every ROS
                               struct is a topic type.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from dataclasses import dataclass, field
from typing import Callable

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
    bound: int = 0      # for string: its bound, 0 = unbounded
    dims: list[int] = field(default_factory=list)
    line: int = 0
    seq: bool = False   # an unbounded sequence<type>
    default: str = ""   # @default(value=...) of a primitive field, as written


@dataclass
class Struct:
    scoped: str         # chassis::WheelState
    fields: list[Field]
    annotations: list[str]
    file: str
    line: int = 0


@dataclass
class Enum:
    scoped: str
    values: list[str]
    file: str
    line: int = 0


@dataclass
class Const:
    scoped: str
    type: str
    value: str
    file: str
    line: int = 0


TOKEN = re.compile(r"\s+|//[^\n]*|/\*.*?\*/|(?P<tok>::|[A-Za-z_][A-Za-z0-9_]*|0[xX][0-9a-fA-F]+|\d+\.\d*(?:[eE][-+]?\d+)?|\d+|\"[^\"]*\"|[{}();,<>\[\]=@-])", re.S)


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
        """(type, string bound, is a sequence). Which family may use what is
        checked once everything is parsed (check_modules)."""
        tok = self.take()
        if tok == "sequence":
            self.take("<")
            inner, bound, seq = self.parse_type(scope)
            if seq:
                self.err("sequences of sequences are not supported")
            if self.peek() == ",":
                self.err("bounded sequences are not supported: write sequence<T>")
            self.take(">")
            if inner in self.enums:
                self.err("sequences of enums are not supported")
            if inner == "string" and bound:
                self.err("sequences of bounded strings are not supported: write sequence<string>")
            return inner, bound, True
        if tok == "string":
            if self.peek() != "<":
                return "string", 0, False
            self.take("<")
            bound = int(self.take(), 0)
            self.take(">")
            if bound < 1:
                self.err("a string bound must be at least 1")
            return "string", bound, False
        if tok in ("map", "wstring", "any", "fixed", "long double"):
            self.err(f"'{tok}' is not supported; use fixed-size arrays")
        if tok == "unsigned":
            nxt = self.take()
            if nxt == "long" and self.peek() == "long":
                self.take()
                return "uint64", 0, False
            return {"short": "uint16", "long": "uint32"}[nxt], 0, False
        if tok == "long" and self.peek() == "long":
            self.take()
            return "int64", 0, False
        name = tok
        while self.peek() == "::":
            self.take("::")
            name += "::" + self.ident()
        return self.resolve(name, scope), 0, False

    def parse_struct(self, scope, annotations):
        name = self.ident()
        scoped = self.scoped(scope, name)
        if "final" not in annotations:
            self.err(f"struct {name} must be @final: cross-vendor traffic needs XCDR1 (docs/architecture.md §7)")
        for a in annotations:
            if a != "final":
                self.err(f"unsupported annotation @{a} on struct {name}")
        self.declare(scoped)
        struct_line = self.line()
        self.take("{")
        fields = []
        while self.peek() != "}":
            default = ""
            if self.peek() == "@":
                self.take("@")
                if self.ident() != "default":
                    self.err("the only field annotation supported is @default(value=...)")
                self.take("(")
                self.take("value")
                self.take("=")
                default = self.take()
                if default == "-":
                    default = "-" + self.take()
                if not re.match(r"-?(0[xX][0-9a-fA-F]+|\d+(\.\d*([eE][-+]?\d+)?)?)$", default):
                    self.err(f"@default value '{default}': a number is expected")
                self.take(")")
            ln = self.line()
            ftype, bound, seq = self.parse_type(scope)
            if default and (ftype not in PRIMITIVES or seq):
                self.err("@default applies to a primitive field only")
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
                if dims and seq:
                    self.err("arrays of sequences are not supported")
                if dims and default:
                    self.err("@default applies to a single value, not an array")
                fields.append(Field(fname, ftype, bound, dims, ln, seq, default))
                if self.peek() == ",":
                    self.take(",")
                    continue
                break
            self.take(";")
        self.take("}")
        self.take(";")
        if not fields:
            self.err(f"struct {name} is empty")
        self.structs[scoped] = Struct(scoped, fields, annotations, self.path, struct_line)

    def parse_enum(self, scope):
        name = self.ident()
        scoped = self.scoped(scope, name)
        self.declare(scoped)
        enum_line = self.line()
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
        self.enums[scoped] = Enum(scoped, values, self.path, enum_line)

    def parse_const(self, scope):
        const_line = self.line()
        ctype, _, seq = self.parse_type(scope)
        if ctype not in PRIMITIVES or seq:
            self.err("only primitive constants are supported")
        name = self.ident()
        self.take("=")
        value = self.take()
        if value == "-":
            value = "-" + self.take()
        self.take(";")
        scoped = self.scoped(scope, name)
        self.declare(scoped)
        self.consts[scoped] = Const(scoped, ctype, value, self.path, const_line)


# ---------------------------------------------------------------------------
# the two families and their names

ROS_DDS_MODULE = "dds_"
ROS_CONSTANTS_SUFFIX = "_Constants"
ROS_PRIMITIVES = {
    # idl name: .msg name
    "boolean": "bool", "octet": "byte", "char": "char", "int8": "int8", "uint8": "uint8",
    "int16": "int16", "uint16": "uint16", "int32": "int32", "uint32": "uint32", "int64": "int64",
    "uint64": "uint64", "short": "int16", "long": "int32", "float": "float32", "double": "float64",
}


def short(scoped):
    return scoped.split("::")[-1]


def is_ros(scoped):
    """<pkg>::msg::dds_::<Name>_ (and its constants module's members)."""
    parts = scoped.split("::")
    return len(parts) >= 4 and parts[1] == "msg" and parts[2] == ROS_DDS_MODULE


def cpp_namespace(scoped):
    """The C++ namespace a type or constant lives in, relative to chassis::msg."""
    if not is_ros(scoped):
        return ""
    return "::".join(scoped.split("::")[:2])


def cpp_name(scoped):
    """Its unqualified C++ name: X, or the ROS name without the trailing '_'."""
    n = short(scoped)
    return n[:-1] if is_ros(scoped) and n.endswith("_") else n


def cpp_ref(scoped):
    """Its C++ name as written inside namespace chassis::msg."""
    ns = cpp_namespace(scoped)
    return f"{ns}::{cpp_name(scoped)}" if ns else cpp_name(scoped)


def id_name(scoped):
    """Its TypeId enumerator: X, or pkg_msg_Name."""
    return cpp_ref(scoped).replace("::", "_")


def ros_name(scoped):
    """pkg/msg/Name, the name ROS tools use (schema names in rosbag2 files)."""
    parts = scoped.split("::")
    return f"{parts[0]}/msg/{cpp_name(scoped)}"


def ros_constants_owner(scoped):
    """The struct a ROS constant belongs to: <pkg>::msg::dds_::<Name>_Constants::C -> ..::<Name>_."""
    parts = scoped.split("::")
    if len(parts) != 5 or not parts[3].endswith(ROS_CONSTANTS_SUFFIX):
        return None
    return "::".join(parts[:3] + [parts[3][: -len(ROS_CONSTANTS_SUFFIX)] + "_"])


def is_dynamic_field(f: Field):
    return f.seq or (f.type == "string" and f.bound == 0)


def is_dynamic(p: Parser, scoped):
    """Holds an unbounded string or a sequence, itself or in a nested struct."""
    return any(is_dynamic_field(f) or (f.type in p.structs and is_dynamic(p, f.type))
               for f in p.structs[scoped].fields)


def check_modules(p: Parser):
    """Every definition in one of the two families, each within its rules."""
    def fail(file, line, msg):
        raise IdlError(f"{file}:{line}: {msg}")

    for name in p.order:
        item = p.structs.get(name) or p.enums.get(name) or p.consts.get(name)
        parts = name.split("::")
        if parts[0] == "chassis" and len(parts) == 2:
            continue
        if is_ros(name):
            if name in p.enums:
                fail(item.file, item.line, f"enum {name}: ROS messages have no enums (use constants)")
            if name in p.structs and len(parts) == 4 and parts[3].endswith("_"):
                continue
            if name in p.consts and ros_constants_owner(name) in p.structs:
                continue
            if name in p.consts:
                fail(item.file, item.line, f"constant {name}: a ROS constant sits in module <Name>{ROS_CONSTANTS_SUFFIX} "
                     "beside its struct <Name>_")
            fail(item.file, item.line, f"{name}: a ROS message is <package>::msg::{ROS_DDS_MODULE}::<Name>_")
        fail(item.file, item.line, f"{name}: every definition must be in module chassis, or be a ROS message "
             f"<package>::msg::{ROS_DDS_MODULE}::<Name>_")
    for s in p.structs.values():
        for f in s.fields:
            if not is_ros(s.scoped):
                if is_dynamic_field(f):
                    what = "sequences" if f.seq else "unbounded strings"
                    fail(s.file, f.line, f"{short(s.scoped)}.{f.name}: {what} are not allowed in the stack's own types: "
                         "write string<N> or a fixed-size array, so messages stay fixed-size")
                if is_ros(f.type):
                    fail(s.file, f.line, f"{short(s.scoped)}.{f.name}: the stack's own types do not hold ROS types")
            elif f.type in p.structs and not is_ros(f.type) or f.type in p.enums:
                fail(s.file, f.line, f"{short(s.scoped)}.{f.name}: a ROS message holds only primitives, strings and "
                     "ROS messages")


# ---------------------------------------------------------------------------
# helpers shared by the emitters

def camel(enum_value, prefix):
    v = enum_value[len(prefix):] if prefix else enum_value
    return "".join(p.capitalize() for p in v.lower().split("_"))


def common_prefix(values):
    if len(values) < 2:
        return ""
    pre = os.path.commonprefix(values)
    return pre[: pre.rfind("_") + 1] if "_" in pre else ""


def is_topic(s: Struct):
    if is_ros(s.scoped):
        return True
    return bool(s.fields) and s.fields[0].name == "header" and short(s.fields[0].type) == "MessageHeader"


def is_stamped(s: Struct):
    """Writer::write stamps its MessageHeader (the stack's own topic types)."""
    return is_topic(s) and not is_ros(s.scoped)


def cpp_type(p: Parser, f: Field):
    if f.type == "string":
        base = f"String<{f.bound}>" if f.bound else "std::string"
    elif f.type in PRIMITIVES:
        base = PRIMITIVES[f.type][0]
    else:
        base = cpp_ref(f.type)
    if f.seq:
        base = f"std::vector<{base}>"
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


def module_of(scoped):
    return scoped.split("::")[:-1]


def idl_field_type(f: Field, module):
    if f.type == "string":
        base = f"string<{f.bound}>" if f.bound else "string"
    elif f.type in PRIMITIVES:
        base = f.type
    else:
        base = short(f.type) if module_of(f.type) == module else f.type
    return f"sequence<{base}>" if f.seq else base


def schema_text(p: Parser, scoped):
    """A self-contained IDL text for one topic type (the MCAP omgidl schema).

    The stack's own: module chassis with the constants of the type's file and
    the enums and structs it uses. A ROS type: each module it draws on, with
    the constants of the messages it uses."""
    deps = dependencies(p, scoped)
    out = []
    if not is_ros(scoped):
        used_consts = [c for c in p.consts.values() if c.file == p.structs[scoped].file]
        groups = [(module_of(scoped), deps)]
    else:
        used_consts = []
        groups = []
        for d in deps:
            if groups and groups[-1][0] == module_of(d):
                groups[-1][1].append(d)
            else:
                groups.append((module_of(d), [d]))
    for module, names in groups:
        out.append(" ".join(f"module {m} {{" for m in module))
        for c in used_consts:
            # Decimal: Foxglove's omgidl parser (what Studio reads schemas with)
            # rejects hexadecimal literals.
            out.append(f"  const {c.type} {short(c.scoped)} = {idl_literal(c)};")
        for d in names:
            if d in p.enums:
                out.append(f"  enum {short(d)} {{ " + ", ".join(p.enums[d].values) + " };")
                continue
            consts = [c for c in p.consts.values() if ros_constants_owner(c.scoped) == d]
            if consts:
                out.append(f"  module {cpp_name(d)}{ROS_CONSTANTS_SUFFIX} {{")
                for c in consts:
                    out.append(f"    const {c.type} {short(c.scoped)} = {idl_literal(c)};")
                out.append("  };")
            out.append("  @final")
            out.append(f"  struct {short(d)} {{")
            for f in p.structs[d].fields:
                dims = "".join(f"[{n}]" for n in f.dims)
                default = f"@default(value={f.default}) " if f.default else ""
                out.append(f"    {default}{idl_field_type(f, module)} {f.name}{dims};")
            out.append("  };")
        out.append(" ".join("};" for _ in module))
    return "\n".join(out) + "\n"


def idl_literal(c: Const):
    return str(int(c.value, 0)) if c.type not in ("float", "double") else c.value


def msg_definition(p: Parser, scoped):
    """One message's .msg text: constants, then one line per field."""
    lines = []
    for c in p.consts.values():
        if ros_constants_owner(c.scoped) == scoped:
            lines.append(f"{ROS_PRIMITIVES[c.type]} {short(c.scoped)}={idl_literal(c)}")
    for f in p.structs[scoped].fields:
        if f.type == "string":
            t = f"string<={f.bound}" if f.bound else "string"
        elif f.type in PRIMITIVES:
            t = ROS_PRIMITIVES[f.type]
        else:
            t = msg_type_name(f.type)
        if f.seq:
            t += "[]"
        for d in f.dims:
            t += f"[{d}]"
        lines.append(f"{t} {f.name}" + (f" {f.default}" if f.default else ""))
    return "\n".join(lines) + "\n"


def ros2msg_text(p: Parser, scoped):
    """The `ros2msg` schema of a ROS type, as rosbag2 writes it into MCAP: its
    own definition, then each message it uses, depth first, after a line of
    80 '=' and `MSG: pkg/Name` (the name as the field types spell it)."""
    out = [msg_definition(p, scoped)]
    seen = {scoped}

    def walk(name):
        for f in p.structs[name].fields:
            if f.type in p.structs and f.type not in seen:
                seen.add(f.type)
                out.append("=" * 80 + f"\nMSG: {msg_type_name(f.type)}\n" + msg_definition(p, f.type))
                walk(f.type)
    walk(scoped)
    return "".join(out)


def msg_type_name(scoped):
    """pkg/Name: how a .msg field names a message type."""
    return f"{scoped.split('::')[0]}/{cpp_name(scoped)}"


# ---------------------------------------------------------------------------
# emitters

HEADER = "// Generated by tools/idlgen.py from idl/*.idl. Do not edit.\n"


def emit_types(p: Parser):
    o = [HEADER, "#pragma once\n", "#include <array>", "#include <cstdint>", "#include <string>",
         "#include <string_view>", "#include <vector>\n", '#include "chassis/msg/support.hpp"\n',
         "namespace chassis::msg {\n"]
    topics = [s for s in p.structs.values() if is_topic(s)]
    o.append("// One id per topic type, for the vendor glue's tables.")
    o.append("enum class TypeId : std::uint16_t {")
    for s in topics:
        o.append(f"  {id_name(s.scoped)},")
    o.append("};")
    o.append(f"inline constexpr std::size_t kTopicTypeCount = {len(topics)};\n")
    namespace = ""

    def enter(ns):
        nonlocal namespace
        if ns != namespace:
            if namespace:
                o.append(f"\n}}  // namespace {namespace}")
            if ns:
                o.append(f"\nnamespace {ns} {{")
            namespace = ns

    for name in p.order:
        if name in p.consts:
            if ros_constants_owner(name) is not None:
                continue  # a static member of its struct
            c = p.consts[name]
            enter(cpp_namespace(name))
            o.append(f"inline constexpr {PRIMITIVES[c.type][0]} {short(name)} = {c.value};")
        elif name in p.enums:
            e = p.enums[name]
            enter(cpp_namespace(name))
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
            n = cpp_name(name)
            enter(cpp_namespace(name))
            o.append(f"\nstruct {n} {{")
            for c in p.consts.values():
                if ros_constants_owner(c.scoped) == name:
                    o.append(f"  static constexpr {PRIMITIVES[c.type][0]} {short(c.scoped)} = {c.value};")
            for f in s.fields:
                o.append(f"  {cpp_type(p, f)} {f.name}{{{f.default}}};")
            o.append(f"  friend bool operator==(const {n}&, const {n}&) = default;")
            o.append("};")
    enter("")
    # traits and visitors after all types are complete
    o.append("")
    for name in p.order:
        if name not in p.structs:
            continue
        s = p.structs[name]
        n = cpp_ref(name)
        o.append(f"template <>\nstruct TypeTraits<{n}> {{")
        o.append(f'  static constexpr std::string_view name = "{name}";')
        o.append(f"  static constexpr bool is_topic = {'true' if is_topic(s) else 'false'};")
        if is_topic(s):
            ros = is_ros(name)
            o.append(f"  static constexpr TypeId id = TypeId::{id_name(name)};")
            o.append(f"  static constexpr bool stamped = {'true' if is_stamped(s) else 'false'};  // Writer::write stamps header")
            o.append(f'  static constexpr std::string_view idl = R"idl({schema_text(p, name)})idl";')
            o.append(f'  static constexpr std::string_view ros_name = "{ros_name(name) if ros else ""}";')
            o.append(f'  static constexpr std::string_view ros2msg = R"msg({ros2msg_text(p, name) if ros else ""})msg";')
        o.append("};")
        for const in ("", "const "):
            o.append(f"template <class Visitor>\nvoid visit_fields({const}{n}& m, Visitor&& v) {{")
            for f in s.fields:
                o.append(f'  v("{f.name}", m.{f.name});')
            o.append("}")
    o.append("\n// Name and schemas by id, for code that handles any topic type. ROS types")
    o.append("// carry their ROS name (pkg/msg/Name) and .msg definitions; the stack's own")
    o.append("// have them empty.")
    o.append("struct TypeInfo {\n  TypeId id;\n  std::string_view name;\n  std::string_view idl;\n"
             "  std::string_view ros_name;\n  std::string_view ros2msg;\n};")
    o.append("inline constexpr std::array<TypeInfo, kTopicTypeCount> kTopicTypes{{")
    for s in topics:
        n = cpp_ref(s.scoped)
        o.append(f"    {{TypeId::{id_name(s.scoped)}, TypeTraits<{n}>::name, TypeTraits<{n}>::idl, "
                 f"TypeTraits<{n}>::ros_name, TypeTraits<{n}>::ros2msg}},")
    o.append("}};")
    o.append("\n// Calls f.template operator()<T>() with the type `id` names.")
    o.append("template <class F>\nconstexpr void visit_topic_type(TypeId id, F&& f) {")
    o.append("  switch (id) {")
    for s in topics:
        o.append(f"    case TypeId::{id_name(s.scoped)}: f.template operator()<{cpp_ref(s.scoped)}>(); return;")
    o.append("  }")
    o.append("}")
    o.append("\n}  // namespace chassis::msg")
    return "\n".join(o) + "\n"


@dataclass
class Vendor:
    """What differs between the two vendors' glue; emit_glue writes the rest.

    fastddsgen makes C++ classes (`::chassis::X`, fields read and written
    through accessors `x()`, strings as std::string, sequences as std::vector);
    idlc makes C structs (`chassis_X`, plain members, bounded strings as char
    arrays, unbounded ones as char*, sequences as {_maximum, _length, _buffer,
    _release}, topic descriptors `chassis_X_desc`). A Cyclone sample of a type
    with such members owns them (dds_alloc, dds_string_dup): the backend frees
    its contents with dds_sample_free once written or read (TypeOps::dynamic)."""
    name: str             # the CLI verb, and the glue's namespace chassis::dds::<name>
    comment: str          # the generated file's second line
    includes: Callable[[str], list[str]]   # IDL file's base name -> the headers the vendor made of it
    preamble: list[str]   # lines before those includes
    vendor_type: Callable[[str], str]      # scoped IDL name -> the vendor's type
    accessor: str         # how a vendor field is named: "{}()" or "{}"
    string_to: str        # statement: neutral String<N> `{s}` into vendor `{t}` (bound {n})
    string_from: str      # statement: vendor `{s}` into neutral String<N> `{t}` (bound {n})
    ustring_to: str       # the same for an unbounded string (std::string)
    ustring_from: str
    sequence_to: Callable[[str, str, Callable[[str, str], str]], list[str]]    # (src, dst, element) -> lines
    sequence_from: Callable[[str, str, Callable[[str, str], str]], list[str]]
    table_entry: Callable[[str, str, bool], list[str]]  # (neutral name, vendor type, dynamic) -> one TypeOps entry


def fast_sequence(to_vendor):
    fn = "to_vendor" if to_vendor else "from_vendor"

    def lines(s, t, element):
        if element("a", "b") == "b = a;":  # primitives and strings: the same std::vector
            return [f"{t} = {s};"]
        return [f"{t}.resize({s}.size());",
                f"for (std::size_t k = 0; k < {s}.size(); ++k) {fn}({s}[k], {t}[k]);"]
    return lines


def cyclone_sequence_to(s, t, element):
    return ["{",
            f"  const std::size_t n = {s}.size();",
            f"  {t}._maximum = {t}._length = static_cast<std::uint32_t>(n);",
            f"  {t}._release = n > 0;",
            f"  {t}._buffer = n > 0 ? static_cast<decltype({t}._buffer)>(dds_alloc(n * sizeof(*{t}._buffer))) : nullptr;",
            f"  for (std::size_t k = 0; k < n; ++k) {element(f'{s}[k]', f'{t}._buffer[k]')}",
            "}"]


def cyclone_sequence_from(s, t, element):
    return [f"{t}.resize({s}._length);",
            f"for (std::size_t k = 0; k < {s}._length; ++k) {element(f'{s}._buffer[k]', f'{t}[k]')}"]


FASTDDS = Vendor(
    name="fastdds",
    comment="// Converts between chassis::msg types and fastddsgen's classes.\n",
    includes=lambda h: [f'#include "{h}.h"', f'#include "{h}PubSubTypes.h"'],
    preamble=[],
    vendor_type=lambda scoped: f"::{scoped}",
    accessor="{}()",
    string_to="{t} = {s}.c_str();",
    string_from="{t} = std::string_view({s}.c_str(), {s}.size());",
    ustring_to="{t} = {s};",
    ustring_from="{t} = {s};",
    sequence_to=fast_sequence(True),
    sequence_from=fast_sequence(False),
    table_entry=lambda n, v, dynamic: [
        f"      {{[]() -> eprosima::fastdds::dds::TopicDataType* {{ return new {v}PubSubType(); }},",
        f"       []() -> void* {{ return new {v}(); }},",
        f"       [](void* s) {{ delete static_cast<{v}*>(s); }},",
        f"       [](const void* n, void* v) {{ to_vendor(*static_cast<const msg::{n}*>(n), *static_cast<{v}*>(v)); }},",
        f"       [](const void* v, void* n) {{ from_vendor(*static_cast<const {v}*>(v), *static_cast<msg::{n}*>(n)); }}}},",
    ],
)

CYCLONE = Vendor(
    name="cyclone",
    comment="// Converts between chassis::msg types and idlc's C structs.\n",
    includes=lambda h: [f'#include "{h}.h"'],
    preamble=["#include <cstring>\n"],
    vendor_type=lambda scoped: scoped.replace("::", "_"),
    accessor="{}",
    string_to="std::memcpy({t}, {s}.c_str(), {s}.size() + 1);",
    string_from="{t} = std::string_view({s}, ::strnlen({s}, {n}));",
    ustring_to="{t} = dds_string_dup({s}.c_str());",
    ustring_from="{t} = {s} != nullptr ? {s} : \"\";",
    sequence_to=cyclone_sequence_to,
    sequence_from=cyclone_sequence_from,
    table_entry=lambda n, v, dynamic: [
        f"      {{&{v}_desc, sizeof({v}),",
        f"       [](const void* n, void* v) {{ to_vendor(*static_cast<const msg::{n}*>(n), *static_cast<{v}*>(v)); }},",
        f"       [](const void* v, void* n) {{ from_vendor(*static_cast<const {v}*>(v), *static_cast<msg::{n}*>(n)); }}"
        + (", true}," if dynamic else "},"),
    ],
)

VENDORS = {v.name: v for v in (FASTDDS, CYCLONE)}


def emit_glue(p: Parser, headers, v: Vendor):
    """The vendor's conversion functions and its TypeOps table (<name>/type_ops.hpp)."""
    o = [HEADER, v.comment] + v.preamble
    for h in headers:
        o += v.includes(h)
    o += ['\n#include "chassis/msg/types.hpp"', f'#include "{v.name}/type_ops.hpp"\n',
          f"namespace chassis::dds::{v.name} {{", "namespace {\n"]
    # forward declarations so nested structs convert in any order
    for name in p.order:
        if name in p.structs:
            n, vt = cpp_ref(name), v.vendor_type(name)
            o.append(f"void to_vendor(const msg::{n}& in, {vt}& out);")
            o.append(f"void from_vendor(const {vt}& in, msg::{n}& out);")
    for name in p.order:
        if name not in p.structs:
            continue
        n, vt = cpp_ref(name), v.vendor_type(name)
        to, fr = [], []
        for f in p.structs[name].fields:
            vf = v.accessor.format(f.name)
            to += convert_lines(p, v, f, f"in.{f.name}", f"out.{vf}", to_vendor=True)
            fr += convert_lines(p, v, f, f"in.{vf}", f"out.{f.name}", to_vendor=False)
        o.append(f"\nvoid to_vendor(const msg::{n}& in, {vt}& out) {{")
        o += ["  " + x for x in to]
        o.append("}")
        o.append(f"void from_vendor(const {vt}& in, msg::{n}& out) {{")
        o += ["  " + x for x in fr]
        o.append("}")
    o.append("\n}  // namespace\n")
    o.append("const TypeOps& type_ops(msg::TypeId id) {")
    o.append("  static const TypeOps table[] = {")
    for s in p.structs.values():
        if is_topic(s):
            o += v.table_entry(cpp_ref(s.scoped), v.vendor_type(s.scoped), is_dynamic(p, s.scoped))
    o.append("  };")
    o.append("  return table[static_cast<std::size_t>(id)];")
    o.append("}\n")
    o.append(f"}}  // namespace chassis::dds::{v.name}")
    return "\n".join(o) + "\n"


def convert_lines(p: Parser, v: Vendor, f: Field, src, dst, to_vendor: bool):
    """C++ statements that copy one field: arrays element by element,
    sequences through the vendor's sequence type."""
    def element(s, t):
        if f.type == "string" and f.bound:
            return (v.string_to if to_vendor else v.string_from).format(s=s, t=t, n=f.bound)
        if f.type == "string":
            return (v.ustring_to if to_vendor else v.ustring_from).format(s=s, t=t)
        if f.type in p.structs:
            return f"{'to_vendor' if to_vendor else 'from_vendor'}({s}, {t});"
        if f.type in p.enums:
            target = v.vendor_type(f.type) if to_vendor else f"msg::{cpp_ref(f.type)}"
            return f"{t} = static_cast<{target}>({s});"
        return f"{t} = {s};"

    if f.seq:
        return (v.sequence_to if to_vendor else v.sequence_from)(src, dst, element)
    lines = []
    idx = ""
    for k, d in enumerate(f.dims):
        lines.append("  " * k + f"for (std::size_t i{k} = 0; i{k} < {d}; ++i{k}) {{")
        idx += f"[i{k}]"
    lines.append("  " * len(f.dims) + element(src + idx, dst + idx))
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
        check_modules(p)
    except IdlError as e:
        print(f"idlgen: {e}", file=sys.stderr)
        return 1
    headers = [os.path.splitext(os.path.basename(f))[0] for f in a.idl]
    if a.what == "types":
        text = emit_types(p)
    elif a.what in VENDORS:
        text = emit_glue(p, headers, VENDORS[a.what])
    else:
        text = "\n".join(id_name(s.scoped) for s in p.structs.values() if is_topic(s)) + "\n"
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
