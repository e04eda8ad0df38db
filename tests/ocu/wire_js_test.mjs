// The page's command encoder (ocu/web/wire.js) against known answers: CRC-32C check values, the
// wire header of docs/wire.md's example, msg::OperatorCommand's offsets (contract section 3), the
// trailer and its MAC (node's crypto, and @noble/hashes as the page uses it), the key file.
import { test } from "node:test";
import assert from "node:assert/strict";
import { createHmac } from "node:crypto";
import * as wire from "../../ocu/web/wire.js";

const nodeHmac = (key, data) => new Uint8Array(createHmac("sha256", key).update(data).digest());
const hex = (s) => Uint8Array.from(s.replace(/\s+/g, "").match(/../g), (b) => parseInt(b, 16));

test("CRC-32C check values (RFC 3720 B.4, '123456789')", () => {
  assert.equal(wire.crc32c(new TextEncoder().encode("123456789")), 0xe3069283);
  assert.equal(wire.crc32c(new Uint8Array(32)), 0x8a9136aa);
  assert.equal(wire.crc32c(new Uint8Array(32).fill(0xff)), 0x62a8ab43);
  assert.equal(wire.crc32c(Uint8Array.from({ length: 32 }, (_, i) => i)), 0x46dd794e);
});

test("the header and CRC of docs/wire.md's example, with the authenticated flag", () => {
  // docs/wire.md: type 0x0165, channel 0x0304, sequence 0x0123456789ABCDEF, timestamp -2,
  // payload DE AD BE EF 01 02 03 04. Flags 1 changes the CRC, so only the rest is compared.
  const d = wire.encodeAuthenticatedDatagram({
    payload: hex("DEADBEEF01020304"), typeId: 0x0165, channelId: 0x0304, sequence: 0x0123456789abcdefn,
    timestampNs: -2n, keyId: 7, counter: 9n, key: new Uint8Array(32), hmac: nodeHmac,
  });
  assert.deepEqual(d.subarray(0, 10), hex("54525631 0100 6501 0403"));
  assert.deepEqual(d.subarray(10, 12), hex("0100"));
  assert.deepEqual(d.subarray(12, 32), hex("EFCDAB8967452301 FEFFFFFFFFFFFFFF 08000000"));
  const withCrcZero = d.slice(0, 44);
  withCrcZero.fill(0, 32, 36);
  const crc = wire.crc32c(withCrcZero);
  assert.equal(new DataView(d.buffer).getUint32(32, true), crc);
  assert.equal(d.length, 36 + 8 + 44);
  assert.deepEqual(d.subarray(44, 48), hex("07000000"));
  assert.deepEqual(d.subarray(48, 56), hex("0900000000000000"));
  assert.deepEqual(d.subarray(56), nodeHmac(new Uint8Array(32), d.subarray(0, 56)));
});

test("msg::OperatorCommand's layout", () => {
  const p = wire.encodeOperatorCommand({ operatorId: 0xa1b2c3d4, verb: "set_goal", easting: 500123.25, northing: 4400456.5, zone: 18, north: 1, behaviour: 3, channel: "follower.params", field: "speed_mps", value: 0.75 });
  const v = new DataView(p.buffer);
  assert.equal(p.length, 120);
  assert.equal(v.getUint32(0, true), 0xa1b2c3d4);
  assert.equal(v.getUint16(4, true), 5);
  assert.equal(v.getFloat64(8, true), 500123.25);
  assert.equal(v.getFloat64(16, true), 4400456.5);
  assert.equal(v.getInt32(24, true), 18);
  assert.equal(v.getInt32(28, true), 1);
  assert.equal(v.getInt32(32, true), 3);
  assert.equal(new TextDecoder().decode(p.subarray(40, 55)), "follower.params");
  assert.equal(p[55], 0);
  assert.equal(new TextDecoder().decode(p.subarray(80, 89)), "speed_mps");
  assert.equal(v.getFloat64(112, true), 0.75);
  assert.equal(v.getInt32(32 + 0, true), 3);
  assert.equal(new DataView(wire.encodeOperatorCommand({ operatorId: 1, verb: "estop" }).buffer).getInt32(32, true), -1);
  assert.throws(() => wire.encodeOperatorCommand({ operatorId: 1, verb: "launch" }));
  assert.throws(() => wire.encodeOperatorCommand({ operatorId: 1, verb: "write_buffer", channel: "x".repeat(40) }));
  assert.throws(() => wire.encodeOperatorCommand({ operatorId: 1, verb: "write_buffer", field: "caf\u00e9" }));
});

test("a command datagram: type 170, sequence = counter, MAC over everything before it", async () => {
  const key = Uint8Array.from({ length: 32 }, (_, i) => i);
  const d = wire.encodeCommandDatagram({ operatorId: 5, verb: "estop" }, { keyId: 2, counter: 1234567890123456789n, key, hmac: nodeHmac, timestampNs: 42n });
  const v = new DataView(d.buffer);
  assert.equal(d.length, 36 + 120 + 44);
  assert.equal(v.getUint16(6, true), 170);
  assert.equal(v.getUint16(10, true), wire.WIRE_FLAG_AUTHENTICATED);
  assert.equal(v.getBigUint64(12, true), 1234567890123456789n);
  assert.equal(v.getUint32(28, true), 120);
  assert.equal(v.getUint32(156, true), 2);
  assert.equal(v.getBigUint64(160, true), 1234567890123456789n);
  // The page's MAC library (the very files traverse-ocu serves it) gives node's MAC.
  const noble = new URL("../../ocu/node_modules/@noble/hashes/esm/", import.meta.url);
  const { hmac } = await import(new URL("hmac.js", noble));
  const { sha256 } = await import(new URL("sha2.js", noble));
  assert.deepEqual(d.subarray(168), hmac(sha256, key, d.subarray(0, 168)));
  assert.deepEqual(d.subarray(168), nodeHmac(key, d.subarray(0, 168)));
});

test("counters, key files and the view token", () => {
  assert.equal(wire.nextCounter(5n, 9n), 10n);
  assert.equal(wire.nextCounter(12n, 9n), 13n);
  assert.equal(wire.nextCounter(undefined, "18446744073709551614"), 18446744073709551615n);
  const k = wire.parseKeyFile(`# Traverse operator key\nkey_id = 7\nkey = "${"0b".repeat(32)}"\n`);
  assert.equal(k.keyId, 7);
  assert.deepEqual(k.key, new Uint8Array(32).fill(0x0b));
  assert.throws(() => wire.parseKeyFile('key_id = 7\nkey = "abc"\n'));
  assert.throws(() => wire.parseKeyFile(`key_id = 0\nkey = "${"0b".repeat(32)}"\n`));
  // The same token ocu/server.cpp checks (tests/ocu/operator_key_test.cpp has the C++ side).
  assert.equal(wire.viewToken(k.key, nodeHmac), "59b9977b2393c9cf432808de269c8060e446e9342aa118246096db9f50433d4a");
});
