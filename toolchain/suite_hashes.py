#!/usr/bin/env python3
# Prints one line per run of a `traverse run --suite` folder: course, run, sim_hash, sha256 of the
# run's trace CSV, time; `suite_hashes.py A B` compares two folders.
import hashlib, json, os, sys
def table(root):
    rows = {}
    for course in sorted(os.listdir(root)):
        p = os.path.join(root, course, 'report.json')
        if not os.path.exists(p): continue
        d = json.load(open(p))
        for kind, runs, folder in (('learn', d['runs'], os.path.join(root, course)),
                                   ('base', d.get('baseline_runs', []), os.path.join(root, course, 'baseline'))):
            for r in runs:
                trace = os.path.join(folder, 'run%d_trace.csv' % r['run'])
                h = hashlib.sha256(open(trace, 'rb').read()).hexdigest()[:16] if os.path.exists(trace) else '-'
                rows[(course, kind, r['run'])] = (r['sim_hash'], h, r['time_s'])
    return rows
a = table(sys.argv[1])
if len(sys.argv) == 2:
    for k, v in a.items(): print(*k, *v)
    sys.exit(0)
b = table(sys.argv[2])
same = sum(1 for k in a if k in b and a[k][:2] == b[k][:2])
for k in sorted(set(a) | set(b)):
    if a.get(k, (None, None))[:2] != b.get(k, (None, None))[:2]:
        print('DIFFERS', *k, a.get(k), b.get(k))
print('%d of %d runs identical (sim_hash and trace CSV)' % (same, len(a)))
sys.exit(0 if same == len(a) == len(b) else 1)
