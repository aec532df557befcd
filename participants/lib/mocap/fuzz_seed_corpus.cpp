// Writes the fuzzers' seed corpus: valid Vicon and NatNet datagrams made by the encoders.
// usage: fuzz_seed_corpus VICON_DIR NATNET_DIR   (run by run_fuzz.sh; nothing binary is committed)
#include "participants/lib/mocap/natnet.hpp"
#include "participants/lib/mocap/vicon.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>

using namespace vlrr::mocap;

namespace {

int written = 0;

void write(const std::string& dir, const std::string& name, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(dir + "/" + name, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  ++written;
}

BodyPose body(const std::string& name, int id, double t) {
  BodyPose p;
  p.name = name;
  p.id = id;
  p.seen = true;
  p.p_W = Eigen::Vector3d(std::cos(t), std::sin(t), 1.0 + 0.1 * t);
  p.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(t, Eigen::Vector3d(0.3, 0.4, 1.0).normalized()));
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s VICON_DIR NATNET_DIR\n", argv[0]);
    return 2;
  }
  const std::string vd = argv[1], nd = argv[2];

  // Vicon: 0, 1, 3 and 13 bodies, an occluded one, NaN values, a padded datagram.
  write(vd, "empty", encode_vicon(0, {}));
  write(vd, "one", encode_vicon(1, {body("vlrr_quad", 0, 0.5)}));
  write(vd, "three", encode_vicon(2, {body("a", 0, 0.1), body("bb", 0, 1.2), body("ccc", 0, 2.3)}));
  std::vector<BodyPose> many;
  for (std::size_t i = 0; i < kViconMaxItems; ++i) many.push_back(body("obj" + std::to_string(i), 0, 0.2 * double(i)));
  write(vd, "max_items", encode_vicon(3, many));
  BodyPose hidden = body("hidden", 0, 0);
  hidden.seen = false;
  write(vd, "occluded", encode_vicon(4, {hidden, body("vlrr_quad", 0, 1.0)}));
  ViconFrame nanf;
  nanf.frame_number = 5;
  nanf.items.resize(1);
  nanf.items[0].name = "nan";
  nanf.items[0].translation_mm[0] = std::numeric_limits<double>::quiet_NaN();
  write(vd, "nan", encode_vicon_frame(nanf));
  auto padded = encode_vicon(6, {body("vlrr_quad", 0, 3.0)});
  padded.resize(512, 0);
  write(vd, "padded", padded);
  ViconFrame longname;
  longname.frame_number = 0xFFFFFFFFu;
  longname.items.resize(1);
  longname.items[0].name = std::string(24, 'x');
  write(vd, "long_name", encode_vicon_frame(longname));

  // NatNet: each version, with and without the skipped sections, trailer and end tag.
  const NatNetVersion versions[] = {{3, 0}, {3, 1}, {4, 0}, {4, 1}};
  for (const NatNetVersion& v : versions) {
    const std::string tag = std::to_string(v.major) + "_" + std::to_string(v.minor);
    NatNetFrame f;
    f.frame_number = 1000;
    f.rigid_bodies = {to_natnet_body(body("", 1, 0.3)), to_natnet_body(body("", 2, 0.7))};
    NatNetTrailer t;
    t.timestamp_s = 12.5;
    t.camera_mid_exposure_ticks = 100;
    t.transmit_ticks = 250;
    f.trailer = t;
    write(nd, "bodies_" + tag, encode_natnet(f, v));
    NatNetTestExtras x;
    x.marker_sets = 2;
    x.other_markers = 2;
    x.skeletons = 1;
    x.assets = 1;
    x.labeled_markers = 3;
    x.force_plates = 1;
    x.devices = 1;
    write(nd, "full_" + tag, encode_natnet(f, v, x));
    x.end_tag = false;
    write(nd, "no_end_tag_" + tag, encode_natnet(f, v, x));
    x.trailer = false;
    write(nd, "no_trailer_" + tag, encode_natnet(f, v, x));
    NatNetFrame empty;
    write(nd, "empty_" + tag, encode_natnet(empty, v, NatNetTestExtras{}));
  }
  std::printf("wrote %d seed datagrams\n", written);
  return 0;
}
