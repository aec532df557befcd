#include "participants/lib/bag/mcap.hpp"

#include <lz4frame.h>
#include <sys/stat.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>

namespace vlrr::bag::mcap {

namespace {

constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr std::size_t kRecordHeader = 9;             // opcode + uint64 length
constexpr std::size_t kFooterRecord = 9 + 8 + 8 + 4;  // opcode, length, summary_start, summary_offset_start, crc
constexpr uint64_t kMaxChunkBytes = uint64_t{1} << 31;  // a chunk's declared uncompressed size above this is refused

enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

const char* op_name(uint8_t op) {
  switch (op) {
    case kHeader: return "Header";
    case kFooter: return "Footer";
    case kSchema: return "Schema";
    case kChannel: return "Channel";
    case kMessage: return "Message";
    case kChunk: return "Chunk";
    case kMessageIndex: return "Message Index";
    case kChunkIndex: return "Chunk Index";
    case kStatistics: return "Statistics";
    case kMetadata: return "Metadata";
    case kMetadataIndex: return "Metadata Index";
    case kSummaryOffset: return "Summary Offset";
    case kDataEnd: return "Data End";
    default: return "unknown";
  }
}

uint32_t crc_of(uint32_t crc, const uint8_t* p, std::size_t n) {
  while (n > 0) {
    const auto k = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    crc = static_cast<uint32_t>(crc32(crc, p, k));
    p += k;
    n -= k;
  }
  return crc;
}

// Little-endian serialisation of the spec's types.
struct Out {
  std::vector<uint8_t> b;
  Out& u8(uint8_t v) {
    b.push_back(v);
    return *this;
  }
  Out& le(uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
    return *this;
  }
  Out& u16(uint16_t v) { return le(v, 2); }
  Out& u32(uint32_t v) { return le(v, 4); }
  Out& u64(uint64_t v) { return le(v, 8); }
  Out& raw(const void* p, std::size_t n) {
    const auto* c = static_cast<const uint8_t*>(p);
    b.insert(b.end(), c, c + n);
    return *this;
  }
  Out& str(const std::string& s) { return u32(static_cast<uint32_t>(s.size())).raw(s.data(), s.size()); }
  Out& map_ss(const std::map<std::string, std::string>& m) {
    uint64_t n = 0;
    for (const auto& [k, v] : m) n += 8 + k.size() + v.size();
    u32(static_cast<uint32_t>(n));
    for (const auto& [k, v] : m) str(k).str(v);
    return *this;
  }
  Out& map_u16_u64(const std::map<uint16_t, uint64_t>& m) {
    u32(static_cast<uint32_t>(m.size() * 10));
    for (const auto& [k, v] : m) u16(k).u64(v);
    return *this;
  }
};

// A record: opcode, content length, content.
std::vector<uint8_t> record(uint8_t op, const Out& content) {
  Out r;
  r.u8(op).u64(content.b.size());
  r.b.insert(r.b.end(), content.b.begin(), content.b.end());
  return std::move(r.b);
}

// A record header's content length (little-endian uint64 after the opcode).
uint64_t record_length(const uint8_t* header) {
  uint64_t v = 0;
  for (int k = 0; k < 8; ++k) v |= static_cast<uint64_t>(header[1 + k]) << (8 * k);
  return v;
}

constexpr uint64_t kNoChunk = std::numeric_limits<uint64_t>::max();

// Where a record's bytes are, for errors: the file, the record's kind and the offset of its
// content, in the file or (chunk_at set) in that chunk's decompressed records.
struct Origin {
  const std::string& path;
  const char* record;
  uint64_t content_at;
  uint64_t chunk_at = kNoChunk;
  std::string at(std::size_t k) const {
    if (chunk_at == kNoChunk)
      return "MCAP file " + path + ": byte " + std::to_string(content_at + k) + " (" + record + ")";
    return "MCAP file " + path + ": byte " + std::to_string(chunk_at) + " (" + record + " at byte " +
           std::to_string(content_at + k) + " of the chunk's records)";
  }
};

// Bounds-checked parsing of one record's content; errors name the file offset.
struct In {
  const uint8_t* p;
  std::size_t n;
  std::size_t i;
  Origin origin;
  std::string where(std::size_t k) const { return origin.at(k); }

