#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Compares `manhole detect` JSON written by two builds (scripts/test-arm64): for every NAME-amd64.json in
DIR with a NAME-arm64.json beside it, the same number of detections and candidates, each detection's
position within 1 mm and its size within 1 mm. Prints one line per frame; exit 1 on any difference."""
import json
import math
import pathlib
import sys

def main(directory: str) -> int:
    d = pathlib.Path(directory)
    pairs = sorted(p for p in d.glob("*-amd64.json") if (d / p.name.replace("-amd64.json", "-arm64.json")).exists())
    if not pairs:
        print(f"compare-detections: no NAME-amd64.json / NAME-arm64.json pairs in {d}")
        return 1
    bad = 0
    for a_path in pairs:
        name = a_path.name[: -len("-amd64.json")]
        a = json.loads(a_path.read_text())
        b = json.loads((d / f"{name}-arm64.json").read_text())
        da, db = a.get("detections", []), b.get("detections", [])
        worst = 0.0
        problems = []
        if len(da) != len(db):
            problems.append(f"{len(da)} detections on amd64, {len(db)} on aarch64")
        if len(a.get("candidates", [])) != len(b.get("candidates", [])):
            problems.append(f"{len(a['candidates'])} candidates on amd64, {len(b['candidates'])} on aarch64")
        for x, y in zip(da, db):
            dp = math.dist(x["position"], y["position"])
            ds = max(abs(x["width_m"] - y["width_m"]), abs(x["height_m"] - y["height_m"]))
            worst = max(worst, dp, ds)
            if dp > 1e-3 or ds > 1e-3:
                problems.append(f"a detection differs by {dp * 1000:.3f} mm (position), {ds * 1000:.3f} mm (size)")
        status = "same" if not problems else "DIFFERENT: " + "; ".join(problems)
        print(f"{name}: {len(da)} detections, {len(a.get('candidates', []))} candidates, worst difference {worst * 1000:.4f} mm: {status}")
        bad += bool(problems)
    return 1 if bad else 0

if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
