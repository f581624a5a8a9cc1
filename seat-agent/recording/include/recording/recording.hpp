// Recordings of raw board frames (and, optionally, the pressure computed from them) as JSON Lines
// (docs/sensing.md "Recording format"): a header line, then one frame per line. The thin file
// adapters of seat_recording: the sensing library itself does no I/O.
//
//   seat_agent::RecordingWriter out("run.jsonl", {.mat_name = spec.name,
//                                                 .calibration_id = cal.id});
//   out.write(frame, t_ms, &map);                        // map optional
//   seat_agent::RecordingReader in("run.jsonl");         // throws RecordingError on a bad header
//   seat_agent::RecordedFrame f;
//   while (in.next(f)) replay(f.frame, f.t_ms);          // bad lines: in.problems(), skipped
#pragma once

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "firmware_bridge/board_frame.hpp"
#include "sensing/pressure_map.hpp"

namespace seat_agent {

class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr int kRecordingVersion = 1;

struct RecordingHeader {
  std::string mat_name;        // MatSpec::name of the mat recorded
  std::string calibration_id;  // CalibrationSet::id used for pressure_kpa (may be empty)
  std::string source;          // free text: seat, board, simulator scenario
};

struct RecordedFrame {
  double t_ms = 0;
  firmware_bridge::BoardFrame frame;
  std::vector<double> pressure_kpa;  // empty if the line had none; NaN where null
  std::vector<std::uint8_t> flags;   // empty if none
};

class RecordingWriter {
 public:
  // Throws RecordingError if the file cannot be created.
  RecordingWriter(const std::string& path, const RecordingHeader& header);
  // Writes to fd, a file the caller opened (and checked); takes it over. path is for messages.
  RecordingWriter(int fd, const std::string& path, const RecordingHeader& header);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;
  // False, and nothing written, when the line would take the file past the limit.
  bool write(const firmware_bridge::BoardFrame& frame, double t_ms,
             const PressureMap* map = nullptr);
  void flush();
  void set_limit(std::uint64_t max_bytes) { limit_ = max_bytes; }
  std::size_t frames_written() const { return frames_; }
  std::uint64_t bytes_written() const { return bytes_; }  // header included

 private:
  void put(const std::string& text);
  std::FILE* out_ = nullptr;
  std::string path_;
  std::size_t frames_ = 0;
  std::uint64_t bytes_ = 0;
  std::uint64_t limit_ = UINT64_MAX;
};

// One line of the format, parsed and printed without files (tests, tools).
std::string recording_header_line(const RecordingHeader& header);
std::string recording_frame_line(const firmware_bridge::BoardFrame& frame, double t_ms,
                                 const PressureMap* map);
// Parses a frame line; on failure returns the reason (no file/line prefix).
std::optional<std::string> parse_recording_frame(const std::string& line, RecordedFrame& out);

class RecordingReader {
 public:
  RecordingReader(const std::string& path);
  const RecordingHeader& header() const { return header_; }
  // Next good frame; false at end of file. Bad lines are recorded as "FILE:LINE: what" and
  // skipped.
  bool next(RecordedFrame& out);
  const std::vector<std::string>& problems() const { return problems_; }
  std::size_t bad_lines() const { return problems_.size(); }
  std::size_t frames_read() const { return frames_; }

 private:
  std::ifstream in_;
  std::string path_;
  RecordingHeader header_;
  std::vector<std::string> problems_;
  std::size_t line_number_ = 0, frames_ = 0;
};

}  // namespace seat_agent