  void need(std::size_t k) const {
    if (n - i < k) throw McapError(where(i) + ": the record ends inside a field");
  }
  uint64_t le(int bytes) {
    need(static_cast<std::size_t>(bytes));
    uint64_t v = 0;
    for (int k = 0; k < bytes; ++k) v |= static_cast<uint64_t>(p[i + static_cast<std::size_t>(k)]) << (8 * k);
    i += static_cast<std::size_t>(bytes);
    return v;
  }
  uint8_t u8() { return static_cast<uint8_t>(le(1)); }
  uint16_t u16() { return static_cast<uint16_t>(le(2)); }
  uint32_t u32() { return static_cast<uint32_t>(le(4)); }
  uint64_t u64() { return le(8); }
  std::string bytes(uint64_t k) {
    if (k > n - i) throw McapError(where(i) + ": a length of " + std::to_string(k) + " runs past the record");
    std::string s(reinterpret_cast<const char*>(p + i), static_cast<std::size_t>(k));
    i += static_cast<std::size_t>(k);
    return s;
  }
  std::string str() { return bytes(u32()); }
  std::map<std::string, std::string> map_ss() {
    const uint32_t len = u32();
    if (len > n - i) throw McapError(where(i) + ": a map of " + std::to_string(len) + " bytes runs past the record");
    const std::size_t end = i + len;
    std::map<std::string, std::string> m;
    while (i < end) {
      std::string k = str();
      std::string v = str();
      if (i > end) throw McapError(where(i) + ": a map entry runs past the map");
      m[std::move(k)] = std::move(v);
    }
    return m;
  }
  std::map<uint16_t, uint64_t> map_u16_u64() {
    const uint32_t len = u32();
    if (len % 10 != 0 || len > n - i) throw McapError(where(i) + ": a map<uint16, uint64> of " + std::to_string(len) + " bytes");
    std::map<uint16_t, uint64_t> m;
    for (uint32_t k = 0; k < len / 10; ++k) {
      const uint16_t key = u16();
      m[key] = u64();
    }
    return m;
  }
};

std::vector<uint8_t> compress(Compression c, const std::vector<uint8_t>& in) {
  std::vector<uint8_t> out;
  if (c == Compression::kZstd) {
    out.resize(ZSTD_compressBound(in.size()));
    // Level 1: a recorder beside a flight must not take a core; zstd's fastest ratio is good on CDR.
    const std::size_t r = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 1);
    if (ZSTD_isError(r)) throw McapError(std::string("zstd compression failed: ") + ZSTD_getErrorName(r));
    out.resize(r);
  } else if (c == Compression::kLz4) {
    LZ4F_preferences_t prefs;
    std::memset(&prefs, 0, sizeof prefs);
    prefs.frameInfo.contentSize = in.size();
    out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
    const std::size_t r = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
    if (LZ4F_isError(r)) throw McapError(std::string("lz4 compression failed: ") + LZ4F_getErrorName(r));
    out.resize(r);
  }
  return out;
}

std::vector<uint8_t> decompress(const std::string& compression, const uint8_t* p, std::size_t n, uint64_t size,
                                const std::string& where) {
  // The declared size is checked against what the data can hold before it is allocated.
  if (compression.empty()) {
    if (n != size)
      throw McapError(where + ": an uncompressed chunk of " + std::to_string(n) + " bytes declares " + std::to_string(size));
    return std::vector<uint8_t>(p, p + n);
  }
  if (compression == "zstd") {
    const unsigned long long frame = ZSTD_getFrameContentSize(p, n);
    if (frame == ZSTD_CONTENTSIZE_ERROR) throw McapError(where + ": not a zstd frame");
    if (frame != ZSTD_CONTENTSIZE_UNKNOWN && frame != size)
      throw McapError(where + ": its zstd frame holds " + std::to_string(frame) + " bytes, the chunk declares " +
                      std::to_string(size));
  } else if (compression == "lz4") {
    if (size / 256 > n) throw McapError(where + ": declares " + std::to_string(size) + " bytes from " + std::to_string(n) +
                                        " lz4 bytes (more than lz4 can expand)");
  }
  std::vector<uint8_t> out(static_cast<std::size_t>(size));
  if (compression == "zstd") {
    const std::size_t r = ZSTD_decompress(out.data(), out.size(), p, n);
    if (ZSTD_isError(r)) throw McapError(where + ": zstd: " + ZSTD_getErrorName(r));
    if (r != size)
      throw McapError(where + ": decompresses to " + std::to_string(r) + " bytes, declared " + std::to_string(size));
  } else if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw McapError(where + ": lz4: no context");
    std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> guard(ctx, LZ4F_freeDecompressionContext);
    std::size_t produced = 0, consumed = 0;
    while (consumed < n) {
      std::size_t dst = out.size() - produced, src = n - consumed;
      const std::size_t r = LZ4F_decompress(ctx, out.data() + produced, &dst, p + consumed, &src, nullptr);
      if (LZ4F_isError(r)) throw McapError(where + ": lz4: " + LZ4F_getErrorName(r));
      produced += dst;
      consumed += src;
      if (r == 0) break;                 // end of the frame
      if (dst == 0 && src == 0) break;   // no progress: the output is full
    }
    if (produced != size)
      throw McapError(where + ": decompresses to " + std::to_string(produced) + " bytes, declared " + std::to_string(size));
  } else {
    throw McapError(where + ": compression '" + compression + "' is not one this reader knows (zstd, lz4, none)");
  }
  return out;
}

}  // namespace

