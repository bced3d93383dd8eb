"""Structure of the package, as numbers: functions with more than 8 parameters (in every module, and apart from
the command lines, whose parameters are the user's flags), literal 25.0 / 50.0 radii outside the evaluation
protocol, exported lines per export cell, lines per module.

    python bench/bench_structure.py [ROOT]   # ROOT: a checkout (default: this one)"""
import ast, json, re, sys
from pathlib import Path

MODULES = ('metrics', 'evaluate', 'localise', 'figures', 'reproduce', 'database', 'simulate')   # the first count's
COMMANDS = ('cli', 'call_parse')   # decorators of command lines: their parameters are the user's flags

def n_params(f:ast.FunctionDef) -> int:
    "Parameters a caller can give (positional, keyword-only, *args, **kwargs; not self/cls)."
    a = f.args
    names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs] + [x.arg for x in (a.vararg, a.kwarg) if x]
    return len([n for n in names if n not in ('self', 'cls')])

def is_command(f:ast.FunctionDef) -> bool:
    "Whether `f` is a command line (decorated with `core.cli` or fastcore's `call_parse`)."
    names = [d.id if isinstance(d, ast.Name) else d.attr if isinstance(d, ast.Attribute) else '' for d in f.decorator_list]
    return any(n in COMMANDS for n in names)

def wide_functions(pkg:Path, most:int=8) -> list:
    "(module, function, parameters, is a command line) of every function with more than `most` parameters."
    out = []
    for py in sorted(pkg.glob('*.py')):
        if py.name.startswith('_'): continue
        for node in ast.walk(ast.parse(py.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and n_params(node) > most:
                out.append((py.stem, node.name, n_params(node), is_command(node)))
    return out

RADIUS = re.compile(r'(?<![\w.])(25|50)\.0?(?![\w.])')

def literal_radii(root:Path) -> list:
    "(file, line) of the literal 25.0 / 50.0 (or 25. / 50.) in the package and bench/, but the protocol's own line."
    hits = []
    for py in sorted([*(root/'radar_unsup_pr').glob('*.py'), *(root/'bench').glob('bench_*.py')]):
        if py.name in ('_modidx.py', 'bench_structure.py'): continue
        for i, line in enumerate(py.read_text().splitlines(), 1):
            code = line.split('#')[0]
            if 'PAPER_PROTOCOL = Protocol(' in code: continue
            if re.search(r'(?<![\w.])(25\.0|50\.0|25\.|50\.)(?![\w])', code) and 'radius' in line.lower():
                hits.append((str(py.relative_to(root)), i))
    return hits

def export_cells(nbs:Path) -> tuple:
    "(exported lines, export cells) over the notebooks."
    lines = cells = 0
    for nb in sorted(nbs.glob('*.ipynb')):
        for c in json.loads(nb.read_text())['cells']:
            src = ''.join(c['source'])
            if c['cell_type'] == 'code' and re.match(r'\s*#\|\s*export\b', src):
                cells += 1
                lines += len([l for l in src.splitlines() if l.strip() and not l.startswith('#|')])
    return lines, cells

def main(root:Path):
    wide = wide_functions(root/'radar_unsup_pr')
    ours = [w for w in wide if w[0] in MODULES]
    plain = [w for w in wide if not w[3]]
    print(f"functions with > 8 parameters: {len(wide)} in the package, {len(ours)} in {', '.join(MODULES)}; "
          f"not command lines: {len(plain)} in the package, {len([w for w in plain if w[0] in MODULES])} in those")
    for m, f, n, cmd in sorted(wide, key=lambda w: (w[3], -w[2])):
        print(f"  {m}.{f}: {n}" + (' (command line)' if cmd else ''))
    radii = literal_radii(root)
    print(f"literal 25.0/50.0 radii outside the protocol: {len(radii)}")
    for f, i in radii: print(f"  {f}:{i}")
    lines, cells = export_cells(root/'nbs')
    print(f"exported lines per export cell: {lines / cells:.2f} ({lines} lines, {cells} cells)")
    mods = [p for p in sorted((root/'radar_unsup_pr').glob('*.py')) if not p.name.startswith('_')]
    print(f"module lines ({len(mods)} modules, {sum(len(p.read_text().splitlines()) for p in mods)} lines): "
          + ', '.join(f"{p.stem} {len(p.read_text().splitlines())}" for p in mods))

if __name__ == '__main__': main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[1])
