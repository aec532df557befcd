#include "participants/lib/mocap/natnet.hpp"

#include "participants/lib/mocap/byte_io.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace vlrr::mocap {
namespace {

using detail::ByteReader;
using detail::ByteWriter;

constexpr std::size_t kMaxNameLength = 255;        // NatNet MAX_NAMELENGTH is 256 with the NUL
constexpr std::size_t kMarkerSize = 12;            // 3 float32
constexpr std::size_t kLabeledMarkerSize = 26;     // id, 3 float32, size, int16 flags, residual

// Reads a section count (and, from 4.1, its byte count). A count must be >= 0 and
// count * min_item_bytes must fit in what is left (or in the byte count, when there is one).
bool read_section_header(ByteReader& r, const NatNetVersion& v, const char* section, std::size_t min_item_bytes,
                         std::int32_t& count, std::size_t& bytes) {
  r.enter(0, section, -1);
  const std::size_t count_at = r.offset();
  if (!r.i32(count, "count")) return false;
  if (count < 0) {
    r.fail(ParseReason::kBadCount, "count", count_at, "negative count " + std::to_string(count));
    return false;
  }
  bytes = r.remaining();
  if (v.has_section_sizes()) {
    const std::size_t bytes_at = r.offset();
    std::int32_t n = 0;
    if (!r.i32(n, "byte_count")) return false;
    if (n < 0 || static_cast<std::size_t>(n) > r.remaining()) {
      r.fail(n < 0 ? ParseReason::kBadLength : ParseReason::kTruncated, "byte_count", bytes_at,
             "section claims " + std::to_string(n) + " bytes, datagram has " + std::to_string(r.remaining()) +
                 " left");
      return false;
    }
    bytes = static_cast<std::size_t>(n);
  }
  const std::uint64_t need = static_cast<std::uint64_t>(count) * min_item_bytes;
  if (need > bytes) {
    // A count no datagram could hold is corrupt; one that merely overruns this one is a cut.
    r.fail(need > kNatNetMaxDatagram ? ParseReason::kBadCount : ParseReason::kTruncated, "count", count_at,
           std::to_string(count) + " items need at least " + std::to_string(need) + " bytes, only " +
               std::to_string(bytes) + " available");
    return false;
  }
  return true;
}

// For sections of fixed-size items: from 4.1 the byte count must match exactly.
bool check_fixed_section(ByteReader& r, const NatNetVersion& v, std::int32_t count, std::size_t item_size,
                         std::size_t bytes, std::size_t at) {
  if (!v.has_section_sizes()) return true;
  const std::size_t want = static_cast<std::size_t>(count) * item_size;
  if (bytes != want) {
    r.fail(ParseReason::kBadItemSize, "byte_count", at,
           std::to_string(count) + " items of " + std::to_string(item_size) + " bytes are " + std::to_string(want) +
               " bytes, section says " + std::to_string(bytes));
    return false;
  }
  return true;
}

// Reads an int32 count of items of at least min_item_bytes each, inside a section being walked.
bool read_inner_count(ByteReader& r, const char* field, std::size_t min_item_bytes, std::int32_t& n) {
  const std::size_t at = r.offset();
  if (!r.i32(n, field)) return false;
  const std::uint64_t need = n < 0 ? 0 : static_cast<std::uint64_t>(n) * min_item_bytes;
  if (n < 0 || need > r.remaining()) {
    r.fail(n < 0 || need > kNatNetMaxDatagram ? ParseReason::kBadCount : ParseReason::kTruncated, field, at,
           "count " + std::to_string(n) + " does not fit in the " + std::to_string(r.remaining()) + " bytes left");
    return false;
  }
  return true;
}

bool skip_marker_sets(ByteReader& r, std::int32_t count) {
  std::string name;
  for (std::int32_t i = 0; i < count; ++i) {
    r.enter(1, "sets", i);
    std::int32_t n = 0;
    if (!r.cstring(kMaxNameLength, name, "name")) return false;
    if (!read_inner_count(r, "marker_count", kMarkerSize, n)) return false;
    if (!r.skip(static_cast<std::size_t>(n) * kMarkerSize, "markers")) return false;
  }
  return true;
}

bool skip_skeletons(ByteReader& r, std::int32_t count) {
  for (std::int32_t i = 0; i < count; ++i) {
    r.enter(1, "skeletons", i);
    std::int32_t id = 0, n = 0;
    if (!r.i32(id, "id")) return false;
    if (!read_inner_count(r, "bone_count", kNatNetRigidBodySize, n)) return false;
    if (!r.skip(static_cast<std::size_t>(n) * kNatNetRigidBodySize, "bones")) return false;
  }
  return true;
}

// Force plates and devices share one layout: id, channel count, per channel n + n float32.
bool skip_channel_items(ByteReader& r, std::int32_t count, const char* item) {
  for (std::int32_t i = 0; i < count; ++i) {
    r.enter(1, item, i);
    std::int32_t id = 0, channels = 0;
    if (!r.i32(id, "id")) return false;
    if (!read_inner_count(r, "channel_count", 4, channels)) return false;
    for (std::int32_t c = 0; c < channels; ++c) {
      std::int32_t n = 0;
      if (!read_inner_count(r, "sample_count", 4, n)) return false;
      if (!r.skip(static_cast<std::size_t>(n) * 4, "samples")) return false;
    }
  }
  return true;
}

bool read_rigid_body(ByteReader& r, NatNetRigidBody& b) {
  r.i32(b.id, "id");
  static const char* const kP[3] = {"x_m", "y_m", "z_m"};
  static const char* const kQ[4] = {"qx", "qy", "qz", "qw"};
  for (int k = 0; k < 3; ++k) r.f32(b.position_m[static_cast<std::size_t>(k)], kP[k]);
  for (int k = 0; k < 4; ++k) r.f32(b.quaternion_xyzw[static_cast<std::size_t>(k)], kQ[k]);
  r.f32(b.mean_error_m, "mean_error_m");
  r.i16(b.flags, "flags");
  return !r.failed();
}

bool read_trailer(ByteReader& r, const NatNetVersion& v, NatNetTrailer& t) {
  r.enter(0, "trailer", -1);
  r.u32(t.timecode, "timecode");
  r.u32(t.timecode_subframe, "timecode_subframe");
  r.f64(t.timestamp_s, "timestamp_s");
  r.u64(t.camera_mid_exposure_ticks, "camera_mid_exposure_ticks");
  r.u64(t.camera_data_received_ticks, "camera_data_received_ticks");
  r.u64(t.transmit_ticks, "transmit_ticks");
  if (v.has_section_sizes()) {
    r.u32(t.precision_timestamp_s, "precision_timestamp_s");
    r.u32(t.precision_timestamp_fraction, "precision_timestamp_fraction");
  }
  r.i16(t.flags, "flags");
  if (r.failed()) return false;
  if (r.remaining() >= 4) {
    std::int32_t eod = 0;
    r.i32(eod, "end_tag");
    t.has_end_tag = true;
  }
  return true;
}

}  // namespace

