// Connect to a Foxglove WebSocket server with Foxglove's own client library
// (@foxglove/ws-protocol, as the Foxglove app does), subscribe to every channel it
// advertises, and print one JSON line: the server's info, its channels, how many messages
// came on each, and the first message of each (base64), for the Python test to decode.
//
//   node check_server.mjs PORT MESSAGES TIMEOUT_S [TOPIC ...]
//
// Exits 0 once each TOPIC (default: every channel advertised) has sent MESSAGES messages,
// 1 on a timeout (the JSON still printed), 2 on a connection error.
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

const [port, wanted = "5", timeoutS = "20", ...topicsWanted] = process.argv.slice(2);
const want = Number(wanted);
const url = `ws://127.0.0.1:${port}`;
// The Foxglove SDK's servers speak "foxglove.sdk.v1" (the same messages as the client
// library's "foxglove.websocket.v1", which older servers speak): offer both, as the app does.
const client = new FoxgloveClient({
  ws: new WebSocket(url, ["foxglove.sdk.v1", FoxgloveClient.SUPPORTED_SUBPROTOCOL]),
});
const result = { url, serverInfo: null, channels: {}, counts: {}, first: {}, errors: [] };
const bySubscription = new Map();

function finish(code) {
  clearTimeout(timer);
  console.log(JSON.stringify(result));
  client.close();
  process.exit(code);
}

function done() {
  const topics = topicsWanted.length ? topicsWanted : Object.keys(result.channels);
  return topics.length > 0 && topics.every((t) => (result.counts[t] ?? 0) >= want);
}

const timer = setTimeout(() => finish(1), Number(timeoutS) * 1000);
client.on("error", (error) => {
  result.errors.push(String(error?.message ?? error));
  finish(2);
});
client.on("serverInfo", (info) => {
  result.serverInfo = { name: info.name, capabilities: info.capabilities };
});
client.on("advertise", (channels) => {
  for (const channel of channels) {
    result.channels[channel.topic] = {
      encoding: channel.encoding,
      schemaName: channel.schemaName,
      schemaEncoding: channel.schemaEncoding ?? null,
    };
    bySubscription.set(client.subscribe(channel.id), channel.topic);
  }
});
client.on("message", ({ subscriptionId, data }) => {
  const topic = bySubscription.get(subscriptionId);
  result.counts[topic] = (result.counts[topic] ?? 0) + 1;
  if (!(topic in result.first)) {
    const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
    result.first[topic] = Buffer.from(bytes).toString("base64");
  }
  if (done()) finish(0);
});
