#!/usr/bin/env python3
"""List the longest Rust functions under crates/*/src.

    scripts/longest-functions.py [-n N] [--tests] [--span] [ROOT]

A function runs from the line holding its `fn` keyword to the line holding its
matching closing brace, both included. Comments are removed and the contents of
string, byte-string, raw-string and char literals are masked before braces are
matched, so a brace inside a literal or a comment never counts. Length is the
number of lines in that range that still hold code once comments are removed
(blank and comment-only lines do not count); `--span` counts every line of the
range instead. Items under `#[cfg(test)]` (test modules and test-only
functions) are skipped unless `--tests` is given. Trait method declarations
without a body are not functions here. A function nested in another is listed
on its own and also counts towards the outer one.

Output: one line per function, longest first: length, file:line, name
(`Type::method` inside an `impl` block). Standard library only.
"""

import argparse
import bisect
import glob
import os
import re
import sys

IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


RAW = re.compile(r'b?r(#*)"')
CHAR = re.compile(r"'(\\(x[0-9a-fA-F]{2}|u\{[0-9a-fA-F]+\}|.)|[^\\'\n])'")
# Where a comment or a literal may start; everything between is copied as is.
START = re.compile(r"//|/\*|\"|'|(?<![A-Za-z0-9_])b?r#*\"|(?<![A-Za-z0-9_])b\"")


def mask(src):
    """Returns `src` with comments blanked (newlines kept) and literal contents
    replaced by `_` (newlines kept), so that offsets and line numbers survive."""
    out = []
    i, n = 0, len(src)

    def blank(text):
        return re.sub(r"[^\n]", " ", text)

    def fill(text):
        return re.sub(r"[^\n]", "_", text)

    while i < n:
        m = START.search(src, i)
        if not m:
            out.append(src[i:])
            break
        out.append(src[i : m.start()])
        i, tok = m.start(), m.group(0)
        if tok == "//":
            j = src.find("\n", i)
            j = n if j < 0 else j
            out.append(blank(src[i:j]))
            i = j
        elif tok == "/*":
            depth, j = 1, i + 2
            while j < n and depth:
                if src.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif src.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(blank(src[i:j]))
            i = j
        elif (r := RAW.match(src, i)) and "r" in tok:
            close = '"' + r.group(1)
            j = src.find(close, r.end())
            j = n if j < 0 else j + len(close)
            out.append(src[i : r.end()] + fill(src[r.end() : j - len(close)]) + close)
            i = j
        elif tok in ('"', 'b"'):
            start = i + len(tok)
            j = start
            while j < n and src[j] != '"':
                j += 2 if src[j] == "\\" else 1
            out.append(src[i:start] + fill(src[start:j]) + '"')
            i = j + 1
        else:
            # A char literal is 'x' or '\..'; anything else is a lifetime or a label.
            c = CHAR.match(src, i)
            if c:
                out.append("'" + "_" * (c.end() - i - 2) + "'")
                i = c.end()
            else:
                out.append("'")
                i += 1
    return "".join(out)


def _ident_before(src, i):
    return i > 0 and (src[i - 1].isalnum() or src[i - 1] == "_")


def matching(code, open_at):
    """Offset of the brace closing the one at `open_at`, or None."""
    depth = 0
    for j in range(open_at, len(code)):
        if code[j] == "{":
            depth += 1
        elif code[j] == "}":
            depth -= 1
            if depth == 0:
                return j
    return None


def test_ranges(code):
    """(start, end) offsets of items carrying `#[cfg(test)]` or `#[test]`."""
    ranges = []
    for m in re.finditer(r"#\[\s*(cfg\s*\(\s*test\s*\)|test)\s*\]", code):
        # The item ends at its body's closing brace, or at `;` for a bodiless item.
        j = m.end()
        while j < len(code) and code[j] not in "{;":
            j += 1
        if j < len(code) and code[j] == "{":
            end = matching(code, j)
            ranges.append((m.start(), len(code) if end is None else end))
        else:
            ranges.append((m.start(), j))
    return ranges


def impl_name(header):
    """The self type of an `impl` header (`impl<T> Trait for Type<T> where ..`)."""
    header = re.sub(r"\bwhere\b.*", "", header, flags=re.S)
    # Drop generic argument lists so `for` and the type name are found at top level.
    flat, depth = [], 0
    for c in header:
        if c == "<":
            depth += 1
        elif c == ">" and depth:
            depth -= 1
        elif depth == 0:
            flat.append(c)
    words = "".join(flat).split()
    if "for" in words:
        words = words[words.index("for") + 1 :]
    else:
        words = words[1:]  # after `impl`
    for w in words:
        w = w.lstrip("&*(").split("::")[-1]
        if IDENT.fullmatch(w) and w not in ("dyn", "mut", "const", "unsafe"):
            return w
    return "?"


def functions(path, with_tests, span):
    with open(path, encoding="utf-8") as f:
        src = f.read()
    code = mask(src)
    lines = code.split("\n")
    skip = [] if with_tests else test_ranges(code)

    newlines = [i for i, c in enumerate(code) if c == "\n"]

    def line_of(off):
        return bisect.bisect_left(newlines, off) + 1

    impls = []  # (open, close, type name)
    for m in re.finditer(r"(?<![A-Za-z0-9_])impl(?![A-Za-z0-9_])", code):
        j = m.end()
        while j < len(code) and code[j] not in "{;":
            j += 1
        if j < len(code) and code[j] == "{":
            end = matching(code, j)
            if end is not None:
                impls.append((j, end, impl_name(code[m.start() : j])))

    found = []
    for m in re.finditer(r"(?<![A-Za-z0-9_])fn\s+([A-Za-z_][A-Za-z0-9_]*)", code):
        at = m.start()
        if any(a <= at <= b for a, b in skip):
            continue
        # The body opens at the first `{` outside parentheses and brackets; a `;` first
        # means a declaration without a body.
        j, depth = m.end(), 0
        while j < len(code):
            ch = code[j]
            if ch in "([":
                depth += 1
            elif ch in ")]":
                depth -= 1
            elif depth == 0 and ch in "{;":
                break
            j += 1
        if j >= len(code) or code[j] != "{":
            continue
        end = matching(code, j)
        if end is None:
            continue
        first, last = line_of(at), line_of(end)
        if span:
            length = last - first + 1
        else:
            length = sum(1 for ln in lines[first - 1 : last] if ln.strip())
        owner = [name for a, b, name in impls if a < at < b]
        name = m.group(1) if not owner else owner[-1] + "::" + m.group(1)
        found.append((length, path, first, name))
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("-n", type=int, default=10, help="how many to list (default 10)")
    ap.add_argument("--tests", action="store_true", help="include #[cfg(test)] items")
    ap.add_argument("--span", action="store_true", help="count every line, not only code lines")
    ap.add_argument("root", nargs="?", default=os.path.join(os.path.dirname(__file__), ".."))
    args = ap.parse_args()
    root = os.path.normpath(args.root)
    files = sorted(glob.glob(os.path.join(root, "crates", "*", "src", "**", "*.rs"), recursive=True))
    if not files:
        sys.exit(f"error: no Rust files under {os.path.join(root, 'crates', '*', 'src')}")
    found = []
    for path in files:
        found += functions(path, args.tests, args.span)
    found.sort(key=lambda f: (-f[0], f[1], f[2]))
    for length, path, line, name in found[: args.n]:
        print(f"{length:5d}  {os.path.relpath(path, root)}:{line}  {name}")


if __name__ == "__main__":
    main()