ParseResult<NatNetFrame> parse_natnet(const std::uint8_t* data, std::size_t size, NatNetVersion v) {
  if (!v.supported()) {
    return make_parse_error(ParseReason::kUnsupportedVersion, "version", 0,
                            "NatNet " + std::to_string(v.major) + "." + std::to_string(v.minor) +
                                " is not supported (3.0 .. 4.x)");
  }
  if (size > kNatNetMaxDatagram) {
    return make_parse_error(ParseReason::kOversized, "datagram", kNatNetMaxDatagram,
                            "datagram is " + std::to_string(size) + " bytes, a NatNet message is at most " +
                                std::to_string(kNatNetMaxDatagram));
  }
  ByteReader head(data, size);
  std::uint16_t id = 0, byte_count = 0;
  head.u16(id, "message_id");
  head.u16(byte_count, "byte_count");
  if (head.failed()) return *head.error();
  if (id != kNatNetFrameOfData) {
    return make_parse_error(ParseReason::kBadMessageId, "message_id", 0,
                            "expected 7 (frame of data), got " + std::to_string(id));
  }
  if (byte_count > head.remaining()) {
    return make_parse_error(ParseReason::kBadLength, "byte_count", 2,
                            "message claims " + std::to_string(byte_count) + " bytes, datagram has " +
                                std::to_string(head.remaining()) + " after the header");
  }
  // Read only the announced bytes; offsets in messages stay relative to the datagram start.
  ByteReader r(data, 4 + static_cast<std::size_t>(byte_count));
  r.skip(4, "header");
  NatNetFrame f;
  r.i32(f.frame_number, "frame_number");
  if (r.failed()) return *r.error();

  std::int32_t count = 0;
  std::size_t bytes = 0;
  // Marker sets: at least a NUL and a count per set.
  if (!read_section_header(r, v, "marker_sets", 5, count, bytes)) return *r.error();
  f.marker_sets = count;
  if (v.has_section_sizes() ? !r.skip(bytes, "sets") : !skip_marker_sets(r, count)) return *r.error();

  std::size_t at = r.offset();
  if (!read_section_header(r, v, "other_markers", kMarkerSize, count, bytes)) return *r.error();
  f.other_markers = count;
  if (!check_fixed_section(r, v, count, kMarkerSize, bytes, at + 4)) return *r.error();
  if (!r.skip(static_cast<std::size_t>(count) * kMarkerSize, "markers")) return *r.error();

  at = r.offset();
  if (!read_section_header(r, v, "rigid_bodies", kNatNetRigidBodySize, count, bytes)) return *r.error();
  if (!check_fixed_section(r, v, count, kNatNetRigidBodySize, bytes, at + 4)) return *r.error();
  f.rigid_bodies.resize(static_cast<std::size_t>(count));  // bounded: count * 38 <= bytes left
  for (std::int32_t i = 0; i < count; ++i) {
    r.enter(0, "rigid_bodies", i);
    if (!read_rigid_body(r, f.rigid_bodies[static_cast<std::size_t>(i)])) return *r.error();
  }

  if (!read_section_header(r, v, "skeletons", 8, count, bytes)) return *r.error();
  f.skeletons = count;
  if (v.has_section_sizes() ? !r.skip(bytes, "data") : !skip_skeletons(r, count)) return *r.error();

  if (v.has_section_sizes()) {
    if (!read_section_header(r, v, "assets", 8, count, bytes)) return *r.error();
    f.assets = count;
    if (!r.skip(bytes, "data")) return *r.error();
  }

  at = r.offset();
  if (!read_section_header(r, v, "labeled_markers", kLabeledMarkerSize, count, bytes)) return *r.error();
  f.labeled_markers = count;
  if (!check_fixed_section(r, v, count, kLabeledMarkerSize, bytes, at + 4)) return *r.error();
  if (!r.skip(static_cast<std::size_t>(count) * kLabeledMarkerSize, "markers")) return *r.error();

  if (!read_section_header(r, v, "force_plates", 8, count, bytes)) return *r.error();
  f.force_plates = count;
  if (v.has_section_sizes() ? !r.skip(bytes, "data") : !skip_channel_items(r, count, "plates"))
    return *r.error();

  if (!read_section_header(r, v, "devices", 8, count, bytes)) return *r.error();
  f.devices = count;
  if (v.has_section_sizes() ? !r.skip(bytes, "data") : !skip_channel_items(r, count, "devices"))
    return *r.error();

  if (r.remaining() > 0) {
    NatNetTrailer t;
    if (!read_trailer(r, v, t)) return *r.error();
    f.trailer = t;
  }
  return f;
}

