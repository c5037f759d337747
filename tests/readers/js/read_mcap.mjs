// Independent reader of a gearsweep MCAP file, built on @mcap/core (the library
// Foxglove reads MCAP with), so tests can show that the files the tool writes open
// there too.
//
// Usage: node read_mcap.mjs FILE.mcap
//
// Opens the file with McapIndexedReader, counts messages per channel by iterating
// readMessages(), decodes every message on a "protobuf" channel with protobufjs
// from the FileDescriptorSet stored in its schema record, and prints one JSON
// object on stdout. Chunks may be zstd-compressed (gearsweep's default):
// @mcap/core takes the decompressor from the caller, here fzstd (pure
// JavaScript, as Foxglove's web build does with its own). Any failure
// (unreadable file, missing summary, a chunk compressed otherwise, message that
// does not decode) goes to stderr with exit status 1.

import { open } from "node:fs/promises";

import { McapIndexedReader } from "@mcap/core";
import { decompress as zstdDecompress } from "fzstd";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor.js";

// IReadable over an open file: reads exactly `length` bytes at `offset`.
function fileReadable(handle) {
  return {
    async size() {
      return BigInt((await handle.stat()).size);
    },
    async read(offset, length) {
      const buffer = new Uint8Array(Number(length));
      const { bytesRead } = await handle.read(buffer, 0, buffer.length, Number(offset));
      if (bytesRead !== buffer.length) {
        throw new Error(`short read: ${bytesRead} of ${length} bytes at offset ${offset}`);
      }
      return buffer;
    },
  };
}

// The protobuf message type for a schema record; keepCase keeps the .proto field names.
function protobufType(schema) {
  const fileDescriptorSet = descriptor.FileDescriptorSet.decode(schema.data);
  const root = protobuf.Root.fromDescriptor(fileDescriptorSet, { keepCase: true });
  return root.lookupType(schema.name);
}

async function summarize(reader) {
  const compressions = new Set();
  for (const chunk of reader.chunkIndexes) {
    if (chunk.compression !== "" && chunk.compression !== "zstd") {
      throw new Error(
        `chunk at offset ${chunk.chunkStartOffset} is compressed with "${chunk.compression}"; ` +
          "only zstd and uncompressed chunks are supported",
      );
    }
    compressions.add(chunk.compression);
  }

  const channels = new Map();
  for (const channel of reader.channelsById.values()) {
    const schema = reader.schemasById.get(channel.schemaId);
    const entry = {
      topic: channel.topic,
      schema: schema?.name ?? null,
      encoding: schema?.encoding ?? null,
      message_encoding: channel.messageEncoding,
      count: 0,
    };
    let type = null;
    if (schema?.encoding === "protobuf") {
      type = protobufType(schema);
      entry.decoded = 0;
      entry.first_fields = null;
    }
    channels.set(channel.id, { entry, type });
  }

  let total = 0;
  for await (const message of reader.readMessages()) {
    const channel = channels.get(message.channelId);
    if (channel === undefined) {
      throw new Error(`message on unknown channel id ${message.channelId}`);
    }
    channel.entry.count += 1;
    total += 1;
    if (channel.type !== null) {
      let decoded;
      try {
        decoded = channel.type.decode(message.data);
      } catch (error) {
        throw new Error(
          `cannot decode message ${channel.entry.count} on ${channel.entry.topic} ` +
            `(log time ${message.logTime}) as ${channel.entry.schema}: ${error.message}`,
        );
      }
      if (channel.entry.decoded === 0) {
        channel.entry.first_fields = Object.keys(channel.type.toObject(decoded)).sort();
      }
      channel.entry.decoded += 1;
    }
  }

  const attachments = [];
  for await (const attachment of reader.readAttachments()) {
    attachments.push(attachment.name);
  }
  const metadata = {};
  for await (const record of reader.readMetadata()) {
    metadata[record.name] = Object.fromEntries(record.metadata);
  }

  const byTopic = (a, b) => (a.topic < b.topic ? -1 : a.topic > b.topic ? 1 : 0);
  return {
    profile: reader.header.profile,
    library: reader.header.library,
    channels: [...channels.values()].map((channel) => channel.entry).sort(byTopic),
    messages: total,
    compression: [...compressions].sort(),
    attachments,
    metadata,
    statistics_message_count:
      reader.statistics === undefined ? null : Number(reader.statistics.messageCount),
  };
}

async function main(path) {
  const handle = await open(path, "r");
  try {
    const reader = await McapIndexedReader.Initialize({
      readable: fileReadable(handle),
      decompressHandlers: {
        zstd: (data, size) => zstdDecompress(data, new Uint8Array(Number(size))),
      },
    });
    process.stdout.write(`${JSON.stringify(await summarize(reader))}\n`);
  } finally {
    await handle.close();
  }
}

if (process.argv.length !== 3) {
  process.stderr.write("usage: node read_mcap.mjs FILE.mcap\n");
  process.exit(2);
}
main(process.argv[2]).catch((error) => {
  process.stderr.write(`read_mcap.mjs: ${process.argv[2]}: ${error.message}\n`);
  process.exit(1);
});
