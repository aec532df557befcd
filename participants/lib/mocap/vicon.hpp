// Vicon Tracker "UDP Object Stream": parser, encoder and conversion to world-frame poses.
//
// Input: one UDP datagram (default port 51001), little-endian, at most 1024 bytes:
//   offset 0  uint32  frame number
//   offset 4  uint8   item count N
//   then N items of 75 bytes each:
//     +0  uint8    item id (Vicon sends 0: bodies are keyed by name)
//     +1  uint16   item size: bytes that follow in this item, always 72
//     +3  char[24] object name, NUL-padded (24 characters with no NUL are taken whole)
//     +27 float64  translation x, y, z  [mm] Vicon world frame
//     +51 float64  rotation x, y, z     [rad] Euler XYZ (convention: see pose.hpp)
// Bytes after the last item are accepted as padding (Tracker pads datagrams to its
// configured buffer size) and reported in ViconFrame::padding_bytes.
//
// Rejected (ParseError, never an exception): fewer than 5 bytes, more than 1024 bytes,
// an item size other than 72, or items that run past the end. NaN values are not an
// error: they parse and convert to an occluded pose, as does an all-zero item.
//
// Output: ViconFrame (raw, in wire units) and, per selected body, a BodyPose in metres
// and a quaternion (to_body_pose). encode_vicon is the exact inverse, for the simulator.
#pragma once

#include "participants/lib/mocap/parse_result.hpp"
#include "participants/lib/mocap/pose.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace vlrr::mocap {

inline constexpr std::size_t kViconMaxDatagram = 1024;    // [bytes]
inline constexpr std::size_t kViconHeaderSize = 5;        // frame number + item count
inline constexpr std::size_t kViconItemHeaderSize = 3;    // id + size
inline constexpr std::uint16_t kViconItemPayload = 72;    // name + 6 doubles
inline constexpr std::size_t kViconNameSize = 24;
// The most items one datagram can carry: (1024 - 5) / 75 = 13.
inline constexpr std::size_t kViconMaxItems =
    (kViconMaxDatagram - kViconHeaderSize) / (kViconItemHeaderSize + kViconItemPayload);

struct ViconItem {
  std::uint8_t item_id = 0;
  std::string name;                                 // up to the first NUL, at most 24 characters
  std::array<double, 3> translation_mm{0, 0, 0};    // [mm] Vicon world frame
  std::array<double, 3> rotation_rad{0, 0, 0};      // [rad] Euler XYZ
};

struct ViconFrame {
  std::uint32_t frame_number = 0;
  std::vector<ViconItem> items;
  std::size_t padding_bytes = 0;  // bytes after the last item
};

ParseResult<ViconFrame> parse_vicon(const std::uint8_t* data, std::size_t size);

// The first item with that exact name, or nullptr.
const ViconItem* find_vicon_item(const ViconFrame& frame, const std::string& name);

// Wire units to the world frame: mm -> m, Euler -> quaternion. seen = false when any value
// is NaN/inf or all six are zero (Vicon's occluded object); p_W/q_WB are then zero/identity.
BodyPose to_body_pose(const ViconItem& item, EulerConvention c = EulerConvention::kIntrinsicXYZ);

// The datagram for a frame, exactly as parse_vicon reads it (no padding).
// Precondition (std::invalid_argument otherwise): at most kViconMaxItems items.
std::vector<std::uint8_t> encode_vicon_frame(const ViconFrame& frame);

// What the simulator emits: one item per body, m -> mm, q_WB -> Euler. A body with
// seen = false is written as all zeros (occluded). Names longer than 24 bytes are an
// error (std::invalid_argument), as are more than kViconMaxItems bodies.
std::vector<std::uint8_t> encode_vicon(std::uint32_t frame_number, const std::vector<BodyPose>& bodies,
                                       EulerConvention c = EulerConvention::kIntrinsicXYZ);

}  // namespace vlrr::mocap