const NatNetRigidBody* find_natnet_body(const NatNetFrame& frame, std::int32_t id) {
  for (const auto& b : frame.rigid_bodies)
    if (b.id == id) return &b;
  return nullptr;
}

BodyPose to_body_pose(const NatNetRigidBody& b) {
  BodyPose pose;
  pose.id = b.id;
  pose.mean_error_m = b.mean_error_m;
  const Eigen::Vector3d p(b.position_m[0], b.position_m[1], b.position_m[2]);
  // Eigen's (w, x, y, z) constructor from the wire's (x, y, z, w).
  Eigen::Quaterniond q(b.quaternion_xyzw[3], b.quaternion_xyzw[0], b.quaternion_xyzw[1], b.quaternion_xyzw[2]);
  const double norm = q.norm();
  const bool finite = p.allFinite() && q.coeffs().allFinite();
  const bool all_zero = p.isZero(0.0) && (q.vec().isZero(0.0) && (q.w() == 0.0 || q.w() == 1.0));
  pose.seen = b.tracking_valid() && finite && norm > 0.9 && norm < 1.1 && !all_zero;
  if (!pose.seen) return pose;
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  pose.p_W = p;
  pose.q_WB = q;
  return pose;
}

NatNetRigidBody to_natnet_body(const BodyPose& pose) {
  NatNetRigidBody b;
  b.id = pose.id;
  for (int k = 0; k < 3; ++k) b.position_m[static_cast<std::size_t>(k)] = static_cast<float>(pose.p_W[k]);
  b.quaternion_xyzw = {static_cast<float>(pose.q_WB.x()), static_cast<float>(pose.q_WB.y()),
                       static_cast<float>(pose.q_WB.z()), static_cast<float>(pose.q_WB.w())};
  b.mean_error_m = std::isfinite(pose.mean_error_m) ? static_cast<float>(pose.mean_error_m) : 0.0f;
  b.flags = pose.seen ? 0x01 : 0x00;
  return b;
}