Compression parse_compression(const std::string& name) {
  if (name.empty() || name == "none") return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  throw McapError("compression '" + name + "': expected none, zstd or lz4");
}

std::string compression_name(Compression c) {
  switch (c) {
    case Compression::kZstd: return "zstd";
    case Compression::kLz4: return "lz4";
    default: return "";
  }
}

// ------------------------------------------------------------------ writer

FileWriter::FileWriter(const std::string& path, WriterOptions options) : path_(path), options_(std::move(options)) {
  if (options_.chunk_size == 0) options_.chunk_size = 1;
  file_ = std::fopen(path.c_str(), "wbx");  // x: never overwrite
  if (!file_) throw McapError("MCAP file " + path + ": cannot create (" + std::strerror(errno) + ")");
  Out start;
  start.raw(kMagic, sizeof kMagic);
  put(start.b);
  Out header;
  header.str(options_.profile).str(options_.library);
  put(record(kHeader, header));
}

FileWriter::~FileWriter() {
  try {
    close();
  } catch (const std::exception&) {
    // close() reports to callers that want to know; a destructor must not throw.
  }
  if (file_) std::fclose(file_);
}

void FileWriter::put(const std::vector<uint8_t>& bytes) {
  if (bytes.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw McapError("MCAP file " + path_ + ": cannot write (" + std::strerror(errno) + ")");
  data_crc_ = crc_of(data_crc_, bytes.data(), bytes.size());
  position_ += bytes.size();
}

uint16_t FileWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (closed_) throw McapError("MCAP file " + path_ + ": add_schema after close");
  if (schemas_.size() >= 65535) throw McapError("MCAP file " + path_ + ": more than 65535 schemas");
  Schema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};
  Out c;
  c.u16(s.id).str(s.name).str(s.encoding).str(s.data);
  put(record(kSchema, c));
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

uint16_t FileWriter::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                 const std::map<std::string, std::string>& metadata) {
  if (closed_) throw McapError("MCAP file " + path_ + ": add_channel after close");
  if (channels_.size() >= 65535) throw McapError("MCAP file " + path_ + ": more than 65535 channels");
  // Ids from 1: some tools read channel 0 as "none".
  Channel ch{static_cast<uint16_t>(channels_.size() + 1), schema_id, topic, message_encoding, metadata};
  Out c;
  c.u16(ch.id).u16(ch.schema_id).str(ch.topic).str(ch.message_encoding).map_ss(ch.metadata);
  put(record(kChannel, c));
  channels_.push_back(std::move(ch));
  return channels_.back().id;
}

void FileWriter::write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, const uint8_t* data,
                       std::size_t size) {
  if (closed_) throw McapError("MCAP file " + path_ + ": write after close");
  if (channel_id == 0 || channel_id > channels_.size())
    throw std::logic_error("MCAP writer: unknown channel " + std::to_string(channel_id));
  const uint64_t offset = chunk_.size();
  Out m;
  m.u8(kMessage).u64(2 + 4 + 8 + 8 + size).u16(channel_id).u32(sequence_[channel_id]++).u64(log_time).u64(publish_time);
  chunk_.insert(chunk_.end(), m.b.begin(), m.b.end());
  chunk_.insert(chunk_.end(), data, data + size);
  chunk_index_[channel_id].emplace_back(log_time, offset);
  if (!chunk_has_messages_ || log_time < chunk_start_) chunk_start_ = log_time;
  if (!chunk_has_messages_ || log_time > chunk_end_) chunk_end_ = log_time;
  if (message_count_ == 0 || log_time < start_) start_ = log_time;
  if (message_count_ == 0 || log_time > end_) end_ = log_time;
  chunk_has_messages_ = true;
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= options_.chunk_size) write_chunk();
}

