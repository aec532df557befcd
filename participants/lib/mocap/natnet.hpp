// OptiTrack NatNet 3.x / 4.x "frame of data" (message id 7): parser, test encoder, conversion.
//
// The stream carries no version: the caller passes the NatNet version the server reported
// (NatNetVersion{major, minor}); 3.0 .. 4.x are supported, anything else is rejected with
// kUnsupportedVersion. Little-endian throughout. Layout, as read from the NatNet SDK's
// direct-depacketization samples (PacketClient / NatNetClient.py of SDK 4.x):
//
//   uint16 message id (7)            uint16 byte count of everything after these 4 bytes
//   int32  frame number
//   section "marker sets":           int32 count [+ int32 bytes, 4.1+]; per set: NUL-terminated
//                                    name, int32 n, n * 3 float32                      SKIPPED
//   section "other markers":         int32 count [+ bytes]; count * 3 float32          SKIPPED
//   section "rigid bodies":          int32 count [+ bytes]; per body (38 bytes):       PARSED
//                                    int32 id, float32 x, y, z [m], float32 qx, qy, qz, qw,
//                                    float32 mean marker error [m], int16 flags (bit 0 = tracking valid)
//   section "skeletons":             int32 count [+ bytes]; per skeleton: int32 id, int32 n,
//                                    n * 38-byte rigid bodies (bones)                  SKIPPED
//   section "assets" (4.1+ only):    int32 count + int32 bytes                          SKIPPED
//   section "labeled markers":       int32 count [+ bytes]; count * 26 bytes            SKIPPED
//   section "force plates":          int32 count [+ bytes]; per plate: int32 id, int32 channels,
//                                    per channel int32 n + n float32                   SKIPPED
//   section "devices":               same layout as force plates                       SKIPPED
//   trailer (optional, see below):   uint32 timecode, uint32 timecode subframe,        PARSED
//                                    float64 timestamp [s], uint64 camera mid-exposure,
//                                    uint64 camera data received, uint64 transmit [host ticks],
//                                    [4.1+: uint32 precision timestamp s, uint32 fraction],
//                                    int16 frame flags (bit 0 recording, bit 1 models changed),
//                                    [int32 end-of-data tag, 0]
//
// With 4.1+ every section count is followed by its byte count, so skipped sections are
// jumped over by that count (and rigid bodies must be exactly count * 38 bytes). Before 4.1
// the skipped sections are walked field by field to reach the trailer. Skeleton bones are
// not returned as rigid bodies. NatNet < 3 (rigid bodies carrying marker lists) is not
// supported. The trailer is optional: a frame that ends right after the devices section
// parses with trailer = nullopt; a trailer cut short is kTruncated.
//
// Every count is checked against the bytes left before anything is skipped or allocated,
// so no input can make the parser allocate more than the datagram's size or loop longer
// than its length. Bytes after the announced byte count are ignored.
//
// World frame: positions are taken as they come, in metres, so Motive must stream Z-up
// (its "Up Axis" streaming setting) in the arena frame; quaternions are (x, y, z, w) on the
// wire and Eigen (w, x, y, z) in BodyPose.
#pragma once

#include "participants/lib/mocap/parse_result.hpp"
#include "participants/lib/mocap/pose.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace vlrr::mocap {

inline constexpr std::uint16_t kNatNetFrameOfData = 7;
inline constexpr std::size_t kNatNetRigidBodySize = 38;  // [bytes] on the wire, 3.0+
inline constexpr std::size_t kNatNetMaxDatagram = 4 + 65535;

struct NatNetVersion {
  int major = 4;
  int minor = 1;
  bool supported() const { return major == 3 || major == 4; }
  bool has_section_sizes() const { return (major == 4 && minor >= 1) || major > 4; }  // also assets, precision time
};

struct NatNetRigidBody {
  std::int32_t id = 0;
  std::array<float, 3> position_m{0, 0, 0};             // [m] Motive frame (stream Z-up)
  std::array<float, 4> quaternion_xyzw{0, 0, 0, 1};     // wire order x, y, z, w
  float mean_error_m = 0;                               // [m] mean marker error
  std::int16_t flags = 0;                               // bit 0: tracking valid
  bool tracking_valid() const { return (flags & 0x01) != 0; }
};

struct NatNetTrailer {
  std::uint32_t timecode = 0;
  std::uint32_t timecode_subframe = 0;
  double timestamp_s = 0;                        // [s] since Motive started, per frame
  std::uint64_t camera_mid_exposure_ticks = 0;   // [host ticks] (clock rate from server info)
  std::uint64_t camera_data_received_ticks = 0;  // [host ticks]
  std::uint64_t transmit_ticks = 0;              // [host ticks]
  std::uint32_t precision_timestamp_s = 0;       // 4.1+ (0 when absent or not PTP-synced)
  std::uint32_t precision_timestamp_fraction = 0;
  std::int16_t flags = 0;                        // bit 0 recording, bit 1 tracked models changed
  bool has_end_tag = false;                      // the int32 end-of-data tag was present
};

struct NatNetFrame {
  std::int32_t frame_number = 0;
  std::vector<NatNetRigidBody> rigid_bodies;
  // Counts of the sections that were skipped (diagnostics; -1 = section not in this version).
  std::int32_t marker_sets = 0, other_markers = 0, skeletons = 0, assets = -1, labeled_markers = 0,
               force_plates = 0, devices = 0;
  std::optional<NatNetTrailer> trailer;
};

ParseResult<NatNetFrame> parse_natnet(const std::uint8_t* data, std::size_t size, NatNetVersion version);

// The first rigid body with that streaming id, or nullptr.
const NatNetRigidBody* find_natnet_body(const NatNetFrame& frame, std::int32_t id);

// Wire values to a BodyPose. seen = false when tracking is not valid, a value is not finite,
// the quaternion is not close to unit norm (|q| outside [0.9, 1.1]), or the pose is all zero.
BodyPose to_body_pose(const NatNetRigidBody& body);

// Extra content a test encoder writes in the skipped sections, to exercise the skipping.
struct NatNetTestExtras {
  int marker_sets = 0;      // each with a name and 2 markers
  int other_markers = 0;
  int skeletons = 0;        // each with 2 bones
  int assets = 0;           // 4.1+ only: each with 1 rigid body and 1 marker
  int labeled_markers = 0;
  int force_plates = 0;     // each with 2 channels of 3 samples
  int devices = 0;          // each with 1 channel of 2 samples
  bool trailer = true;      // write frame.trailer (or zeros if unset)
  bool end_tag = true;      // write the int32 end-of-data tag after the trailer
};

// A frame of data as a NatNet server of that version sends it (for tests and fuzz seeds;
// the simulator emits Vicon). Precondition: version.supported().
std::vector<std::uint8_t> encode_natnet(const NatNetFrame& frame, NatNetVersion version,
                                        const NatNetTestExtras& extras = {});

// A NatNetRigidBody from a BodyPose (id, position, quaternion, tracking flag from seen).
NatNetRigidBody to_natnet_body(const BodyPose& pose);

}  // namespace vlrr::mocap
