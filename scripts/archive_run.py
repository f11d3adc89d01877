#!/usr/bin/env python3
"""Copy a finished crushlab results folder (or a study folder with its variants) into docs/,
with its records, with its provenance.

Usage: /usr/bin/python3 scripts/archive_run.py <results or study folder> <destination folder>

- Text and picture files (summary.json, tests.csv, study.md, study.csv, *.svg, *.md, records.csv)
  are copied as they are; checkpoints, logs and the VTK example (*.vtp) are left out.
- results.h5 / records.h5 are copied as they are (crushlab already writes them compressed; a
  re-pack with gzip made the 2 mm series' files larger, their datasets being small);
- The case text as run (the `crushlab_case` attribute of results.h5, overrides applied) is written
  beside it as case.toml, so that the provenance is readable without HDF5.
- An oedometer folder's snapshots/ (one per load step, ~14 MB for 1720 micrograins, 164 MB for
  the dense specimen) keeps the snapshots that `crushlab oedometer-report` reads for its tables:
  load step 0, the analysis points of its report (report/summary.json) and the last load step, so
  the report's points, force histograms and grain size distributions can be recomputed from the
  repository (its displacement field then has only those steps).
Refuses to write into an existing destination (nothing is overwritten).
"""
import json, os, re, shutil, sys

import h5py

KEEP = ('.json', '.csv', '.md', '.svg', '.toml', '.txt')


def case_text(h5):
    with h5py.File(h5, 'r') as a:
        c = a.attrs.get('crushlab_case')
    return None if c is None else (c.decode() if isinstance(c, bytes) else str(c))


def kept_snapshots(folder):
    """The load steps whose snapshots an oedometer folder keeps (None: keep all, no report)."""
    report = os.path.join(folder, 'report', 'summary.json')
    if not os.path.exists(report):
        return None
    with open(report) as f:
        points = json.load(f).get('points', [])
    steps = [int(re.match(r'step_(\d+)\.h5$', e).group(1)) for e in os.listdir(os.path.join(folder, 'snapshots'))
             if re.match(r'step_\d+\.h5$', e)]
    last = {max(steps)} if steps else set()
    return {0} | last | {int(p['load_step']) for p in points}


def archive(src, dst):
    os.makedirs(dst)
    for e in sorted(os.listdir(src)):
        p = os.path.join(src, e)
        if os.path.isdir(p):
            if e.endswith('.checkpoint'):
                continue
            if e == 'snapshots' and os.path.exists(os.path.join(src, 'records.h5')):
                keep = kept_snapshots(src)
                os.makedirs(os.path.join(dst, e))
                for f in sorted(os.listdir(p)):
                    m = re.match(r'step_(\d+)\.h5$', f)
                    if m and (keep is None or int(m.group(1)) in keep):
                        shutil.copy2(os.path.join(p, f), os.path.join(dst, e, f))
                continue
            archive(p, os.path.join(dst, e))
        elif e.endswith('.h5'):
            shutil.copy2(p, os.path.join(dst, e))
            text = case_text(p)
            if text is not None and not os.path.exists(os.path.join(src, 'case.toml')):
                with open(os.path.join(dst, 'case.toml'), 'w') as f:
                    f.write(text)
        elif e.endswith(KEEP):
            shutil.copy2(p, os.path.join(dst, e))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    src, dst = sys.argv[1], sys.argv[2]
    if not os.path.exists(os.path.join(src, 'summary.json')):
        sys.exit(f'archive_run.py: {src}: no summary.json (not a finished crushlab results or study folder)')
    if os.path.exists(dst):
        sys.exit(f'archive_run.py: {dst}: exists; choose a new destination (nothing is overwritten)')
    archive(src, dst)


if __name__ == '__main__':
    main()