void FileWriter::write_chunk() {
  if (chunk_.empty()) return;
  const uint32_t crc = crc_of(0, chunk_.data(), chunk_.size());
  std::vector<uint8_t> packed = compress(options_.compression, chunk_);
  const std::vector<uint8_t>& records = options_.compression == Compression::kNone ? chunk_ : packed;
  const std::string compression = compression_name(options_.compression);
  ChunkIndex ci;
  ci.start = chunk_start_;
  ci.end = chunk_end_;
  ci.offset = position_;
  ci.compressed = records.size();
  ci.uncompressed = chunk_.size();
  Out c;
  c.u64(chunk_start_).u64(chunk_end_).u64(chunk_.size()).u32(crc).str(compression).u64(records.size());
  const uint64_t content = c.b.size() + records.size();
  Out head;
  head.u8(kChunk).u64(content);
  put(head.b);
  put(c.b);
  put(records);
  ci.length = kRecordHeader + content;
  const uint64_t index_start = position_;
  for (const auto& [channel, entries] : chunk_index_) {
    ci.index_offsets[channel] = position_;
    Out mi;
    mi.u16(channel).u32(static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) mi.u64(t).u64(off);
    put(record(kMessageIndex, mi));
  }
  ci.index_length = position_ - index_start;
  chunk_indexes_.push_back(std::move(ci));
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
  chunk_start_ = chunk_end_ = 0;
}

void FileWriter::set_metadata(const std::string& name, const std::map<std::string, std::string>& metadata) {
  for (auto& [n, m] : metadata_)
    if (n == name) {
      m = metadata;
      return;
    }
  metadata_.emplace_back(name, metadata);
}

void FileWriter::flush() {
  if (closed_) return;
  write_chunk();
  if (std::fflush(file_) != 0) throw McapError("MCAP file " + path_ + ": cannot write (" + std::strerror(errno) + ")");
}

void FileWriter::close() {
  if (closed_) return;
  closed_ = true;
  write_chunk();
  struct MetaIndex {
    uint64_t offset, length;
    std::string name;
  };
  std::vector<MetaIndex> meta_index;
  for (const auto& [name, m] : metadata_) {
    Out c;
    c.str(name).map_ss(m);
    const std::vector<uint8_t> r = record(kMetadata, c);
    meta_index.push_back({position_, r.size(), name});
    put(r);
  }
  Out end;
  end.u32(data_crc_);
  put(record(kDataEnd, end));

  // Summary: each group of one opcode, then where each group is (Summary Offsets).
  const uint64_t summary_start = position_;
  std::vector<uint8_t> summary;
  std::vector<std::tuple<uint8_t, uint64_t, uint64_t>> groups;
  auto group = [&](uint8_t op, const std::vector<std::vector<uint8_t>>& records) {
    if (records.empty()) return;
    const uint64_t start = summary_start + summary.size();
    for (const auto& r : records) summary.insert(summary.end(), r.begin(), r.end());
    groups.emplace_back(op, start, summary_start + summary.size() - start);
  };
  std::vector<std::vector<uint8_t>> rs;
  for (const auto& s : schemas_) {
    Out c;
    c.u16(s.id).str(s.name).str(s.encoding).str(s.data);
    rs.push_back(record(kSchema, c));
  }
  group(kSchema, rs);
  rs.clear();
  for (const auto& ch : channels_) {
    Out c;
    c.u16(ch.id).u16(ch.schema_id).str(ch.topic).str(ch.message_encoding).map_ss(ch.metadata);
    rs.push_back(record(kChannel, c));
  }
  group(kChannel, rs);
  rs.clear();
  {
    Out c;
    c.u64(message_count_).u16(static_cast<uint16_t>(schemas_.size())).u32(static_cast<uint32_t>(channels_.size()))
        .u32(0).u32(static_cast<uint32_t>(metadata_.size())).u32(static_cast<uint32_t>(chunk_indexes_.size()))
        .u64(start_).u64(end_).map_u16_u64(channel_counts_);
    rs.push_back(record(kStatistics, c));
  }
  group(kStatistics, rs);
  rs.clear();
  for (const auto& ci : chunk_indexes_) {
    Out c;
    c.u64(ci.start).u64(ci.end).u64(ci.offset).u64(ci.length).map_u16_u64(ci.index_offsets).u64(ci.index_length)
        .str(compression_name(options_.compression)).u64(ci.compressed).u64(ci.uncompressed);
    rs.push_back(record(kChunkIndex, c));
  }
  group(kChunkIndex, rs);
  rs.clear();
  for (const auto& mi : meta_index) {
    Out c;
    c.u64(mi.offset).u64(mi.length).str(mi.name);
    rs.push_back(record(kMetadataIndex, c));
  }
  group(kMetadataIndex, rs);
  const uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& [op, start, length] : groups) {
    Out c;
    c.u8(op).u64(start).u64(length);
    const std::vector<uint8_t> r = record(kSummaryOffset, c);
    summary.insert(summary.end(), r.begin(), r.end());
  }
  Out footer;
  footer.u8(kFooter).u64(8 + 8 + 4).u64(summary_start).u64(summary_offset_start);
  summary.insert(summary.end(), footer.b.begin(), footer.b.end());
  const uint32_t summary_crc = crc_of(0, summary.data(), summary.size());
  Out tail;
  tail.u32(summary_crc).raw(kMagic, sizeof kMagic);
  summary.insert(summary.end(), tail.b.begin(), tail.b.end());
  put(summary);
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) throw McapError("MCAP file " + path_ + ": cannot write (" + std::strerror(errno) + ")");
}

