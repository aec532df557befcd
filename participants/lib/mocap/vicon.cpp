#include "participants/lib/mocap/vicon.hpp"

#include "participants/lib/mocap/byte_io.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace vlrr::mocap {

ParseResult<ViconFrame> parse_vicon(const std::uint8_t* data, std::size_t size) {
  if (size > kViconMaxDatagram) {
    return make_parse_error(ParseReason::kOversized, "datagram", kViconMaxDatagram,
                            "datagram is " + std::to_string(size) + " bytes, a Vicon UDP datagram is at most " +
                                std::to_string(kViconMaxDatagram));
  }
  detail::ByteReader r(data, size);
  ViconFrame frame;
  std::uint8_t count = 0;
  r.u32(frame.frame_number, "frame_number");
  r.u8(count, "item_count");
  if (r.failed()) return *r.error();

  const std::size_t need = static_cast<std::size_t>(count) * (kViconItemHeaderSize + kViconItemPayload);
  if (need > r.remaining()) {
    // More items than any datagram holds is corrupt; fewer bytes than announced is a cut.
    return make_parse_error(count > kViconMaxItems ? ParseReason::kBadCount : ParseReason::kTruncated, "item_count", 4,
                            std::to_string(count) + " items need " + std::to_string(need) + " bytes, datagram has " +
                                std::to_string(r.remaining()) + " after the header");
  }
  frame.items.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    ViconItem& item = frame.items[i];
    r.enter(0, "items", static_cast<long>(i));
    std::uint16_t item_size = 0;
    r.u8(item.item_id, "item_id");
    const std::size_t size_at = r.offset();
    if (!r.u16(item_size, "item_size")) break;
    if (item_size != kViconItemPayload) {
      r.fail(ParseReason::kBadItemSize, "item_size", size_at,
             "expected " + std::to_string(kViconItemPayload) + ", got " + std::to_string(item_size));
      break;
    }
    std::string raw;
    r.bytes(kViconNameSize, raw, "name");
    const std::size_t nul = raw.find('\0');
    item.name = nul == std::string::npos ? raw : raw.substr(0, nul);
    static const char* const kT[3] = {"translation_x_mm", "translation_y_mm", "translation_z_mm"};
    static const char* const kR[3] = {"rotation_x_rad", "rotation_y_rad", "rotation_z_rad"};
    for (int k = 0; k < 3; ++k) r.f64(item.translation_mm[k], kT[k]);
    for (int k = 0; k < 3; ++k) r.f64(item.rotation_rad[k], kR[k]);
    if (r.failed()) break;
  }
  if (r.failed()) return *r.error();
  frame.padding_bytes = r.remaining();
  return frame;
}

const ViconItem* find_vicon_item(const ViconFrame& frame, const std::string& name) {
  for (const auto& item : frame.items)
    if (item.name == name) return &item;
  return nullptr;
}

BodyPose to_body_pose(const ViconItem& item, EulerConvention c) {
  BodyPose pose;
  pose.name = item.name;
  pose.id = item.item_id;
  bool finite = true, all_zero = true;
  for (int k = 0; k < 3; ++k) {
    finite = finite && std::isfinite(item.translation_mm[k]) && std::isfinite(item.rotation_rad[k]);
    all_zero = all_zero && item.translation_mm[k] == 0.0 && item.rotation_rad[k] == 0.0;
  }
  pose.seen = finite && !all_zero;
  if (!pose.seen) return pose;
  pose.p_W = Eigen::Vector3d(item.translation_mm[0], item.translation_mm[1], item.translation_mm[2]) / 1000.0;
  pose.q_WB = euler_xyz_to_quaternion(
      Eigen::Vector3d(item.rotation_rad[0], item.rotation_rad[1], item.rotation_rad[2]), c);
  return pose;
}

std::vector<std::uint8_t> encode_vicon_frame(const ViconFrame& frame) {
  if (frame.items.size() > kViconMaxItems) {
    throw std::invalid_argument("encode_vicon: " + std::to_string(frame.items.size()) +
                                " items do not fit one datagram (at most " + std::to_string(kViconMaxItems) + ")");
  }
  detail::ByteWriter w;
  w.u32(frame.frame_number);
  w.u8(static_cast<std::uint8_t>(frame.items.size()));
  for (const auto& item : frame.items) {
    if (item.name.size() > kViconNameSize)
      throw std::invalid_argument("encode_vicon: object name '" + item.name + "' is longer than 24 bytes");
    w.u8(item.item_id);
    w.u16(kViconItemPayload);
    w.fixed_string(item.name, kViconNameSize);
    for (double v : item.translation_mm) w.f64(v);
    for (double v : item.rotation_rad) w.f64(v);
  }
  return std::move(w.buffer());
}

std::vector<std::uint8_t> encode_vicon(std::uint32_t frame_number, const std::vector<BodyPose>& bodies,
                                       EulerConvention c) {
  ViconFrame frame;
  frame.frame_number = frame_number;
  frame.items.reserve(bodies.size());
  for (const auto& b : bodies) {
    ViconItem item;
    item.item_id = 0;
    item.name = b.name;
    if (b.seen) {
      const Eigen::Vector3d t_mm = b.p_W * 1000.0;
      const Eigen::Vector3d r = quaternion_to_euler_xyz(b.q_WB, c);
      for (int k = 0; k < 3; ++k) {
        item.translation_mm[k] = t_mm[k] + 0.0;
        item.rotation_rad[k] = r[k] + 0.0;  // -0.0 -> +0.0: identical bytes for identical attitudes
      }
    }
    frame.items.push_back(std::move(item));
  }
  return encode_vicon_frame(frame);
}

}  // namespace vlrr::mocap
