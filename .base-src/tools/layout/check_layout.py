#!/usr/bin/env python3
"""The layout rules of docs/design.md, checked: no C++ file over 700 lines and no function over 100
lines in engine/, jobs/, api/ and server/; every #include of a project header goes down a layer
(server -> api -> jobs -> engine) and, inside jobs/, only into the folders the table below allows.

A function's length runs from the first line of its signature to its closing brace; lambdas and
local classes count toward the function that holds them. The scanner strips comments and string
literals (raw strings too) and then matches braces: a brace opened at namespace or class scope
whose head has a parameter list is a function. Exit status 1 lists every breach."""

import os
import re
import sys

MAX_FILE_LINES = 700
MAX_FUNCTION_LINES = 100
LAYERS = ["engine", "jobs", "api", "server"]  # each may include only the ones before it
# Inside jobs/: the folders a folder may include (besides itself). engine/ is open to all.
JOBS_FOLDERS = {
    "core": set(),
    "kinds": {"core"},
    "store": {"core"},
    "auth": {"core", "store"},
    "sweep": {"core", "store"},
    "results": {"core", "store"},
    "queue": {"core", "store", "auth", "sweep", "results", "kinds"},
    "slurm": {"core", "store", "sweep", "queue"},
}
CONTAINER = re.compile(r"^\s*(template\s*<.*>\s*)?(namespace|class|struct|union|enum|extern)\b")


def strip_code(text):
    """Comments and literals replaced by spaces, newlines kept, so line numbers stay."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == "R" and text.startswith('R"', i) and (i == 0 or not text[i - 1].isalnum()):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i)
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # digit separator 1'000
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(" " * (j - i))
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def long_functions(path):
    code = strip_code(open(path, encoding="utf-8").read())
    code = re.sub(r"^\s*#.*$", "", code, flags=re.M)  # preprocessor lines
    found, stack, head_start = [], [], 0
    line = 1
    for i, c in enumerate(code):
        if c == "\n":
            line += 1
        elif c in ";{}":
            if c == "{":
                head = code[head_start:i]
                in_function = any(kind == "function" for kind, _, _ in stack)
                if in_function:
                    kind = "block"
                elif CONTAINER.match(head.replace("\n", " ")):
                    kind = "container"
                elif "(" in head and not re.search(r"=\s*$", head):
                    kind = "function"
                else:
                    kind = "block"
                first = line - head.rstrip().count("\n") + (len(head) - len(head.lstrip()) and
                                                              head[:len(head) - len(head.lstrip())].count("\n"))
                stack.append((kind, first, " ".join(head.split())[:90]))
            elif c == "}" and stack:
                kind, first, name = stack.pop()
                if kind == "function" and line - first + 1 > MAX_FUNCTION_LINES:
                    found.append((first, line - first + 1, name))
            head_start = i + 1
    return found


def include_breaches(root, rel):
    layer = rel.split("/")[0]
    breaches = []
    text = open(os.path.join(root, rel), encoding="utf-8").read()
    for m in re.finditer(r'^#include "([a-z_]+)/([^"]+)"', text, re.M):
        top, rest = m.group(1), m.group(2)
        if top in LAYERS and LAYERS.index(top) > LAYERS.index(layer):
            breaches.append(f'{rel}: includes "{top}/{rest}", a layer above {layer}/')
        if layer == "jobs" and top == "jobs":
            src, dst = rel.split("/")[1], rest.split("/")[0]
            if "/" not in rest:
                breaches.append(f'{rel}: includes "jobs/{rest}" outside any jobs/ folder')
            elif src in JOBS_FOLDERS and dst != src and dst not in JOBS_FOLDERS[src]:
                breaches.append(f'{rel}: jobs/{src} may not include jobs/{dst} ("jobs/{rest}")')
    return breaches


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
    root = os.path.abspath(root)
    problems = []
    for layer in LAYERS:
        for dirpath, _, names in os.walk(os.path.join(root, layer)):
            for name in sorted(names):
                if not name.endswith((".cpp", ".hpp")):
                    continue
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, root)
                lines = open(path, encoding="utf-8").read().count("\n")
                if lines > MAX_FILE_LINES:
                    problems.append(f"{rel}: {lines} lines (at most {MAX_FILE_LINES})")
                for first, length, head in long_functions(path):
                    problems.append(f"{rel}:{first}: a function of {length} lines "
                                    f"(at most {MAX_FUNCTION_LINES}): {head}")
                problems.extend(include_breaches(root, rel))
                if layer == "jobs" and os.path.dirname(rel) == "jobs":
                    problems.append(f"{rel}: jobs/ keeps its files in sub-folders")
    for p in problems:
        print(p)
    print(f"layout: {len(problems)} breach(es)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