// ------------------------------------------------------------------ reader

struct FileReader::Pending {
  struct Item {
    Message m;
    uint64_t order;
  };
  std::vector<Item> heap;
  static bool later(const Item& a, const Item& b) {
    return a.m.log_time != b.m.log_time ? a.m.log_time > b.m.log_time : a.order > b.order;
  }
  void push(Message m, uint64_t order) {
    heap.push_back({std::move(m), order});
    std::push_heap(heap.begin(), heap.end(), later);
  }
  Message pop() {
    std::pop_heap(heap.begin(), heap.end(), later);
    Message m = std::move(heap.back().m);
    heap.pop_back();
    return m;
  }
};

FileReader::FileReader(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw McapError("MCAP file " + path + ": cannot open (" + std::strerror(errno) + ")");
  struct stat st {};
  if (fstat(fileno(file_), &st) != 0) throw McapError("MCAP file " + path + ": cannot stat");
  size_ = static_cast<uint64_t>(st.st_size);
  if (size_ < sizeof kMagic) throw McapError("MCAP file " + path + ": not an MCAP file (" + std::to_string(size_) + " bytes)");
  const std::vector<uint8_t> magic = read_at(0, sizeof kMagic);
  if (!std::equal(magic.begin(), magic.begin() + 5, kMagic))
    throw McapError("MCAP file " + path + ": not an MCAP file (no MCAP magic at byte 0)");
  if (magic[5] != '0' || magic[6] != '\r' || magic[7] != '\n')
    throw McapError("MCAP file " + path + ": MCAP major version '" + std::string(1, static_cast<char>(magic[5])) +
                    "' is not supported (only 0)");
  if (size_ < sizeof kMagic + kRecordHeader) throw McapError(where(8) + ": the file ends before the Header record");
  const std::vector<uint8_t> hh = read_at(8, kRecordHeader);
  const uint64_t hlen = record_length(hh.data());
  if (hh[0] != kHeader) throw McapError(where(8) + ": expected the Header record, found opcode " + std::to_string(hh[0]));
  if (hlen > size_ - 8 - kRecordHeader) throw McapError(where(8) + ": the Header record runs past the end of the file");
  {
    const std::vector<uint8_t> c = read_at(8 + kRecordHeader, hlen);
    In in{c.data(), c.size(), 0, Origin{path_, "Header", 8 + kRecordHeader}};
    profile_ = in.str();
    library_ = in.str();
  }
  data_start_ = 8 + kRecordHeader + hlen;

  // The footer and the summary it points to, when the file is complete.
  bool summary_read = false;
  if (size_ >= data_start_ + kFooterRecord + sizeof kMagic) {
    const std::vector<uint8_t> tail = read_at(size_ - kFooterRecord - sizeof kMagic, kFooterRecord + sizeof kMagic);
    const bool magic_ok = std::equal(tail.end() - 8, tail.end(), kMagic);
    if (magic_ok && tail[0] == kFooter) {
      const uint64_t footer_offset = size_ - kFooterRecord - sizeof kMagic;
      In in{tail.data(), tail.size(), 1, Origin{path_, "Footer", footer_offset}};
      const uint64_t len = in.u64();
      const uint64_t summary_start = in.u64();
      const uint64_t summary_offset_start = in.u64();
      const uint32_t crc = in.u32();
      if (len != 20) throw McapError(where(footer_offset) + ": a Footer of " + std::to_string(len) + " bytes (20 expected)");
      if (summary_start != 0) {
        if (summary_start < data_start_ || summary_start > footer_offset ||
            (summary_offset_start != 0 && (summary_offset_start < summary_start || summary_offset_start > footer_offset)))
          throw McapError(where(footer_offset) + ": the Footer points outside the file (summary at byte " +
                          std::to_string(summary_start) + ")");
        read_summary(summary_start, summary_offset_start ? summary_offset_start : footer_offset, footer_offset, crc);
        summary_read = true;
      }
    }
  }
  const bool needs_scan = !summary_read || (chunks_.empty() && (!has_statistics_ || statistics_.message_count > 0));
  if (needs_scan) {
    scan_data_section();
  } else {
    indexed_ = true;
  }
  std::stable_sort(chunks_.begin(), chunks_.end(), [](const ChunkRef& a, const ChunkRef& b) { return a.start < b.start; });
}

