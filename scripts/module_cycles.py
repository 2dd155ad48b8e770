#!/usr/bin/env python3
"""Find import cycles between the source files of each crate of a Cargo workspace.

Usage: module_cycles.py [WORKSPACE]   (default: the folder above this script)

File A depends on file B of the same crate when A names an item defined in B through
a path (`use` trees with `crate`/`self`/`super`, or inline paths such as
`crate::replay::ReplayError`). `mod x;` is not a dependency; re-exports are followed
to the defining file; comments, strings and `#[cfg(test)]` items are ignored. Prints
one shortest cycle per strongly connected component of more than one file, with the
line behind each step, then a summary. Exit status 1 if any cycle, else 0 (2: usage).
"""

import re
import sys
import tomllib
from collections import defaultdict, deque
from dataclasses import dataclass, field
from pathlib import Path

LITERAL_RE = re.compile(  # comments, raw strings, strings, char literals (not lifetimes)
    r"""//[^\n]*|/\*|(?<!\w)[bc]?r(#*)".*?"\1|"(?:\\.|[^"\\])*"|'(?:\\(?:'|[^']+)|[^\\'\n])'""",
    re.S)
BLOCK_COMMENT_RE = re.compile(r"/\*|\*/")
CFG_TEST_RE = re.compile(r"#(!?)\s*\[\s*cfg\s*\(\s*test\s*\)\s*\]")
ATTRIBUTES_RE = re.compile(r"(?:\s*#\s*\[[^\]]*\])*")
ITEM_START_RE = re.compile(r"\s*(?:(?:pub|fn|mod|impl|struct|enum|union|trait|use|const|"
                           r"static|type|unsafe|extern|async|macro_rules)\b|\{)")
TOKEN_RE = re.compile(r"r#([A-Za-z_]\w*)|[A-Za-z_]\w*|\d\w*|::|\S")
IDENT_RE = re.compile(r"[A-Za-z_]\w*")
NOT_NEWLINE_RE = re.compile(r"[^\n]")  # blanked text keeps its newlines, so line numbers
ITEM_KEYWORDS = {"fn", "struct", "enum", "union", "trait", "type", "const", "static"}


def strip_comments_and_strings(src):
    """Return src with comments and string, byte-string, raw-string and char literals blanked."""
    out, i = [], 0
    while (m := LITERAL_RE.search(src, i)) is not None:
        end, depth = m.end(), int(m.group() == "/*")
        while depth and (mark := BLOCK_COMMENT_RE.search(src, end)):  # block comments nest
            depth, end = depth + (1 if mark.group() == "/*" else -1), mark.end()
        end = len(src) if depth else end  # an unclosed comment runs to the end
        out += [src[i:m.start()], NOT_NEWLINE_RE.sub(" ", src[m.start():end])]
        i = end
    return "".join(out) + src[i:]


def remove_cfg_test(code):
    """Blank every item (or field, or statement) carrying `#[cfg(test)]`: up to its `;`, its
    matched `}` or, for a field, its `,`. A file with `#![cfg(test)]` becomes empty."""
    out, done = [], 0
    for m in CFG_TEST_RE.finditer(code):
        if m.group(1):
            return ""
        if m.start() < done:
            continue
        i = ATTRIBUTES_RE.match(code, m.end()).end()
        is_item, depth, end = ITEM_START_RE.match(code, i) is not None, 0, len(code)
        for j in range(i, len(code)):
            depth += (code[j] in "([{") - (code[j] in ")]}")
            if depth < 0 or (depth == 0 and code[j] == "}" and is_item):
                end = j + (depth == 0)  # keep the closing bracket of an enclosing block
                break
            if depth == 0 and (code[j] == ";" or (code[j] == "," and not is_item)):
                end = j + 1
                break
        out += [code[done:m.start()], NOT_NEWLINE_RE.sub(" ", code[m.start():end])]
        done = end
    return "".join(out) + code[done:]


def tokenize(code):
    """Split cleaned code into (tokens, line numbers), with sentinel ';' tokens at the end."""
    tokens, lines, line, last = [], [], 1, 0
    for m in TOKEN_RE.finditer(code):
        line += code.count("\n", last, m.start())
        last = m.start()
        tokens.append(m.group(1) or m.group())
        lines.append(line)
    return tokens + [";"] * 4, lines + [line] * 4


