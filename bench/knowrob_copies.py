#!/usr/bin/env python3
"""Writes N copies of a RobCoG OWL log with renamed individuals (for bench/knowrob.sh).

    knowrob_copies.py LOG.owl OUT_DIR N

Copy i renames every log individual X (not the timepoints) to X_c<i> and the episode's
knowrob:experiment tag u_0 to u_0_c<i>; it is written as OUT_DIR/<tag>_c<i>_EventData.owl.
The data itself is not kept in the repository: this reads ../shared/data at run time.
"""
import os, re, sys

src, out, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
text = open(src, encoding="utf-8").read()
os.makedirs(out, exist_ok=True)
ref = re.compile(r'(rdf:(?:about|resource)="&log;)(?!timepoint_)([A-Za-z0-9_\-]+)"')
tag = re.compile(r'(<knowrob:experiment rdf:datatype="&xsd;string">)([^<]+)(<)')
name = tag.search(text).group(2)
for i in range(n):
    t = ref.sub(lambda m: f'{m.group(1)}{m.group(2)}_c{i}"', text)
    t = tag.sub(lambda m: f"{m.group(1)}{m.group(2)}_c{i}{m.group(3)}", t)
    with open(os.path.join(out, f"{name}_c{i}_EventData.owl"), "w", encoding="utf-8") as f:
        f.write(t)