FileReader::~FileReader() {
  if (file_) std::fclose(file_);
}

std::string FileReader::where(uint64_t offset) const { return "MCAP file " + path_ + ": byte " + std::to_string(offset); }

std::vector<uint8_t> FileReader::read_at(uint64_t offset, uint64_t size) const {
  if (offset > size_ || size > size_ - offset)
    throw McapError(where(offset) + ": " + std::to_string(size) + " bytes past the end of the file");
  std::vector<uint8_t> b(static_cast<std::size_t>(size));
  if (size == 0) return b;
  if (fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0 || std::fread(b.data(), 1, b.size(), file_) != b.size())
    throw McapError(where(offset) + ": cannot read (" + std::strerror(errno) + ")");
  return b;
}

template <typename F>
void FileReader::parse_records(const uint8_t* p, std::size_t n, uint64_t base_offset, bool in_chunk, F&& on_message) {
  std::size_t i = 0;
  const std::string inside = in_chunk ? " of the chunk at byte " + std::to_string(base_offset) : "";
  while (i < n) {
    if (n - i < kRecordHeader)
      throw McapError(where(in_chunk ? base_offset : base_offset + i) + ": a record header cut off" + inside);
    const uint8_t op = p[i];
    const uint64_t len = record_length(p + i);
    if (len > n - i - kRecordHeader)
      throw McapError(where(in_chunk ? base_offset : base_offset + i) + ": a " + op_name(op) + " record of " +
                      std::to_string(len) + " bytes runs past its end" + inside);
    const uint8_t* c = p + i + kRecordHeader;
    const Origin origin = in_chunk ? Origin{path_, op_name(op), i + kRecordHeader, base_offset}
                                   : Origin{path_, op_name(op), base_offset + i + kRecordHeader};
    In in{c, static_cast<std::size_t>(len), 0, origin};
    if (op == kSchema) {
      Schema s;
      s.id = in.u16();
      s.name = in.str();
      s.encoding = in.str();
      s.data = in.str();
      if (s.id != 0) schemas_.emplace(s.id, std::move(s));
    } else if (op == kChannel) {
      Channel ch;
      ch.id = in.u16();
      ch.schema_id = in.u16();
      ch.topic = in.str();
      ch.message_encoding = in.str();
      ch.metadata = in.map_ss();
      channels_.emplace(ch.id, std::move(ch));
    } else if (op == kMessage) {
      Message m;
      m.channel_id = in.u16();
      m.sequence = in.u32();
      m.log_time = in.u64();
      m.publish_time = in.u64();
      m.data.assign(c + in.i, c + len);
      on_message(std::move(m));
    } else if (op == kMetadata && !in_chunk) {
      std::string name = in.str();
      metadata_.emplace_back(std::move(name), in.map_ss());
    }
    i += kRecordHeader + static_cast<std::size_t>(len);
  }
}