namespace {

void write_rigid_body(ByteWriter& w, const NatNetRigidBody& b) {
  w.i32(b.id);
  for (float x : b.position_m) w.f32(x);
  for (float x : b.quaternion_xyzw) w.f32(x);
  w.f32(b.mean_error_m);
  w.i16(b.flags);
}

// Writes count and, from 4.1, a byte-count placeholder; returns where the placeholder is.
std::size_t begin_section(ByteWriter& w, const NatNetVersion& v, std::int32_t count) {
  w.i32(count);
  const std::size_t at = w.size();
  if (v.has_section_sizes()) w.i32(0);
  return at;
}
void end_section(ByteWriter& w, const NatNetVersion& v, std::size_t at) {
  if (v.has_section_sizes()) w.patch_u32(at, static_cast<std::uint32_t>(w.size() - at - 4));
}

}  // namespace

std::vector<std::uint8_t> encode_natnet(const NatNetFrame& frame, NatNetVersion v, const NatNetTestExtras& x) {
  if (!v.supported()) throw std::invalid_argument("encode_natnet: unsupported NatNet version");
  ByteWriter w;
  w.u16(kNatNetFrameOfData);
  w.u16(0);  // byte count, patched at the end
  w.i32(frame.frame_number);

  std::size_t s = begin_section(w, v, x.marker_sets);
  for (int i = 0; i < x.marker_sets; ++i) {
    w.cstring("set" + std::to_string(i));
    w.i32(2);
    for (int k = 0; k < 6; ++k) w.f32(0.1f * static_cast<float>(k + i));
  }
  end_section(w, v, s);

  s = begin_section(w, v, x.other_markers);
  for (int i = 0; i < 3 * x.other_markers; ++i) w.f32(0.01f * static_cast<float>(i));
  end_section(w, v, s);

  s = begin_section(w, v, static_cast<std::int32_t>(frame.rigid_bodies.size()));
  for (const auto& b : frame.rigid_bodies) write_rigid_body(w, b);
  end_section(w, v, s);

  s = begin_section(w, v, x.skeletons);
  for (int i = 0; i < x.skeletons; ++i) {
    w.i32(100 + i);
    w.i32(2);
    NatNetRigidBody bone;
    bone.id = ((100 + i) << 16) | 1;
    write_rigid_body(w, bone);
    bone.id += 1;
    write_rigid_body(w, bone);
  }
  end_section(w, v, s);

  if (v.has_section_sizes()) {
    s = begin_section(w, v, x.assets);
    for (int i = 0; i < x.assets; ++i) {
      w.i32(200 + i);
      w.i32(1);
      NatNetRigidBody rb;
      rb.id = 7;
      write_rigid_body(w, rb);
      w.i32(1);
      w.i32(9);
      for (int k = 0; k < 4; ++k) w.f32(0.5f);
      w.i16(0);
      w.f32(0.001f);
    }
    end_section(w, v, s);
  }

  s = begin_section(w, v, x.labeled_markers);
  for (int i = 0; i < x.labeled_markers; ++i) {
    w.i32(i);
    for (int k = 0; k < 4; ++k) w.f32(0.25f * static_cast<float>(k));
    w.i16(0x04);
    w.f32(0.0005f);
  }
  end_section(w, v, s);

  s = begin_section(w, v, x.force_plates);
  for (int i = 0; i < x.force_plates; ++i) {
    w.i32(i + 1);
    w.i32(2);
    for (int c = 0; c < 2; ++c) {
      w.i32(3);
      for (int k = 0; k < 3; ++k) w.f32(1.5f);
    }
  }
  end_section(w, v, s);

  s = begin_section(w, v, x.devices);
  for (int i = 0; i < x.devices; ++i) {
    w.i32(i + 1);
    w.i32(1);
    w.i32(2);
    w.f32(3.0f);
    w.f32(4.0f);
  }
  end_section(w, v, s);

  if (x.trailer) {
    const NatNetTrailer t = frame.trailer.value_or(NatNetTrailer{});
    w.u32(t.timecode);
    w.u32(t.timecode_subframe);
    w.f64(t.timestamp_s);
    w.u64(t.camera_mid_exposure_ticks);
    w.u64(t.camera_data_received_ticks);
    w.u64(t.transmit_ticks);
    if (v.has_section_sizes()) {
      w.u32(t.precision_timestamp_s);
      w.u32(t.precision_timestamp_fraction);
    }
    w.i16(t.flags);
    if (x.end_tag) w.i32(0);
  }
  if (w.size() - 4 > 0xFFFF) throw std::invalid_argument("encode_natnet: frame larger than 65535 bytes");
  w.patch_u16(2, static_cast<std::uint16_t>(w.size() - 4));
  return std::move(w.buffer());
}

}  // namespace vlrr::mocap
