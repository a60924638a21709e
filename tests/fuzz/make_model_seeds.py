#!/usr/bin/env python3
"""Writes the fuzz_models seed corpus (seeds/models/) from the parameters of validation/cases/.
Layout (fuzz_models.cpp): byte kind, byte flags (1 secant, 2 preload), byte count, doubles."""
import json, os, struct, sys

here = os.path.dirname(os.path.abspath(__file__))
cases = os.path.join(here, "..", "..", "validation", "cases")
out = os.path.join(here, "seeds", "models")
os.makedirs(out, exist_ok=True)

def seed(name, kind, flags, count, doubles):
    with open(os.path.join(out, name), "wb") as f:
        f.write(bytes([kind, flags, count]) + b"".join(struct.pack("<d", d) for d in doubles))

for case in sorted(os.listdir(cases)):
    if not case.endswith(".json"):
        continue
    iso = json.load(open(os.path.join(cases, case)))["isolator"]
    stem = case[:-5]
    for flags, z in ((0, 1e-4), (1, 1e-3), (2, 1e-5)):
        pre = [z, -1e-4] if flags & 2 else [z]
        if iso["model"] == "masing":
            el = iso["elements"]
            seed(f"{stem}-{flags}", 0, flags, min(len(el), 8),
                 pre + [iso["k_inf"]] + [v for e in el[:8] for v in (e["k"], e["slip_force"])])
        elif iso["model"] == "bouc_wen":
            seed(f"{stem}-{flags}", 3, flags, 0,
                 pre + [iso["k_inf"], iso["alpha"], iso["beta"], iso["gamma"], iso["n"]])
        elif iso["model"] == "table":
            rows = [l.split(",") for l in open(os.path.join(cases, iso["file"])) if l[:1].isdigit()]
            pts = [(float(a) * 1e-3, float(k) * 1e3, float(e)) for a, k, e, *_ in rows][:9]
            seed(f"{stem}-{flags}", 4, flags & 1, len(pts) - 1, [z] + [v for p in pts for v in p])
# the models without a validation case: modified Masing and Dahl on thesis-bilinear's numbers
seed("modified-masing", 1, 0, 1, [1e-4, 5000, 1e5, 1e9, 55000, 0.75])
seed("dahl", 2, 0, 0, [1e-4, 5000, 0.75, 1e-5])
