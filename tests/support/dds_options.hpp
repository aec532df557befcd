// The DDS options of an in-test participant: qos/local.xml on this test process's domain.
#pragma once

#include "participants/lib/dds/dds.hpp"
#include "tests/support/process.hpp"

namespace vlrr::testing {

inline dds::QosOptions local_qos_options() {
  dds::QosOptions q;
  q.qos_file = local_qos();
  q.domain = test_domain();
  return q;
}

}  // namespace vlrr::testing
