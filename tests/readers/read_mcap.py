#!/usr/bin/env python3
"""Independent reader of a gearsweep MCAP file.

Reads every message with the `mcap` package, decodes it through the protobuf
schema stored in the file (mcap-protobuf-support builds the message classes from
the FileDescriptorSet), and prints one JSON object: message counts per topic,
the first and last message of every topic, the attachment names and the
metadata; for sweeps every member's summary values and Poincaré points by grid
index, and every foxglove.Grid map decoded to its f64 values (and every
foxglove.RawImage's size). The Rust tests compare it with the tool's own values.
"""
import json
import struct
import sys

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory
from google.protobuf.json_format import MessageToDict


def main(path: str) -> None:
    counts: dict[str, int] = {}
    first: dict[str, dict] = {}
    last: dict[str, dict] = {}
    schemas: dict[str, str] = {}
    log_times_monotonic = True
    previous_time = {}
    members: dict[int, dict] = {}
    grids: dict[str, dict] = {}
    images: dict[str, dict] = {}
    time_range: dict[str, tuple[int, int]] = {}
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            topic = channel.topic
            counts[topic] = counts.get(topic, 0) + 1
            schemas[topic] = schema.name
            as_dict = MessageToDict(decoded, preserving_proto_field_name=True,
                                    always_print_fields_with_no_presence=True)
            if topic not in first:
                first[topic] = as_dict
            last[topic] = as_dict
            if topic == "/sweep/member":
                members.setdefault(int(decoded.index), {}).update(
                    {k: as_dict[k] for k in ("ldmf", "class_code", "class", "lyapunov_per_second",
                                             "back_share", "dte_pp_um", "alpha_pp_deg")})
            if topic == "/sweep/poincare":
                members.setdefault(int(decoded.index), {})["poincare_dte_um"] = list(decoded.dte_um)
            if schema.name == "foxglove.Grid":
                count = len(decoded.data) // 8
                grids[topic] = {
                    "column_count": decoded.column_count,
                    "rows": count // max(decoded.column_count, 1),
                    "cell_size": [decoded.cell_size.x, decoded.cell_size.y],
                    "origin": [decoded.pose.position.x, decoded.pose.position.y],
                    "field": decoded.fields[0].name,
                    # NaN (no value) as null: JSON has no NaN.
                    "values": [v if v == v else None
                               for v in struct.unpack(f"<{count}d", decoded.data)],
                }
            if schema.name == "foxglove.RawImage":
                images[topic] = {"width": decoded.width, "height": decoded.height,
                                 "encoding": decoded.encoding, "bytes": len(decoded.data)}
            low, high = time_range.get(topic, (message.log_time, message.log_time))
            time_range[topic] = (min(low, message.log_time), max(high, message.log_time))
            if message.publish_time != message.log_time:
                raise SystemExit(f"publish_time != log_time on {topic}")
            if topic in previous_time and message.log_time < previous_time[topic]:
                log_times_monotonic = False
            previous_time[topic] = message.log_time
        summary = reader.get_summary()
        attachments = [a.name for a in reader.iter_attachments()]
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    print(json.dumps({
        "counts": counts,
        "schemas": schemas,
        "first": first,
        "last": last,
        "attachments": attachments,
        "metadata": metadata,
        "has_summary": summary is not None,
        "statistics_message_count": summary.statistics.message_count if summary and summary.statistics else None,
        "log_times_monotonic": log_times_monotonic,
        "members": members,
        "grids": grids,
        "images": images,
        "log_time_range_ns": time_range,
        "compression": sorted({c.compression for c in summary.chunk_indexes}) if summary else [],
    }, allow_nan=False))


if __name__ == "__main__":
    main(sys.argv[1])