std::vector<uint8_t> FileReader::chunk_records(uint64_t offset, uint64_t* start, uint64_t* end,
                                               std::string* compression) const {
  const std::vector<uint8_t> h = read_at(offset, kRecordHeader);
  if (h[0] != kChunk) throw McapError(where(offset) + ": expected a Chunk record, found opcode " + std::to_string(h[0]));
  const std::vector<uint8_t> c = read_at(offset + kRecordHeader, record_length(h.data()));
  In in{c.data(), c.size(), 0, Origin{path_, "Chunk", offset + kRecordHeader}};
  const uint64_t s = in.u64(), e = in.u64(), uncompressed = in.u64();
  const uint32_t crc = in.u32();
  const std::string comp = in.str();
  const uint64_t records = in.u64();
  if (records > c.size() - in.i) throw McapError(in.where(in.i) + ": records of " + std::to_string(records) + " bytes run past the chunk");
  if (uncompressed > kMaxChunkBytes)
    throw McapError(in.where(0) + ": declares " + std::to_string(uncompressed) + " uncompressed bytes (more than 2 GiB refused)");
  std::vector<uint8_t> out = decompress(comp, c.data() + in.i, static_cast<std::size_t>(records), uncompressed,
                                        where(offset) + " (Chunk)");
  if (crc != 0) {
    const uint32_t got = crc_of(0, out.data(), out.size());
    if (got != crc)
      throw McapError(where(offset) + " (Chunk): CRC-32 of its records is " + std::to_string(got) + ", the chunk says " +
                      std::to_string(crc));
  }
  if (start) *start = s;
  if (end) *end = e;
  if (compression) *compression = comp;
  return out;
}

void FileReader::read_summary(uint64_t summary_start, uint64_t summary_end, uint64_t footer_offset, uint32_t crc) {
  if (crc != 0) {
    // From the summary's start through the footer's summary_offset_start field.
    const std::vector<uint8_t> b = read_at(summary_start, footer_offset + kRecordHeader + 16 - summary_start);
    const uint32_t got = crc_of(0, b.data(), b.size());
    if (got != crc)
      throw McapError(where(summary_start) + ": the summary's CRC-32 is " + std::to_string(got) + ", the footer says " +
                      std::to_string(crc));
  }
  const std::vector<uint8_t> b = read_at(summary_start, summary_end - summary_start);
  std::size_t i = 0;
  while (i < b.size()) {
    if (b.size() - i < kRecordHeader) throw McapError(where(summary_start + i) + ": a summary record header cut off");
    const uint8_t op = b[i];
    const uint64_t len = record_length(b.data() + i);
    if (len > b.size() - i - kRecordHeader)
      throw McapError(where(summary_start + i) + ": a " + op_name(op) + " record runs past the summary");
    const uint64_t at = summary_start + i;
    In in{b.data() + i + kRecordHeader, static_cast<std::size_t>(len), 0, Origin{path_, op_name(op), at + kRecordHeader}};
    if (op == kSchema || op == kChannel) {
      parse_records(b.data() + i, kRecordHeader + static_cast<std::size_t>(len), at, false, [](Message&&) {});
    } else if (op == kStatistics) {
      statistics_.message_count = in.u64();
      in.u16();  // schema count
      in.u32();  // channel count
      in.u32();  // attachment count
      in.u32();  // metadata count
      statistics_.chunk_count = in.u32();
      statistics_.start = in.u64();
      statistics_.end = in.u64();
      statistics_.channel_message_counts = in.map_u16_u64();
      // An empty map means "not available": then the counts come from the chunks.
      has_statistics_ = statistics_.message_count == 0 || !statistics_.channel_message_counts.empty();
    } else if (op == kChunkIndex) {
      ChunkRef r;
      r.start = in.u64();
      r.end = in.u64();
      r.offset = in.u64();
      const uint64_t length = in.u64();
      in.map_u16_u64();
      in.u64();  // message index length
      compressions_.insert(in.str());
      if (r.offset < data_start_ || r.offset > summary_start || length > summary_start - r.offset)
        throw McapError(in.where(0) + ": points at a chunk outside the data section (byte " + std::to_string(r.offset) + ")");
      chunks_.push_back(r);
    } else if (op == kMetadataIndex) {
      const uint64_t offset = in.u64(), length = in.u64();
      if (offset < data_start_ || offset > summary_start || length > summary_start - offset || length < kRecordHeader)
        throw McapError(in.where(0) + ": points at a metadata record outside the data section");
      const std::vector<uint8_t> r = read_at(offset, length);
      if (r[0] != kMetadata) throw McapError(where(offset) + ": expected a Metadata record, found opcode " + std::to_string(r[0]));
      parse_records(r.data(), r.size(), offset, false, [](Message&&) {});
    }
    i += kRecordHeader + static_cast<std::size_t>(len);
  }
}

