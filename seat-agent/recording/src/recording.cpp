#include "recording/recording.hpp"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "firmware_bridge/electrical.hpp"

namespace seat_agent {
namespace {

using firmware_bridge::kFsrCount;
using nlohmann::json;

void append_number(std::string& s, double v) {
  if (!std::isfinite(v)) {
    s += "null";
    return;
  }
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, result.ptr);
}

void append_number(std::string& s, float v) {
  if (!std::isfinite(v)) {
    s += "null";
    return;
  }
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  s.append(buf, result.ptr);
}

void append_uint(std::string& s, std::uint64_t v) {
  char buf[24];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);
  s.append(buf, result.ptr);
}

template <typename Range>
void append_array(std::string& s, const char* key, const Range& values) {
  s += ",\"";
  s += key;
  s += "\":[";
  bool first = true;
  for (const auto v : values) {
    if (!first) s += ',';
    first = false;
    if constexpr (std::is_floating_point_v<std::decay_t<decltype(v)>>) {
      append_number(s, v);
    } else {
      append_uint(s, v);
    }
  }
  s += ']';
}

std::optional<std::uint16_t> count_of(const json& v) {
  if (!v.is_number_integer() && !v.is_number_unsigned()) return std::nullopt;
  const auto n = v.get<std::int64_t>();
  if (n < 0 || n > firmware_bridge::kAdcFullScale) return std::nullopt;
  return static_cast<std::uint16_t>(n);
}

}  // namespace

std::string recording_header_line(const RecordingHeader& header) {
  json root = {{"format", "seat-recording"},
               {"version", kRecordingVersion},
               {"mat", header.mat_name},
               {"calibration", header.calibration_id},
               {"source", header.source},
               {"sensor_count", kFsrCount},
               {"time", "t_ms: caller's monotonic clock, milliseconds"}};
  return root.dump();
}

std::string recording_frame_line(const firmware_bridge::BoardFrame& frame, double t_ms,
                                 const PressureMap* map) {
  std::string s;
  s.reserve(2048);
  s += "{\"t_ms\":";
  append_number(s, t_ms);
  s += ",\"protocol\":\"";
  s += firmware_bridge::to_string(frame.protocol);
  s += "\",\"seq\":";
  append_uint(s, frame.seq);
  if (frame.board_time_ms) {
    s += ",\"board_time_ms\":";
    append_uint(s, *frame.board_time_ms);
  }
  append_array(s, "conductance_us", frame.conductance_us);
  if (frame.fsr_adc) append_array(s, "fsr_adc", *frame.fsr_adc);
  append_array(s, "pressure_adc",
               std::span<const std::uint16_t>(frame.pressure_adc.data(), frame.pneumatic_channels));
  if (frame.supply_adc) {
    s += ",\"supply_adc\":";
    append_uint(s, *frame.supply_adc);
  }
  if (map) {
    append_array(s, "pressure_kpa", map->pressure_kpa);
    append_array(s, "flags", map->flags);
  }
  s += "}\n";
  return s;
}

