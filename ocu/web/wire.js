// Operator commands as the vehicle checks them (docs/security.md; docs/wire.md): the wire
// datagram (36-byte header, payload, CRC-32C) with the authenticated flag, then key id, counter
// and HMAC-SHA-256 over every byte before the MAC. msg::OperatorCommand is the payload (type id
// 170, 120 bytes). The page computes the MAC with @noble/hashes (served by traverse-ocu: plain
// http has no WebCrypto); the node tests import this same file with node's crypto, so the page's
// encoder is what they test. No DOM here.

export const WIRE_MAGIC = 0x31565254; // "TRV1"
export const WIRE_VERSION = 1;
export const WIRE_HEADER_SIZE = 36;
export const WIRE_FLAG_AUTHENTICATED = 0x0001;
export const TRAILER_SIZE = 44; // key_id u32, counter u64, mac[32]
export const OPERATOR_COMMAND_TYPE_ID = 170;
export const OPERATOR_COMMAND_SIZE = 120;

// OperatorVerb (contract section 3).
export const Verb = Object.freeze({
  take_control: 1,
  release_control: 2,
  heartbeat: 3,
  start: 4,
  set_goal: 5,
  pause: 6,
  resume: 7,
  stop: 8,
  estop: 9,
  release_estop: 10,
  behaviour_override: 11,
  write_buffer: 12,
});

// CRC-32C (Castagnoli, reflected 0x82F63B78), as firmware_like/rcs/crc32c.cpp.
const CRC_TABLE = (() => {
  const t = new Uint32Array(256);
  for (let i = 0; i < 256; i++) {
    let c = i;
    for (let k = 0; k < 8; k++) c = c & 1 ? (c >>> 1) ^ 0x82f63b78 : c >>> 1;
    t[i] = c >>> 0;
  }
  return t;
})();

export function crc32c(bytes, crc = 0) {
  let c = ~crc >>> 0;
  for (let i = 0; i < bytes.length; i++) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return ~c >>> 0;
}

function putAscii(view, offset, text, size) {
  // Zero-terminated, at most size - 1 characters; refused rather than cut.
  if (text.length > size - 1) throw new Error(`"${text}" is longer than ${size - 1} characters`);
  for (let i = 0; i < text.length; i++) {
    const c = text.charCodeAt(i);
    if (c < 0x20 || c > 0x7e) throw new Error(`"${text}" is not printable ASCII`);
    view.setUint8(offset + i, c);
  }
}

// The 120-byte msg::OperatorCommand for `command`: {operatorId, verb, easting, northing, zone,
// north, behaviour, channel, field, value}; absent fields are zero (behaviour: -1 automatic).
export function encodeOperatorCommand(command) {
  const bytes = new Uint8Array(OPERATOR_COMMAND_SIZE);
  const v = new DataView(bytes.buffer);
  const verb = typeof command.verb === "string" ? Verb[command.verb] : command.verb;
  if (!Number.isInteger(verb)) throw new Error(`unknown verb ${command.verb}`);
  v.setUint32(0, command.operatorId >>> 0, true);
  v.setUint16(4, verb, true);
  v.setUint16(6, 0, true);
  v.setFloat64(8, Number(command.easting ?? 0), true);
  v.setFloat64(16, Number(command.northing ?? 0), true);
  v.setInt32(24, Number(command.zone ?? 0) | 0, true);
  v.setInt32(28, Number(command.north ?? 0) | 0, true);
  v.setInt32(32, Number(command.behaviour ?? -1) | 0, true);
  v.setInt32(36, 0, true);
  putAscii(v, 40, command.channel ?? "", 40);
  putAscii(v, 80, command.field ?? "", 32);
  v.setFloat64(112, Number(command.value ?? 0), true);
  return bytes;
}

// The whole authenticated datagram. `hmac(key, data)` returns the 32-byte HMAC-SHA-256;
// `counter` is a BigInt (or a safe integer); `timestampNs` a BigInt (the sender's clock).
export function encodeAuthenticatedDatagram({ payload, typeId, channelId = 0, sequence, timestampNs, keyId, counter, key, hmac }) {
  const total = WIRE_HEADER_SIZE + payload.length + TRAILER_SIZE;
  const bytes = new Uint8Array(total);
  const v = new DataView(bytes.buffer);
  v.setUint32(0, WIRE_MAGIC, true);
  v.setUint16(4, WIRE_VERSION, true);
  v.setUint16(6, typeId, true);
  v.setUint16(8, channelId, true);
  v.setUint16(10, WIRE_FLAG_AUTHENTICATED, true);
  v.setBigUint64(12, BigInt(sequence), true);
  v.setBigInt64(20, BigInt(timestampNs), true);
  v.setUint32(28, payload.length, true);
  bytes.set(payload, WIRE_HEADER_SIZE);
  // The CRC reads its own field as four zeros (docs/wire.md).
  let crc = crc32c(bytes.subarray(0, 32));
  crc = crc32c(new Uint8Array(4), crc);
  crc = crc32c(payload, crc);
  v.setUint32(32, crc, true);
  const t = WIRE_HEADER_SIZE + payload.length;
  v.setUint32(t, keyId >>> 0, true);
  v.setBigUint64(t + 4, BigInt(counter), true);
  const mac = hmac(key, bytes.subarray(0, t + 12));
  if (!(mac instanceof Uint8Array) || mac.length !== 32) throw new Error("HMAC-SHA-256 must give 32 bytes");
  bytes.set(mac, t + 12);
  return bytes;
}

export function encodeCommandDatagram(command, { keyId, counter, key, hmac, timestampNs = 0n }) {
  return encodeAuthenticatedDatagram({
    payload: encodeOperatorCommand(command),
    typeId: OPERATOR_COMMAND_TYPE_ID,
    sequence: counter,
    timestampNs,
    keyId,
    counter,
    key,
    hmac,
  });
}

// The key file's text (contract section 2) -> {keyId, key: Uint8Array(32)}; throws on a bad file.
export function parseKeyFile(text) {
  const id = /^\s*key_id\s*=\s*(\d+)\s*(#.*)?$/m.exec(text);
  const key = /^\s*key\s*=\s*"([0-9a-f]{64})"\s*(#.*)?$/m.exec(text);
  if (!id || !key) throw new Error('not a key file: needs key_id = N and key = "<64 hex digits>"');
  const keyId = Number(id[1]);
  if (!Number.isSafeInteger(keyId) || keyId < 1 || keyId > 0xffffffff) throw new Error("key_id must be 1..4294967295");
  return { keyId, key: hexToBytes(key[1]) };
}

export function hexToBytes(hex) {
  const out = new Uint8Array(hex.length / 2);
  for (let i = 0; i < out.length; i++) out[i] = parseInt(hex.substr(2 * i, 2), 16);
  return out;
}

export function bytesToHex(bytes) {
  return Array.from(bytes, (b) => b.toString(16).padStart(2, "0")).join("");
}

// The next counter to send (contract section 1): above both our own last and the vehicle's
// high-water mark, so a fresh page or a second one catches up.
export function nextCounter(ownLast, vehicleLast) {
  const a = BigInt(ownLast ?? 0);
  const b = BigInt(vehicleLast ?? 0);
  return (a > b ? a : b) + 1n;
}

// The viewer token a station that needs the key for viewing checks (ocu/server.cpp).
export function viewToken(key, hmac) {
  return bytesToHex(hmac(key, new TextEncoder().encode("traverse-ocu view")));
}
