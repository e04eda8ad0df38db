// A decoder of the recorder's "traverse.struct" encoding from the schema text alone
// (docs/recording.md): the schema's first line is "struct NAME SIZE", then one line per field,
// "  OFFSET TYPE[COUNT] NAME ...", then each nested struct the same way. A message is the
// struct's little-endian bytes with its trailing zeros left out.

const kScalarBytes = { u8: 1, i8: 1, u16: 2, i16: 2, u32: 4, i32: 4, u64: 8, i64: 8, f32: 4, f64: 8, bool: 1, char: 1 };

export function parseSchema(text) {
  const structs = new Map();
  let current = null;
  let root = null;
  for (const line of text.split("\n")) {
    if (line.startsWith("struct ")) {
      const [, name, size] = line.split(" ");
      current = { name, size: Number(size), fields: [] };
      structs.set(name, current);
      root ??= current;
      continue;
    }
    if (line.trim() === "") continue;
    const m = /^\s+(\d+) (\w+)(?:\[(\d+)\])? (\w+)/.exec(line);
    if (!m || !current) throw new Error(`schema line not understood: ${line}`);
    current.fields.push({ offset: Number(m[1]), type: m[2], count: m[3] ? Number(m[3]) : 1, name: m[4] });
  }
  if (!root) throw new Error("schema without a struct line");
  for (const s of structs.values())
    for (const f of s.fields)
      if (!(f.type in kScalarBytes) && !structs.has(f.type)) throw new Error(`unknown type ${f.type} in ${s.name}`);
  return { root, structs };
}

function scalar(type, view, at) {
  switch (type) {
    case "u8": return view.getUint8(at);
    case "i8": return view.getInt8(at);
    case "u16": return view.getUint16(at, true);
    case "i16": return view.getInt16(at, true);
    case "u32": return view.getUint32(at, true);
    case "i32": return view.getInt32(at, true);
    case "u64": return view.getBigUint64(at, true);
    case "i64": return view.getBigInt64(at, true);
    case "f32": return view.getFloat32(at, true);
    case "f64": return view.getFloat64(at, true);
    case "bool": return view.getUint8(at) !== 0;
  }
  throw new Error(`not a scalar: ${type}`);
}

// Arrays of nested structs longer than maxStructElements are decoded only that far (a
// LabelledPoints message holds 16384 points): the rest are still checked to lie inside the struct.
function decodeStruct(schema, s, view, base, maxStructElements) {
  const out = {};
  for (const f of s.fields) {
    const at = base + f.offset;
    if (f.type === "char") {
      let text = "";
      for (let i = 0; i < f.count - 1; ++i) {
        const c = view.getUint8(at + i);
        if (c === 0) break;
        text += String.fromCharCode(c);
      }
      out[f.name] = text;
    } else if (f.type in kScalarBytes) {
      const size = kScalarBytes[f.type];
      if (at + size * f.count > view.byteLength) throw new Error(`${s.name}.${f.name} outside the struct`);
      if (f.count === 1) out[f.name] = scalar(f.type, view, at);
      else if (f.type === "u8") out[f.name] = new Uint8Array(view.buffer, view.byteOffset + at, f.count);
      else out[f.name] = Array.from({ length: f.count }, (_, i) => scalar(f.type, view, at + i * size));
    } else {
      const nested = schema.structs.get(f.type);
      if (at + nested.size * f.count > view.byteLength) throw new Error(`${s.name}.${f.name} outside the struct`);
      const n = Math.min(f.count, maxStructElements);
      const items = Array.from({ length: n }, (_, i) => decodeStruct(schema, nested, view, at + i * nested.size, maxStructElements));
      out[f.name] = f.count === 1 ? items[0] : items;
    }
  }
  return out;
}

// `bytes`: a message as recorded (Uint8Array). Throws when it is longer than the struct.
export function decode(schema, bytes, maxStructElements = 256) {
  if (bytes.length > schema.root.size) throw new Error(`${bytes.length} bytes for a ${schema.root.size}-byte ${schema.root.name}`);
  const full = new Uint8Array(schema.root.size);
  full.set(bytes);
  return decodeStruct(schema, schema.root, new DataView(full.buffer), 0, maxStructElements);
}
