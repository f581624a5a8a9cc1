// libFuzzer target for the project's own file formats: a mat file (mat::MatSpec), a recording's
// frame line (seat_agent::parse_recording_frame), CSV grids (seat_agent::read_csv_grids), a
// cabin-sim flight scenario (cabin_sim::FlightScenario), a board's event log as cabin-sim reads
// it (cabin_sim::BoardTimeline) and a seat scenario of seat-board-sim and seat-lab
// (sim::SeatScenario).
//
// Input: byte 0 picks the format (modulo 6: mat, recording frame, CSV, flight scenario, board
// events, seat scenario); for CSV, bytes 1..4 pick the reader's options (layout, columns, rows,
// cols, bottom_first, units) and the rest is the file; for the others the rest is the text.
// Checks, trapping on any violation:
//   - each parser throws only its documented error (MatSpecError, CsvError, std::runtime_error
//     "FILE:LINE: what" for the scenarios; the recording line and the event log none);
//   - a mat accepted passes its own validate();
//   - CSV frames have rows x cols values each, one time per frame.
//
// Seeds: tests/fuzz/corpus/file_format/ (config/mats/thesis.json, a recorded frame,
// tests/data CSV lines, config/cabin-scenarios, a board event log, a seat scenario).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "cabin_sim/board_events.hpp"
#include "cabin_sim/flight_scenario.hpp"
#include "mat/mat_spec.hpp"
#include "recording/csv_grid.hpp"
#include "recording/recording.hpp"
#include "sim/seat_scenario.hpp"

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

void mat_file(const std::string& text) {
  try {
    const mat::MatSpec spec = mat::MatSpec::from_json_text(text, "fuzz.json");
    spec.validate("accepted");
  } catch (const mat::MatSpecError&) {
  }
}

void recording_frame(const std::string& line) {
  seat_agent::RecordedFrame frame;
  (void)seat_agent::parse_recording_frame(line, frame);
}

// The CSV reader takes files: the input goes to one scratch file, rewritten for each input.
const std::string& scratch_csv() {
  static const std::string path = [] {
    std::string p = "/tmp/file_format_fuzz-" + std::to_string(::getpid()) + ".csv";
    std::atexit([] { std::remove(scratch_csv().c_str()); });
    return p;
  }();
  return path;
}

void csv_grid(const std::uint8_t* options, const std::string& text) {
  seat_agent::CsvOptions o;
  o.layout =
      options[0] & 1 ? seat_agent::CsvLayout::kMatrixPerFile : seat_agent::CsvLayout::kFramePerLine;
  o.bottom_first = (options[0] & 2) != 0;
  o.units = static_cast<seat_agent::PressureUnit>((options[0] >> 2) % 6);
  o.first_column = options[1] % 16 + 1;
  o.last_column = options[1] / 16 == 0 ? 0 : o.first_column + options[1] / 16 - 1;
  o.rows = options[2] % 16;
  o.cols = options[3] % 16;
  o.max_frames = options[2] / 16;
  std::FILE* f = std::fopen(scratch_csv().c_str(), "wb");
  if (f == nullptr) return;
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
  try {
    const seat_agent::CsvFrames frames = seat_agent::read_csv_grids({scratch_csv()}, o, 1e-4);
    check(frames.t_ms.size() == frames.pressure_kpa.size());
    for (const auto& frame : frames.pressure_kpa) {
      check(frame.size() == static_cast<std::size_t>(frames.rows * frames.cols));
    }
  } catch (const seat_agent::CsvError&) {
  }
}

void flight_scenario(const std::string& text) {
  try {
    (void)cabin_sim::FlightScenario::parse(text, "fuzz.scn");
  } catch (const std::runtime_error&) {
  }
}

void board_events(const std::string& text) { (void)cabin_sim::BoardTimeline::parse(text); }

void seat_scenario(const std::string& text) {
  try {
    (void)sim::SeatScenario::parse(text, "fuzz.scn");
  } catch (const std::runtime_error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % 6) {
    case 0:
      mat_file(text);
      break;
    case 1:
      recording_frame(text);
      break;
    case 2:
      if (size >= 5)
        csv_grid(data + 1, std::string(reinterpret_cast<const char*>(data + 5), size - 5));
      break;
    case 3:
      flight_scenario(text);
      break;
    case 4:
      board_events(text);
      break;
    default:
      seat_scenario(text);
      break;
  }
  return 0;
}