def parse_use_tree(toks, i, prefix, leaves):
    """Parse the use tree at toks[i]; append (segments, alias, is_glob) leaves; return next i."""
    segs = list(prefix)
    while True:
        t = toks[i]
        if t == "::":  # (a leading `::` names another crate, which nothing here defines)
            i += 1
        elif t == "{":
            i += 1
            while toks[i] not in ("}", ";"):
                j = parse_use_tree(toks, i, segs, leaves)
                i = j + (toks[j] == ",") if j > i else i + 1
            return i + 1
        elif t == "*":
            leaves.append((segs, None, True))
            return i + 1
        elif not IDENT_RE.fullmatch(t):
            return i
        else:
            segs, i = segs + [t], i + 1
            if toks[i] != "::":
                alias = toks[i + 1] if toks[i] == "as" else None
                leaves.append((segs, alias, False))
                return i + 2 if alias else i


@dataclass
class Tree:
    """One module tree (a crate target): where its modules live and what each one names."""
    modules: dict = field(default_factory=dict)  # module path (tuple) -> its file
    missing: set = field(default_factory=set)  # modules declared by `mod x;` without a file
    defs: dict = field(default_factory=lambda: defaultdict(set))  # module -> item names
    imports: dict = field(default_factory=lambda: defaultdict(dict))  # module -> name -> segs
    globs: dict = field(default_factory=lambda: defaultdict(list))  # module -> [segs]
    idents: dict = field(default_factory=lambda: defaultdict(set))  # module -> bare names used
    refs: list = field(default_factory=list)  # (file, module, segs, line, "use"/"glob"/"path")


def scan_file(tree, path, rel, mod):
    """Record the items, imports and paths of one file in tree; return its `mod x;` children."""
    toks, lines = tokenize(remove_cfg_test(strip_comments_and_strings(path.read_text("utf-8"))))
    tree.modules[mod] = rel
    stack, pending, children, i = [], None, [], 0  # stack: an inline mod's name or None per `{`
    while i < len(toks) - 4:
        t, nxt = toks[i], toks[i + 1]
        cur, at_module_level = mod + tuple(n for n in stack if n), None not in stack
        if t == "use" and nxt != "<":  # not `impl Trait + use<'a>`
            leaves, line = [], lines[i]
            i = parse_use_tree(toks, i + 1, [], leaves)
            for segs, alias, glob in leaves:
                segs = segs[:-1] if segs[-1:] == ["self"] and len(segs) > 1 else segs
                if glob:
                    tree.globs[cur].append(segs)
                elif (alias or segs[-1]) != "_":
                    tree.imports[cur][alias or segs[-1]] = segs
                tree.refs.append((rel, cur, segs, line, "glob" if glob else "use"))
            continue
        if t == "{":
            stack, pending = stack + [pending], None
        elif t == "}":
            stack = stack[:-1]
        elif t == "mod" and IDENT_RE.fullmatch(nxt) and at_module_level:
            if toks[i + 2] == ";":
                children.append((cur, nxt))
            elif toks[i + 2] == "{":
                pending, tree.modules[cur + (nxt,)] = nxt, rel
        elif t in ITEM_KEYWORDS and at_module_level and toks[i - 1] not in ("*", "'", "&"):
            name = toks[i + 2] if nxt == "mut" else nxt
            if IDENT_RE.fullmatch(name) and name not in ("fn", "_"):
                tree.defs[cur].add(name)
        elif IDENT_RE.fullmatch(t) and nxt == "::" and toks[i - 1] != "::" \
                and toks[i - 2:i] != ["(", "in"]:  # not `pub(in crate::a)`
            segs, start = [t], i
            while toks[i + 1] == "::" and IDENT_RE.fullmatch(toks[i + 2]):
                segs, i = segs + [toks[i + 2]], i + 2
            tree.refs.append((rel, cur, segs, lines[start], "path"))
        elif IDENT_RE.fullmatch(t):
            tree.idents[cur].add(t)
        i += 1
    return children


