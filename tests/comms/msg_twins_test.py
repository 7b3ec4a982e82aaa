#!/usr/bin/python3
"""The ROS 2 .msg twins say what the IDL says.

    msg_twins_test.py comms/idl/stride_msgs.idl comms/msg [comms/ros2/stride_msgs]

Parses the IDL (a tokenizer of its own, not the generator's line reader) and every .msg file
(ROS 2's grammar), and checks: one .msg per struct and no other; the same fields in the same order
with the same types (array sizes and sequence bounds included); the same constants with the same
types and values; and the names ROS 2 accepts (rosidl refuses upper-case field names, for one).
With a ROS 2 package folder: its package.xml names the IDL's package and depends on every
package the .msg files use, and its msg/ is the .msg folder checked.
Exit status 0 when they agree, 1 with every difference listed.
"""
import os
import re
import sys

IDL_TO_ROS = {
    "boolean": "bool", "octet": "byte", "char": "char", "int8": "int8", "uint8": "uint8",
    "int16": "int16", "uint16": "uint16", "int32": "int32", "uint32": "uint32",
    "int64": "int64", "uint64": "uint64", "float": "float32", "double": "float64",
    "string": "string",
}
ROS_PRIMITIVES = set(IDL_TO_ROS.values())
FIELD_NAME = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*$")
CONSTANT_NAME = re.compile(r"^[A-Z][A-Z0-9]*(_[A-Z0-9]+)*$")
MESSAGE_NAME = re.compile(r"^[A-Z][A-Za-z0-9]*$")


def tokens(text):
    text = re.sub(r"//[^\n]*", " ", text)
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"^\s*#[^\n]*", " ", text, flags=re.M)
    return re.findall(r"::|[A-Za-z_]\w*|-?\d+(?:\.\d+)?|[{}<>\[\];,=]", text)


class Idl:
    """Canonical form: type = (base, array) with base 'float64' or 'pkg/Name' and array one of
    '', '[N]', '[]', '[<=N]'."""

    def __init__(self, text):
        self.t = tokens(text)
        self.i = 0
        self.structs = {}
        self.constants = {}
        self.parse_body([])

    def peek(self):
        return self.t[self.i] if self.i < len(self.t) else None

    def take(self, expected=None):
        tok = self.t[self.i]
        if expected is not None and tok != expected:
            raise ValueError("IDL: expected %r, got %r at token %d" % (expected, tok, self.i))
        self.i += 1
        return tok

    def parse_type(self):
        if self.peek() == "sequence":
            self.take()
            self.take("<")
            inner, _ = self.parse_type()
            bound = None
            if self.peek() == ",":
                self.take()
                bound = self.take()
            self.take(">")
            return inner, "[<=%s]" % bound if bound else "[]"
        name = self.take()
        while self.peek() == "::":
            self.take()
            name += "::" + self.take()
        if name == "string" and self.peek() == "<":
            self.take()
            n = self.take()
            self.take(">")
            return "string<=" + n, ""
        if name in IDL_TO_ROS:
            return IDL_TO_ROS[name], ""
        parts = name.split("::")
        return "%s/%s" % (parts[0], parts[-1]), ""

    def parse_body(self, scope):
        while self.peek() not in (None, "}"):
            kw = self.take()
            if kw == "module":
                name = self.take()
                self.take("{")
                self.parse_body(scope + [name])
                self.take("}")
                self.take(";")
            elif kw == "struct":
                name = self.take()
                self.take("{")
                fields = []
                while self.peek() != "}":
                    base, arr = self.parse_type()
                    fname = self.take()
                    if self.peek() == "[":
                        self.take()
                        arr = "[%s]" % self.take()
                        self.take("]")
                    self.take(";")
                    fields.append((fname, (base, arr)))
                self.take("}")
                self.take(";")
                if len(scope) == 2 and scope[1] == "msg":
                    self.structs["%s/%s" % (scope[0], name)] = fields
            elif kw == "const":
                base, _ = self.parse_type()
                cname = self.take()
                self.take("=")
                value = self.take()
                self.take(";")
                owner = scope[-1]
                if not owner.endswith("_Constants"):
                    raise ValueError("IDL: constant %s outside an X_Constants module" % cname)
                key = "%s/%s" % (scope[0], owner[: -len("_Constants")])
                self.constants.setdefault(key, []).append((cname, base, value))
            else:
                raise ValueError("IDL: unexpected %r" % kw)


