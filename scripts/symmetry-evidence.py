#!/usr/bin/env python3
"""Counts what changes between two sweeps of one grid run two ways (e.g. on
the symmetric subspace and off it: docs/MODEL.md, "Off the symmetric
subspace").

Usage: scripts/symmetry-evidence.py REFERENCE.mcap OTHER.mcap [--share 1e-3]

Matches the /sweep/member messages of the two files by (model, index) and
prints, per model and in all: the members compared, those whose class
changed (the motion class, "period-1" ≠ "chaotic"), whose LLE sign changed
(both computed), whose tooth-surface or back-contact share moved by more
than --share (absolute, default 1e-3), and how many each file reports as
asymmetric (common mode above analysis.symmetry_tolerance_um), with the
largest common mode. Prints one JSON line at the end with the same counts.
"""
import json
import sys
from collections import defaultdict

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory


def members(path):
    out = {}
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _s, channel, _m, msg in reader.iter_decoded_messages(topics=["/sweep/member"]):
            out[(msg.model, msg.index)] = msg
    return out


def main(argv):
    share = 1e-3
    if "--share" in argv:
        i = argv.index("--share")
        share = float(argv[i + 1])
        del argv[i : i + 2]
    if len(argv) != 2:
        sys.exit(__doc__)
    a, b = members(argv[0]), members(argv[1])
    common = sorted(set(a) & set(b))
    if not common:
        sys.exit("the files share no member")
    counts = defaultdict(lambda: defaultdict(int))
    largest = defaultdict(float)
    for key in common:
        x, y = a[key], b[key]
        for model in (key[0], "all"):
            c = counts[model]
            c["members"] += 1
            c["class"] += getattr(x, "class") != getattr(y, "class")
            if x.lyapunov_computed and y.lyapunov_computed:
                c["lle_compared"] += 1
                c["lle_sign"] += (x.lyapunov_per_cycle > 0) != (y.lyapunov_per_cycle > 0)
                c["chaotic_reference"] += getattr(x, "class") == "chaotic"
                c["chaotic_other"] += getattr(y, "class") == "chaotic"
            c["shares"] += (
                abs(x.surface_share - y.surface_share) > share
                or abs(x.back_share - y.back_share) > share
            )
            c["asymmetric_reference"] += x.asymmetric
            c["asymmetric_other"] += y.asymmetric
            for m in (x, y):
                largest[model] = max(largest[model], m.common_x_max_um, m.common_y_max_um)
    header = "model        members  class  LLE sign (of)  shares  asym ref  asym other  largest common mode (µm)"
    print(header)
    for model, c in sorted(counts.items(), key=lambda kv: kv[0] == "all"):
        print(
            f"{model:<12} {c['members']:>7}  {c['class']:>5}  {c['lle_sign']:>5} ({c['lle_compared']:>4})"
            f"  {c['shares']:>6}  {c['asymmetric_reference']:>8}  {c['asymmetric_other']:>10}  {largest[model]:.3g}"
        )
    print(json.dumps({m: dict(c, largest_common_um=largest[m]) for m, c in counts.items()}))


if __name__ == "__main__":
    main(sys.argv[1:])
