// A type support that carries serialized bytes as they are, under any type name: how
// `vlrr topic echo` reads any registry topic, and how bags record and replay topics of
// types this program was not built with. The bytes include the 4-byte encapsulation
// header (as rosbag2 stores them).
#pragma once

#include <fastdds/dds/topic/TopicDataType.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace vlrr::dds {

struct RawSample {
  std::vector<uint8_t> bytes;  // CDR payload with its encapsulation header
};

class RawPubSubType final : public eprosima::fastdds::dds::TopicDataType {
 public:
  using type = RawSample;
  explicit RawPubSubType(const std::string& dds_type_name, uint32_t initial_size = 4096);

  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5 = false) override;
  void* createData() override;
  void deleteData(void* data) override;
};

}  // namespace vlrr::dds