std::optional<std::string> parse_recording_frame(const std::string& line, RecordedFrame& out) {
  json root;
  try {
    root = json::parse(line);
  } catch (const json::exception&) {  // parse_error, out_of_range (1e999)
    return "not valid JSON";
  }
  if (!root.is_object()) return "expected a JSON object";
  RecordedFrame f;
  if (!root.contains("t_ms") || !root["t_ms"].is_number()) return "missing number 't_ms'";
  f.t_ms = root["t_ms"].get<double>();
  if (!std::isfinite(f.t_ms)) return "'t_ms' is not finite";
  if (!root.contains("protocol") || !root["protocol"].is_string()) return "missing 'protocol'";
  const auto protocol = firmware_bridge::parse_protocol(root["protocol"].get<std::string>());
  if (!protocol) return "unknown 'protocol' (expected thesis or v1)";
  f.frame.protocol = *protocol;
  if (root.contains("seq")) {
    if (!root["seq"].is_number_unsigned()) return "'seq' must be a non-negative integer";
    f.frame.seq = root["seq"].get<std::uint32_t>();
  }
  if (root.contains("board_time_ms")) {
    if (!root["board_time_ms"].is_number_unsigned()) return "'board_time_ms' must be an integer";
    f.frame.board_time_ms = root["board_time_ms"].get<std::uint32_t>();
  }
  if (root.contains("fsr_adc")) {
    const json& a = root["fsr_adc"];
    if (!a.is_array() || a.size() != kFsrCount) return "'fsr_adc' must hold 72 counts";
    std::array<std::uint16_t, kFsrCount> adc{};
    for (std::size_t i = 0; i < kFsrCount; ++i) {
      const auto c = count_of(a[i]);
      if (!c) return "'fsr_adc[" + std::to_string(i) + "]' is not a count 0..1023";
      adc[i] = *c;
    }
    f.frame.fsr_adc = adc;
  }
  if (root.contains("conductance_us")) {
    const json& a = root["conductance_us"];
    if (!a.is_array() || a.size() != kFsrCount) return "'conductance_us' must hold 72 values";
    for (std::size_t i = 0; i < kFsrCount; ++i) {
      if (a[i].is_null()) {
        f.frame.conductance_us[i] = std::numeric_limits<float>::infinity();
      } else if (a[i].is_number()) {
        f.frame.conductance_us[i] = a[i].get<float>();
      } else {
        return "'conductance_us[" + std::to_string(i) + "]' is not a number or null";
      }
    }
  } else if (f.frame.fsr_adc) {
    for (std::size_t i = 0; i < kFsrCount; ++i) {
      f.frame.conductance_us[i] =
          static_cast<float>(firmware_bridge::conductance_us_from_adc((*f.frame.fsr_adc)[i]));
    }
  } else {
    return "needs 'conductance_us' or 'fsr_adc'";
  }
  if (root.contains("pressure_adc")) {
    const json& a = root["pressure_adc"];
    if (!a.is_array() || a.size() > firmware_bridge::kMaxPneumaticChannels) {
      return "'pressure_adc' must hold at most 4 counts";
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      const auto c = count_of(a[i]);
      if (!c) return "'pressure_adc[" + std::to_string(i) + "]' is not a count 0..1023";
      f.frame.pressure_adc[i] = *c;
    }
    f.frame.pneumatic_channels = static_cast<std::uint8_t>(a.size());
  }
  if (root.contains("supply_adc")) {
    const auto c = count_of(root["supply_adc"]);
    if (!c) return "'supply_adc' is not a count 0..1023";
    f.frame.supply_adc = *c;
  }
  if (root.contains("pressure_kpa")) {
    const json& a = root["pressure_kpa"];
    if (!a.is_array()) return "'pressure_kpa' must be an array";
    for (const json& v : a) {
      if (v.is_null()) {
        f.pressure_kpa.push_back(std::numeric_limits<double>::quiet_NaN());
      } else if (v.is_number()) {
        f.pressure_kpa.push_back(v.get<double>());
      } else {
        return "'pressure_kpa' holds a value that is not a number or null";
      }
    }
  }
  if (root.contains("flags")) {
    const json& a = root["flags"];
    if (!a.is_array()) return "'flags' must be an array";
    for (const json& v : a) {
      if (!v.is_number_unsigned() || v.get<unsigned>() > 255) return "'flags' must be 0..255";
      f.flags.push_back(static_cast<std::uint8_t>(v.get<unsigned>()));
    }
  }
  out = std::move(f);
  return std::nullopt;
}

RecordingWriter::RecordingWriter(const std::string& path, const RecordingHeader& header)
    : out_(std::fopen(path.c_str(), "wb")), path_(path) {
  if (out_ == nullptr) throw RecordingError(path + ": cannot create recording");
  put(recording_header_line(header) + "\n");
}

RecordingWriter::RecordingWriter(int fd, const std::string& path, const RecordingHeader& header)
    : out_(::fdopen(fd, "wb")), path_(path) {
  if (out_ == nullptr) {
    ::close(fd);
    throw RecordingError(path + ": cannot create recording");
  }
  put(recording_header_line(header) + "\n");
}

RecordingWriter::~RecordingWriter() {
  if (out_ != nullptr) std::fclose(out_);
}

void RecordingWriter::put(const std::string& text) {
  bytes_ += std::fwrite(text.data(), 1, text.size(), out_);
}

void RecordingWriter::flush() { std::fflush(out_); }

bool RecordingWriter::write(const firmware_bridge::BoardFrame& frame, double t_ms,
                            const PressureMap* map) {
  const std::string line = recording_frame_line(frame, t_ms, map);
  if (bytes_ + line.size() > limit_) return false;
  put(line);
  ++frames_;
  return true;
}

RecordingReader::RecordingReader(const std::string& path)
    : in_(path, std::ios::binary), path_(path) {
  if (!in_) throw RecordingError(path + ": cannot open recording");
  std::string line;
  if (!std::getline(in_, line)) throw RecordingError(path + ":1: empty file, expected a header");
  line_number_ = 1;
  json root;
  try {
    root = json::parse(line);
  } catch (const json::exception&) {  // parse_error, out_of_range (1e999)
    throw RecordingError(path + ":1: header is not valid JSON");
  }
  // Compared, not read with value(): a field of another type is wrong, not an exception.
  const auto text = [&root](const char* key) {
    const auto it = root.find(key);
    return it != root.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  if (!root.is_object() || text("format") != "seat-recording") {
    throw RecordingError(path + ":1: header field 'format' must be \"seat-recording\"");
  }
  if (const auto version = root.find("version");
      version == root.end() || *version != kRecordingVersion) {
    throw RecordingError(path + ":1: unsupported header 'version' (expected 1)");
  }
  header_.mat_name = text("mat");
  header_.calibration_id = text("calibration");
  header_.source = text("source");
}

bool RecordingReader::next(RecordedFrame& out) {
  std::string line;
  while (std::getline(in_, line)) {
    ++line_number_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (const auto error = parse_recording_frame(line, out)) {
      problems_.push_back(path_ + ":" + std::to_string(line_number_) + ": " + *error);
      continue;
    }
    ++frames_;
    return true;
  }
  return false;
}

}  // namespace seat_agent