def lookup(tree, mod, name, want_module, seen):
    """Resolve one name seen from module mod: ('mod', path), ('file', file), ('extern', None)
    when it is imported from another crate, or None when mod has no such name."""
    child = mod + (name,)
    if mod not in tree.modules or child in tree.missing:
        return None
    if (want_module or (mod, name) in seen) and child in tree.modules:
        return ("mod", child)
    if name in tree.defs[mod]:
        return ("file", tree.modules[mod])
    if (mod, name) in seen:  # an import that leads back to itself
        return None
    seen = seen | {(mod, name)}
    if name in tree.imports[mod]:  # an import from another crate makes the name foreign
        return resolve(tree, mod, tree.imports[mod][name], seen) or ("extern", None)
    if child in tree.modules:
        return ("mod", child)
    for segs in tree.globs[mod]:
        target = resolve(tree, mod, segs, seen)
        if target and target[0] == "mod":
            if found := lookup(tree, target[1], name, want_module, seen):
                return found
    return None


def resolve(tree, mod, segs, seen=frozenset()):
    """Resolve a path used in module mod to ('file', defining file), ('mod', path), None or
    ('extern', None) when it leaves the crate (std, another crate, a generic, `Self`), or
    ('guess', module's file) when a module has no item of that name (macro-made, mid-edit)."""
    if not segs:
        return None
    if segs[0] == "crate":
        cur, rest = (), segs[1:]
    elif segs[0] in ("self", "super"):
        cur, rest = mod, segs[1:] if segs[0] == "self" else segs
        while rest and rest[0] == "super":
            cur, rest = cur[:-1], rest[1:]
    else:
        found = lookup(tree, mod, segs[0], len(segs) > 1, seen)
        if found is None or found[0] != "mod":
            return found
        cur, rest = found[1], segs[1:]
    for k, name in enumerate(rest):
        found = lookup(tree, cur, name, k < len(rest) - 1, seen)
        if found is None:  # unknown name: the module's own file, unless the module is missing
            known = cur in tree.modules and cur + (name,) not in tree.missing
            return ("guess", tree.modules[cur]) if known else None
        if found[0] != "mod":
            return found
        cur = found[1]
    return ("mod", cur)


def build_tree(root_file, workspace):
    """Follow `mod x;` declarations from a crate root file and return the filled Tree."""
    tree, queue = Tree(), [(root_file, ())]
    while queue:
        path, mod = queue.pop()
        rel = path.relative_to(workspace).as_posix()
        children = scan_file(tree, path, rel, mod)
        base = path.parent if path == root_file or path.name == "mod.rs" else path.with_suffix("")
        for parent, name in children:
            folder = base.joinpath(*parent[len(mod):])  # `mod a { mod b; }` -> a/b.rs
            files = [f for f in (folder / f"{name}.rs", folder / name / "mod.rs") if f.is_file()]
            if files:
                queue.append((files[0], parent + (name,)))
            else:
                tree.missing.add(parent + (name,))
                print(f"note: {rel}: no file for `mod {name};`", file=sys.stderr)
    return tree


def glob_targets(tree, mod, found):
    """Files a glob import `use m::*` in mod draws on: where the bare names used in mod that m
    provides are defined, else m's own file."""
    if not found or found[0] != "mod":
        return []
    names = sorted(tree.idents[mod] - tree.defs[mod] - tree.imports[mod].keys())
    hits = {hit[1] for hit in (lookup(tree, found[1], n, False, frozenset()) for n in names)
            if hit and hit[0] == "file"}
    return sorted(hits) or [tree.modules[found[1]]]


def file_edges(tree):
    """{file: {file it depends on: (line, path text)}}, first evidence kept, no self-edges."""
    edges = defaultdict(dict)
    for rel, mod, segs, line, kind in tree.refs:
        found = resolve(tree, mod, segs)
        if kind == "glob":
            targets = glob_targets(tree, mod, found)
        elif found is None or found[0] == "extern" or (kind == "use" and found[0] == "mod"):
            continue  # outside the crate, or `use` of a module: its later uses count
        else:
            targets = [tree.modules[found[1]] if found[0] == "mod" else found[1]]
            if found[0] == "guess":
                print(f"note: {rel}:{line}: {'::'.join(segs)} not found; counted as {found[1]}",
                      file=sys.stderr)
        text = ("" if kind == "path" else "use ") + "::".join(segs + ["*"] * (kind == "glob"))
        for target in targets:
            if target != rel:
                edges[rel].setdefault(target, (line, text))
    return edges


