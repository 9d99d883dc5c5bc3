#!/usr/bin/python3
"""Plots bench/knowrob.sh output: seconds against episode count, placekb vs semweb.

    knowrob_plot.py KNOWROB_LOG OUT.png

Also prints the Markdown table of docs/knowrob.md.
"""
import re, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = {}
for line in open(sys.argv[1]):
    m = re.match(r"knowrob (\d+) (\w+)(?: answers (\d+))? placekb ([\d.]+) semweb ([\d.]+) ratio ([\d.]+)", line)
    if m:
        n, q, a, p, s, r = m.groups()
        rows.setdefault(q, []).append((int(n), a, float(p), float(s), float(r)))

names = {"ingest": "ingest vs rdf_load", "occurs": "u_occurs/4 enumeration",
         "grasp": "README grasp join", "subclass": "subclass query (Container)",
         "action": "u_occurs/5 with knowrob:Action",
         "temporal": "temporal join"}
print("| query | episodes | answers | placekb (s) | semweb (s) | semweb / placekb |")
print("| --- | --- | --- | --- | --- | --- |")
for q in ["ingest", "occurs", "grasp", "subclass", "action", "temporal"]:
    for n, a, p, s, r in rows.get(q, []):
        print(f"| {names[q]} | {n} | {a or '-'} | {p:.4g} | {s:.4g} | {r:.1f}x |")

fig, axes = plt.subplots(1, 6, figsize=(20, 3.6))
for ax, q in zip(axes, ["ingest", "occurs", "grasp", "subclass", "action", "temporal"]):
    d = rows.get(q, [])
    if not d:
        continue
    ns = [x[0] for x in d]
    ax.loglog(ns, [x[2] for x in d], "o-", label="placekb")
    ax.loglog(ns, [x[3] for x in d], "s--", label="semweb + KnowRob defs")
    ax.set_title(names[q], fontsize=9)
    ax.set_xlabel("episodes")
    ax.grid(True, which="both", alpha=0.3)
axes[0].set_ylabel("seconds (warm median)")
axes[0].legend(fontsize=8)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=90)
