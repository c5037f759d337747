#!/usr/bin/env python3
"""Hashes the member records of gearsweep sweep files, topic by topic.

Usage: scripts/record-hash.py A.mcap [B.mcap ...]

Prints, per file, a SHA-256 over every /sweep/* message's log time and payload
in file order (metadata, provenance and /log lines, which hold times and
command lines, are left out), and the message count per topic. Two runs of one
sweep whose member records are byte-identical print the same digests; this is
how a refactoring is checked to change no result.
"""
import hashlib
import sys

from mcap.reader import make_reader


def digests(path):
    per_topic = {}
    with open(path, "rb") as stream:
        for _schema, channel, message in make_reader(stream).iter_messages(log_time_order=False):
            if not channel.topic.startswith("/sweep/") and not channel.topic.startswith("/map/"):
                continue
            h, n = per_topic.setdefault(channel.topic, (hashlib.sha256(), [0]))
            h.update(message.log_time.to_bytes(8, "little"))
            h.update(len(message.data).to_bytes(8, "little"))
            h.update(message.data)
            n[0] += 1
    return {t: (h.hexdigest()[:16], n[0]) for t, (h, n) in sorted(per_topic.items())}


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for path in sys.argv[1:]:
        print(path)
        for topic, (digest, count) in digests(path).items():
            print(f"  {topic:<40} {count:>8}  {digest}")


if __name__ == "__main__":
    main()