void FileReader::scan_data_section() {
  chunks_.clear();
  loose_.clear();
  metadata_.clear();
  Statistics st;
  uint64_t off = data_start_;
  bool ended = false;
  auto count = [&](const Message& m) {
    if (st.message_count == 0 || m.log_time < st.start) st.start = m.log_time;
    if (st.message_count == 0 || m.log_time > st.end) st.end = m.log_time;
    ++st.message_count;
    ++st.channel_message_counts[m.channel_id];
  };
  while (off < size_) {
    if (size_ - off < kRecordHeader) {
      damage_ = where(off) + ": the file ends inside a record header (cut off while recording?)";
      break;
    }
    const std::vector<uint8_t> h = read_at(off, kRecordHeader);
    const uint8_t op = h[0];
    const uint64_t len = record_length(h.data());
    if (len > size_ - off - kRecordHeader) {
      damage_ = where(off) + ": a " + std::string(op_name(op)) + " record of " + std::to_string(len) +
                " bytes runs past the end of the file (cut off while recording?)";
      break;
    }
    if (op == kDataEnd || op == kFooter) {
      ended = true;
      break;
    }
    if (op == kChunk) {
      ChunkRef r;
      r.offset = off;
      std::string comp;
      const std::vector<uint8_t> recs = chunk_records(off, &r.start, &r.end, &comp);
      compressions_.insert(comp);
      parse_records(recs.data(), recs.size(), off, true, [&](Message&& m) { count(m); });
      ++st.chunk_count;
      chunks_.push_back(r);
    } else if (op == kSchema || op == kChannel || op == kMessage || op == kMetadata) {
      const std::vector<uint8_t> r = read_at(off, kRecordHeader + len);
      parse_records(r.data(), r.size(), off, false, [&](Message&& m) {
        count(m);
        loose_.push_back(std::move(m));
      });
    }
    off += kRecordHeader + len;
  }
  if (!ended && damage_.empty())
    damage_ = where(off) + ": the file ends without a Data End record (cut off while recording?)";
  statistics_ = st;
  has_statistics_ = true;
}

Statistics FileReader::statistics() {
  if (!has_statistics_) {
    Statistics st;
    st.chunk_count = static_cast<uint32_t>(chunks_.size());
    for (const auto& c : chunks_) {
      const std::vector<uint8_t> recs = chunk_records(c.offset, nullptr, nullptr, nullptr);
      parse_records(recs.data(), recs.size(), c.offset, true, [&](Message&& m) {
        if (st.message_count == 0 || m.log_time < st.start) st.start = m.log_time;
        if (st.message_count == 0 || m.log_time > st.end) st.end = m.log_time;
        ++st.message_count;
        ++st.channel_message_counts[m.channel_id];
      });
    }
    statistics_ = st;
    has_statistics_ = true;
  }
  return statistics_;
}

void FileReader::open(const std::set<uint16_t>& channels, uint64_t start) {
  selected_ = channels;
  start_ = start;
  opened_ = true;
  next_chunk_ = 0;
  order_ = 0;
  pending_ = std::make_unique<Pending>();
  for (const auto& m : loose_)
    if ((selected_.empty() || selected_.count(m.channel_id)) && m.log_time >= start_) pending_->push(m, order_++);
}

void FileReader::load_chunk(std::size_t index) {
  const ChunkRef& c = chunks_[index];
  const std::vector<uint8_t> recs = chunk_records(c.offset, nullptr, nullptr, nullptr);
  parse_records(recs.data(), recs.size(), c.offset, true, [&](Message&& m) {
    if ((selected_.empty() || selected_.count(m.channel_id)) && m.log_time >= start_) pending_->push(std::move(m), order_++);
  });
}

bool FileReader::next(Message& message) {
  if (!opened_) open();
  for (;;) {
    // Every chunk that may hold a message earlier than the earliest pending one is loaded.
    while (next_chunk_ < chunks_.size() &&
           (pending_->heap.empty() || chunks_[next_chunk_].start <= pending_->heap.front().m.log_time)) {
      if (chunks_[next_chunk_].end < start_ && chunks_[next_chunk_].end != 0) {
        ++next_chunk_;  // wholly before the start
        continue;
      }
      load_chunk(next_chunk_++);
    }
    if (pending_->heap.empty()) return false;
    message = pending_->pop();
    return true;
  }
}

}  // namespace vlrr::bag::mcap