def parse_msg(path, package):
    fields, constants = [], []
    with open(path) as f:
        for n, raw in enumerate(f, 1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            m = re.fullmatch(r"(\S+)\s+([A-Za-z]\w*)\s*=\s*(\S+)", line)
            if m:
                constants.append((m.group(2), m.group(1), m.group(3)))
                continue
            m = re.fullmatch(r"(\S+)\s+([A-Za-z]\w*)", line)
            if not m:
                raise ValueError("%s:%d: cannot read %r" % (path, n, raw.rstrip()))
            t = m.group(1)
            am = re.fullmatch(r"(.+?)(\[(?:<=)?\d*\])?", t)
            base, arr = am.group(1), am.group(2) or ""
            if base not in ROS_PRIMITIVES and not base.startswith("string<=") and "/" not in base:
                base = package + "/" + base  # a type of the same package
            fields.append((m.group(2), (base, arr)))
    return fields, constants


def check_package(pkg_dir, package, msg_dir):
    """The ROS 2 package around the .msg files builds them: right name, every dependency."""
    import xml.etree.ElementTree as ET
    errors = []
    root = ET.parse(os.path.join(pkg_dir, "package.xml")).getroot()
    if root.findtext("name") != package:
        errors.append("package.xml: name %r, the IDL's package is %r"
                      % (root.findtext("name"), package))
    declared = {e.text for tag in ("depend", "build_depend") for e in root.findall(tag)}
    used = set()
    for n in os.listdir(msg_dir):
        if n.endswith(".msg"):
            with open(os.path.join(msg_dir, n)) as f:
                for line in f:
                    m = re.match(r"\s*([a-z_][a-z0-9_]*)/[A-Z]\w*", line)
                    if m and m.group(1) != package:
                        used.add(m.group(1))
    for dep in sorted(used - declared):
        errors.append("package.xml: the messages use %s but it is not a <depend>" % dep)
    if os.path.realpath(os.path.join(pkg_dir, "msg")) != os.path.realpath(msg_dir):
        errors.append("%s/msg is not %s" % (pkg_dir, msg_dir))
    groups = {e.text for e in root.findall("member_of_group")}
    if "rosidl_interface_packages" not in groups:
        errors.append("package.xml: not a member of rosidl_interface_packages")
    return errors


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    idl_path, msg_dir = sys.argv[1], sys.argv[2]
    with open(idl_path) as f:
        idl = Idl(f.read())
    errors = []
    packages = {k.split("/")[0] for k in idl.structs}
    if len(packages) != 1:
        errors.append("IDL: expected one package, found %s" % sorted(packages))
    package = packages.pop() if packages else "?"
    msgs = {os.path.splitext(n)[0] for n in os.listdir(msg_dir) if n.endswith(".msg")}
    structs = {k.split("/")[1] for k in idl.structs}
    for name in sorted(structs - msgs):
        errors.append("%s: in the IDL, no %s.msg" % (name, name))
    for name in sorted(msgs - structs):
        errors.append("%s.msg: no such struct in the IDL" % name)
    for name in sorted(structs & msgs):
        if not MESSAGE_NAME.match(name):
            errors.append("%s: not a ROS 2 message name" % name)
        fields, constants = parse_msg(os.path.join(msg_dir, name + ".msg"), package)
        want = idl.structs[package + "/" + name]
        if [f[0] for f in fields] != [f[0] for f in want]:
            errors.append("%s: fields %s in the .msg, %s in the IDL"
                          % (name, [f[0] for f in fields], [f[0] for f in want]))
        for (fname, ftype), (wname, wtype) in zip(fields, want):
            if fname == wname and ftype != wtype:
                errors.append("%s.%s: %s in the .msg, %s in the IDL" % (name, fname, ftype, wtype))
            if not FIELD_NAME.match(fname):
                errors.append("%s.%s: not a ROS 2 field name (lower case, digits, single _)"
                              % (name, fname))
        want_c = idl.constants.get(package + "/" + name, [])
        if sorted(constants) != sorted(want_c):
            errors.append("%s: constants %s in the .msg, %s in the IDL" % (name, constants, want_c))
        for cname, _, _ in constants:
            if not CONSTANT_NAME.match(cname):
                errors.append("%s.%s: not a ROS 2 constant name" % (name, cname))
    if len(sys.argv) == 4:
        errors += check_package(sys.argv[3], package, msg_dir)
    for e in errors:
        print("msg twins: " + e)
    n_fields = sum(len(v) for v in idl.structs.values())
    print("msg twins: %d structs, %d fields, %d constants compared: %s"
          % (len(idl.structs), n_fields, sum(len(v) for v in idl.constants.values()),
             "identical" if not errors else "%d differences" % len(errors)))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
