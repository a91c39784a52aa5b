// A stock Foxglove WebSocket client (@foxglove/ws-protocol over ws), as a Foxglove app
// connects: it reads the server's channel advertisements, subscribes to the topics asked
// for, decodes every message with its channel's encoding and JSON schema, and counts the
// messages of each topic over a wall-clock window.
//
//   node foxglove_client.mjs ws://127.0.0.1:8765 WARMUP_S WINDOW_S TOPIC[,TOPIC...]
//
// The window opens WARMUP_S after the first message of a subscribed topic. Prints one JSON
// object: the advertised channels (topic, encoding, schemaName,
// schemaEncoding), per subscribed topic the messages counted in the window and the last
// decoded message, and every decoding or schema error. Exits 0 if it connected and the
// window ran, 1 otherwise.

import wsProtocol from "@foxglove/ws-protocol";
import { WebSocket } from "ws";

// A CommonJS package: its named exports are on the default export.
const { FoxgloveClient } = wsProtocol;

const [url, warmupArg, windowArg, topicsArg] = process.argv.slice(2);
if (!url || !windowArg || !topicsArg) {
  console.error("usage: node foxglove_client.mjs URL WARMUP_S WINDOW_S TOPIC[,TOPIC...]");
  process.exit(2);
}
const warmupS = Number(warmupArg);
const windowS = Number(windowArg);
const wanted = new Set(topicsArg.split(","));

const channels = new Map(); // id -> channel
const subscriptions = new Map(); // subscription id -> channel
const counts = {};
const last = {};
const errors = [];
let windowStart = null;
let windowEnd = null;
let connected = false;

// A small JSON schema check: types, required keys, fixed array lengths, recursively.
function check(schema, value, path) {
  if (!schema || typeof schema !== "object") return;
  const t = schema.type;
  if (t === "object") {
    if (typeof value !== "object" || value === null || Array.isArray(value)) {
      throw new Error(`${path}: expected an object`);
    }
    for (const key of schema.required ?? []) {
      if (!(key in value)) throw new Error(`${path}.${key}: missing`);
    }
    for (const [key, sub] of Object.entries(schema.properties ?? {})) {
      if (key in value) check(sub, value[key], `${path}.${key}`);
    }
  } else if (t === "array") {
    if (!Array.isArray(value)) throw new Error(`${path}: expected an array`);
    if (schema.minItems !== undefined && value.length < schema.minItems) throw new Error(`${path}: too short`);
    if (schema.maxItems !== undefined && value.length > schema.maxItems) throw new Error(`${path}: too long`);
    value.forEach((v, i) => check(schema.items, v, `${path}[${i}]`));
  } else if (t === "number") {
    if (typeof value !== "number") throw new Error(`${path}: expected a number`);
  } else if (t === "integer") {
    if (!Number.isInteger(value)) throw new Error(`${path}: expected an integer`);
  } else if (t === "string") {
    if (typeof value !== "string") throw new Error(`${path}: expected a string`);
  } else if (t === "boolean") {
    if (typeof value !== "boolean") throw new Error(`${path}: expected a boolean`);
  }
}

// The Foxglove SDK's server (0.30) negotiates `foxglove.sdk.v1`, the v1 protocol under its
// new name (the same messages as `foxglove.websocket.v1`; Foxglove's apps offer both); the
// stock client speaks it as it is and leaves the negotiation to the WebSocket handshake
// (ws-protocol 0.7.5 dropped its own subprotocol check), so it offers both names.
const ws = new WebSocket(url, ["foxglove.sdk.v1", FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const decoder = new TextDecoder();

client.on("open", () => {
  connected = true;
});
// The window opens WARMUP_S after the first message of a subscribed topic (the session's
// processes may still be starting when the client connects).
function openWindow(now) {
  windowStart = now + warmupS * 1000;
  windowEnd = windowStart + windowS * 1000;
  setTimeout(finish, windowEnd - now + 50);
}
client.on("error", (e) => {
  errors.push(`connection: ${e?.message ?? e}`);
});
// The server went away (the session ended): report what came.
client.on("close", () => finish());
client.on("advertise", (list) => {
  for (const ch of list) {
    let schema = null;
    try {
      schema = ch.schemaEncoding === "jsonschema" ? JSON.parse(ch.schema) : null;
    } catch (e) {
      errors.push(`${ch.topic}: schema is not JSON: ${e.message}`);
    }
    channels.set(ch.id, { ...ch, parsed: schema });
    if (wanted.has(ch.topic)) {
      const sub = client.subscribe(ch.id);
      subscriptions.set(sub, channels.get(ch.id));
      counts[ch.topic] = 0;
    }
  }
});
client.on("message", ({ subscriptionId, data }) => {
  const ch = subscriptions.get(subscriptionId);
  if (!ch) return;
  const now = Date.now();
  let value;
  try {
    if (ch.encoding !== "json") throw new Error(`encoding ${ch.encoding}, not json`);
    value = JSON.parse(decoder.decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength)));
    check(ch.parsed, value, ch.topic);
  } catch (e) {
    if (errors.length < 50) errors.push(`${ch.topic}: ${e.message}`);
    return;
  }
  last[ch.topic] = value;
  if (windowStart === null) openWindow(now);
  if (windowStart !== null && now >= windowStart && now < windowEnd) counts[ch.topic] += 1;
});

let finished = false;
function finish() {
  if (finished) return;
  finished = true;
  const out = {
    connected,
    window_s: windowS,
    channels: [...channels.values()].map(({ topic, encoding, schemaName, schemaEncoding }) => ({
      topic,
      encoding,
      schemaName,
      schemaEncoding,
    })),
    counts,
    last,
    errors,
  };
  process.stdout.write(JSON.stringify(out) + "\n", () => {
    client.close();
    process.exit(connected && windowStart !== null ? 0 : 1);
  });
}

// Never hang: the connection, the first message and the window are bounded.
setTimeout(() => {
  if (!connected) {
    errors.push("no connection within 20 s");
    finish();
  }
}, 20000);
setTimeout(() => {
  if (windowStart === null) {
    errors.push("no message within 60 s");
    finish();
  }
}, 60000);
