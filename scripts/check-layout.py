#!/usr/bin/env python3
"""Checks the house rules the layout depends on (README, Layout):
- an include in lib/ never reaches from a stage's folder into a later one;
- no function-local static holds mutable state in lib/, tools/ or python/ (the two
  plugin registries, filled during static initialisation and read-only
  after, are the exception);
- no file in lib/, tools/ or python/ is over 600 lines.
With --report it prints each folder's line count and what it includes.
Exit 1 with one line per breach."""
import os
import re
import sys

ORDER = ['core', 'compute', 'volume', 'particles', 'surface', 'behaviours', 'view', 'styles', 'output', 'scene', 'animation', 'preview']
REGISTRIES = {('lib/behaviours/behaviour.cpp', 'BehaviourRegistry'), ('lib/styles/visualiser.cpp', 'VisualiserRegistry')}
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
os.chdir(root)
rank = {d: i for i, d in enumerate(ORDER)}
problems, lines, imports = [], {}, {}
sources = []
for top in ('lib', 'tools', 'python'):
    for d, _, files in os.walk(top):
        sources += [os.path.join(d, f) for f in files if f.endswith(('.h', '.cpp'))]
for path in sorted(sources):
    text = open(path, encoding='utf-8').read()
    n = text.count('\n')
    if n > 600:
        problems.append(f'{path}: {n} lines (at most 600)')
    for i, line in enumerate(text.split('\n'), 1):
        # A variable: `static T name = ...`, `static T name;`, `static T name{...}`
        # or `static T name("...")`; a static member function has parameters.
        m = re.match(r'\s+static\s+(?!const\b|constexpr\b)[\w:<>,\s*&]+?\b\w+\s*(=|;|\{|\((?=["\d]))', line)
        if m and not any(path == f and t in line for f, t in REGISTRIES):
            problems.append(f'{path}:{i}: a function-local static holds mutable state: {line.strip()}')
    if not path.startswith('lib/'):
        continue
    stage = path.split('/')[1]
    lines[stage] = lines.get(stage, 0) + n
    for m in re.finditer(r'#include "([^/"]+)/', text):
        dst = m.group(1)
        if dst not in rank:
            continue
        if dst != stage:
            imports.setdefault(stage, set()).add(dst)
        if stage in rank and rank[dst] > rank[stage]:
            problems.append(f'{path}: includes {dst}/, a later stage than {stage}/')
if '--report' in sys.argv:
    for s in ORDER:
        print(f'{s + "/":12} {lines.get(s, 0):6} lines  includes: {", ".join(d for d in ORDER if d in imports.get(s, ())) or "-"}')
for p in problems:
    print(p)
sys.exit(1 if problems else 0)