def bfs(start, edges):
    """{file reachable from start: the file it is first reached from}, nearest first."""
    prev, queue = {start: None}, deque([start])
    while queue:
        v = queue.popleft()
        for w in sorted(edges.get(v, ())):
            if w not in prev:
                prev[w] = v
                queue.append(w)
    return prev


def cycles_of(nodes, edges):
    """One shortest cycle [a, b, ..., a] per strongly connected component of more than one
    file, with the component (the graphs are small: mutual reachability is cheap enough)."""
    reach, found = {v: bfs(v, edges) for v in nodes}, []
    for component in sorted({tuple(sorted(w for w in reach[v] if v in reach[w])) for v in nodes}):
        if len(component) < 2:
            continue
        best = None
        for start in component:
            v = next(v for v in reach[start] if start in edges.get(v, ()))  # nearest way back
            cycle = [start]
            while v is not None:
                cycle, v = cycle + [v], reach[start][v]
            best = cycle[::-1] if best is None or len(cycle) < len(best) else best
        found.append((best, component))
    return found


def discover_crates(workspace):
    """Package folders of the workspace: the root package (if any) and the `members`."""
    root = tomllib.loads((workspace / "Cargo.toml").read_text(encoding="utf-8"))
    found, section = [workspace] if "package" in root else [], root.get("workspace", {})
    excluded = {(workspace / e).resolve() for e in section.get("exclude", [])}
    for pattern in section.get("members", []):
        for folder in sorted(p.resolve() for p in workspace.glob(pattern)):
            if (folder / "Cargo.toml").is_file() and folder not in excluded | set(found):
                found.append(folder)
    return found


def crate_roots(crate):
    """Root files of a package's targets: the library, `src/main.rs` and `src/bin/*.rs`."""
    lib = tomllib.loads((crate / "Cargo.toml").read_text(encoding="utf-8")).get("lib", {})
    names = [lib.get("path", "src/lib.rs"), "src/main.rs"]
    paths = [crate / n for n in names] + sorted((crate / "src" / "bin").glob("*.rs"))
    return [p.resolve() for p in paths if p.is_file()]


def check_crate(crate, workspace):
    """Print the cycles of each target of one package; return (cycle count, files scanned)."""
    cycles, files = 0, set()
    for root in crate_roots(crate):
        tree = build_tree(root, workspace)
        files |= set(tree.modules.values())
        edges = file_edges(tree)
        for cycle, component in cycles_of(set(tree.modules.values()), edges):
            cycles += 1
            print(" -> ".join(cycle))
            for a, b in zip(cycle, cycle[1:]):
                print(f"    {a}:{edges[a][b][0]}: {edges[a][b][1]}")
            if rest := sorted(set(component) - set(cycle)):
                print(f"    (same component: {', '.join(rest)})")
    sources = {p.relative_to(workspace).as_posix() for p in (crate / "src").rglob("*.rs")}
    if unreached := sorted(sources - files):
        print(f"note: not in a module tree (cfg(test), orphan, or no crate root): "
              f"{', '.join(unreached)}", file=sys.stderr)
    return cycles, files


def main(argv):
    """Check the workspace named in argv (default: this script's parent folder)."""
    workspace = Path(argv[1] if argv[1:] else Path(__file__).resolve().parent.parent).resolve()
    if len(argv) > 2 or not (workspace / "Cargo.toml").is_file():
        print(f"module_cycles: no Cargo.toml in {workspace}\n\n{__doc__.strip()}", file=sys.stderr)
        return 2
    crates, cycles, files = discover_crates(workspace), 0, set()
    for crate in crates:
        crate_cycles, crate_files = check_crate(crate, workspace)
        cycles, files = cycles + crate_cycles, files | crate_files
    print(f"module cycles: {cycles} in {len(files)} files of {len(crates)} crates")
    return 1 if cycles else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
