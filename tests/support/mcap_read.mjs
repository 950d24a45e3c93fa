// Reads an MCAP file with @mcap/core, both ways (indexed, with CRC checks; and streamed
// record by record), and prints what it found as JSON: channels, schemas, message counts
// per topic, every message's data (as text) per topic, metadata and statistics.
// usage: node mcap_read.mjs MODULES_DIR FILE
import { createRequire } from "node:module";
import { open, readFile } from "node:fs/promises";

const [modules, file] = process.argv.slice(2);
const require = createRequire(modules + "/");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");

const handle = await open(file, "r");
const size = (await handle.stat()).size;
const readable = {
  size: async () => BigInt(size),
  read: async (offset, length) => {
    const buf = new Uint8Array(Number(length));
    await handle.read(buf, 0, Number(length), Number(offset));
    return buf;
  },
};
const reader = await McapIndexedReader.Initialize({ readable });
const decoder = new TextDecoder();
const out = { channels: [], messages: {}, data: {}, log_times: {}, metadata: [], statistics: null, streamed: {} };
for (const [id, ch] of reader.channelsById) {
  const schema = reader.schemasById.get(ch.schemaId);
  out.channels.push({
    id, topic: ch.topic, message_encoding: ch.messageEncoding, metadata: Object.fromEntries(ch.metadata),
    schema: schema ? { name: schema.name, encoding: schema.encoding, data: decoder.decode(schema.data) } : null,
  });
}
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const topic = reader.channelsById.get(m.channelId).topic;
  out.messages[topic] = (out.messages[topic] ?? 0) + 1;
  (out.data[topic] ??= []).push(decoder.decode(m.data));
  (out.log_times[topic] ??= []).push(m.logTime.toString());
}
for await (const md of reader.readMetadata()) out.metadata.push({ name: md.name, entries: Object.fromEntries(md.metadata) });
const s = reader.statistics;
if (s) out.statistics = { message_count: Number(s.messageCount), channel_count: s.channelCount, chunk_count: s.chunkCount };
await handle.close();

// The same file streamed from the first byte to the footer, CRCs checked.
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(new Uint8Array(await readFile(file)));
for (let r; (r = stream.nextRecord()); ) out.streamed[r.type] = (out.streamed[r.type] ?? 0) + 1;
out.stream_done = stream.done();
console.log(JSON.stringify(out));
