"""No function in the physics and solver layers (core/, fem/, sph/, coupling/
and their headers) is longer than 150 lines, so each reads as one step of
the physics (docs/architecture.md). Parameter declaration tables
(declare_parameters) are exempt. Usage: function_length.py SOURCE_DIR.

The count is of lines from a function body's opening brace to its closing
brace, found by a small scanner: comments, string and character literals
and preprocessor lines are blanked, then a '{' whose enclosing scopes are
only namespaces and classes, and which does not open a namespace, class,
struct, union, enum or an initialiser (= {...}), opens a function body;
lambdas and blocks inside it count towards it."""
import os
import re
import sys

LIMIT = 150
EXEMPT = re.compile(r"declare_parameters$")
# Known longer functions, each with the length it may not exceed: the SPH
# particle update keeps its 3D material update and face push-forward inline
# (moved into functions of their own, the compiler contracts the
# arithmetic differently and 3D results change in the last digits).
KNOWN = {"SPHSolver<dim>::update_particles": 192}
DIRS = ["core", "fem", "sph", "coupling", "include/hybeam/core", "include/hybeam/fem",
        "include/hybeam/sph", "include/hybeam/coupling"]


def blank(src):
    """The source with comments, literals and preprocessor lines replaced
    by spaces (newlines kept, so line numbers stay)."""
    out, i, n = [], 0, len(src)
    at_line_start = True
    while i < n:
        c = src[i]
        if src.startswith("//", i):
            j = src.find("\n", i)
            i = n if j < 0 else j
            continue
        if src.startswith("/*", i):
            j = src.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * src.count("\n", i, j))
            i = j
            continue
        m = re.match(r'R"([^(\s]*)\(', src[i:i + 20]) if c == "R" else None
        if m:
            end = src.find(")" + m.group(1) + '"', i)
            end = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + "\n" * src.count("\n", i, end))
            i = end
            continue
        if c in "\"'":
            j = i + 1
            while j < n and src[j] != c:
                j += 2 if src[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
            continue
        if c == "#" and at_line_start:
            j = i
            while True:
                k = src.find("\n", j)
                if k < 0:
                    k = n
                    break
                if src[k - 1] == "\\":
                    j = k + 1
                    continue
                break
            out.append("\n" * src.count("\n", i, k))
            i = k
            continue
        if c == "\n":
            at_line_start = True
        elif not c.isspace():
            at_line_start = False
        out.append(c)
        i += 1
    return "".join(out)


def functions(path):
    """(first line, length in lines, name) of every function body in the file."""
    s = blank(open(path, encoding="utf-8").read())
    stack, found, line = [], [], 1
    for idx, c in enumerate(s):
        if c == "\n":
            line += 1
        elif c == "{":
            kind = "block"
            if all(k in ("namespace", "class") for k, _, _ in stack):
                before = s[max(0, idx - 400):idx].rstrip()
                if re.search(r'(namespace(\s+[\w:]+)?|extern\s*"")$', before):
                    kind = "namespace"
                elif re.search(r"\b(class|struct|union|enum)\b[^;(){}]*$", before):
                    kind = "class"
                elif before.endswith("="):
                    kind = "init"
                else:
                    kind = "function"
            stack.append((kind, line, idx))
        elif c == "}" and stack:
            kind, first, start = stack.pop()
            if kind == "function":
                # The signature: the text since the previous declaration
                # or body; its first `name(` is the function's name.
                since = max(s.rfind(";", 0, start), s.rfind("}", 0, start),
                            s.rfind("{", 0, start))
                names = re.findall(r"([~\w:<>]+)\s*\(", s[since + 1:start])
                found.append((first, line - first + 1, names[0] if names else "?"))
    return found


def main():
    src = sys.argv[1] if len(sys.argv) > 1 else "."
    too_long = []
    for d in DIRS:
        for root, _, files in os.walk(os.path.join(src, d)):
            for f in sorted(files):
                if not f.endswith((".cc", ".h")):
                    continue
                p = os.path.join(root, f)
                for first, n, name in functions(p):
                    if n > KNOWN.get(name, LIMIT) and not EXEMPT.search(name):
                        too_long.append((n, os.path.relpath(p, src), first, name))
    for n, p, first, name in sorted(too_long, reverse=True):
        print(f"{p}:{first}: {name} is {n} lines (at most {KNOWN.get(name, LIMIT)})")
    if too_long:
        print(f"{len(too_long)} function(s) longer than {LIMIT} lines")
        return 1
    print(f"every function in {', '.join(DIRS[:4])} is at most {LIMIT} lines")
    return 0


if __name__ == "__main__":
    sys.exit(main())
