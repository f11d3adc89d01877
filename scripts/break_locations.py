#!/usr/bin/env python3
"""Issue 29 item 1: where a crushing test's breakage starts. For each test of a series written since
2026-12-25 (results.h5 /tests/test_NNNN/bonds/: per bond the strain at which it was first seen broken,
-1 by the release, NaN intact, and its midpoint's distance from the nearer platen at the start of
the compression over D), the distances of its first five broken bonds and how many broke before
the peak; then, over the series, the distances of every bond, of the first five broken bonds of
each test and of every bond broken before its test's peak.

  /usr/bin/python3 scripts/break_locations.py <series folder>
"""
import h5py, numpy as np, sys
f = h5py.File(sys.argv[1] + '/results.h5')
allb, first, first5, peakset = [], [], [], []
for k in sorted(f['tests']):
    g = f['tests'][k]
    e, F = g['strain'][:], g['force_top'][:]
    ip = int(np.argmax(F)); ep = e[ip]
    bs, d = g['bonds/break_strain'][:], g['bonds/platen_distance'][:]
    allb.append(d)
    br = np.where(bs >= 0)[0]
    order = br[np.argsort(bs[br], kind='stable')]
    if len(order):
        first.append(d[order[0]]); first5.extend(d[order[:5]])
    pre = br[bs[br] < ep]
    peakset.extend(d[pre])
    print(k, 'bonds broken before the peak %d; first 5 at platen distance / D:' % len(pre), ' '.join('%.3f' % x for x in d[order[:5]]))
allb = np.concatenate(allb)
print('all bonds: platen distance / D quartiles %.3f %.3f %.3f; fraction within 0.1 D: %.2f, within 0.2 D: %.2f' % (*np.percentile(allb, [25, 50, 75]), np.mean(allb < 0.1), np.mean(allb < 0.2)))
print('first broken bond: median %.3f; first five: median %.3f, within 0.1 D %.2f, within 0.2 D %.2f' % (np.median(first), np.median(first5), np.mean(np.array(first5) < 0.1), np.mean(np.array(first5) < 0.2)))
print('all bonds broken before the peak (%d): median %.3f, within 0.1 D %.2f, within 0.2 D %.2f' % (len(peakset), np.median(peakset), np.mean(np.array(peakset) < 0.1), np.mean(np.array(peakset) < 0.2)))
