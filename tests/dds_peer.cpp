// Test peer: publishes, on the probe topic of every IDL type, that type's schema example
// (seed = its index in idl/CMakeLists.txt order, as the test expects), from its own
// process, until SIGTERM. Usage: vlrr_dds_peer QOS_FILE
#include <iostream>

#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/idl_schema.hpp"
#include "participants/lib/base/shutdown.hpp"
#include "participants/lib/base/topics.hpp"
#include "tests/support/type_names.hpp"

int main(int argc, char** argv) {
  vlrr::Shutdown sd;
  if (argc != 2) {
    std::cerr << "usage: vlrr_dds_peer QOS_FILE\n";
    return 2;
  }
  vlrr::dds::QosOptions q;
  q.qos_file = argv[1];
  vlrr::dds::Participant p("dds_peer", q);
  const auto& schema = vlrr::idl::Schema::builtin();
  std::vector<std::pair<vlrr::dds::Writer<vlrr::dds::RawSample>*, vlrr::dds::RawSample>> out;
  uint32_t seed = 1;
  for (const auto& ros_type : vlrr::testing::all_ros_types()) {
    vlrr::dds::RawSample s;
    s.bytes = schema.encode(vlrr::topics::dds_type_name(ros_type),
                            schema.example(vlrr::topics::dds_type_name(ros_type), seed++));
    out.emplace_back(&p.raw_writer(vlrr::topics::probe(ros_type)), std::move(s));
  }
  while (!sd.wait_for(0.05))
    for (auto& [w, s] : out) w->write(s);
  return 0;
}
