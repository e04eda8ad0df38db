// A JSON Schema check for the subset the operator station advertises (msg::json_schema and the
// well-known Foxglove schemas of ocu/well_known.cpp): type, properties (every listed property
// must be present: the station writes every field), items, minItems/maxItems, maxLength,
// minimum/maximum, oneOf of consts, contentEncoding base64. Returns a list of problems, empty
// when the value fits. A null where a number is expected is allowed and counted: JSON cannot
// spell NaN or infinity, and the encoder writes null for them (firmware_like/msg/json_value.hpp).

const BASE64 = /^(?:[A-Za-z0-9+/]{4})*(?:[A-Za-z0-9+/]{2}==|[A-Za-z0-9+/]{3}=)?$/;

export function checkSchema(value, schema, path = "$", stats = { nullNumbers: 0 }, problems = []) {
  if (problems.length > 20) return problems;
  if (schema.oneOf) {
    const consts = schema.oneOf.filter((s) => "const" in s).map((s) => s.const);
    if (consts.length === schema.oneOf.length && !consts.includes(value)) {
      problems.push(`${path}: ${JSON.stringify(value)} is none of ${consts.join(", ")}`);
    }
    return problems;
  }
  switch (schema.type) {
    case "object": {
      if (value === null || typeof value !== "object" || Array.isArray(value)) {
        problems.push(`${path}: expected an object`);
        return problems;
      }
      for (const [key, sub] of Object.entries(schema.properties ?? {})) {
        if (!(key in value)) problems.push(`${path}.${key}: missing`);
        else checkSchema(value[key], sub, `${path}.${key}`, stats, problems);
      }
      return problems;
    }
    case "array": {
      if (!Array.isArray(value)) {
        problems.push(`${path}: expected an array`);
        return problems;
      }
      if (schema.minItems !== undefined && value.length < schema.minItems) problems.push(`${path}: ${value.length} items < ${schema.minItems}`);
      if (schema.maxItems !== undefined && value.length > schema.maxItems) problems.push(`${path}: ${value.length} items > ${schema.maxItems}`);
      if (schema.items) {
        // Every item of a large array of scalars, but only the first few objects (speed).
        const scalar = schema.items.type !== "object";
        const n = scalar ? value.length : Math.min(value.length, 4);
        for (let i = 0; i < n; i++) checkSchema(value[i], schema.items, `${path}[${i}]`, stats, problems);
      }
      return problems;
    }
    case "string":
      if (typeof value !== "string") problems.push(`${path}: expected a string`);
      else {
        if (schema.maxLength !== undefined && value.length > schema.maxLength) problems.push(`${path}: longer than ${schema.maxLength}`);
        if (schema.contentEncoding === "base64" && !BASE64.test(value)) problems.push(`${path}: not base64`);
      }
      return problems;
    case "integer":
      if (!Number.isInteger(value)) problems.push(`${path}: expected an integer, got ${JSON.stringify(value)}`);
      else checkRange(value, schema, path, problems);
      return problems;
    case "number":
      if (value === null) stats.nullNumbers++;
      else if (typeof value !== "number") problems.push(`${path}: expected a number`);
      else checkRange(value, schema, path, problems);
      return problems;
    case "boolean":
      if (typeof value !== "boolean") problems.push(`${path}: expected a boolean`);
      return problems;
    default:
      return problems;
  }
}

function checkRange(value, schema, path, problems) {
  if (schema.minimum !== undefined && value < schema.minimum) problems.push(`${path}: ${value} < ${schema.minimum}`);
  if (schema.maximum !== undefined && value > schema.maximum) problems.push(`${path}: ${value} > ${schema.maximum}`);
}
