// Decoded ROS 2 messages as plain JSON values, for comparing with what the stack published:
// bigints as strings, typed arrays as arrays, and builtin_interfaces/Time's `nsec` (Foxglove's
// name) as `nanosec` (idl/'s and ROS 2's).
export function normalise(v) {
  if (typeof v === "bigint") return v.toString();
  if (ArrayBuffer.isView(v)) return Array.from(v, normalise);
  if (Array.isArray(v)) return v.map(normalise);
  if (v && typeof v === "object") {
    const o = {};
    for (const [k, x] of Object.entries(v)) o[k === "nsec" ? "nanosec" : k] = normalise(x);
    return o;
  }
  return v;
}
