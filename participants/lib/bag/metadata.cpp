#include "participants/lib/bag/metadata.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace vlrr::bag {

namespace {

YAML::Node ns_node(const char* key, int64_t v) {
  YAML::Node n;
  n[key] = v;
  return n;
}

int64_t ns_of(const YAML::Node& n, const char* key) {
  if (!n || !n[key]) return 0;
  return n[key].as<int64_t>();
}

std::string str_of(const YAML::Node& n, const std::string& fallback = {}) {
  if (!n || n.IsNull()) return fallback;
  return n.as<std::string>();
}

// Versions up to 8 hold the offered QoS as a YAML string; version 9 (Jazzy) as a YAML
// list of maps. Either way the result is the string (qos_yaml.hpp parses both spellings).
std::string qos_string_of(const YAML::Node& n) {
  if (!n || n.IsNull()) return {};
  if (n.IsScalar()) return n.as<std::string>();
  if (n.IsSequence() && n.size() == 0) return {};
  YAML::Emitter out;
  out << n;
  return out.c_str();
}

}  // namespace

std::string metadata_to_yaml(const BagMetadata& m, bool with_root_key) {
  YAML::Node info;
  info["version"] = kWrittenMetadataVersion;
  info["storage_identifier"] = m.storage_identifier;
  info["duration"] = ns_node("nanoseconds", m.duration_ns);
  info["starting_time"] = ns_node("nanoseconds_since_epoch", m.starting_time_ns);
  info["message_count"] = m.message_count;
  YAML::Node topics(YAML::NodeType::Sequence);
  for (const auto& t : m.topics) {
    YAML::Node tm;
    tm["name"] = t.name;
    tm["type"] = t.type;
    tm["serialization_format"] = t.serialization_format;
    tm["offered_qos_profiles"] = t.offered_qos_profiles;
    YAML::Node entry;
    entry["topic_metadata"] = tm;
    entry["message_count"] = t.message_count;
    topics.push_back(entry);
  }
  info["topics_with_message_count"] = topics;
  info["compression_format"] = m.compression_format;
  info["compression_mode"] = m.compression_mode;
  YAML::Node paths(YAML::NodeType::Sequence);
  for (const auto& p : m.relative_file_paths) paths.push_back(p);
  info["relative_file_paths"] = paths;
  YAML::Node files(YAML::NodeType::Sequence);
  for (const auto& f : m.files) {
    YAML::Node n;
    n["path"] = f.path;
    n["starting_time"] = ns_node("nanoseconds_since_epoch", f.starting_time_ns);
    n["duration"] = ns_node("nanoseconds", f.duration_ns);
    n["message_count"] = f.message_count;
    files.push_back(n);
  }
  info["files"] = files;
  YAML::Emitter out;
  if (with_root_key) {
    YAML::Node root;
    root["rosbag2_bagfile_information"] = info;
    out << root;
  } else {
    out << info;
  }
  return std::string(out.c_str()) + "\n";
}

BagMetadata metadata_from_yaml(const std::string& text, const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw MetadataError(where + ": not YAML: " + e.what());
  }
  const YAML::Node info = root["rosbag2_bagfile_information"];
  if (!info || !info.IsMap()) throw MetadataError(where + ": no rosbag2_bagfile_information map");
  BagMetadata m;
  try {
    m.version = info["version"] ? info["version"].as<int>() : 1;
    if (m.version < 1 || m.version > kNewestMetadataVersion)
      throw MetadataError(where + ": metadata version " + std::to_string(m.version) + " is not one this reader knows (1 to " +
                          std::to_string(kNewestMetadataVersion) + ")");
    m.storage_identifier = str_of(info["storage_identifier"]);
    if (info["relative_file_paths"])
      for (const auto& p : info["relative_file_paths"]) m.relative_file_paths.push_back(p.as<std::string>());
    m.duration_ns = ns_of(info["duration"], "nanoseconds");
    m.starting_time_ns = info["starting_time"] ? ns_of(info["starting_time"], "nanoseconds_since_epoch") : 0;
    m.message_count = info["message_count"] ? info["message_count"].as<uint64_t>() : 0;
    if (info["topics_with_message_count"]) {
      for (const auto& e : info["topics_with_message_count"]) {
        const YAML::Node tm = e["topic_metadata"];
        if (!tm || !tm.IsMap()) throw MetadataError(where + ": a topics_with_message_count entry has no topic_metadata");
        TopicInfo t;
        t.name = str_of(tm["name"]);
        t.type = str_of(tm["type"]);
        t.serialization_format = str_of(tm["serialization_format"], "cdr");
        t.offered_qos_profiles = qos_string_of(tm["offered_qos_profiles"]);
        t.type_description_hash = str_of(tm["type_description_hash"]);
        t.message_count = e["message_count"] ? e["message_count"].as<uint64_t>() : 0;
        m.topics.push_back(std::move(t));
      }
    }
    m.compression_format = str_of(info["compression_format"]);
    m.compression_mode = str_of(info["compression_mode"]);
    if (info["files"]) {
      for (const auto& f : info["files"]) {
        FileInfo fi;
        fi.path = str_of(f["path"]);
        fi.starting_time_ns = ns_of(f["starting_time"], "nanoseconds_since_epoch");
        fi.duration_ns = ns_of(f["duration"], "nanoseconds");
        fi.message_count = f["message_count"] ? f["message_count"].as<uint64_t>() : 0;
        m.files.push_back(std::move(fi));
      }
    }
    m.ros_distro = str_of(info["ros_distro"]);
  } catch (const YAML::Exception& e) {
    throw MetadataError(where + ": bad value: " + e.what());
  }
  return m;
}

BagMetadata read_metadata_file(const std::string& dir) {
  const std::string path = dir + "/metadata.yaml";
  std::ifstream in(path);
  if (!in) throw MetadataError(path + ": cannot read (" + std::strerror(errno) + ")");
  std::stringstream s;
  s << in.rdbuf();
  return metadata_from_yaml(s.str(), path);
}

void write_metadata_file(const std::string& dir, const BagMetadata& m) {
  const std::string path = dir + "/metadata.yaml";
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
    out << metadata_to_yaml(m);
    out.flush();
    if (!out) throw std::runtime_error(path + ": cannot write (disk full?)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error(path + ": cannot write (" + std::strerror(errno) + ")");
}

}  // namespace vlrr::bag
