#!/usr/bin/env python3
"""Lists the functions longer than a limit in C++ files, longest first.

    scripts/long-functions.py [--max LINES] PATH...

PATH is a file or a folder (its *.cpp, *.h and *.inl, recursively). A function's length is
counted from the first line of its head (name, parameters, a constructor's initialiser list)
to its closing brace, both included; a lambda or block inside a function is part of it, a
function defined in a class counts on its own. Exit status 1 when any function is longer than
--max (default 120, issue 20's limit for engine/, collision/ and scenes/), else 0.

Braces are matched after comments, string and character literals (raw strings too) and
preprocessor lines are taken out, so it needs no compiler and reads code that does not build.
"""
import argparse
import pathlib
import re
import sys

SUFFIXES = (".cpp", ".h", ".inl")


def blank(text):
    """The text with comments, literals and preprocessor lines replaced by spaces (newlines
    kept, so that line numbers stay)."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c == "#":
            # A preprocessor line, with its backslash continuations.
            j = i
            while j < n and (text[j] != "\n" or text[j - 1] == "\\"):
                j += 1
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        if c == "/" and text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
            continue
        if c == "/" and text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        raw = re.match(r'(?:u8|u|U|L)?R"([^()\\\s]{0,16})\(', text[i:i + 24])
        if raw and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            end = text.find(")" + raw.group(1) + '"', i + raw.end())
            j = n if end < 0 else end + len(raw.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        if c == '"' or (c == "'" and not (i > 0 and text[i - 1].isalnum())):
            # A literal; a ' after a digit or letter is a digit separator (1'000), not one.
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
            continue
        out.append(c)
        line_start = c == "\n" or (line_start and c in " \t")
        i += 1
    return "".join(out)


def without_templates(head):
    """The head without its template <...> parameter lists."""
    while True:
        m = re.search(r"\btemplate\s*<", head)
        if not m:
            return head
        depth, j = 1, m.end()
        while j < len(head) and depth:
            depth += {"<": 1, ">": -1}.get(head[j], 0)
            j += 1
        head = head[:m.start()] + " " + head[j:]


def scope_kind(head):
    """What a brace opened after `head` (at namespace or class scope) begins."""
    h = without_templates(head).strip()
    if re.match(r"(inline\s+)?namespace\b", h) or re.match(r"extern\s*$", h):
        return "namespace"
    h = re.sub(r"\[\[[^\]]*\]\]", " ", h).strip()  # attributes
    if re.match(r"(typedef\s+)?(class|struct|union|enum)\b", h) and "(" not in h.split(":")[0]:
        return "class"
    if "(" not in h:
        return "other"  # an initialiser: a table, an array
    before = h[:h.index("(")]
    if "=" in before and not re.search(r"\boperator\b", before):
        # `x = [..](..) {`: a lambda at namespace scope counts as a function; other
        # initialisers (`t = make(...)`) hold no function.
        return "function" if re.search(r"=\s*\[[^\]]*\]\s*$", before) else "other"
    return "function"


def functions(text):
    """(first line, last line, head) of every function body in the text."""
    code = blank(text)
    line_of = []
    line = 1
    for ch in code:
        line_of.append(line)
        if ch == "\n":
            line += 1
    stack = []  # (kind, first line, head)
    found = []
    head_start = 0
    previous_function_start = None  # for the initialiser list x_{a}, y_(b) {
    for i, ch in enumerate(code):
        if ch not in "{};":
            continue
        if ch == ";":
            if not stack or stack[-1][0] in ("namespace", "class"):
                head_start = i + 1
                previous_function_start = None
            continue
        if ch == "{":
            head = code[head_start:i]
            enclosing = stack[-1][0] if stack else "namespace"
            if enclosing in ("namespace", "class"):
                kind = scope_kind(head)
                stripped = head.lstrip()
                first = head_start + (len(head) - len(stripped))
                if stripped.startswith(",") and previous_function_start is not None:
                    kind, first = "function", previous_function_start
                stack.append((kind, first, " ".join(head.split())))
            else:
                stack.append(("block", None, ""))
            head_start = i + 1
            continue
        # ch == "}"
        if not stack:
            continue
        kind, first, head = stack.pop()
        enclosing = stack[-1][0] if stack else "namespace"
        if kind == "function" and enclosing in ("namespace", "class"):
            found.append((line_of[first], line_of[i], head))
            previous_function_start = first
        elif enclosing in ("namespace", "class"):
            previous_function_start = None
        if enclosing in ("namespace", "class"):
            head_start = i + 1
    # An initialiser-list brace (x_{a}) closes before the body: keep the longest per start.
    longest = {}
    for first, last, head in found:
        if first not in longest or last > longest[first][1]:
            longest[first] = (first, last, head)
    return sorted(longest.values())


def name_of(head):
    h = without_templates(head)
    m = re.search(r"([~\w:]*(?:operator\s*[^\s(]+|[~\w]+))\s*\(", h)
    return m.group(1) if m else h[:60]


def files(paths):
    for p in map(pathlib.Path, paths):
        if p.is_dir():
            yield from sorted(f for f in p.rglob("*") if f.suffix in SUFFIXES)
        else:
            yield p


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--max", type=int, default=120, help="longest allowed, in lines")
    parser.add_argument("paths", nargs="+")
    args = parser.parse_args()
    long_ones = []
    for f in files(args.paths):
        for first, last, head in functions(f.read_text(encoding="utf-8", errors="replace")):
            length = last - first + 1
            if length > args.max:
                long_ones.append((length, f"{f}:{first}", name_of(head)))
    for length, where, name in sorted(long_ones, key=lambda x: (-x[0], x[1])):
        print(f"{length:5d}  {where}  {name}")
    if long_ones:
        print(f"long-functions: {len(long_ones)} function(s) over {args.max} lines", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
